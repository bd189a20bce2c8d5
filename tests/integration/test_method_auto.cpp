// `--method auto --tol X` tells the truth about its error (issue 25 item 5; docs/stepper_choice.md
// "--method auto"): the chosen run is within its estimated error of the converged FE, within X when
// it claims to be, and the choice record says what was run and why. Problem 1 case 1 (the torque at
// the free end, where the cantilever modes converge slowly), to 4 s: there main's estimate (the next
// richer nonlinear set as the reference) chose present-sym 0x4 at 3 mm with an estimate of 2.9 mm,
// and that run is 7.5 mm from the FE. `--modes auto --tol X` (select_modes) takes the same reference and
// estimate for the scene's one method: there main's neighbour estimate chose consistent 0x4 at 10 ms
// with an estimate of 2.8 mm, and that run is 7.3 mm from the FE.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fe_reference.hpp"
#include "flexkane/mode_selection.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::MethodSelection;
using flexkane::RunResult;
using flexkane::Scene;

Scene short_case1() {
  Scene s = flexkane::test::shipped_scene("problem1_case1");
  s.output.t_end = 4.0;
  return s;
}

const RunResult& fe() {
  static const RunResult r = flexkane::test::converged_fe(short_case1());
  return r;
}

double error_vs_fe(const RunResult& r) {
  const flexkane::RunDifference d = flexkane::compare_runs(r, fe());
  return std::max(d.tip_max, d.trajectory_max);
}

