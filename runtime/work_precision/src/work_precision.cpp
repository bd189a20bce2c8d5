#include "flexkane/work_precision.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

#include "flexkane/charts.hpp"
#include "flexkane/format.hpp"
#include "flexkane/output_dir.hpp"
#include "flexkane/result.hpp"
#include "flexkane/run.hpp"
#include "flexkane/simulate.hpp"

namespace flexkane {
namespace {

namespace fs = std::filesystem;

std::string num(double v) { return format_g(v, 4); }

// One point per run: a run that stopped early has no error over the whole time (kept, failed).
WorkPoint point(const std::string& method, const std::string& setting, const RunResult& r,
                const RunResult& reference) {
  const RunDifference d = compare_runs(r, reference);
  return {method, setting, r.cpu_s, r.rhs_evals, r.ok ? d.tip_max : NAN, r.ok ? d.trajectory_max : NAN, r.ok};
}

// One run of the sweep, queued: what it is, and the run itself.
struct SweepRun {
  std::string method, setting;
  std::function<RunResult()> job;
};

// Runs the queue's jobs on `threads` threads (0: one per core), each once, handing them out in
// `order` (the longest first, so that no long run is left alone at the end); `finish(i, result)`
// is called under a lock, in the order the runs end, and returns false to stop handing out runs.
// The first exception (a stop request) stops handing out runs and is rethrown once every thread
// has returned.
template <class Finish>
void run_queued(const std::vector<SweepRun>& queue, const std::vector<std::size_t>& order, int threads,
                Finish finish) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex mutex;
  auto worker = [&] {
    while (!stop) {
      const std::size_t k = next++;
      if (k >= order.size()) break;
      const std::size_t i = order[k];
      try {
        RunResult r = queue[i].job();
        std::lock_guard<std::mutex> lock(mutex);
        if (!finish(i, std::move(r))) stop = true;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t n =
      std::min<std::size_t>(order.size(), threads > 0 ? static_cast<unsigned>(threads) : cores);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void write_points_csv(const std::string& out, const std::vector<WorkPoint>& points) {
  std::ostringstream csv;
  csv << "method,setting,cpu_s,rhs_evals,error_tip,error_trajectory\n";
  for (const auto& p : points)
    csv << p.method << "," << p.setting << "," << p.cpu_s << "," << p.rhs_evals << ","
        << (p.ok ? num(p.error_tip) : "nan") << "," << (p.ok ? num(p.error_trajectory) : "nan") << "\n";
  write_file_atomic((fs::path(out) / "work_precision.csv").string(), csv.str());
}

// The runs of one group (sorted by CPU time) and their Pareto front, as CSV text.
std::pair<std::string, std::string> points_and_front(std::vector<WorkPoint> mine, bool path) {
  const auto error = [path](const WorkPoint& p) { return path ? p.error_trajectory : p.error_tip; };
  std::sort(mine.begin(), mine.end(),
            [](const WorkPoint& x, const WorkPoint& y) { return x.cpu_s < y.cpu_s; });
  std::ostringstream all, front;
  const char* header = path ? "cpu_s,error_trajectory,setting\n" : "cpu_s,error_tip,setting\n";
  all << header;
  front << header;
  double best = INFINITY;
  for (const auto& p : mine) {
    const std::string label = p.method + " " + p.setting;
    all << p.cpu_s << "," << error(p) << "," << label << "\n";
    if (error(p) < best) {
      best = error(p);
      front << p.cpu_s << "," << error(p) << "," << label << "\n";
    }
  }
  return {all.str(), front.str()};
}

const std::vector<std::string>& chart_methods() {
  static const std::vector<std::string> m{"present",   "present-sym", "consistent",
                                          "nonlinear", "classical",   "fe"};
  return m;
}

// Every method's runs and Pareto front (CSV each) and the front of all modal runs together
// against the FE's (the Targets' "modal front left of the FE's"), drawn log-log; path: the
// left-end path error (files *_path.csv, work_precision_path.*).
void write_chart(const std::string& out, const std::string& name, const WorkPrecisionPlan& plan,
                 const std::vector<WorkPoint>& points, bool path) {
  const std::string suffix = path ? "_path" : "";
  Chart c;
  c.title = "Work against precision, " + name + " (error against the FE at " +
            std::to_string(plan.reference_elements) + " elements, step " + num(plan.reference_step) + " s)";
  c.xlabel = "CPU time (s)";
  c.ylabel =
      path ? "max over time |left end - reference| (m)" : "max over time |tip_lateral - reference| (m)";
  c.logx = c.logy = true;
  c.key = "top right";
  c.width = 1000;
  c.height = 650;
  const char* colors[] = {"#000000", "#2ca02c", "#d62728", "#1f77b4", "#9467bd", "#ff7f0e"};
  int ci = 0;
  const auto usable = [path](const WorkPoint& p) {
    return p.ok && (path ? p.error_trajectory : p.error_tip) > 0;
  };
  std::vector<WorkPoint> modal;
  for (const std::string& method : chart_methods()) {
    std::vector<WorkPoint> mine;
    for (const auto& p : points)
      if (p.method == method && usable(p)) mine.push_back(p);
    if (method != "fe") modal.insert(modal.end(), mine.begin(), mine.end());
    const auto [all, front] = points_and_front(mine, path);
    const std::string points_csv = (fs::path(out) / ("points_" + method + suffix + ".csv")).string();
    const std::string front_csv = (fs::path(out) / ("front_" + method + suffix + ".csv")).string();
    write_file_atomic(points_csv, all);
    write_file_atomic(front_csv, front);
    if (mine.empty()) continue;
    const std::string col = colors[ci++ % 6];
    c.series.push_back({method + " runs", points_csv, "1:2", "points pt 7 ps 0.8 lc rgb '" + col + "'"});
    if (method == "fe")
      c.series.push_back({"FE front", front_csv, "1:2", "linespoints lw 3 pt 5 lc rgb '" + col + "'"});
    else
      c.series.push_back(
          {method + " Pareto front", front_csv, "1:2", "lines lw 1 dt 2 lc rgb '" + col + "'"});
  }
  const std::string modal_csv = (fs::path(out) / ("front_modal" + suffix + ".csv")).string();
  write_file_atomic(modal_csv, points_and_front(modal, path).second);
  if (!modal.empty())
    c.series.push_back(
        {"modal front (every modal run)", modal_csv, "1:2", "linespoints lw 3 pt 7 lc rgb '#e377c2'"});
  render_chart(c, (fs::path(out) / ("work_precision" + suffix)).string());
}

// What the reference is and how far its refinements move it (fastest.md's first lines).
std::string reference_note(const WorkPrecisionPlan& plan, const WorkPrecisionResult& r) {
  std::string s = "Reference: the FE at " + std::to_string(plan.reference_elements) + " elements, step " +
                  num(plan.reference_step) + " s.";
  for (const auto& c : r.reference_checks)
    s += " Refined to " + std::to_string(c.elements) + " elements, step " + num(c.step) + " s (CPU " +
         num(c.cpu_s) + " s): " +
         (c.ok ? "tip " + num(c.tip) + " m, left-end path " + num(c.path) + " m from it." : "failed.");
  return s + "\n\n";
}

}  // namespace

// For each accuracy level (a fraction of the peak tip deflection): the cheapest modal run and
// the cheapest FE run within it, and whether the modal run costs at most a third of the FE's
// (issue 25's target; the goal, a tenth).
std::vector<std::vector<std::string>> fastest_table(const std::vector<WorkPoint>& points, double peak_tip,
                                                    const std::vector<double>& levels, bool path,
                                                    double reference_error) {
  const auto error = [path](const WorkPoint& p) { return path ? p.error_trajectory : p.error_tip; };
  std::vector<std::vector<std::string>> rows{
      {std::string(path ? "left-end path" : "tip") + " accuracy: % of peak tip (m)", "fastest modal run",
       "CPU s", "fastest FE run", "FE CPU s", "FE / modal", "modal <= FE/3", "goal FE/10"}};
  for (double fraction : levels) {
    const double level = fraction * peak_tip;
    const WorkPoint *modal = nullptr, *fe = nullptr;
    for (const auto& p : points) {
      if (!p.ok || !(error(p) <= level)) continue;
      const WorkPoint*& best = p.method == "fe" ? fe : modal;
      if (!best || p.cpu_s < best->cpu_s) best = &p;
    }
    std::string ratio, met, goal;
    if (modal && fe) {
      const double r = fe->cpu_s / modal->cpu_s;
      ratio = num(r);
      met = r >= 3 ? "met" : "missed";
      goal = r >= 10 ? "met" : "missed";
    } else {
      met = goal =
          !modal ? "missed (no modal run within it)" : "modal only (no FE run of the sweep within it)";
    }
    const std::string below = level < reference_error ? " (below the reference's own error)" : "";
    rows.push_back({num(100 * fraction) + " % (" + num(level) + ")" + below,
                    modal ? modal->method + " " + modal->setting : "none", modal ? num(modal->cpu_s) : "",
                    fe ? fe->setting : "none", fe ? num(fe->cpu_s) : "", ratio, met, goal});
  }
  return rows;
}

std::string fastest_markdown(const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream md;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (const auto& cell : rows[r]) md << "| " << cell << " ";
    md << "|\n";
    if (r == 0) {
      for (std::size_t c = 0; c < rows[r].size(); ++c) md << "|---";
      md << "|\n";
    }
  }
  return md.str();
}

WorkPrecisionPlan default_work_precision_plan(bool quick) {
  WorkPrecisionPlan p;
  if (quick) {
    p.t_end_limit = 3.0;
    p.mode_sets = {{0, 1}, {1, 2}, {2, 3}};
    p.field_mode_sets = {{2, 3}};
    p.tolerances = {1e-4, 1e-7};
    p.more_steppers = false;
    p.fe_elements = {4, 16};
    p.fe_steps = {1e-2, 2e-3};
  } else {
    p.mode_sets = {{0, 1}, {1, 1}, {1, 2}, {2, 2}, {2, 3}, {2, 4}, {3, 5}};
    p.field_mode_sets = {{1, 2}, {2, 3}, {3, 4}, {3, 5}};
    p.field_large_mode_sets = {{4, 6}, {4, 8}, {6, 10}};
    p.tolerances = {1e-4, 1e-6, 1e-8};
    // The FE at its own best: from 2 elements, steps from 40 ms to 0.5 ms, both schemes at every
    // step (the energy-momentum scheme is stable where generalized-alpha without dissipation is not).
    // 40 ms because generalized-alpha's modal runs reach levels there (docs/stepper_choice.md "The
    // cost of a step"); the FE gets every step the modal runs get, and with a finer reference
    // finer steps still (widen_fe_steps_to_reference).
    p.fe_elements = {2, 4, 6, 8, 12, 16, 32, 64};
    p.fe_steps = {4e-2, 2e-2, 1e-2, 4e-3, 2e-3, 1e-3, 5e-4};
    p.energy_momentum_min_step = 0;
    p.check_reference = true;
    // generalized-alpha at the FE's steps: present 0x1-3x5, the field models 1x2-6x10 (6x10 is
    // the only converged modal run near case 3's tip at 0.3 %, docs/fastest.md).
    p.alpha_steps = p.fe_steps;
    p.alpha_present_sets = p.mode_sets;
    p.alpha_field_sets = {{1, 2}, {2, 3}, {3, 4}, {3, 5}, {4, 6}, {4, 8}, {6, 10}};
    p.static_correction_mode_sets = {{0, 4}, {0, 5}, {2, 3}, {2, 4}, {2, 5}, {2, 6}};
  }
  p.quasi_static_tolerances = {1e-4, 1e-7};
  return p;
}

// Each halving doubles the cost of the finest FE runs; three reach twice Problem 1's reference
// step (31.25 us, scripts/bench_targets.sh).
constexpr int kMaxFeStepHalvings = 3;

void widen_fe_steps_to_reference(WorkPrecisionPlan& plan) {
  if (plan.fe_steps.empty() || !(plan.reference_step > 0)) return;
  double h = *std::min_element(plan.fe_steps.begin(), plan.fe_steps.end()) / 2;
  for (int k = 0; k < kMaxFeStepHalvings && h >= 2 * plan.reference_step * (1 - 1e-12); ++k, h /= 2)
    plan.fe_steps.push_back(h);
}

namespace {
// Whether the static-correction family applies to a method and set on this scene (docs/scenes.md).
bool static_correction_applies(const Scene& scene, const std::string& method, int nb) {
  const std::vector<StaticShape> shapes = static_shapes(scene);
  if (shapes.empty() || nb < static_cast<int>(shapes.size())) return false;
  const bool field = method == "consistent" || method == "nonlinear";
  return !field || std::all_of(shapes.begin(), shapes.end(),
                               [&](const StaticShape& x) { return x.at >= scene.beam.L; });
}
constexpr double kStaticCorrectionTolerances[] = {1e-2, 1e-4, 1e-6};
}  // namespace

std::size_t planned_runs(const WorkPrecisionPlan& plan, const Scene* scene) {
  std::size_t n = 0;
  for (auto [ns, nb] : plan.mode_sets) {
    if (nb > plan.max_bending) continue;
    n += plan.tolerances.size() + (plan.more_steppers ? 2 : 0) +
         (ns > 0 ? plan.quasi_static_tolerances.size() : 0);
  }
  n *= 2;                       // present and present-sym
  n += plan.tolerances.size();  // classical
  for (auto [ns, nb] : plan.field_mode_sets)
    n += plan.field_methods.size() *
         (plan.tolerances.size() + (plan.more_steppers ? 1 : 0) + plan.implicit_tolerances.size() +
          (ns > 0 ? plan.quasi_static_tolerances.size() : 0));
  for (auto [ns, nb] : plan.field_large_mode_sets)
    n += plan.field_methods.size() * (2 + plan.implicit_tolerances.size() + (ns > 0 ? 2 : 0));
  for (double h : plan.fe_steps) n += plan.fe_elements.size() * (h < plan.energy_momentum_min_step ? 1 : 2);
  n += plan.alpha_steps.size() *
       (plan.alpha_present_sets.size() + plan.field_methods.size() * plan.alpha_field_sets.size());
  if (scene)
    for (const std::string& method : plan.static_correction_methods)
      for (const auto& set : plan.static_correction_mode_sets)
        if (static_correction_applies(*scene, method, set.second))
          n += std::size(kStaticCorrectionTolerances) + 1 + plan.alpha_steps.size();
  return n;
}

Scene reference_scene(const Scene& scene, const WorkPrecisionPlan& plan) {
  Scene s = scene;
  if (plan.t_end_limit > 0) s.output.t_end = std::min(s.output.t_end, plan.t_end_limit);
  s.method = Method::fe;
  s.fe.elements = plan.reference_elements;
  s.fe.time_step = plan.reference_step;
  return s;
}

namespace {
// The reference's own error: the FE at half its step and at twice its elements (plan.check_reference).
std::vector<std::pair<int, double>> reference_check_settings(const WorkPrecisionPlan& plan) {
  if (!plan.check_reference) return {};
  return {{plan.reference_elements, plan.reference_step / 2}, {2 * plan.reference_elements, plan.reference_step}};
}

WorkPrecisionResult::ReferenceCheck reference_check(int elements, double step, const RunResult& r,
                                                    const RunResult& ref) {
  WorkPrecisionResult::ReferenceCheck c{elements, step, r.cpu_s, r.ok};
  if (r.ok) {
    const RunDifference d = compare_runs(r, ref);
    c.tip = d.tip_max;
    c.path = d.trajectory_max;
  }
  return c;
}

// The scene of a modal run of the sweep: the method and the mode set on the study's scene. The
// sweep sets the stepper (and generalized-alpha's step): the scene's fixed step is not kept.
Scene modal_scene(const Scene& base, const std::string& method, int ns, int nb) {
  Scene s = base;
  s.integrator.step = 0;
  s.method = choice_named<Method>(method);
  s.stretch = ns;
  s.bending = nb;
  return s;
}

// A modal run of the sweep, without the mass columns (the per-sample check takes its cheap bound).
SweepRun modal_run(const std::string& method, std::string setting, const Scene& s,
                   const KernelOptions& kernels) {
  SimulateOptions o;
  o.kernels = kernels;
  o.mass_health = false;
  return {method, std::move(setting), [s, o] { return run(s, o); }};
}

// generalized-alpha at the plan's fixed steps (docs/stepper_choice.md "generalized-alpha"): present
// at alpha_present_sets, the field methods at alpha_field_sets, dynamic stretch.
void queue_generalized_alpha(std::vector<SweepRun>& queue, const Scene& base, const WorkPrecisionPlan& plan,
                             const KernelOptions& kernels) {
  auto alpha = [&](const std::string& method, int ns, int nb, double h,
                   ModeFamilyKind family = ModeFamilyKind::cantilever) {
    Scene s = modal_scene(base, method, ns, nb);
    s.mode_family = family;
    s.stretch_treatment = StretchTreatment::dynamic;
    s.integrator.stepper = Stepper::generalized_alpha;
    s.integrator.step = h;
    // Newton's tolerance (the step's error weights): tighter changes no error of the sweep's steps
    // (docs/stepper_choice.md "generalized-alpha").
    s.integrator.rtol = 1e-6;
    s.integrator.atol = 1e-8;
    queue.push_back(modal_run(
        method,
        std::to_string(ns) + "x" + std::to_string(nb) + " generalized-alpha h=" + num(h) + " rtol=1e-06" +
            (family == ModeFamilyKind::cantilever ? "" : " " + to_string(family)),
        s, kernels));
  };
  // (under a prescribed motion too: the elastic rows, with the drive's work as a quadrature)
  for (double h : plan.alpha_steps) {
    for (auto [ns, nb] : plan.alpha_present_sets) alpha("present", ns, nb, h);
    for (const std::string& method : plan.field_methods)
      for (auto [ns, nb] : plan.alpha_field_sets) alpha(method, ns, nb, h);
    // the static-correction family's sets too, where it applies (docs/field_models.md)
    for (const std::string& method : plan.static_correction_methods)
      for (auto [ns, nb] : plan.static_correction_mode_sets)
        if (static_correction_applies(base, method, nb))
          alpha(method, ns, nb, h, ModeFamilyKind::static_correction);
  }
}

// Every run of the study in the plan's order: the modal methods' mode sets, steppers and
// tolerances, then the FE's meshes, steps and schemes.
std::vector<SweepRun> sweep_queue(const Scene& base, const WorkPrecisionPlan& plan,
                                  const KernelOptions& kernels) {
  std::vector<SweepRun> queue;
  auto add = [&](const std::string& method, const std::string& setting, std::function<RunResult()> job) {
    queue.push_back({method, setting, std::move(job)});
  };
  auto modal = [&](const std::string& method, int ns, int nb, const char* stepper, double rtol,
                   const std::string& treatment, ModeFamilyKind family = ModeFamilyKind::cantilever) {
    Scene s = modal_scene(base, method, ns, nb);
    s.mode_family = family;
    s.integrator.stepper = choice_named<Stepper>(stepper);
    s.integrator.rtol = rtol;
    s.integrator.atol = rtol * 1e-2;
    s.stretch_treatment = choice_named<StretchTreatment>(treatment);
    std::string setting =
        std::to_string(ns) + "x" + std::to_string(nb) + " " + stepper + " rtol=" + num(rtol);
    if (treatment != "dynamic") setting += " stretch=quasi-static";
    if (family != ModeFamilyKind::cantilever) setting += " " + to_string(family);
    queue.push_back(modal_run(method, setting, s, kernels));
  };

  for (const char* method : {"present", "present-sym"})
    for (auto [ns, nb] : plan.mode_sets) {
      if (nb > plan.max_bending) continue;
      for (double tol : plan.tolerances) modal(method, ns, nb, "rkf45", tol, "dynamic");
      if (plan.more_steppers) {
        modal(method, ns, nb, "rk8pd", 1e-8, "dynamic");
        modal(method, ns, nb, "msbdf", 1e-6, "dynamic");
      }
      if (ns > 0)
        for (double tol : plan.quasi_static_tolerances) modal(method, ns, nb, "rkf45", tol, "quasi-static");
    }
  for (const std::string& method : plan.field_methods) {
    for (auto [ns, nb] : plan.field_mode_sets) {
      for (double tol : plan.tolerances) modal(method, ns, nb, "rkf45", tol, "dynamic");
      if (plan.more_steppers) modal(method, ns, nb, "rk8pd", 1e-8, "dynamic");
      for (double tol : plan.implicit_tolerances) modal(method, ns, nb, "sdirk4", tol, "dynamic");
      if (ns > 0)
        for (double tol : plan.quasi_static_tolerances) modal(method, ns, nb, "rkf45", tol, "quasi-static");
    }
    // The large sets once each way: explicit at the loosest and at the large tolerance,
    // implicit, condensed (their steps cost the most).
    for (auto [ns, nb] : plan.field_large_mode_sets) {
      modal(method, ns, nb, "rkf45", plan.tolerances.front(), "dynamic");
      modal(method, ns, nb, "rk8pd", plan.large_tolerance, "dynamic");
      for (double tol : plan.implicit_tolerances) modal(method, ns, nb, "sdirk4", tol, "dynamic");
      if (ns > 0) {
        modal(method, ns, nb, "rkf45", plan.quasi_static_tolerances.front(), "quasi-static");
        modal(method, ns, nb, "rkck", plan.large_tolerance, "quasi-static");
      }
    }
  }
  for (double tol : plan.tolerances) modal("classical", 2, 3, "rkf45", tol, "dynamic");
  queue_generalized_alpha(queue, base, plan, kernels);
  for (const std::string& method : plan.static_correction_methods)
    for (auto [ns, nb] : plan.static_correction_mode_sets) {
      if (!static_correction_applies(base, method, nb)) continue;
      for (double tol : kStaticCorrectionTolerances)
        modal(method, ns, nb, "rkf45", tol, "dynamic", ModeFamilyKind::static_correction);
      modal(method, ns, nb, "rk8pd", 1e-8, "dynamic", ModeFamilyKind::static_correction);
    }

  for (int e : plan.fe_elements)
    for (double h : plan.fe_steps)
      for (const FeScheme scheme : {FeScheme::generalized_alpha, FeScheme::energy_momentum}) {
        const bool energy_momentum = scheme == FeScheme::energy_momentum;
        if (energy_momentum && h < plan.energy_momentum_min_step) continue;
        Scene s = base;
        s.method = Method::fe;
        s.fe.elements = e;
        s.fe.time_step = h;
        s.fe.scheme = scheme;
        add("fe", std::to_string(e) + "el dt=" + num(h) + (energy_momentum ? " energy-momentum" : ""),
            [s] { return run(s); });
      }
  return queue;
}

// The study's files, whole or not at all.
void write_study(const std::string& out, const std::string& name, const WorkPrecisionPlan& plan,
                 const WorkPrecisionResult& result, const RunResult& ref) {
  // Whole or not at all (issue 30), at the end: a reference that fails, a stop request or a
  // full disk leaves no directory and no partial one.
  StagedDirectory staged(out);
  try {
    write_run((fs::path(staged.path()) / "reference").string(), ref);
    write_points_csv(staged.path(), result.points);
    write_chart(staged.path(), name, plan, result.points, false);
    write_chart(staged.path(), name, plan, result.points, true);
    write_file_atomic((fs::path(staged.path()) / "fastest.md").string(),
                      reference_note(plan, result) +
                          "Tip deflection (levels: fractions of the reference's peak |tip_lateral|, " +
                          num(result.peak_tip) + " m)\n\n" + fastest_markdown(result.fastest) +
                          "\nLeft-end path (the same levels in m)\n\n" +
                          fastest_markdown(result.fastest_path));
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));
  }
  std::vector<std::string> remove{"fastest.md", "work_precision.csv", "reference"};
  for (const char* suffix : {"", "_path"}) {
    for (const char* ext : {".png", ".svg", ".gp"})
      remove.push_back(std::string("work_precision") + suffix + ext);
    remove.push_back(std::string("front_modal") + suffix + ".csv");
    for (const std::string& method : chart_methods())
      for (const char* kind : {"points_", "front_"}) remove.push_back(kind + method + suffix + ".csv");
  }
  staged.commit([&](const std::string& d) { return holds_only(d, remove); }, remove);  // an earlier study's
}

}  // namespace

WorkPrecisionResult run_work_precision(const Scene& scene, const std::string& name,
                                       const WorkPrecisionPlan& plan, const std::string& out,
                                       const KernelOptions& kernels,
                                       const std::function<void(const std::string&)>& log_line) {
  auto log = [&](const std::string& m) {
    if (log_line) log_line(m);
  };
  WorkPrecisionResult result;
  result.plan = plan;
  Scene base = scene;
  if (plan.t_end_limit > 0) base.output.t_end = std::min(base.output.t_end, plan.t_end_limit);

  // One queue: the reference, its checks, then the sweep in the plan's order (the points keep it).
  // They run on plan.threads threads (each run's CPU time is its own thread's), the FE runs
  // first: the reference and its checks are the longest runs, and the sweep's FE runs are longer
  // than its modal runs. A run that ends before the reference waits for it in `pending`.
  const Scene ref_scene = reference_scene(scene, plan);
  const auto checks = reference_check_settings(plan);
  std::vector<SweepRun> queue{{"fe", "reference", [ref_scene] { return run(ref_scene); }}};
  log("reference: FE, " + std::to_string(plan.reference_elements) + " elements, step " +
      num(plan.reference_step) + " s ...");
  for (auto [e, h] : checks) {
    Scene s = ref_scene;
    s.fe.elements = e;
    s.fe.time_step = h;
    log("reference check: FE, " + std::to_string(e) + " elements, step " + num(h) + " s ...");
    queue.push_back({"fe", "reference check", [s] { return run(s); }});
  }
  const std::size_t first_sweep = queue.size();
  for (SweepRun& q : sweep_queue(base, plan, kernels)) queue.push_back(std::move(q));
  std::vector<std::size_t> order;
  for (const bool fe : {true, false})
    for (std::size_t i = 0; i < queue.size(); ++i)
      if ((queue[i].method == "fe") == fe) order.push_back(i);

  RunResult ref;
  bool have_ref = false;
  std::vector<WorkPoint> points(queue.size() - first_sweep);
  result.reference_checks.resize(checks.size());
  std::vector<std::pair<std::size_t, RunResult>> pending;
  const auto score = [&](std::size_t i, const RunResult& r) {
    if (i < first_sweep) {
      result.reference_checks[i - 1] = reference_check(checks[i - 1].first, checks[i - 1].second, r, ref);
      log("reference check " + std::to_string(i) + ": " + (r.ok ? "ok" : "failed (" + r.failure + ")") +
          ", cpu " + num(r.cpu_s) + " s");
      return;
    }
    const SweepRun& q = queue[i];
    const WorkPoint p = point(q.method, q.setting, r, ref);
    log(q.method + " " + q.setting + ": " + (r.ok ? "ok" : "failed (" + r.failure + ")") + ", cpu " +
        num(r.cpu_s) + " s, tip error " + num(p.error_tip) + " m");
    points[i - first_sweep] = p;
  };
  run_queued(queue, order, plan.threads, [&](std::size_t i, RunResult r) {
    if (i > 0) {
      if (have_ref)
        score(i, r);
      else
        pending.emplace_back(i, std::move(r));
      return true;
    }
    if (!r.ok) {  // nothing else can be scored: stop handing out runs
      result.reference_reason = r.reason;
      return false;
    }
    ref = std::move(r);
    have_ref = true;
    log("reference: ok, cpu " + num(ref.cpu_s) + " s");
    for (const auto& [j, rj] : pending) score(j, rj);
    pending.clear();
    return true;
  });
  if (!have_ref) {
    result.reference_checks.clear();
    return result;
  }
  result.reference_ok = true;
  const std::size_t tip = ref.history.column("tip_lateral");
  for (const auto& row : ref.history.rows) result.peak_tip = std::max(result.peak_tip, std::abs(row[tip]));
  result.points = std::move(points);

  double ref_tip = 0, ref_path = 0;
  for (const auto& c : result.reference_checks) {
    ref_tip = std::max(ref_tip, c.ok ? c.tip : 0.0);
    ref_path = std::max(ref_path, c.ok ? c.path : 0.0);
  }
  result.fastest = fastest_table(result.points, result.peak_tip, plan.accuracy_levels, false, ref_tip);
  result.fastest_path = fastest_table(result.points, result.peak_tip, plan.accuracy_levels, true, ref_path);
  write_study(out, name, plan, result, ref);
  return result;
}

}  // namespace flexkane
