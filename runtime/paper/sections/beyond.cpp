// Beyond the paper: the field models (docs/field_models.md) -- consistent (issue 11: Eq. 10's
// kinematics with exact inertia and the strain energy to degree 4) and, where this build has it,
// nonlinear (issue 17) -- against a converged FE, beside the paper's method and present-sym, on
// every paper scene: tip deflection, left-end trajectory, the rotation angle, CPU time; their mode
// convergence; and Fig. 10's angle difference.
#include <cmath>
#include <numbers>

#include "flexkane/kernels.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

// The FE reference for these comparisons: the work-precision sweep's converged one (80
// elements, 0.25 ms); its default (40 elements, 1 ms) is itself farther off the converged path
// in Problem 1 case 2 than these models' errors. --quick: the default.
Scene converged_fe(const PaperContext& ctx, Scene s) {
  s.method = Method::fe;
  if (!ctx.quick()) {
    s.fe.elements = 80;
    s.fe.time_step = 2.5e-4;
  }
  return s;
}

struct SceneCase {
  const char* key;
  const char* name;
  Scene scene;
};

// The methods compared: the paper's, present-sym, and the field models this build can run.
std::vector<std::string> methods() {
  std::vector<std::string> m{"present", "present-sym", "consistent"};
  if (find_shipped_kernel("nonlinear_2x3")) m.push_back("nonlinear");
  return m;
}

std::string status(const RunResult& r) { return r.ok ? "ok" : "failed at " + fmt(r.t_reached, 3) + " s (" + r.failure + ")"; }

double theta_gap_at_end(const RunResult& a, const RunResult& b) {
  const TimeSeries ta = column(a, "theta"), tb = column(b, "theta");
  const std::size_t n = std::min(ta.v.size(), tb.v.size());
  return n ? ta.v[n - 1] - tb.v[n - 1] : NAN;
}

void write_beyond(PaperContext& ctx) {
  Document& doc = ctx.document();
  const Scene reference = converged_fe(ctx, problem2_scene(ctx));  // the prose names its resolution
  const std::string against = "Against the FE at " + std::to_string(reference.fe.elements) + " elements and " +
                              fmt(reference.fe.time_step * 1e3, 3) + " ms" +
                              (ctx.quick() ? " (--quick: the default FE)" : "") + ", 2 + 3 modes each:";
  doc.heading(2, "Beyond the paper: consistent and converging modal models");
  doc.paragraph(
      "The paper's method truncates every equation to first order in the elastic coordinates. `consistent` keeps the "
      "same field (Eq. 10) but the exact inertia of it (M(q) = int rho v_r . v_s, symmetric positive definite) and the "
      "exact planar strain energy of it expanded to degree 4, so it conserves energy and both momenta once the loads "
      "stop. `nonlinear` replaces Eq. 10 by the exact foreshortening u1 = s - int (1 - sqrt(1 - u2'^2)) and uses the "
      "FE's exact measures. Both evaluate their integrals by Gauss quadrature inside the kernel (docs/field_models.md). "
      + against);
  const std::vector<SceneCase> cases = {{"p1_case1", "Problem 1 case 1", problem1_scene(ctx, 1)},
                                        {"p1_case2", "Problem 1 case 2", problem1_scene(ctx, 2)},
                                        {"p1_case3", "Problem 1 case 3", problem1_scene(ctx, 3)},
                                        {"p2", "Problem 2", problem2_scene(ctx)}};
  std::vector<std::vector<std::string>> rows{{"scene", "method", "max tip difference (m)", "RMS tip difference (m)",
                                              "max left-end distance (m)", "theta at the end - FE (rad)", "CPU s",
                                              "run"}};
  for (const SceneCase& c : cases) {
    const RunResult& fe = ctx.run(std::string(c.key) + "_fe_converged", converged_fe(ctx, c.scene),
                                  std::string(c.name) + ", converged FE");
    for (const std::string& m : methods()) {
      const RunResult& r = ctx.run(std::string(c.key) + "_" + m, with_method(c.scene, m), std::string(c.name) + ", " + m);
      const RunDifference d = compare_runs(r, fe);
      rows.push_back({c.name, m, fmt(d.tip_max, 3), fmt(d.tip_rms, 3), fmt(d.trajectory_max, 3),
                      fmt(theta_gap_at_end(r, fe), 3), fmt(r.cpu_s, 3), status(r)});
    }
    rows.push_back({c.name, "FE (reference)", "", "", "", "", fmt(fe.cpu_s, 3), status(fe)});
  }
  doc.table(rows);

  // Mode convergence against the same FE.
  std::vector<std::vector<std::string>> conv{{"scene", "method", "modes", "max tip difference (m)",
                                              "max left-end distance (m)", "CPU s", "run"}};
  const std::vector<std::pair<int, int>> sets = ctx.quick() ? std::vector<std::pair<int, int>>{{1, 2}, {2, 3}}
                                                            : std::vector<std::pair<int, int>>{{1, 2}, {2, 3}, {3, 5}};
  for (const SceneCase& c : {cases[1], cases[3]}) {
    const RunResult& fe = ctx.run(std::string(c.key) + "_fe_converged", converged_fe(ctx, c.scene), "");
    for (const std::string& m : methods()) {
      if (m == "present-sym") continue;
      for (auto [ns, nb] : sets) {
        Scene s = with_method(c.scene, m);
        s.stretch = ns;
        s.bending = nb;
        const std::string modes = std::to_string(ns) + "x" + std::to_string(nb);
        const RunResult& r = (ns == 2 && nb == 3) ? ctx.run(std::string(c.key) + "_" + m, s, "")
                                                   : ctx.run(std::string(c.key) + "_" + m + "_" + modes, s,
                                                             std::string(c.name) + ", " + m + " " + modes);
        const RunDifference d = compare_runs(r, fe);
        conv.push_back({c.name, m, modes, fmt(d.tip_max, 3), fmt(d.trajectory_max, 3), fmt(r.cpu_s, 3), status(r)});
      }
    }
  }
  doc.heading(3, "Mode convergence toward the FE");
  doc.table(conv);

  // Fig. 10 (Problem 2 with EI ten times larger): theta(EI = 5000) - theta(EI = 500) at the end.
  Scene stiff = problem2_scene(ctx);
  stiff.beam.EI *= 10;
  std::vector<std::vector<std::string>> fig10{{"method", "theta(EI x 10) - theta(EI) at the end (deg)"}};
  const RunResult& fe_soft = ctx.run("p2_fe_converged", converged_fe(ctx, problem2_scene(ctx)), "");
  const RunResult& fe_stiff = ctx.run("p2_EI5000_fe_converged", converged_fe(ctx, stiff), "Problem 2 with EI x 10, converged FE");
  for (const std::string& m : methods()) {
    const RunResult& soft = ctx.run("p2_" + m, with_method(problem2_scene(ctx), m), "");
    const RunResult& hard = ctx.run("p2_EI5000_" + m, with_method(stiff, m), "Problem 2 with EI x 10, " + m);
    fig10.push_back({m, fmt(-theta_gap_at_end(soft, hard) * 180 / std::numbers::pi, 4)});
  }
  fig10.push_back({"FE (converged)", fmt(-theta_gap_at_end(fe_soft, fe_stiff) * 180 / std::numbers::pi, 4)});
  doc.heading(3, "Fig. 10 with the field models");
  doc.table(fig10);
}

}  // namespace

FLEXKANE_PAPER_SECTION_EARLY(65, "beyond the paper", write_beyond, 3);

}  // namespace flexkane::paper
