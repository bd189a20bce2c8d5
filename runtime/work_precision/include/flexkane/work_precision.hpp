// Work against precision (issue 7): every method's CPU time against its error relative to a
// converged FE solution of the same scene. Used by `flexkane bench accuracy` and by the paper
// report; what it runs is a plan (a value), so that callers can say in prose what was run.
//
// Writes, into an output directory: work_precision.csv (method,setting,cpu_s,rhs_evals,
// error_tip,error_trajectory; errors in m, max over time against the reference), reference/
// (the reference run's history and summary), points_<method>.csv and front_<method>.csv (every
// run and its Pareto front), work_precision.{png,svg,gp} (log-log) and fastest.md.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

struct WorkPrecisionPlan {
  // The converged reference: the FE at a fine mesh and step.
  int reference_elements = 80;
  double reference_step = 2.5e-4;  // s
  double t_end_limit = 0;          // s; > 0 shortens the scene to at most this
  // The reference's own error, estimated by two refined FE runs (half its step; twice its
  // elements): their differences from the reference go into fastest.md, and a level below the
  // larger is marked.
  bool check_reference = false;
  // Modal runs: mode sets (stretch, bending) for present and present-sym, each with rkf45 at
  // every tolerance; with `more_steppers` also rk8pd at 1e-8 and msbdf at 1e-6; sets with
  // stretch modes also condensed (quasi-static stretch) at quasi_static_tolerances.
  std::vector<std::pair<int, int>> mode_sets;
  int max_bending = 5;  // sets with more bending modes are skipped
  std::vector<double> tolerances, quasi_static_tolerances;
  bool more_steppers = true;
  // The field models (consistent, nonlinear; docs/field_models.md): their mode sets, rkf45 at
  // every tolerance and, with more_steppers, rk8pd at 1e-8 (no condensed stretch: their stretch
  // equations are not affine in q1).
  std::vector<std::string> field_methods = {"consistent", "nonlinear"};
  std::vector<std::pair<int, int>> field_mode_sets;
  // ... also with sdirk4 at these tolerances, and condensed (rkf45 at quasi_static_tolerances);
  // the large sets once each with rk8pd, sdirk4 and condensed rkck at large_tolerance.
  std::vector<double> implicit_tolerances = {1e-4, 1e-6};
  std::vector<std::pair<int, int>> field_large_mode_sets;
  double large_tolerance = 1e-6;
  // The implicit generalized-alpha (docs/stepper_choice.md "generalized-alpha") at the FE's
  // fixed steps: present at its mode sets alpha_present_sets, the field methods at
  // alpha_field_sets (dynamic stretch; rho_infinity the scene's).
  std::vector<double> alpha_steps;
  std::vector<std::pair<int, int>> alpha_present_sets, alpha_field_sets;
  // The static-correction mode family (issue 25, docs/field_models.md): these methods and sets
  // again with it, rkf45 at 1e-2, 1e-4 and 1e-6 and rk8pd at 1e-8, on scenes with a load away from the
  // root (consistent and nonlinear only with the loads at the free end: docs/scenes.md).
  std::vector<std::string> static_correction_methods = {"present", "consistent", "nonlinear"};
  std::vector<std::pair<int, int>> static_correction_mode_sets;
  // The classical method: 2x3, rkf45 at every tolerance.
  // FE runs: every element count x step, generalized-alpha; energy-momentum too at steps of at
  // least energy_momentum_min_step (it stays stable where generalized-alpha without dissipation
  // fails; both count).
  std::vector<int> fe_elements;
  std::vector<double> fe_steps;
  double energy_momentum_min_step = 4e-3;  // s
  // The accuracy levels of fastest.md, as fractions of the reference's peak |tip_lateral|
  // (issue 25's Targets: 10 % down to 0.1 %); the path table uses the same levels in m.
  std::vector<double> accuracy_levels = {0.1, 0.03, 0.01, 0.003, 0.001};
  // Runs at once (0: one per core). Each run's CPU time is its own thread's, so the chart is
  // the same; only the wall time falls.
  int threads = 0;
};

// The plan `flexkane bench accuracy` runs; quick: fewer settings and at most 3 s (for tests).
WorkPrecisionPlan default_work_precision_plan(bool quick);

// Halves the FE's finest step of the sweep (at most twice) while it stays at least twice the
// reference's step, so that a finer reference (`--ref-step`) also gets FE runs that resolve the
// levels it can now decide; with the default reference (0.25 ms) the steps are unchanged.
void widen_fe_steps_to_reference(WorkPrecisionPlan& plan);

struct WorkPoint {
  std::string method, setting;
  double cpu_s = 0;
  long rhs_evals = 0;
  double error_tip = 0, error_trajectory = 0;  // m; NaN when the run did not reach the end
  bool ok = false;
};

struct WorkPrecisionResult {
  WorkPrecisionPlan plan;
  bool reference_ok = false;
  double peak_tip = 0;  // m, the reference's max over time |tip_lateral| (the levels' scale)
  struct ReferenceCheck {
    int elements = 0;
    double step = 0, cpu_s = 0;
    bool ok = false;
    double tip = NAN, path = NAN;  // m, max over time difference from the reference
  };
  std::vector<ReferenceCheck> reference_checks;
  std::string reference_reason;  // why the reference failed (then nothing else was run)
  std::vector<WorkPoint> points;
  // "Which run reaches an accuracy fastest": per level, the cheapest modal run and the cheapest
  // FE run within it, their ratio and the target (modal at most a third of the FE; goal a
  // tenth); rows, header first (also written as fastest.md).
  std::vector<std::vector<std::string>> fastest;
  // The same for the left-end path error (max over time of the left end's distance).
  std::vector<std::vector<std::string>> fastest_path;
};

// Runs the plan on `scene` (its method is ignored) and writes the files above into out_dir.
// `name` labels the chart. `log` (may be empty) receives one line per run. Throws what the
// runs throw for a scene that cannot be set up; a failed reference is reported, not thrown.
WorkPrecisionResult run_work_precision(const Scene& scene, const std::string& name,
                                       const WorkPrecisionPlan& plan, const std::string& out_dir,
                                       const KernelOptions& kernels,
                                       const std::function<void(const std::string&)>& log = {});

// The reference run's scene: `scene` cut to the plan's t_end limit, the FE with the plan's
// reference elements and step. The command line checks it (validate_scene) before any work.
Scene reference_scene(const Scene& scene, const WorkPrecisionPlan& plan);

// How many runs the plan makes besides the reference (for progress); the static-correction runs
// only with the scene they apply to.
std::size_t planned_runs(const WorkPrecisionPlan& plan, const Scene* scene = nullptr);

// The rows of `fastest` (path: of `fastest_path`) for these points, levels in m.
// A level below `reference_error` (m) is marked as below the reference's own error estimate.
std::vector<std::vector<std::string>> fastest_table(const std::vector<WorkPoint>& points, double peak_tip,
                                                    const std::vector<double>& levels, bool path,
                                                    double reference_error = 0);

// The "fastest run per accuracy" rows as a Markdown table (what fastest.md holds).
std::string fastest_markdown(const std::vector<std::vector<std::string>>& rows);

}  // namespace flexkane
