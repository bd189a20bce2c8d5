// Beyond the paper: linear models (issue 26, docs/linear.md). The Campbell diagram of Problem 1's
// beam (present, classical, nonlinear and the FE spun at prescribed rates), and the lowest
// eigenvalues of the linear model along Problem 1 case 1's run for present and classical: where
// the classical equations lose their stiffness, and when the classical run fails.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "flexkane/linear.hpp"
#include "flexkane/modes.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// The lowest chordwise mode's frequency (NaN when it is not oscillating) and the largest real
// part of A's elastic eigenvalues (1/s) at t of the scene's run.
struct Spectrum {
  double frequency = NAN, growth = NAN;
};
Spectrum spectrum_at(const Scene& scene, double t, const KernelOptions& kernels) {
  linear::LinearizeOptions o;
  o.at = t;
  o.kernels = kernels;
  o.stations = 2;
  const linear::LinearModel lm = linear::linearize(scene, o);
  Spectrum s;
  for (const linear::Mode& m : lm.modes) {
    if (m.kind == "rigid") continue;
    s.growth = std::isnan(s.growth) ? m.eigenvalue.real() : std::max(s.growth, m.eigenvalue.real());
    if (m.kind == "chordwise" && m.order == 1) s.frequency = m.frequency;
  }
  return s;
}

void campbell_part(PaperContext& ctx, const Scene& p1, double omega1) {
  linear::CampbellSpec spec;
  spec.omega_min = 0;
  spec.omega_max = 2 * omega1;
  spec.count = ctx.quick() ? 9 : 26;
  spec.methods = {Method::present, Method::classical, Method::nonlinear};
  if (linear::have_fe()) spec.methods.push_back(Method::fe);
  spec.fe_elements = ctx.quick() ? 8 : p1.fe.elements;
  ctx.log("Campbell diagram of Problem 1's beam (" + std::to_string(spec.count) + " rates)");
  const linear::CampbellResult r = linear::campbell(p1, spec, ctx.options().kernels);
  for (const std::string& n : linear::write_campbell(ctx.path("campbell_problem1"), r)) ctx.log("note: " + n);
  Document& doc = ctx.document();
  std::string text =
      "The beam of Problem 1 clamped to a hub on the axis and spun at " + std::to_string(spec.count) +
      " constant rates from 0 to " + fmt(spec.omega_max, 3) +
      " rad/s, each method linearized about its stretched equilibrium (flexkane campbell; the FE with " +
      std::to_string(spec.fe_elements) + " elements from its tangent stiffness and mass about its own).";
  for (const auto& [method, at] : r.lost_at)
    text += " " + method +
            (std::isfinite(at)
                 ? ": the lowest chordwise frequency reaches zero at Omega = " + fmt(at, 5) + " rad/s"
                 : ": the lowest chordwise mode stays") +
            ";";
  text += " the first cantilever bending frequency is omega_1 = " + fmt(r.first_bending_frequency, 5) +
          " rad/s. Past it the classical equations have a real positive eigenvalue: the divergence of Fig. 3 "
          "is predicted by "
          "the linear model alone. The present method, the nonlinear modal model and the FE stiffen with the "
          "spin.";
  doc.paragraph(text);
  std::vector<std::vector<std::string>> rows{
      {"method", "Omega (rad/s)", "chordwise 1", "chordwise 2", "axial 1"}};
  for (Method m : spec.methods)
    for (double om : {0.0, omega1, spec.omega_max}) {
      std::vector<std::string> row{to_string(m), fmt(om, 4), "", "", ""};
      double best = INFINITY;
      for (const auto& c : r.rows)
        if (c.method == to_string(m)) best = std::min(best, std::abs(c.omega - om));
      for (const auto& c : r.rows)
        if (c.method == to_string(m) && std::abs(c.omega - om) == best) {
          const int col = c.kind == "axial" ? (c.order == 1 ? 4 : -1) : (c.order <= 2 ? 1 + c.order : -1);
          if (col > 0) row[col] = std::isfinite(c.frequency) ? fmt(c.frequency, 5) : "lost";
          row[1] = fmt(c.omega, 4);
        }
      rows.push_back(row);
    }
  doc.table(rows);
  if (std::filesystem::exists(ctx.path("campbell_problem1/campbell.png")))
    doc.figure("campbell_problem1/campbell.png",
               "Campbell diagram of Problem 1's beam: chordwise frequencies, kP lines, crossings");
}

// The times to linearize at: every step of the run, and closer before the classical run fails.
std::vector<double> sample_times(double t_end, double step, const RunResult& classical) {
  std::vector<double> t;
  for (double x = 0; x <= t_end + 1e-9; x += step) t.push_back(x);
  if (!classical.ok)
    for (double d : {0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005})
      if (classical.t_reached - d > 0) t.push_back(classical.t_reached - d);
  std::sort(t.begin(), t.end());
  return t;
}

