#include "flexkane/generator/field_model.hpp"

#include <algorithm>
#include <map>
#include <mutex>

#include "flexkane/generator/errors.hpp"
#include "state_order.hpp"

namespace flexkane::gen {

using namespace GiNaC;

// ---------------------------------------------------------------- specs and rules


FieldSpec field_spec(const ModelId& id) {
  if (!is_field_variant(id.variant))
    throw SpecError("variant " + id.variant_name() + " is not a field model (consistent, nonlinear)");
  if (id.loads.hub && !id.hub) throw SpecError("loads on the hub (H) without a hub: expected --hub");
  FieldSpec f;
  f.n_stretch = id.n_stretch;
  f.n_bending = id.n_bending;
  f.loads = id.loads;
  f.hub = id.hub;
  f.damping = id.damping;
  f.taper = id.taper;
  f.tip = id.tip;
  if (id.variant == Variant::nonlinear) {
    f.foreshortening = Foreshortening::exact;
    f.strain = StrainMeasure::exact;
  }
  return f;
}

// The orders are chosen by the error they add to a run, against the model's own error against
// the FE (issue 25; docs/field_models.md "Quadrature orders"): on Problem 2 and Problem 1 case 2
// the tip moves by at most 1/1000 of that error when the orders are raised further. The outer
// rule integrates products of up to four mode factors, whose highest wavenumber grows with the
// highest mode (about (k - 1/2) pi per L): 4 nodes per mode index and at least 8 (12 at 2x3, 20
// at 3x5, 40 at 6x10), for the exact law's densities, which hold 1/sqrt(1 - u2'^2), as for the
// quadratic law's polynomials (with 4 + 2 per index, M at rest moved by 7e-7 from the modal
// integrals, against 1e-11 here: tests/unit/test_field_kernels.cpp, LinearizationEquals...). The
// inner panels are short (L / outer), so a fixed order resolves them: 3 points with the exact
// law (its pass runs at every evaluation; 2 left 1e-4 m on Problem 2's tip), 12 with the
// quadratic one (tabulated once per parameter set, free at run time).
// tests/unit/test_field_kernels.cpp (QuadratureErrorIsBelowTheModelsError) bounds the error.
int outer_order(const FieldSpec& s) {
  if (s.outer_order > 0) return s.outer_order;
  const int modes = std::max(s.n_stretch, s.n_bending);
  return std::max(8, 4 * modes);
}
int inner_order(const FieldSpec& s) {
  if (s.inner_order > 0) return s.inner_order;
  return s.foreshortening == Foreshortening::quadratic ? 12 : 3;
}
int force_order(const FieldSpec& s) { return s.force_order > 0 ? s.force_order : outer_order(s); }

const GaussRule& gauss_legendre(int order) {
  if (order < 1 || order > 400) throw SpecError("Gauss-Legendre order " + std::to_string(order) + ": expected 1..400");
  static std::mutex m;
  static std::map<int, GaussRule> cache;
  std::lock_guard<std::mutex> lock(m);
  auto it = cache.find(order);
  if (it != cache.end()) return it->second;
  // Newton on P_n from the usual first guesses, in 40 digits; then rounded to double once.
  const long saved = Digits;
  Digits = 40;
  GaussRule rule;
  const numeric eps("1e-36");
  const numeric pi_n = ex_to<numeric>(evalf(Pi));
  std::vector<std::pair<double, double>> nodes;
  for (int i = 1; i <= order; ++i) {
    numeric x = cos(pi_n * numeric(4 * i - 1, 4 * order + 2));
    numeric dp = 0;
    for (int it2 = 0; it2 < 100; ++it2) {
      numeric p0 = 1, p1 = x;
      for (int k = 2; k <= order; ++k) {
        const numeric p2 = (numeric(2 * k - 1) * x * p1 - numeric(k - 1) * p0) / numeric(k);
        p0 = p1;
        p1 = p2;
      }
      const numeric pn = order == 1 ? x : p1;
      const numeric pm = order == 1 ? numeric(1) : p0;
      dp = numeric(order) * (x * pn - pm) / (x * x - 1);
      const numeric step = pn / dp;
      x -= step;
      if (abs(step) < eps) break;
    }
    // Recompute P_n' at the converged node for the weight.
    numeric p0 = 1, p1 = x;
    for (int k = 2; k <= order; ++k) {
      const numeric p2 = (numeric(2 * k - 1) * x * p1 - numeric(k - 1) * p0) / numeric(k);
      p0 = p1;
      p1 = p2;
    }
    const numeric pn = order == 1 ? x : p1, pm = order == 1 ? numeric(1) : p0;
    dp = numeric(order) * (x * pn - pm) / (x * x - 1);
    const numeric w = numeric(2) / ((1 - x * x) * dp * dp);
    // [-1, 1] -> [0, 1]: t = (1 - x)/2 ascends as x descends.
    nodes.emplace_back(((1 - x) / 2).to_double(), (w / 2).to_double());
  }
  Digits = saved;
  std::sort(nodes.begin(), nodes.end());
  for (const auto& [t, w] : nodes) {
    rule.node.push_back(t);
    rule.weight.push_back(w);
  }
  return cache.emplace(order, std::move(rule)).first->second;
}

// ---------------------------------------------------------------- symbols

PointSymbols::PointSymbols(const std::string& tag, int n_stretch, int n_bending)
    : x("x" + tag),
      s("s" + tag), s1("s1" + tag), s2("s2" + tag), u2("u2" + tag), w("w" + tag), w2("w2" + tag),
      sd("sd" + tag), u2d("u2d" + tag), wd("wd" + tag),
      F("F" + tag), Fd("Fd" + tag), G("G" + tag), Fk(numbered_symbols("F" + tag + "_", n_bending)),
      c("c" + tag), ic("ic" + tag), nr("nr" + tag), inr("inr" + tag) {
  for (int d = 0; d < 3; ++d) {
    phi1.push_back(numbered_symbols("phi1" + std::string(d, 'p') + tag + "_", n_stretch));
    phi2.push_back(numbered_symbols("phi2" + std::string(d, 'p') + tag + "_", n_bending));
  }
}

// ---------------------------------------------------------------- derivation

FieldDerivation::FieldDerivation(const FieldSpec& spec)
    : theta("theta"), xs("xs"), ys("ys"), v1("v1"), v2("v2"), w3("w3"), v1d("v1d"), v2d("v2d"), w3d("w3d"),
      q1(numbered_symbols("q1_", spec.n_stretch)), q2(numbered_symbols("q2_", spec.n_bending)),
      q1d(numbered_symbols("q1d_", spec.n_stretch)), q2d(numbered_symbols("q2d_", spec.n_bending)),
      q1dd(numbered_symbols("q1dd_", spec.n_stretch)), q2dd(numbered_symbols("q2dd_", spec.n_bending)),
      T("T"), Ra1("Ra1"), Ra2("Ra2"), Rn1("Rn1"), Rn2("Rn2"),
      rho("rho"), EA("EA"), EI("EI"), L("L"), dT("dT"), dR("dR"), gx("gx"), gy("gy"),
      m_hub("m_hub"), J_hub("J_hub"), r_hub("r_hub"), Th("Th"), Rha1("Rha1"), Rha2("Rha2"), Rhn1("Rhn1"),
      Rhn2("Rhn2"), Da1("Da1"), Da2("Da2"), Dn1("Dn1"), Dn2("Dn2"), dD0("dD0"), dD1("dD1"),
      node("", spec.n_stretch, spec.n_bending),
      torque_point("T", spec.n_stretch, spec.n_bending),
      force_point("R", spec.n_stretch, spec.n_bending),
      A1("A1"), A2("A2"), E_s1("E_s1"), E_s2("E_s2"), E_w("E_w"), E_w2("E_w2"), eta_KV("eta_KV"),
      c2(spec.damping ? numbered_symbols("c2_", spec.n_bending) : std::vector<symbol>{}),
      s1d("s1d"), s2d("s2d"), w2d("w2d"),
      m_tip("m_tip"), J_tip("J_tip"), e_tip("e_tip"), tip_point("C", spec.n_stretch, spec.n_bending),
      tip_s1d("s1dC"),
      spec_(spec) {
  if (spec.n_stretch < 0 || spec.n_stretch > kMaxModes || spec.n_bending < 1 || spec.n_bending > kMaxModes)
    throw SpecError("field model with " + std::to_string(spec.n_stretch) + " stretch and " +
                    std::to_string(spec.n_bending) + " bending modes: expected 0.." + std::to_string(kMaxModes) +
                    " and 1.." + std::to_string(kMaxModes));
  n_ = spec.n_stretch + spec.n_bending + 3;
  list_state(*this);
  if (spec.loads.torque) loads.push_back(T);
  if (spec.loads.force_a) loads.insert(loads.end(), {Ra1, Ra2});
  if (spec.loads.force_n) loads.insert(loads.end(), {Rn1, Rn2});
  if (spec.loads.hub) loads.insert(loads.end(), {Th, Rha1, Rha2, Rhn1, Rhn2});
  if (spec.loads.distributed) loads.insert(loads.end(), {Da1, Da2, Dn1, Dn2});

  derive_point_kinematics();
  derive_energy();
  derive_loads();
  derive_gravity();
  derive_hub();
  derive_tip();
  derive_distributed();
  derive_damping();
}

ex FieldDerivation::f_of(const ex& w, const PointSymbols& p) const {
  switch (spec_.foreshortening) {
    case Foreshortening::quadratic: return w * w / 2;
    case Foreshortening::exact: return 1 - p.c;  // c = sqrt(1 - w^2)
    case Foreshortening::series: return w * w / 2 + pow(w, 4) / 8;
  }
  return 0;
}

namespace {
// f'(w) and f''(w) of each law, in the auxiliary symbols c = sqrt(1 - w^2), ic = 1/c.
ex f_slope(Foreshortening law, const PointSymbols& p) {
  switch (law) {
    case Foreshortening::quadratic: return p.w;
    case Foreshortening::exact: return p.w * p.ic;
    case Foreshortening::series: return p.w + pow(p.w, 3) / 2;
  }
  return 0;
}
ex f_curvature(Foreshortening law, const PointSymbols& p) {
  switch (law) {
    case Foreshortening::quadratic: return 1;
    case Foreshortening::exact: return pow(p.ic, 3);
    case Foreshortening::series: return 1 + 3 * p.w * p.w / 2;
  }
  return 0;
}
}  // namespace

ex FieldDerivation::field_derivative(const ex& e, const PointSymbols& p, const symbol& v) const {
  // Auxiliary symbols are functions of the field values: c, ic of w; nr, inr of s', w (and c).
  // Each rule below is the aux's total derivative, in lower-level symbols only.
  const ex r1 = 1 + p.s1 - f_of(p.w, p);
  auto dr1 = [&](const symbol& f) -> ex {
    if (f == p.s1) return 1;
    if (f == p.w) return -f_slope(spec_.foreshortening, p);
    return 0;
  };
  const ex dc = v == p.w ? ex(-p.w * p.ic) : ex(0);
  const ex dic = v == p.w ? ex(p.w * pow(p.ic, 3)) : ex(0);
  const ex dnr = (r1 * dr1(v) + (v == p.w ? ex(p.w) : ex(0))) * p.inr;
  const ex dinr = -p.inr * p.inr * dnr;
  ex r = e.diff(v);
  if (e.has(p.c)) r += e.diff(p.c) * dc;
  if (e.has(p.ic)) r += e.diff(p.ic) * dic;
  if (e.has(p.nr)) r += e.diff(p.nr) * dnr;
  if (e.has(p.inr)) r += e.diff(p.inr) * dinr;
  return r.expand();
}

GiNaC::exmap FieldDerivation::auxiliary_values(const PointSymbols& p) const {
  GiNaC::exmap m;
  const ex c = sqrt(1 - p.w * p.w);
  m[p.c] = c;
  m[p.ic] = 1 / c;
  ex r1 = 1 + p.s1 - f_of(p.w, p);
  r1 = r1.subs(GiNaC::exmap{{p.c, c}});
  const ex nr = sqrt(r1 * r1 + p.w * p.w);
  m[p.nr] = nr;
  m[p.inr] = 1 / nr;
  return m;
}

ex FieldDerivation::point_position(const PointSymbols& p, int component) const {
  // r_OP = (x + u1) a1 + u2 a2, u1 = s - F.
  return component == 1 ? ex(p.x + p.s - p.F) : ex(p.u2);
}

ex FieldDerivation::point_velocity(const PointSymbols& p, int component) const {
  // v_P = v_O + d_A r/dt + w_A x r (Eq. 4 without truncation), u1dot = sdot - Fd.
  if (component == 1) return (v1 + p.sd - p.Fd - w3 * point_position(p, 2)).expand();
  return (v2 + p.u2d + w3 * point_position(p, 1)).expand();
}

ex FieldDerivation::partial_velocity(const ex& e, const PointSymbols& p, int r) const {
  // The field rates depend on the elastic speeds through the mode factors:
  // sdot = sum phi1_i q1dot_i, u2dot = sum phi2_k q2dot_k, u2dot' likewise, Fd = sum F_k q2dot_k.
  const int m = spec_.n_stretch, nb = spec_.n_bending;
  ex d = e.diff(ex_to<symbol>(speeds[r]));
  if (r < m) {
    d += e.diff(p.sd) * p.phi1[0][r];
  } else if (r < m + nb) {
    const int k = r - m;
    d += e.diff(p.u2d) * p.phi2[0][k] + e.diff(p.wd) * p.phi2[1][k] + e.diff(p.Fd) * p.Fk[k];
  }
  return d.expand();
}

void FieldDerivation::derive_point_kinematics() {
  const PointSymbols& p = node;
  const int n = n_, m = spec_.n_stretch, nb = spec_.n_bending;

  // Inner (cumulative) densities.
  foreshortening = f_of(p.w, p);
  foreshortening_slope = f_slope(spec_.foreshortening, p);
  foreshortening_rate = (f_curvature(spec_.foreshortening, p) * p.wd * p.wd).expand();
  axial_slope = (1 + p.s1 - foreshortening).expand();
  stretch_squared = (axial_slope * axial_slope + p.w * p.w).expand();

  position_a1 = point_position(p, 1);
  position_a2 = point_position(p, 2);
  velocity_a1 = point_velocity(p, 1);
  velocity_a2 = point_velocity(p, 2);
  partial_velocity_a1.clear();
  partial_velocity_a2.clear();
  for (int r = 0; r < n; ++r) {
    partial_velocity_a1.push_back(partial_velocity(velocity_a1, p, r));
    partial_velocity_a2.push_back(partial_velocity(velocity_a2, p, r));
  }

  // a_P = d_A v/dt + w_A x v (Eq. 5 without truncation). Time derivatives by the chain rule;
  // the field accelerations sdd, u2dd and Fdd = sum F_k q2ddot_k + G stand for their sums.
  const symbol sdd("sdd"), u2dd("u2dd"), Fdd("Fdd");
  const std::vector<std::pair<ex, ex>> rates = {
      {theta, w3}, {v1, v1d}, {v2, v2d}, {w3, w3d}, {p.s, p.sd}, {p.u2, p.u2d}, {p.F, p.Fd},
      {p.sd, sdd}, {p.u2d, u2dd}, {p.Fd, Fdd}};
  auto dt = [&](const ex& e) {
    ex r = 0;
    for (const auto& [sym, rate] : rates)
      if (e.has(sym)) r += e.diff(ex_to<symbol>(sym)) * rate;
    return r.expand();
  };
  const ex acc1 = (dt(velocity_a1) - w3 * velocity_a2).expand();
  const ex acc2 = (dt(velocity_a2) + w3 * velocity_a1).expand();
  GiNaC::exmap rest{{v1d, 0}, {v2d, 0}, {w3d, 0}, {sdd, 0}, {u2dd, 0}, {Fdd, p.G}};
  remainder_a1 = acc1.subs(rest).expand();
  remainder_a2 = acc2.subs(rest).expand();

  // Kane's structure, checked: a_P = sum_s v_P,s udot_s + a_rem once the field accelerations are
  // written out. (If this failed, M below would not be the coefficient of udot.)
  ex sum_sdd = 0, sum_u2dd = 0, sum_Fdd = p.G;
  for (int i = 0; i < m; ++i) sum_sdd += p.phi1[0][i] * q1dd[i];
  for (int k = 0; k < nb; ++k) {
    sum_u2dd += p.phi2[0][k] * q2dd[k];
    sum_Fdd += p.Fk[k] * q2dd[k];
  }
  GiNaC::exmap full{{sdd, sum_sdd}, {u2dd, sum_u2dd}, {Fdd, sum_Fdd}};
  ex check1 = acc1.subs(full) - remainder_a1, check2 = acc2.subs(full) - remainder_a2;
  for (int s = 0; s < n; ++s) {
    check1 -= partial_velocity_a1[s] * accelerations[s];
    check2 -= partial_velocity_a2[s] * accelerations[s];
  }
  if (!check1.expand().is_zero() || !check2.expand().is_zero())
    throw StructureError("field model acceleration", "a_P is not sum_s v_P,s udot_s + a_rem");

  // Densities.
  GiNaC::exmap at_rest{{p.s, 0}, {p.u2, 0}, {p.F, 0}};
  for (const auto& f : p.Fk) at_rest[f] = 0;
  mass_density.assign(n, std::vector<ex>(n, 0));
  mass_density_at_rest.assign(n, std::vector<ex>(n, 0));
  for (int r = 0; r < n; ++r)
    for (int s = r; s < n; ++s) {
      const ex d = (rho * (partial_velocity_a1[r] * partial_velocity_a1[s] +
                           partial_velocity_a2[r] * partial_velocity_a2[s])).expand();
      mass_density[r][s] = mass_density[s][r] = d;
      mass_density_at_rest[r][s] = mass_density_at_rest[s][r] = d.subs(at_rest).expand();
    }
  inertia_force_density.clear();
  for (int r = 0; r < n; ++r)
    inertia_force_density.push_back((-rho * (A1 * partial_velocity_a1[r] + A2 * partial_velocity_a2[r])).expand());

  kinetic_energy_density = (rho / 2 * (velocity_a1 * velocity_a1 + velocity_a2 * velocity_a2)).expand();
  momentum_density_a1 = (rho * velocity_a1).expand();
  momentum_density_a2 = (rho * velocity_a2).expand();
  angular_momentum_density = (rho * (position_a1 * velocity_a2 - position_a2 * velocity_a1)).expand();

  kinematics.clear();
  for (const auto& v : q1d) kinematics.push_back(v);
  for (const auto& v : q2d) kinematics.push_back(v);
  kinematics.push_back(v1 * cos(theta) - v2 * sin(theta));
  kinematics.push_back(v1 * sin(theta) + v2 * cos(theta));
  kinematics.push_back(w3);
}

void FieldDerivation::derive_energy() {
  const PointSymbols& p = node;
  // u1' = s' - f(u2'), u1'' = s'' - f'(u2') u2''; r' = (1 + u1') a1 + u2' a2 (frame A).
  const ex r1 = axial_slope;
  const ex du1 = p.s2 - foreshortening_slope * p.w2;
  if (spec_.strain == StrainMeasure::exact) {
    // eps = |r'| - 1, kappa = (r' x r'') / |r'|^2 with nr = |r'|, inr = 1/|r'|.
    const ex kappa = (r1 * p.w2 - p.w * du1) * p.inr * p.inr;
    strain_energy_density = (EA / 2 * pow(p.nr - 1, 2) + EI / 2 * pow(kappa, 2)).expand();
  } else {
    // The same measures expanded to degree 4 in the elastic coordinates: every field value
    // scaled by e, the exact expression expanded in e to e^4 (GiNaC's series), e = 1.
    const symbol e("e_scale");
    GiNaC::exmap scale{{p.s1, e * p.s1}, {p.s2, e * p.s2}, {p.w, e * p.w}, {p.w2, e * p.w2}};
    GiNaC::exmap aux = auxiliary_values(p);
    const ex r1e = r1.subs(aux).subs(scale);
    const ex du1e = du1.subs(aux).subs(scale);
    const ex we = e * p.w, w2e = e * p.w2;
    const ex rr = r1e * r1e + we * we;
    const ex eps = sqrt(rr) - 1;
    const ex kappa = (r1e * w2e - we * du1e) / rr;
    const ex density = EA / 2 * pow(eps, 2) + EI / 2 * pow(kappa, 2);
    const ex ser = series_to_poly(density.series(e == 0, 5));
    strain_energy_density = ser.subs(e == 1).expand();
    for (const symbol& aux_sym : {p.c, p.ic, p.nr, p.inr})
      if (strain_energy_density.has(aux_sym))
        throw StructureError("degree-4 strain energy", "an auxiliary symbol remains after the expansion");
  }
  const symbol fields[4] = {p.s1, p.s2, p.w, p.w2};
  for (int j = 0; j < 4; ++j) energy_gradient[j] = field_derivative(strain_energy_density, p, fields[j]);

  const int m = spec_.n_stretch, nb = spec_.n_bending;
  elastic_force_density.assign(n_, 0);
  for (int i = 0; i < m; ++i) elastic_force_density[i] = -(E_s1 * p.phi1[1][i] + E_s2 * p.phi1[2][i]);
  for (int k = 0; k < nb; ++k) elastic_force_density[m + k] = -(E_w * p.phi2[1][k] + E_w2 * p.phi2[2][k]);
}

void FieldDerivation::derive_loads() {
  const int n = n_, m = spec_.n_stretch, nb = spec_.n_bending;
  active_force.assign(n, 0);
  // Torque T a3 on the cross section at dT: w_B = (w3 + psi') a3, psi the section's angle to
  // a1 (Euler-Bernoulli: normal to the deformed axis), tan psi = u2' / (1 + u1').
  if (spec_.loads.torque) {
    const PointSymbols& p = torque_point;
    const ex r1 = (1 + p.s1 - f_of(p.w, p)).expand();
    if (spec_.strain == StrainMeasure::exact) {
      // d psi = (r1 dw - w dr1) / |r'|^2
      const ex dr1_ds1 = 1, dr1_dw = -f_slope(spec_.foreshortening, p);
      cross_section_angle_slope[0] = (-p.w * dr1_ds1 * p.inr * p.inr).expand();
      cross_section_angle_slope[1] = ((r1 - p.w * dr1_dw) * p.inr * p.inr).expand();
    } else {
      // psi = atan(u2' / (1 + u1')) to degree 4, so that T psi' is consistent with the degree-4
      // energies; its slopes are then of degree 3.
      const symbol e("e_scale");
      GiNaC::exmap aux = auxiliary_values(p);
      GiNaC::exmap scale{{p.s1, e * p.s1}, {p.w, e * p.w}};
      const ex psi = atan(e * p.w / r1.subs(aux).subs(scale));
      const ex poly = series_to_poly(psi.series(e == 0, 5)).subs(e == 1).expand();
      cross_section_angle_slope[0] = poly.diff(p.s1).expand();
      cross_section_angle_slope[1] = poly.diff(p.w).expand();
    }
    for (int i = 0; i < m; ++i) active_force[i] += T * cross_section_angle_slope[0] * p.phi1[1][i];
    for (int k = 0; k < nb; ++k) active_force[m + k] += T * cross_section_angle_slope[1] * p.phi2[1][k];
    active_force[n - 1] += T;
  }
  // Force R at x = dR: R . v_Q,r with v_Q,r the partial velocities at the force's point.
  if (spec_.loads.force_a || spec_.loads.force_n) {
    const PointSymbols& p = force_point;
    ex R1 = 0, R2 = 0;
    if (spec_.loads.force_a) {
      R1 += Ra1;
      R2 += Ra2;
    }
    if (spec_.loads.force_n) {
      R1 += Rn1 * cos(theta) + Rn2 * sin(theta);
      R2 += -Rn1 * sin(theta) + Rn2 * cos(theta);
    }
    const ex va1 = point_velocity(p, 1), va2 = point_velocity(p, 2);
    for (int r = 0; r < n; ++r)
      active_force[r] += R1 * partial_velocity(va1, p, r) + R2 * partial_velocity(va2, p, r);
  }
  for (auto& a : active_force) a = a.expand();
}

// Gravity (issue 27): a uniform field g = gx n1 + gy n2, resolved in A by theta. Its generalized
// active forces int rho g . v_P,r dx join the inertia forces -int rho a_rem . v_P,r dx as one
// density, -rho (a_rem - g) . v_P,r: the remainder's symbols A1, A2 stand for a_rem - g, so the
// forcing, its lanes and its analytic Jacobians (field_jacobian.cpp differentiates A1, A2 by
// theta like by any variable) carry gravity with no code of their own. The structure check in
// derive_point_kinematics ran on the bare remainder before this. Its potential
// V = -int rho g . (r_O + r_OP) dx, exact like the inertia, goes with the strain energy into the
// outputs kernel's energy entry (as the truncated variants' does).
void FieldDerivation::derive_gravity() {
  gravity_a1 = gravity_a2 = gravity_potential_density = 0;
  if (!spec_.loads.gravity) return;
  gravity_a1 = gx * cos(theta) + gy * sin(theta);
  gravity_a2 = -gx * sin(theta) + gy * cos(theta);
  remainder_a1 = (remainder_a1 - gravity_a1).expand();
  remainder_a2 = (remainder_a2 - gravity_a2).expand();
  gravity_potential_density =
      (-rho * (gx * xs + gy * ys + gravity_a1 * position_a1 + gravity_a2 * position_a2)).expand();
}

// The hub (issue 27): a rigid body whose centre H = O - r_hub a1 turns with A, so by Eqs. 4-5
// at H (nothing elastic, nothing truncated) v_H = v1 a1 + (v2 - r_hub w3) a2 and, with every
// acceleration zero, a_rem,H = -w3 (v2 - r_hub w3) a1 + w3 v1 a2; its angular velocity is A's,
// w3 a3. Kane's terms: -m_hub a_H . v_H,r - J_hub w3dot (w3's row) split into the constant mass
// m_hub v_H,r . v_H,s + J_hub and the remainder's force; gravity m_hub g . v_H,r; the hub's loads
// Th (w3's row) + R_h . v_H,r. Derived from the velocity below, as the beam's terms are.
void FieldDerivation::derive_hub() {
  const int n = n_;
  hub_mass.assign(n, std::vector<ex>(n, 0));
  hub_force.assign(n, 0);
  hub_kinetic_energy = hub_momentum_a1 = hub_momentum_a2 = hub_angular_momentum = hub_potential = 0;
  if (!spec_.hub) return;
  const ex pos1 = -r_hub, pos2 = 0;  // r_OH in A
  const ex vel1 = v1 - w3 * pos2, vel2 = v2 + w3 * pos1;
  std::vector<ex> pv1, pv2, pw;
  for (int r = 0; r < n; ++r) {
    const symbol& u = ex_to<symbol>(speeds[r]);
    pv1.push_back(vel1.diff(u));
    pv2.push_back(vel2.diff(u));
    pw.push_back(w3.diff(u));
  }
  // a_H = d_A v_H/dt + w x v_H, the speeds' rates zero: only the rotation's terms remain.
  const ex rem1 = (-w3 * vel2).expand(), rem2 = (w3 * vel1).expand();
  ex H1 = 0, H2 = 0, torque = 0;
  if (spec_.loads.hub) {
    H1 = Rha1 + Rhn1 * cos(theta) + Rhn2 * sin(theta);
    H2 = Rha2 - Rhn1 * sin(theta) + Rhn2 * cos(theta);
    torque = Th;
  }
  for (int r = 0; r < n; ++r) {
    for (int s = 0; s < n; ++s)
      hub_mass[r][s] = (m_hub * (pv1[r] * pv1[s] + pv2[r] * pv2[s]) + J_hub * pw[r] * pw[s]).expand();
    ex f = -m_hub * (rem1 * pv1[r] + rem2 * pv2[r]) + m_hub * (gravity_a1 * pv1[r] + gravity_a2 * pv2[r]) +
           H1 * pv1[r] + H2 * pv2[r] + torque * pw[r];
    hub_force[r] = f.expand();
  }
  hub_kinetic_energy = (m_hub / 2 * (vel1 * vel1 + vel2 * vel2) + J_hub / 2 * w3 * w3).expand();
  hub_momentum_a1 = (m_hub * vel1).expand();
  hub_momentum_a2 = (m_hub * vel2).expand();
  hub_angular_momentum = (m_hub * (pos1 * vel2 - pos2 * vel1) + J_hub * w3).expand();  // about O
  hub_potential = (-m_hub * (gx * xs + gy * ys + gravity_a1 * pos1 + gravity_a2 * pos2)).expand();
  if (!spec_.loads.gravity) hub_potential = 0;
}

// Structural damping (issue 27, docs/damping.md): Kelvin-Voigt, stress = E (eps + eta_KV eps'),
// in the model's own strain measures, the ones of its strain energy (derive_energy): the FE's
// eps = |r'| - 1 and kappa = (r' x r'') / |r'|^2 of this field, exact for nonlinear; for consistent
// the dissipation density expanded to degree 4 in the elastic coordinates and their rates, as its
// energy is (each term keeps two rate factors, so D stays a quadratic form in the speeds and the
// damping forces' power is exactly -2D). The rates of eps and kappa by the chain rule through the
// field values: epsdot = sum_f d eps/d f fdot over f = s', s'', u2', u2''. The density's gradient
// by those rates joins the energy gradient (the generalized forces are then
// -(E_s1 phi1_i' + E_s2 phi1_i'') with E = dU/df + dD/dfdot), and the modal dashpots
// -c2_k q2dot_k, a point term, join active_force; the analytic Jacobians differentiate both
// (field_jacobian.cpp: the rates' own derivatives by the speeds in node_rates).
void FieldDerivation::derive_damping() {
  dissipation_density = 0;
  for (ex& g : dissipation_gradient) g = 0;
  if (!spec_.damping) return;
  const PointSymbols& p = node;
  const ex r1 = axial_slope;
  const ex du1 = p.s2 - foreshortening_slope * p.w2;
  const symbol fields[4] = {p.s1, p.s2, p.w, p.w2};
  const symbol rates[4] = {s1d, s2d, p.wd, w2d};
  if (spec_.strain == StrainMeasure::exact) {
    const ex eps = p.nr - 1;
    const ex kappa = (r1 * p.w2 - p.w * du1) * p.inr * p.inr;
    ex eps_dot = 0, kappa_dot = 0;
    for (int j = 0; j < 4; ++j) {
      eps_dot += field_derivative(eps, p, fields[j]) * rates[j];
      kappa_dot += field_derivative(kappa, p, fields[j]) * rates[j];
    }
    dissipation_density = (eta_KV / 2 * (EA * pow(eps_dot, 2) + EI * pow(kappa_dot, 2))).expand();
  } else {
    // Written out (no auxiliary symbols), differentiated, then every field value and rate scaled
    // by e and the density expanded in e to e^4 (as derive_energy does).
    const GiNaC::exmap aux = auxiliary_values(p);
    const ex r1x = r1.subs(aux), du1x = du1.subs(aux);
    const ex rr = r1x * r1x + p.w * p.w;
    const ex eps = sqrt(rr) - 1, kappa = (r1x * p.w2 - p.w * du1x) / rr;
    ex eps_dot = 0, kappa_dot = 0;
    for (int j = 0; j < 4; ++j) {
      eps_dot += eps.diff(fields[j]) * rates[j];
      kappa_dot += kappa.diff(fields[j]) * rates[j];
    }
    const symbol e("e_scale");
    GiNaC::exmap scale;
    for (int j = 0; j < 4; ++j) {
      scale[fields[j]] = e * fields[j];
      scale[rates[j]] = e * rates[j];
    }
    const ex density = (eta_KV / 2 * (EA * pow(eps_dot, 2) + EI * pow(kappa_dot, 2))).subs(scale);
    dissipation_density = series_to_poly(density.series(e == 0, 5)).subs(e == 1).expand();
  }
  for (int j = 0; j < 4; ++j) {
    dissipation_gradient[j] = dissipation_density.diff(rates[j]).expand();
    energy_gradient[j] = (energy_gradient[j] + dissipation_gradient[j]).expand();
  }
  const int m = spec_.n_stretch;
  for (int k = 0; k < spec_.n_bending; ++k)
    active_force[m + k] = (active_force[m + k] - c2[k] * q2d[k]).expand();
}

// d/dt of an expression in the tip point's symbols: the field values' rates (s' by tip_s1d,
// F by Fd), the rigid variables' (theta by w3, the speeds by their rates), through the auxiliary
// symbols c, ic, nr, inr (field_derivative), and the rates' own rates as `second` says.
ex FieldDerivation::tip_time_derivative(const ex& e, const std::vector<std::pair<ex, ex>>& second) const {
  const PointSymbols& p = tip_point;
  std::vector<std::pair<ex, ex>> rates = {{theta, w3},   {v1, v1d},   {v2, v2d},
                                          {w3, w3d},     {p.s, p.sd}, {p.s1, tip_s1d},
                                          {p.u2, p.u2d}, {p.w, p.wd}, {p.F, p.Fd}};
  rates.insert(rates.end(), second.begin(), second.end());
  ex r = 0;
  for (const auto& [sym, rate] : rates)
    if (!rate.is_zero()) r += field_derivative(e, p, ex_to<symbol>(sym)) * rate;
  return r.expand();
}

// The tip body (issue 27): a rigid body of mass m_tip and inertia J_tip about its centre C, fixed
// to the end section at s = L. Nothing truncated, for either law: C = P(L) + e_tip t with
// t = r'(L)/|r'(L)| the end section's exact direction (r' = (1 + u1') a1 + u2' a2 in A), so
// r_OC = (L + s - F + e_tip t1) a1 + (u2 + e_tip t2) a2 with F, F_k, G the cumulative pass's at
// L; its angle is theta + psi(L), w_C = w3 + t x dt/dt. By Eqs. 4-5 at C: v_C = v_O + d_A r/dt +
// w3 a3 x r, a_C = d_A v/dt + w3 a3 x v; the field accelerations stand for their mode sums (F's
// for sum F_k q2ddot_k + G), so a_C = sum_s v_C,s udot_s + a_rem,C (checked, as for the node) and
// Kane's terms are -m_tip a_C . v_C,r - J_tip alpha_C w_C,r: the mass m_tip v_C,r . v_C,s +
// J_tip w_C,r w_C,s and the remainder's force; gravity m_tip g . v_C,r; momenta and energies for
// the outputs.
void FieldDerivation::derive_tip() {
  const int n = n_, m = spec_.n_stretch, nb = spec_.n_bending;
  tip_mass.assign(n, std::vector<ex>(n, 0));
  tip_force.assign(n, 0);
  tip_partial_a1.assign(n, 0);
  tip_partial_a2.assign(n, 0);
  tip_partial_w.assign(n, 0);
  tip_position_a1 = tip_position_a2 = tip_velocity_a1 = tip_velocity_a2 = tip_angular_velocity = 0;
  tip_kinetic_energy = tip_momentum_a1 = tip_momentum_a2 = tip_angular_momentum = tip_potential = 0;
  if (!spec_.tip) return;
  const PointSymbols& p = tip_point;
  const ex t1 = ((1 + p.s1 - f_of(p.w, p)) * p.inr).expand(), t2 = (p.w * p.inr).expand();
  tip_position_a1 = (L + p.s - p.F + e_tip * t1).expand();
  tip_position_a2 = (p.u2 + e_tip * t2).expand();
  tip_velocity_a1 = (v1 + tip_time_derivative(tip_position_a1, {}) - w3 * tip_position_a2).expand();
  tip_velocity_a2 = (v2 + tip_time_derivative(tip_position_a2, {}) + w3 * tip_position_a1).expand();
  tip_angular_velocity = (w3 + t1 * tip_time_derivative(t2, {}) - t2 * tip_time_derivative(t1, {})).expand();
  // Partial velocities: the field rates hold the speeds through the mode factors at L
  // (sdot = sum phi1_i q1dot_i, s'dot with phi1_i', u2dot, u2dot' likewise, Fd = sum F_k q2dot_k).
  auto partial = [&](const ex& e, int r) {
    ex d = e.diff(ex_to<symbol>(speeds[r]));
    if (r < m) {
      d += e.diff(p.sd) * p.phi1[0][r] + e.diff(tip_s1d) * p.phi1[1][r];
    } else if (r < m + nb) {
      const int k = r - m;
      d += e.diff(p.u2d) * p.phi2[0][k] + e.diff(p.wd) * p.phi2[1][k] + e.diff(p.Fd) * p.Fk[k];
    }
    return d.expand();
  };
  for (int r = 0; r < n; ++r) {
    tip_partial_a1[r] = partial(tip_velocity_a1, r);
    tip_partial_a2[r] = partial(tip_velocity_a2, r);
    tip_partial_w[r] = partial(tip_angular_velocity, r);
  }
  const symbol sdd("sddC"), s1dd("s1ddC"), u2dd("u2ddC"), wdd("wddC"), Fdd("FddC");
  const std::vector<std::pair<ex, ex>> second = {
      {p.sd, sdd}, {tip_s1d, s1dd}, {p.u2d, u2dd}, {p.wd, wdd}, {p.Fd, Fdd}};
  const ex acc1 = (tip_time_derivative(tip_velocity_a1, second) - w3 * tip_velocity_a2).expand();
  const ex acc2 = (tip_time_derivative(tip_velocity_a2, second) + w3 * tip_velocity_a1).expand();
  const ex alpha = tip_time_derivative(tip_angular_velocity, second);
  GiNaC::exmap rest{{v1d, 0}, {v2d, 0}, {w3d, 0}, {sdd, 0}, {s1dd, 0}, {u2dd, 0}, {wdd, 0}, {Fdd, p.G}};
  const ex rem1 = acc1.subs(rest).expand(), rem2 = acc2.subs(rest).expand(), remw = alpha.subs(rest).expand();
  // Kane's structure, checked: a_C = sum_s v_C,s udot_s + a_rem,C and alpha_C likewise.
  ex sum_sdd = 0, sum_s1dd = 0, sum_u2dd = 0, sum_wdd = 0, sum_Fdd = p.G;
  for (int i = 0; i < m; ++i) {
    sum_sdd += p.phi1[0][i] * q1dd[i];
    sum_s1dd += p.phi1[1][i] * q1dd[i];
  }
  for (int k = 0; k < nb; ++k) {
    sum_u2dd += p.phi2[0][k] * q2dd[k];
    sum_wdd += p.phi2[1][k] * q2dd[k];
    sum_Fdd += p.Fk[k] * q2dd[k];
  }
  GiNaC::exmap full{{sdd, sum_sdd}, {s1dd, sum_s1dd}, {u2dd, sum_u2dd}, {wdd, sum_wdd}, {Fdd, sum_Fdd}};
  ex check1 = acc1.subs(full) - rem1, check2 = acc2.subs(full) - rem2, checkw = alpha.subs(full) - remw;
  for (int s = 0; s < n; ++s) {
    check1 -= tip_partial_a1[s] * accelerations[s];
    check2 -= tip_partial_a2[s] * accelerations[s];
    checkw -= tip_partial_w[s] * accelerations[s];
  }
  if (!check1.expand().is_zero() || !check2.expand().is_zero() || !checkw.expand().is_zero())
    throw StructureError("field model tip body", "a_C is not sum_s v_C,s udot_s + a_rem,C");
  for (int r = 0; r < n; ++r) {
    for (int s = 0; s < n; ++s)
      tip_mass[r][s] =
          (m_tip * (tip_partial_a1[r] * tip_partial_a1[s] + tip_partial_a2[r] * tip_partial_a2[s]) +
           J_tip * tip_partial_w[r] * tip_partial_w[s])
              .expand();
    tip_force[r] =
        (-m_tip * ((rem1 - gravity_a1) * tip_partial_a1[r] + (rem2 - gravity_a2) * tip_partial_a2[r]) -
         J_tip * remw * tip_partial_w[r])
            .expand();
  }
  const ex& c1 = tip_velocity_a1;
  const ex& c2 = tip_velocity_a2;
  tip_kinetic_energy = (m_tip / 2 * (c1 * c1 + c2 * c2) + J_tip / 2 * pow(tip_angular_velocity, 2)).expand();
  tip_momentum_a1 = (m_tip * c1).expand();
  tip_momentum_a2 = (m_tip * c2).expand();
  tip_angular_momentum =
      (m_tip * (tip_position_a1 * c2 - tip_position_a2 * c1) + J_tip * tip_angular_velocity)
          .expand();  // about O
  if (spec_.loads.gravity)
    tip_potential =
        (-m_tip * (gx * xs + gy * ys + gravity_a1 * tip_position_a1 + gravity_a2 * tip_position_a2)).expand();
}

// A distributed load (issue 27): its generalized active forces are the virtual power of the
// load, F_r = int_dD0^dD1 D . v_P,r dx, with v_P,r the node's exact partial velocities (through
// F_k for the bending speeds, x + s - F and u2 for w3): the density D . v_P,r at a point of the
// span, nothing truncated. D's n1, n2 parts are resolved by theta; a1, a2 turn with A.
void FieldDerivation::derive_distributed() {
  distributed_density.assign(n_, 0);
  if (!spec_.loads.distributed) return;
  const ex D1 = Da1 + Dn1 * cos(theta) + Dn2 * sin(theta);
  const ex D2 = Da2 - Dn1 * sin(theta) + Dn2 * cos(theta);
  for (int r = 0; r < n_; ++r)
    distributed_density[r] = (D1 * partial_velocity_a1[r] + D2 * partial_velocity_a2[r]).expand();
}

}  // namespace flexkane::gen
