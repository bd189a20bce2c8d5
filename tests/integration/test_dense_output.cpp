// Dense output (issue 12; README "Dense output"): the steps go to the end time and stop only at
// load breakpoints, every sample is interpolated inside the accepted step that passed it.
// Checked on the four paper scenes (3 s of each, which covers Problem 2's rise, hold and fall
// breakpoints at 2 and 3 s) against runs whose steps stop at every sample (Interpolation::none).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::Interpolation;
using flexkane::RunResult;
using flexkane::Scene;
using flexkane::SimulateOptions;

Scene scene(const std::string& name, double t_end = 3.0) {
  Scene s = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name + ".toml");
  s.output.t_end = t_end;
  return s;
}

const char* const kScenes[] = {"problem1_case1", "problem1_case2", "problem1_case3", "problem2"};

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

RunResult run(const Scene& s, Interpolation interpolation, bool measure = false) {
  SimulateOptions o;
  o.mass_health = false;
  o.interpolation = interpolation;
  o.measure_interpolation = measure;
  return flexkane::simulate_modal(s, o);
}

// Every sample of the interpolated history against the history stepped to every sample: the tip
// deflection and the left end's position, each as a multiple of the run's tolerance on it,
// atol + rtol max|value|. Measured (3 s, the scenes' rtol 1e-8, atol 1e-10; printed below): the
// Runge-Kutta steppers within 0.8 tolerances (3e-13 to 3e-8 m), asserted at 5; msbdf up to 37 on
// the tip and 2 on the left end (up to 9e-7 m), asserted at 100: stopping at the samples changes
// its order and step history, so the stepped run is another run of the same accuracy. Dense and
// stepped runs are equally far from a run at 1e-12 (measured 1e-9 m on Problem 2, rkf45).
TEST(DenseOutput, AgreesWithSteppingToEverySampleOnThePaperScenes) {
  for (const char* name : kScenes)
    for (const char* stepper : {"rkf45", "rkck", "rk8pd", "msbdf", "rk4imp"})
      for (const char* treatment : {"dynamic", "quasi-static"}) {
        // rk4imp with condensed stretch modes fails on Problem 2 whether it stops at the samples
        // or not (the condensed solve does not converge at 0.9 s, at 1e-8 and 1e-7).
        if (std::string(stepper) == "rk4imp" && std::string(treatment) == "quasi-static" &&
            std::string(name) == "problem2")
          continue;
        Scene s = scene(name);
        s.integrator.stepper = flexkane::choice_named<flexkane::Stepper>(stepper);
        s.stretch_treatment = flexkane::choice_named<flexkane::StretchTreatment>(treatment);
        const RunResult dense = run(s, Interpolation::automatic);
        const RunResult stepped = run(s, Interpolation::none);
        const std::string what = std::string(name) + " " + stepper + " " + treatment;
        ASSERT_TRUE(dense.ok && stepped.ok) << what << ": " << dense.reason << " / " << stepped.reason;
        ASSERT_EQ(dense.history.rows.size(), stepped.history.rows.size()) << what;
        EXPECT_LE(dense.steps, stepped.steps) << what;
        const auto tip_d = column(dense, "tip_lateral"), tip_s = column(stepped, "tip_lateral");
        const auto xd = column(dense, "x_left"), xs = column(stepped, "x_left");
        const auto yd = column(dense, "y_left"), ys = column(stepped, "y_left");
        double tip_max = 0, r_max = 0, tip = 0, path = 0;
        for (std::size_t k = 0; k < tip_d.size(); ++k) {
          tip_max = std::max(tip_max, std::abs(tip_s[k]));
          r_max = std::max(r_max, std::hypot(xs[k], ys[k]));
          tip = std::max(tip, std::abs(tip_d[k] - tip_s[k]));
          path = std::max(path, std::hypot(xd[k] - xs[k], yd[k] - ys[k]));
        }
        const double tip_tol = s.integrator.atol + s.integrator.rtol * tip_max;
        const double path_tol = s.integrator.atol + s.integrator.rtol * r_max;
        std::printf("%s: %ld steps against %ld; tip %.2g m (%.2g tolerances), left end %.2g m (%.2g)\n",
                    what.c_str(), dense.steps, stepped.steps, tip, tip / tip_tol, path, path / path_tol);
        const double allowed = std::string(stepper) == "msbdf" ? 100 : 5;
        EXPECT_LT(tip, allowed * tip_tol) << what << ": tip " << tip << " m";
        EXPECT_LT(path, allowed * path_tol) << what << ": left end " << path << " m";
      }
}

