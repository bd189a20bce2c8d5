// flexkane bench runs [--scenes DIR] [--out DIR] [--repeat N]: whole runs of the paper's
// scenes with rkf45 and rk8pd (the default stepper of these runs, docs/stepper_choice.md) at rtol
// 1e-6 and 1e-9 and with the implicit steppers (msbdf, rk4imp fed by the generated Jacobians): wall and CPU time, steps, RHS and Jacobian evaluations. CPU times are
// the run's own thread's (thread_cpu_seconds), like every cpu_s in a summary; the best of the
// repetitions is the one with the least CPU time.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "flexkane/output_dir.hpp"
#include "flags.hpp"
#include "flexkane/charts.hpp"
#include "flexkane/progress.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/run.hpp"
#ifdef FLEXKANE_HAVE_WORK_PRECISION
#include "flexkane/work_precision.hpp"
#endif

namespace flexkane::cli {
namespace {

namespace fs = std::filesystem;

struct BenchArgs {
  std::string scenes = "scenes", out = "out/bench";
  std::string method = "present";
  std::string repeat = "3";
};

int run_bench_runs(const BenchArgs& a) {
  const int repeat = static_cast<int>(count_flag("--repeat", a.repeat, 1, 1000, "repetitions"));
  const std::optional<Method> method = parse_choice<Method>(a.method);
  if (!method || !is_modal(*method))
    bad_flag("--method", "'" + a.method + "'; expected a modal method: present, present-sym, classical, consistent or nonlinear");
  if (a.scenes.empty()) bad_flag("--scenes", "expected the directory with the paper's scenes, got an empty path");
  std::vector<std::string> files;
  for (const char* f : {"problem1_case1.toml", "problem1_case2.toml", "problem1_case3.toml", "problem2.toml"}) {
    const fs::path p = fs::path(a.scenes) / f;
    if (!fs::exists(p)) throw InputError(p.string(), 0, "", "missing (give --scenes DIR)");
    files.push_back(p.string());
  }
  std::vector<Scene> scenes;  // all read before the first run
  for (const auto& file : files) scenes.push_back(load_scene(file));
  check_output_dir("--out", a.out);
  struct Setting {
    const char* stepper;
    double rtol;
  };
  const Setting settings[] = {{"rkf45", 1e-6}, {"rkf45", 1e-9}, {"rk8pd", 1e-6}, {"rk8pd", 1e-9},
                               {"msbdf", 1e-6}, {"msbdf", 1e-9}, {"rk4imp", 1e-6}};
  std::ostringstream csv, md;
  csv << "scene,method,stepper,rtol,status,wall_s,cpu_s,steps,rhs_evals,jacobian_evals,ns_per_rhs\n";
  md << "| scene | stepper | rtol | status | CPU s (best of " << repeat << ") | steps | RHS evals | Jacobians | ns/RHS |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t f = 0; f < files.size(); ++f) {
    const std::string& file = files[f];
    Scene base = scenes[f];
    base.method = *method;
    for (const auto& st : settings) {
      Scene s = base;
      s.integrator.stepper = choice_named<Stepper>(st.stepper);
      s.integrator.step = 0;  // the scene's fixed step is generalized-alpha's; these steppers adapt
      s.integrator.rtol = st.rtol;
      s.integrator.atol = st.rtol * 1e-2;
      SimulateOptions o;
      o.kernels = kernel_options(true);
      o.mass_health = false;  // no det/rcond columns (the rcond floor is still checked per sample)
      RunResult best;
      for (int k = 0; k < repeat; ++k) {
        RunResult r = run(s, o);
        if (k == 0 || r.cpu_s < best.cpu_s) best = std::move(r);
      }
      const std::string name = fs::path(file).stem().string();
      const long jac = best.extra.value("jacobian_evals", 0L);
      const double ns = 1e9 * best.cpu_s / static_cast<double>(std::max(1L, best.rhs_evals));
      char line[512];
      std::snprintf(line, sizeof line, "%s,%s,%s,%g,%s,%.4f,%.4f,%ld,%ld,%ld,%.0f\n", name.c_str(), a.method.c_str(), st.stepper,
                    st.rtol, best.ok ? "ok" : best.failure.c_str(), best.wall_s, best.cpu_s, best.steps, best.rhs_evals, jac, ns);
      csv << line;
      std::snprintf(line, sizeof line, "| %s | %s | %g | %s | %.4f | %ld | %ld | %ld | %.0f |\n", name.c_str(), st.stepper, st.rtol,
                    best.ok ? "ok" : best.failure.c_str(), best.cpu_s, best.steps, best.rhs_evals, jac, ns);
      md << line;
      std::cerr << line;
    }
  }
  write_files_whole(a.out, {{"runs.md", md.str()}, {"runs.csv", csv.str()}});
  std::cout << md.str();
  return kOk;
}

// ------------------------------------------------------------------ work against precision

struct AccuracyArgs {
  std::string scene, out = "out/bench-accuracy";
  std::string ref_elements = "80";    // the defaults of WorkPrecisionPlan
  std::string ref_step = "2.5e-4";    // s
  std::string max_bending = "5";
  std::string threads;  // runs at once, when given (else one per core)
  bool threads_given = false, quick = false, quiet = false;
};

int run_bench_accuracy(const AccuracyArgs& a) {
#ifndef FLEXKANE_HAVE_WORK_PRECISION
  (void)a;
  throw EnvironmentError("this build has no FE reference");
#else
  const Scene base = load_scene(a.scene);  // InputError: exit 2
  WorkPrecisionPlan plan = default_work_precision_plan(a.quick);
  plan.reference_elements = static_cast<int>(count_flag("--ref-elements", a.ref_elements, 1, kMaxElements, "FE elements"));
  plan.reference_step = real_flag("--ref-step", a.ref_step, 0, base.output.t_end, "an FE time step in s, at most t_end");
  widen_fe_steps_to_reference(plan);
  plan.max_bending = static_cast<int>(count_flag("--max-bending", a.max_bending, 1, kMaxModes, "bending modes"));
  if (a.threads_given)
    plan.threads = static_cast<int>(count_flag("--threads", a.threads, 1, 256, "a thread count"));
  // The reference as a scene file's FE settings are checked (--ref-step 1e-300 would be 1e300
  // steps, more than the step budget), named by the flag that set them.
  try {
    validate_scene(reference_scene(base, plan));
  } catch (const SceneError& e) {
    const std::string flag = e.key == "fe.time_step" ? "--ref-step" : e.key == "fe.elements" ? "--ref-elements" : "";
    if (flag.empty()) throw;
    bad_flag(flag, e.what_expected + " (the reference's " + e.key + ")");
  }
  check_output_dir("--out", a.out);
  // Each run's line, and on a terminal the commands' progress line below them.
  ProgressLine line("flexkane bench accuracy", a.quiet ? ProgressLine::Mode::off : ProgressLine::Mode::terminal);
  const long total =
      static_cast<long>(planned_runs(plan, &base)) + 1 + (plan.check_reference ? 2 : 0);  // and the reference
  long done = 0;
  std::function<void(const std::string&)> log;
  if (!a.quiet)
    log = [&](const std::string& m) {
      line.message("flexkane bench accuracy: " + m);
      line.update(static_cast<double>(done) / static_cast<double>(total),
                  "run " + std::to_string(done + 1) + " of " + std::to_string(total), done, "runs");
      ++done;
    };
  const WorkPrecisionResult r =
      run_work_precision(base, fs::path(a.scene).stem().string(), plan, a.out, kernel_options(true), log);
  line.finish();
  if (!r.reference_ok) {
    std::cerr << "flexkane bench accuracy: the reference FE run failed: " << r.reference_reason << "\n";
    return kFailed;
  }
  std::cout << fastest_markdown(r.fastest);
  return kOk;
#endif
}

}  // namespace

