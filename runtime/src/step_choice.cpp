// generalized-alpha at a fixed step chosen from an error target (mode_selection.hpp's
// choose_fixed_step): the step's own error estimated by Richardson from runs at halved steps,
// never assumed.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "flexkane/errors.hpp"
#include "flexkane/mode_selection.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane {

namespace {

// The longest step tried, and how many halvings below it: 40 ms down to 0.3 ms, the range of the
// work-precision sweep's fixed steps (docs/fastest.md) and a little beyond at both ends.
constexpr double kLongestStep = 0.04;
constexpr int kHalvings = 7;
// A second-order method's ratio of successive differences is 4; the estimate never assumes a
// faster convergence, and a ratio below this shows none worth extrapolating from.
constexpr double kOrderRatio = 4.0;
constexpr double kLeastRatio = 1.5;

}  // namespace

std::string stepper_refusal(const Scene& scene, Stepper stepper) {
  Scene s = scene;
  s.integrator.stepper = stepper;
  s.integrator.step = 0;
  try {
    validate_scene(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

namespace {

// Whether the runs at levels j, j+1, j+2 estimate level j's step error within tol; fills the
// choice when they do.
bool estimate_at(std::size_t j, const std::vector<RunResult>& runs, const std::vector<StepProbe>& probes,
                 double tol, const RunResult& reference, FixedStepChoice& c) {
  if (!probes[j].ok || !probes[j + 1].ok || !probes[j + 2].ok) return false;
  const double dj = probes[j + 1].difference_from_coarser, dj1 = probes[j + 2].difference_from_coarser;
  const double ratio = dj1 > 0 ? dj / dj1 : kOrderRatio;
  if (!(ratio >= kLeastRatio)) return false;
  const double r = std::min(ratio, kOrderRatio);
  const double step_error = dj * r / (r - 1);
  const double direct = largest_difference(runs[j], reference);
  const double error = std::max(c.model_error + step_error, direct);
  if (!(error <= tol)) return false;
  c.chosen = true;
  c.step = probes[j].step;
  c.step_error = step_error;
  c.observed_order = std::log2(ratio);
  c.reference_difference = direct;
  c.error = error;
  c.cpu_s = probes[j].cpu_s;
  return true;
}

}  // namespace

FixedStepChoice choose_fixed_step(const Scene& scene, double tol, double model_error,
                                  const RunResult& reference, double cpu_to_beat,
                                  const SimulateOptions& options) {
  FixedStepChoice c;
  c.model_error = model_error;
  std::ostringstream why;
  if (const std::string refusal = stepper_refusal(scene, Stepper::generalized_alpha); !refusal.empty()) {
    c.applies = false;
    c.why = "not run: the scene refuses generalized-alpha (" + refusal + ")";
    return c;
  }
  if (!reference.ok) {
    c.why = "not run: the reference did not run to the end";
    return c;
  }
  if (!(model_error < tol)) {
    why << "not run: the set's own error estimate " << model_error << " m leaves nothing of " << tol
        << " m for the step";
    c.why = why.str();
    return c;
  }
  SimulateOptions o = options;
  o.mass_health = false;
  o.progress = {};
  o.keep_interrupted = true;
  std::vector<RunResult> runs;
  const double longest = std::min(kLongestStep, scene.output.t_end / 10);
  for (int k = 0; k <= kHalvings && !c.chosen; ++k) {
    // Level k - 2 is the coarsest still to be estimated; one that costs more than a candidate
    // already within tol cannot win, and finer ones cost more still.
    const StepProbe* coarsest = k >= 2 ? &c.probes[static_cast<std::size_t>(k - 2)] : nullptr;
    if (coarsest && coarsest->cpu_s > cpu_to_beat) {
      why << "stopped before " << longest / std::ldexp(1.0, k) << " s: the run at " << coarsest->step
          << " s costs " << coarsest->cpu_s << " s CPU, more than the cheapest candidate within " << tol
          << " m (" << cpu_to_beat << " s)";
      break;
    }
    Scene s = scene;
    s.integrator.stepper = Stepper::generalized_alpha;
    s.integrator.step = longest / std::ldexp(1.0, k);
    s.integrator.rtol = c.rtol;
    s.integrator.atol = c.atol;
    RunResult r = simulate_modal(s, o);
    if (was_interrupted(r)) {
      why << "stopped: the generalized-alpha run at " << s.integrator.step << " s was " << r.reason;
      c.why = why.str();
      c.interrupted = true;
      c.interrupted_run = std::move(r);
      return c;
    }
    StepProbe p{s.integrator.step, r.ok, r.failure, r.cpu_s, NAN};
    if (r.ok && k > 0 && runs.back().ok) p.difference_from_coarser = largest_difference(runs.back(), r);
    c.probes.push_back(p);
    runs.push_back(std::move(r));
    if (k >= 2) estimate_at(static_cast<std::size_t>(k - 2), runs, c.probes, tol, reference, c);
  }
  if (c.chosen) {
    why << "the longest step whose estimated error is within " << tol << " m: " << c.step << " s, the set's "
        << model_error << " m plus the step's " << c.step_error << " m (Richardson from the runs at it, "
        << c.step / 2 << " and " << c.step / 4 << " s, observed order " << c.observed_order
        << "), against the reference " << c.reference_difference << " m";
  } else if (why.tellp() == 0) {
    why << "no step from " << longest << " s down to " << longest / std::ldexp(1.0, kHalvings)
        << " s is estimated within " << tol << " m";
  }
  c.why = why.str();
  return c;
}

nlohmann::json fixed_step_record(const FixedStepChoice& c) {
  nlohmann::json j = {{"chosen", c.chosen}, {"why", c.why}, {"newton_rtol", c.rtol}, {"newton_atol", c.atol}};
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  j["model_error_m"] = num(c.model_error);
  if (c.chosen)
    j.update({{"step_s", c.step},
              {"step_error_m", c.step_error},
              {"observed_order", c.observed_order},
              {"reference_difference_m", c.reference_difference},
              {"error_estimate_m", c.error},
              {"cpu_s", c.cpu_s}});
  j["probes"] = nlohmann::json::array();
  for (const StepProbe& p : c.probes) {
    nlohmann::json r = {{"step_s", p.step}, {"ok", p.ok}, {"cpu_s", p.cpu_s}};
    if (!p.ok) r["failure"] = p.failure;
    if (std::isfinite(p.difference_from_coarser)) r["difference_from_coarser_m"] = p.difference_from_coarser;
    j["probes"].push_back(r);
  }
  return j;
}

}  // namespace flexkane
