#include "flexkane/generator/field_jacobian.hpp"

#include <utility>

#include "flexkane/generator/errors.hpp"

namespace flexkane::gen {

using namespace GiNaC;

namespace {

using Rates = std::vector<std::pair<symbol, ex>>;  // (field value or variable, its derivative)

int packed(int j, int k) { return j <= k ? k * (k + 1) / 2 + j : j * (j + 1) / 2 + k; }

std::vector<symbol> named(const std::string& base, int count) {
  std::vector<symbol> v;
  for (int i = 0; i < count; ++i) v.emplace_back(base + std::to_string(i));
  return v;
}

// Damping (issue 27): the strains' rates the dissipation density reads, by the speeds
// (d sdot'/d q1dot_i = phi1_i', d sdot''/d q1dot_i = phi1_i'', d u2dot''/d q2dot_k = phi2_k'';
// u2dot' is the node's wd, already in the list).
void add_damping_rates(const FieldDerivation& d, int j, Rates& r) {
  const PointSymbols& P = d.node;
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
  if (j >= n && j - n < m) {
    r.insert(r.end(), {{d.s1d, P.phi1[1][j - n]}, {d.s2d, P.phi1[2][j - n]}});
  } else if (j >= n + m && j - n < m + nb) {
    r.emplace_back(d.w2d, P.phi2[2][j - n - m]);
  }
}

// d/dx_j of a node's field values, x = (q, u), j < 2n: the node table's mode factors, F_k,
// H, HU and G's derivatives; and the variable itself (theta, v1, v2, w3 appear as themselves).
Rates node_rates(const FieldDerivation& d, const FieldJacobian& J, const std::vector<symbol>& HU, int j) {
  const PointSymbols& P = d.node;
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
  Rates r;
  r.emplace_back(ex_to<symbol>(j < n ? d.coordinates[j] : d.speeds[j - n]), 1);
  if (j < m) {
    r.insert(r.end(), {{P.s, P.phi1[0][j]}, {P.s1, P.phi1[1][j]}, {P.s2, P.phi1[2][j]}});
  } else if (j < m + nb) {
    const int k = j - m;
    r.insert(
        r.end(),
        {{P.u2, P.phi2[0][k]}, {P.w, P.phi2[1][k]}, {P.w2, P.phi2[2][k]}, {P.F, P.Fk[k]}, {P.Fd, HU[k]}});
    r.emplace_back(P.G, J.tabulated_pairs ? ex(0) : ex(J.GQ[k]));
    for (int l = 0; l < nb; ++l) r.emplace_back(P.Fk[l], J.H[packed(k, l)]);
  } else if (j >= n && j - n < m) {
    r.emplace_back(P.sd, P.phi1[0][j - n]);
  } else if (j >= n + m && j - n < m + nb) {
    const int k = j - n - m;
    r.insert(r.end(), {{P.u2d, P.phi2[0][k]}, {P.wd, P.phi2[1][k]}, {P.Fd, P.Fk[k]}});
    r.emplace_back(P.G, J.tabulated_pairs ? ex(2 * HU[k]) : ex(J.GU[k]));
  }
  if (d.spec().damping) add_damping_rates(d, j, r);
  return r;
}

// The same for the loads' points: the torque's section at dT and the force's point at dR.
Rates load_rates(const FieldDerivation& d, const FieldJacobian& J, int j) {
  const PointSymbols &T = d.torque_point, &R = d.force_point;
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
  Rates r;
  r.emplace_back(ex_to<symbol>(j < n ? d.coordinates[j] : d.speeds[j - n]), 1);
  if (j < m) {
    r.insert(r.end(), {{T.s1, T.phi1[1][j]}, {R.s, R.phi1[0][j]}});
  } else if (j < m + nb) {
    const int k = j - m;
    r.insert(r.end(), {{T.w, T.phi2[1][k]}, {R.u2, R.phi2[0][k]}, {R.F, R.Fk[k]}});
    for (int l = 0; l < nb; ++l) r.emplace_back(R.Fk[l], J.HR[packed(k, l)]);
  }
  return r;
}

// sum over the rates of d e / d(field value) * its rate, through the point's auxiliary symbols.
ex chain(const FieldDerivation& d, const ex& e, const PointSymbols& p, const Rates& rates) {
  ex r = 0;
  for (const auto& [z, rate] : rates)
    if (!rate.is_zero()) r += d.field_derivative(e, p, z) * rate;
  return r.expand();
}

// The symbols a rate list differentiates by, each once, in the list's order.
std::vector<symbol> bases(const std::vector<Rates>& lists) {
  std::vector<symbol> out;
  for (const Rates& rs : lists)
    for (const auto& [z, rate] : rs) {
      bool seen = false;
      for (const symbol& s : out) seen = seen || s == z;
      if (!seen) out.push_back(z);
    }
  return out;
}

// M = int rho V^T V with V the partial velocities' measure numbers (a1, a2 rows): checked, so
// that D = d(M a)/dq may use B = V a (a new inertia term must extend the rows here).
void check_mass_is_a_product(const FieldDerivation& d) {
  const int n = d.n();
  for (int r = 0; r < n; ++r)
    for (int s = 0; s < n; ++s) {
      const ex v = d.rho * (d.partial_velocity_a1[r] * d.partial_velocity_a1[s] +
                            d.partial_velocity_a2[r] * d.partial_velocity_a2[s]);
      if (!(d.mass_density[r][s] - v).expand().is_zero())
        throw StructureError("field model mass Jacobian",
                             "M's density is not rho V^T V with V the partial velocities");
    }
}

// What the stages hand on: the rates by each variable, the field values differentiated by, the
// node's intermediates with their partials and totals, B = V a and its derivatives.
struct Work {
  std::vector<symbol> HU, B;
  ex B1, B2;
  std::vector<Rates> rates;
  std::vector<symbol> Z;
  std::vector<std::pair<symbol, ex>> intermediates;
  std::vector<std::vector<ex>> partial, total, dB;
};

// Stage 1: HU, B = V a, and the intermediates' partials by each field value.
void stage_one(const FieldDerivation& d, FieldJacobian& J, Work& w) {
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
  w.HU = named("HU", nb);
  w.B = named("B", 2);
  for (int k = 0; k < nb; ++k) {
    ex v = 0;
    for (int l = 0; l < nb; ++l) v += J.H[packed(k, l)] * d.q2d[l];
    J.first.push_back({"HU", k, w.HU[k], v.expand()});
  }
  w.B1 = w.B2 = 0;
  for (int s = 0; s < n; ++s) {
    w.B1 += d.partial_velocity_a1[s] * J.a[s];
    w.B2 += d.partial_velocity_a2[s] * J.a[s];
  }
  J.first.push_back({"B", 0, w.B[0], w.B1.expand()});
  J.first.push_back({"B", 1, w.B[1], w.B2.expand()});
  for (int j = 0; j < 2 * n; ++j) w.rates.push_back(node_rates(d, J, w.HU, j));
  w.Z = bases(w.rates);
  w.intermediates = {{d.A1, d.remainder_a1}, {d.A2, d.remainder_a2}};
  if (m > 0)
    w.intermediates.insert(w.intermediates.end(),
                           {{d.E_s1, d.energy_gradient[0]}, {d.E_s2, d.energy_gradient[1]}});
  w.intermediates.insert(w.intermediates.end(),
                         {{d.E_w, d.energy_gradient[2]}, {d.E_w2, d.energy_gradient[3]}});
  int count = 0;
  w.partial.assign(w.intermediates.size(), std::vector<ex>(w.Z.size(), 0));
  for (std::size_t i = 0; i < w.intermediates.size(); ++i)
    for (std::size_t z = 0; z < w.Z.size(); ++z) {
      const ex v = d.field_derivative(w.intermediates[i].second, d.node, w.Z[z]);
      if (v.is_zero()) continue;
      const symbol s("p" + w.intermediates[i].first.get_name() + "_" + w.Z[z].get_name());
      J.first.push_back({"jp", count++, s, v});
      w.partial[i][z] = s;
    }
}

// Stage 2: the intermediates' and B's total derivatives by each coordinate and speed.
void stage_two(const FieldDerivation& d, FieldJacobian& J, Work& w) {
  const int n = d.n();
  w.total.assign(w.intermediates.size(), std::vector<ex>(2 * n, 0));
  w.dB.assign(2, std::vector<ex>(n, 0));
  int count = 0;
  for (std::size_t i = 0; i < w.intermediates.size(); ++i)
    for (int j = 0; j < 2 * n; ++j) {
      ex v = 0;
      for (const auto& [zs, rate] : w.rates[j])
        for (std::size_t z = 0; z < w.Z.size(); ++z)
          if (w.Z[z] == zs) v += w.partial[i][z] * rate;
      v = v.expand();
      if (v.is_zero()) continue;
      const symbol s("d" + w.intermediates[i].first.get_name() + "_" + std::to_string(j));
      J.second.push_back({"jd", count++, s, v});
      w.total[i][j] = s;
    }
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < n; ++k) {
      const ex v = chain(d, c == 0 ? w.B1 : w.B2, d.node, w.rates[k]);
      if (v.is_zero()) continue;
      const symbol s("dB" + std::to_string(c) + "_" + std::to_string(k));
      J.second.push_back({"jd", count++, s, v});
      w.dB[c][k] = s;
    }
}

// The loads' part of d f_r / d x_j, at the torque's and the force's points.
ex load_derivative(const FieldDerivation& d, const ex& active_force, const Rates& lr) {
  ex l = 0;
  for (const auto& [z, rate] : lr) {
    bool at_force = z == d.force_point.s || z == d.force_point.u2 || z == d.force_point.F;
    for (const symbol& f : d.force_point.Fk) at_force = at_force || z == f;
    l += d.field_derivative(active_force, at_force ? d.force_point : d.torque_point, z) * rate;
  }
  return l.expand();
}

// Stage 3: the rows of f and of M a, and the loads' part.
void stage_three(const FieldDerivation& d, FieldJacobian& J, Work& w) {
  const int n = d.n();
  J.forcing.assign(n, std::vector<ex>(2 * n, 0));
  J.mass.assign(n, std::vector<ex>(n, 0));
  J.loads.assign(n, std::vector<ex>(2 * n, 0));
  for (int r = 0; r < n; ++r) {
    const ex e = (d.inertia_force_density[r] + d.elastic_force_density[r]).expand();
    const ex Ma = (d.rho * (d.partial_velocity_a1[r] * w.B[0] + d.partial_velocity_a2[r] * w.B[1])).expand();
    for (int j = 0; j < 2 * n; ++j) {
      ex v = chain(d, e, d.node, w.rates[j]);
      for (std::size_t i = 0; i < w.intermediates.size(); ++i)
        v += e.diff(w.intermediates[i].first) * w.total[i][j];
      J.forcing[r][j] = v.expand();
      if (j < n)
        J.mass[r][j] =
            (chain(d, Ma, d.node, w.rates[j]) + Ma.diff(w.B[0]) * w.dB[0][j] + Ma.diff(w.B[1]) * w.dB[1][j])
                .expand();
      J.loads[r][j] = load_derivative(d, d.active_force[r], load_rates(d, J, j));
    }
  }
}

// The tip point's field values differentiated by x_j (j < 2n): the mode factors at L, F_k, H at
// L (HC), HU = H q2dot, G's derivatives (the quadratic law's: 0 and 2 HU), the variable itself.
Rates tip_rates(const FieldDerivation& d, const FieldJacobian& J, const std::vector<ex>& HU, int j) {
  const PointSymbols& C = d.tip_point;
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
  Rates r;
  r.emplace_back(ex_to<symbol>(j < n ? d.coordinates[j] : d.speeds[j - n]), 1);
  if (j < m) {
    r.insert(r.end(), {{C.s, C.phi1[0][j]}, {C.s1, C.phi1[1][j]}});
  } else if (j < m + nb) {
    const int k = j - m;
    r.insert(r.end(), {{C.u2, C.phi2[0][k]}, {C.w, C.phi2[1][k]}, {C.F, C.Fk[k]}, {C.Fd, HU[k]}});
    r.emplace_back(C.G, J.tabulated_pairs ? ex(0) : ex(J.GQC[k]));
    for (int l = 0; l < nb; ++l) r.emplace_back(C.Fk[l], J.HC[packed(k, l)]);
  } else if (j >= n && j - n < m) {
    r.insert(r.end(), {{C.sd, C.phi1[0][j - n]}, {d.tip_s1d, C.phi1[1][j - n]}});
  } else if (j >= n + m && j - n < m + nb) {
    const int k = j - n - m;
    r.insert(r.end(), {{C.u2d, C.phi2[0][k]}, {C.wd, C.phi2[1][k]}, {C.Fd, C.Fk[k]}});
    r.emplace_back(C.G, J.tabulated_pairs ? ex(2 * HU[k]) : ex(J.GUC[k]));
  }
  return r;
}

// The tip body's part of the Jacobians (issue 27): the partials of each row of its force by the
// field values at L, once, as stage locals; the rows by the chain rule through tip_rates. For
// D = d(M_tip a)/dq, M_tip = m V_C^T V_C + J w_C^T w_C (derive_tip forms it so), B_C = (V_C a,
// w_C a) and its partials are locals: d(M_tip a)_r = m (dV_r . B + V_r . dB) + J (dw_r B_w + w_r dB_w).
void tip_part(const FieldDerivation& d, FieldJacobian& J) {
  const int n = d.n(), nb = d.spec().n_bending;
  J.tip_forcing.assign(n, std::vector<ex>(2 * n, 0));
  J.tip_mass.assign(n, std::vector<ex>(n, 0));
  if (!d.spec().tip) return;
  const PointSymbols& C = d.tip_point;
  std::vector<ex> HU(nb);
  for (int k = 0; k < nb; ++k) {
    ex v = 0;
    for (int l = 0; l < nb; ++l) v += J.HC[packed(k, l)] * d.q2d[l];
    HU[k] = v;
  }
  std::vector<Rates> rates;
  for (int j = 0; j < 2 * n; ++j) rates.push_back(tip_rates(d, J, HU, j));
  const std::vector<symbol> Z = bases(rates);
  int count = 0;
  for (int r = 0; r < n; ++r) {
    std::vector<ex> partial(Z.size(), 0);
    for (std::size_t z = 0; z < Z.size(); ++z) {
      const ex v = d.field_derivative(d.tip_force[r], C, Z[z]);
      if (v.is_zero()) continue;
      const symbol s("tfC" + std::to_string(r) + "_" + Z[z].get_name());
      J.tip_forcing_first.push_back({"jtC", count++, s, v});
      partial[z] = s;
    }
    for (int j = 0; j < 2 * n; ++j) {
      ex v = 0;
      for (const auto& [zs, rate] : rates[j])
        for (std::size_t z = 0; z < Z.size(); ++z)
          if (Z[z] == zs) v += partial[z] * rate;
      J.tip_forcing[r][j] = v.expand();
    }
  }
  // M_tip's structure, checked, so that B_C may stand for V_C a.
  for (int r = 0; r < n; ++r)
    for (int s = 0; s < n; ++s) {
      const ex v =
          d.m_tip * (d.tip_partial_a1[r] * d.tip_partial_a1[s] + d.tip_partial_a2[r] * d.tip_partial_a2[s]) +
          d.J_tip * d.tip_partial_w[r] * d.tip_partial_w[s];
      if (!(d.tip_mass[r][s] - v).expand().is_zero())
        throw StructureError("field model tip Jacobian", "M_tip is not m V_C^T V_C + J w_C^T w_C");
    }
  const std::vector<symbol> B = named("BC", 3);
  ex Bv[3] = {0, 0, 0};
  for (int s = 0; s < n; ++s) {
    Bv[0] += d.tip_partial_a1[s] * J.a[s];
    Bv[1] += d.tip_partial_a2[s] * J.a[s];
    Bv[2] += d.tip_partial_w[s] * J.a[s];
  }
  count = 0;
  for (int c = 0; c < 3; ++c) J.tip_mass_first.push_back({"jmC", count++, B[c], Bv[c].expand()});
  std::vector<std::vector<ex>> dB(3, std::vector<ex>(Z.size(), 0));
  for (int c = 0; c < 3; ++c)
    for (std::size_t z = 0; z < Z.size(); ++z) {
      const ex v = d.field_derivative(Bv[c].expand(), C, Z[z]);
      if (v.is_zero()) continue;
      const symbol s("dBC" + std::to_string(c) + "_" + Z[z].get_name());
      J.tip_mass_first.push_back({"jmC", count++, s, v});
      dB[c][z] = s;
    }
  for (int r = 0; r < n; ++r) {
    const ex Ma = d.m_tip * (d.tip_partial_a1[r] * B[0] + d.tip_partial_a2[r] * B[1]) +
                  d.J_tip * d.tip_partial_w[r] * B[2];
    const ex V[3] = {d.m_tip * d.tip_partial_a1[r], d.m_tip * d.tip_partial_a2[r],
                     d.J_tip * d.tip_partial_w[r]};
    std::vector<ex> dMa(Z.size());
    for (std::size_t z = 0; z < Z.size(); ++z)
      dMa[z] = d.field_derivative(Ma, C, Z[z]) + V[0] * dB[0][z] + V[1] * dB[1][z] + V[2] * dB[2][z];
    for (int k = 0; k < n; ++k) {
      ex v = 0;
      for (const auto& [zs, rate] : rates[k])
        for (std::size_t z = 0; z < Z.size(); ++z)
          if (Z[z] == zs) v += dMa[z] * rate;
      J.tip_mass[r][k] = v.expand();
    }
  }
}

}  // namespace

