// The shipped paper scenes parse as docs/spec.md describes (Table 1, Eqs. 68-71): an integration
// test, since it reads files of the repository's scenes/ and checks their numbers.
#include <cstdio>
#include <gtest/gtest.h>

#include <cmath>

#include "flexkane/scene_io.hpp"

namespace {

using flexkane::Scene;

const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

// docs/spec.md Table 1 and "The paper's test problems".
TEST(SceneIo, ShippedProblem1Scenes) {
  const double dT[] = {10.0, 0.0, 5.0};
  for (int c = 1; c <= 3; ++c) {
    const Scene s = flexkane::load_scene(kScenes + "problem1_case" + std::to_string(c) + ".toml");
    EXPECT_DOUBLE_EQ(s.beam.rho, 1.2);
    EXPECT_DOUBLE_EQ(s.beam.EA, 70e9 * 4e-4);
    EXPECT_DOUBLE_EQ(s.beam.EI, 70e9 * 2e-7);
    EXPECT_DOUBLE_EQ(s.beam.L, 10.0);
    ASSERT_EQ(s.loads.size(), 1u);
    EXPECT_EQ(s.loads[0].kind, flexkane::Load::Kind::torque);
    EXPECT_DOUBLE_EQ(s.loads[0].location, dT[c - 1]);
    EXPECT_EQ(s.loads[0].history.kind, flexkane::TimeHistory::Kind::cosine_pulse);
    // Eq. 68 as printed: peak 2 Tmax at t = t_f / 2.
    EXPECT_NEAR(flexkane::load_value(s, s.loads[0], 5.0), 300.0, 1e-9);
    EXPECT_EQ(flexkane::load_value(s, s.loads[0], 10.5), 0.0);
    EXPECT_DOUBLE_EQ(s.output.t_end, 15.0);
    EXPECT_EQ(s.stretch, 2);
    EXPECT_EQ(s.bending, 3);
    EXPECT_EQ(s.initial.theta, 0.0);
  }
}

TEST(SceneIo, ShippedProblem2Scene) {
  const Scene s = flexkane::load_scene(kScenes + "problem2.toml");
  EXPECT_DOUBLE_EQ(s.beam.EI, 500.0);
  EXPECT_DOUBLE_EQ(s.beam.EA, 1e4);
  EXPECT_NEAR(s.initial.theta, std::atan2(8.0, 6.0), 1e-15);
  ASSERT_EQ(s.loads.size(), 2u);
  const auto& T = s.loads[0].name == "torque" ? s.loads[0] : s.loads[1];
  const auto& R = s.loads[0].name == "torque" ? s.loads[1] : s.loads[0];
  EXPECT_EQ(T.name, "torque");
  EXPECT_EQ(R.name, "force");
  EXPECT_EQ(R.direction, flexkane::Direction::n1);
  // Eq. 69: rise, hold at Tmax, fall, zero after t_f; R = T / 10 (Eq. 71).
  EXPECT_NEAR(flexkane::load_value(s, T, 1.0), 40.0 * (0.5 - std::sin(M_PI) / (2 * M_PI)), 1e-12);
  EXPECT_NEAR(flexkane::load_value(s, T, 2.5), 40.0, 1e-12);
  EXPECT_NEAR(flexkane::load_value(s, T, 4.0), 40.0 * 0.5, 1e-12);
  EXPECT_EQ(flexkane::load_value(s, T, 5.5), 0.0);
  for (double t : {0.3, 1.7, 2.2, 3.9, 4.8}) EXPECT_NEAR(flexkane::load_value(s, R, t), flexkane::load_value(s, T, t) / 10, 1e-12);
}

// The shipped spin-up scenes (issue 16) drive the beam.
TEST(SceneIo, ShippedPrescribedMotionScenes) {
  for (const char* name : {"spinup_kane1987.toml", "spinup_fast.toml", "spin_hub_steady.toml"}) {
    const Scene shipped = flexkane::load_scene(kScenes + name);
    EXPECT_EQ(shipped.motion.kind, flexkane::Motion::Kind::prescribed) << name;
    // The title's numbers are the scene's (issue 30: spinup_fast.toml's said 6 rad/s in 15 s
    // for 10 rad/s in 10 s).
    auto g = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      return std::string(b);
    };
    const auto& h = shipped.motion.history;
    ASSERT_EQ(h.kind, flexkane::TimeHistory::Kind::spin_up) << name;
    EXPECT_NE(shipped.title.find(" " + g(h.amplitude) + " rad/s"), std::string::npos) << name << ": " << shipped.title;
    if (shipped.title.find("T_s = ") != std::string::npos) {
      EXPECT_NE(shipped.title.find("T_s = " + g(h.t_rise) + " s"), std::string::npos) << name << ": " << shipped.title;
    }
    if (shipped.title.find("radius ") != std::string::npos) {
      EXPECT_NE(shipped.title.find("radius " + g(shipped.motion.hub_radius) + " m"), std::string::npos)
          << name << ": " << shipped.title;
    }
  }
}

}  // namespace

