// Stability diagrams (paper Figs. 11-13): where each method fails, over (load maximum, eta).
#ifdef FLEXKANE_HAVE_STABILITY
#include <cmath>
#include <map>
#include <string>

#include "flexkane/stability.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

namespace st = stability;

// What a sweep's table row says: its failing grid cells and their causes, the lowest failing
// load (any cell), and the boundary at the first and last eta rows that have one.
struct SweepSummary {
  int failing = 0, grid_cells = 0;
  double lowest_failure = INFINITY;
  std::string causes, first = "none", last = "none";
};

SweepSummary summarize(const st::StabilityResult& r) {
  SweepSummary out;
  std::map<std::string, int> causes;  // failure kind -> grid cells (sorted, so the text is deterministic)
  for (const auto& c : r.cells) {
    if (!c.ok) out.lowest_failure = std::min(out.lowest_failure, c.load);
    if (c.kind == "grid") {
      ++out.grid_cells;
      out.failing += c.ok ? 0 : 1;
      if (!c.ok) ++causes[std::string(c.failure)];
    }
  }
  for (const auto& [kind, n] : causes)
    out.causes += (out.causes.empty() ? "" : ", ") + kind + " " + std::to_string(n);
  for (const auto& b : r.boundary)
    if (b.found) {
      if (out.first == "none") out.first = fmt(b.critical, 3) + " at eta " + fmt(b.eta, 3);
      out.last = fmt(b.critical, 3) + " at eta " + fmt(b.eta, 3);
    }
  return out;
}

