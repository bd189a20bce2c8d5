#include "flexkane/sampling.hpp"

#include <sstream>
#include <vector>

#include "flexkane/interrupt.hpp"

namespace flexkane {

SamplingEnd step_and_sample(SteppedMethod& method, const Scene& scene, const SamplingOptions& options) {
  const SampleTimes times{scene.output.t_end, scene.output.interval};
  const double t_end = times.t_end;
  const std::vector<double> breaks = load_breakpoints(scene, t_end);
  std::size_t next_break = 0;
  if (Failure f = method.sample(0, true); f.failed()) return {f, true};
  long sample = 1;
  while (true) {
    // A stop request (SIGINT, SIGTERM) ends the run at the last accepted step.
    if (const int signal = interrupt_signal()) {
      std::ostringstream at;
      at << "at t = " << method.t() << " s";
      if (!options.keep_interrupted) throw Interrupted(signal, at.str());
      return {{FailureKind::interrupted, "interrupted by " + signal_name(signal), method.t(), signal}, false};
    }
    const double tol = method.time_tolerance();
    while (next_break < breaks.size() && breaks[next_break] <= method.t() + tol) ++next_break;
    double t_stop = next_break < breaks.size() ? std::min(t_end, breaks[next_break]) : t_end;
    if (options.stop_at_samples) t_stop = std::min(t_stop, times(sample));
    if (Failure f = method.step(t_stop); f.failed()) return {f, false};
    const double t = method.t(), reach = method.time_tolerance();
    for (double ts = times(sample); ts <= t + reach; ts = times(++sample)) {
      if (Failure f = method.sample(ts, !(ts < t - reach)); f.failed()) return {f, true};
      if (options.progress) options.progress({ts, t_end, method.steps()});
      if (ts >= t_end) return {};
    }
  }
}

}  // namespace flexkane
