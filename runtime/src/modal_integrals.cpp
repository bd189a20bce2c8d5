#include "flexkane/modal_integrals.hpp"

#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexkane/errors.hpp"

namespace flexkane {
namespace {

double location_value(int location, const ParameterInputs& in) {
  switch (location) {
    case FK_LOCATION_L: return in.L;
    case FK_LOCATION_TORQUE: return in.dT;
    case FK_LOCATION_FORCE: return in.dR;
    case FK_LOCATION_SPAN_FROM: return in.dD0;
    case FK_LOCATION_SPAN_TO: return in.dD1;
    default: throw KernelError("parameter without a location");
  }
}

// GSL's Gauss-Legendre nodes are exact to rounding only for its precomputed orders; others
// it computes on the fly, good to about 1e-11 only (docs/testing.md has the measurement). GSL
// 2.7 tabulates 2..20, 32, 64, 96, 100, 128, 256, 512, 1024.
// So every requested order is rounded up to a precomputed one.
int precomputed_order(int order) {
  for (int n : {20, 32, 64, 96, 100, 128, 256, 512, 1024})
    if (n >= order) return n;
  return 1024;
}

// GSL's fixed Gauss-Legendre tables, built once per order and shared.
const gsl_integration_glfixed_table* table(int requested) {
  const int order = precomputed_order(requested);
  static std::mutex m;
  static std::map<int, std::unique_ptr<gsl_integration_glfixed_table, void (*)(gsl_integration_glfixed_table*)>> tables;
  std::lock_guard<std::mutex> lock(m);
  auto it = tables.find(order);
  if (it == tables.end()) {
    gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(static_cast<std::size_t>(order));
    if (!t) throw EnvironmentError("cannot allocate a Gauss-Legendre table of order " + std::to_string(order));
    it = tables.emplace(order, decltype(tables)::mapped_type(t, gsl_integration_glfixed_table_free)).first;
  }
  return it->second.get();
}

// int_x^L xi^p prod tail_factors(xi) dxi, by Gauss-Legendre on [x, L].
double tail_integral(const fk_param_info& param, const ModeFamily& modes, double L, double x, int n) {
  if (x >= L) return 0.0;
  const gsl_integration_glfixed_table* t = table(n);
  double sum = 0;
  for (std::size_t i = 0; i < t->n; ++i) {
    double xi, wi;
    gsl_integration_glfixed_point(x, L, i, &xi, &wi, t);
    double prod = std::pow(xi, param.tail_power_of_x);
    for (int k = 0; k < param.n_tail_factors; ++k) {
      const auto& f = param.tail_factors[k];
      prod *= modes.value(f.field, f.mode, f.derivative, xi, L);
    }
    sum += wi * prod;
  }
  return sum;
}

// One factor of an integrand at x (m): a mode function, or a tapered beam's property (issue 27).
double factor_value(const fk_spatial_factor& f, const ModeFamily& modes, const ParameterInputs& in, double x) {
  switch (f.field) {
    case FK_FIELD_RHO: return in.beam ? in.beam->rho_at(x) : in.rho;
    case FK_FIELD_EA: return in.beam ? in.beam->EA_at(x) : in.EA;
    case FK_FIELD_EI: return in.beam ? in.beam->EI_at(x) : in.EI;
    default: return modes.value(f.field, f.mode, f.derivative, x, in.L);
  }
}

bool is_property(const fk_spatial_factor& f) { return f.field >= FK_FIELD_RHO && f.field <= FK_FIELD_EI; }

bool has_property(const fk_param_info& p) {
  for (int k = 0; k < p.n_factors; ++k)
    if (is_property(p.factors[k])) return true;
  for (int k = 0; k < p.n_tail_factors; ++k)
    if (is_property(p.tail_factors[k])) return true;
  return false;
}

// Gauss-Legendre of f on [a, b], split at the profile's points inside it: the properties are
// piecewise linear (E times S or I piecewise quadratic), smooth only between the points; and at
// the mode family's breaks (a static shape's load point, issue 25), where the modes' derivatives
// jump. Each piece gets the order its share of [0, L] needs of `order` (at least 20).
template <class F>
double piecewise(double a, double b, const ParameterInputs& in, const ModeFamily& modes, int order,
                 const F& f) {
  std::vector<double> x{a};
  std::vector<double> cuts = modes.breaks(in.L);
  if (in.beam)
    for (double k : in.beam->profile_breaks()) cuts.push_back(k);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  for (double k : cuts)
    if (k > a && k < b) x.push_back(k);
  x.push_back(b);
  double sum = 0;
  for (std::size_t p = 0; p + 1 < x.size(); ++p) {
    const double share = (x[p + 1] - x[p]) / in.L;
    const gsl_integration_glfixed_table* t = table(std::max(20, static_cast<int>(std::ceil(order * share))));
    for (std::size_t i = 0; i < t->n; ++i) {
      double xi, wi;
      gsl_integration_glfixed_point(x[p], x[p + 1], i, &xi, &wi, t);
      sum += wi * f(xi);
    }
  }
  return sum;
}

// A tapered set's integral (issue 27): int_0^upper w(x) prod factors(x) dx with the beam's
// properties among the factors or inside the tail int_x^L xi^p prod tail_factors(xi) dxi.
double property_integral(const fk_param_info& param, const ModeFamily& modes, const ParameterInputs& in,
                         double upper, int order) {
  auto product = [&](const fk_spatial_factor* fs, int n, double x) {
    double prod = 1;
    for (int k = 0; k < n; ++k) prod *= factor_value(fs[k], modes, in, x);
    return prod;
  };
  auto weight = [&](double x) {
    if (param.n_tail_factors > 0)
      return piecewise(x, in.L, in, modes, order, [&](double xi) {
        return std::pow(xi, param.tail_power_of_x) * product(param.tail_factors, param.n_tail_factors, xi);
      });
    double w = param.n_weight_terms == 0 ? 1.0 : 0.0;
    for (int k = 0; k < param.n_weight_terms; ++k) {
      const auto& term = param.weight[k];
      w += term.coefficient * std::pow(in.L, term.power_of_L) * std::pow(x, term.power_of_x);
    }
    return w;
  };
  return piecewise(0.0, upper, in, modes, order,
                   [&](double x) { return weight(x) * product(param.factors, param.n_factors, x); });
}

}  // namespace

bool carries_taper(const fk_model_info& info) {
  for (int i = 0; i < info.n_params; ++i)
    if ((info.params[i].kind == FK_PARAM_INTEGRAL || info.params[i].kind == FK_PARAM_NODE_VALUE) &&
        has_property(info.params[i]))
      return true;
  return false;
}

int default_order(const fk_param_info& param) {
  int top = 1;
  for (int i = 0; i < param.n_factors; ++i) top = std::max(top, param.factors[i].mode);
  for (int i = 0; i < param.n_tail_factors; ++i) top = std::max(top, param.tail_factors[i].mode);
  // Each factor oscillates with about (2 top - 1) pi / 2 per unit xi; products of up to
  // four add their wavenumbers. 24 points per factor-mode keeps the rule well past that.
  return 32 + 12 * top * std::max(1, param.n_factors);
}

namespace {

// What the integrals of one kernel set share: each Gauss-Legendre rule's nodes and weights on
// [0, upper], and per rule the values there of every factor, weight polynomial and tail integral
// some integral of the set asks for. Set-up was its integrals, each evaluating its mode functions
// afresh at every node (docs/kernel_bench.md "Whole-run overhead"); here each is evaluated once per
// node and rule. The same numbers, multiplied and summed in the same order: every integral is,
// to the bit, what it was when computed alone.
class SharedRules {
 public:
  SharedRules(const ModeFamily& modes, const ParameterInputs& in) : modes_(modes), in_(in) {}

