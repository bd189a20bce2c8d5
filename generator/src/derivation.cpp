#include "flexkane/generator/derivation.hpp"

#include <algorithm>
#include <sstream>

#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernel_abi.h"
#include "state_order.hpp"
#include "terms.hpp"

namespace flexkane::gen {

using namespace GiNaC;

// ---------------------------------------------------------------- Series

Series Series::of(const ex& d0, const ex& d1, const ex& d2) {
  Series s;
  s.c = {d0, d1, d2};
  return s;
}

ex Series::upto(int order) const {
  ex r = 0;
  for (int k = 0; k <= std::min(order, kMaxOrder); ++k) r += c[k];
  return r;
}

Series Series::map(const std::function<ex(const ex&)>& f) const {
  Series s;
  for (int k = 0; k <= kMaxOrder; ++k) s.c[k] = f(c[k]);
  return s;
}

Series Series::operator+(const Series& o) const {
  Series s;
  for (int k = 0; k <= kMaxOrder; ++k) s.c[k] = c[k] + o.c[k];
  return s;
}
Series Series::operator-(const Series& o) const {
  Series s;
  for (int k = 0; k <= kMaxOrder; ++k) s.c[k] = c[k] - o.c[k];
  return s;
}
Series Series::operator-() const {
  return map([](const ex& e) { return -e; });
}
Series Series::operator*(const ex& f) const {
  return map([&](const ex& e) { return (f * e).expand(); });
}

Series product(const Series& a, const Series& b, int order) {
  Series s;
  for (int k = 0; k <= std::min(order, Series::kMaxOrder); ++k) {
    ex sum = 0;
    for (int i = 0; i <= k; ++i) sum += a.c[i] * b.c[k - i];
    s.c[k] = sum.expand();
  }
  return s;
}

Series dot(const Vec2& a, const Vec2& b, int order) {
  return product(a.a1, b.a1, order) + product(a.a2, b.a2, order);
}

// ---------------------------------------------------------------- Symbols

namespace {
constexpr int kStretchDerivatives = 3;  // phi1, phi1', phi1''
constexpr int kBendingDerivatives = 4;  // phi2 .. phi2'''
}  // namespace

Symbols::Symbols(const ModelId& spec)
    : t("t"), theta("theta"), xs("xs"), ys("ys"),
      v1("v1"), v2("v2"), w3("w3"), v1d("v1d"), v2d("v2d"), w3d("w3d"),
      q1(numbered_symbols("q1_", spec.n_stretch)), q2(numbered_symbols("q2_", spec.n_bending)),
      q1d(numbered_symbols("q1d_", spec.n_stretch)), q2d(numbered_symbols("q2d_", spec.n_bending)),
      q1dd(numbered_symbols("q1dd_", spec.n_stretch)), q2dd(numbered_symbols("q2dd_", spec.n_bending)),
      T("T"), Ra1("Ra1"), Ra2("Ra2"), Rn1("Rn1"), Rn2("Rn2"), gx("gx"), gy("gy"),
      Th("Th"), Rha1("Rha1"), Rha2("Rha2"), Rhn1("Rhn1"), Rhn2("Rhn2"),
      Da1("Da1"), Da2("Da2"), Dn1("Dn1"), Dn2("Dn2"), dD0("dD0"), dD1("dD1"),
      rho("rho"), EA("EA"), EI("EI"), L("L"), dT("dT"), dR("dR"),
      m_tip("m_tip"), J_tip("J_tip"), e_tip("e_tip"), m_hub("m_hub"), J_hub("J_hub"), r_hub("r_hub"),
      eta_KV("eta_KV"), c2(numbered_symbols("c2_", spec.damping ? spec.n_bending : 0)), x("x") {
  tip = spec.tip;
  damping = spec.damping;
  hub = spec.hub;
  gravity = spec.loads.gravity;
  distributed = spec.loads.distributed;
  taper = spec.taper;
  n_stretch = spec.n_stretch;
  n_bending = spec.n_bending;
  n = n_stretch + n_bending + 3;
  for (int d = 0; d < kStretchDerivatives; ++d) s.push_back(numbered_symbols("phi1" + std::string(d, 'p') + "_", n_stretch));
  for (int d = 0; d < kBendingDerivatives; ++d) b.push_back(numbered_symbols("phi2" + std::string(d, 'p') + "_", n_bending));
  inner.resize(n_bending);
  for (int j = 0; j < n_bending; ++j)
    for (int k = 0; k < n_bending; ++k)
      inner[j].emplace_back("I_" + std::to_string(j + 1) + "_" + std::to_string(k + 1));

  list_state(*this);
  if (spec.loads.torque) loads.push_back(T);
  if (spec.loads.force_a) loads.insert(loads.end(), {Ra1, Ra2});
  if (spec.loads.force_n) loads.insert(loads.end(), {Rn1, Rn2});
  if (spec.loads.hub) loads.insert(loads.end(), {Th, Rha1, Rha2, Rhn1, Rhn2});
  if (spec.loads.distributed) loads.insert(loads.end(), {Da1, Da2, Dn1, Dn2});
}

// ---------------------------------------------------------------- ParamRegistry

namespace {
std::string factor_name(const SpatialFactor& f) {
  // A tapered beam's property factors (issue 27) print as the property's name.
  if (f.field == FK_FIELD_RHO) return "rho";
  if (f.field == FK_FIELD_EA) return "EA";
  if (f.field == FK_FIELD_EI) return "EI";
  return (f.field == 1 ? "s" : "b") + std::to_string(f.mode) + std::string(f.derivative, '\'');
}
const char* location_name(Location l) {
  switch (l) {
    case Location::L: return "L";
    case Location::torque: return "dT";
    case Location::force: return "dR";
    case Location::span_from: return "dD0";
    case Location::span_to: return "dD1";
  }
  return "?";
}
std::string weight_name(const Weight& w) {
  if (w.kind == Weight::Kind::power_of_x) {
    if (w.power == 0) return "";
    return w.power == 1 ? "x" : "x^" + std::to_string(w.power);
  }
  if (!w.tail_factors.empty()) {
    std::string body = w.power == 0 ? "" : (w.power == 1 ? "xi" : "xi^" + std::to_string(w.power));
    for (const auto& f : w.tail_factors) body += (body.empty() ? "" : "*") + factor_name(f);
    return "int_x^L(" + body + ")";
  }
  if (w.power == 0) return "(L-x)";
  const std::string p = std::to_string(w.power + 1);
  return "(L^" + p + "-x^" + p + ")/" + p;
}
}  // namespace

std::tuple<int, int, std::vector<SpatialFactor>, Weight, std::string> ParamDesc::key() const {
  // Properties keep their fixed order through the name position they were given.
  return {static_cast<int>(kind), static_cast<int>(location), factors, weight,
          kind == Kind::property ? std::string() : name};
}

ParamRegistry::ParamRegistry(const Symbols& s) : s_(s) {
  std::vector<symbol> props{s.rho, s.EA, s.EI, s.L, s.dT, s.dR};
  if (s.tip) props.insert(props.end(), {s.m_tip, s.J_tip, s.e_tip});
  if (s.hub) props.insert(props.end(), {s.m_hub, s.J_hub, s.r_hub});
  if (s.gravity) props.insert(props.end(), {s.gx, s.gy});
  if (s.distributed) props.insert(props.end(), {s.dD0, s.dD1});
  if (s.damping) {
    props.push_back(s.eta_KV);
    props.insert(props.end(), s.c2.begin(), s.c2.end());
  }
  for (const symbol& p : props) {
    ParamDesc d;
    d.kind = ParamDesc::Kind::property;
    d.name = p.get_name();
    d.sym = p;
    properties_.push_back(d);
  }
}

ex ParamRegistry::integral(std::vector<SpatialFactor> factors, Weight w, Location upper) {
  std::sort(factors.begin(), factors.end());
  if (factors.empty()) {
    if (w.kind != Weight::Kind::power_of_x)
      throw UnsupportedIntegral(weight_name(w), "an integral without mode functions");
    // int_0^upper x^n dx in closed form.
    return pow(property(upper), w.power + 1) / (w.power + 1);
  }
  auto key = std::make_tuple(static_cast<int>(ParamDesc::Kind::integral), static_cast<int>(upper), factors, w);
  if (w.tail_factors.size() > 4) throw UnsupportedIntegral(weight_name(w), "more than 4 factors in a tail integral");
  auto it = by_key_.find(key);
  if (it != by_key_.end()) return it->second.sym;
  std::string body = weight_name(w);
  for (const auto& f : factors) body += (body.empty() ? "" : "*") + factor_name(f);
  ParamDesc d;
  d.kind = ParamDesc::Kind::integral;
  d.location = upper;
  d.factors = factors;
  d.weight = w;
  d.name = (upper == Location::L ? std::string("int(") : "int_0^" + std::string(location_name(upper)) + "(") + body + ")";
  d.sym = symbol(d.name);
  by_key_.emplace(key, d);
  return d.sym;
}

ex ParamRegistry::point_value(const SpatialFactor& f, Location at) {
  auto key = std::make_tuple(static_cast<int>(ParamDesc::Kind::point_value), static_cast<int>(at),
                             std::vector<SpatialFactor>{f}, Weight{});
  auto it = by_key_.find(key);
  if (it != by_key_.end()) return it->second.sym;
  ParamDesc d;
  d.kind = ParamDesc::Kind::point_value;
  d.location = at;
  d.factors = {f};
  d.name = factor_name(f) + "(" + location_name(at) + ")";
  d.sym = symbol(d.name);
  by_key_.emplace(key, d);
  return d.sym;
}

ex ParamRegistry::property(Location at) const {
  switch (at) {
    case Location::L: return s_.L;
    case Location::torque: return s_.dT;
    case Location::force: return s_.dR;
    case Location::span_from: return s_.dD0;
    case Location::span_to: return s_.dD1;
  }
  return s_.L;
}

std::vector<ParamDesc> ParamRegistry::ordered() const {
  std::vector<ParamDesc> out = properties_;
  for (const auto& [k, d] : by_key_) out.push_back(d);  // by_key_ is ordered by structure
  return out;
}

// ---------------------------------------------------------------- Derivation

Derivation::Derivation(const ModelId& spec) : spec_(spec), s_(spec), params_(s_) {
  validate(spec);
  if (is_field_variant(spec.variant))
    throw SpecError("variant " + spec.variant_name() +
                    " is a field model: its derivation is FieldDerivation (field_model.hpp)");
  // Spatial symbols and what they stand for.
  auto add_spatial = [&](const ex& e, SpatialInfo info) {
    spatial_index_.emplace(e, static_cast<int>(spatial_info_.size()));
    spatial_info_.push_back(info);
  };
  add_spatial(s_.x, {SpatialInfo::Kind::x, {}, 0, 0});
  for (int d = 0; d < kStretchDerivatives; ++d)
    for (int i = 0; i < s_.n_stretch; ++i) add_spatial(s_.s[d][i], {SpatialInfo::Kind::mode, {1, i + 1, d}, 0, 0});
  for (int d = 0; d < kBendingDerivatives; ++d)
    for (int i = 0; i < s_.n_bending; ++i) add_spatial(s_.b[d][i], {SpatialInfo::Kind::mode, {2, i + 1, d}, 0, 0});
  for (int j = 0; j < s_.n_bending; ++j)
    for (int k = j; k < s_.n_bending; ++k) add_spatial(s_.inner[j][k], {SpatialInfo::Kind::inner, {}, j + 1, k + 1});

  // Time derivatives: q -> qdot -> qddot; rigid speeds -> their derivatives; theta' = w3.
  for (int i = 0; i < s_.n_stretch; ++i) {
    time_map_[s_.q1[i]] = s_.q1d[i];
    time_map_[s_.q1d[i]] = s_.q1dd[i];
  }
  for (int i = 0; i < s_.n_bending; ++i) {
    time_map_[s_.q2[i]] = s_.q2d[i];
    time_map_[s_.q2d[i]] = s_.q2dd[i];
  }
  time_map_[s_.v1] = s_.v1d;
  time_map_[s_.v2] = s_.v2d;
  time_map_[s_.w3] = s_.w3d;
  time_map_[s_.theta] = s_.w3;
  time_map_[s_.xs] = s_.v1 * cos(s_.theta) - s_.v2 * sin(s_.theta);
  time_map_[s_.ys] = s_.v1 * sin(s_.theta) + s_.v2 * cos(s_.theta);

  derive_kinematics();
  derive_generalized_forces();
  derive_equations();
  derive_outputs();
}

ex Derivation::time_derivative(const ex& e) const {
  ex r = 0;
  for (const auto& [sym, rate] : time_map_)
    if (e.has(sym)) r += e.diff(ex_to<symbol>(sym)) * rate;
  return r.expand();
}
Series Derivation::time_derivative(const Series& e) const {
  return e.map([&](const ex& c) { return time_derivative(c); });
}

ex Derivation::space_derivative(const ex& e) const {
  ex r = 0;
  for (const auto& [sym, idx] : spatial_index_) {
    if (!e.has(sym)) continue;
    const SpatialInfo& info = spatial_info_[idx];
    ex d;
    switch (info.kind) {
      case SpatialInfo::Kind::x: d = 1; break;
      case SpatialInfo::Kind::mode: {
        const auto& f = info.factor;
        const auto& table = f.field == 1 ? s_.s : s_.b;
        if (f.derivative + 1 >= static_cast<int>(table.size()))
          throw StructureError("space derivative", "derivative " + std::to_string(f.derivative + 1) +
                                                       " of mode function " + factor_name(f) + " is not carried");
        d = table[f.derivative + 1][f.mode - 1];
        break;
      }
      case SpatialInfo::Kind::inner: d = s_.b[1][info.j - 1] * s_.b[1][info.k - 1]; break;
    }
    r += e.diff(ex_to<symbol>(sym)) * d;
  }
  return r.expand();
}
Series Derivation::space_derivative(const Series& e) const {
  return e.map([&](const ex& c) { return space_derivative(c); });
}

namespace {
std::string term_text(const ex& e) {
  std::ostringstream o;
  o << e;
  return o.str();
}
}  // namespace

// A monomial's spatial part: x^xpow, its mode factors and its inner integrals I_jk(x); rest is
// the part that does not depend on x.
struct Derivation::SpatialTerm {
  ex rest = 1;
  int xpow = 0;
  std::vector<SpatialFactor> modes;
  std::vector<std::pair<int, int>> inners;
};

Derivation::SpatialTerm Derivation::split(const ex& term) const {
  std::vector<std::pair<ex, int>> fs;
  terms::factors_of(term, fs);
  SpatialTerm t;
  for (const auto& [f, m] : fs) {
    auto it = spatial_index_.find(f);
    if (it == spatial_index_.end()) {
      t.rest *= pow(f, m);
      continue;
    }
    const SpatialInfo& info = spatial_info_[it->second];
    for (int r = 0; r < m; ++r) {
      if (info.kind == SpatialInfo::Kind::x) ++t.xpow;
      else if (info.kind == SpatialInfo::Kind::mode) t.modes.push_back(info.factor);
      else t.inners.emplace_back(info.j, info.k);
    }
  }
  return t;
}

ex Derivation::integrate(const ex& e) {
  const ex ee = e.expand();
  exvector out;
  auto handle = [&](const ex& term) {
    SpatialTerm t = split(term);
    ex value;
    if (t.inners.empty()) {
      value = params_.integral(t.modes, {Weight::Kind::power_of_x, t.xpow, {}}, Location::L);
    } else if (t.inners.size() == 1) {
      // int_0^L g(x) int_0^x f(xi) dxi dx = int_0^L f(xi) int_xi^L g(x) dx dxi, g = x^n prod modes;
      // for g = x^n the tail is (L^(n+1) - xi^(n+1))/(n+1).
      const auto [j, k] = t.inners.front();
      std::sort(t.modes.begin(), t.modes.end());
      value = params_.integral({{2, j, 1}, {2, k, 1}}, {Weight::Kind::tail, t.xpow, t.modes}, Location::L);
    } else {
      throw UnsupportedIntegral(term_text(term), "a product of two or more inner integrals");
    }
    out.push_back(t.rest * value);
  };
  terms::for_each_term(ee, handle);
  return ex(GiNaC::add(out)).expand();
}

ex Derivation::integrate_weighted(int property_field, const ex& e) {
  if (!s_.taper) {
    const ex p = property_field == FK_FIELD_RHO ? s_.rho : property_field == FK_FIELD_EA ? s_.EA : s_.EI;
    return (p * integrate(e)).expand();
  }
  // int_0^L p(x) g(x) dx: p(x) is one more factor of the integral; with an inner integral,
  // int_0^L p(x) g(x) int_0^x f dxi dx = int_0^L f(xi) int_xi^L p(x) g(x) dx dxi, so p(x) goes
  // into the tail with g's modes (its x^n stays the tail's power).
  const SpatialFactor density{property_field, 0, 0};
  const ex ee = e.expand();
  exvector out;
  auto handle = [&](const ex& term) {
    SpatialTerm t = split(term);
    t.modes.push_back(density);
    std::sort(t.modes.begin(), t.modes.end());
    ex value;
    if (t.inners.empty()) {
      value = params_.integral(t.modes, {Weight::Kind::power_of_x, t.xpow, {}}, Location::L);
    } else if (t.inners.size() == 1) {
      const auto [j, k] = t.inners.front();
      value = params_.integral({{2, j, 1}, {2, k, 1}}, {Weight::Kind::tail, t.xpow, t.modes}, Location::L);
    } else {
      throw UnsupportedIntegral(term_text(term), "a product of two or more inner integrals");
    }
    out.push_back(t.rest * value);
  };
  terms::for_each_term(ee, handle);
  return ex(GiNaC::add(out)).expand();
}

ex Derivation::integrate_upto(const ex& e, Location upper) {
  const ex ee = e.expand();
  const ex b = params_.property(upper);
  exvector out;
  auto handle = [&](const ex& term) {
    const SpatialTerm t = split(term);
    const Weight plain{Weight::Kind::power_of_x, t.xpow, {}};
    if (t.inners.empty()) {
      out.push_back(t.rest * params_.integral(t.modes, plain, upper));
    } else if (t.inners.size() == 1 && t.modes.empty()) {
      // int_0^b x^n int_0^x f(xi) dxi dx = int_0^b f(xi) (b^(n+1) - xi^(n+1))/(n+1) dxi, with
      // f = phi2_j' phi2_k': two plain integrals up to b (no tail weight, whose upper end is L).
      const auto [j, k] = t.inners.front();
      const std::vector<SpatialFactor> f{{2, j, 1}, {2, k, 1}};
      const int n1 = t.xpow + 1;
      out.push_back(t.rest * (pow(b, n1) * params_.integral(f, {Weight::Kind::power_of_x, 0, {}}, upper) -
                              params_.integral(f, {Weight::Kind::power_of_x, n1, {}}, upper)) / n1);
    } else {
      throw UnsupportedIntegral(term_text(term), "an integral over a span of an inner integral times mode functions");
    }
  };
  terms::for_each_term(ee, handle);
  return ex(GiNaC::add(out)).expand();
}

ex Derivation::integrate_span(const ex& e) {
  return (integrate_upto(e, Location::span_to) - integrate_upto(e, Location::span_from)).expand();
}

ex Derivation::at(const ex& e, Location where) {
  exmap m;
  for (const auto& [sym, idx] : spatial_index_) {
    if (!e.has(sym)) continue;
    const SpatialInfo& info = spatial_info_[idx];
    switch (info.kind) {
      case SpatialInfo::Kind::x: m[sym] = params_.property(where); break;
      case SpatialInfo::Kind::mode: m[sym] = params_.point_value(info.factor, where); break;
      case SpatialInfo::Kind::inner:
        m[sym] = params_.integral({{2, info.j, 1}, {2, info.k, 1}}, {Weight::Kind::power_of_x, 0, {}}, where);
        break;
    }
  }
  return e.subs(m).expand();
}
Series Derivation::at(const Series& v, Location where) {
  return v.map([&](const ex& c) { return at(c, where); });
}
Vec2 Derivation::at(const Vec2& v, Location where) { return {at(v.a1, where), at(v.a2, where)}; }

namespace {
// Partial derivative of a graded quantity with respect to a generalized speed. An elastic
// speed carries degree 1, so the part of degree k+1 gives the part of degree k.
Series partial(const Series& e, const ex& speed, bool elastic) {
  Series r;
  const symbol& s = ex_to<symbol>(speed);
  for (int k = 0; k <= Series::kMaxOrder; ++k) {
    const int from = elastic ? k + 1 : k;
    r.c[k] = from <= Series::kMaxOrder ? e.c[from].diff(s).expand() : ex(0);
  }
  return r;
}
}  // namespace

void Derivation::derive_kinematics() {
  const Symbols& S = s_;
  ex stretch = 0, lateral = 0;
  for (int i = 0; i < S.n_stretch; ++i) stretch += S.s[0][i] * S.q1[i];
  for (int i = 0; i < S.n_bending; ++i) lateral += S.b[0][i] * S.q2[i];
  u2 = Series::of(0, lateral);
  if (spec_.variant == Variant::classical) {
    u1 = Series::of(0, stretch);  // Cartesian deformation variable, no coupling
  } else {
    // Eq. 10: u1 = s - 1/2 int_0^x (u2')^2 dxi, with int_0^x phi2_j' phi2_k' = I_jk (symmetric).
    ex shortening = 0;
    for (int j = 0; j < S.n_bending; ++j)
      for (int k = 0; k < S.n_bending; ++k)
        shortening += S.q2[j] * S.q2[k] * S.inner[std::min(j, k)][std::max(j, k)];
    u1 = Series::of(0, stretch, (-shortening / 2).expand());
  }
  position = {Series::of(S.x) + u1, u2};
  const Vec2 rdot{time_derivative(position.a1), time_derivative(position.a2)};
  // v_P = v_O + d_A r/dt + w_A x r  (Eq. 4)
  velocity.a1 = Series::of(S.v1) + rdot.a1 - position.a2 * S.w3;
  velocity.a2 = Series::of(S.v2) + rdot.a2 + position.a1 * S.w3;
  // a_P = d_A v/dt + w_A x v  (Eq. 5)
  acceleration.a1 = time_derivative(velocity.a1) - velocity.a2 * S.w3;
  acceleration.a2 = time_derivative(velocity.a2) + velocity.a1 * S.w3;
  // w_B = (w3 + d(u2dot)/dx at x = dT) a3 (Eq. 6): no shear, the cross section follows u2'.
  angular_velocity_B = Series::of(S.w3) + at(space_derivative(time_derivative(u2)), Location::torque);
  velocity_Q = at(velocity, Location::force);

  for (int r = 0; r < S.n; ++r) {
    const bool elastic = r < S.n - 3;
    const ex& u = S.speeds[r];
    partial_velocity.push_back({partial(velocity.a1, u, elastic), partial(velocity.a2, u, elastic)});
    partial_angular_velocity.push_back(partial(angular_velocity_B, u, elastic));
    partial_velocity_Q.push_back({partial(velocity_Q.a1, u, elastic), partial(velocity_Q.a2, u, elastic)});
  }
  kinematics.clear();
  for (const auto& v : S.q1d) kinematics.push_back(v);
  for (const auto& v : S.q2d) kinematics.push_back(v);
  kinematics.push_back(S.v1 * cos(S.theta) - S.v2 * sin(S.theta));
  kinematics.push_back(S.v1 * sin(S.theta) + S.v2 * cos(S.theta));
  kinematics.push_back(S.w3);
  if (spec_.tip) derive_tip_kinematics();
  if (spec_.hub) derive_hub_kinematics();
}

void Derivation::derive_hub_kinematics() {
  const Symbols& S = s_;
  // H = O - r_hub a1, fixed in A: Eqs. 4-5 at H have no elastic part.
  hub_position = {Series::of(-S.r_hub), Series::of(0)};
  hub_velocity.a1 = Series::of(S.v1) - hub_position.a2 * S.w3;
  hub_velocity.a2 = Series::of(S.v2) + hub_position.a1 * S.w3;
  hub_acceleration.a1 = time_derivative(hub_velocity.a1) - hub_velocity.a2 * S.w3;
  hub_acceleration.a2 = time_derivative(hub_velocity.a2) + hub_velocity.a1 * S.w3;
  partial_velocity_hub.clear();
  for (int r = 0; r < S.n; ++r) {
    const bool elastic = r < S.n - 3;
    const ex& u = S.speeds[r];
    partial_velocity_hub.push_back({partial(hub_velocity.a1, u, elastic), partial(hub_velocity.a2, u, elastic)});
  }
}

void Derivation::derive_tip_kinematics() {
  const Symbols& S = s_;
  // The end cross section stays normal to the deformed axis (Euler-Bernoulli): its angle to a1 is
  // beta = atan(u2' / (1 + u1')) at x = L, to degree 2: u2' - u1' u2' (u1' = s' to degree 1 in
  // every variant; Eq. 10's part of u1' is of degree 2 and enters beta at degree 3).
  const Series du1 = at(space_derivative(u1), Location::L), du2 = at(space_derivative(u2), Location::L);
  tip_angle = du2 - product(du1, du2, 2);
  // C = the end point + e_tip (cos beta a1 + sin beta a2); cos beta = 1 - beta^2/2, sin beta = beta.
  const Series beta2 = product(tip_angle, tip_angle, 2);
  tip_position.a1 = Series::of(S.L + S.e_tip) + at(u1, Location::L) - beta2 * (S.e_tip / 2);
  tip_position.a2 = at(u2, Location::L) + tip_angle * S.e_tip;
  const Vec2 rdot{time_derivative(tip_position.a1), time_derivative(tip_position.a2)};
  tip_velocity.a1 = Series::of(S.v1) + rdot.a1 - tip_position.a2 * S.w3;  // Eq. 4 at C
  tip_velocity.a2 = Series::of(S.v2) + rdot.a2 + tip_position.a1 * S.w3;
  tip_acceleration.a1 = time_derivative(tip_velocity.a1) - tip_velocity.a2 * S.w3;  // Eq. 5 at C
  tip_acceleration.a2 = time_derivative(tip_velocity.a2) + tip_velocity.a1 * S.w3;
  tip_angular_velocity = Series::of(S.w3) + time_derivative(tip_angle);
  tip_angular_acceleration = time_derivative(tip_angular_velocity);
  partial_velocity_tip.clear();
  partial_angular_velocity_tip.clear();
  for (int r = 0; r < S.n; ++r) {
    const bool elastic = r < S.n - 3;
    const ex& u = S.speeds[r];
    partial_velocity_tip.push_back({partial(tip_velocity.a1, u, elastic), partial(tip_velocity.a2, u, elastic)});
    partial_angular_velocity_tip.push_back(partial(tip_angular_velocity, u, elastic));
  }
}

void Derivation::derive_generalized_forces() {
  const Symbols& S = s_;
  constexpr int first = 1;  // truncation order of the equations of motion
  // U = 1/2 int EA (s')^2 dx + 1/2 int EI (u2'')^2 dx  (Eq. 25)
  Series stretch;
  for (int i = 0; i < S.n_stretch; ++i) stretch.c[1] += S.s[0][i] * S.q1[i];
  const Series ds = space_derivative(stretch);
  const Series ddu2 = space_derivative(space_derivative(u2));
  if (S.taper)  // EA(x), EI(x) inside the integrals (issue 27)
    strain_energy = (integrate_weighted(FK_FIELD_EA, product(ds, ds, 2).upto(2)) / 2 +
                     integrate_weighted(FK_FIELD_EI, product(ddu2, ddu2, 2).upto(2)) / 2).expand();
  else
    strain_energy = (S.EA / 2 * integrate(product(ds, ds, 2).upto(2)) +
                     S.EI / 2 * integrate(product(ddu2, ddu2, 2).upto(2))).expand();
  // Rayleigh's dissipation function (issue 27): Kelvin-Voigt, stress = E (eps + eta eps'), in
  // the same strain measures as U (both variants' eps = s', kappa = u2''), with EA(x), EI(x) inside
  // the integrals for a tapered beam, and modal dashpots on the bending coordinates. Quadratic in
  // the elastic speeds, so -dR/du_r is of degree 1.
  if (spec_.damping) {
    const Series dsdot = time_derivative(ds), ddu2dot = time_derivative(ddu2);
    ex modal = 0;
    for (int k = 0; k < S.n_bending; ++k) modal += S.c2[k] * S.q2d[k] * S.q2d[k];
    const ex kelvin_voigt =
        S.taper ? integrate_weighted(FK_FIELD_EA, product(dsdot, dsdot, 2).upto(2)) +
                      integrate_weighted(FK_FIELD_EI, product(ddu2dot, ddu2dot, 2).upto(2))
                : S.EA * integrate(product(dsdot, dsdot, 2).upto(2)) +
                      S.EI * integrate(product(ddu2dot, ddu2dot, 2).upto(2));
    dissipation = (S.eta_KV / 2 * kelvin_voigt + modal / 2).expand();
  }

  // Force measure numbers in A: R = R1 a1 + R2 a2, with a force fixed in N resolved by theta.
  ex R1 = 0, R2 = 0;
  if (spec_.loads.force_a) {
    R1 += S.Ra1;
    R2 += S.Ra2;
  }
  if (spec_.loads.force_n) {
    R1 += S.Rn1 * cos(S.theta) + S.Rn2 * sin(S.theta);
    R2 += -S.Rn1 * sin(S.theta) + S.Rn2 * cos(S.theta);
  }

  // Gravity g = gx n1 + gy n2, resolved in A (issue 27).
  if (spec_.loads.gravity) {
    gravity_a1 = S.gx * cos(S.theta) + S.gy * sin(S.theta);
    gravity_a2 = -S.gx * sin(S.theta) + S.gy * cos(S.theta);
  }

  generalized_inertia_force.clear();
  generalized_active_force.clear();
  for (int r = 0; r < S.n; ++r) {
    // F*_r = -int rho a_P . v_P,r dx  (Eq. 19), first order; the tip body's
    // -m_tip a_C . v_C,r - J_tip alpha w_tip,r likewise.
    const ex integrand = dot(acceleration, partial_velocity[r], first).upto(first);
    ex Fstar = S.taper ? ex(-integrate_weighted(FK_FIELD_RHO, integrand)) : ex(-S.rho * integrate(integrand));
    if (spec_.tip)
      Fstar -= S.m_tip * dot(tip_acceleration, partial_velocity_tip[r], first).upto(first) +
               S.J_tip * product(tip_angular_acceleration, partial_angular_velocity_tip[r], first).upto(first);
    // The hub: -m_hub a_H . v_H,r - J_hub w3dot (its angular velocity is A's, w3).
    if (spec_.hub)
      Fstar -= S.m_hub * dot(hub_acceleration, partial_velocity_hub[r], first).upto(first) +
               (r == S.n - 1 ? ex(S.J_hub * S.w3d) : ex(0));
    generalized_inertia_force.push_back(Fstar.expand());
    // F_r = -dU/dq_r (Eqs. 21-23) + T . w_B,r + R . v_Q,r (Eq. 24) + gravity:
    // int rho g . v_P,r dx + m_tip g . v_C,r.
    ex F = 0;
    if (r < S.n - 3) F -= strain_energy.diff(ex_to<symbol>(S.coordinates[r]));
    if (spec_.damping) F -= dissipation.diff(ex_to<symbol>(S.speeds[r]));
    if (spec_.loads.torque) F += S.T * partial_angular_velocity[r].upto(first);
    F += R1 * partial_velocity_Q[r].a1.upto(first) + R2 * partial_velocity_Q[r].a2.upto(first);
    if (spec_.loads.gravity) {
      const ex g_dot_v = (gravity_a1 * partial_velocity[r].a1.upto(first) +
                          gravity_a2 * partial_velocity[r].a2.upto(first)).expand();
      F += S.taper ? integrate_weighted(FK_FIELD_RHO, g_dot_v) : ex(S.rho * integrate(g_dot_v));
      if (spec_.tip)
        F += S.m_tip * (gravity_a1 * partial_velocity_tip[r].a1.upto(first) +
                        gravity_a2 * partial_velocity_tip[r].a2.upto(first));
      if (spec_.hub)
        F += S.m_hub * (gravity_a1 * partial_velocity_hub[r].a1.upto(first) +
                        gravity_a2 * partial_velocity_hub[r].a2.upto(first));
    }
    // Loads on the hub: a torque Th (partial angular velocity 1 for w3), a force at its centre.
    if (spec_.loads.hub) {
      const ex H1 = S.Rha1 + S.Rhn1 * cos(S.theta) + S.Rhn2 * sin(S.theta);
      const ex H2 = S.Rha2 - S.Rhn1 * sin(S.theta) + S.Rhn2 * cos(S.theta);
      if (r == S.n - 1) F += S.Th;
      F += H1 * partial_velocity_hub[r].a1.upto(first) + H2 * partial_velocity_hub[r].a2.upto(first);
    }
    if (spec_.loads.distributed) F += distributed_force(r);
    generalized_active_force.push_back(F.expand());
  }
}

ex Derivation::distributed_force(int r) {
  const Symbols& S = s_;
  constexpr int first = 1;
  // A load per unit length D = D1 a1 + D2 a2 on [dD0, dD1], its parts fixed in N resolved by
  // theta: F_r = int_dD0^dD1 D . v_P,r dx (Kane & Levinson, generalized active forces of a
  // distributed load). In the present variants v_P,r . a1 of a bending speed carries Eq. 10's
  // -I_jk(x) q2_k, so an axial load stiffens or softens bending.
  const ex D1 = S.Da1 + S.Dn1 * cos(S.theta) + S.Dn2 * sin(S.theta);
  const ex D2 = S.Da2 - S.Dn1 * sin(S.theta) + S.Dn2 * cos(S.theta);
  return (D1 * integrate_span(partial_velocity[r].a1.upto(first)) +
          D2 * integrate_span(partial_velocity[r].a2.upto(first))).expand();
}

ex Derivation::gram_entry(int r, int s, int order) {
  const ex vv = dot(partial_velocity[r], partial_velocity[s], order).upto(order);
  ex e = s_.taper ? integrate_weighted(FK_FIELD_RHO, vv) : ex(s_.rho * integrate(vv));
  if (spec_.tip)
    e += s_.m_tip * dot(partial_velocity_tip[r], partial_velocity_tip[s], order).upto(order) +
         s_.J_tip * product(partial_angular_velocity_tip[r], partial_angular_velocity_tip[s], order).upto(order);
  if (spec_.hub)
    e += s_.m_hub * dot(partial_velocity_hub[r], partial_velocity_hub[s], order).upto(order) +
         (r == s_.n - 1 && s == s_.n - 1 ? ex(s_.J_hub) : ex(0));
  return e.expand();
}

void Derivation::derive_equations() {
  const Symbols& S = s_;
  mass.assign(S.n, std::vector<ex>(S.n, 0));
  forcing.assign(S.n, 0);
  exmap rest;
  for (const auto& a : S.accelerations) rest[a] = 0;
  for (int r = 0; r < S.n; ++r) {
    // Kane's equations F*_r + F_r = 0 (Eq. 26) = -sum_s M_rs udot_s + f_r.
    const ex eq = (generalized_inertia_force[r] + generalized_active_force[r]).expand();
    for (int s = 0; s < S.n; ++s) {
      const symbol& a = ex_to<symbol>(S.accelerations[s]);
      if (eq.degree(a) > 1)
        throw StructureError("equation for " + ex_to<symbol>(S.speeds[r]).get_name(),
                             "not linear in " + a.get_name());
      mass[r][s] = (-eq.coeff(a, 1)).expand();
    }
    forcing[r] = eq.subs(rest).expand();
  }
  if (spec_.variant == Variant::present_sym) {
    // Keep the whole first-order Gram matrix: M_rs = int rho v_r . v_s, symmetric.
    for (int r = 0; r < S.n; ++r)
      for (int s = r; s < S.n; ++s) {
        mass[r][s] = gram_entry(r, s, 1);
        mass[s][r] = mass[r][s];
      }
  }
}

void Derivation::derive_outputs() {
  const Symbols& S = s_;
  constexpr int second = 2;
  outputs.assign(7, 0);
  outputs[0] = at(u2, Location::L).upto(second);
  outputs[1] = at(u1, Location::L).upto(second);
  // Linear momentum int rho v dx (+ m_tip v_C), measure numbers in A, then resolved in N.
  // int rho e dx: rho(x) inside the integrals for a tapered beam (issue 27).
  auto rho_integral = [&](const ex& e) { return S.taper ? integrate_weighted(FK_FIELD_RHO, e) : ex(S.rho * integrate(e)); };
  ex P1 = rho_integral(velocity.a1.upto(second));
  ex P2 = rho_integral(velocity.a2.upto(second));
  // Angular momentum about O*: r_O x P + int rho r_OP x v dx (+ m_tip r_OC x v_C + J_tip w_tip).
  ex own = rho_integral((product(position.a1, velocity.a2, second) -
                         product(position.a2, velocity.a1, second)).upto(second));
  ex kinetic = S.taper ? ex(integrate_weighted(FK_FIELD_RHO, dot(velocity, velocity, second).upto(second)) / 2)
                       : ex(S.rho / 2 * integrate(dot(velocity, velocity, second).upto(second)));
  // First moment of mass about O in A: int rho r_OP dx (+ m_tip r_OC), for gravity's potential.
  ex moment1 = 0, moment2 = 0, mass = S.taper ? integrate_weighted(FK_FIELD_RHO, 1) : ex(S.rho * S.L);
  if (spec_.loads.gravity) {
    moment1 = rho_integral(position.a1.upto(second));
    moment2 = rho_integral(position.a2.upto(second));
  }
  if (spec_.tip) {
    P1 += S.m_tip * tip_velocity.a1.upto(second);
    P2 += S.m_tip * tip_velocity.a2.upto(second);
    own += S.m_tip * (product(tip_position.a1, tip_velocity.a2, second) -
                      product(tip_position.a2, tip_velocity.a1, second)).upto(second) +
           S.J_tip * tip_angular_velocity.upto(second);
    kinetic += S.m_tip / 2 * dot(tip_velocity, tip_velocity, second).upto(second) +
               S.J_tip / 2 * product(tip_angular_velocity, tip_angular_velocity, second).upto(second);
    moment1 += S.m_tip * tip_position.a1.upto(second);
    moment2 += S.m_tip * tip_position.a2.upto(second);
    mass += S.m_tip;
  }
  if (spec_.hub) {
    P1 += S.m_hub * hub_velocity.a1.upto(second);
    P2 += S.m_hub * hub_velocity.a2.upto(second);
    own += S.m_hub * (product(hub_position.a1, hub_velocity.a2, second) -
                      product(hub_position.a2, hub_velocity.a1, second)).upto(second) +
           S.J_hub * S.w3;
    kinetic += S.m_hub / 2 * dot(hub_velocity, hub_velocity, second).upto(second) + S.J_hub / 2 * S.w3 * S.w3;
    moment1 += S.m_hub * hub_position.a1.upto(second);
    mass += S.m_hub;
  }
  const ex c = cos(S.theta), sn = sin(S.theta);
  outputs[2] = (P1 * c - P2 * sn).expand();
  outputs[3] = (P1 * sn + P2 * c).expand();
  const ex rO1 = S.xs * c + S.ys * sn, rO2 = -S.xs * sn + S.ys * c;
  outputs[4] = (rO1 * P2 - rO2 * P1 + own).expand();
  outputs[5] = kinetic.expand();
  if (spec_.loads.gravity)
    gravity_potential = (-(S.gx * S.xs + S.gy * S.ys) * mass - gravity_a1 * moment1 - gravity_a2 * moment2).expand();
  outputs[6] = (strain_energy + gravity_potential).expand();
}

}  // namespace flexkane::gen
