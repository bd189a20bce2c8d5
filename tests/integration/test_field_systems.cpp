// The field models (consistent, nonlinear; docs/field_models.md) with issue 27's systems
// (docs/systems.md): gravity on a pinned root and a rigid hub, in whole runs. Against physics --
// energy conserved under gravity, the rigid pendulum's period, a hub of infinite inertia is a
// clamped (driven) root -- and against the FE on the large-deflection flexible pendulum
// (scenes/flexible_pendulum_stiff.toml), where the nonlinear model follows the FE and the paper's
// truncated method does not.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;
using flexkane::max_tip_distance;

const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double max_deviation(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x - v.front()));
  return m;
}

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

Scene with_method(Scene s, const std::string& method) {
  s.method = flexkane::choice_named<flexkane::Method>(method);
  return s;
}

class FieldPendulum : public ::testing::TestWithParam<std::string> {};

// Released from horizontal, the large-deflection pendulum (the tip swings 0.47 m off the root
// section's axis) keeps E = T + U + V, gravity's potential included, to the integrator's
// tolerance: the field models' equations are Lagrange's for these energies (nothing truncated).
TEST_P(FieldPendulum, EnergyIsConservedUnderGravity) {
  const Scene s = with_method(flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml"), GetParam());
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> E = column(r, "energy"), K = column(r, "kinetic_energy");
  const double scale = max_abs(K);
  ASSERT_GT(scale, 50.0);  // 12 kg falling about 0.6 m
  EXPECT_GT(max_abs(column(r, "tip_lateral")), 0.3);
  // Measured 2e-9 J of 1e2 (nonlinear, rtol 1e-8).
  EXPECT_LT(max_deviation(E) / scale, 1e-7) << GetParam();
  EXPECT_LT(max_abs(column(r, "x_left")), 1e-12);
  EXPECT_LT(max_abs(column(r, "y_left")), 1e-12);
}

// A stiff beam (EI = 1e5 N m^2 on 1 m) on a pinned root swings with the rigid compound
// pendulum's period T = 2 pi sqrt(I_O / (m g d)) (1 + theta_a^2 / 16), I_O = rho L^3 / 3,
// m d = rho L^2 / 2, for the amplitude theta_a = 0.1 rad.
TEST_P(FieldPendulum, AStiffBeamSwingsWithTheRigidPendulumsPeriod) {
  const double amplitude = 0.1;
  Scene s = flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml");
  s = with_method(s, GetParam());
  s.beam = {1.0, 1e7, 1e5, 1.0};
  s.beam.I_over_S = 1e5 / 1e7;
  s.initial.theta = -std::numbers::pi / 2 + amplitude;
  s.output = {5.0, 0.002};
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-12;
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), th = column(r, "theta");
  std::vector<double> c;
  for (std::size_t i = 1; i < th.size(); ++i) {
    const double a = th[i - 1] + std::numbers::pi / 2, b = th[i] + std::numbers::pi / 2;
    if (a < 0 && b >= 0) c.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
  }
  ASSERT_GE(c.size(), 3u);
  const double period = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  const double rigid =
      2 * std::numbers::pi * std::sqrt((1.0 / 3) / (0.5 * 9.81)) * (1 + amplitude * amplitude / 16);
  EXPECT_NEAR(period / rigid, 1.0, 2e-4)
      << GetParam() << ": period " << period << " s, rigid " << rigid << " s";
}

// ---------------------------------------------------------------- the tip body

