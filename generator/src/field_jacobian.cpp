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

}  // namespace

FieldJacobian::FieldJacobian(const FieldDerivation& d) {
  const PointSymbols& P = d.node;
  const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending, pairs = nb * (nb + 1) / 2;
  tabulated_pairs = d.spec().foreshortening == Foreshortening::quadratic;
  a = named("a", n);
  H = named("H", pairs);
  HR = named("HR", pairs);
  GQ = named("GQ", nb);
  GU = named("GU", nb);
  foreshortening_curvature = d.field_derivative(d.foreshortening_slope, P, P.w);
  rate_slope = d.field_derivative(d.foreshortening_rate, P, P.w);
  rate_speed = d.field_derivative(d.foreshortening_rate, P, P.wd);

  // M = int rho V^T V with V the partial velocities' measure numbers (a1, a2 rows): checked, so
  // that D = d(M a)/dq may use B = V a (a new inertia term must extend the rows here).
  for (int r = 0; r < n; ++r)
    for (int s = 0; s < n; ++s) {
      const ex v = d.rho * (d.partial_velocity_a1[r] * d.partial_velocity_a1[s] +
                            d.partial_velocity_a2[r] * d.partial_velocity_a2[s]);
      if (!(d.mass_density[r][s] - v).expand().is_zero())
        throw StructureError("field model mass Jacobian",
                             "M's density is not rho V^T V with V the partial velocities");
    }

  // Stage 1: HU, B = V a, and the intermediates' partials by each field value.
  std::vector<symbol> HU = named("HU", nb), B = named("B", 2);
  for (int k = 0; k < nb; ++k) {
    ex v = 0;
    for (int l = 0; l < nb; ++l) v += H[packed(k, l)] * d.q2d[l];
    first.push_back({"HU", k, HU[k], v.expand()});
  }
  ex B1 = 0, B2 = 0;
  for (int s = 0; s < n; ++s) {
    B1 += d.partial_velocity_a1[s] * a[s];
    B2 += d.partial_velocity_a2[s] * a[s];
  }
  first.push_back({"B", 0, B[0], B1.expand()});
  first.push_back({"B", 1, B[1], B2.expand()});
  std::vector<Rates> rates;
  for (int j = 0; j < 2 * n; ++j) rates.push_back(node_rates(d, *this, HU, j));
  const std::vector<symbol> Z = bases(rates);
  std::vector<std::pair<symbol, ex>> intermediates = {{d.A1, d.remainder_a1}, {d.A2, d.remainder_a2}};
  if (m > 0)
    intermediates.insert(intermediates.end(),
                         {{d.E_s1, d.energy_gradient[0]}, {d.E_s2, d.energy_gradient[1]}});
  intermediates.insert(intermediates.end(), {{d.E_w, d.energy_gradient[2]}, {d.E_w2, d.energy_gradient[3]}});
  int count = 0;
  std::vector<std::vector<ex>> partial(intermediates.size(), std::vector<ex>(Z.size(), 0));
  for (std::size_t i = 0; i < intermediates.size(); ++i)
    for (std::size_t z = 0; z < Z.size(); ++z) {
      const ex v = d.field_derivative(intermediates[i].second, P, Z[z]);
      if (v.is_zero()) continue;
      const symbol s("p" + intermediates[i].first.get_name() + "_" + Z[z].get_name());
      first.push_back({"jp", count++, s, v});
      partial[i][z] = s;
    }

  // Stage 2: the intermediates' and B's total derivatives by each coordinate and speed.
  std::vector<std::vector<ex>> total(intermediates.size(), std::vector<ex>(2 * n, 0));
  std::vector<std::vector<ex>> dB(2, std::vector<ex>(n, 0));
  count = 0;
  for (std::size_t i = 0; i < intermediates.size(); ++i)
    for (int j = 0; j < 2 * n; ++j) {
      ex v = 0;
      for (const auto& [zs, rate] : rates[j])
        for (std::size_t z = 0; z < Z.size(); ++z)
          if (Z[z] == zs) v += partial[i][z] * rate;
      v = v.expand();
      if (v.is_zero()) continue;
      const symbol s("d" + intermediates[i].first.get_name() + "_" + std::to_string(j));
      second.push_back({"jd", count++, s, v});
      total[i][j] = s;
    }
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < n; ++k) {
      const ex v = chain(d, c == 0 ? B1 : B2, P, rates[k]);
      if (v.is_zero()) continue;
      const symbol s("dB" + std::to_string(c) + "_" + std::to_string(k));
      second.push_back({"jd", count++, s, v});
      dB[c][k] = s;
    }

  // Stage 3: the rows of f and of M a.
  forcing.assign(n, std::vector<ex>(2 * n, 0));
  mass.assign(n, std::vector<ex>(n, 0));
  loads.assign(n, std::vector<ex>(2 * n, 0));
  for (int r = 0; r < n; ++r) {
    const ex e = (d.inertia_force_density[r] + d.elastic_force_density[r]).expand();
    const ex Ma = (d.rho * (d.partial_velocity_a1[r] * B[0] + d.partial_velocity_a2[r] * B[1])).expand();
    for (int j = 0; j < 2 * n; ++j) {
      ex v = chain(d, e, P, rates[j]);
      for (std::size_t i = 0; i < intermediates.size(); ++i)
        v += e.diff(intermediates[i].first) * total[i][j];
      forcing[r][j] = v.expand();
      if (j < n)
        mass[r][j] =
            (chain(d, Ma, P, rates[j]) + Ma.diff(B[0]) * dB[0][j] + Ma.diff(B[1]) * dB[1][j]).expand();
      const Rates lr = load_rates(d, *this, j);
      ex l = 0;
      for (const auto& [z, rate] : lr) {
        const bool at_force = z == d.force_point.s || z == d.force_point.u2 || z == d.force_point.F;
        bool force_slope = false;
        for (const symbol& f : d.force_point.Fk) force_slope = force_slope || z == f;
        l += d.field_derivative(d.active_force[r], at_force || force_slope ? d.force_point : d.torque_point,
                                z) *
             rate;
      }
      loads[r][j] = l.expand();
    }
  }
}

}  // namespace flexkane::gen
