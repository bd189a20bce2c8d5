// The rigid limit both modal families are checked against: a free beam of length 10 m, at rest,
// spun by a constant torque T at its left end about its centre (the centre of mass stays at
// (5, 0) m), turns by theta = T t^2 / (2 I) with I its moment of inertia about the centre.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "flexkane/result.hpp"

namespace flexkane_test {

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

}  // namespace flexkane_test