// The large-deflection pendulum with a tip body (2 kg, 0.01 kg m^2, its centre 0.1 m beyond the
// end along the end section): scenes/flexible_pendulum_stiff.toml with a [tip].
Scene stiff_with_tip(const std::string& method) {
  Scene s = with_method(flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml"), method);
  s.tip = {true, 2.0, 0.01, 0.1};
  return s;
}

// A stiff beam (EI = 1e5 N m^2 on 1 m, 1 kg/m) with a tip body of 0.5 kg, 0.02 kg m^2 and its
// centre 0.2 m beyond the end swings with the rigid compound pendulum's period
// T = 2 pi sqrt(I_O / (M g d)) (1 + theta_a^2 / 16), I_O = rho L^3 / 3 + m (L + e)^2 + J,
// M d = rho L^2 / 2 + m (L + e): the tip's mass, offset and inertia each enter.
TEST_P(FieldPendulum, AStiffBeamWithATipBodySwingsWithTheRigidPendulumsPeriod) {
  const double amplitude = 0.1, m = 0.5, J = 0.02, e = 0.2;
  Scene s = with_method(flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml"), GetParam());
  s.beam = {1.0, 1e7, 1e5, 1.0};
  s.beam.I_over_S = 1e5 / 1e7;
  s.tip = {true, m, J, e};
  s.initial.theta = -std::numbers::pi / 2 + amplitude;
  s.output = {7.0, 0.002};  // three periods of about 2 s
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-12;
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), th = column(r, "theta");
  std::vector<double> c;
  for (std::size_t i = 1; i < th.size(); ++i) {
    const double a = th[i - 1] + std::numbers::pi / 2, b = th[i] + std::numbers::pi / 2;
    if (a < 0 && b >= 0) c.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
  }
  ASSERT_GE(c.size(), 3u);
  const double period = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  const double I_O = 1.0 / 3 + m * (1 + e) * (1 + e) + J, Md = 0.5 + m * (1 + e);
  const double rigid = 2 * std::numbers::pi * std::sqrt(I_O / (Md * 9.81)) * (1 + amplitude * amplitude / 16);
  EXPECT_NEAR(period / rigid, 1.0, 2e-4)
      << GetParam() << ": period " << period << " s, rigid " << rigid << " s";
}

// Released from horizontal with the tip body, the large-deflection pendulum keeps E = T + U + V
// (the tip's kinetic and potential energies included) to the integrator's tolerance.
TEST_P(FieldPendulum, EnergyIsConservedWithATipBody) {
  const RunResult r = run(stiff_with_tip(GetParam()));
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> E = column(r, "energy"), K = column(r, "kinetic_energy");
  const double scale = max_abs(K);
  ASSERT_GT(scale, 50.0);
  EXPECT_GT(max_abs(column(r, "tip_lateral")), 0.3);
  EXPECT_LT(max_deviation(E) / scale, 1e-7) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Field, FieldPendulum, ::testing::Values("consistent", "nonlinear"),
                         [](const auto& info) { return info.param; });

// The large-deflection pendulum against the FE (16 elements, 0.1 ms): the tip's path in N.
// Measured over 2 s (docs/systems.md): nonlinear 1 + 3 modes within 1.5 mm of the FE, present
// 72 mm; so the nonlinear model is held to 5 mm and to a tenth of present's error.
TEST(FieldPendulumVsFe, TheNonlinearModelFollowsTheFeWherePresentDoesNot) {
  const Scene s = flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml");
  const RunResult fe = run(with_method(s, "fe"));
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunResult nl = run(with_method(s, "nonlinear"));
  ASSERT_TRUE(nl.ok) << nl.reason;
  const RunResult pr = run(with_method(s, "present"));
  ASSERT_TRUE(pr.ok) << pr.reason;
  const double L = s.beam.L;
  const double e_nl = max_tip_distance(nl, fe, L), e_pr = max_tip_distance(pr, fe, L);
  EXPECT_LT(e_nl, 5e-3) << "present " << e_pr;
  EXPECT_LT(e_nl, e_pr / 10) << "nonlinear " << e_nl << " present " << e_pr;
}

// The large-deflection pendulum with a tip body against the FE (32 elements, 25 us): measured
// over 2 s (docs/systems.md), nonlinear 1 + 3 modes within 14 mm of the FE's tip path (the peak
// lateral deflection 0.71 m), present 233 mm; held to 25 mm and to a tenth of present's error.
TEST(FieldPendulumVsFe, WithATipBodyTheNonlinearModelFollowsTheFe) {
  Scene fe_scene = stiff_with_tip("fe");
  fe_scene.fe.elements = 32;
  fe_scene.fe.time_step = 2.5e-5;
  const RunResult fe = run(fe_scene);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunResult nl = run(stiff_with_tip("nonlinear"));
  ASSERT_TRUE(nl.ok) << nl.reason;
  const RunResult pr = run(stiff_with_tip("present"));
  ASSERT_TRUE(pr.ok) << pr.reason;
  const double L = fe_scene.beam.L;
  const double e_nl = max_tip_distance(nl, fe, L), e_pr = max_tip_distance(pr, fe, L);
  std::printf("stiff pendulum with a tip body: tip path nonlinear %.3g m, present %.3g m\n", e_nl, e_pr);
  EXPECT_LT(e_nl, 0.025) << "present " << e_pr;
  EXPECT_LT(e_nl, e_pr / 10) << "nonlinear " << e_nl << " present " << e_pr;
}

// The hub slew (scenes/hub_slew.toml: a free hub, a 0.2 kg tip mass, a bang-bang torque) against
// the FE (16 elements, 0.2 ms) for both field models: measured 0.84 mm of tip path (peak lateral
// deflection 24.6 mm) and 5.5e-4 rad, as present's 0.83 mm and 5.4e-4 rad (1 + 3 modes each);
// held to 2 mm and 1e-3 rad; the energy constant after the torque.
class FieldSlew : public ::testing::TestWithParam<std::string> {};

TEST_P(FieldSlew, TheHubSlewWithATipMassFollowsTheFe) {
  const Scene s = flexkane::load_scene(kScenes + "hub_slew.toml");
  const RunResult fe = run(with_method(s, "fe"));
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunResult r = run(with_method(s, GetParam()));
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> th = column(r, "theta"), th_fe = column(fe, "theta");
  ASSERT_EQ(th.size(), th_fe.size());
  double e_th = 0;
  for (std::size_t i = 0; i < th.size(); ++i) e_th = std::max(e_th, std::abs(th[i] - th_fe[i]));
  const double e_tip = max_tip_distance(r, fe, s.beam.L);
  EXPECT_LT(e_tip, 2e-3) << GetParam();
  EXPECT_LT(e_th, 1e-3) << GetParam();
  const std::vector<double> t = column(r, "t"), E = column(r, "energy");
  std::vector<double> after;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 2.0 + 1e-9) after.push_back(E[i]);
  ASSERT_GT(after.size(), 10u);
  EXPECT_LT(max_deviation(after) / max_abs(after), 1e-7) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Field, FieldSlew, ::testing::Values("consistent", "nonlinear"),
                         [](const auto& info) { return info.param; });