// The systems scenes of issue 27 (docs/systems.md): the flexible pendulum of Berzeri & Shabana
// (2000), with and without a tip mass, and the hub-beam slew.
TEST(SceneIo, ShippedSystemsScenes) {
  for (const char* file : {"flexible_pendulum.toml", "flexible_pendulum_tip.toml"}) {
    const Scene s = flexkane::load_scene(kScenes + file);
    EXPECT_NEAR(s.beam.rho, 5540 * 0.0018, 1e-12) << file;
    EXPECT_NEAR(s.beam.EI, 0.7e6 * 1.215e-8, 1e-15) << file;
    EXPECT_DOUBLE_EQ(s.beam.L, 1.2) << file;
    EXPECT_EQ(s.root.kind, flexkane::Root::Kind::pinned) << file;
    EXPECT_TRUE(s.gravity.present);
    EXPECT_DOUBLE_EQ(s.gravity.gy, -9.81);
    EXPECT_EQ(s.initial.theta, 0.0);  // released from horizontal
    EXPECT_EQ(s.tip.present, std::string(file) == "flexible_pendulum_tip.toml");
  }
  // The same beam, E = 0.7 GPa: the large deflection the nonlinear model follows (docs/systems.md).
  const Scene stiff = flexkane::load_scene(kScenes + "flexible_pendulum_stiff.toml");
  EXPECT_NEAR(stiff.beam.EI, 0.7e9 * 1.215e-8, 1e-12);
  EXPECT_NEAR(stiff.beam.rho, 5540 * 0.0018, 1e-12);
  EXPECT_EQ(stiff.root.kind, flexkane::Root::Kind::pinned);
  EXPECT_TRUE(stiff.gravity.present);
  EXPECT_EQ(stiff.method, flexkane::Method::nonlinear);
  const Scene wind = flexkane::load_scene(kScenes + "wind_gust.toml");  // a distributed load
  ASSERT_EQ(wind.loads.size(), 1u);
  EXPECT_EQ(wind.loads[0].kind, flexkane::Load::Kind::distributed);
  EXPECT_EQ(wind.loads[0].direction, flexkane::Direction::n2);
  EXPECT_DOUBLE_EQ(wind.loads[0].from, 0.4);
  EXPECT_DOUBLE_EQ(wind.loads[0].to, 1.2);
  EXPECT_DOUBLE_EQ(flexkane::load_value(wind, wind.loads[0], 1.0), 2.0);  // N/m at the hold
  const Scene slew = flexkane::load_scene(kScenes + "hub_slew.toml");
  EXPECT_TRUE(slew.hub.present);
  EXPECT_DOUBLE_EQ(slew.hub.inertia, 2.0);
  EXPECT_DOUBLE_EQ(slew.hub.radius, 0.3);
  EXPECT_EQ(slew.root.kind, flexkane::Root::Kind::free);
  ASSERT_EQ(slew.loads.size(), 2u);
  for (const auto& l : slew.loads) EXPECT_TRUE(l.on_hub) << l.name;
  // Bang-bang: +4 N m for 1 s, then -4 N m for 1 s.
  double torque_at_half = 0, torque_at_one_and_half = 0;
  for (const auto& l : slew.loads) {
    torque_at_half += flexkane::load_value(slew, l, 0.5);
    torque_at_one_and_half += flexkane::load_value(slew, l, 1.5);
  }
  EXPECT_DOUBLE_EQ(torque_at_half, 4.0);
  EXPECT_DOUBLE_EQ(torque_at_one_and_half, -4.0);
}
