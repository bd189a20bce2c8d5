// Problem 2 (the very flexible beam under a torque and a force; paper Figs. 7-9): the tip
// deflection, the left-end trajectory and the flight configurations.
#include <cmath>

#include "common_figures.hpp"
#include "flexkane/deformed_shape.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/simulate.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// Fig. 9: the deformed beam at `times` (the model's own kinematics), bold at the first and the
// last. Returns false when no instant was within the run.
bool configurations_chart(PaperContext& ctx, const Scene& p2, const RunResult& run, const std::vector<double>& times) {
  const fk_model_info& info = find_kernel(kernel_request(p2), ctx.options().kernels);
  const auto family = make_mode_family(p2, info.n_bending);  // the run's: its scene's, for its set
  std::vector<std::string> names;
  std::vector<TimeSeries> cols;
  Chart c;
  c.title = "Fig. 9: flight configurations, Problem 2 (present method; bold: " + fmt(times.front()) + " s and " +
            fmt(times.back()) + " s)";
  c.xlabel = "x (m)";
  c.ylabel = "y (m)";
  c.equal_axes = true;
  c.key = "off";
  int k = 0;
  for (double t : times) {
    const std::size_t row = static_cast<std::size_t>(std::llround(t / p2.output.interval));
    if (row >= run.states.size()) continue;
    const auto shape = deformed_shape(*family, info, run.states[row], p2.beam.L, 101);
    TimeSeries xs, ys;
    for (std::size_t i = 0; i < shape.size(); ++i) {
      xs.t.push_back(static_cast<double>(i));
      ys.t.push_back(static_cast<double>(i));
      xs.v.push_back(shape[i].first);
      ys.v.push_back(shape[i].second);
    }
    names.push_back("x_" + fmt(t));
    names.push_back("y_" + fmt(t));
    cols.push_back(xs);
    cols.push_back(ys);
    const bool bold = t == times.front() || t == times.back();
    c.series.push_back({fmt(t) + " s", "fig09_problem2_configurations.csv", std::to_string(2 * k + 2) + ":" + std::to_string(2 * k + 3),
                        bold ? "lines lw 3.5 lc rgb '#000000'" : "lines lw 1 lc rgb '#808080'"});
    if (bold)
      c.extra.push_back("set label 't = " + fmt(t) + " s' at " + fmt(shape.back().first + 0.4) + "," + fmt(shape.back().second));
    ++k;
  }
  ctx.write_csv("fig09_problem2_configurations.csv", names, cols);
  if (c.series.empty()) return false;
  ctx.chart(c, "fig09_problem2_configurations");
  return true;
}

void write_problem2(PaperContext& ctx) {
  const Scene p2 = problem2_scene(ctx);
  const RunResult &p2p = problem2_run(ctx, "present"), &p2f = problem2_run(ctx, "fe");
  tip_chart(ctx, "fig07_problem2", "Fig. 7: Problem 2 (torque and force at the left end)", p2p, p2f, "fe", kFeTitle,
            p2.output.t_end, "bottom right");
  trajectory_chart(ctx, "fig08_problem2_trajectory", "Fig. 8: left-end trajectory, Problem 2", p2p, p2f);

  // Fig. 9: the paper draws the bold configurations at 3 and 13 s and 18 more at a 0.5 s
  // interval; 3..13 s at 0.5 s holds 21 instants, so we draw 3.5 .. 12.0 s between the bold
  // two (20 in all) and say so.
  const double first = 3.0, last = 13.0, spacing = 0.5;
  std::vector<double> times{first};
  for (double t = first + spacing; t <= last - 2 * spacing + 1e-9; t += spacing) times.push_back(t);
  times.push_back(last);
  const std::size_t instants_at_spacing = static_cast<std::size_t>(std::llround((last - first) / spacing)) + 1;
  const bool fig9 = configurations_chart(ctx, p2, p2p, times);

  Document& doc = ctx.document();
  doc.heading(2, "Problem 2 (Figs. 7-9)");
  const RunDifference d = compare_runs(p2p, p2f);
  const double peak = max_abs(column(p2p, "tip_lateral"));
  doc.figure("fig07_problem2.png", "Fig. 7: Problem 2 lateral deflection, present vs FE");
  doc.paragraph("What it shows: Problem 2's tip deflection (a very flexible beam, torque and force at the left end). The "
                "paper: good agreement in the transient, a phase difference in the steady state that it attributes to "
                "the artificial damping its FE needed. Here: the transient agrees (max difference " + fmt(d.tip_max, 3) +
                " m on a peak of " + fmt(peak, 3) + " m) and a steady-state phase difference remains although our FE has "
                "no damping at all: it is the present method's first-order truncation at a deflection of " +
                fmt(peak / p2.beam.L, 2) + " of the length, not only damping.");
  doc.figure("fig08_problem2_trajectory.png", "Fig. 8: left-end trajectory, Problem 2");
  doc.paragraph("What it shows: the left end's path for Problem 2, starting from the attitude theta0 = " +
                fmt(p2.initial.theta, 4) + " rad (the scene's initial.theta). The paper: a small difference between the "
                "methods, attributed to damping; axes x 0..20, y -2..10. Here: the paths part by up to " +
                fmt(d.trajectory_max, 3) + " m (the rotation angle again).");
  if (fig9) {
    doc.figure("fig09_problem2_configurations.png", "Fig. 9: " + std::to_string(times.size()) +
                                                        " flight configurations of Problem 2 with the elastic deformation, bold at " +
                                                        fmt(first) + " s and " + fmt(last) + " s");
    doc.paragraph("What it shows: the deformed beam in N at " + std::to_string(times.size()) +
                  " instants (the model's own kinematics, u1 = s - 1/2 int (u2')^2). The paper's Fig. 9 shows the same "
                  "picture: the beam bent while the loads act (" + fmt(first) + " s), then tumbling nearly straight while "
                  "it drifts along n1. The paper draws the bold configurations at " + fmt(first) + " and " + fmt(last) +
                  " s and 18 more at " + fmt(spacing) + " s spacing; " + fmt(first) + ".." + fmt(last) + " s at " +
                  fmt(spacing) + " s has " + std::to_string(instants_at_spacing) + " instants, so we draw " + fmt(first) +
                  ", " + fmt(first + spacing) + ", ..., " + fmt(times[times.size() - 2]) + " and " + fmt(last) + " (" +
                  std::to_string(times.size()) + " in all).");
  }
}

}  // namespace
FLEXKANE_PAPER_SECTION(40, "Problem 2", write_problem2);
}  // namespace flexkane::paper
