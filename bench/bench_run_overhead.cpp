// Whole-run overhead (issue 25 item 4, docs/kernel_bench.md "Whole-run overhead"): a whole run's
// cpu_s as the work-precision sweep counts it (flexkane::run with the sweep's options: no mass
// columns; the model's set-up and the integration, not the kernel's lookup nor writing), for cheap
// runs of Problem 2 whose cost is set-up and samples rather than kernels. Each benchmark is one
// run per iteration; its time is the run's own cpu_s (manual time), so that the figures are the
// sweep's. The output interval is the argument (ms); a run of one step (t_end = one step) gives
// the set-up.
//   FLEXKANE_CACHE_DIR=build/kernel-cache build/bench/bench_run_overhead
//       [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
// With FLEXKANE_OVERHEAD_COLUMNS=1 the runs write the mass columns as `flexkane simulate` does.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "flexkane/run.hpp"
#include "flexkane/scene_io.hpp"

namespace {

const flexkane::Scene& problem2() {
  static const flexkane::Scene s =
      flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem2.toml");
  return s;
}

// The lead's cheap run: generalized-alpha at h (20 ms unless given), rtol 1e-6 (the sweep's settings).
flexkane::Scene alpha_scene(flexkane::Method method, int ns, int nb, double h = 0.02) {
  flexkane::Scene s = problem2();
  s.method = method;
  s.stretch = ns;
  s.bending = nb;
  s.stretch_treatment = flexkane::StretchTreatment::dynamic;
  s.integrator.stepper = flexkane::Stepper::generalized_alpha;
  s.integrator.step = h;
  s.integrator.rtol = 1e-6;
  s.integrator.atol = 1e-8;
  return s;
}

flexkane::Scene rkf45_scene() {
  flexkane::Scene s = problem2();
  s.integrator.stepper = flexkane::Stepper::rkf45;
  s.integrator.rtol = 1e-4;
  s.integrator.atol = 1e-6;
  return s;
}

flexkane::Scene fe_scene() {
  flexkane::Scene s = problem2();
  s.method = flexkane::Method::fe;
  s.fe.elements = 2;
  s.fe.time_step = 0.02;
  return s;
}

// One run per iteration at output interval range(0) ms; range(1) != 0: t_end is one step.
void run_scene(benchmark::State& state, flexkane::Scene scene) {
  scene.output.interval = static_cast<double>(state.range(0)) * 1e-3;
  if (state.range(1)) {
    const double h = scene.method == flexkane::Method::fe ? scene.fe.time_step : scene.integrator.step;
    scene.output.t_end = h > 0 ? h : 0.02;
  }
  flexkane::SimulateOptions o;
  o.mass_health = std::getenv("FLEXKANE_OVERHEAD_COLUMNS") != nullptr;
  flexkane::run(scene, o);  // a first run loads (or compiles) the kernel
  long samples = 0, steps = 0, rhs = 0;
  for (auto _ : state) {
    const flexkane::RunResult r = flexkane::run(scene, o);
    if (!r.ok) {
      state.SkipWithError(("run failed: " + r.reason).c_str());
      return;
    }
    state.SetIterationTime(r.cpu_s);
    samples = static_cast<long>(r.history.rows.size());
    steps = r.steps;
    rhs = r.rhs_evals;
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs"] = static_cast<double>(rhs);
}

using flexkane::Method;

void args(benchmark::internal::Benchmark* b) {
  b->UseManualTime()->Unit(benchmark::kMicrosecond);
  b->Args({10, 0})->Args({20, 0})->Args({100, 0})->Args({1000, 0})->Args({10, 1});
}

BENCHMARK_CAPTURE(run_scene, present_0x1_alpha20, alpha_scene(Method::present, 0, 1))->Apply(args);
BENCHMARK_CAPTURE(run_scene, present_2x3_alpha20, alpha_scene(Method::present, 2, 3))->Apply(args);
BENCHMARK_CAPTURE(run_scene, nonlinear_2x3_alpha20, alpha_scene(Method::nonlinear, 2, 3))->Apply(args);
BENCHMARK_CAPTURE(run_scene, consistent_1x2_alpha20, alpha_scene(Method::consistent, 1, 2))->Apply(args);
// The runs that decide Problem 2's levels in docs/fastest.md (issue 25 part 4, docs/kernel_bench.md
// "Whole-run overhead of the sweep's cheapest runs"): 40 ms steps, 1 501 samples.
BENCHMARK_CAPTURE(run_scene, present_1x2_alpha40, alpha_scene(Method::present, 1, 2, 0.04))->Apply(args);
BENCHMARK_CAPTURE(run_scene, nonlinear_1x2_alpha40, alpha_scene(Method::nonlinear, 1, 2, 0.04))->Apply(args);
BENCHMARK_CAPTURE(run_scene, consistent_1x2_alpha40, alpha_scene(Method::consistent, 1, 2, 0.04))
    ->Apply(args);
BENCHMARK_CAPTURE(run_scene, consistent_2x3_alpha40, alpha_scene(Method::consistent, 2, 3, 0.04))
    ->Apply(args);
// The tip's 0.1 % (nonlinear 4x6 at 10 ms: one sample a step), the path's 0.3 % (3x4 at 10 ms) and
// the sweep's largest set (6x10 at 4 ms; 13 and 19 coordinates: the small factorizations' dynamic
// size).
BENCHMARK_CAPTURE(run_scene, nonlinear_4x6_alpha10, alpha_scene(Method::nonlinear, 4, 6, 0.01))->Apply(args);
BENCHMARK_CAPTURE(run_scene, nonlinear_3x4_alpha10, alpha_scene(Method::nonlinear, 3, 4, 0.01))->Apply(args);
BENCHMARK_CAPTURE(run_scene, nonlinear_6x10_alpha4, alpha_scene(Method::nonlinear, 6, 10, 0.004))->Apply(args);
BENCHMARK_CAPTURE(run_scene, present_2x3_rkf45_1e4, rkf45_scene())->Apply(args);
BENCHMARK_CAPTURE(run_scene, fe_2el_20ms, fe_scene())->Apply(args);

}  // namespace

BENCHMARK_MAIN();
