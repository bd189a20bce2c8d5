// Kernel cost, ns per right-hand side (mass matrix, forcing, factorization, solve): the
// generated kernels through the runtime's system and through a fixed-size Eigen LU, against
// the hand-written Eigen implementation of Eqs. 27-31 (2x3) and against the generic Eigen
// evaluation of the same equations from modal-integral matrices (every size), in one Google
// Benchmark run.
//   build/bench/bench_kernels [--benchmark_filter=...] [--benchmark_repetitions=3]
// The size sweep (docs/kernel_bench.md) is the family
//   rhs/<model>/n=<n>/<path>:<solve>
// with path generated (ModalSystem::rhs on the generated kernels: loads from their histories,
// kinematics, forcing, mass solve, checks) or generic (GenericModal::rhs with the loads from
// the same histories), for every shipped set and for present 4x8, 6x10 and 10x20, which
// find_kernel makes on demand with the build's flexkane-gen (FLEXKANE_GEN_EXE; skipped with a
// message when it cannot). FLEXKANE_BENCH_ON_DEMAND=0 leaves the on-demand sets out.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_state.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#ifdef FLEXKANE_HAVE_HANDWRITTEN
#include "handwritten_2x3.hpp"
#endif
#ifdef FLEXKANE_HAVE_GENERIC
#include "generic_modal.hpp"
#endif

namespace {

using flexkane_bench::problem2;
using flexkane_bench::state;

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
}

// The generated kernels alone with a fixed-size Eigen LU: the same work as the hand-written
// right-hand side below (loads given, no checks).
template <int N>
void BM_GeneratedFixedLu(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  const auto& sc = problem2();
  const auto p = flexkane::parameter_values(*info, flexkane::CantileverModes(),
                                            {sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, 0, 0});
  std::vector<double> c(info->n_constants);
  flexkane::check_kernel_status(*info, FK_KERNEL_constants, info->constants(p.data(), c.data()));
  auto y = state(*info);
  double loads[5] = {10, 0, 0, 1, 0};
  Eigen::Matrix<double, N, N> M = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> f = Eigen::Matrix<double, N, 1>::Zero();
  double dy[2 * N];
  for (auto _ : st) {
    // The statuses are checked, as the runtime does.
    if (info->kinematics(y.data(), y.data() + N, dy) != FK_OK || info->mass(y.data(), c.data(), M.data()) != FK_OK ||
        info->forcing(0.0, y.data(), y.data() + N, loads, c.data(), f.data()) != FK_OK) {
      st.SkipWithError("a kernel failed");
      break;
    }
    Eigen::Map<Eigen::Matrix<double, N, 1>>(dy + N) = M.partialPivLu().solve(f);
    benchmark::DoNotOptimize(dy);
  }
}

void BM_KernelMass(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  std::vector<double> c(info->n_constants, 1.0), M(info->n * info->n, 0.0);
  auto y = state(*info);
  for (auto _ : st) {
    if (info->mass(y.data(), c.data(), M.data()) != FK_OK) {
      st.SkipWithError("the mass kernel failed");
      break;
    }
    benchmark::DoNotOptimize(M.data());
  }
}

void BM_KernelForcing(benchmark::State& st, const char* model) {
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  std::vector<double> c(info->n_constants, 1.0), f(info->n, 0.0);
  auto y = state(*info);
  double loads[5] = {1, 1, 1, 1, 1};
  for (auto _ : st) {
    if (info->forcing(0.0, y.data(), y.data() + info->n, loads, c.data(), f.data()) != FK_OK) {
      st.SkipWithError("the forcing kernel failed");
      break;
    }
    benchmark::DoNotOptimize(f.data());
  }
}