// ---------------------------------------------------------------- the hub

// A hub of infinite inertia reproduces the clamped-root results: a beam on a pinned hub (its
// centre fixed) of 1e6 kg m^2 turning at 2 rad/s under gravity gives the tip deflection of the
// beam whose root is driven at 2 rad/s about an axis 0.5 m away ([motion] prescribed,
// hub_radius 0.5), as for the truncated methods (tests/integration/test_systems.cpp).
class FieldHub : public ::testing::TestWithParam<std::string> {};

TEST_P(FieldHub, AHubOfInfiniteInertiaReproducesTheDrivenRoot) {
  Scene hub = flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml");
  hub = with_method(hub, GetParam());
  hub.beam = {1.0, 1e7, 50.0, 1.0};
  hub.beam.I_over_S = 50.0 / 1e7;
  hub.hub = {true, 5.0, 1e6, 0.5};
  hub.initial.theta = 0.3;
  hub.initial.omega = 2.0;
  hub.initial.x = 0.5 * std::cos(0.3);  // O on the hub's rim, its centre at (0, 0)
  hub.initial.y = 0.5 * std::sin(0.3);
  hub.output = {1.0, 0.002};
  hub.integrator.rtol = 1e-10;
  hub.integrator.atol = 1e-12;
  Scene driven = hub;
  driven.hub = {};
  driven.root = {};
  driven.motion.kind = flexkane::Motion::Kind::prescribed;
  driven.motion.given = flexkane::Motion::Given::angular_velocity;
  driven.motion.hub_radius = 0.5;
  driven.motion.history.kind = flexkane::TimeHistory::Kind::constant;
  driven.motion.history.amplitude = 2.0;
  driven.initial.omega = 0.0;  // the motion gives it
  const RunResult a = run(hub), b = run(driven);
  ASSERT_TRUE(a.ok) << a.reason;
  ASSERT_TRUE(b.ok) << b.reason;
  const std::vector<double> ta = column(a, "tip_lateral"), tb = column(b, "tip_lateral");
  const std::vector<double> tha = column(a, "theta"), thb = column(b, "theta");
  ASSERT_EQ(ta.size(), tb.size());
  const double peak = max_abs(tb);
  ASSERT_GT(peak, 1e-3);
  double e = 0, eth = 0;
  for (std::size_t i = 0; i < ta.size(); ++i) {
    e = std::max(e, std::abs(ta[i] - tb[i]));
    eth = std::max(eth, std::abs(tha[i] - thb[i]));
  }
  EXPECT_LT(e / peak, 1e-3) << GetParam() << ": peak " << peak << " m";
  EXPECT_LT(eth, 1e-4) << GetParam();
  // And the hub's energy: E conserved without loads (its kinetic energy is most of it).
  const std::vector<double> E = column(a, "energy");
  EXPECT_LT(max_deviation(E) / max_abs(E), 1e-8) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Field, FieldHub, ::testing::Values("consistent", "nonlinear"),
                         [](const auto& info) { return info.param; });

}  // namespace

