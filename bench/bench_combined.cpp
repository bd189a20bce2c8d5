// The combined kernels against the single kernels they replace (issue 15, docs/kernel_bench.md):
// ns per call of
//   combined/<model>/mass_forcing            against  separate/<model>/mass+forcing
//   combined/<model>/rigid_columns_forcing   against  separate/<model>/mass_rigid_columns+forcing
//   combined/<model>/jacobians               against  separate/<model>/forcing_jacobian+mass_jacobian+mass
// at Problem 2's beam and the benchmarks' mid-flight state, for present 2x3 and 3x5 (shipped),
// present 6x10 (made on demand with the build's flexkane-gen; skipped with a message when it
// cannot) and consistent 2x3, in one run.
//   build-bench/bench/bench_combined [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bench_state.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"

namespace {

using flexkane_bench::problem2;
using flexkane_bench::state;

struct Inputs {
  std::vector<double> c, y, loads, a;
};

Inputs inputs(const fk_model_info& info) {
  const auto& sc = problem2();
  const auto p =
      flexkane::parameter_values(info, flexkane::CantileverModes(),
                                 {sc.beam.rho, sc.beam.EA, sc.beam.EI, sc.beam.L, sc.beam.L / 2, sc.beam.L});
  Inputs in;
  in.c.assign(static_cast<std::size_t>(std::max(1, info.n_constants)), 0.0);
  flexkane::check_kernel_status(info, FK_KERNEL_constants, info.constants(p.data(), in.c.data()));
  in.y = state(info);
  in.loads.assign(5, 1.0);
  in.a.assign(static_cast<std::size_t>(info.n), 0.3);
  return in;
}

// The kernels `ids` called one after another into their own zeroed outputs, as the runtime did
// before the combined kernels (or one combined kernel).
void BM_Kernels(benchmark::State& st, const fk_model_info* info, std::vector<fk_kernel> ids) {
  const Inputs in = inputs(*info);
  const int n = info->n;
  const flexkane::KernelArguments args{1.0,     in.y.data(), in.y.data() + n, in.loads.data(),
                                       nullptr, in.c.data(), in.a.data()};
  const auto table = flexkane::kernel_table(*info);
  std::vector<std::vector<double>> out;
  for (fk_kernel id : ids) out.emplace_back(static_cast<std::size_t>(table[id].rows * table[id].cols), 0.0);
  for (auto _ : st) {
    for (std::size_t k = 0; k < ids.size(); ++k) flexkane::call_kernel(*info, ids[k], args, out[k].data());
    for (auto& o : out) benchmark::DoNotOptimize(o.data());
    benchmark::ClobberMemory();
  }
}

void register_set(const fk_model_info* info) {
  const std::string model = info->model;
  const std::vector<std::pair<fk_kernel, std::vector<fk_kernel>>> groups = {
      {FK_KERNEL_mass_forcing, {FK_KERNEL_mass, FK_KERNEL_forcing}},
      {FK_KERNEL_rigid_columns_forcing, {FK_KERNEL_mass_rigid_columns, FK_KERNEL_forcing}},
      {FK_KERNEL_jacobians, {FK_KERNEL_forcing_jacobian, FK_KERNEL_mass_jacobian, FK_KERNEL_mass}}};
  for (const auto& [combined, parts] : groups) {
    std::string separate;
    for (fk_kernel k : parts)
      separate += (separate.empty() ? "" : "+") + std::string(flexkane::kernel_name(k));
    benchmark::RegisterBenchmark(("separate/" + model + "/" + separate).c_str(), BM_Kernels, info, parts);
    benchmark::RegisterBenchmark(("combined/" + model + "/" + flexkane::kernel_name(combined)).c_str(),
                                 BM_Kernels, info, std::vector<fk_kernel>{combined});
  }
}

void register_all() {
  for (const char* model : {"present_2x3", "present_3x5"}) register_set(flexkane::find_shipped_kernel(model));
#ifdef FLEXKANE_GEN_EXE
  const flexkane::ModelId r{
      .variant = flexkane::Variant::present, .n_stretch = 6, .n_bending = 10, .loads = {}};
  flexkane::KernelOptions o;
  o.generator = {FLEXKANE_GEN_EXE};
  try {
    register_set(&flexkane::find_kernel(r, o));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[on demand] skipping %s: %s\n", r.describe().c_str(), e.what());
  }
#else
  std::fprintf(stderr, "[on demand] no generator in this build: present 6x10 left out\n");
#endif
  register_set(flexkane::find_shipped_kernel("consistent_2x3"));
}

}  // namespace

int main(int argc, char** argv) { return flexkane_bench::run_benchmarks(argc, argv, register_all); }
