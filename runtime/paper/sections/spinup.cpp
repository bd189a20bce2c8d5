// Beyond the paper: prescribed spin-up (issue 16, docs/prescribed_motion.md). Kane, Ryan &
// Banerjee's spin-up of the Problem 1 beam: the tip deflection of the present and classical
// methods and the FE, the drive torque, a faster spin-up, a steady spin on a hub, and the plane
// over (Omega_s, T_s) that shows where each method fails.
#include <cmath>
#include <sstream>

#include "flexkane/modes.hpp"
#include "flexkane/motion.hpp"
#include "flexkane/simulate.hpp"
#include "common_figures.hpp"
#include "section.hpp"
#ifdef FLEXKANE_HAVE_STABILITY
#include "flexkane/spinup_plane.hpp"
#endif

namespace flexkane::paper {
namespace {

// The largest |W - (K + U - K0 - U0)| over the samples: the drive's work against the energy.
double energy_residual(const RunResult& r, const std::string& kinetic, const std::string& strain) {
  const TimeSeries W = column(r, "drive_work"), K = column(r, kinetic), U = column(r, strain);
  double d = 0;
  for (std::size_t i = 0; i < W.v.size(); ++i) d = std::max(d, std::abs(W.v[i] - (K.v[i] + U.v[i] - K.v[0] - U.v[0])));
  return d;
}

// Upward zero crossings of the tip deflection after t_from: the mean angular frequency, rad/s.
double vibration_frequency(const RunResult& r, double t_from) {
  const TimeSeries y = column(r, "tip_lateral");
  std::vector<double> up;
  for (std::size_t k = 1; k < y.t.size(); ++k)
    if (y.t[k - 1] > t_from && y.v[k - 1] < 0 && y.v[k] >= 0)
      up.push_back(y.t[k - 1] + (y.t[k] - y.t[k - 1]) * -y.v[k - 1] / (y.v[k] - y.v[k - 1]));
  if (up.size() < 2) return NAN;
  return 2 * M_PI * static_cast<double>(up.size() - 1) / (up.back() - up.front());
}

std::string run_state(const RunResult& r) {
  return r.ok ? "reaches " + fmt(r.t_reached, 3) + " s" : "fails at " + fmt(r.t_reached, 3) + " s (" + r.failure + ")";
}

// The field models through the same partition: not truncated in the elastic coordinates, so
// their rigid rows (the drive) balance the energy to the integration's accuracy.
void write_field_spinups(PaperContext& ctx, const Scene& kane, const RunResult& present,
                         const RunResult& fe) {
  Document& doc = ctx.document();
  std::vector<std::vector<std::string>> field_rows{
      {"method", "peak tip (m)", "max tip difference to the FE (mm)", "max drive-torque difference (N m)",
       "drive work (J)", "energy balance (J)", "CPU (s)"}};
  auto field_row = [&](const std::string& label, const RunResult& r) {
    field_rows.push_back({label, fmt(max_abs(column(r, "tip_lateral")), 4),
                          fmt(1000 * max_difference(r, fe, "tip_lateral"), 3),
                          fmt(max_difference(r, fe, "drive_torque"), 3),
                          fmt(column(r, "drive_work").v.back(), 6),
                          fmt(energy_residual(r, "kinetic_energy", "strain_energy"), 3), fmt(r.cpu_s, 3)});
  };
  field_row("present", present);
  for (const char* method : {"consistent", "nonlinear"}) {
    const RunResult& r = ctx.run(std::string("spinup_") + method, with_method(kane, method),
                                 std::string("spin-up, ") + method);
    if (r.ok)
      field_row(method, r);
    else
      field_rows.push_back({method, run_state(r), "", "", "", "", ""});
  }
  doc.paragraph(
      "The field models (docs/field_models.md) run the spin-up through the same partition, with the same "
      "modes (" +
      std::to_string(kane.stretch) + "x" + std::to_string(kane.bending) +
      "). Their equations are "
      "not series in the elastic coordinates, so neither are their rigid rows: the drive's work balances the "
      "energy to the integration's accuracy (the history's precision), where the present method's "
      "first-order "
      "rigid rows leave a residual of second order in the deformation.");
  doc.table(field_rows);
}

// Kane et al.'s spin-up: present, classical and the FE, the drive torque, then the field models.
void write_kane_spinup(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Beyond the paper: prescribed spin-up");
  const Scene kane = ctx.scene("spinup_kane1987.toml");
  const RunResult& present = ctx.run("spinup_present", kane, "spin-up (Kane et al. 1987), present");
  const RunResult& classical = ctx.run("spinup_classical", with_method(kane, "classical"), "spin-up, classical");
  const RunResult& fe = ctx.run("spinup_fe", with_method(kane, "fe"), "spin-up, FE");
  const double omega_s = kane.motion.history.amplitude, T_s = kane.motion.history.t_rise;
  const double beta1L = CantileverModes::bending_root(1);
  const double omega1 = beta1L * beta1L * std::sqrt(kane.beam.EI / (kane.beam.rho * std::pow(kane.beam.L, 4)));

  ctx.write_csv("spinup_tip.csv", {"present", "classical", "fe"},
                {column(present, "tip_lateral"), column(classical, "tip_lateral"), column(fe, "tip_lateral")});
  Chart tip;
  tip.title = "Spin-up of Kane et al. (1987): tip deflection";
  tip.xlabel = "t (s)";
  tip.ylabel = "u2(L) (m)";
  tip.yrange = std::pair{-1.2, 0.3};
  tip.key = "bottom left";
  tip.series = {{"Present modeling", "spinup_tip.csv", "1:2", kPresentStyle},
                {"Classical linear modeling", "spinup_tip.csv", "1:3", kOtherStyle},
                {"Nonlinear F.E. modeling (flexkane)", "spinup_tip.csv", "1:4", "lines lw 2 dt 3 lc rgb '#1f77b4'"}};
  ctx.chart(tip, "spinup_tip");

  // The rigid body's share of the drive torque: J Omega_dot with J = rho L^3 / 3 (on the axis).
  const double J = kane.beam.rho * std::pow(kane.beam.L, 3) / 3;
  TimeSeries rigid = column(present, "drive_torque");
  const PrescribedMotion motion(kane);
  for (std::size_t i = 0; i < rigid.t.size(); ++i) rigid.v[i] = J * motion.at(rigid.t[i]).omega_dot;
  ctx.write_csv("spinup_torque.csv", {"present", "fe", "rigid"}, {column(present, "drive_torque"), column(fe, "drive_torque"), rigid});
  Chart torque;
  torque.title = "Spin-up: the drive torque";
  torque.xlabel = "t (s)";
  torque.ylabel = "drive torque (N m)";
  torque.key = "top right";
  torque.series = {{"Present modeling", "spinup_torque.csv", "1:2", kPresentStyle},
                   {"Nonlinear F.E. modeling (flexkane)", "spinup_torque.csv", "1:3", kOtherStyle},
                   {"Rigid beam, J dOmega/dt", "spinup_torque.csv", "1:4", "lines lw 1 lc rgb '#7f7f7f'"}};
  ctx.chart(torque, "spinup_torque");

  doc.paragraph(
      "The spin-up of Kane, Ryan and Banerjee (J. Guidance 10(2), 1987), the benchmark of geometric stiffening: the "
      "Problem 1 beam (their beam) clamped on the axis and driven by Omega(t) = Omega_s/T_s (t - T_s/(2 pi) sin(2 pi "
      "t/T_s)) to Omega_s = " + fmt(omega_s) + " rad/s in T_s = " + fmt(T_s) + " s (scenes/spinup_kane1987.toml). With "
      "the rigid speeds prescribed, only the elastic rows of Kane's equations are integrated; the rigid rows give what "
      "the drive supplies (docs/prescribed_motion.md). The first bending frequency is " + fmt(omega1, 3) +
      " rad/s: past it the classical method has lost its bending stiffness.");
  doc.figure("spinup_tip.png", "Spin-up: tip deflection u2(L) in frame A, present, classical and FE");
  doc.paragraph("The present method " + run_state(present) + " with a peak tip deflection of " +
                fmt(max_abs(column(present, "tip_lateral")), 4) + " m; the FE (" + std::to_string(kane.fe.elements) +
                " elements, " + fmt(1000 * kane.fe.time_step) + " ms steps) peaks at " + fmt(max_abs(column(fe, "tip_lateral")), 4) +
                " m, and the two differ by at most " + fmt(1000 * max_difference(present, fe, "tip_lateral"), 3) +
                " mm. The classical method " + run_state(classical) +
                (classical.ok ? "" : ": " + classical.reason) + ". The FE, which needs no stiffening terms, decides: the present method is right.");
  doc.figure("spinup_torque.png", "Spin-up: the drive torque about the axis, present and FE, and the rigid beam's J dOmega/dt");
  const double work = column(present, "drive_work").v.back(), work_fe = column(fe, "drive_work").v.back();
  doc.paragraph("The drive torque peaks at " + fmt(max_abs(column(present, "drive_torque")), 4) + " N m (present) and " +
                fmt(max_abs(column(fe, "drive_torque")), 4) + " N m (FE), the two within " +
                fmt(max_difference(present, fe, "drive_torque"), 3) + " N m; the rigid beam's J dOmega/dt alone peaks at " +
                fmt(max_abs(rigid), 4) + " N m, the flexible beam's lag adds the rest. Energy balance: the drive's work " +
                fmt(work, 6) + " J (present; FE " + fmt(work_fe, 6) + " J) against the change of kinetic plus strain energy: "
                "off by at most " + fmt(energy_residual(present, "kinetic_energy", "strain_energy"), 3) +
                " J for the present method, whose rigid rows are first order in the elastic coordinates, and by " +
                fmt(energy_residual(fe, "kinetic_energy", "strain_energy"), 3) + " J for the FE's energy-momentum scheme (its discrete "
                "energy balance).");

  write_field_spinups(ctx, kane, present, fe);
}

// A faster spin-up and a steady spin on a hub.
void write_fast_and_hub(PaperContext& ctx) {
  Document& doc = ctx.document();
  const Scene fast = ctx.scene("spinup_fast.toml"), hub = ctx.scene("spin_hub_steady.toml");
  const RunResult& fast_p = ctx.run("spinup_fast_present", fast, "fast spin-up, present");
  const RunResult& fast_c = ctx.run("spinup_fast_classical", with_method(fast, "classical"), "fast spin-up, classical");
  const RunResult& fast_f = ctx.run("spinup_fast_fe", with_method(fast, "fe"), "fast spin-up, FE");
  const RunResult& hub_p = ctx.run("spin_hub_present", hub, "steady spin on a hub, present");
  const RunResult& hub_c = ctx.run("spin_hub_classical", with_method(hub, "classical"), "steady spin on a hub, classical");
  const RunResult& hub_f = ctx.run("spin_hub_fe", with_method(hub, "fe"), "steady spin on a hub, FE");
  // After the nudge: the end of its table.
  const double t_nudge = hub.loads.empty() || hub.loads.front().history.times.empty() ? hub.output.t_end
                                                                                       : hub.loads.front().history.times.back();
  std::vector<std::vector<std::string>> rows{
      {"scene", "peak tip, present (m)", "peak tip, FE (m)", "max tip difference (mm)", "peak drive torque (N m)",
       "max torque difference (N m)", "classical"},
      {"spin-up to " + fmt(fast.motion.history.amplitude) + " rad/s in " + fmt(fast.motion.history.t_rise) + " s",
       fmt(max_abs(column(fast_p, "tip_lateral")), 4), fmt(max_abs(column(fast_f, "tip_lateral")), 4),
       fmt(1000 * max_difference(fast_p, fast_f, "tip_lateral"), 3), fmt(max_abs(column(fast_p, "drive_torque")), 4),
       fmt(max_difference(fast_p, fast_f, "drive_torque"), 3), run_state(fast_c)},
      {"steady " + fmt(hub.motion.history.amplitude) + " rad/s (reached in " + fmt(hub.motion.history.t_rise) +
           " s), hub radius " + fmt(hub.motion.hub_radius) + " m",
       fmt(max_abs(column(hub_p, "tip_lateral")), 3), fmt(max_abs(column(hub_f, "tip_lateral")), 3),
       fmt(1000 * max_difference(hub_p, hub_f, "tip_lateral"), 3), fmt(max_abs(column(hub_p, "drive_torque")), 3),
       fmt(max_difference(hub_p, hub_f, "drive_torque"), 3), run_state(hub_c)}};
  doc.table(rows);
  doc.paragraph("On the hub (scenes/spin_hub_steady.toml) a small torque pulse, over at " + fmt(t_nudge) +
                " s sets the spinning beam vibrating in the plane of rotation; its chordwise frequency, counted from the "
                "tip deflection's zero crossings after the pulse, is " + fmt(vibration_frequency(hub_p, t_nudge), 5) + " rad/s (present) and " +
                fmt(vibration_frequency(hub_f, t_nudge), 5) + " rad/s (FE). The linear frequencies of the present method "
                "at a steady spin are checked against the published table of Chung & Yoo (J. Sound Vib. 249(1), 2002, "
                "Table 2) in tests/unit/test_prescribed_motion.cpp.");
}

#ifdef FLEXKANE_HAVE_STABILITY
// Where each method fails over the plane (Omega_s, T_s) of Kane's law.
void write_spinup_plane(PaperContext& ctx) {
  Document& doc = ctx.document();
  // The plane over (Omega_s, T_s).
  stability::SpinupPlaneSpec spec = stability::default_spinup_plane(ctx.scene("spinup_kane1987.toml"));
  if (ctx.quick()) {
    spec.omegas = {2, 8};
    spec.durations = {2, 8};
  }
  ctx.log("spin-up plane: " + std::to_string(spec.omegas.size() * spec.durations.size()) + " points x 3 methods ...");
  const std::vector<stability::SpinupCell> cells = stability::run_spinup_plane(spec, ctx.options().kernels);
  write_file_atomic(ctx.path("spinup_plane.csv"), stability::spinup_cells_csv(cells));
  const std::vector<std::pair<std::string, std::string>> methods{{"present", "present"}, {"classical", "classical"}, {"fe", "FE"}};
  std::vector<std::vector<std::string>> summary{{"method", "cells", "within the tolerance", "off the FE", "the run fails"}};
  for (const auto& [method, label] : methods) {
    std::ostringstream o;
    o << "omega_s,T_s,outcome\n";  // 0 ok, 1 inaccurate (tip off the FE's), 2 the run failed
    int failed = 0, inaccurate = 0, total = 0;
    for (const auto& c : cells) {
      if (c.method != method) continue;
      ++total;
      const int code = c.ok ? 0 : c.failure == "inaccurate" ? 1 : 2;
      failed += code == 2;
      inaccurate += code == 1;
      o << c.omega_s << "," << c.duration << "," << code << "\n";
    }
    write_file_atomic(ctx.path("spinup_plane_" + method + ".csv"), o.str());
    Chart plane;
    plane.title = "Spin-up plane, " + label + ": where the method fails";
    plane.xlabel = "Omega_s (rad/s)";
    plane.ylabel = "T_s (s)";
    plane.logy = true;
    plane.key = "outside right";
    plane.width = 700;
    plane.height = 420;
    const std::string csv = "spinup_plane_" + method + ".csv";
    plane.series = {{"integrates, within " + fmt(100 * spec.tolerance) + " % of the FE", csv, "1:($3==0?$2:1/0)",
                     "points pt 7 ps 1.5 lc rgb '#2ca02c'"},
                    {"integrates, off the FE", csv, "1:($3==1?$2:1/0)", "points pt 9 ps 1.8 lc rgb '#ff7f0e'"},
                    {"the run fails", csv, "1:($3==2?$2:1/0)", "points pt 2 ps 1.8 lw 2 lc rgb '#d62728'"}};
    ctx.chart(plane, "spinup_plane_" + method);
    summary.push_back({label, std::to_string(total), std::to_string(total - failed - inaccurate), std::to_string(inaccurate),
                       std::to_string(failed)});
  }
  std::ostringstream grid;
  grid << "Omega_s = ";
  for (std::size_t i = 0; i < spec.omegas.size(); ++i) grid << (i ? ", " : "") << spec.omegas[i];
  grid << " rad/s; T_s = ";
  for (std::size_t i = 0; i < spec.durations.size(); ++i) grid << (i ? ", " : "") << spec.durations[i];
  grid << " s";
  doc.paragraph("Where each method fails: Kane's law over the plane (" + grid.str() + "), each run to T_s + " +
                fmt(spec.settle) + " s. A modal run fails when its integration fails (under a prescribed motion: it "
                "diverges, its tip deflection passing the beam's length) and is off when its tip deflection differs "
                "from the FE's (" + std::to_string(spec.base.fe.elements) + " elements, " + fmt(1000 * spec.base.fe.time_step) +
                " ms) by more than " + fmt(100 * spec.tolerance) + " % of the FE's peak. Cells in spinup_plane.csv.");
  doc.table(summary);
  for (const auto& [method, label] : methods)
    doc.figure("spinup_plane_" + method + ".png", "Spin-up plane, " + label);
}
#endif

void write_spinup(PaperContext& ctx) {
  write_kane_spinup(ctx);
  write_fast_and_hub(ctx);
#ifdef FLEXKANE_HAVE_STABILITY
  write_spinup_plane(ctx);
#endif
}

}  // namespace
FLEXKANE_PAPER_SECTION(100, "Beyond the paper: prescribed spin-up", write_spinup);
}  // namespace flexkane::paper