namespace {

// The FE's pinned hub of radius > 0 (docs/systems.md, "Hub"): on the hub-on-a-pin scene above
// (1e6 kg m^2, radius 0.5 m, 2 rad/s, under gravity) the FE follows its own driven root and the
// nonlinear modal model.
TEST(FeHub, APinnedHubOfInfiniteInertiaFollowsTheDrivenRootAndTheModalModel) {
  Scene hub = flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml");
  hub = with_method(hub, "fe");
  hub.beam = {1.0, 1e7, 50.0, 1.0};
  hub.beam.I_over_S = 50.0 / 1e7;
  hub.hub = {true, 5.0, 1e6, 0.5};
  hub.initial.theta = 0.3;
  hub.initial.omega = 2.0;
  hub.initial.x = 0.5 * std::cos(0.3);
  hub.initial.y = 0.5 * std::sin(0.3);
  hub.output = {1.0, 0.002};
  hub.fe.time_step = 2e-4;
  Scene driven = hub;
  driven.hub = {};
  driven.root = {};
  driven.motion.kind = flexkane::Motion::Kind::prescribed;
  driven.motion.given = flexkane::Motion::Given::angular_velocity;
  driven.motion.hub_radius = 0.5;
  driven.motion.history.kind = flexkane::TimeHistory::Kind::constant;
  driven.motion.history.amplitude = 2.0;
  driven.initial.omega = 0.0;
  Scene modal = with_method(hub, "nonlinear");
  modal.integrator.rtol = 1e-10;
  modal.integrator.atol = 1e-12;
  const RunResult a = run(hub), b = run(driven), c = run(modal);
  ASSERT_TRUE(a.ok) << a.reason;
  ASSERT_TRUE(b.ok) << b.reason;
  ASSERT_TRUE(c.ok) << c.reason;
  const auto ta = column(a, "tip_lateral"), tb = column(b, "tip_lateral"), tc = column(c, "tip_lateral");
  const auto tha = column(a, "theta"), thb = column(b, "theta"), thc = column(c, "theta");
  const auto xa = column(a, "x_left"), ya = column(a, "y_left");
  ASSERT_EQ(ta.size(), tb.size());
  ASSERT_EQ(ta.size(), tc.size());
  const double peak = max_abs(tb);
  ASSERT_GT(peak, 1e-3);
  double e_driven = 0, e_modal = 0, eth_driven = 0, eth_modal = 0, rim = 0;
  for (std::size_t i = 0; i < ta.size(); ++i) {
    e_driven = std::max(e_driven, std::abs(ta[i] - tb[i]));
    e_modal = std::max(e_modal, std::abs(ta[i] - tc[i]));
    eth_driven = std::max(eth_driven, std::abs(tha[i] - thb[i]));
    eth_modal = std::max(eth_modal, std::abs(tha[i] - thc[i]));
    rim = std::max(rim, std::abs(std::hypot(xa[i], ya[i]) - 0.5));  // O stays on the hub's rim
  }
  std::printf("FE pinned hub: tip vs driven %.3g, vs nonlinear %.3g of peak %.3g m;", e_driven, e_modal,
              peak);
  std::printf(" theta %.3g, %.3g rad; rim %.3g m\n", eth_driven, eth_modal, rim);
  // Measured: 7e-6 and 3e-4 of the peak, 2.6e-6 and 3e-8 rad; before the |r'(0)| = 1
  // constraint the root angle was 0.89 rad off after 1 s.
  EXPECT_LT(e_driven / peak, 1e-4);
  EXPECT_LT(e_modal / peak, 2e-3);
  EXPECT_LT(eth_driven, 2e-5);
  EXPECT_LT(eth_modal, 2e-5);
  EXPECT_LT(rim, 1e-9);
}

}  // namespace
