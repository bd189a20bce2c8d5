// Beyond the paper: the systems users bring (issue 27, docs/systems.md). The shipped scenes --
// the flexible pendulum (Berzeri & Shabana 2000: a pinned root under gravity, with and without a
// tip mass) and the hub-beam slew (a free hub driven by a motor torque) -- each run by the FE
// reference and the truncated modal methods, compared sample by sample; and a stiffer pendulum
// where the modal methods' small-deformation kinematics hold.
#include <cmath>
#include <string>
#include <vector>

#include "common_figures.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// When the scene's loads have ended (s): the energy is conserved from there on.
double loads_end(const Scene& s) {
  double t = 0;
  for (const Load& l : s.loads)
    t = std::max(t, l.history.kind == TimeHistory::Kind::constant ? l.history.t_end : l.history.t_final);
  return t;
}

// The energy's largest drift after t_from, relative to the largest kinetic energy.
double energy_drift(const RunResult& r, double t_from) {
  const TimeSeries E = column(r, "energy"), K = column(r, "kinetic_energy");
  double d = 0, e0 = NAN;
  for (std::size_t i = 0; i < E.v.size(); ++i) {
    if (E.t[i] < t_from) continue;
    if (std::isnan(e0)) e0 = E.v[i];
    d = std::max(d, std::abs(E.v[i] - e0));
  }
  return d / max_abs(K);
}

std::string state(const RunResult& r) {
  return r.ok ? "reaches " + fmt(r.t_reached, 3) + " s"
              : "fails at " + fmt(r.t_reached, 3) + " s (" + r.failure + ")";
}

// One scene's comparison: a row per modal method against the FE, and a chart of the root angle
// and the tip deflection. `field_models`: the consistent and nonlinear models too (the scenes whose
// terms they carry: gravity, the pinned root, the hub and the tip body).
void compare(PaperContext& ctx, const Scene& base, const std::string& key, const std::string& label,
             bool field_models = false) {
  Document& doc = ctx.document();
  Scene scene = base;
  if (ctx.quick()) scene.output.t_end = std::min(scene.output.t_end, 0.5);
  const RunResult& fe = ctx.run(key + "_fe", with_method(scene, "fe"), label + ", FE");
  const double quiet = loads_end(scene);
  std::vector<std::vector<std::string>> rows{{"method", "run", "peak tip deflection (m)",
                                              "max root angle difference (rad)", "max tip difference (m)",
                                              "energy drift / peak kinetic energy"}};
  rows.push_back(
      {"FE (" + std::to_string(base.fe.elements) + " elements, " + fmt(1000 * base.fe.time_step) + " ms)",
       state(fe), fmt(max_abs(column(fe, "tip_lateral")), 4), "-", "-", fmt(energy_drift(fe, quiet), 2)});
  std::vector<TimeSeries> theta{column(fe, "theta")}, tip{column(fe, "tip_lateral")};
  // --quick: the present method alone, over half a second (the kernels are made on demand).
  std::vector<std::string> methods{"present"};
  if (!ctx.quick()) methods = {"present", "present-sym", "classical"};
  if (!ctx.quick() && field_models) methods.insert(methods.end(), {"consistent", "nonlinear"});
  for (const std::string& method : methods) {
    const RunResult& r = ctx.run(key + "_" + method, with_method(scene, method), label + ", " + method);
    rows.push_back({method, state(r), fmt(max_abs(column(r, "tip_lateral")), 4),
                    fmt(max_difference(r, fe, "theta"), 3), fmt(max_difference(r, fe, "tip_lateral"), 3),
                    fmt(energy_drift(r, quiet), 2)});
    theta.push_back(column(r, "theta"));
    tip.push_back(column(r, "tip_lateral"));
  }
  doc.table(rows);
  std::vector<std::string> names{"fe"};
  for (const std::string& m : methods) names.push_back(m == "present-sym" ? "present_sym" : m);
  ctx.write_csv(key + "_theta.csv", names, theta);
  ctx.write_csv(key + "_tip.csv", names, tip);
  for (const auto& [what, csv, ylabel] :
       {std::tuple<std::string, std::string, std::string>{"root angle", key + "_theta.csv", "theta (rad)"},
        {"tip deflection", key + "_tip.csv", "u2(L) (m)"}}) {
    Chart c;
    c.title = label + ": " + what;
    c.xlabel = "t (s)";
    c.ylabel = ylabel;
    c.key = "bottom left";
    // Only the methods that ran (--quick runs present alone): a column per run, FE first.
    const std::vector<std::string> styles{kPresentStyle, "lines lw 1 lc rgb '#2ca02c'", kOtherStyle};
    c.series = {{"Nonlinear F.E. (flexkane)", csv, "1:2", "lines lw 2 dt 3 lc rgb '#1f77b4'"}};
    for (std::size_t i = 0; i < methods.size(); ++i)
      c.series.push_back({methods[i], csv, "1:" + std::to_string(i + 3), styles[i % styles.size()]});
    const std::string base_name = key + (what == "root angle" ? "_theta" : "_tip");
    ctx.chart(c, base_name);
    doc.figure(base_name + ".png", label + ": " + what + ", FE and the modal methods");
  }
}

