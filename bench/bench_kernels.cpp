// Kernel cost, ns per right-hand side (mass matrix, forcing, factorization, solve): the
// generated kernels through the runtime's system and through a fixed-size Eigen LU, against
// the hand-written Eigen implementation of Eqs. 27-31, in one Google Benchmark run.
//   build/bench/bench_kernels [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <map>
#include <random>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#ifdef FLEXKANE_HAVE_HANDWRITTEN
#include "handwritten_2x3.hpp"
#endif

namespace {

const flexkane::Scene& problem2() {
  static const flexkane::Scene s = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem2.toml");
  return s;
}

// A plausible mid-flight state: small elastic coordinates, rigid speeds of order one.
std::vector<double> state(const fk_model_info& info) {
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

// The runtime's right-hand side: kinematics, loads from their histories, forcing, mass
// (structured Woodbury solve, LU, or Cholesky), checks.
void BM_RuntimeRhs(benchmark::State& st, const char* model, flexkane::MassSolve solve) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  flexkane::ModalSystem sys(*info, problem2(), solve);
  auto y = state(*info);
  std::vector<double> dy(y.size());
  double t = 1.0;
  for (auto _ : st) {
    sys.rhs(t, y.data(), dy.data());
    benchmark::DoNotOptimize(dy.data());
    t += 1e-9;
  }
  st.counters["n"] = info->n;
}

// The generated kernels alone with a fixed-size Eigen LU: the same work as the hand-written
// right-hand side below (loads given, no checks).
template <int N>
void BM_GeneratedFixedLu(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  const auto& sc = problem2();
  const auto p = flexkane::parameter_values(*info, flexkane::CantileverModes(), {sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, 0, 0});
  std::vector<double> c(info->n_constants);
  info->constants(p.data(), c.data());
  auto y = state(*info);
  double loads[5] = {10, 0, 0, 1, 0};
  Eigen::Matrix<double, N, N> M = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> f = Eigen::Matrix<double, N, 1>::Zero();
  double dy[2 * N];
  for (auto _ : st) {
    info->kinematics(y.data(), y.data() + N, dy);
    info->mass(y.data(), c.data(), M.data());
    info->forcing(0.0, y.data(), y.data() + N, loads, c.data(), f.data());
    Eigen::Map<Eigen::Matrix<double, N, 1>>(dy + N) = M.partialPivLu().solve(f);
    benchmark::DoNotOptimize(dy);
  }
}

void BM_KernelMass(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  std::vector<double> c(info->n_constants, 1.0), M(info->n * info->n, 0.0);
  auto y = state(*info);
  for (auto _ : st) {
    info->mass(y.data(), c.data(), M.data());
    benchmark::DoNotOptimize(M.data());
  }
}

void BM_KernelForcing(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  std::vector<double> c(info->n_constants, 1.0), f(info->n, 0.0);
  auto y = state(*info);
  double loads[5] = {1, 1, 1, 1, 1};
  for (auto _ : st) {
    info->forcing(0.0, y.data(), y.data() + info->n, loads, c.data(), f.data());
    benchmark::DoNotOptimize(f.data());
  }
}

#ifdef FLEXKANE_HAVE_HANDWRITTEN
void BM_Handwritten2x3(benchmark::State& st) {
  const fk_model_info* info = flexkane::find_shipped_kernel("present_2x3");
  const auto& sc = problem2();
  const auto p = flexkane::parameter_values(*info, flexkane::CantileverModes(), {sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, 0, 0});
  std::map<std::string, double> named;
  for (int i = 0; i < info->n_params; ++i) named[info->params[i].name] = p[i];
  flexkane::reference::Handwritten2x3 hw(named);
  auto y = state(*info);
  double loads[5] = {10, 0, 0, 1, 0};
  double dy[16];
  for (auto _ : st) {
    hw.rhs(0.0, y.data(), loads, dy);
    benchmark::DoNotOptimize(dy);
  }
}
BENCHMARK(BM_Handwritten2x3);
#endif

void BM_GeneratedFixedLu2x3(benchmark::State& st) { BM_GeneratedFixedLu<8>(st, "present_2x3"); }
BENCHMARK(BM_GeneratedFixedLu2x3);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_2x3_structured, "present_2x3", flexkane::MassSolve::structured);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_2x3_lu, "present_2x3", flexkane::MassSolve::lu);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_sym_2x3_cholesky, "present_sym_2x3", flexkane::MassSolve::cholesky);
BENCHMARK_CAPTURE(BM_RuntimeRhs, classical_2x3_structured, "classical_2x3", flexkane::MassSolve::structured);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_3x5_structured, "present_3x5", flexkane::MassSolve::structured);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_3x5_lu, "present_3x5", flexkane::MassSolve::lu);
BENCHMARK_CAPTURE(BM_RuntimeRhs, present_sym_3x5_cholesky, "present_sym_3x5", flexkane::MassSolve::cholesky);
BENCHMARK_CAPTURE(BM_KernelMass, present_2x3, "present_2x3");
BENCHMARK_CAPTURE(BM_KernelForcing, present_2x3, "present_2x3");
BENCHMARK_CAPTURE(BM_KernelMass, present_3x5, "present_3x5");
BENCHMARK_CAPTURE(BM_KernelForcing, present_3x5, "present_3x5");

}  // namespace

BENCHMARK_MAIN();