#ifdef FLEXKANE_HAVE_HANDWRITTEN
void BM_Handwritten2x3(benchmark::State& st) {
  const fk_model_info* info = flexkane::find_shipped_kernel("present_2x3");
  const auto& sc = problem2();
  const auto p = flexkane::parameter_values(*info, flexkane::CantileverModes(),
                                            {sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, 0, 0});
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

// ---------------------------------------------------------------- the size sweep

// Problem 2's scene with only the loads a kernel carries: the torque always; the force along
// n1 when the kernel has the Rn terms (every full set and the TRn sets), dropped for the T sets.
flexkane::Scene scene_for(const fk_model_info& info) {
  flexkane::Scene s = problem2();
  bool rn = false;
  for (int i = 0; i < info.n_loads; ++i) rn = rn || std::strcmp(info.load_names[i], "Rn1") == 0;
  if (!rn) {
    std::vector<flexkane::Load> keep;
    for (const auto& l : s.loads)
      if (l.kind == flexkane::Load::Kind::torque) keep.push_back(l);
    s.loads = keep;
  }
  return s;
}

std::string sweep_name(const fk_model_info& info, const char* path, const char* solve) {
  return std::string("rhs/") + info.model + "/n=" + std::to_string(info.n) + "/" + path + ":" + solve;
}

// (a) The generated kernels through the runtime's right-hand side.
void BM_SweepGenerated(benchmark::State& st, const fk_model_info* info, flexkane::MassSolve solve) {
  flexkane_bench::time_modal_rhs(st, *info, scene_for(*info), solve);
}

#ifdef FLEXKANE_HAVE_GENERIC
using flexkane::reference::GenericModal;

// (b) The generic Eigen evaluation: the same scene, beam, load histories and state. The loads
// come from the same histories (KernelLoads, into the kernel's slots, then into the generic's
// five), so both paths do the same work: loads, kinematics, forcing, mass, solve, checks.
void BM_SweepGeneric(benchmark::State& st, const fk_model_info* info, GenericModal::Solve solve) {
  const flexkane::Scene sc = scene_for(*info);
  const flexkane::KernelLoads loads(*info, sc);
  static const char* const names[5] = {"T", "Ra1", "Ra2", "Rn1", "Rn2"};
  std::vector<int> slot(static_cast<std::size_t>(info->n_loads), 0);
  GenericModal::LoadTerms terms{false, false, false};
  for (int i = 0; i < info->n_loads; ++i)
    for (int l = 0; l < 5; ++l)
      if (std::strcmp(info->load_names[i], names[l]) == 0) slot[static_cast<std::size_t>(i)] = l;
  for (int i = 0; i < info->n_loads; ++i) {
    const std::string nm = info->load_names[i];
    terms.torque = terms.torque || nm == "T";
    terms.force_a = terms.force_a || nm == "Ra1";
    terms.force_n = terms.force_n || nm == "Rn1";
  }
  const flexkane::ParameterInputs in{
      sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, loads.torque_location(), loads.force_location()};
  GenericModal g(info->n_stretch, info->n_bending, flexkane::CantileverModes(), in,
                 GenericModal::parse_variant(info->variant), terms);
  auto y = state(*info);
  std::vector<double> dy(y.size()), kl(static_cast<std::size_t>(std::max(1, info->n_loads)));
  double l5[5] = {0, 0, 0, 0, 0};
  double t = 1.0;
  auto once = [&] {
    loads.evaluate(t, kl.data());
    for (int i = 0; i < info->n_loads; ++i)
      l5[slot[static_cast<std::size_t>(i)]] = kl[static_cast<std::size_t>(i)];
    return g.rhs(t, y.data(), l5, dy.data(), solve);
  };
  if (once() != 0) {
    st.SkipWithError("generic rhs failed at the benchmark state");
    return;
  }
  for (auto _ : st) {
    once();
    benchmark::DoNotOptimize(dy.data());
    benchmark::ClobberMemory();
    t += 1e-9;
  }
}
#endif

// The sets of the sweep: every shipped set, then the on-demand present sets.
std::vector<const fk_model_info*> sweep_sets() {
  std::vector<const fk_model_info*> sets = flexkane::shipped_kernels();
  const char* env = std::getenv("FLEXKANE_BENCH_ON_DEMAND");
  if (env && std::string(env) == "0") return sets;
#ifdef FLEXKANE_GEN_EXE
  for (auto [n1, n2] : {std::pair{4, 8}, std::pair{6, 10}, std::pair{10, 20}}) {
    const flexkane::ModelId r{.variant = flexkane::Variant::present, .n_stretch = n1, .n_bending = n2, .loads = {}};
    flexkane::KernelOptions o;
    o.generator = {FLEXKANE_GEN_EXE};
    o.log = [](const std::string& m) { std::fprintf(stderr, "[on demand] %s\n", m.c_str()); };
    const auto t0 = std::chrono::steady_clock::now();
    try {
      sets.push_back(&flexkane::find_kernel(r, o));
      std::fprintf(stderr, "[on demand] %s ready in %.1f s\n", r.describe().c_str(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[on demand] skipping %s: %s\n", r.describe().c_str(), e.what());
    }
  }
#else
  std::fprintf(stderr, "[on demand] no generator in this build: the sweep has the shipped sets only\n");
#endif
  return sets;
}

void register_sweep() {
  for (const fk_model_info* info : sweep_sets()) {
    // The field models (consistent, nonlinear) have no generic path: bench_field_kernels.
    const std::string variant = info->variant;
    if (variant == "consistent" || variant == "nonlinear") continue;
    const bool sym = info->mass_symmetric != 0;
    if (sym) {
      benchmark::RegisterBenchmark(sweep_name(*info, "generated", "cholesky").c_str(), BM_SweepGenerated,
                                   info, flexkane::MassSolve::cholesky);
    } else {
      benchmark::RegisterBenchmark(sweep_name(*info, "generated", "structured").c_str(), BM_SweepGenerated,
                                   info, flexkane::MassSolve::structured);
    }
    benchmark::RegisterBenchmark(sweep_name(*info, "generated", "lu").c_str(), BM_SweepGenerated, info,
                                 flexkane::MassSolve::lu);
#ifdef FLEXKANE_HAVE_GENERIC
    if (sym) {
      benchmark::RegisterBenchmark(sweep_name(*info, "generic", "cholesky").c_str(), BM_SweepGeneric, info,
                                   GenericModal::Solve::cholesky);
    } else {
      benchmark::RegisterBenchmark(sweep_name(*info, "generic", "structured").c_str(), BM_SweepGeneric, info,
                                   GenericModal::Solve::structured);
    }
    benchmark::RegisterBenchmark(sweep_name(*info, "generic", "lu").c_str(), BM_SweepGeneric, info,
                                 GenericModal::Solve::lu);
#endif
  }
}

}  // namespace

int main(int argc, char** argv) { return flexkane_bench::run_benchmarks(argc, argv, register_sweep); }