FieldJacobian::FieldJacobian(const FieldDerivation& d) {
  const PointSymbols& P = d.node;
  const int n = d.n(), nb = d.spec().n_bending, pairs = nb * (nb + 1) / 2;
  tabulated_pairs = d.spec().foreshortening == Foreshortening::quadratic;
  a = named("a", n);
  H = named("H", pairs);
  HR = named("HR", pairs);
  GQ = named("GQ", nb);
  GU = named("GU", nb);
  foreshortening_curvature = d.field_derivative(d.foreshortening_slope, P, P.w);
  rate_slope = d.field_derivative(d.foreshortening_rate, P, P.w);
  rate_speed = d.field_derivative(d.foreshortening_rate, P, P.wd);

  check_mass_is_a_product(d);
  Work w;
  stage_one(d, *this, w);
  stage_two(d, *this, w);
  stage_three(d, *this, w);
  // The distributed load's density D . v_P,r, a function of the node's field values and theta:
  // its derivatives through the same rates (H at the load rule's nodes).
  distributed.assign(n, std::vector<ex>(2 * n, 0));
  if (d.spec().loads.distributed)
    for (int r = 0; r < n; ++r)
      for (int j = 0; j < 2 * n; ++j) distributed[r][j] = chain(d, d.distributed_density[r], P, w.rates[j]);
  HC = named("HC", pairs);
  GQC = named("GQC", nb);
  GUC = named("GUC", nb);
  tip_part(d, *this);
}

}  // namespace flexkane::gen
