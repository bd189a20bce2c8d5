// Checks of a history that both modal families (the paper's variants and the field models) are
// put to: the rigid limit and the conservation laws once the loads have ended.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "flexkane/result.hpp"

namespace flexkane_test {

// The rigid limit: a free beam of length 10 m, at rest, spun by a constant torque T at its left
// end about its centre (the centre of mass stays at (5, 0) m), turns by theta = T t^2 / (2 I)
// with I its moment of inertia about the centre.

// Largest deviation of a history from that rigid motion: (rotation angle in rad, left-end
// position in m), the left end O = (5, 0) - (L/2)(cos theta, sin theta) with L/2 = 5 m.
inline std::pair<double, double> deviation_from_rigid_spin(const flexkane::History& h, double T, double I) {
  double dev_theta = 0, dev_pos = 0;
  const std::size_t ct = h.column("t"), cx = h.column("x_left"), cy = h.column("y_left"), cth = h.column("theta");
  for (const auto& row : h.rows) {
    const double t = row[ct], theta = 0.5 * T / I * t * t;
    dev_theta = std::max(dev_theta, std::abs(row[cth] - theta));
    dev_pos = std::max(dev_pos, std::hypot(row[cx] - (5.0 - 5.0 * std::cos(row[cth])), row[cy] + 5.0 * std::sin(row[cth])));
  }
  return {dev_theta, dev_pos};
}

// Largest drift, over the samples from t_from on, of the two linear momenta (N s, frame N), the
// angular momentum (N m s) and the energy (kinetic + strain, J), from their values at the first
// of those samples; relative = divided by max(1, |first value|).
inline std::vector<double> drift_of_conserved(const flexkane::History& h, double t_from, bool relative) {
  std::vector<double> d(4, 0.0), ref(4, 0.0);
  bool first = true;
  const std::size_t ct = h.column("t"), cp1 = h.column("momentum_n1"), cp2 = h.column("momentum_n2"),
                    ch = h.column("angular_momentum"), ck = h.column("kinetic_energy"), cs = h.column("strain_energy");
  for (const auto& row : h.rows) {
    if (row[ct] < t_from) continue;
    const double v[4] = {row[cp1], row[cp2], row[ch], row[ck] + row[cs]};
    for (int i = 0; i < 4; ++i) {
      if (first) ref[i] = v[i];
      d[i] = std::max(d[i], std::abs(v[i] - ref[i]) / (relative ? std::max(1.0, std::abs(ref[i])) : 1.0));
    }
    first = false;
  }
  return d;
}

}  // namespace flexkane_test