  // int_0^upper w(x) prod factors(x) dx with the rule of n points (n a precomputed order).
  double integral(const fk_param_info& param, double upper, int n) {
    Rule& r = rule(upper, n);
    const std::vector<double>& w = param.n_tail_factors > 0 ? tail(r, param) : weight(r, param);
    const std::vector<double>* f[FK_MAX_FACTORS];
    for (int k = 0; k < param.n_factors; ++k) f[k] = &factor(r, param.factors[k]);
    double sum = 0;
    for (std::size_t i = 0; i < r.x.size(); ++i) {
      double prod = w[i];
      for (int k = 0; k < param.n_factors; ++k) prod *= (*f[k])[i];
      sum += r.w[i] * prod;
    }
    return sum;
  }

 private:
  struct Rule {
    std::vector<double> x, w;  // m, the nodes on [0, upper], and their weights
    std::map<std::vector<double>, std::vector<double>> values;  // by what is evaluated, at x
  };

  Rule& rule(double upper, int n) {
    auto [it, fresh] = rules_.try_emplace({upper, n});
    if (fresh) {
      const gsl_integration_glfixed_table* t = table(n);
      it->second.x.resize(static_cast<std::size_t>(n));
      it->second.w.resize(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
        gsl_integration_glfixed_point(0.0, upper, i, &it->second.x[i], &it->second.w[i], t);
    }
    return it->second;
  }
  // The values of f at r's nodes, made by `make(x)` on first use.
  template <class Make>
  const std::vector<double>& values(Rule& r, std::vector<double> key, const Make& make) {
    auto [it, fresh] = r.values.try_emplace(std::move(key));
    if (fresh) {
      it->second.resize(r.x.size());
      for (std::size_t i = 0; i < r.x.size(); ++i) it->second[i] = make(r.x[i]);
    }
    return it->second;
  }
  const std::vector<double>& factor(Rule& r, const fk_spatial_factor& f) {
    auto [it, fresh] = r.values.try_emplace({0, double(f.field), double(f.mode), double(f.derivative)});
    if (fresh) {
      it->second.resize(r.x.size());
      modes_.values(f.field, f.mode, f.derivative, r.x.data(), static_cast<int>(r.x.size()), in_.L,
                    it->second.data());
    }
    return it->second;
  }
  // The weight polynomial sum_k c_k L^a_k x^b_k (1 without terms).
  const std::vector<double>& weight(Rule& r, const fk_param_info& p) {
    std::vector<double> key{1, double(p.n_weight_terms)};
    for (int k = 0; k < p.n_weight_terms; ++k)
      key.insert(key.end(),
                 {p.weight[k].coefficient, double(p.weight[k].power_of_L), double(p.weight[k].power_of_x)});
    double c_L[FK_MAX_WEIGHT_TERMS];  // c_k L^a_k, the same at every node
    for (int k = 0; k < p.n_weight_terms; ++k)
      c_L[k] = p.weight[k].coefficient * std::pow(in_.L, p.weight[k].power_of_L);
    return values(r, std::move(key), [&](double x) {
      double w = p.n_weight_terms == 0 ? 1.0 : 0.0;
      for (int k = 0; k < p.n_weight_terms; ++k) w += c_L[k] * std::pow(x, p.weight[k].power_of_x);
      return w;
    });
  }
  // The tail int_x^L xi^p prod tail_factors(xi) dxi, by the rule's own order on [x, L].
  const std::vector<double>& tail(Rule& r, const fk_param_info& p) {
    std::vector<double> key{2, double(p.tail_power_of_x), double(p.n_tail_factors)};
    for (int k = 0; k < p.n_tail_factors; ++k)
      key.insert(key.end(), {double(p.tail_factors[k].field), double(p.tail_factors[k].mode),
                             double(p.tail_factors[k].derivative)});
    const int n = static_cast<int>(r.x.size());
    return values(r, std::move(key), [&](double x) { return tail_integral(p, modes_, in_.L, x, n); });
  }

  const ModeFamily& modes_;
  const ParameterInputs& in_;
  std::map<std::pair<double, int>, Rule> rules_;
};

double parameter_value(const fk_param_info& param, const ModeFamily& modes, const ParameterInputs& in,
                       int order, SharedRules& shared) {
  const std::string name = param.name;
  switch (param.kind) {
    case FK_PARAM_PROPERTY:
      if (name == "rho") return in.rho;
      if (name == "EA") return in.EA;
      if (name == "EI") return in.EI;
      if (name == "L") return in.L;
      if (name == "dT") return in.dT;
      if (name == "dR") return in.dR;
      if (name == "m_tip") return in.m_tip;
      if (name == "J_tip") return in.J_tip;
      if (name == "e_tip") return in.e_tip;
      if (name == "m_hub") return in.m_hub;
      if (name == "J_hub") return in.J_hub;
      if (name == "r_hub") return in.r_hub;
      if (name == "gx") return in.gx;
      if (name == "gy") return in.gy;
      if (name == "dD0") return in.dD0;
      if (name == "dD1") return in.dD1;
      if (name == "eta_KV") return in.eta_KV;
      if (name.rfind("c2_", 0) == 0 && name.size() > 3 &&
          name.find_first_not_of("0123456789", 3) == std::string::npos) {
        const std::size_t k = std::stoul(name.substr(3));
        return k >= 1 && k <= in.c2.size() ? in.c2[k - 1] : 0.0;
      }
      throw KernelError("kernel parameter '" + name + "' is not a known property");
    case FK_PARAM_POINT_VALUE: {
      if (param.n_factors != 1) throw KernelError("point value '" + name + "' must have one factor");
      const auto& f = param.factors[0];
      return modes.value(f.field, f.mode, f.derivative, location_value(param.location, in), in.L);
    }
    case FK_PARAM_NODE_VALUE: {
      if (param.n_factors != 1) throw KernelError("node value '" + name + "' must have one factor");
      if (!(param.node >= 0 && param.node <= 1))
        throw KernelError("node value '" + name + "' lies outside [0, 1] of its location");
      // A field model's tapered node row (issue 27): rho, EA, EI at the node as factor_value gives them.
      return factor_value(param.factors[0], modes, in, param.node * location_value(param.location, in));
    }
    case FK_PARAM_INTEGRAL: {
      const double upper = location_value(param.location, in);
      if (upper == 0) return 0.0;
      const int n = precomputed_order(order > 0 ? order : default_order(param));
      // A tapered set's integrals and a family with breaks: the split rule of property_integral.
      if (has_property(param) || !modes.breaks(in.L).empty())
        return property_integral(param, modes, in, upper, n);
      return shared.integral(param, upper, n);
    }
  }
  throw KernelError("kernel parameter '" + name + "' has an unknown kind");
}

}  // namespace

double parameter_value(const fk_param_info& param, const ModeFamily& modes, const ParameterInputs& in,
                       int order) {
  SharedRules shared(modes, in);
  return parameter_value(param, modes, in, order, shared);
}

std::vector<double> parameter_values(const fk_model_info& info, const ModeFamily& modes,
                                     const ParameterInputs& in, int order) {
  SharedRules shared(modes, in);
  std::vector<double> p(static_cast<std::size_t>(info.n_params));
  for (int i = 0; i < info.n_params; ++i) p[i] = parameter_value(info.params[i], modes, in, order, shared);
  return p;
}

double bending_stiffness(const ModeFamily& modes, const ParameterInputs& in, int k) {
  // The same rule as a modal integral of two factors of mode k.
  fk_param_info p{};
  p.n_factors = 2;
  p.factors[0] = {2, k, 2};
  p.factors[1] = {2, k, 2};
  const int n = precomputed_order(default_order(p));
  // A tapered beam (issue 27): int EI(x) phi2_k''^2, EI(x) a factor split at the tables' points
  // as in every tapered integral; a uniform beam keeps the product EI int phi2_k''^2 below, so
  // that its dashpots stay what they were to the bit.
  if ((in.beam && in.beam->tapered()) || !modes.breaks(in.L).empty()) {
    p.n_factors = 3;
    p.factors[2] = {FK_FIELD_EI, 0, 0};
    return property_integral(p, modes, in, in.L, n);
  }
  const gsl_integration_glfixed_table* t = table(n);
  double sum = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    double xi, wi;
    gsl_integration_glfixed_point(0.0, in.L, i, &xi, &wi, t);
    const double d2 = modes.value(2, k, 2, xi, in.L);
    sum += wi * d2 * d2;
  }
  return in.EI * sum;
}

}  // namespace flexkane
