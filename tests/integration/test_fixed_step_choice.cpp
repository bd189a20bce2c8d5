// generalized-alpha's fixed step chosen from an error target (choose_fixed_step, mode_selection.hpp;
// docs/stepper_choice.md "generalized-alpha under auto"): the step's Richardson estimate is not
// below the step's true error (the same set with rk8pd at rtol 1e-10), on the paper's Problem 1
// case 2 (stiff stretch modes stepped over) and Problem 2 (soft beam, large motion); the stepper
// is not offered where the scene refuses it (a prescribed motion, today).
#include <gtest/gtest.h>

#include <cmath>

#include "fe_reference.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/mode_selection.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) {
  return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name);
}

double difference(const RunResult& a, const RunResult& b) {
  const flexkane::RunDifference d = flexkane::compare_runs(a, b);
  return std::max(d.tip_max, d.trajectory_max);
}

// For each tol: a step is chosen, the chosen run (rerun at that step as the user's run would be)
// is within tol of the same set's answer (rk8pd at rtol 1e-10, the reference here, so the set's
// own error is 0), and the Richardson estimate is at least that true error. The estimate's
// factor r / (r - 1) is what makes it an estimate of the step's error, not of the next step's.
void check_estimates(const std::string& name, std::initializer_list<double> tols) {
  Scene s = scene(name);
  s.method = flexkane::Method::nonlinear;
  s.stretch = 2;
  s.bending = 3;
  s.stretch_treatment = flexkane::StretchTreatment::dynamic;
  Scene tight = s;
  tight.integrator.stepper = flexkane::Stepper::rk8pd;
  tight.integrator.rtol = 1e-10;
  tight.integrator.atol = 1e-12;
  const RunResult truth = flexkane::simulate_modal(tight);
  ASSERT_TRUE(truth.ok) << truth.reason;
  for (double tol : tols) {
    const flexkane::FixedStepChoice c = flexkane::choose_fixed_step(s, tol, 0.0, truth, INFINITY, {});
    ASSERT_TRUE(c.applies);
    ASSERT_TRUE(c.chosen) << name << " tol " << tol << ": " << c.why;
    EXPECT_GE(c.probes.size(), 3u);
    Scene chosen = s;
    chosen.integrator.stepper = flexkane::Stepper::generalized_alpha;
    chosen.integrator.step = c.step;
    chosen.integrator.rtol = c.rtol;
    chosen.integrator.atol = c.atol;
    const RunResult r = flexkane::simulate_modal(chosen);
    ASSERT_TRUE(r.ok) << r.reason;
    const double true_error = difference(r, truth);
    EXPECT_LE(true_error, tol) << name << " at " << c.step << " s";
    EXPECT_GE(c.step_error, true_error) << name << " tol " << tol << " at " << c.step << " s: " << c.why;
    EXPECT_LE(c.error, tol);
  }
}

TEST(FixedStepChoice, StepErrorEstimateBoundsTheTrueErrorOnProblem1Case2) {
  check_estimates("problem1_case2.toml", {1e-2, 1e-3, 1e-4});
}

TEST(FixedStepChoice, StepErrorEstimateBoundsTheTrueErrorOnProblem2) {
  check_estimates("problem2.toml", {3e-2, 3e-3});
}