Runner add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* bench = app.add_subcommand("bench", "whole-run benchmarks");
  bench->require_subcommand(1);
  auto* runs = bench->add_subcommand("runs", "the paper's scenes with rkf45 and rk8pd (rtol 1e-6, 1e-9) and implicit steppers");
  runs->add_option("--scenes", a->scenes, "directory with the paper's scenes (default ./scenes)");
  runs->add_option("--out", a->out, "output directory for runs.csv and runs.md (default out/bench)");
  runs->add_option("--method", a->method, "present | present-sym | classical | consistent | nonlinear");
  runs->add_option("--repeat", a->repeat, "repetitions per setting; the least CPU time is kept (default 3)");
  auto acc = std::make_shared<AccuracyArgs>();
  auto* accuracy = bench->add_subcommand("accuracy", "work against precision: every method's CPU time against its error "
                                                     "relative to a converged FE solution");
  accuracy->add_option("--scene", acc->scene, "scene file")->required();
  accuracy->add_option("--out", acc->out, "output directory (default out/bench-accuracy)");
  accuracy->add_option("--ref-elements", acc->ref_elements, "FE elements of the reference (default 80)");
  accuracy->add_option("--ref-step", acc->ref_step, "FE time step of the reference, s (default 2.5e-4)");
  accuracy->add_option("--max-bending", acc->max_bending, "largest bending mode count tried (default 5)");
  auto* threads = accuracy->add_option(
      "--threads", acc->threads, "runs at once; each run's CPU time is its own (default: one per core)");
  switch_flag(accuracy, "--quick", acc->quick, "fewer settings and 3 s of the scene (for tests)");
  switch_flag(accuracy, "--quiet", acc->quiet, "no progress");
  return [a, runs, acc, accuracy, threads]() -> int {
    if (runs->parsed()) return run_bench_runs(*a);
    if (accuracy->parsed()) {
      acc->threads_given = threads->count() > 0;
      return run_bench_accuracy(*acc);
    }
    throw PreconditionError("bench: CLI11 requires one of runs or accuracy");
  };
}

}  // namespace flexkane::cli