// The record: the reference with its own error, every candidate with an estimate or a note, the
// chosen one among them, and the command's run that very candidate's run.
void check_record(const MethodSelection& sel, const Scene& scene) {
  ASSERT_TRUE(sel.reference_checked) << sel.reference_why;
  EXPECT_GT(sel.reference_error, 0);
  EXPECT_NEAR(sel.reference_error, sel.reference_mode_error + sel.reference_step_error, 1e-15);
  ASSERT_GE(sel.chosen, 0) << sel.why;
  double candidates_cpu = 0;
  for (const auto& c : sel.candidates) {
    candidates_cpu += c.cpu_s;
    if (c.ok) {
      EXPECT_NEAR(c.error, c.reference_difference + sel.reference_error, 1e-12);
    } else {
      EXPECT_FALSE(c.note.empty());
    }
  }
  EXPECT_GE(sel.cpu_s, candidates_cpu + sel.reference_cpu_s - 1e-3);
  const auto& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
  EXPECT_EQ(scene.method, c.method);
  EXPECT_EQ(scene.stretch, c.stretch);
  EXPECT_EQ(scene.bending, c.bending);
  EXPECT_EQ(scene.integrator.step, c.step);
  ASSERT_TRUE(sel.chosen_run.has_value());
  EXPECT_EQ(sel.chosen_run->cpu_s, c.cpu_s);  // the run the choice made, not a second one
  const nlohmann::json j = flexkane::method_selection_record(sel);
  for (const char* key : {"tol_m", "reference", "candidates", "chosen", "stepper", "why", "cpu_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"error_estimate_m", "within_tol", "method", "stretch", "bending", "stepper"})
    EXPECT_TRUE(j["chosen"].contains(key)) << key;
  EXPECT_TRUE(j["reference"].contains("error_estimate_m"));
}

TEST(MethodAuto, ChosenRunWithinItsEstimateOfTheFeWhereMainsEstimateWasNot) {
  const double tol = 3e-3;
  Scene scene = short_case1();
  const MethodSelection sel = flexkane::select_method(scene, tol, {}, true, true);
  check_record(sel, scene);
  ASSERT_TRUE(fe().ok) << fe().reason;
  const auto& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
  const double e = error_vs_fe(*sel.chosen_run);
  EXPECT_TRUE(sel.within) << sel.why;
  EXPECT_LE(e, c.error) << sel.why;
  EXPECT_LE(e, tol) << sel.why;
}

// Below what the estimate can show, the choice says so (within false) and its estimate is still
// not below the chosen run's error.
TEST(MethodAuto, SaysSoWhereItCannotShowTheTolerance) {
  const double tol = 1e-3;
  Scene scene = short_case1();
  const MethodSelection sel = flexkane::select_method(scene, tol, {}, true, true);
  check_record(sel, scene);
  const auto& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
  const double e = error_vs_fe(*sel.chosen_run);
  EXPECT_LE(e, c.error) << sel.why;
  if (!sel.within) {
    EXPECT_GT(c.error, tol);
    EXPECT_NE(sel.why.find("no candidate is shown within"), std::string::npos) << sel.why;
    EXPECT_FALSE(flexkane::method_selection_record(sel)["chosen"]["within_tol"].get<bool>());
  } else {
    EXPECT_LE(e, tol) << sel.why;
  }
}

// --modes auto for consistent at 3 mm: the chosen set is within its estimate of the FE and within X,
// where the richer-neighbour estimate claimed 0x4 (2.8 mm estimated, 7.3 mm from the FE).
TEST(ModesAuto, ChosenSetWithinTheToleranceOfTheFeWhereTheNeighbourEstimateWasNot) {
  const double tol = 3e-3;
  Scene scene = short_case1();
  scene.method = flexkane::Method::consistent;
  const flexkane::ModeSelection sel = flexkane::select_modes(scene, tol, {}, true, true);
  ASSERT_TRUE(sel.estimate.has_value());
  const MethodSelection& ms = *sel.estimate;
  ASSERT_TRUE(ms.reference_checked) << ms.reference_why;
  ASSERT_GE(ms.chosen, 0) << ms.why;
  for (const auto& c : ms.candidates) {
    EXPECT_EQ(c.method, flexkane::Method::consistent);
    if (c.ok) {
      EXPECT_NEAR(c.error, c.reference_difference + ms.reference_error, 1e-12);
    }
  }
  const auto& c = ms.candidates[static_cast<std::size_t>(ms.chosen)];
  EXPECT_EQ(scene.method, flexkane::Method::consistent);
  EXPECT_EQ(scene.stretch, c.stretch);
  EXPECT_EQ(scene.bending, c.bending);
  EXPECT_EQ(sel.modes.stretch, c.stretch);
  EXPECT_EQ(sel.modes.bending, c.bending);
  ASSERT_TRUE(sel.chosen_run.has_value());
  EXPECT_EQ(sel.chosen_run->cpu_s, c.cpu_s);  // the command's run, not made again
  EXPECT_TRUE(sel.modes.converged) << sel.modes.why;
  const double e = error_vs_fe(*sel.chosen_run);
  EXPECT_LE(e, c.error) << sel.modes.why;
  EXPECT_LE(e, tol) << sel.modes.why;
  const nlohmann::json j = flexkane::mode_selection_record(sel);
  for (const char* key : {"reference", "candidates", "chosen", "within_tol", "comparisons", "trials",
                          "stepper", "stretch_treatment", "cpu_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["within_tol"].get<bool>());
}

// The walk at the first finer step starts again from the smallest set (docs/stepper_choice.md "`--modes
// auto` against the estimated-error reference", "Follow-ups"): at 40 ms every set's error is about the step's
// own (0.08 m on Problem 2), so the 40 ms walk's moves say little about the modes, and resuming at 10 ms from
// where it ended (5x2) reached 5x3 (chosen at 20 ms, 6.7 ms of CPU) where 2x3 at 20 ms (3.9 ms) is within 1 %
// of the peak tip by its estimate too. Shared with --method auto.
TEST(ModesAuto, FinerStepsWalkFromTheSmallestSetAndFindTheCheaperSet) {
  const double tol = 0.0326;  // 1 % of Problem 2's peak tip deflection
  Scene scene = flexkane::test::shipped_scene("problem2");
  scene.method = flexkane::Method::nonlinear;
  const flexkane::ModeSelection sel = flexkane::select_modes(scene, tol, {}, true, true);
  ASSERT_TRUE(sel.estimate.has_value());
  const MethodSelection& ms = *sel.estimate;
  ASSERT_GE(ms.chosen, 0) << ms.why;
  ASSERT_TRUE(ms.within) << ms.why;
  const auto& chosen = ms.candidates[static_cast<std::size_t>(ms.chosen)];
  // The first finer step (10 ms; the search reached it) has its walk from the smallest set.
  const auto ran = [&](int st, int bn, double h) {
    return std::any_of(ms.candidates.begin(), ms.candidates.end(), [&](const auto& c) {
      return c.stretch == st && c.bending == bn && std::abs(c.step - h) < 1e-12;
    });
  };
  ASSERT_TRUE(ran(chosen.stretch, chosen.bending, 0.01)) << ms.why;
  EXPECT_TRUE(ran(0, 1, 0.01)) << "no walk from 0x1 at 0.01 s; chosen " << chosen.stretch << "x"
                               << chosen.bending;
  // The cheapest within the tolerance, and a set smaller than the 5x3 the resumed walk took.
  for (const auto& c : ms.candidates)
    if (c.ok && c.error <= tol) {
      EXPECT_GE(c.cpu_s, chosen.cpu_s);
    }
  EXPECT_LT(chosen.stretch + chosen.bending, 5 + 3) << ms.why;
  EXPECT_LE(chosen.error, tol);
}

// --modes auto's condensed comparison (a stepper given: no generalized-alpha, whose runs are
// dynamic), on the chosen candidate injected: Problem 1 case 2 to 3 s, nonlinear 2x2 with rkck, where
// condensing the stretch modes (760 and 2 280 rad/s) changes the outputs by 16 um and saves
// most of the explicit stepper's steps (measured 3.8 times less CPU). The condensed run replaces the
// dynamic one only within what the candidate's estimate leaves of the tolerance.
struct Injected {
  Scene scene;
  flexkane::MethodCandidate chosen;
  flexkane::ModeSelection sel;
};
Injected injected(double error) {
  Injected in{flexkane::test::shipped_scene("problem1_case2"), {}, {}};
  in.scene.output.t_end = 3.0;
  in.scene.method = flexkane::Method::nonlinear;
  in.scene.stretch = 2;
  in.scene.bending = 2;
  in.scene.integrator.stepper = flexkane::Stepper::rkck;
  in.scene.stretch_treatment = flexkane::StretchTreatment::dynamic;
  in.chosen.method = in.scene.method;
  in.chosen.stretch = 2;
  in.chosen.bending = 2;
  in.chosen.ok = true;
  in.chosen.error = error;
  in.sel.chosen_run = flexkane::simulate_modal(in.scene, {});
  in.chosen.cpu_s = in.sel.chosen_run->cpu_s;
  return in;
}

TEST(ModesAuto, CondensedRunReplacesTheDynamicOneOnlyWithinWhatTheEstimateLeaves) {
  const double tol = 1e-3;
  using flexkane::StretchTreatment;
  // Half the tolerance left: condensed, cheaper, and its run is the command's run.
  Injected a = injected(0.5 * tol);
  ASSERT_TRUE(a.sel.chosen_run->ok) << a.sel.chosen_run->reason;
  const RunResult dynamic = *a.sel.chosen_run;
  flexkane::choose_condensed_treatment(a.scene, tol, {}, a.chosen, a.sel);
  const flexkane::TreatmentChoice& t = a.sel.treatment;
  ASSERT_TRUE(t.compared) << t.why;
  EXPECT_EQ(t.cpu_dynamic, dynamic.cpu_s);
  ASSERT_LT(t.difference, 0.5 * tol) << t.why;            // measured 16 um
  ASSERT_LT(t.cpu_quasi_static, t.cpu_dynamic) << t.why;  // measured 3.8 times less
  EXPECT_EQ(t.treatment, StretchTreatment::quasi_static) << t.why;
  EXPECT_EQ(a.scene.stretch_treatment, StretchTreatment::quasi_static);
  ASSERT_TRUE(a.sel.chosen_run.has_value());
  EXPECT_EQ(a.sel.chosen_run->extra["stretch_treatment"], "quasi-static");
  EXPECT_EQ(a.sel.chosen_run->cpu_s, t.cpu_quasi_static);
  EXPECT_EQ(t.difference, flexkane::largest_difference(dynamic, *a.sel.chosen_run));
  EXPECT_NE(t.why.find("within the 0.0005 m the dynamic set's estimate of 0.0005 m leaves of 0.001 m"),
            std::string::npos)
      << t.why;
  // The record's chosen run is the condensed one, its estimate the candidate's plus the difference.
  a.sel.tol = tol;
  a.sel.treatment_chosen = true;
  MethodSelection ms;
  ms.tol = tol;
  ms.candidates = {a.chosen};
  ms.chosen = 0;
  ms.within = true;
  a.sel.estimate = ms;
  const nlohmann::json r = flexkane::mode_selection_record(a.sel);
  EXPECT_EQ(r["chosen"]["stretch_treatment"], "quasi-static") << r["chosen"].dump();
  EXPECT_EQ(r["chosen"]["cpu_s"], a.sel.chosen_run->cpu_s);
  EXPECT_DOUBLE_EQ(r["chosen"]["error_estimate_m"].get<double>(), 0.5 * tol + t.difference);
  EXPECT_EQ(r["chosen"]["condensed_from"]["stretch_treatment"], "dynamic");
  EXPECT_EQ(r["chosen"]["condensed_from"]["cpu_s"], dynamic.cpu_s);
  EXPECT_EQ(r["stretch_treatment"]["chosen"], "quasi-static");
  // Less left than the two runs differ: dynamic stays, and so does its run.
  Injected b = injected(tol - 0.5 * t.difference);
  flexkane::choose_condensed_treatment(b.scene, tol, {}, b.chosen, b.sel);
  ASSERT_TRUE(b.sel.treatment.compared) << b.sel.treatment.why;
  ASSERT_GT(b.sel.treatment.difference, tol - b.chosen.error) << b.sel.treatment.why;
  EXPECT_EQ(b.sel.treatment.treatment, StretchTreatment::dynamic) << b.sel.treatment.why;
  EXPECT_EQ(b.scene.stretch_treatment, StretchTreatment::dynamic);
  EXPECT_EQ(b.sel.chosen_run->cpu_s, b.chosen.cpu_s);
  EXPECT_NE(b.sel.treatment.why.find("(more than the "), std::string::npos) << b.sel.treatment.why;
  // None left: not compared, no condensed run.
  Injected c = injected(tol);
  flexkane::choose_condensed_treatment(c.scene, tol, {}, c.chosen, c.sel);
  EXPECT_FALSE(c.sel.treatment.compared);
  EXPECT_EQ(c.sel.treatment.cpu_quasi_static, 0);
  EXPECT_EQ(c.scene.stretch_treatment, StretchTreatment::dynamic);
  EXPECT_EQ(c.sel.chosen_run->cpu_s, c.chosen.cpu_s);
  EXPECT_EQ(c.sel.treatment.why,
            "not compared: the dynamic set's estimate leaves none of the tolerance to condensing");
}

// The same comparison reached through select_modes: Problem 2 to 3 s at 1 cm with rkck given, where
// the walk chooses nonlinear 1x3 (estimate 8.6 mm). Condensing changes its outputs by 14 mm, more
// than the 1.4 mm the estimate leaves: dynamic, and the difference is that of the chosen run and the
// set's condensed run.
TEST(ModesAuto, GivenAStepperTheChosenSetWithStretchModesIsComparedCondensed) {
  const double tol = 0.01;
  Scene scene = flexkane::test::shipped_scene("problem2");
  scene.output.t_end = 3.0;
  scene.method = flexkane::Method::nonlinear;
  scene.integrator.stepper = flexkane::Stepper::rkck;
  const flexkane::ModeSelection sel = flexkane::select_modes(scene, tol, {}, true, false);
  ASSERT_TRUE(sel.estimate.has_value());
  const MethodSelection& ms = *sel.estimate;
  ASSERT_GE(ms.chosen, 0) << ms.why;
  ASSERT_TRUE(ms.within) << ms.why;
  const auto& c = ms.candidates[static_cast<std::size_t>(ms.chosen)];
  EXPECT_EQ(c.stepper, flexkane::Stepper::rkck);
  EXPECT_EQ(c.step, 0);
  ASSERT_GT(c.stretch, 0) << "the walk chose " << c.stretch << "x" << c.bending
                          << ": the branch is not reached";
  ASSERT_TRUE(sel.treatment_chosen);
  const flexkane::TreatmentChoice& t = sel.treatment;
  ASSERT_TRUE(t.compared) << t.why;
  EXPECT_EQ(t.cpu_dynamic, c.cpu_s);
  Scene condensed = scene;
  condensed.stretch_treatment = flexkane::StretchTreatment::quasi_static;
  ASSERT_TRUE(sel.chosen_run.has_value());
  const bool replaced = scene.stretch_treatment == flexkane::StretchTreatment::quasi_static;
  const RunResult q = flexkane::simulate_modal(condensed, {});
  Scene dynamic_scene = scene;
  dynamic_scene.stretch_treatment = flexkane::StretchTreatment::dynamic;
  const RunResult d = replaced ? flexkane::simulate_modal(dynamic_scene, {}) : *sel.chosen_run;
  EXPECT_NEAR(t.difference, flexkane::largest_difference(d, q), 1e-12);
  const bool rule = t.difference <= tol - c.error && t.cpu_quasi_static < t.cpu_dynamic;
  EXPECT_EQ(replaced, rule) << t.why;
  EXPECT_EQ(t.treatment, scene.stretch_treatment);
  EXPECT_EQ(sel.chosen_run->extra["stretch_treatment"], flexkane::to_string(scene.stretch_treatment));
  const nlohmann::json j = flexkane::mode_selection_record(sel);
  EXPECT_EQ(j["stretch_treatment"]["max_difference_m"], t.difference);
  EXPECT_EQ(j["stretch_treatment"]["chosen"], flexkane::to_string(scene.stretch_treatment));
}

// What bounds those walks' cost (the same file's finer_start): below the first finer step the walk
// starts again only from a set whose error can still fall within the tolerance by its two coarser
// runs (Problem 2 at 5 mm: from 2x3 at 2.5 ms, not 0x1, and it reaches 5x6, cheaper than the 6x6 the
// resumed walk took); where the reference's own error is above the tolerance (Problem 2 at 3.26 mm:
// 3.37 mm) no set can be shown within it, and no walk starts again.
TEST(ModesAuto, FinerStepsWalkAgainOnlyWhereACheaperSetCanBeWithin) {
  Scene scene = flexkane::test::shipped_scene("problem2");
  scene.method = flexkane::Method::nonlinear;
  const auto ran = [](const MethodSelection& ms, int st, int bn, double h) {
    return std::any_of(ms.candidates.begin(), ms.candidates.end(), [&](const auto& c) {
      return c.stretch == st && c.bending == bn && std::abs(c.step - h) < 1e-12;
    });
  };
  Scene tight = scene;
  const flexkane::ModeSelection a = flexkane::select_modes(tight, 0.005, {}, true, true);
  ASSERT_TRUE(a.estimate.has_value());
  const MethodSelection& ma = *a.estimate;
  ASSERT_TRUE(ma.within) << ma.why;
  EXPECT_TRUE(ran(ma, 0, 1, 0.01));
  EXPECT_TRUE(ran(ma, 2, 3, 0.0025)) << ma.why;
  EXPECT_FALSE(ran(ma, 0, 1, 0.0025)) << ma.why;
  const auto& ca = ma.candidates[static_cast<std::size_t>(ma.chosen)];
  EXPECT_LT(ca.stretch + ca.bending, 6 + 6) << ma.why;
  Scene floor = scene;
  const flexkane::ModeSelection b = flexkane::select_modes(floor, 0.00326, {}, true, true);
  ASSERT_TRUE(b.estimate.has_value());
  const MethodSelection& mb = *b.estimate;
  ASSERT_TRUE(mb.reference_checked) << mb.reference_why;
  ASSERT_GT(mb.reference_error, 0.00326) << mb.reference_why;
  EXPECT_FALSE(mb.within);
  for (double h : {0.01, 0.0025}) {
    EXPECT_FALSE(ran(mb, 0, 1, h)) << h << ": " << mb.why;
  }
}

}  // namespace
