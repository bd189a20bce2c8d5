// Present method against the FE reference (Problem 1 cases 2 and 3, Problem 2): the tip
// deflections, the left-end paths, and why the paths part (the rotation angle's lead).
#include <cmath>

#include "flexkane/deformed_shape.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/simulate.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// The rigid rotation at the end of the torque: theta = 1/I int_0^tf (tf - t) T(t) dt with
// I = rho L^3 / 12 (rad; the scene's first load, a torque).
double rigid_rotation_at_end_of_torque(const Scene& s) {
  const double tf = s.loads.at(0).history.t_final;
  const double I = s.beam.rho * std::pow(s.beam.L, 3) / 12;
  double rigid = 0;
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    const double t = (i + 0.5) * tf / N;
    rigid += (tf - t) * load_value(s, s.loads[0], t) * tf / N / I;
  }
  return rigid;
}

// int_0^L u2^2 dx / (L^3 / 3) at the sample of largest |u2(L)| while the torque acts: the
// size of the rotary inertia the first-order truncation drops, against the rigid beam's
// rho L^3 / 3 about O. u2 is the deformed shape's component along a2 (trapezoid rule).
struct DroppedInertia {
  double ratio = NAN, t = NAN;
};
DroppedInertia dropped_rotary_inertia(PaperContext& ctx, const Scene& s, const RunResult& run) {
  DroppedInertia d;
  if (run.states.empty()) return d;
  const TimeSeries tip = column(run, "tip_lateral"), theta = column(run, "theta");
  const double tf = s.loads.at(0).history.t_final;
  std::size_t at = 0;
  for (std::size_t i = 0; i < tip.v.size() && tip.t[i] <= tf; ++i)
    if (std::abs(tip.v[i]) > std::abs(tip.v[at])) at = i;
  const fk_model_info& info = find_kernel(kernel_request(s), ctx.options().kernels);
  const int points = 101;
  const auto family = make_mode_family(s, info.n_bending);  // the run's: its scene's, for its set
  const auto shape = deformed_shape(*family, info, run.states.at(at), s.beam.L, points);
  const double c = std::cos(theta.v[at]), sn = std::sin(theta.v[at]), h = s.beam.L / (points - 1);
  double integral = 0;
  for (int i = 0; i < points; ++i) {
    const double dx = shape[i].first - shape[0].first, dy = shape[i].second - shape[0].second;
    const double u2 = -sn * dx + c * dy;
    integral += (i == 0 || i == points - 1 ? 0.5 : 1.0) * u2 * u2 * h;
  }
  d.ratio = integral / (std::pow(s.beam.L, 3) / 3);
  d.t = tip.t[at];
  return d;
}

void write_agreement(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Agreement with the nonlinear FE reference");
  struct Case {
    const char* name;
    const RunResult *present, *fe;
  };
  const Case cases[] = {{"Problem 1 case 2", &problem1_run(ctx, 2, "present"), &problem1_run(ctx, 2, "fe")},
                        {"Problem 1 case 3", &problem1_run(ctx, 3, "present"), &problem1_run(ctx, 3, "fe")},
                        {"Problem 2", &problem2_run(ctx, "present"), &problem2_run(ctx, "fe")}};
  std::vector<std::vector<std::string>> rows{{"case", "max |tip|, present (m)", "max |tip|, FE (m)", "max |difference| (m)",
                                              "RMS difference (m)", "max trajectory distance (m)"}};
  for (const Case& c : cases) {
    const RunDifference d = compare_runs(*c.present, *c.fe);
    rows.push_back({c.name, fmt(max_abs(column(*c.present, "tip_lateral"))), fmt(max_abs(column(*c.fe, "tip_lateral"))),
                    fmt(d.tip_max, 3), fmt(d.tip_rms, 3), fmt(d.trajectory_max, 3)});
  }
  doc.table(rows);

  const Scene c2 = problem1_scene(ctx, 2);
  const RunResult &c2p = *cases[0].present, &c2f = *cases[0].fe;
  const double tf = c2.loads.at(0).history.t_final;
  const std::size_t row = static_cast<std::size_t>(std::llround(tf / c2.output.interval));
  const TimeSeries thp = column(c2p, "theta"), thf = column(c2f, "theta");
  const double lead = thp.v.back() - thf.v.back();
  const DroppedInertia dropped = dropped_rotary_inertia(ctx, c2, c2p);
  doc.paragraph("Problem 1 case 2's left ends part by up to the distance above although the deflections agree to the "
                "millimetre: the present method's rotation angle leads the FE's by " + fmt(lead, 3) + " rad at " +
                fmt(c2.output.t_end) + " s (" + fmt(100 * lead / thf.v.back(), 2) + " % of " + fmt(thf.v.back(), 4) +
                " rad), gained while the torque acts and the beam is bent; afterwards both spin at the same rate. At the "
                "end of the torque (t = " + fmt(tf) + " s) the rigid rotation is " + fmt(rigid_rotation_at_end_of_torque(c2), 6) +
                " rad, the FE's " + fmt(row < thf.v.size() ? thf.v[row] : NAN, 6) + " rad and the present method's " +
                fmt(row < thp.v.size() ? thp.v[row] : NAN, 6) + " rad. The lead is of the size of what the first-order "
                "truncation drops from the rotary inertia (rho int u2^2 dx and the shortening terms): rho int u2^2 dx "
                "alone is " + fmt(100 * dropped.ratio, 2) + " % of rho L^3/3 at the largest deflection under the torque "
                "(t = " + fmt(dropped.t, 3) + " s).");

  const Scene p2 = problem2_scene(ctx);
  doc.paragraph("Over " + fmt(c2.output.t_end) + " s, sampled every " + fmt(c2.output.interval) +
                " s. Problem 2 deflects the tip by " + fmt(max_abs(column(*cases[2].present, "tip_lateral")) / p2.beam.L, 2) +
                " of the beam's length; its difference reflects the first-order truncation of the present method at that "
                "deformation (the FE reference is exact in large rotation and deflection). Our FE needs no artificial "
                "damping (rho_inf = " + fmt(p2.fe.rho_infinity) + "), so the paper's 'disturbing responses' and its "
                "steady-state phase lag (which the paper attributes to the damping it had to add) do not appear here.");
}

}  // namespace
FLEXKANE_PAPER_SECTION(20, "agreement with the FE", write_agreement);
}  // namespace flexkane::paper