// The large-deflection pendulum (scenes/flexible_pendulum_stiff.toml) run by the paper's method,
// the consistent and the nonlinear field models against the FE, and the nonlinear model as modes
// are added (issue 27: the field models carry gravity and the pinned root).
void compare_field_models(PaperContext& ctx) {
  Document& doc = ctx.document();
  Scene scene = ctx.scene("flexible_pendulum_stiff.toml");
  if (ctx.quick()) scene.output.t_end = std::min(scene.output.t_end, 0.5);
  const double L = scene.beam.L;
  doc.paragraph(
      "The Berzeri-Shabana pendulum with a stiffer material (EI = " + fmt(scene.beam.EI, 3) +
      " N m^2), scenes/flexible_pendulum_stiff.toml: still a large deflection (the tip swings far off the "
      "root section's axis as the beam whips through the bottom of the swing), but every section stays "
      "within 90 degrees of the root's, where the nonlinear modal model's exact foreshortening holds. The "
      "tip's path in N against the FE's (" +
      std::to_string(scene.fe.elements) + " elements, " + fmt(1000 * scene.fe.time_step) +
      " ms), and the energy (gravity's potential included) over the run:");
  const RunResult& fe = ctx.run("pendulum_large_fe", with_method(scene, "fe"), "Stiff flexible pendulum, FE");
  std::vector<std::vector<std::string>> rows{
      {"method", "modes", "run", "peak tip deflection (m)", "max tip path difference (m)",
       "max root angle difference (rad)", "energy drift / peak kinetic energy"}};
  rows.push_back({"FE", std::to_string(scene.fe.elements) + " elements", state(fe),
                  fmt(max_abs(column(fe, "tip_lateral")), 4), "-", "-", fmt(energy_drift(fe, 0), 2)});
  auto add = [&](const std::string& method, int stretch, int bending) {
    Scene s = with_method(scene, method);
    s.stretch = stretch;
    s.bending = bending;
    const std::string modes = std::to_string(stretch) + "x" + std::to_string(bending);
    const RunResult& r =
        ctx.run("pendulum_large_" + method + "_" + modes, s, "Stiff flexible pendulum, " + method);
    rows.push_back({method, modes, state(r), fmt(max_abs(column(r, "tip_lateral")), 4),
                    fmt(max_tip_distance(r, fe, L), 3), fmt(max_difference(r, fe, "theta"), 3),
                    fmt(energy_drift(r, 0), 2)});
  };
  // --quick: present and nonlinear with the scene's modes.
  std::vector<std::string> methods{"present", "nonlinear"};
  if (!ctx.quick()) methods = {"present", "present-sym", "classical", "consistent", "nonlinear"};
  for (const std::string& m : methods) add(m, scene.stretch, scene.bending);
  doc.table(rows);
  if (ctx.quick()) return;
  doc.paragraph("The nonlinear model as modes are added (stretch x bending), against the same FE:");
  rows.resize(2);
  for (const auto& [stretch, bending] :
       std::vector<std::pair<int, int>>{{1, 1}, {1, 2}, {1, 3}, {1, 4}, {2, 5}})
    add("nonlinear", stretch, bending);
  doc.table(rows);
}

