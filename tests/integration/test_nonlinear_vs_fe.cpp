// The nonlinear modal model (issue 17, docs/field_models.md) against the nonlinear FE: with the
// exact foreshortening u1 = s - int (1 - sqrt(1 - u2'^2)) and the FE's own strain measures it
// converges to the FE as modes are added (the consistent model of issue 11 stops at Eq. 10's
// floor: 0.3 m on Problem 2's tip). And where a section turns past 90 degrees from the root the
// exact law has no value: the run fails there with a named reason and keeps its history.
#include <gtest/gtest.h>

#include <cmath>

#include "fe_reference.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunDifference;
using flexkane::RunResult;
using flexkane::Scene;

using flexkane::test::converged_fe;
Scene scene(const std::string& name) { return flexkane::test::shipped_scene(name); }

RunDifference against(const RunResult& fe, Scene s, const std::string& method, int stretch, int bending) {
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = stretch;
  s.bending = bending;
  const RunResult r = flexkane::simulate_modal(s);
  EXPECT_TRUE(r.ok) << method << " " << stretch << "x" << bending << ": " << r.reason;
  EXPECT_EQ(r.history.rows.size(), fe.history.rows.size());
  const RunDifference d = flexkane::compare_runs(r, fe);
  std::printf("%s %dx%d against the FE: tip %.4g m, left-end path %.4g m, CPU %.3g s\n", method.c_str(), stretch,
              bending, d.tip_max, d.trajectory_max, r.cpu_s);
  return d;
}

// Problem 2 (15 s, tip 3.3 m). Measured (docs/field_models.md): tip 0.097, 0.019, 0.0053 m and
// path 0.20, 0.017, 0.0067 m at 1x2, 2x3, 3x5 -- each set at least twice as close as the one
// before; consistent 2x3 stays at 0.295 / 0.048 m whatever its modes.
TEST(NonlinearAgainstFe, Problem2ConvergesWithTheModeCount) {
  const Scene s = scene("problem2");
  const RunResult fe = converged_fe(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunDifference d12 = against(fe, s, "nonlinear", 1, 2), d23 = against(fe, s, "nonlinear", 2, 3),
                      d35 = against(fe, s, "nonlinear", 3, 5);
  EXPECT_LT(d23.tip_max, d12.tip_max / 2);
  EXPECT_LT(d35.tip_max, d23.tip_max / 2);
  EXPECT_LT(d23.trajectory_max, d12.trajectory_max / 2);
  EXPECT_LT(d35.trajectory_max, d23.trajectory_max / 2);
  EXPECT_LT(d35.tip_max, 0.01);
  EXPECT_LT(d35.trajectory_max, 0.01);
  // Beyond the consistent model's floor (Eq. 10): its tip error does not fall below 0.28 m.
  const RunDifference c23 = against(fe, s, "consistent", 2, 3);
  EXPECT_LT(d23.tip_max, c23.tip_max / 10);
  EXPECT_LT(d23.trajectory_max, c23.trajectory_max / 2);
}

// Problem 1 case 2 (the spin-up; the first 8 s, to keep the test short). Measured: tip 0.85,
// 0.39, 0.074 mm and path 6.3, 0.89, 0.73 mm at 1x2, 2x3, 3x5 (over 15 s: tip 0.85, 0.39,
// 0.075 mm, path 35, 5.1, 4.0 mm; present 2x3's path is 1.08 m).
TEST(NonlinearAgainstFe, Problem1Case2ConvergesWithTheModeCount) {
  Scene s = scene("problem1_case2");
  s.output.t_end = 8.0;
  const RunResult fe = converged_fe(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunDifference d12 = against(fe, s, "nonlinear", 1, 2), d23 = against(fe, s, "nonlinear", 2, 3),
                      d35 = against(fe, s, "nonlinear", 3, 5);
  EXPECT_LT(d23.tip_max, d12.tip_max / 1.5);
  EXPECT_LT(d35.tip_max, d23.tip_max / 1.5);
  EXPECT_LT(d23.trajectory_max, d12.trajectory_max / 2);
  EXPECT_LT(d35.trajectory_max, d23.trajectory_max);
  EXPECT_LT(d35.tip_max, 2e-4);
  EXPECT_LT(d35.trajectory_max, 2e-3);
}

// Problem 2 at ten times the paper's torque (Tmax = 400 N m): the beam folds over within a
// second and a section turns past 90 degrees from the root, where sqrt(1 - u2'^2) has no value.
// The kernels return FK_OUT_OF_DOMAIN there; the run fails with that reason (exit 1 at the
// command line) and keeps the history up to the last accepted sample.
TEST(NonlinearAgainstFe, FoldingPastNinetyDegreesFailsWithANamedReason) {
  Scene s = scene("problem2");
  s.method = flexkane::Method::nonlinear;
  for (auto& l : s.loads)
    if (l.name == "torque") l.history.amplitude *= 10;
  const RunResult r = flexkane::simulate_modal(s);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, "out_of_domain");
  EXPECT_NE(r.reason.find("FK_OUT_OF_DOMAIN"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("|u2'| reached 1"), std::string::npos) << r.reason;
  EXPECT_GT(r.t_reached, 0.1);
  EXPECT_LT(r.t_reached, s.output.t_end);
  ASSERT_GT(r.history.rows.size(), 10u);
  EXPECT_LE(r.history.rows.back()[r.history.column("t")], r.t_reached);
}

}  // namespace
