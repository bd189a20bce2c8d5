// The present kernels' two printings (issue 12; docs/kernel_bench.md "Loop form against
// straight-line code"): straight-line Horner code against the matrix-vector parts as loops on
// packed pairs (LoopPolicy, the generator's default), per call, at the same mode counts:
//   build-bench/bench/bench_loop_form [--benchmark_repetitions=3 --benchmark_report_aggregates_only=true]
// Names: loop_form/<modes>/<straight|loops>/<forcing|rigid_columns|mass|forcing_jacobian|rhs>; the
// kernels alone at bench_state's mid-flight state, and rhs the runtime's ModalSystem::rhs with the
// structured solve (loads, kinematics, forcing, rigid columns, solve, checks). Both printings are
// emitted in-process (EmitOptions::min_loop_block_entries 0 and the default), written to
// <build>/bench/loop-form/<modes>/ and compiled like `--kernel DIR` sets into their own cache
// <build>/bench/loop-form/cache. FLEXKANE_BENCH_LOOP_SIZES=1x2,2x3,... picks the sizes (default
// 1x2,2x3,3x5,4x8,6x10,10x20).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_state.hpp"
#include "flexkane/generator/emit.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"

namespace fg = flexkane::gen;
namespace fs = std::filesystem;

namespace {

using flexkane_bench::problem2;
using flexkane_bench::state;

// Problem 2's beam (Table 1) for the kernels alone; ModalSystem takes the scene's.
const flexkane::ParameterInputs kBeam{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};

struct Set {
  const fk_model_info* info = nullptr;
  std::vector<double> c;
};

// Emits, writes, compiles and loads one printing; info nullptr (and a message) when that fails.
Set make(const flexkane::ModelId& id, const char* form, int min_entries, const fs::path& root) {
  Set s;
  const std::string name = id.directory_name() + "/" + form;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const fg::EmittedKernelSet set = fg::emit_kernel_set(id, fg::EmitOptions{.min_loop_block_entries = min_entries});
    const fs::path dir = root / name;
    fg::write_kernel_set(set, dir.string());
    flexkane::KernelOptions o;
    o.cache_dir = (root / "cache").string();
    s.info = &flexkane::load_kernel_directory(dir.string(), o);
    std::fprintf(stderr, "[loop form] %s: %zu bytes of C++, ready (compiled if not cached) in %.1f s\n",
                 name.c_str(), set.text.size(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[loop form] skipping %s: %s\n", name.c_str(), e.what());
    s.info = nullptr;
    return s;
  }
  const auto p = flexkane::parameter_values(*s.info, flexkane::CantileverModes(), kBeam);
  s.c.assign(static_cast<std::size_t>(std::max(1, s.info->n_constants)), 0.0);
  flexkane::check_kernel_status(*s.info, FK_KERNEL_constants, s.info->constants(p.data(), s.c.data()));
  return s;
}

// One kernel of the set, called as the runtime calls it.
template <class Call>
void time_kernel(benchmark::State& st, const Set* s, int outputs, Call call) {
  const int n = s->info->n;
  const auto y = state(*s->info);
  std::vector<double> out(static_cast<std::size_t>(outputs), 0.0),
      loads(static_cast<std::size_t>(std::max(1, s->info->n_loads)), 1.0);
  // The status is checked once, at the benchmark's state, so that the loop times the kernel only.
  if (const int status = call(*s->info, y.data(), y.data() + n, loads.data(), s->c.data(), out.data());
      status != FK_OK) {
    const std::string why = "the kernel failed at the benchmark state (status " + std::to_string(status) + ")";
    st.SkipWithError(why.c_str());
    return;
  }
  for (auto _ : st) {
    call(*s->info, y.data(), y.data() + n, loads.data(), s->c.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

void BM_Forcing(benchmark::State& st, const Set* s) {
  time_kernel(st, s, s->info->n, [](const fk_model_info& i, const double* q, const double* u, const double* l,
                                    const double* c, double* out) { return i.forcing(1.0, q, u, l, c, out); });
}
void BM_RigidColumns(benchmark::State& st, const Set* s) {
  time_kernel(st, s, 3 * s->info->n,
              [](const fk_model_info& i, const double* q, const double*, const double*, const double* c,
                 double* out) { return i.mass_rigid_columns(q, c, out); });
}
void BM_Mass(benchmark::State& st, const Set* s) {
  time_kernel(st, s, s->info->n * s->info->n,
              [](const fk_model_info& i, const double* q, const double*, const double*, const double* c,
                 double* out) { return i.mass(q, c, out); });
}
void BM_ForcingJacobian(benchmark::State& st, const Set* s) {
  time_kernel(st, s, 2 * s->info->n * s->info->n,
              [](const fk_model_info& i, const double* q, const double* u, const double* l, const double* c,
                 double* out) { return i.forcing_jacobian(1.0, q, u, l, c, out); });
}
void BM_Rhs(benchmark::State& st, const Set* s) {
  flexkane_bench::time_modal_rhs(st, *s->info, problem2(), flexkane::MassSolve::structured);
}

std::vector<Set>& sets() {
  static std::vector<Set> s;
  return s;
}

void register_all() {
  const char* env = std::getenv("FLEXKANE_BENCH_LOOP_SIZES");
  const std::string list = env && *env ? env : "1x2,2x3,3x5,4x8,6x10,10x20";
  const fs::path root = fs::path(FLEXKANE_BINARY_DIR) / "bench" / "loop-form";
  sets().reserve(64);  // the benchmarks keep pointers into it
  std::istringstream in(list);
  for (std::string size; std::getline(in, size, ',');) {
    flexkane::ModelId id;
    id.variant = flexkane::Variant::present;
    if (std::sscanf(size.c_str(), "%dx%d", &id.n_stretch, &id.n_bending) != 2) {
      std::fprintf(stderr, "[loop form] FLEXKANE_BENCH_LOOP_SIZES: %s is not MxN\n", size.c_str());
      continue;
    }
    const Set* forms[2] = {};
    const char* names[2] = {"straight", "loops"};
    const int entries[2] = {0, fg::EmitOptions{}.min_loop_block_entries};
    for (int k = 0; k < 2; ++k) {
      sets().push_back(make(id, names[k], entries[k], root));
      forms[k] = sets().back().info ? &sets().back() : nullptr;
    }
    // The two printings of each measurement side by side.
    const std::pair<const char*, void (*)(benchmark::State&, const Set*)> kernels[] = {
        {"forcing", BM_Forcing}, {"rigid_columns", BM_RigidColumns}, {"mass", BM_Mass},
        {"forcing_jacobian", BM_ForcingJacobian}, {"rhs", BM_Rhs}};
    for (const auto& [kernel, fn] : kernels)
      for (int k = 0; k < 2; ++k)
        if (forms[k])
          benchmark::RegisterBenchmark(("loop_form/" + size + "/" + names[k] + "/" + kernel).c_str(), fn, forms[k]);
  }
}

}  // namespace

int main(int argc, char** argv) { return flexkane_bench::run_benchmarks(argc, argv, register_all); }
