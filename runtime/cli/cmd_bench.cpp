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
#include "flexkane/charts.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "flexkane/fe.hpp"
#endif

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
      o.mass_health = false;  // no det/rcond columns (the rcond floor is still checked per sample)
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

// ------------------------------------------------------------------ work against precision

struct AccuracyArgs {
  std::string scene, out = "out/bench-accuracy";
  int ref_elements = 80;
  double ref_step = 2.5e-4;
  int max_bending = 5;
  bool quick = false, quiet = false;
};

struct Point {
  std::string method, setting;
  double cpu_s = 0;
  long rhs_evals = 0;
  double error_tip = NAN, error_trajectory = NAN;
  bool ok = false;
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

int run_bench_accuracy(const AccuracyArgs& a, std::vector<std::vector<std::string>>* table_out = nullptr) {
#ifndef FLEXKANE_HAVE_FE
  std::cerr << "flexkane bench accuracy: this build has no FE reference\n";
  return kBadInput;
#else
  Scene base;
  try {
    base = load_scene(a.scene);
  } catch (const SceneError& e) {
    std::cerr << "flexkane bench accuracy: " << e.what() << "\n";
    return kBadInput;
  }
  if (a.quick) base.output.t_end = std::min(base.output.t_end, 3.0);
  const std::string name = fs::path(a.scene).stem().string();
  fs::create_directories(a.out);
  auto log = [&](const std::string& m) {
    if (!a.quiet) std::cerr << "flexkane bench accuracy: " << m << "\n";
  };

  // The converged reference: the FE at a fine mesh and step.
  Scene ref_scene = base;
  ref_scene.method = "fe";
  ref_scene.fe.elements = a.ref_elements;
  ref_scene.fe.time_step = a.ref_step;
  log("reference: FE, " + std::to_string(a.ref_elements) + " elements, step " + num(a.ref_step) + " s ...");
  const RunResult ref = fe::simulate(ref_scene);
  if (!ref.ok) {
    std::cerr << "flexkane bench accuracy: the reference FE run failed: " << ref.reason << "\n";
    return kFailed;
  }
  write_run((fs::path(a.out) / "reference").string(), ref);

  std::vector<Point> points;
  auto add = [&](const std::string& method, const std::string& setting, const RunResult& r) {
    // A run that stopped early has no error over the whole time: it is kept, marked failed.
    const RunDifference d = compare_runs(r, ref);
    Point p{method, setting, r.cpu_s, r.rhs_evals, r.ok ? d.tip_max : NAN, r.ok ? d.trajectory_max : NAN, r.ok};
    log(method + " " + setting + ": " + (r.ok ? "ok" : "failed (" + r.failure + ")") + ", cpu " + num(r.cpu_s) +
        " s, tip error " + num(p.error_tip) + " m");
    points.push_back(p);
  };
  auto modal = [&](const std::string& method, int ns, int nb, const char* stepper, double rtol, const std::string& treatment) {
    Scene s = base;
    s.method = method;
    s.stretch = ns;
    s.bending = nb;
    s.integrator.stepper = stepper;
    s.integrator.rtol = rtol;
    s.integrator.atol = rtol * 1e-2;
    s.stretch_treatment = treatment;
    SimulateOptions o;
    o.kernels = kernel_options(true);
    o.mass_health = false;
    const RunResult r = simulate_modal(s, o);
    std::string setting = std::to_string(ns) + "x" + std::to_string(nb) + " " + stepper + " rtol=" + num(rtol);
    if (treatment != "dynamic") setting += " stretch=quasi-static";
    add(method == "present-sym" ? "present-sym" : method, setting, r);
  };

  std::vector<std::pair<int, int>> sets{{0, 1}, {1, 1}, {1, 2}, {2, 2}, {2, 3}, {2, 4}, {3, 5}};
  std::vector<double> tols{1e-4, 1e-6, 1e-8};
  if (a.quick) {
    sets = {{0, 1}, {1, 2}, {2, 3}};
    tols = {1e-4, 1e-7};
  }
  for (const char* method : {"present", "present-sym"})
    for (auto [ns, nb] : sets) {
      if (nb > a.max_bending) continue;
      for (double tol : tols) modal(method, ns, nb, "rkf45", tol, "dynamic");
      if (!a.quick) {
        modal(method, ns, nb, "rk8pd", 1e-8, "dynamic");
        modal(method, ns, nb, "msbdf", 1e-6, "dynamic");
      }
      if (ns > 0)
        for (double tol : {1e-4, 1e-7}) modal(method, ns, nb, "rkf45", tol, "quasi-static");
    }
  for (double tol : tols) modal("classical", 2, 3, "rkf45", tol, "dynamic");

  // Down to coarse meshes and long steps: the FE's cheapest run at a loose accuracy counts too.
  std::vector<int> elements{4, 8, 16, 32, 64};
  std::vector<double> steps{1e-2, 4e-3, 1e-3};
  if (a.quick) {
    elements = {4, 16};
    steps = {1e-2, 2e-3};
  }
  for (int e : elements)
    for (double h : steps)
      for (const char* scheme : {"generalized-alpha", "energy-momentum"}) {
        // The energy-momentum scheme stays stable at steps where generalized-alpha without
        // dissipation fails; both count.
        if (std::string(scheme) == "energy-momentum" && h < 4e-3) continue;
        Scene s = base;
        s.method = "fe";
        s.fe.elements = e;
        s.fe.time_step = h;
        s.fe.scheme = scheme;
        add("fe", std::to_string(e) + "el dt=" + num(h) + (std::string(scheme) == "energy-momentum" ? " energy-momentum" : ""),
            fe::simulate(s));
      }

  // work_precision.csv (the contract header), then the Pareto fronts and the chart.
  std::ostringstream csv;
  csv << "method,setting,cpu_s,rhs_evals,error_tip,error_trajectory\n";
  for (const auto& p : points)
    csv << p.method << "," << p.setting << "," << p.cpu_s << "," << p.rhs_evals << "," << (p.ok ? num(p.error_tip) : "nan") << ","
        << (p.ok ? num(p.error_trajectory) : "nan") << "\n";
  write_file_atomic((fs::path(a.out) / "work_precision.csv").string(), csv.str());

  Chart c;
  c.title = "Work against precision, " + name + " (error against the FE at " + std::to_string(a.ref_elements) +
            " elements, step " + num(a.ref_step) + " s)";
  c.xlabel = "CPU time (s)";
  c.ylabel = "max over time |tip_lateral - reference| (m)";
  c.logx = c.logy = true;
  c.key = "top right";
  c.width = 1000;
  c.height = 650;
  const char* colors[] = {"#000000", "#2ca02c", "#d62728", "#1f77b4"};
  int ci = 0;
  std::ostringstream table;
  for (const char* method : {"present", "present-sym", "classical", "fe"}) {
    std::vector<Point> mine;
    for (const auto& p : points)
      if (p.method == method && p.ok && p.error_tip > 0) mine.push_back(p);
    std::sort(mine.begin(), mine.end(), [](const Point& x, const Point& y) { return x.cpu_s < y.cpu_s; });
    std::ostringstream all, front;
    all << "cpu_s,error_tip,setting\n";
    front << "cpu_s,error_tip,setting\n";
    double best = INFINITY;
    for (const auto& p : mine) {
      all << p.cpu_s << "," << p.error_tip << "," << p.setting << "\n";
      if (p.error_tip < best) {
        best = p.error_tip;
        front << p.cpu_s << "," << p.error_tip << "," << p.setting << "\n";
      }
    }
    const std::string stem = std::string("points_") + method;
    write_file_atomic((fs::path(a.out) / (stem + ".csv")).string(), all.str());
    write_file_atomic((fs::path(a.out) / ("front_" + std::string(method) + ".csv")).string(), front.str());
    if (mine.empty()) continue;
    const std::string col = colors[ci++ % 4];
    c.series.push_back({std::string(method) + " runs", (fs::path(a.out) / (stem + ".csv")).string(), "1:2",
                        "points pt 7 ps 0.8 lc rgb '" + col + "'"});
    c.series.push_back({std::string(method) + " Pareto front", (fs::path(a.out) / ("front_" + std::string(method) + ".csv")).string(),
                        "1:2", "linespoints lw 2 pt 7 lc rgb '" + col + "'"});
  }
  render_chart(c, (fs::path(a.out) / "work_precision").string());

  // Which model reaches an accuracy fastest: rows (header first), written as Markdown.
  std::vector<std::vector<std::string>> rows{
      {"tip accuracy (m)", "fastest run", "CPU s", "fastest FE run", "FE CPU s", "FE / fastest"}};
  double present_floor = INFINITY;
  for (const auto& p : points)
    if (p.ok && p.method == "present") present_floor = std::min(present_floor, p.error_tip);
  std::vector<double> levels{1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4};
  if (std::isfinite(present_floor)) levels.push_back(present_floor * 1.2);
  std::sort(levels.begin(), levels.end(), std::greater<>());
  for (double level : levels) {
    const Point *fast = nullptr, *fast_fe = nullptr;
    for (const auto& p : points) {
      if (!p.ok || !(p.error_tip <= level)) continue;
      if (!fast || p.cpu_s < fast->cpu_s) fast = &p;
      if (p.method == "fe" && (!fast_fe || p.cpu_s < fast_fe->cpu_s)) fast_fe = &p;
    }
    rows.push_back({num(level) + (level == present_floor * 1.2 ? " (1.2 x the present method's best)" : ""),
                    fast ? fast->method + " " + fast->setting : "none", fast ? num(fast->cpu_s) : "",
                    fast_fe ? fast_fe->setting : "none within reach", fast_fe ? num(fast_fe->cpu_s) : "",
                    fast && fast_fe ? num(fast_fe->cpu_s / fast->cpu_s) : ""});
  }
  std::ostringstream md;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (const auto& cell : rows[r]) md << "| " << cell << " ";
    md << "|\n";
    if (r == 0) md << "|---|---|---|---|---|---|\n";
  }
  write_file_atomic((fs::path(a.out) / "fastest.md").string(), md.str());
  if (table_out) *table_out = rows;
  else std::cout << md.str();
  return kOk;
#endif
}

}  // namespace

