// What the kernel benchmarks share: Problem 2's scene (Seo & Yoo Table 1, scenes/problem2.toml)
// and one plausible mid-flight state, so that every benchmark binary times the same point; and
// their main(), which registers its benchmarks at run time (the sets are found or built then).
#pragma once

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane_bench {

inline const flexkane::Scene& problem2() {
  static const flexkane::Scene s =
      flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem2.toml");
  return s;
}

// State [q; qdot] of the set's size: small elastic coordinates (stretch 1e-5, bending 1e-3, in
// the units of q), rigid speeds of order one, the rotation angle at 0.9 rad. Seeded: the same
// numbers in every run.
inline std::vector<double> state(const fk_model_info& info) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = info.n;
  std::vector<double> y(2 * n);
  for (int i = 0; i < n; ++i) {
    const double a = i < info.n_stretch ? 1e-5 : i < n - 3 ? 1e-3 : 1.0;
    y[i] = a * U(rng);
    y[n + i] = (i < n - 3 ? 10 * a : 1.0) * U(rng);
  }
  y[n - 1] = 0.9;
  return y;
}

// Times the runtime's whole right-hand side (loads, kinematics, forcing, mass solve, checks) at
// that state; skips with the reason when it fails there. t moves by 1e-9 s a call so that the
// loads are evaluated afresh and nothing is hoisted out of the loop.
inline void time_modal_rhs(benchmark::State& st, const fk_model_info& info, const flexkane::Scene& scene,
                           flexkane::MassSolve solve) {
  flexkane::ModalSystem sys(info, scene, solve);
  auto y = state(info);
  std::vector<double> dy(y.size());
  if (sys.rhs(1.0, y.data(), dy.data()) != 0) {
    st.SkipWithError(("rhs failed at the benchmark state: " + sys.failure().reason).c_str());
    return;
  }
  double t = 1.0;
  for (auto _ : st) {
    sys.rhs(t, y.data(), dy.data());
    benchmark::DoNotOptimize(dy.data());
    benchmark::ClobberMemory();
    t += 1e-9;
  }
}

// Google Benchmark's main with the binary's own registration (the kernel sets it times are
// found or generated at run time, so the benchmarks cannot be registered statically).
inline int run_benchmarks(int argc, char** argv, void (*register_benchmarks)()) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace flexkane_bench
