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

#include <utility>
#include <vector>

#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"
#include "flexkane/simulate.hpp"

namespace flexkane {

// Integrates scene with scene.method. Never throws for a numerical failure: the result says what
// failed, when, and keeps the history up to there (RunResult::ok, failure, reason). Throws
// ModelError / KernelError for a scene or model that cannot be set up, EnvironmentError for
// method fe in a build without the FE, and Interrupted on a stop request unless
// options.keep_interrupted. For the FE, options.kernels, kernel_directory, model, mass_health,
// mass_singular_value, interpolation and mode_family do not apply (a kernel set is refused).
RunResult run(const Scene& scene, const SimulateOptions& options = {});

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
