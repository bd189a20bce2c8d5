// fastest.md's tables (issue 25's Targets; docs/fastest.md): per accuracy level, a fraction of
// the peak tip deflection, the cheapest modal run and the cheapest FE run within it, their ratio
// and the target "modal at most a third of the FE" (goal a tenth), for the tip and the left-end
// path. Synthetic points: no run, no timing.
#include <gtest/gtest.h>

#include "flexkane/work_precision.hpp"

namespace {

using flexkane::WorkPoint;

WorkPoint pt(const std::string& method, const std::string& setting, double cpu, double tip, double path,
             bool ok = true) {
  WorkPoint p;
  p.method = method;
  p.setting = setting;
  p.cpu_s = cpu;
  p.error_tip = tip;
  p.error_trajectory = path;
  p.ok = ok;
  return p;
}

const std::vector<WorkPoint> kPoints = {
    pt("present", "cheap", 0.001, 0.05, 0.5),        // 5 % of a 1 m peak
    pt("nonlinear", "good", 0.004, 0.002, 0.002),    // 0.2 %
    pt("nonlinear", "failed", 0.0001, 0, 0, false),  // cheapest, but did not reach the end
    pt("fe", "coarse", 0.010, 0.08, 0.01),          pt("fe", "fine", 0.020, 0.0005, 0.0005),
};

TEST(FastestTable, CheapestModalAgainstCheapestFePerLevel) {
  const auto rows = flexkane::fastest_table(kPoints, 1.0, {0.1, 0.01, 0.001}, false);
  ASSERT_EQ(rows.size(), 4u);
  ASSERT_EQ(rows[0].size(), 8u);
  // 10 %: present (1 ms) against the coarse FE (10 ms): 10x, met and goal met.
  EXPECT_EQ(rows[1][0], "10 % (0.1)");
  EXPECT_EQ(rows[1][1], "present cheap");
  EXPECT_EQ(rows[1][3], "coarse");
  EXPECT_EQ(rows[1][5], "10");
  EXPECT_EQ(rows[1][6], "met");
  EXPECT_EQ(rows[1][7], "met");
  // 1 %: nonlinear (4 ms) against the fine FE (20 ms): 5x, met, goal missed.
  EXPECT_EQ(rows[2][1], "nonlinear good");
  EXPECT_EQ(rows[2][3], "fine");
  EXPECT_EQ(rows[2][6], "met");
  EXPECT_EQ(rows[2][7], "missed");
  // 0.1 %: no modal run within it (the failed one does not count).
  EXPECT_EQ(rows[3][1], "none");
  EXPECT_EQ(rows[3][6], "missed (no modal run within it)");
}

TEST(FastestTable, PathLevelsAndTheReferencesOwnError) {
  // The path: at 1 % (0.01 m) present's 0.5 m is out, nonlinear (4 ms) against the coarse FE
  // (10 ms): 2.5x, missed. A level below the reference's own error estimate is marked.
  const auto rows = flexkane::fastest_table(kPoints, 1.0, {0.01, 0.001}, true, 0.005);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][1], "nonlinear good");
  EXPECT_EQ(rows[1][3], "coarse");
  EXPECT_EQ(rows[1][5], "2.5");
  EXPECT_EQ(rows[1][6], "missed");
  EXPECT_EQ(rows[1][0], "1 % (0.01)");
  EXPECT_EQ(rows[2][0], "0.1 % (0.001) (below the reference's own error)");
  EXPECT_EQ(rows[2][3], "fine");
  EXPECT_EQ(rows[2][1], "none");
}

TEST(FastestTable, ModalOnlyWhenNoFeRunReachesTheLevel) {
  const std::vector<WorkPoint> pts = {pt("nonlinear", "good", 0.004, 0.002, 0.002),
                                      pt("fe", "coarse", 0.01, 0.08, 0.08)};
  const auto rows = flexkane::fastest_table(pts, 1.0, {0.01}, false);
  EXPECT_EQ(rows[1][3], "none");
  EXPECT_EQ(rows[1][6], "modal only (no FE run of the sweep within it)");
  const std::string md = flexkane::fastest_markdown(rows);
  EXPECT_NE(md.find("|---|---|---|---|---|---|---|---|\n"), std::string::npos) << md;
}

}  // namespace

// A finer reference gets FE runs down to twice its step (docs/fastest.md "modal only"): Problem
// 1's 31.25 us reference adds 0.25, 0.125 and 0.0625 ms, a 62.5 us one the first two; the default
// 0.25 ms reference adds nothing; a reference finer still adds no more than three halvings.
TEST(WorkPrecisionPlan, FeStepsReachTwiceAFinerReferencesStep) {
  flexkane::WorkPrecisionPlan plan = flexkane::default_work_precision_plan(false);
  const std::vector<double> steps = plan.fe_steps;
  flexkane::widen_fe_steps_to_reference(plan);
  EXPECT_EQ(plan.fe_steps, steps);
  plan.reference_step = 3.125e-5;
  flexkane::widen_fe_steps_to_reference(plan);
  ASSERT_EQ(plan.fe_steps.size(), steps.size() + 3);
  EXPECT_DOUBLE_EQ(plan.fe_steps[steps.size()], 2.5e-4);
  EXPECT_DOUBLE_EQ(plan.fe_steps[steps.size() + 1], 1.25e-4);
  EXPECT_DOUBLE_EQ(plan.fe_steps[steps.size() + 2], 6.25e-5);
  plan.fe_steps = steps;
  plan.reference_step = 6.25e-5;
  flexkane::widen_fe_steps_to_reference(plan);
  EXPECT_EQ(plan.fe_steps.size(), steps.size() + 2);
  plan.fe_steps = steps;
  plan.reference_step = 1e-6;
  flexkane::widen_fe_steps_to_reference(plan);
  EXPECT_EQ(plan.fe_steps.size(), steps.size() + 3);
}
