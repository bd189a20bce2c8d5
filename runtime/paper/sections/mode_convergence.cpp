// Mode convergence: do the paper's 2 stretch + 3 bending modes suffice? Every paper scene with
// several mode sets, present and present-sym, against 3 + 5 modes and the FE.
#include <algorithm>
#include <cmath>

#include "section.hpp"

namespace flexkane::paper {
namespace {

// cond(M(q = 0)) as 1 / rcond (the L1 estimate in the history's first row); NaN without it.
double initial_mass_condition(const RunResult& r) {
  const auto& cols = r.history.columns;
  if (r.history.rows.empty() || std::find(cols.begin(), cols.end(), "mass_rcond") == cols.end()) return NAN;
  return 1 / r.history.rows.front()[r.history.column("mass_rcond")];
}

std::string set_name(int stretch, int bending) { return std::to_string(stretch) + "x" + std::to_string(bending); }

struct Row {
  std::string scene, variant;
  int stretch, bending;
  const RunResult* run;
  double against_fe = NAN, against_largest = NAN;
};

// det M / det M0 in the history's last row (where a failed run stopped); NaN without it.
double last_det_ratio(const RunResult& r) {
  const auto& cols = r.history.columns;
  if (r.history.rows.empty() || std::find(cols.begin(), cols.end(), "mass_det_ratio") == cols.end()) return NAN;
  return r.history.rows.back()[r.history.column("mass_det_ratio")];
}

// The prose of the mode-convergence table: what it says, in numbers taken from its rows.
std::string convergence_text(const std::vector<Row>& rows, int paper_stretch, int paper_bending,
                             int largest_stretch, int largest_bending) {
  auto find = [&](const std::string& scene, const std::string& variant, int ns, int nb) -> const Row* {
    for (const Row& r : rows)
      if (r.scene == scene && r.variant == variant && r.stretch == ns && r.bending == nb) return &r;
    return nullptr;
  };
  double p1_vs_largest = 0, p1_vs_fe = 0;
  for (const char* sc : {"P1 case 1", "P1 case 2", "P1 case 3"})
    if (const Row* r = find(sc, "present", paper_stretch, paper_bending)) {
      p1_vs_largest = std::max(p1_vs_largest, r->against_largest);
      if (std::isfinite(r->against_fe)) p1_vs_fe = std::max(p1_vs_fe, r->against_fe);
    }
  std::string text = "For Problem 1 the paper's " + std::to_string(paper_stretch) + " + " +
                     std::to_string(paper_bending) + " modes are within " + fmt(1000 * p1_vs_largest, 2) +
                     " mm of " + std::to_string(largest_stretch) + " + " + std::to_string(largest_bending) +
                     " (largest over the three cases) and within " + fmt(1000 * p1_vs_fe, 2) +
                     " mm of the FE reference (cases 2 and 3).";
  double third_stretch = 0;
  bool have_third = false;
  for (const char* sc : {"P1 case 1", "P1 case 2", "P1 case 3"})
    if (const Row* r = find(sc, "present", largest_stretch - 1, largest_bending)) {
      have_third = true;
      third_stretch = std::max(third_stretch, r->against_largest);
    }
  if (have_third)
    text += " A third stretch mode (" + set_name(largest_stretch - 1, largest_bending) + " against " +
            set_name(largest_stretch, largest_bending) + ") moves the tip by at most " +
            fmt(1000 * third_stretch, 2) + " mm.";
  auto append = [](std::string& list, const std::string& item) { list += (list.empty() ? "" : ", ") + item; };
  std::string p2_ok, p2_failed, conditions;
  for (const Row& r : rows)
    if (r.scene == "P2" && r.variant == "present") {
      if (r.run->ok)
        append(p2_ok, set_name(r.stretch, r.bending));
      else
        append(p2_failed, set_name(r.stretch, r.bending) + " at " + fmt(r.run->t_reached, 3) + " s (" +
                              r.run->failure + ", det M / det M0 = " + fmt(last_det_ratio(*r.run), 2) +
                              " at the last sample)");
      append(conditions,
             fmt(initial_mass_condition(*r.run), 2) + " (" + set_name(r.stretch, r.bending) + ")");
    }
  text += " For Problem 2 the present method reaches the end with " +
          (p2_ok.empty() ? std::string("no set") : p2_ok) +
          (p2_failed.empty() ? std::string(".") : " and fails with " + p2_failed + ".");
  text +=
      " The left-end frame's cantilever modes can imitate the rigid lateral motions in the mass sense: "
      "cond(M0) (1/rcond, "
      "L1 estimate) is " +
      conditions +
      ", and where a run fails the first-order M1(q) of the rigid columns tips M(q) "
      "over.";
  int sym_ok = 0, sym_all = 0;
  for (const Row& r : rows)
    if (r.variant == "present-sym") {
      ++sym_all;
      sym_ok += r.run->ok ? 1 : 0;
    }
  text += " present-sym (the whole first-order Gram matrix, symmetric) reaches the end in " +
          std::to_string(sym_ok) + " of " + std::to_string(sym_all) +
          " runs; but it keeps q*qddot products in M without the matching qdot*qdot terms in f, "
          "so it breaks linear momentum balance at second order, which Problem 2's large deformation makes "
          "visible (see "
          "the trajectory column of runs/ and the README).";
  return text;
}

void write_mode_convergence(PaperContext& ctx) {
  Document& doc = ctx.document();
  const Scene paper_scene = problem1_scene(ctx, 1);
  doc.heading(2, "Mode convergence: do " + std::to_string(paper_scene.stretch) + " stretch + " +
                     std::to_string(paper_scene.bending) + " bending modes suffice?");
  struct SceneCase {
    const char* name;
    const char* key;
    int problem1_case;  // 0: Problem 2
    Scene scene;
    const RunResult* fe;
  };
  const std::vector<SceneCase> scenes{{"P1 case 1", "p1_case1", 1, problem1_scene(ctx, 1), nullptr},
                                      {"P1 case 2", "p1_case2", 2, problem1_scene(ctx, 2), &problem1_run(ctx, 2, "fe")},
                                      {"P1 case 3", "p1_case3", 3, problem1_scene(ctx, 3), &problem1_run(ctx, 3, "fe")},
                                      {"P2", "p2", 0, problem2_scene(ctx), &problem2_run(ctx, "fe")}};
  const int largest_stretch = 3, largest_bending = 5;
  std::vector<std::pair<int, int>> sets{{1, 2}, {2, 3}, {2, 5}, {3, 5}};
  if (ctx.quick()) sets = {{2, 3}, {3, 5}};
  const std::vector<std::string> variants{"present", "present-sym"};

  std::vector<Row> rows;
  for (const auto& sc : scenes)
    for (const std::string& variant : variants) {
      if (variant == "present-sym" && std::string(sc.key) != "p2" && ctx.quick()) continue;
      Scene big = with_method(sc.scene, variant);
      big.stretch = largest_stretch;
      big.bending = largest_bending;
      const std::string largest = set_name(largest_stretch, largest_bending);
      const RunResult& ref = ctx.run(std::string(sc.key) + "_" + variant + "_" + largest, big,
                                     std::string(sc.name) + ", " + variant + " " + largest);
      for (auto [ns, nb] : sets) {
        Scene s = with_method(sc.scene, variant);
        s.stretch = ns;
        s.bending = nb;
        // The paper's set of the present method is the run the figures already used.
        const bool paper_set = variant == "present" && ns == sc.scene.stretch && nb == sc.scene.bending;
        const RunResult& r =
            paper_set ? (sc.problem1_case ? problem1_run(ctx, sc.problem1_case, "present") : problem2_run(ctx, "present"))
                      : ctx.run(std::string(sc.key) + "_" + variant + "_" + set_name(ns, nb), s,
                                std::string(sc.name) + ", " + variant + " " + set_name(ns, nb));
        Row row{sc.name, variant, ns, nb, &r};
        if (sc.fe) row.against_fe = compare_runs(r, *sc.fe).tip_max;
        if (ref.ok) row.against_largest = compare_runs(r, ref).tip_max;
        rows.push_back(row);
      }
    }

  std::vector<std::vector<std::string>> table{{"scene", "variant", "modes", "status", "max |tip| (m)", "max |tip - tip(FE)| (m)",
                                               "max |tip - tip(3x5)| (m)", "cond M0 (1/rcond)", "wall s"}};
  for (const Row& r : rows)
    table.push_back({r.scene, r.variant, set_name(r.stretch, r.bending),
                     r.run->ok ? "ok" : "failed at " + fmt(r.run->t_reached, 3) + " s (" + r.run->failure + ")",
                     fmt(max_abs(column(*r.run, "tip_lateral"))), r.scene == "P1 case 1" ? "" : fmt(r.against_fe, 3),
                     fmt(r.against_largest, 3), fmt(initial_mass_condition(*r.run), 2), fmt(r.run->wall_s, 3)});
  doc.table(table);

  // The prose: what the table says, in numbers taken from it.
  doc.paragraph(convergence_text(rows, scenes[0].scene.stretch, scenes[0].scene.bending, largest_stretch,
                                 largest_bending));
}

}  // namespace
FLEXKANE_PAPER_SECTION(60, "mode convergence", write_mode_convergence);
}  // namespace flexkane::paper
