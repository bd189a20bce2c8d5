// The one sampling loop of every method, modal and FE: it steps to the end time, stopping only at
// load breakpoints (and, for comparisons, at every sample), records the output samples inside or at
// the end of the accepted steps (docs/dense_output.md: the output interval never limits the step),
// ends the run at a stop request (interrupt.hpp) and reports progress.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>

#include "flexkane/ode_system.hpp"
#include "flexkane/progress.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

// What a method gives the loop: its accepted steps, and its samples inside them.
class SteppedMethod {
 public:
  virtual ~SteppedMethod() = default;
  // One accepted step from t() towards t_stop, never past it (a method with fixed steps may stop
  // short of it). A failure ends the run; the state at t() stays the last good one.
  virtual Failure step(double t_stop) = 0;
  virtual double t() const = 0;  // s, where the latest accepted step ended (0 before the first)
  virtual long steps() const = 0;  // accepted steps so far
  // A sample or a breakpoint within this of t() is at t() (s): the FE's fixed steps end at n h, its
  // samples fall at k interval, equal up to rounding.
  virtual double time_tolerance() const { return 0; }
  // Records the sample at ts: the state at t() (at_step_end), else interpolated inside the latest
  // accepted step. A failure ends the run at ts (the sample is recorded where it has a value).
  virtual Failure sample(double ts, bool at_step_end) = 0;
};

// The output samples: t_k = k interval for k = 0, 1, ..., and the end time last.
struct SampleTimes {
  double t_end = 0, interval = 0;  // s
  double operator()(long k) const { return std::min(t_end, static_cast<double>(k) * interval); }
  // How many samples a whole run records (to reserve for them; the loop decides).
  long count() const { return static_cast<long>(std::ceil(t_end / interval)) + 1; }
};

struct SamplingOptions {
  bool stop_at_samples = false;   // every step stops at the next sample (no interpolation)
  bool keep_interrupted = false;  // a stop request ends the run (failure "interrupted"), else throws Interrupted
  std::function<void(const RunProgress&)> progress;  // after every sample; may be empty
};

struct SamplingEnd {
  Failure failure;         // none: the end time was reached
  bool at_sample = false;  // the failure is a sample's (at failure.t), not a step's
};

// Samples t = 0, then steps and samples to scene.output.t_end.
SamplingEnd step_and_sample(SteppedMethod& method, const Scene& scene, const SamplingOptions& options);

}  // namespace flexkane
