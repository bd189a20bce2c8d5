// The one front of a run, for every method: flexkane::run(scene, options) integrates a scene
// with its method (scene.method): the modal methods through their kernels (simulate.hpp), the FE
// reference through fe::simulate (fe.hpp), both on the one sampling loop (sampling.hpp) and into
// the one RunResult whose summary() is summary.json. The command line, the paper, the stability
// sweeps, the work-precision study and the Python module all run scenes through it.
//
//   #include "flexkane/run.hpp"
//   flexkane::Scene scene = flexkane::load_scene("scenes/problem2.toml");
//   flexkane::RunResult r = flexkane::run(scene);       // r.history, r.summary(), r.ok
//   flexkane::write_run("out/p2", r);                      // history.csv, summary.json
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"
#include "flexkane/simulate.hpp"

namespace flexkane {

// Integrates scene with scene.method. Never throws for a numerical failure: the result says what
// failed, when, and keeps the history up to there (RunResult::ok, failure, reason). Throws
// ModelError / KernelError for a scene or model that cannot be set up, EnvironmentError for
// method fe in a build without the FE, and Interrupted on a stop request unless
// options.keep_interrupted. For the FE, options.kernels, kernel_directory, model, mass_health,
// mass_singular_value and interpolation do not apply (a kernel set is refused), nor the scene's
// model.mode_family.
RunResult run(const Scene& scene, const SimulateOptions& options = {});

// A run whose model is a kernel set by directory (options.kernel_directory, as simulate --kernel
// DIR; else the scene's model.kernel): loads the set (compiled into the cache on first use) and
// gives the scene the set's method and mode counts, so that they need not be given again. One
// that says otherwise is refused, naming where it came from: a flag or keyword
// (scene.key_origins), or the scene file when the set is the file's own model.kernel (a set given
// from outside overrides the file's values, as flags do). Does nothing without a directory, or
// with options.model. Throws SceneError for a contradiction, KernelError for a bad set.
void take_model_from_kernel_set(Scene& scene, const SimulateOptions& options);

// `--modes auto` and `--method auto` with their tolerance `--tol` (Python: modes="auto",
// method="auto", tol=): the model a run chooses before it starts (mode_selection.hpp).
struct ModelChoice {
  bool method = false;  // the method, its mode set, stretch treatment and stepper (select_method)
  bool modes = false;   // the mode set, then the treatment and the stepper (select_modes)
  double tol = 1e-3;    // m, on the tip deflection and the left-end trajectory
  bool choose_treatment = true, choose_stepper = true;  // false: the scene's given ones stay
};
struct ChosenModel {
  nlohmann::json records = nlohmann::json::object();  // "method_selection", "mode_selection"
  std::vector<std::string> lines;                     // what was chosen and why, for the user
  // A stop request (SIGINT, SIGTERM, Ctrl-C) during the trials: the run it ended, whose history
  // so far is the result; nothing more is chosen or run.
  std::optional<RunResult> interrupted_run;
  // --method auto: the chosen candidate's run, made with the run's options (progress aside), so
  // that run_chosen does not make it again.
  std::optional<RunResult> chosen_run;
};
// Runs the choice's trials and writes the choice into the scene; the records go into the run's
// RunResult::extra (summary.json). Nothing without a choice.
ChosenModel choose_model(Scene& scene, const ModelChoice& choice, const SimulateOptions& options);
// The run of the chosen model: the trial a stop request ended (chosen.interrupted_run), else
// the chosen candidate's run when the choice made it (chosen.chosen_run), else run(scene, options);
// with the choice's records in its summary (RunResult::choice).
RunResult run_chosen(const Scene& scene, ChosenModel&& chosen, const SimulateOptions& options);

// Whether this build has the FE reference (method fe).
bool has_fe();

// The deformed beam of a finished run at each of its samples: the points (x, y) in N (m) at
// `points` equally spaced stations along the undeformed axis (0 to L), from the run's states (SimulateOptions::keep_states):
// the modal model's own kinematics (with the run's kernel set and mode family), or the FE's
// interpolation between its nodes.
using BeamPoints = std::vector<std::pair<double, double>>;
// Throws PreconditionError when the run kept no states or points < 2.
std::vector<BeamPoints> deformed_shapes(const Scene& scene, const RunResult& run, int points,
                                        const KernelOptions& kernels = {});

}  // namespace flexkane
