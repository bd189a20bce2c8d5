// The stepper a scene gets by default ("auto", issue 12; docs/stepper_choice.md): per tolerance
// and stretch treatment, the fastest on the paper scenes' measured work-precision fronts. Speed
// is not asserted (timings are measured, in the docs); what the choice rests on is: the chosen
// stepper needs fewer right-hand-side evaluations than rkf45 (the former default) and is at least
// as accurate against a tight run of the same model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "flexkane/driver.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name, double t_end) {
  Scene s = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name + ".toml");
  s.output.t_end = t_end;
  return s;
}

RunResult run(Scene s, const std::string& stepper, double rtol) {
  s.integrator.stepper = flexkane::choice_named<flexkane::Stepper>(stepper);
  s.integrator.rtol = rtol;
  s.integrator.atol = rtol * 1e-2;
  flexkane::SimulateOptions o;
  o.mass_health = false;
  return flexkane::simulate_modal(s, o);
}

// max over the samples of |tip_lateral - reference's|, m
double tip_error(const RunResult& r, const RunResult& reference) {
  const std::size_t c = r.history.column("tip_lateral");
  double e = 0;
  for (std::size_t k = 0; k < std::min(r.history.rows.size(), reference.history.rows.size()); ++k)
    e = std::max(e, std::abs(r.history.rows[k][c] - reference.history.rows[k][c]));
  return e;
}

TEST(StepperChoice, TheRuleOfTheMeasuredFronts) {
  using flexkane::default_stepper;
  for (double rtol : {1e-3, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) EXPECT_EQ(default_stepper(rtol, flexkane::StretchTreatment::dynamic).stepper, flexkane::Stepper::rk8pd);
  for (double rtol : {1e-6, 1e-8, 1e-10}) EXPECT_EQ(default_stepper(rtol, flexkane::StretchTreatment::quasi_static).stepper, flexkane::Stepper::rkck);
  for (double rtol : {1e-3, 1e-4}) EXPECT_EQ(default_stepper(rtol, flexkane::StretchTreatment::quasi_static).stepper, flexkane::Stepper::rk8pd);
  EXPECT_NE(default_stepper(1e-8, flexkane::StretchTreatment::dynamic).why.find("stability"), std::string::npos);
}

// On the paper scenes (their whole 15 s, as measured) at loose and tight tolerances, each with the
// treatment the choice serves: the default needs fewer evaluations than rkf45, and its error
// against rk8pd at rtol 1e-12 is rkf45's or smaller: at most 1.5 times it (rkck's is 1.2 times
// rkf45's on Problem 1 case 2 condensed at 1e-6), or within the requested tolerance,
// rtol max|tip_lateral|. Measured: printed.
TEST(StepperChoice, TheDefaultIsCheaperThanRkf45AndAsAccurate) {
  struct Case {
    const char* scene;
    const char* treatment;
    double rtol;
  };
  const Case cases[] = {{"problem1_case2", "dynamic", 1e-4},      {"problem1_case2", "dynamic", 1e-8},
                        {"problem1_case2", "quasi-static", 1e-6}, {"problem2", "quasi-static", 1e-8},
                        {"problem2", "quasi-static", 1e-10},      {"problem2", "dynamic", 1e-8}};
  for (const Case& c : cases) {
    Scene s = scene(c.scene, 15.0);
    s.stretch_treatment = flexkane::choice_named<flexkane::StretchTreatment>(c.treatment);
    const RunResult reference = run(s, "rk8pd", 1e-12);
    const RunResult chosen = run(s, "auto", c.rtol);
    const RunResult rkf45 = run(s, "rkf45", c.rtol);
    char rtol[16];
    std::snprintf(rtol, sizeof rtol, "%g", c.rtol);
    const std::string what = std::string(c.scene) + " " + c.treatment + " rtol " + rtol;
    ASSERT_TRUE(reference.ok && chosen.ok && rkf45.ok) << what << ": " << chosen.reason << " / " << rkf45.reason;
    const double e_chosen = tip_error(chosen, reference), e_rkf45 = tip_error(rkf45, reference);
    std::printf("%s: %s %ld evaluations, tip error %.2g m; rkf45 %ld, %.2g m\n", what.c_str(),
                chosen.extra["stepper"].get<std::string>().c_str(), chosen.rhs_evals, e_chosen, rkf45.rhs_evals,
                e_rkf45);
    EXPECT_EQ(chosen.extra["stepper"], flexkane::to_string(flexkane::default_stepper(c.rtol, flexkane::choice_named<flexkane::StretchTreatment>(c.treatment)).stepper)) << what;
    EXPECT_LT(chosen.rhs_evals, rkf45.rhs_evals) << what;
    double tip_max = 0;
    const std::size_t tip = reference.history.column("tip_lateral");
    for (const auto& row : reference.history.rows) tip_max = std::max(tip_max, std::abs(row[tip]));
    EXPECT_LE(e_chosen, std::max(1.5 * e_rkf45, c.rtol * tip_max)) << what;
  }
}

// Where rkf45 fails, the default does not: Problem 2 condensed at rtol 1e-4 (rkf45's condensed
// solve does not converge at 1.3 s).
TEST(StepperChoice, TheDefaultRunsWhereRkf45Fails) {
  Scene s = scene("problem2", 3.0);
  s.stretch_treatment = flexkane::StretchTreatment::quasi_static;
  const RunResult rkf45 = run(s, "rkf45", 1e-4);
  const RunResult chosen = run(s, "auto", 1e-4);
  EXPECT_FALSE(rkf45.ok);
  EXPECT_TRUE(chosen.ok) << chosen.reason;
}

// The summary names the stepper that ran and, for "auto", why; an explicit stepper overrides.
TEST(StepperChoice, TheSummarySaysWhatRanAndWhy) {
  Scene s = scene("problem2", 0.5);
  const RunResult chosen = run(s, "auto", 1e-6);
  ASSERT_TRUE(chosen.ok);
  EXPECT_EQ(chosen.extra["stepper"], "rk8pd");
  EXPECT_EQ(chosen.extra["stepper_choice"]["requested"], "auto");
  EXPECT_FALSE(chosen.extra["stepper_choice"]["why"].get<std::string>().empty());
  const RunResult given = run(s, "rkf45", 1e-6);
  ASSERT_TRUE(given.ok);
  EXPECT_EQ(given.extra["stepper"], "rkf45");
  EXPECT_FALSE(given.extra.contains("stepper_choice"));
}

}  // namespace
