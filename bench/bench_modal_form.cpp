// The consistent model's two ways to evaluate its quartic terms (issue 11; docs/field_models.md
// "Quadrature or modal integrals (measured)"): Gauss quadrature at run time (the shipped kernels)
// against M(q) and f as polynomials with modal-integral coefficients (flexkane-gen --integrals
// modal), per call, at the same mode counts:
//   build-bench/bench/bench_modal_form [--benchmark_repetitions=3 --benchmark_report_aggregates_only=true]
// Names: modal_form/<modes>/<quadrature|modal|modal-table|modal-mass>/<mass|forcing|rhs> (modal:
// the polynomials as straight-line code; modal-table: as index tables and one loop; modal-mass:
// M straight-line, f by quadrature). mass and forcing are the
// kernels alone; rhs is ModalSystem::rhs (loads, kinematics, forcing, M, Cholesky, checks) at
// bench_field_kernels' mid-flight state. Both forms are emitted in-process here (generation time,
// source size and the modal form's term counts go to stderr and into the counters), written to
// <build>/bench/modal-form/<modes>/ and compiled like `--kernel DIR` sets into their own cache
// <build>/bench/modal-form/cache (the load time printed is the compile time on the first run;
// delete the cache to measure it again). FLEXKANE_BENCH_MODAL_SIZES=0x1,2x3,... picks the sizes
// (default 0x1,1x2,2x3,3x5,4x8,6x10; 10x20 is opt-in: its straight-line source is 25 MB), and
// FLEXKANE_BENCH_MODAL_FORMS=quadrature,modal-table the forms (default all four; "present" adds
// present's right-hand side at each size, for the ratio).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_state.hpp"
#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/field_emit.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"

namespace fg = flexkane::gen;
namespace fs = std::filesystem;