void eigenvalue_part(PaperContext& ctx, const Scene& c1, double omega1) {
  const RunResult& classical = problem1_run(ctx, 1, "classical");
  const double t_end = c1.output.t_end, step = ctx.quick() ? 1.0 : 0.5;
  // Lost stiffness: an eigenvalue that grows by e within one period of the lowest elastic mode
  // (real part above its frequency / 2 pi): the linear model's response is then its divergence.
  const auto unstable = [](const Spectrum& s) { return s.growth > s.frequency / (2 * M_PI); };
  TimeSeries fp, fc, gp, gc;
  double lost_at = NAN, present_growth = -INFINITY, present_ratio = 0;
  for (const double t : sample_times(t_end, step, classical)) {
    const Spectrum p = spectrum_at(c1, t, ctx.options().kernels);
    fp.t.push_back(t), fp.v.push_back(p.frequency), gp.t.push_back(t), gp.v.push_back(p.growth);
    present_growth = std::max(present_growth, p.growth);
    present_ratio = std::max(present_ratio, p.growth / (p.frequency / (2 * M_PI)));
    Spectrum c;
    if (classical.ok || t < classical.t_reached)
      c = spectrum_at(with_method(c1, "classical"), t, ctx.options().kernels);
    fc.t.push_back(t), fc.v.push_back(c.frequency), gc.t.push_back(t), gc.v.push_back(c.growth);
    if (unstable(c) && std::isnan(lost_at)) lost_at = t;
  }
  ctx.write_csv(
      "linear_problem1_case1.csv",
      {"present_lowest_chordwise", "classical_lowest_chordwise", "present_growth", "classical_growth"},
      {fp, fc, gp, gc});
  Chart c;
  c.title = "Problem 1 case 1: the linear model along the run";
  c.xlabel = "Time (sec)";
  c.ylabel = "lowest chordwise frequency (rad/s)";
  c.y2label = "largest real part of the elastic eigenvalues (1/s)";
  c.series = {{"present: lowest chordwise frequency", "linear_problem1_case1.csv", "1:2", kPresentStyle},
              {"classical: lowest chordwise frequency", "linear_problem1_case1.csv", "1:3", kOtherStyle},
              {"present: largest real part", "linear_problem1_case1.csv", "1:4",
               "lines lw 1 lc rgb '#000000' dt 3", "x1y2"},
              {"classical: largest real part", "linear_problem1_case1.csv", "1:5",
               "lines lw 1 lc rgb '#d62728' dt 3", "x1y2"}};
  c.xrange = {{0, t_end}};
  c.key = "top left";
  if (std::isfinite(lost_at))
    c.extra.push_back("set arrow from " + fmt(lost_at, 6) + ", graph 0 to " + fmt(lost_at, 6) +
                      ", graph 1 nohead lc rgb '#d62728' dt 2");
  if (!classical.ok)
    c.extra.push_back("set arrow from " + fmt(classical.t_reached, 6) + ", graph 0 to " +
                      fmt(classical.t_reached, 6) + ", graph 1 nohead lc rgb '#000000' dt 4");
  ctx.chart(c, "linear_problem1_case1");
  std::string text =
      "The linear model of Problem 1 case 1 about the state of each run (flexkane linearize --at T, every " +
      fmt(step, 2) +
      " s and closer before the classical run fails): the free beam's lowest chordwise "
      "frequency and the largest real part of its elastic eigenvalues. ";
  text +=
      std::isfinite(lost_at)
          ? "The classical model first has an eigenvalue that grows by e within one period of its lowest "
            "elastic mode (real part above frequency / 2 pi: it has lost its stiffness) at t = " +
                fmt(lost_at, 4) + " s (red line)"
          : "The classical model has no eigenvalue that grows by e within one period of its lowest elastic "
            "mode at the sampled times";
  text += classical.ok ? "; its run reaches the end."
                       : "; its run fails at t = " + fmt(classical.t_reached, 4) + " s (" +
                             classical.failure + ", black line).";
  text += " The present model's largest real part stays at or below " + fmt(present_growth, 3) +
          " 1/s (at most " + fmt(present_ratio, 2) +
          " of that limit) along its run; its lowest chordwise frequency (the free-free beam's; omega_1 = " +
          fmt(omega1, 4) + " rad/s is the cantilever's) goes from " + fmt(fp.v.front(), 4) + " to " +
          fmt(fp.v.back(), 4) + " rad/s as the beam spins up (geometric stiffening).";
  ctx.document().paragraph(text);
  if (ctx.has_figure("linear_problem1_case1"))
    ctx.document().figure("linear_problem1_case1.png",
                          "Lowest eigenvalues along Problem 1 case 1, present and classical");
}

void write_linear_models(PaperContext& ctx) {
  ctx.document().heading(2, "Beyond the paper: linear models and the Campbell diagram");
  const Scene c1 = problem1_scene(ctx, 1);
  const double b1 = CantileverModes::bending_root(1);
  const double omega1 = b1 * b1 * std::sqrt(c1.beam.EI / (c1.beam.rho * std::pow(c1.beam.L, 4)));
  campbell_part(ctx, c1, omega1);
  eigenvalue_part(ctx, c1, omega1);
}

}  // namespace
FLEXKANE_PAPER_SECTION(27, "linear models and the Campbell diagram", write_linear_models);
}  // namespace flexkane::paper
