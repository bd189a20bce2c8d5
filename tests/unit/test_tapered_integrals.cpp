// The runtime's tapered-beam integrals (issue 27, docs/tapered.md): parameter_value with the
// beam's properties among the factors (FK_FIELD_RHO, FK_FIELD_EA, FK_FIELD_EI) and inside the
// tails of swapped double integrals, computed by Gauss-Legendre quadrature split at the tables'
// points, against GiNaC's exact integrals of the same piecewise-polynomial integrands. Also: a
// constant profile gives the uniform integral times the property (real cantilever modes).
#include <gtest/gtest.h>

#include <ginac/ginac.h>

#include <cmath>
#include <string>
#include <vector>

#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene.hpp"

using GiNaC::ex;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

// Polynomial admissible functions: stretch (x/L)^m, bending (x/L)^(m+1) - (x/L)^(m+2) / 3.
struct Poly {
  static std::vector<std::pair<double, int>> terms(int field, int mode) {
    if (field == 1) return {{1.0, mode}};
    return {{1.0, mode + 1}, {-1.0 / 3.0, mode + 2}};
  }
};
class PolynomialModes final : public flexkane::ModeFamily {
 public:
  std::string name() const override { return "polynomial"; }
  double value(int field, int mode, int derivative, double x, double L) const override {
    double v = 0;
    for (const auto& [c, n] : Poly::terms(field, mode)) {
      if (n < derivative) continue;
      double f = c;
      for (int k = 0; k < derivative; ++k) f *= n - k;
      v += f * std::pow(x, n - derivative) / std::pow(L, n);
    }
    return v;
  }
};

// The beam: L = 2, rho linear from 3 to 1, E from 2 to 3 to 2 (a kink at 1), I from 4 to 2 to 1
// (a kink at 1/2), S constant: EI(x) = E(x) I(x) piecewise quadratic with kinks at 1/2 and 1.
flexkane::Beam beam() {
  flexkane::Beam b;
  b.L = 2;
  b.rho = 3;
  b.rho_s = {{0.0, 2.0}, {3.0, 1.0}};
  b.E = 2, b.S = 1.5, b.I = 4;
  b.E_s = {{0.0, 1.0, 2.0}, {2.0, 3.0, 2.0}};
  b.I_s = {{0.0, 0.5, 2.0}, {4.0, 2.0, 1.0}};
  b.EA = b.E * b.S, b.EI = b.E * b.I;
  return b;
}

// The same as exact GiNaC pieces: breaks 0, 1/2, 1, 2 and on each piece the linear interpolants.
const std::vector<numeric> kBreaks{0, numeric(1, 2), 1, 2};
ex linear(const std::vector<numeric>& s, const std::vector<numeric>& v, const ex& x, const numeric& mid) {
  for (std::size_t k = 1; k < s.size(); ++k)
    if (mid < s[k]) return v[k - 1] + (v[k] - v[k - 1]) * (x - s[k - 1]) / (s[k] - s[k - 1]);
  return v.back();
}
ex property(int field, const ex& x, const numeric& mid) {
  const ex rho = linear({0, 2}, {3, 1}, x, mid);
  const ex E = linear({0, 1, 2}, {2, 3, 2}, x, mid);
  const ex I = linear({0, numeric(1, 2), 2}, {4, 2, 1}, x, mid);
  if (field == FK_FIELD_RHO) return rho;
  if (field == FK_FIELD_EA) return E * numeric(3, 2);
  return E * I;
}
ex factor(const fk_spatial_factor& f, const ex& x, const numeric& mid) {
  if (f.field >= FK_FIELD_RHO) return property(f.field, x, mid);
  ex v = 0;
  for (const auto& [c, n] : Poly::terms(f.field, f.mode))
    v += numeric(static_cast<long>(std::lround(c * 3)), 3) * pow(x / 2, n);
  const symbol t("t");
  return v.subs(x == t).diff(t, f.derivative).subs(t == x);
}

// int_0^upper w(x) prod factors(x) dx exactly, piece by piece; w the tail int_x^L xi^p prod
// tail_factors(xi) dxi (its own pieces) or the weight polynomial.
double exact(const fk_param_info& p, const numeric& upper) {
  const symbol x("x"), xi("xi");
  auto piece_integral = [&](const ex& f, const symbol& v, const ex& a, const ex& b) {
    return GiNaC::integral(v, a, b, f.expand()).eval_integ();
  };
  ex total = 0;
  for (std::size_t k = 0; k + 1 < kBreaks.size() && kBreaks[k] < upper; ++k) {
    const numeric a = kBreaks[k], b = std::min(kBreaks[k + 1], upper);
    const numeric mid = a.add(b).div(2);
    ex w = 0;
    if (p.n_tail_factors > 0) {
      auto tail_integrand = [&](const numeric& m) {
        ex g = pow(xi, p.tail_power_of_x);
        for (int i = 0; i < p.n_tail_factors; ++i) g *= factor(p.tail_factors[i], xi, m);
        return g;
      };
      w = piece_integral(tail_integrand(kBreaks[k].add(kBreaks[k + 1]).div(2)), xi, x, kBreaks[k + 1]);
      for (std::size_t j = k + 1; j + 1 < kBreaks.size(); ++j)
        w += piece_integral(tail_integrand(kBreaks[j].add(kBreaks[j + 1]).div(2)), xi, kBreaks[j], kBreaks[j + 1]);
    } else {
      w = p.n_weight_terms == 0 ? ex(1) : ex(0);
      for (int i = 0; i < p.n_weight_terms; ++i)
        w += numeric(static_cast<long>(p.weight[i].coefficient)) * pow(2, p.weight[i].power_of_L) *
             pow(x, p.weight[i].power_of_x);
    }
    for (int i = 0; i < p.n_factors; ++i) w *= factor(p.factors[i], x, mid);
    total += piece_integral(w, x, a, b);
  }
  return GiNaC::ex_to<numeric>(total.evalf()).to_double();
}

