#include "flexkane/deformed_shape.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "flexkane/model_id.hpp"

namespace flexkane {

std::vector<std::pair<double, double>> deformed_shape(const ModeFamily& family, const fk_model_info& info,
                                                      const std::vector<double>& y, double L, int points) {
  const int n = info.n, ns = info.n_stretch, nb = info.n_bending;
  const bool coupled = std::string(info.variant) != "classical";
  // The foreshortening law: Eq. 10's u2'^2/2, or the nonlinear model's exact 1 - sqrt(1 - u2'^2).
  const bool exact = parse_variant(info.variant) == Variant::nonlinear;
  auto law = [exact](double w) { return exact ? 1 - std::sqrt(std::max(0.0, 1 - w * w)) : 0.5 * w * w; };
  const double theta = y[n - 1], c = std::cos(theta), s = std::sin(theta);
  std::vector<std::pair<double, double>> out;
  double shortening = 0, prev_slope2 = 0, prev_x = 0;
  for (int k = 0; k < points; ++k) {
    const double x = L * k / (points - 1);
    double u2 = 0, du2 = 0, stretch = 0;
    for (int i = 0; i < nb; ++i) {
      u2 += family.value(2, i + 1, 0, x, L) * y[ns + i];
      du2 += family.value(2, i + 1, 1, x, L) * y[ns + i];
    }
    for (int i = 0; i < ns; ++i) stretch += family.value(1, i + 1, 0, x, L) * y[i];
    // int_0^x f(u2') by the trapezoid rule along the stations.
    if (k > 0) shortening += 0.5 * (prev_slope2 + law(du2)) * (x - prev_x);
    prev_slope2 = law(du2);
    prev_x = x;
    const double u1 = stretch - (coupled ? shortening : 0.0);
    const double a = x + u1;
    out.emplace_back(y[n - 3] + a * c - u2 * s, y[n - 2] + a * s + u2 * c);
  }
  return out;
}

}  // namespace flexkane
