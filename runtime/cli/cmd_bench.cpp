// flexkane bench runs [--scenes DIR] [--out DIR] [--repeat N]: whole runs of the paper's
// scenes with rkf45 at rtol 1e-6 and 1e-9 and with the implicit steppers (msbdf, rk4imp fed by
// the generated Jacobians): wall and CPU time, steps, RHS and Jacobian evaluations.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace flexkane::cli {
namespace {

namespace fs = std::filesystem;

struct BenchArgs {
  std::string scenes = "scenes", out = "out/bench";
  std::string method = "present";
  int repeat = 3;
};

int run_bench_runs(const BenchArgs& a) {
  std::vector<std::string> files;
  for (const char* f : {"problem1_case1.toml", "problem1_case2.toml", "problem1_case3.toml", "problem2.toml"}) {
    const fs::path p = fs::path(a.scenes) / f;
    if (!fs::exists(p)) {
      std::cerr << "flexkane bench: " << p.string() << ": missing (give --scenes DIR)\n";
      return kBadInput;
    }
    files.push_back(p.string());
  }
  struct Setting {
    const char* stepper;
    double rtol;
  };
  const Setting settings[] = {{"rkf45", 1e-6}, {"rkf45", 1e-9}, {"msbdf", 1e-6}, {"msbdf", 1e-9}, {"rk4imp", 1e-6}};
  std::ostringstream csv, md;
  csv << "scene,method,stepper,rtol,status,wall_s,cpu_s,steps,rhs_evals,jacobian_evals,ns_per_rhs\n";
  md << "| scene | stepper | rtol | status | wall s (best of " << a.repeat << ") | steps | RHS evals | Jacobians | ns/RHS |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& file : files) {
    Scene base = load_scene(file);
    base.method = a.method;
    for (const auto& st : settings) {
      Scene s = base;
      s.integrator.stepper = st.stepper;
      s.integrator.rtol = st.rtol;
      s.integrator.atol = st.rtol * 1e-2;
      SimulateOptions o;
      o.kernels = kernel_options(true);
      o.mass_health = false;  // the per-sample LU is not part of the integration
      RunResult best;
      for (int k = 0; k < std::max(1, a.repeat); ++k) {
        RunResult r = simulate_modal(s, o);
        if (k == 0 || r.wall_s < best.wall_s) best = std::move(r);
      }
      const std::string name = fs::path(file).stem().string();
      const long jac = best.extra.value("jacobian_evals", 0L);
      const double ns = 1e9 * best.cpu_s / static_cast<double>(std::max(1L, best.rhs_evals));
      char line[512];
      std::snprintf(line, sizeof line, "%s,%s,%s,%g,%s,%.4f,%.4f,%ld,%ld,%ld,%.0f\n", name.c_str(), a.method.c_str(), st.stepper,
                    st.rtol, best.ok ? "ok" : best.failure.c_str(), best.wall_s, best.cpu_s, best.steps, best.rhs_evals, jac, ns);
      csv << line;
      std::snprintf(line, sizeof line, "| %s | %s | %g | %s | %.4f | %ld | %ld | %ld | %.0f |\n", name.c_str(), st.stepper, st.rtol,
                    best.ok ? "ok" : best.failure.c_str(), best.wall_s, best.steps, best.rhs_evals, jac, ns);
      md << line;
      std::cerr << line;
    }
  }
  fs::create_directories(a.out);
  write_file_atomic((fs::path(a.out) / "runs.csv").string(), csv.str());
  write_file_atomic((fs::path(a.out) / "runs.md").string(), md.str());
  std::cout << md.str();
  return kOk;
}

}  // namespace

Runner add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* bench = app.add_subcommand("bench", "whole-run benchmarks");
  bench->require_subcommand(1);
  auto* runs = bench->add_subcommand("runs", "the paper's scenes with rkf45 (rtol 1e-6, 1e-9) and implicit steppers");
  runs->add_option("--scenes", a->scenes, "directory with the paper's scenes (default ./scenes)");
  runs->add_option("--out", a->out, "output directory for runs.csv and runs.md (default out/bench)");
  runs->add_option("--method", a->method, "present | present-sym | classical");
  runs->add_option("--repeat", a->repeat, "repetitions per setting; the best wall time is kept (default 3)");
  return [a, runs]() -> int {
    if (runs->parsed()) return run_bench_runs(*a);
    return kBadInput;
  };
}

}  // namespace flexkane::cli
