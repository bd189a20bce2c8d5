// Running a scene with a modal method, the last layer of the integration path: the kernel for
// the scene, the system it integrates (ode_system.hpp), the stepper and driver (driver.hpp),
// sampling (sampling.hpp) and recording (result.hpp's Recorder), the summary. Run scenes of any
// method, the FE's too, through flexkane::run (run.hpp), which takes these options.
#pragma once

#include <functional>
#include <string>

#include "flexkane/driver.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/progress.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

struct SimulateOptions {
  KernelOptions kernels;
  // A kernel set linked into the program to run instead of looking one up: a shipped set, or
  // one you generated and compiled in, whose header fk_<model>.h declares fk_<model>_info.
  // It must fit the scene (method, mode counts, at least its load terms); else KernelError.
  const fk_model_info* model = nullptr;
  // A kernel set written by `flexkane generate --out DIR` to run instead of the shipped or
  // on-demand one; it must fit the scene (load_kernel_directory in kernel_directory.hpp).
  std::string kernel_directory;
  // Called at every output sample with the time reached and the steps taken; may be empty.
  std::function<void(const RunProgress&)> progress;
  // Extra history columns: mass health (det ratio, rcond) at every sample.
  bool mass_health = true;
  // Also the smallest singular value of M at every sample (an SVD each: for charts).
  bool mass_singular_value = false;
  // Keep the full state y = [q, u] of every sample in RunResult::states (for shapes).
  bool keep_states = false;
  // Dense output (docs/spec.md: the output interval never limits the step): steps go to the end time,
  // stopping only at load breakpoints, and samples are interpolated inside the accepted steps.
  // Interpolation::none stops every step at the samples instead (bsimp; for comparisons).
  Interpolation interpolation = Interpolation::automatic;
  // Measure the interpolation error at every interpolated sample against a tight integration
  // (rk8pd at 1e-3 of the tolerances) from the step's start: summary "interpolation_error", as
  // a multiple of the step's tolerance atol + rtol |y| (max over the components). A diagnostic:
  // its evaluations leave the trajectory alone but count in rhs_evals and cpu_s.
  bool measure_interpolation = false;
  // On a stop request (SIGINT, SIGTERM: interrupt.hpp) the run ends at its next step. false:
  // it throws Interrupted (batches, whose partial results mean nothing); true: it returns what it
  // computed, failure "interrupted" (status "interrupted" in the summary), as `flexkane
  // simulate` writes it.
  bool keep_interrupted = false;
};

// The kernel request a scene implies (method, modes, and with minimal_loads only the load
// terms its loads need; simulate_modal asks for that).
ModelId kernel_request(const Scene& scene, bool minimal_loads = true);

// Integrates scene with a modal method (present, present-sym, classical, consistent,
// nonlinear: is_modal(scene.method)); flexkane::run does this for every method. Never throws for a
// numerical failure: the result says what failed, when, and keeps the history up to there.
// Throws ModelError / KernelError for a scene or model that cannot be set up.
RunResult simulate_modal(const Scene& scene, const SimulateOptions& options = {});


}  // namespace flexkane
