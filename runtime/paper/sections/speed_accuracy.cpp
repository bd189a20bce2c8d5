// Speed against accuracy: the work-precision sweep of `flexkane bench accuracy` on Problem 1
// case 2 and Problem 2.
#ifdef FLEXKANE_HAVE_WORK_PRECISION
#include <algorithm>
#include <filesystem>
#include <functional>
#include <iostream>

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

void write_speed_accuracy(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Speed against accuracy");
  WorkPrecisionPlan plan = default_work_precision_plan(ctx.quick());
  plan.threads = ctx.options().threads;  // as many runs at once as the report writes sections
  std::string sets;
  for (auto [ns, nb] : plan.mode_sets) sets += (sets.empty() ? "" : ", ") + std::to_string(ns) + "x" + std::to_string(nb);
  std::vector<double> steps = plan.fe_steps;
  std::string field_sets;
  for (auto [ns, nb] : plan.field_mode_sets)
    field_sets += (field_sets.empty() ? "" : ", ") + std::to_string(ns) + "x" + std::to_string(nb);
  for (auto [ns, nb] : plan.field_large_mode_sets) field_sets += ", " + std::to_string(ns) + "x" + std::to_string(nb);
  doc.paragraph("Each method's CPU time against its error relative to a converged FE solution (" +
                std::to_string(plan.reference_elements) + " elements, step " + fmt(plan.reference_step) +
                " s): the present methods over mode sets " + sets + ", rkf45 at rtol " + span(plan.tolerances) +
                (plan.more_steppers ? ", rk8pd and msbdf" : "") +
                " and quasi-static stretch, the classical method, the field models (consistent, nonlinear) over " +
                field_sets + " with rkf45, the implicit sdirk4 and condensed stretch" +
                (plan.alpha_steps.empty() ? std::string()
                                          : ", generalized-alpha at fixed steps of " + span(plan.alpha_steps) + " s") +
                ", and the FE reference from " +
                span(plan.fe_elements) + " elements and steps of " + span(steps) +
                " s. The lines are each method's Pareto front and the front of every modal run together; the tables "
                "name, at each accuracy from 10 % to 0.1 % of the peak tip deflection, the cheapest modal run and the "
                "cheapest FE run within it, their ratio and whether the modal run costs at most a third of the FE's "
                "(docs/fastest.md). Reproduce one with `flexkane bench accuracy --scene scenes/problem2.toml`.");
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
FLEXKANE_PAPER_SECTION(90, "speed against accuracy", write_speed_accuracy);
}  // namespace flexkane::paper
#endif