// The tip deflection's largest amplitude over [t0, t0 + w] (m); NaN when the run has no samples there.
double amplitude(const RunResult& r, double t0, double w) {
  const TimeSeries x = column(r, "tip_lateral");
  double a = NAN;
  for (std::size_t i = 0; i < x.v.size(); ++i)
    if (x.t[i] >= t0 && x.t[i] <= t0 + w) a = std::isnan(a) ? std::abs(x.v[i]) : std::max(a, std::abs(x.v[i]));
  return a;
}

// Damping (issue 27, docs/damping.md): the slew's strip as a Kelvin-Voigt material, in the FE and
// the modal methods alike. After the torque the beam rings down: the rate of the tip amplitude's
// decay, ln(A(first second) / A(last second)) / (the seconds between), for each method.
void write_damped_slew(PaperContext& ctx) {
  Document& doc = ctx.document();
  const Scene damped = ctx.scene("hub_slew_damped.toml");
  doc.paragraph("Structural damping, scenes/hub_slew_damped.toml: the same slew with the strip a Kelvin-Voigt "
                "material, stress = E (eps + eta_EI eps') with eta_EI = " +
                fmt(1000 * damped.damping.eta_EI, 3) +
                " ms, in the modal methods the generalized forces of Rayleigh's dissipation function "
                "1/2 eta_EI int (EA s_dot'^2 + EI u2_dot''^2) dx, in the FE eta_EI K_mat(q) v with the material "
                "tangent alone (docs/damping.md). Here the energy column falls by what the damping takes out "
                "after the torque ends; the energy drift column of the table is that fall.");
  compare(ctx, damped, "hub_slew_damped", "Damped hub-beam slew");
  const double t0 = loads_end(damped), t1 = damped.output.t_end - 1.0;
  if (ctx.quick() || !(t1 > t0 + 1.0)) return;  // --quick runs end before the ring-down
  std::vector<std::vector<std::string>> rows{{"method", "tip amplitude, first second after the torque (m)",
                                              "tip amplitude, last second (m)", "decay rate (1/s)"}};
  for (const std::string m : {"fe", "present", "present-sym", "classical"}) {
    const RunResult& r = ctx.run("hub_slew_damped_" + m, with_method(damped, m), "Damped hub-beam slew, " + m);
    const double a0 = amplitude(r, t0, 1.0), a1 = amplitude(r, t1, 1.0);
    rows.push_back({m, fmt(a0, 3), fmt(a1, 3), fmt(std::log(a0 / a1) / (t1 - t0), 3)});
  }
  doc.paragraph("The ring-down after the torque: each method's tip amplitude in the first and the last second "
                "and the rate of its decay. Without damping (scenes/hub_slew.toml) the amplitude stays.");
  doc.table(rows);
}