// The whole estimate against the answer (docs/stepper_choice.md "generalized-alpha under auto"):
// on Problem 1 case 2 at 1 cm, the nonlinear mode search's set, its error estimated against its
// richer neighbour that differs most (as --method auto's reference), the step chosen for the rest;
// the chosen run is within the tolerance of the converged FE (16 elements, 0.25 ms), tip and
// left-end path. (This FE's own path error on Problem 1 is about 3 mm at 0.25 ms, and below 1 cm
// the set's error estimate, its richer neighbour's difference, does not bound the model's error
// everywhere: the docs' table of --method auto against the FE.)
TEST(FixedStepChoice, ChosenRunWithinTheToleranceOfTheFeOnProblem1Case2) {
  const double tol = 1e-2;
  Scene s = scene("problem1_case2.toml");
  s.method = flexkane::Method::nonlinear;
  s.integrator.stepper = flexkane::Stepper::automatic;  // as --method auto searches
  const flexkane::ModeChoice modes = flexkane::choose_modes(s, tol, {});
  ASSERT_TRUE(modes.converged) << modes.why;
  s.stretch = modes.stretch;
  s.bending = modes.bending;
  const flexkane::ModeComparison* richer = nullptr;
  for (const auto& c : modes.comparisons)
    if (c.stretch == s.stretch && c.bending == s.bending && c.checked && c.other_ok &&
        (!richer || std::max(c.tip, c.trajectory) > std::max(richer->tip, richer->trajectory)))
      richer = &c;
  ASSERT_NE(richer, nullptr);
  Scene ref_scene = s;
  ref_scene.stretch = richer->other_stretch;
  ref_scene.bending = richer->other_bending;
  const RunResult reference = flexkane::simulate_modal(ref_scene);
  const RunResult own = flexkane::simulate_modal(s);
  ASSERT_TRUE(reference.ok && own.ok);
  const flexkane::FixedStepChoice c =
      flexkane::choose_fixed_step(s, tol, difference(own, reference), reference, INFINITY, {});
  ASSERT_TRUE(c.chosen) << c.why;
  Scene chosen = s;
  chosen.integrator.stepper = flexkane::Stepper::generalized_alpha;
  chosen.integrator.step = c.step;
  chosen.integrator.rtol = c.rtol;
  chosen.integrator.atol = c.atol;
  const RunResult r = flexkane::simulate_modal(chosen);
  ASSERT_TRUE(r.ok) << r.reason;
  const RunResult fe = flexkane::test::converged_fe(scene("problem1_case2.toml"));
  ASSERT_TRUE(fe.ok) << fe.reason;
  const flexkane::RunDifference d = flexkane::compare_runs(r, fe);
  EXPECT_LE(d.tip_max, tol) << c.why;
  EXPECT_LE(d.trajectory_max, tol) << c.why;
  EXPECT_LE(c.error, tol);
  // And the estimate is not below the error it estimates (measured: 9.2 mm estimated at 20 ms
  // for nonlinear 2x1, 7.3 mm tip and 5.3 mm path against the FE).
  EXPECT_GE(c.error, std::max(d.tip_max, d.trajectory_max)) << c.why;
}

// The set's own error leaves the step nothing: no run is made, and why says so.
TEST(FixedStepChoice, NothingLeftForTheStep) {
  Scene s = scene("problem2.toml");
  RunResult reference;
  reference.ok = true;  // not looked at: nothing runs
  const flexkane::FixedStepChoice c = flexkane::choose_fixed_step(s, 1e-3, 2e-3, reference, INFINITY, {});
  EXPECT_FALSE(c.chosen);
  EXPECT_TRUE(c.probes.empty());
  EXPECT_NE(c.why.find("leaves nothing"), std::string::npos) << c.why;
}

// Where the scene reader refuses generalized-alpha (a prescribed motion's state is not second
// order, docs/stepper_choice.md), auto does not offer it: the one predicate is the reader's own
// check, so that auto follows when the reader allows it.
TEST(FixedStepChoice, NotOfferedWhereTheSceneRefusesTheStepper) {
  const Scene spin = scene("spinup_kane1987.toml");
  const std::string refusal = flexkane::stepper_refusal(spin, flexkane::Stepper::generalized_alpha);
  Scene asked = spin;
  asked.integrator.stepper = flexkane::Stepper::generalized_alpha;
  bool reader_refuses = false;
  try {
    flexkane::validate_scene(asked);
  } catch (const flexkane::InputError&) {
    reader_refuses = true;
  }
  EXPECT_EQ(!refusal.empty(), reader_refuses);
  const flexkane::FixedStepChoice c = flexkane::choose_fixed_step(spin, 1e-2, 0.0, RunResult{}, INFINITY, {});
  EXPECT_EQ(c.applies, refusal.empty());
  if (!c.applies) {
    EXPECT_TRUE(c.probes.empty());
  }
  EXPECT_TRUE(
      flexkane::stepper_refusal(scene("problem2.toml"), flexkane::Stepper::generalized_alpha).empty());
}

}  // namespace