int bench_accuracy(const std::string& scene, const std::string& out, bool quick, bool quiet,
                   std::vector<std::vector<std::string>>* table) {
  AccuracyArgs a;
  a.quiet = quiet;
  a.scene = scene;
  a.out = out;
  a.quick = quick;
  return run_bench_accuracy(a, table);
}

Runner add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* bench = app.add_subcommand("bench", "whole-run benchmarks");
  bench->require_subcommand(1);
  auto* runs = bench->add_subcommand("runs", "the paper's scenes with rkf45 (rtol 1e-6, 1e-9) and implicit steppers");
  runs->add_option("--scenes", a->scenes, "directory with the paper's scenes (default ./scenes)");
  runs->add_option("--out", a->out, "output directory for runs.csv and runs.md (default out/bench)");
  runs->add_option("--method", a->method, "present | present-sym | classical");
  runs->add_option("--repeat", a->repeat, "repetitions per setting; the best wall time is kept (default 3)");
  auto acc = std::make_shared<AccuracyArgs>();
  auto* accuracy = bench->add_subcommand("accuracy", "work against precision: every method's CPU time against its error "
                                                     "relative to a converged FE solution");
  accuracy->add_option("--scene", acc->scene, "scene file")->required();
  accuracy->add_option("--out", acc->out, "output directory (default out/bench-accuracy)");
  accuracy->add_option("--ref-elements", acc->ref_elements, "FE elements of the reference (default 80)");
  accuracy->add_option("--ref-step", acc->ref_step, "FE time step of the reference, s (default 2.5e-4)");
  accuracy->add_option("--max-bending", acc->max_bending, "largest bending mode count tried (default 5)");
  accuracy->add_flag("--quick", acc->quick, "fewer settings and 3 s of the scene (for tests)");
  accuracy->add_flag("--quiet", acc->quiet, "no progress");
  return [a, runs, acc, accuracy]() -> int {
    if (runs->parsed()) return run_bench_runs(*a);
    if (accuracy->parsed()) return run_bench_accuracy(*acc);
    return kBadInput;
  };
}

}  // namespace flexkane::cli