fk_param_info integral(std::vector<fk_spatial_factor> factors, int power_of_x = -1,
                       std::vector<fk_spatial_factor> tail = {}, int tail_power = 0) {
  fk_param_info p{};
  p.name = "test";
  p.kind = FK_PARAM_INTEGRAL;
  p.location = FK_LOCATION_L;
  p.n_factors = static_cast<int>(factors.size());
  for (std::size_t i = 0; i < factors.size(); ++i) p.factors[i] = factors[i];
  if (power_of_x >= 0) {
    p.n_weight_terms = 1;
    p.weight[0] = {1.0, 0, power_of_x};
  }
  p.n_tail_factors = static_cast<int>(tail.size());
  for (std::size_t i = 0; i < tail.size(); ++i) p.tail_factors[i] = tail[i];
  p.tail_power_of_x = tail_power;
  return p;
}

constexpr fk_spatial_factor kRho{FK_FIELD_RHO, 0, 0}, kEA{FK_FIELD_EA, 0, 0}, kEI{FK_FIELD_EI, 0, 0};

TEST(TaperedIntegrals, QuadratureOfTheTablesEqualsGiNaCsExactIntegrals) {
  const flexkane::Beam b = beam();
  const PolynomialModes modes;
  flexkane::ParameterInputs in{b.rho, b.EA, b.EI, b.L, 1.3, 1.3};
  in.beam = &b;
  const std::vector<std::pair<std::string, fk_param_info>> cases{
      {"int(b1*b2*rho)", integral({{2, 1, 0}, {2, 2, 0}, kRho})},
      {"int(x*s1*rho)", integral({{1, 1, 0}, kRho}, 1)},
      {"int(rho)", integral({kRho})},
      {"int(x^2*rho)", integral({kRho}, 2)},
      {"int(s1'*s2'*EA)", integral({{1, 1, 1}, {1, 2, 1}, kEA})},
      {"int(b1''*b2''*EI)", integral({{2, 1, 2}, {2, 2, 2}, kEI})},
      {"int(int_x^L(xi*rho)*b1'*b2')", integral({{2, 1, 1}, {2, 2, 1}}, -1, {kRho}, 1)},
      {"int(int_x^L(b1*rho)*b1'*b1')", integral({{2, 1, 1}, {2, 1, 1}}, -1, {{2, 1, 0}, kRho}, 0)},
  };
  for (const auto& [name, p] : cases) {
    const double q = flexkane::parameter_value(p, modes, in);
    const double e = exact(p, 2);
    EXPECT_NEAR(q, e, 1e-13 * std::abs(e)) << name;
    std::printf("%-32s quadrature %.17g exact %.17g rel %.1e\n", name.c_str(), q, e, std::abs(q / e - 1));
  }
}

// A table of one value throughout is the property: the tapered integral equals the property
// times the uniform one (cantilever modes, quadrature to rounding).
TEST(TaperedIntegrals, ConstantTablesGiveThePropertyTimesTheUniformIntegral) {
  flexkane::Beam b;
  b.L = 10, b.rho = 1.2, b.E = 70e9, b.S = 4e-4, b.I = 2e-7;
  b.EA = b.E * b.S, b.EI = b.E * b.I;
  b.rho_s = {{0.0, 3.0, 10.0}, {1.2, 1.2, 1.2}};
  b.I_s = {{0.0, 10.0}, {2e-7, 2e-7}};
  const flexkane::CantileverModes modes;
  flexkane::ParameterInputs in{b.rho, b.EA, b.EI, b.L, 10, 10};
  in.beam = &b;
  for (int i = 1; i <= 5; ++i)
    for (int j = i; j <= 5; ++j) {
      const double u = flexkane::parameter_value(integral({{2, i, 0}, {2, j, 0}}), modes, in);
      const double t = flexkane::parameter_value(integral({{2, i, 0}, {2, j, 0}, kRho}), modes, in);
      EXPECT_NEAR(t, b.rho * u, 1e-12 * b.rho * b.L) << "int rho b" << i << " b" << j;
      const double ku = flexkane::parameter_value(integral({{2, i, 2}, {2, j, 2}}), modes, in);
      const double kt = flexkane::parameter_value(integral({{2, i, 2}, {2, j, 2}, kEI}), modes, in);
      const double scale = std::pow(flexkane::CantileverModes::bending_root(j), 4) / std::pow(b.L, 3);
      EXPECT_NEAR(kt, b.EI * ku, 1e-11 * b.EI * scale) << "int EI b" << i << "'' b" << j << "''";
    }
}

}  // namespace
