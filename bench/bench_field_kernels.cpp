// Cost of the field models' right-hand side (docs/field_models.md), ns per call, beside the
// paper's method at the same mode counts, in one Google Benchmark run (nonlinear up to 6x10):
//   build/bench/bench_field_kernels [--benchmark_repetitions=3 --benchmark_report_aggregates_only=true]
// Names: field/<model>/n=<n>/<solve>. Every call is ModalSystem::rhs (loads from Problem 2's
// histories, kinematics, forcing, mass matrix, its factorization and solve, checks) at a
// plausible mid-flight state. The field models' M(q) is full and symmetric positive definite,
// so they are measured with Cholesky and with LU; present with its structured solve. Sets other
// than the shipped ones (4x8, 6x10, 10x20) are made on demand with the build's generator
// (FLEXKANE_GEN_EXE), skipped with a message when that fails; FLEXKANE_BENCH_ON_DEMAND=0 leaves
// them out; FLEXKANE_BENCH_FIELD_SIZES=2x3,6x10 picks sizes (no set of another size is made). Beside each
// field set's right-hand side: its Jacobian kernels and the kernels of a step and a sample
// (mass_forcing; mass_sample, outputs, mass_outputs) at the same state (FLEXKANE_BENCH_NO_JACOBIANS
// leaves them out).
// FLEXKANE_BENCH_KERNEL_DIRS adds sets from directories (register_directories).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "bench_state.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using flexkane_bench::problem2;
using flexkane_bench::state;

void BM_Rhs(benchmark::State& st, const fk_model_info* info, flexkane::MassSolve solve) {
  flexkane_bench::time_modal_rhs(st, *info, problem2(), solve);
}

// One kernel at the same state (the field models' analytic Jacobians, issue 25, against their
// right-hand side in the same run): forcing_jacobian, mass_jacobian or jacobians (and mass,
// jacobians' third part when it calls its parts); mass_forcing, a step's evaluation; mass_sample,
// outputs and mass_outputs, a sample's (docs/kernel_bench.md "What a sample's kernels cost"), on Problem
// 2's beam with the torque at 3 m and the force at 6 m, every load 1.
void BM_Jacobian(benchmark::State& st, const fk_model_info* info, int kernel) {
  if (kernel == FK_KERNEL_mass_outputs && !info->mass_outputs)  // an optional row (kernel_abi.h)
    return st.SkipWithError("the set has no mass_outputs (its samples call outputs and mass_sample)");
  const int n = info->n;
  const auto p = flexkane::parameter_values(*info, flexkane::CantileverModes(),
                                            flexkane::ParameterInputs{1.0, 1e4, 500.0, 10.0, 3.0, 6.0});
  std::vector<double> c(static_cast<std::size_t>(std::max(1, info->n_constants))), loads(std::max(1, info->n_loads), 1.0);
  std::vector<double> a(n, 0.5), out(static_cast<std::size_t>(4 * n * n));
  if (info->constants(p.data(), c.data()) != FK_OK) return st.SkipWithError("constants failed");
  const auto y = state(*info);
  const double *q = y.data(), *u = y.data() + n;
  auto call = [&](double t) {
    switch (kernel) {
      case FK_KERNEL_forcing_jacobian: return info->forcing_jacobian(t, q, u, loads.data(), c.data(), out.data());
      case FK_KERNEL_mass_jacobian: return info->mass_jacobian(q, c.data(), a.data(), out.data());
      case FK_KERNEL_mass:
        return info->mass(q, c.data(), out.data());
      case FK_KERNEL_mass_sample:  // optional rows: null means mass (kernel_abi.h)
        return (info->mass_sample ? info->mass_sample : info->mass)(q, c.data(), out.data());
      case FK_KERNEL_outputs:
        return info->outputs(q, u, c.data(), out.data());
      case FK_KERNEL_mass_outputs:
        return info->mass_outputs(q, u, c.data(), out.data());
      case FK_KERNEL_mass_forcing:
        return info->mass_forcing(t, q, u, loads.data(), c.data(), out.data());
      default: return info->jacobians(t, q, u, loads.data(), c.data(), a.data(), out.data());
    }
  };
  if (call(1.0) != FK_OK) return st.SkipWithError("the kernel failed at the benchmark state");
  double t = 1.0;
  for (auto _ : st) {
    call(t);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    t += 1e-9;
  }
}