// The step count no longer depends on the output interval (docs/spec.md "What fast means"): the same
// steps and evaluations at intervals 0.1, 0.01 and 0.003 s (the extended interpolation's own
// evaluations aside), with dynamic and with condensed stretch modes, whose sampling leaves the
// warm start and the kept matrix alone.
TEST(DenseOutput, StepCountDoesNotDependOnTheOutputInterval) {
  for (const char* name : {"problem1_case2", "problem2"})
    for (const char* stepper : {"rkf45", "rk8pd", "msbdf"})
      for (const char* treatment : {"dynamic", "quasi-static"}) {
        Scene s = scene(name);
        s.integrator.stepper = flexkane::choice_named<flexkane::Stepper>(stepper);
        s.stretch_treatment = flexkane::choice_named<flexkane::StretchTreatment>(treatment);
        std::vector<RunResult> runs;
        for (double interval : {0.1, 0.01, 0.003}) {
          s.output.interval = interval;
          runs.push_back(run(s, Interpolation::automatic));
          ASSERT_TRUE(runs.back().ok) << runs.back().reason;
        }
        const std::string what = std::string(name) + " " + stepper + " " + treatment;
        for (const RunResult& r : runs) {
          EXPECT_EQ(r.steps, runs[0].steps) << what;
          EXPECT_EQ(r.rhs_evals - r.extra["interpolation_evals"].get<long>(),
                    runs[0].rhs_evals - runs[0].extra["interpolation_evals"].get<long>())
              << what;
          EXPECT_DOUBLE_EQ(r.history.rows.back()[r.history.column("tip_lateral")], runs[0].history.rows.back()[runs[0].history.column("tip_lateral")])
              << what << ": the tip at 3 s";
        }
      }
}

// The interpolation error itself (SimulateOptions::measure_interpolation: at every interpolated
// sample, the interpolant against a tight rk8pd integration from the step's start, in units of
// the step's tolerance atol + rtol |y|, the worst component). Measured on Problem 2 with rkf45:
// cubic Hermite 140 tolerances at worst, the two-step quintic 1.6 (median 0.006); asserted: the
// quintic at least 20 times better than the cubic and within 5 tolerances at worst.
TEST(DenseOutput, TheTwoStepQuinticIsWithinTheTolerance) {
  Scene s = scene("problem2");
  const RunResult cubic = run(s, Interpolation::cubic, true);
  const RunResult quintic = run(s, Interpolation::quintic, true);
  ASSERT_TRUE(cubic.ok && quintic.ok);
  const double c = cubic.extra["interpolation_error"]["max"].get<double>();
  const double q = quintic.extra["interpolation_error"]["max"].get<double>();
  EXPECT_GT(quintic.extra["interpolation_error"]["samples"].get<long>(), 250);
  EXPECT_LT(q, 5.0) << "cubic " << c;
  EXPECT_LT(20 * q, c) << "quintic " << q;
}

// rk8pd's long steps: the two-step quintic is 2 900 tolerances off at worst on Problem 2; the
// interior derivatives take it to 310 (measured), at four more evaluations per sampled step.
TEST(DenseOutput, InteriorDerivativesRefineTheHighOrderStepper) {
  Scene s = scene("problem2");
  s.integrator.stepper = flexkane::Stepper::rk8pd;
  const RunResult quintic = run(s, Interpolation::quintic, true);
  const RunResult extended = run(s, Interpolation::extended, true);
  ASSERT_TRUE(quintic.ok && extended.ok);
  const double q = quintic.extra["interpolation_error"]["max"].get<double>();
  const double e = extended.extra["interpolation_error"]["max"].get<double>();
  EXPECT_LT(4 * e, q) << "extended " << e;
  EXPECT_GT(extended.extra["interpolation_evals"].get<long>(), 0);
  EXPECT_EQ(quintic.extra["interpolation_evals"].get<long>(), 0);
}

