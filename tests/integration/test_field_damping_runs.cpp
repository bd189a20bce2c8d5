// Damping in the field models, whole runs (issue 27, docs/damping.md "The field models"):
// - the shipped damped slew (scenes/hub_slew_damped.toml, its hub and tip mass), consistent and
//   nonlinear against the FE's Kelvin-Voigt;
// - the large-deflection pendulum (scenes/flexible_pendulum_stiff.toml) with eta_EI = 0.02 s:
//   the nonlinear model's Kelvin-Voigt in the FE's own measures follows the FE and dissipates
//   the same energy, where the damping moves the tip by centimetres;
// - a clamped beam's ring-down with modal ratios decays with the first mode's ratio (the dashpot
//   2 zeta sqrt(K_11 M0_11) from the field model's own M at rest).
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

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

Scene shipped(const std::string& name) {
  return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name);
}

double max_difference(const RunResult& a, const RunResult& b, const std::string& name,
                      double* peak = nullptr) {
  const std::vector<double> x = column(a, name), y = column(b, name);
  double diff = 0, p = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    diff = std::max(diff, std::abs(x[i] - y[i]));
    p = std::max(p, std::abs(y[i]));
  }
  if (peak) *peak = p;
  return diff;
}

// The tip's position in N from a history row (x_left, y_left, theta, tip_axial, tip_lateral).
std::vector<std::pair<double, double>> tip_path(const RunResult& r, double L) {
  const auto x = column(r, "x_left"), y = column(r, "y_left"), th = column(r, "theta"),
             ax = column(r, "tip_axial"), la = column(r, "tip_lateral");
  std::vector<std::pair<double, double>> p;
  for (std::size_t i = 0; i < x.size(); ++i)
    p.emplace_back(x[i] + (L + ax[i]) * std::cos(th[i]) - la[i] * std::sin(th[i]),
                   y[i] + (L + ax[i]) * std::sin(th[i]) + la[i] * std::cos(th[i]));
  return p;
}
double path_difference(const RunResult& a, const RunResult& b, double L) {
  const auto p = tip_path(a, L), q = tip_path(b, L);
  double d = 0;
  for (std::size_t i = 0; i < std::min(p.size(), q.size()); ++i)
    d = std::max(d, std::hypot(p[i].first - q[i].first, p[i].second - q[i].second));
  return d;
}

TEST(FieldDampedSlew, ConsistentAndNonlinearFollowTheFeAndRingDown) {
  Scene s = shipped("hub_slew_damped.toml");
  s.output.t_end = 3.0;
  Scene fe_scene = s;
  fe_scene.method = flexkane::Method::fe;
  const RunResult fe = run(fe_scene);
  ASSERT_TRUE(fe.ok) << fe.reason;
  for (const auto method : {flexkane::Method::consistent, flexkane::Method::nonlinear}) {
    Scene m = s;
    m.method = method;
    const RunResult r = run(m);
    ASSERT_TRUE(r.ok) << r.reason;
    double peak = 0;
    const double diff = max_difference(r, fe, "tip_lateral", &peak);
    std::printf("%s: tip within %.3g %% of the FE's peak %.4g m, theta within %.3g rad\n",
                flexkane::to_string(method).c_str(), 100 * diff / peak, peak, max_difference(r, fe, "theta"));
    EXPECT_LT(diff, 0.01 * peak);  // measured 0.2 % over 6 s
    const std::vector<double> t = column(r, "t"), E = column(r, "energy");
    double e2 = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] <= 2.0) e2 = E[i];
    EXPECT_LT(E.back(), 0.75 * e2);
  }
}

TEST(FieldDampedPendulum, NonlinearFollowsTheFeAndDissipatesTheSameEnergy) {
  Scene s = shipped("flexible_pendulum_stiff.toml");
  s.damping.eta_EI = 0.02;  // s: zeta_1 = 0.02 of the clamped strip's 2.25 rad/s mode
  Scene fe_scene = s, bare_fe = s;
  fe_scene.method = bare_fe.method = flexkane::Method::fe;
  bare_fe.damping = {};
  const RunResult nl = run(s), fe = run(fe_scene), fe0 = run(bare_fe);
  ASSERT_TRUE(nl.ok) << nl.reason;
  ASSERT_TRUE(fe.ok) << fe.reason;
  ASSERT_TRUE(fe0.ok) << fe0.reason;
  const double L = s.beam.L, path = path_difference(nl, fe, L), effect = path_difference(fe, fe0, L);
  const double lost_nl = column(nl, "energy").front() - column(nl, "energy").back();
  const double lost_fe = column(fe, "energy").front() - column(fe, "energy").back();
  std::printf(
      "tip path within %.3g m of the FE's (the damping moves it by %.3g m); energy lost %.6g J, FE %.6g J\n",
      path, effect, lost_nl, lost_fe);
  EXPECT_GT(effect, 0.03);                    // measured 0.060 m
  EXPECT_LT(path, 2e-3);                      // measured 0.43 mm (undamped: 1.5 mm)
  EXPECT_GT(lost_fe, 1.0);                    // of the 70 J of the swing
  EXPECT_NEAR(lost_nl / lost_fe, 1.0, 0.01);  // measured 0.34 %
}

// Problem 2's beam clamped at rest (a prescribed motion that holds the root), pushed at its tip by
// a smooth 3 s pulse, then ringing freely (as tests/integration/test_damping.cpp's clamped()).
std::string clamped(const std::string& method, const std::string& damping) {
  return R"(
[beam]
rho = 1.0
EA = 1.0e4
EI = 500.0
L = 10.0
)" + damping +
         R"(
[model]
method = ")" +
         method + R"("
stretch = 1
bending = 3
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
max = 0.5
rise = 1.0
duration = 3.0
[integrator]
rtol = 1.0e-10
atol = 1.0e-12
[output]
t_end = 60.0
interval = 0.01
)";
}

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

TEST(FieldDampedFreeVibration, DecaysWithTheFirstModesRatio) {
  const double omega1 = 1.8751040687 * 1.8751040687 * std::sqrt(500.0 / 1e4);
  struct Row {
    std::string method, damping;
    double zeta;
  };
  for (const Row& row : {Row{"nonlinear", "[damping]\nratios = [0.02, 0.3, 0.3]", 0.02},
                         Row{"consistent", "[damping]\nratios = [0.02, 0.3, 0.3]", 0.02},
                         Row{"nonlinear", "eta_EI = 0.05", 0.05 * omega1 / 2}}) {
    SCOPED_TRACE(row.method + ": " + row.damping);
    const RunResult r =
        run(flexkane::parse_scene(clamped(row.method, row.damping), "field_damping.toml", {}));
    ASSERT_TRUE(r.ok) << r.reason;
    const auto p = peaks(column(r, "t"), column(r, "tip_lateral"), 15.0);
    ASSERT_GE(p.size(), 5u);
    std::printf("%s, %s: zeta from the decrement %.6f (expected %.6f)\n", row.method.c_str(),
                row.damping.c_str(), log_decrement_ratio(p), row.zeta);
    EXPECT_NEAR(log_decrement_ratio(p) / row.zeta, 1.0, 2e-3);
  }
}

}  // namespace