const fk_model_info* set_for(flexkane::Variant variant, int n1, int n2) {
  const flexkane::ModelId r{.variant = variant, .n_stretch = n1, .n_bending = n2, .loads = {}};  // every load term
  flexkane::KernelOptions o;
  const char* env = std::getenv("FLEXKANE_BENCH_ON_DEMAND");
  o.allow_on_demand = !(env && std::string(env) == "0");
#ifdef FLEXKANE_GEN_EXE
  o.generator = {FLEXKANE_GEN_EXE};
#endif
  o.log = [](const std::string& m) { std::fprintf(stderr, "[on demand] %s\n", m.c_str()); };
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const fk_model_info* info = &flexkane::find_kernel(r, o);
    std::fprintf(stderr, "[kernels] %s ready in %.1f s\n", r.describe().c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return info;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[kernels] skipping %s: %s\n", r.describe().c_str(), e.what());
    return nullptr;
  }
}

// Sets written by `flexkane-gen ... --out DIR` (FLEXKANE_BENCH_KERNEL_DIRS, colon-separated), timed
// beside the others under dir/<model>/... (the right-hand side, forcing_jacobian and jacobians): e.g.
// other quadrature orders or another form of the node code, to compare in one run.
void register_directories() {
  const char* env = std::getenv("FLEXKANE_BENCH_KERNEL_DIRS");
  if (!env) return;
  std::string list = env;
  for (std::size_t at = 0; at <= list.size();) {
    const std::size_t end = std::min(list.find(':', at), list.size());
    const std::string dir = list.substr(at, end - at);
    at = end + 1;
    if (dir.empty()) continue;
    try {
      const fk_model_info* info = &flexkane::load_kernel_directory(dir);
      const std::string base = std::string("dir/") + info->model + "/n=" + std::to_string(info->n) + "/";
      benchmark::RegisterBenchmark((base + "cholesky").c_str(), BM_Rhs, info, flexkane::MassSolve::cholesky);
      if (!std::getenv("FLEXKANE_BENCH_NO_JACOBIANS"))
        for (int k : {FK_KERNEL_forcing_jacobian, FK_KERNEL_jacobians})
          benchmark::RegisterBenchmark((base + flexkane::kernel_name(static_cast<fk_kernel>(k))).c_str(),
                                       BM_Jacobian, info, k);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[kernels] skipping %s: %s\n", dir.c_str(), e.what());
    }
  }
}

void register_all() {
  register_directories();
  const std::pair<int, int> sizes[] = {{0, 1}, {2, 3}, {3, 5}, {4, 8}, {6, 10}, {10, 20}};
  const char* only = std::getenv("FLEXKANE_BENCH_FIELD_SIZES");  // e.g. "2x3,6x10": those sizes alone
  for (auto [n1, n2] : sizes) {
    if (only && std::string(",").append(only).append(",").find("," + std::to_string(n1) + "x" +
                                                               std::to_string(n2) + ",") == std::string::npos)
      continue;
    for (flexkane::Variant v : {flexkane::Variant::present, flexkane::Variant::consistent, flexkane::Variant::nonlinear}) {
      if (v == flexkane::Variant::nonlinear && n2 > 10) continue;  // issue 17 measures up to 6x10
      const fk_model_info* info = set_for(v, n1, n2);
      if (!info) continue;
      const std::string base = std::string("field/") + info->model + "/n=" + std::to_string(info->n) + "/";
      if (v == flexkane::Variant::present) {
        benchmark::RegisterBenchmark((base + "structured").c_str(), BM_Rhs, info, flexkane::MassSolve::structured);
      } else {
        benchmark::RegisterBenchmark((base + "cholesky").c_str(), BM_Rhs, info, flexkane::MassSolve::cholesky);
        if (v == flexkane::Variant::consistent)  // Cholesky and LU measured alike (docs/field_models.md)
          benchmark::RegisterBenchmark((base + "lu").c_str(), BM_Rhs, info, flexkane::MassSolve::lu);
        if (!std::getenv("FLEXKANE_BENCH_NO_JACOBIANS"))
          for (int k :
               {FK_KERNEL_mass, FK_KERNEL_forcing_jacobian, FK_KERNEL_mass_jacobian, FK_KERNEL_jacobians,
                FK_KERNEL_mass_forcing, FK_KERNEL_mass_sample, FK_KERNEL_outputs, FK_KERNEL_mass_outputs})
            benchmark::RegisterBenchmark((base + flexkane::kernel_name(static_cast<fk_kernel>(k))).c_str(), BM_Jacobian, info, k);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) { return flexkane_bench::run_benchmarks(argc, argv, register_all); }