// A tapered blade spun up (issue 27, scenes/tapered_blade_spinup.toml, docs/tapered.md): the
// modal methods, whose tapered kernels carry rho(x), EA(x), EI(x) inside their integrals, against
// the FE, which takes the tables at its quadrature points. A prescribed motion: no energy balance
// to show here (the drive works), so the table is the tip against the FE.
void write_tapered(PaperContext& ctx) {
  Document& doc = ctx.document();
  Scene scene = ctx.scene("tapered_blade_spinup.toml");
  if (ctx.quick()) scene.output.t_end = std::min(scene.output.t_end, 0.5);
  const Beam& b = scene.beam;
  doc.paragraph("A tapered blade spun up, scenes/tapered_blade_spinup.toml: L = " + fmt(b.L) + " m, rho from " +
                fmt(b.rho_at(0)) + " to " + fmt(b.rho_at(b.L)) + " kg/m, EI from " + fmt(b.EI_at(0)) + " to " +
                fmt(b.EI_at(b.L)) + " N m^2 (linear pieces between the tables' points), on a hub of radius " +
                fmt(scene.motion.hub_radius) + " m driven to " + fmt(scene.motion.history.amplitude) + " rad/s in " +
                fmt(scene.motion.history.t_rise) +
                " s (the spin-up of Kane et al. 1987). The modal kernels carry the profiles inside their "
                "integrals (the nonlinear field model at its quadrature nodes), with the uniform cantilever's "
                "modes as the basis (docs/tapered.md).");
  const RunResult& fe = ctx.run("tapered_fe", with_method(scene, "fe"), "Tapered blade spin-up, FE");
  std::vector<std::vector<std::string>> rows{
      {"method", "run", "peak tip deflection (m)", "max tip difference (m)", "max tip difference / FE peak"}};
  const double peak = max_abs(column(fe, "tip_lateral"));
  rows.push_back({"FE (" + std::to_string(scene.fe.elements) + " elements, " + fmt(1000 * scene.fe.time_step) + " ms)",
                  state(fe), fmt(peak, 4), "-", "-"});
  std::vector<TimeSeries> tip{column(fe, "tip_lateral")};
  std::vector<std::string> methods{"present"};
  if (!ctx.quick()) methods = {"present", "present-sym", "classical", "nonlinear"};
  for (const std::string& method : methods) {
    const RunResult& r = ctx.run("tapered_" + method, with_method(scene, method), "Tapered blade spin-up, " + method);
    const double d = max_difference(r, fe, "tip_lateral");
    rows.push_back({method, state(r), fmt(max_abs(column(r, "tip_lateral")), 4), fmt(d, 3), fmt(d / peak, 3)});
    tip.push_back(column(r, "tip_lateral"));
  }
  doc.table(rows);
  std::vector<std::string> names{"fe"};
  for (const std::string& m : methods) names.push_back(m == "present-sym" ? "present_sym" : m);
  ctx.write_csv("tapered_tip.csv", names, tip);
  Chart c;
  c.title = "Tapered blade spin-up: tip deflection";
  c.xlabel = "t (s)";
  c.ylabel = "u2(L) (m)";
  c.key = "bottom left";
  const std::vector<std::string> styles{kPresentStyle, "lines lw 1 lc rgb '#2ca02c'", kOtherStyle,
                                        "lines lw 1 dt 2 lc rgb '#9467bd'"};
  c.series = {{"Nonlinear F.E. (flexkane)", "tapered_tip.csv", "1:2", "lines lw 2 dt 3 lc rgb '#1f77b4'"}};
  for (std::size_t i = 0; i < methods.size(); ++i)
    c.series.push_back({methods[i], "tapered_tip.csv", "1:" + std::to_string(i + 3), styles[i % styles.size()]});
  ctx.chart(c, "tapered_tip");
  doc.figure("tapered_tip.png", "Tapered blade spin-up: tip deflection, FE and the modal methods");
}