// The FE's adaptive mode: its step is no longer capped at the output interval, so its step
// count does not depend on it either; samples are cubic Hermite in time inside the steps.
TEST(DenseOutput, AdaptiveFeStepsDoNotDependOnTheOutputInterval) {
  Scene s = scene("problem2", 4.0);
  s.method = flexkane::Method::fe;
  s.fe.elements = 8;
  s.fe.adaptive = true;
  s.fe.time_step = 1e-3;
  s.integrator.rtol = 1e-6;
  s.integrator.atol = 0;
  std::vector<RunResult> runs;
  for (double interval : {0.1, 0.01}) {
    s.output.interval = interval;
    runs.push_back(flexkane::fe::simulate(s));
    ASSERT_TRUE(runs.back().ok) << runs.back().reason;
  }
  EXPECT_EQ(runs[0].steps, runs[1].steps);
  const std::size_t tip = runs[0].history.column("tip_lateral");
  EXPECT_EQ(runs[0].history.rows.back()[tip], runs[1].history.rows.back()[tip]);
  EXPECT_GT(runs[0].extra["max_step"].get<double>(), 0.01) << "a step longer than the interval";
}

// The FE's adaptive samples (cubic Hermite in time from q, v at the step's ends), on the four
// paper scenes (3 s, 8 elements, rtol 1e-6, atol 1e-9). fe::Options::measure_interpolation
// compares each interpolated q with one step of the scheme from the step's start to the sample,
// in the step control's units (atol + rtol L for positions): measured worst 0.23-0.35, median
// 0.03-0.09 (linear interpolation in place of the cubic: 29-38).
// Asserted: within 2 tolerances at worst.
// Printed as well: the histories against an adaptive run whose steps stop at every sample. The
// two take different steps (the stepped one about twice as many), so they differ by the
// second-order scheme's global errors (measured 35-550 times atol + rtol max|value|); against a
// tight run (rtol 1e-10) the interpolated run is 2-30 times less accurate than the stepped one,
// as its steps are twice as long, not because of the interpolation.
TEST(DenseOutput, AdaptiveFeSamplesAreWithinTheTolerance) {
  for (const char* name : kScenes) {
    Scene s = scene(name);
    s.method = flexkane::Method::fe;
    s.fe.elements = 8;
    s.fe.adaptive = true;
    s.integrator.rtol = 1e-6;
    s.integrator.atol = 1e-9;
    flexkane::fe::Options dense_options{s.fe.scheme};
    dense_options.measure_interpolation = true;
    flexkane::fe::Options stepped_options{dense_options.scheme};
    stepped_options.stop_at_samples = true;
    const RunResult dense = flexkane::fe::simulate(s, dense_options);
    const RunResult stepped = flexkane::fe::simulate(s, stepped_options);
    ASSERT_TRUE(dense.ok && stepped.ok) << name << ": " << dense.reason << " / " << stepped.reason;
    ASSERT_EQ(dense.history.rows.size(), stepped.history.rows.size()) << name;
    const auto tip_d = column(dense, "tip_lateral"), tip_s = column(stepped, "tip_lateral");
    const auto xd = column(dense, "x_left"), xs = column(stepped, "x_left");
    const auto yd = column(dense, "y_left"), ys = column(stepped, "y_left");
    double tip_max = 0, r_max = 0, tip = 0, path = 0;
    for (std::size_t k = 0; k < tip_d.size(); ++k) {
      tip_max = std::max(tip_max, std::abs(tip_s[k]));
      r_max = std::max(r_max, std::hypot(xs[k], ys[k]));
      tip = std::max(tip, std::abs(tip_d[k] - tip_s[k]));
      path = std::max(path, std::hypot(xd[k] - xs[k], yd[k] - ys[k]));
    }
    const nlohmann::json& e = dense.extra["interpolation_error"];
    std::printf("FE %s: %ld steps against %ld; interpolation error max %.2g, median %.2g tolerances (%ld "
                "samples); against the stepped run: tip %.2g m, left end %.2g m (%.2g, %.2g tolerances)\n",
                name, dense.steps, stepped.steps, e["max"].get<double>(), e["median"].get<double>(),
                e["samples"].get<long>(), tip, path, tip / (s.integrator.atol + s.integrator.rtol * tip_max),
                path / (s.integrator.atol + s.integrator.rtol * r_max));
    EXPECT_LT(dense.steps, stepped.steps) << name;
    EXPECT_GT(e["samples"].get<long>(), 200) << name;
    EXPECT_LT(e["max"].get<double>(), 2.0) << name;
  }
}

}  // namespace
