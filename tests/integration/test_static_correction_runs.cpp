// The static-correction mode family in runs (issue 25; docs/field_models.md, "The static-correction
// mode family"). Problem 1 case 1 (paper Fig. 3's scene, torque at the free end): with the end
// moment's static shape in place of the last bending mode the nonlinear model is far closer to the
// converged FE than the cantilever family with the same count, whose tip error falls only as nb^-2
// (docs/fastest.md, "What bounds it"). Under a slowly applied end moment on a clamped root (a
// prescribed motion at rest) the tip settles at T L^2 / (2 EI). Where the loads act at the root
// (Problem 2, case 2) the family is the cantilever family, run for run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fe_reference.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::ModeFamilyKind;
using flexkane::RunDifference;
using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) { return flexkane::test::shipped_scene(name); }

RunResult modal(Scene s, const std::string& method, int stretch, int bending, ModeFamilyKind family) {
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = stretch;
  s.bending = bending;
  s.mode_family = family;
  s.integrator.stepper = flexkane::Stepper::rk8pd;
  s.integrator.rtol = 1e-9;
  s.integrator.atol = 1e-11;
  RunResult r = flexkane::simulate_modal(s);
  EXPECT_TRUE(r.ok) << method << " " << stretch << "x" << bending << ": " << r.reason;
  return r;
}

double tip_error(const RunResult& r, const RunResult& fe) { return flexkane::compare_runs(r, fe).tip_max; }

// Measured over 15 s against the FE at 40 elements, 0.125 ms (docs/field_models.md): nonlinear 2x3
// 15.2 mm (cantilever) against 1.02 mm (static-correction; 2x4 8.2 against 0.19 mm, 2x5 5.5 against
// 0.027 mm); present 2x3 15.8 against 6.5 mm (present's own truncation floor). The first 10 s here
// (the torque's pulse), shipped sets only. The bounds fail with the cantilever family (the family
// swapped on purpose: 15 mm > 2 mm).
TEST(StaticCorrectionRuns, Problem1Case1TipMuchCloserToTheFe) {
  Scene s = scene("problem1_case1");
  s.output.t_end = 10;
  const RunResult fe = flexkane::test::converged_fe(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  for (const auto& [method, stretch, bending, bound, gain] :
       {std::tuple{"nonlinear", 2, 3, 2.0e-3, 10.0}, std::tuple{"present", 2, 3, 1.0e-2, 1.5}}) {
    const RunResult with = modal(s, method, stretch, bending, ModeFamilyKind::static_correction);
    const RunResult without = modal(s, method, stretch, bending, ModeFamilyKind::cantilever);
    EXPECT_EQ(with.extra.value("mode_family", ""), "static-correction");
    ASSERT_TRUE(with.extra.contains("mode_family_shapes"));
    EXPECT_EQ(with.extra["mode_family_shapes"][0].value("bending_mode", 0), bending);
    const double e_with = tip_error(with, fe), e_without = tip_error(without, fe);
    std::printf("%s %dx%d tip error against the FE: %.4g m static-correction, %.4g m cantilever\n", method,
                stretch, bending, e_with, e_without);
    EXPECT_LT(e_with, bound);
    EXPECT_LT(e_with * gain, e_without);
  }
}

// A clamped root (prescribed motion at rest) and an end moment T applied smoothly (Eq. 69's rise
// over 20 s, then held): at 30 s the tip is the static T L^2 / (2 EI) (linear range: 3.6e-4 L), up
// to the rise's small dynamic remainder. present 2x3: the cantilever family's Ritz answer is a few
// % short (three modes with zero curvature at L), the family's exact.
TEST(StaticCorrectionRuns, EndMomentOnAClampedBeamGivesTheStaticTip) {
  Scene s = scene("problem1_case1");
  s.motion.kind = flexkane::Motion::Kind::prescribed;
  s.motion.given = flexkane::Motion::Given::angular_velocity;
  s.motion.history = {};
  s.motion.history.kind = flexkane::TimeHistory::Kind::constant;
  s.motion.history.amplitude = 0;
  flexkane::TimeHistory& h = s.loads.at(0).history;
  h = {};
  h.kind = flexkane::TimeHistory::Kind::smooth_trapezoid;
  h.amplitude = 1.0;  // N m
  h.t_rise = 20;
  h.t_final = 100;
  s.output.t_end = 30;
  s.output.interval = 0.5;
  const double exact = 1.0 * s.beam.L * s.beam.L / (2 * s.beam.EI);
  const auto end_tip = [](const RunResult& r) {
    return r.history.rows.back()[r.history.column("tip_lateral")];
  };
  const RunResult with = modal(s, "present", 2, 3, ModeFamilyKind::static_correction);
  const RunResult without = modal(s, "present", 2, 3, ModeFamilyKind::cantilever);
  const double e_with = std::abs(end_tip(with) / exact - 1),
               e_without = std::abs(end_tip(without) / exact - 1);
  std::printf(
      "static tip under an end moment, present 2x3: relative error %.3g static-correction, %.3g cantilever\n",
      e_with, e_without);
  EXPECT_LT(e_with, 1e-3);
  EXPECT_LT(e_with * 10, e_without);
}

// Loads at the root ask for no shape: the family is the cantilever family (summary says so) and the
// run is the cantilever run to the bit.
TEST(StaticCorrectionRuns, RootLoadsLeaveTheRunUnchanged) {
  for (const char* name : {"problem2", "problem1_case2"}) {
    Scene s = scene(name);
    s.output.t_end = 2;
    const RunResult with = modal(s, "nonlinear", 2, 3, ModeFamilyKind::static_correction);
    const RunResult without = modal(s, "nonlinear", 2, 3, ModeFamilyKind::cantilever);
    EXPECT_EQ(with.extra.value("mode_family", ""), "cantilever") << name;
    EXPECT_EQ(with.extra.value("mode_family_requested", ""), "static-correction") << name;
    EXPECT_TRUE(with.extra.contains("mode_family_note")) << name;
    ASSERT_EQ(with.history.rows.size(), without.history.rows.size()) << name;
    EXPECT_EQ(with.history.rows, without.history.rows) << name;
    EXPECT_EQ(with.rhs_evals, without.rhs_evals) << name;
  }
}

}  // namespace