void write_systems(PaperContext& ctx) {
  Document& doc = ctx.document();
  doc.heading(2, "Beyond the paper: a pinned root, gravity, a tip mass and a hub");
  doc.paragraph(
      "Issue 27 adds the systems users bring; this section compares the shipped scenes of the first of them "
      "against "
      "the FE reference (docs/systems.md). A pinned root holds O fixed in N and leaves the angle free; "
      "gravity and "
      "the tip body and the hub are terms of the kernels, derived by Kane's method; the FE carries gravity "
      "as "
      "consistent nodal loads, the tip and the hub as rigid bodies on its last and first nodes and the pin "
      "as two "
      "constraints. The energy "
      "column holds gravity's potential, so that it is conserved without loads or damping.");

  const Scene pendulum = ctx.scene("flexible_pendulum.toml");
  doc.paragraph(
      "The flexible pendulum of Berzeri & Shabana (2000), scenes/flexible_pendulum.toml: L = " +
      fmt(pendulum.beam.L) + " m, rho = " + fmt(pendulum.beam.rho) + " kg/m, EI = " + fmt(pendulum.beam.EI) +
      " N m^2, released from horizontal. Its beam is so soft that it bends through large angles as it falls: "
      "the benchmark of the absolute nodal coordinates, and outside the small-deformation kinematics of the "
      "truncated modal methods, which the table shows.");
  compare(ctx, pendulum, "pendulum", "Flexible pendulum");

  const Scene tip = ctx.scene("flexible_pendulum_tip.toml");
  doc.paragraph("The same pendulum with a tip mass of " + fmt(tip.tip.mass) +
                " kg, scenes/flexible_pendulum_tip.toml; with the field models too (consistent, nonlinear), "
                "whose tip body is derived without truncation (docs/systems.md) and whose kinematics hold "
                "until a cross section turns past 90 degrees from the root's.");
  compare(ctx, tip, "pendulum_tip", "Flexible pendulum with a tip mass", true);
  compare_field_models(ctx);

  // A stiffer link, where the modal kinematics hold: the one of tests/integration/test_systems.cpp.
  Scene stiff = tip;
  stiff.beam = {1.0, 1e7, 5.0, 1.0};
  stiff.beam.I_over_S = 5.0 / 1e7;
  stiff.tip.mass = 0.5;
  stiff.stretch = 1;
  stiff.bending = 3;
  stiff.output.t_end = std::min(stiff.output.t_end, 0.8);
  stiff.fe.time_step = 2e-4;
  doc.paragraph("A stiffer link for contrast: L = 1 m, rho = 1 kg/m, EI = 5 N m^2 (first clamped frequency " +
                fmt(1.8751 * 1.8751 * std::sqrt(5.0), 3) +
                " rad/s), a 0.5 kg tip mass, released from horizontal: "
                "the modal methods with 1 + 3 modes against the FE.");
  compare(ctx, stiff, "pendulum_stiff", "Stiff link with a tip mass", true);

  const Scene slew = ctx.scene("hub_slew.toml");
  doc.paragraph("The hub-beam slew, scenes/hub_slew.toml: a free-flying hub of " + fmt(slew.hub.inertia) +
                " kg m^2 (radius " + fmt(slew.hub.radius) + " m) with a " + fmt(slew.beam.L) +
                " m strip (EI = " + fmt(slew.beam.EI) + " N m^2) and a " + fmt(slew.tip.mass) +
                " kg tip mass, slewed by a bang-bang torque on the hub "
                "(after Junkins & Kim 1993). The energy drift is measured after the torque ends at " +
                fmt(loads_end(slew)) + " s.");
  compare(ctx, slew, "hub_slew", "Hub-beam slew", true);

  // A distributed load (its span and history from the scene): at rest under it the blade is a
  // cantilever in its root's frame, with the static tip deflection q (3 L^4 - 4 a^3 L + a^4) / (24 EI).
  const Scene wind = ctx.scene("wind_gust.toml");
  const Load& gust = wind.loads.at(0);
  const double L = wind.beam.L, a = gust.from, q = gust.history.amplitude;
  doc.paragraph("A distributed load, scenes/wind_gust.toml: a gust of " + fmt(q) + " N/m on [" + fmt(a) + ", " +
                fmt(gust.to) + "] m of a " + fmt(L) + " m blade (EI = " + fmt(wind.beam.EI) +
                " N m^2) on a stiff pivot (a pinned root with a " + fmt(wind.root.stiffness) +
                " N m/rad spring), fixed in N, rising and falling smoothly; the static tip deflection under "
                "it is " +
                fmt(q * (3 * std::pow(L, 4) - 4 * a * a * a * L + std::pow(a, 4)) / (24 * wind.beam.EI), 4) +
                " m. The energy drift is measured after the gust ends at " + fmt(loads_end(wind)) + " s.");
  compare(ctx, wind, "wind_gust", "Wind gust (distributed load)", true);
  write_damped_slew(ctx);
  write_tapered(ctx);
}

}  // namespace

FLEXKANE_PAPER_SECTION_EARLY(105, "Beyond the paper: a pinned root, gravity, a tip mass and a hub", write_systems, 2);

}  // namespace flexkane::paper
