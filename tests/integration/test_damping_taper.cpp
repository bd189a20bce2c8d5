// Damping and taper together (issue 27; docs/damping.md, docs/tapered.md): the blade of
// scenes/tapered_blade_spinup.toml clamped at rest, pushed at its tip by a short lateral pulse,
// then ringing freely.
// - Modal ratios: with one bending coordinate the clamped model is one oscillator, whose
//   logarithmic decrement is the ratio exactly when the dashpot is 2 zeta sqrt(K_11 M_11) with the
//   tapered beam's K_11 = int EI(x) phi2_1''^2 (bending_stiffness); the root's EI would give
//   another ratio.
// - Kelvin-Voigt: the damping matrix is eta K with the tapered K, so the first mode decays with
//   zeta_1 = eta omega_1 / 2, omega_1 the tapered cantilever's frequency (5.2735 rad/s, the
//   shooting solution of docs/tapered.md); the FE (its Kelvin-Voigt with EA(x), EI(x) at its
//   quadrature points) decays alike and follows the same tip history.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

// The tapered blade (scenes/tapered_blade_spinup.toml's [beam]) held at rest, a 2 N tip pulse.
std::string clamped_blade(const std::string& method, int stretch, int bending, const std::string& damping,
                          double t_end) {
  return R"(
[beam]
rho = { s = [0.0, 10.0], value = [1.62, 0.81] }
E = 70.0e9
S = { s = [0.0, 10.0], value = [6.0e-4, 3.0e-4] }
I = { s = [0.0, 5.0, 10.0], value = [4.0e-7, 2.0e-7, 5.0e-8] }
L = 10.0
)" + damping +
         R"(
[model]
method = ")" +
         method + R"("
stretch = )" +
         std::to_string(stretch) + R"(
bending = )" +
         std::to_string(bending) + R"(
[motion]
type = "prescribed"
[motion.angular_velocity]
history = "constant"
value = 0.0
[loads.push]
type = "force"
direction = "a2"
at = 10.0
history = "smooth-trapezoid"
max = 2.0
rise = 0.2
duration = 0.4
[integrator]
rtol = 1.0e-10
atol = 1.0e-12
[output]
t_end = )" +
         std::to_string(t_end) + R"(
interval = 0.005
[fe]
elements = 16
time_step = 5.0e-4
)";
}

Scene scene_of(const std::string& text) { return flexkane::parse_scene(text, "damping_taper_test.toml", {}); }

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

// Peaks (local maxima, parabola through three samples) of x after t_from.
std::vector<std::pair<double, double>> peaks(const std::vector<double>& t, const std::vector<double>& x,
                                             double t_from) {
  std::vector<std::pair<double, double>> p;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    if (t[i] < t_from || !(x[i] > x[i - 1] && x[i] >= x[i + 1])) continue;
    const double a = 0.5 * (x[i - 1] - 2 * x[i] + x[i + 1]), b = 0.5 * (x[i + 1] - x[i - 1]);
    const double s = -b / (2 * a);
    p.emplace_back(t[i] + s * (t[i + 1] - t[i]), x[i] + b * s + a * s * s);
  }
  return p;
}

double log_decrement_ratio(const std::vector<std::pair<double, double>>& p) {
  const double delta = std::log(p.front().second / p.back().second) / double(p.size() - 1);
  return delta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + delta * delta);
}

const double kOmega1 = 5.273470106;  // rad/s, the blade's first clamped frequency (docs/tapered.md)

TEST(DampedTaper, OneBendingModeDecaysWithItsRatioFromTheTaperedStiffness) {
  const RunResult r = run(scene_of(clamped_blade("present", 1, 1, "[damping]\nratios = [0.02]", 8.0)));
  ASSERT_TRUE(r.ok) << r.reason;
  const auto p = peaks(column(r, "t"), column(r, "tip_lateral"), 1.0);
  ASSERT_GE(p.size(), 5u);
  EXPECT_NEAR(log_decrement_ratio(p) / 0.02, 1.0, 1e-3);
}

TEST(DampedTaper, KelvinVoigtDecaysWithTheTaperedFirstModeAndFollowsTheFe) {
  const double eta = 0.0076, zeta1 = eta * kOmega1 / 2;  // zeta_1 = 0.0200
  const std::string damping = "eta_EI = " + std::to_string(eta);
  const RunResult modal = run(scene_of(clamped_blade("present", 1, 5, damping, 10.0)));
  const RunResult fe = run(scene_of(clamped_blade("fe", 1, 3, damping, 10.0)));
  ASSERT_TRUE(modal.ok) << modal.reason;
  ASSERT_TRUE(fe.ok) << fe.reason;
  // After 3 s the higher modes (zeta 0.10 and 0.26) have died out.
  const auto pm = peaks(column(modal, "t"), column(modal, "tip_lateral"), 3.0);
  const auto pf = peaks(column(fe, "t"), column(fe, "tip_lateral"), 3.0);
  ASSERT_GE(pm.size(), 5u);
  ASSERT_GE(pf.size(), 5u);
  std::printf("zeta_1: modal %.6f, FE %.6f, eta omega_1 / 2 = %.6f\n", log_decrement_ratio(pm),
              log_decrement_ratio(pf), zeta1);
  EXPECT_NEAR(log_decrement_ratio(pm) / zeta1, 1.0, 2e-3);
  EXPECT_NEAR(log_decrement_ratio(pf) / zeta1, 1.0, 2e-3);
  const std::vector<double> a = column(fe, "tip_lateral"), b = column(modal, "tip_lateral");
  double diff = 0, peak = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    peak = std::max(peak, std::abs(a[i]));
  }
  std::printf("tip: max difference %.3g m of the FE's peak %.3g m\n", diff, peak);
  EXPECT_LT(diff, 0.01 * peak);
}

}  // namespace