namespace {

using flexkane_bench::problem2;
using flexkane_bench::state;

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// Problem 2's beam (Table 1) for the kernels alone; ModalSystem takes the scene's.
const flexkane::ParameterInputs kBeam{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};

struct Set {
  const fk_model_info* info = nullptr;
  std::vector<double> c;
  std::map<std::string, double> counters;
};

const char* form_name(fg::SpanIntegrals form) {
  switch (form) {
    case fg::SpanIntegrals::quadrature:
      return "quadrature";
    case fg::SpanIntegrals::modal:
      return "modal";
    case fg::SpanIntegrals::modal_table:
      return "modal-table";
    case fg::SpanIntegrals::modal_mass:
      return "modal-mass";
  }
  return "";
}

// Emits, writes, compiles and loads one form; nullptr (and a message) when that fails.
Set make(const flexkane::ModelId& id, fg::SpanIntegrals form, const fs::path& root) {
  Set s;
  const std::string name = id.directory_name() + "/" + form_name(form);
  try {
    fg::FieldSpec spec = fg::field_spec(id);
    spec.integrals = form;
    auto t0 = clock_type::now();
    const fg::EmittedKernelSet set = fg::emit_field_kernel_set(id, spec);
    const double generate_s = since(t0);
    const fs::path dir = root / name;
    fg::write_kernel_set(set, dir.string());
    flexkane::KernelOptions o;
    o.cache_dir = (root / "cache").string();
    t0 = clock_type::now();
    s.info = &flexkane::load_kernel_directory(dir.string(), o);
    const double load_s = since(t0);
    std::fprintf(stderr,
                 "[modal form] %s: generated in %.2f s, %zu bytes of C++, loaded (compiled if not cached) in "
                 "%.1f s%s%s\n",
                 name.c_str(), generate_s, set.text.size(), load_s, set.modal_summary.empty() ? "" : "; ",
                 set.modal_summary.c_str());
    s.counters["source_bytes"] = static_cast<double>(set.text.size());
    for (const auto& [kernel, flops] : set.flops)
      if (kernel.rfind("modal ", 0) == 0) s.counters[kernel.substr(6) + "_flops"] = flops;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[modal form] skipping %s: %s\n", name.c_str(), e.what());
    s.info = nullptr;
    return s;
  }
  const auto p = flexkane::parameter_values(*s.info, flexkane::CantileverModes(), kBeam);
  s.c.assign(static_cast<std::size_t>(std::max(1, s.info->n_constants)), 0.0);
  s.info->constants(p.data(), s.c.data());
  return s;
}

void BM_Mass(benchmark::State& st, const Set* s) {
  const int n = s->info->n;
  const auto y = state(*s->info);
  std::vector<double> M(static_cast<std::size_t>(n * n), 0.0);
  for (auto _ : st) {
    s->info->mass(y.data(), s->c.data(), M.data());
    benchmark::DoNotOptimize(M.data());
    benchmark::ClobberMemory();
  }
  for (const auto& [k, v] : s->counters) st.counters[k] = v;
}

void BM_Forcing(benchmark::State& st, const Set* s) {
  const int n = s->info->n;
  const auto y = state(*s->info);
  std::vector<double> f(static_cast<std::size_t>(n), 0.0),
      loads(static_cast<std::size_t>(s->info->n_loads), 1.0);
  for (auto _ : st) {
    s->info->forcing(1.0, y.data(), y.data() + n, loads.data(), s->c.data(), f.data());
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  for (const auto& [k, v] : s->counters) st.counters[k] = v;
}

void BM_Rhs(benchmark::State& st, const Set* s) {
  flexkane_bench::time_modal_rhs(st, *s->info, problem2(), flexkane::MassSolve::cholesky);
}

// present's right-hand side at the same size (its structured solve), so that consistent's forms
// are compared with it in the same run (issue 25: consistent at most 4 times present's); shipped
// or made on demand by the build's generator, skipped with a message when that fails.
void BM_PresentRhs(benchmark::State& st, const fk_model_info* info) {
  flexkane_bench::time_modal_rhs(st, *info, problem2(), flexkane::MassSolve::structured);
}

const fk_model_info* present_set(int n1, int n2) {
  const flexkane::ModelId r{
      .variant = flexkane::Variant::present, .n_stretch = n1, .n_bending = n2, .loads = {}};
  flexkane::KernelOptions o;
#ifdef FLEXKANE_GEN_EXE
  o.generator = {FLEXKANE_GEN_EXE};
#endif
  try {
    return &flexkane::find_kernel(r, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[modal form] skipping %s: %s\n", r.describe().c_str(), e.what());
    return nullptr;
  }
}

std::vector<Set>& sets() {
  static std::vector<Set> s;
  return s;
}

void register_all() {
  const char* env = std::getenv("FLEXKANE_BENCH_MODAL_SIZES");
  std::string list = env && *env ? env : "0x1,1x2,2x3,3x5,4x8,6x10";
  const char* forms_env = std::getenv("FLEXKANE_BENCH_MODAL_FORMS");
  const std::string forms =
      std::string(",") + (forms_env && *forms_env ? forms_env : "quadrature,modal,modal-table,modal-mass") +
      ",";
  const fs::path root = fs::path(FLEXKANE_BINARY_DIR) / "bench" / "modal-form";
  sets().reserve(64);  // the benchmarks keep pointers into it
  std::istringstream in(list);
  for (std::string size; std::getline(in, size, ',');) {
    flexkane::ModelId id;
    id.variant = flexkane::Variant::consistent;
    if (std::sscanf(size.c_str(), "%dx%d", &id.n_stretch, &id.n_bending) != 2) {
      std::fprintf(stderr, "[modal form] FLEXKANE_BENCH_MODAL_SIZES: %s is not MxN\n", size.c_str());
      continue;
    }
    if (forms.find(",present,") != std::string::npos)
      if (const fk_model_info* info = present_set(id.n_stretch, id.n_bending))
        benchmark::RegisterBenchmark(("modal_form/" + size + "/present/rhs").c_str(), BM_PresentRhs, info);
    for (fg::SpanIntegrals form : {fg::SpanIntegrals::quadrature, fg::SpanIntegrals::modal,
                                   fg::SpanIntegrals::modal_table, fg::SpanIntegrals::modal_mass}) {
      if (forms.find(std::string(",") + form_name(form) + ",") == std::string::npos) continue;
      sets().push_back(make(id, form, root));
      const Set* s = &sets().back();
      if (!s->info) continue;
      const std::string base = "modal_form/" + size + "/" + form_name(form) + "/";
      benchmark::RegisterBenchmark((base + "mass").c_str(), BM_Mass, s);
      benchmark::RegisterBenchmark((base + "forcing").c_str(), BM_Forcing, s);
      benchmark::RegisterBenchmark((base + "rhs").c_str(), BM_Rhs, s);
    }
  }
}

}  // namespace

int main(int argc, char** argv) { return flexkane_bench::run_benchmarks(argc, argv, register_all); }