void write_stability_section(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Stability diagrams (Figs. 11-13): where each method fails");
  // The sweeps' settings, said in the prose as the library has them.
  const st::StabilitySpec torque = st::default_spec(st::LoadKind::torque), axial = st::default_spec(st::LoadKind::axial);
  const Scene cell = st::cell_scene(torque, 0.5 * (torque.eta_min + torque.eta_max), 0.5 * torque.load_max);
  const TimeHistory& h = cell.loads.at(0).history;
  const double alpha = torque.beam.slenderness();
  doc.paragraph("Dimensionless sweeps over (load maximum, eta) with Problem 2's slenderness (alpha^2 = " + fmt(alpha * alpha) +
                "), the load at " + (torque.location == 0 ? std::string("the left end") : "d/L = " + fmt(torque.location)) +
                " with the Problem-2 history (rise eta t*, t_f = " + fmt(h.t_final / h.t_rise) + " t_r), forces along " +
                direction_name(axial.direction) + " (following frame A); each cell runs to t_f + " + fmt(torque.settle) +
                " t*. A run fails when det M(q) leaves its sign at q = 0 (present, classical) or its Cholesky "
                "factorization fails (present-sym), when rcond(M) < " + fmt(torque.integrator.rcond_floor) +
                " at an output sample, when the step falls below " + fmt(torque.integrator.step_floor) +
                " s, when a value is not finite, or when " + fmt(static_cast<double>(torque.integrator.step_budget)) +
                " steps are spent. The boundary per eta row is bisected to " + fmt(torque.tolerance) +
                " of the load axis. Choices and the full tables: docs/stability.md; reproduce with "
                "`flexkane stability --load torque|axial|lateral [--method M] [--grid N]`.");
  struct Sweep {
    st::LoadKind load;
    const char* method;
    int stretch, bending, grid;
    const char* dir;
    const char* caption;
  };
  const int g = ctx.quick() ? 5 : 10, g2 = ctx.quick() ? 4 : 8;
  const std::vector<Sweep> sweeps{
      {st::LoadKind::torque, "present", 2, 3, g, "fig11_torque", "Fig. 11: torque Tbar_max against eta, present 2x3"},
      {st::LoadKind::axial, "present", 2, 3, g, "fig12_axial", "Fig. 12: axial force R1bar_max against eta, present 2x3"},
      {st::LoadKind::lateral, "present", 2, 3, g, "fig13_lateral", "Fig. 13: lateral force R2bar_max against eta, present 2x3"},
      {st::LoadKind::torque, "present", 3, 5, g2, "fig11_torque_present_3x5", "Torque plane, present 3x5"},
      {st::LoadKind::torque, "present-sym", 2, 3, g2, "fig11_torque_present-sym_2x3", "Torque plane, present-sym 2x3"},
      {st::LoadKind::torque, "classical", 2, 3, g2, "fig11_torque_classical_2x3", "Torque plane, classical 2x3"},
      // Issue 11: the consistent model's M is positive definite for every q, so what stops it is not M.
      {st::LoadKind::torque, "consistent", 2, 3, g2, "fig11_torque_consistent_2x3", "Torque plane, consistent 2x3"},
      {st::LoadKind::lateral, "consistent", 2, 3, g2, "fig13_lateral_consistent_2x3", "Lateral plane, consistent 2x3"}};
  std::vector<std::vector<std::string>> rows{{"plane", "method", "modes", "grid", "failing cells", "lowest failing load",
                                              "critical load, first eta row", "critical load, last eta row with a boundary",
                                              "failure causes (grid cells)", "wall s"}};
  double axial_lowest_failure = INFINITY, axial_axis = axial.load_max;
  for (const auto& sw : sweeps) {
    ctx.log(std::string("stability, ") + sw.caption + " ...");
    st::StabilitySpec spec = st::default_spec(sw.load);
    spec.method = choice_named<Method>(sw.method);
    spec.stretch = sw.stretch;
    spec.bending = sw.bending;
    spec.grid_load = spec.grid_eta = sw.grid;
    st::StabilityOptions opt;
    opt.kernels = ctx.options().kernels;
    opt.mechanism = std::string(sw.dir) == "fig11_torque";
    const st::StabilityResult r = st::run_stability(spec, opt);
    st::write_stability(ctx.path(sw.dir), r);
    const SweepSummary sum = summarize(r);
    const int failing = sum.failing, grid_cells = sum.grid_cells;
    const double lowest_failure = sum.lowest_failure;
    const std::string& cause_text = sum.causes;
    if (sw.load == st::LoadKind::axial && std::string(sw.method) == "present") {
      axial_lowest_failure = lowest_failure;
      axial_axis = spec.load_max;
    }
    const std::string &first = sum.first, &last = sum.last;
    rows.push_back({st::to_string(sw.load), sw.method, std::to_string(sw.stretch) + "x" + std::to_string(sw.bending),
                    std::to_string(sw.grid) + "x" + std::to_string(sw.grid), std::to_string(failing) + " of " + std::to_string(grid_cells),
                    std::isfinite(lowest_failure) ? fmt(lowest_failure, 3) : "none", first, last,
                    cause_text.empty() ? "none" : cause_text, fmt(r.wall_s, 3)});
    doc.figure(std::string(sw.dir) + "/stability.png", sw.caption);
    if (r.mechanism)
      doc.figure(std::string(sw.dir) + "/mechanism.png",
                 "The mechanism: det M/det M0 and the smallest singular value of M over time, just below and just above the boundary");
  }
  doc.table(rows);
  const std::optional<double> paper_axial = st::paper_load_axis(st::LoadKind::axial);
  std::string axial_text;
  if (paper_axial)
    axial_text = std::isfinite(axial_lowest_failure)
                     ? "the lowest failing axial load is " + fmt(axial_lowest_failure, 3) + (axial_lowest_failure > *paper_axial ? ", so nothing fails" : "") +
                           " on Fig. 12's axis 0.." + fmt(*paper_axial) + " (our axis runs to " + fmt(axial_axis) + ")"
                     : "no axial load fails up to " + fmt(axial_axis) + " (Fig. 12's axis ends at " + fmt(*paper_axial) + ")";
  doc.paragraph("As the paper describes, small loads always integrate and large loads fail; the table gives, per plane, the "
                "lowest failing load and the boundary at the first and last eta rows. Failures are the mass matrix going "
                "singular (det M/det M0 -> 0, often seen as a collapse of the step; cells.csv has each cell's cause). A "
                "larger mode set fails sooner; present-sym fails by a blow-up with M still healthy (its missing qdot "
                "qdot terms); the consistent model's M is positive definite for every q, so none of its failures is the mass "
                "matrix (the causes column says what stopped it; docs/field_models.md reads its lateral-plane runaway); " +
                axial_text + ". The FE reference is not swept here: docs/stability.md has its planes "
                "(it fails only far outside them, by Newton non-convergence that a smaller step removes).");
}

}  // namespace
FLEXKANE_PAPER_SECTION(80, "stability diagrams", write_stability_section);
}  // namespace flexkane::paper
#endif
