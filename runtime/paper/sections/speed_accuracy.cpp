// Speed against accuracy: the work-precision sweep of `flexkane bench accuracy` on Problem 1
// case 2 and Problem 2.
#ifdef FLEXKANE_HAVE_WORK_PRECISION
#include <algorithm>
#include <filesystem>
#include <functional>
#include <iostream>
#include <utility>
#include <vector>

#include "flexkane/scene_io.hpp"
#include "flexkane/work_precision.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// "a .. b" of a list's smallest and largest (as printed).
template <class T>
std::string span(const std::vector<T>& v) {
  if (v.empty()) return "none";
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return fmt(static_cast<double>(*lo)) + " to " + fmt(static_cast<double>(*hi));
}

std::string mode_set_list(const std::vector<std::pair<int, int>>& sets) {
  std::string out;
  for (auto [ns, nb] : sets) out += (out.empty() ? "" : ", ") + std::to_string(ns) + "x" + std::to_string(nb);
  return out.empty() ? "none" : out;
}

void write_speed_accuracy(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Speed against accuracy");
  WorkPrecisionPlan plan = default_work_precision_plan(ctx.quick());
  plan.threads = ctx.options().threads;  // as many runs at once as the report writes sections
  // The large field sets' explicit, sdirk4 and condensed runs are most of the sweep's CPU and the
  // cheapest modal run at no level of docs/fastest.md (docs/results.md, "How long the main job
  // takes"): the report keeps those sets' generalized-alpha runs and the FE's whole sweep, and
  // `flexkane bench accuracy` runs them all.
  const std::vector<std::pair<int, int>> bench_only_sets = plan.field_large_mode_sets;
  plan.field_large_mode_sets.clear();
  // Generalized-alpha at 6x10 only in the bench, as the large sets' other runs: its two on-demand
  // sets would add their compile to the main job.
  std::erase(plan.alpha_field_sets, std::pair<int, int>{6, 10});
  const std::string sets = mode_set_list(plan.mode_sets);
  std::vector<double> steps = plan.fe_steps;
  const std::string field_sets = mode_set_list(plan.field_mode_sets);
  doc.paragraph("Each method's CPU time against its error relative to a converged FE solution (" +
                std::to_string(plan.reference_elements) + " elements, step " + fmt(plan.reference_step) +
                " s): the present methods over mode sets " + sets + ", rkf45 at rtol " + span(plan.tolerances) +
                (plan.more_steppers ? ", rk8pd and msbdf" : "") +
                " and quasi-static stretch, the classical method, the field models (consistent, nonlinear) over " +
                field_sets + " with rkf45, the implicit sdirk4 and condensed stretch" +
                (plan.alpha_steps.empty() ? std::string()
                                          : ", generalized-alpha at fixed steps of " + span(plan.alpha_steps) + " s" +
                                                " (the field models over " + mode_set_list(plan.alpha_field_sets) + ")") +
                ", and the FE reference from " +
                span(plan.fe_elements) + " elements and steps of " + span(steps) +
                " s. The lines are each method's Pareto front and the front of every modal run together; the tables "
                "name, at each accuracy from 10 % to 0.1 % of the peak tip deflection, the cheapest modal run and the "
                "cheapest FE run within it, their ratio and whether the modal run costs at most a third of the FE's "
                "(docs/fastest.md). Reproduce one with `flexkane bench accuracy --scene scenes/problem2.toml`, "
                "which also runs the large field sets " + mode_set_list(bench_only_sets) +
                " with rkf45, rk8pd, sdirk4 and condensed stretch: in its sweep of docs/fastest.md none of those runs is the "
                "cheapest modal run at any level of these two scenes.");
  for (const auto& [file, label] : {std::pair{"problem1_case2.toml", "Problem 1 case 2"}, std::pair{"problem2.toml", "Problem 2"}}) {
    ctx.log(std::string("work against precision, ") + label + " (a few dozen runs) ...");
    const std::string dir = std::string("work_precision_") + std::filesystem::path(file).stem().string();
    const Scene scene = load_scene((std::filesystem::path(ctx.options().scenes_dir) / file).string());
    const std::string name = std::filesystem::path(file).stem().string();
    std::function<void(const std::string&)> log;
    if (!ctx.options().quiet) log = [](const std::string& m) { std::cerr << "flexkane bench accuracy: " << m << "\n"; };
    const WorkPrecisionResult r = run_work_precision(scene, name, plan, ctx.path(dir), ctx.options().kernels, log);
    doc.heading(3, label);
    if (!r.reference_ok) {
      doc.paragraph("The reference FE run failed: " + r.reference_reason);
      continue;
    }
    doc.figure(dir + "/work_precision.png", std::string("Work against precision, ") + label);
    doc.table(r.fastest);
    doc.table(r.fastest_path);
  }
}

}  // namespace
FLEXKANE_PAPER_SECTION_EARLY(90, "speed against accuracy", write_speed_accuracy, 1);
}  // namespace flexkane::paper
#endif
