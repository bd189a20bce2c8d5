#include "flexkane/mode_selection.hpp"

#include <cmath>
#include <map>
#include <sstream>

namespace flexkane {
ModeChoice choose_modes(const Scene& scene, double tol, const SimulateOptions& options, int max_stretch, int max_bending) {
  std::map<std::pair<int, int>, RunResult> runs;
  ModeChoice choice;
  auto run = [&](int s, int b) -> const RunResult& {
    auto key = std::make_pair(s, b);
    if (auto it = runs.find(key); it != runs.end()) return it->second;
    Scene sc = scene;
    sc.stretch = s;
    sc.bending = b;
    SimulateOptions o = options;
    o.mass_health = false;
    RunResult r = simulate_modal(sc, o);
    choice.trials.push_back({s, b, r.ok, r.failure, r.t_reached, r.wall_s});
    return runs.emplace(key, std::move(r)).first->second;
  };
  int s = 0, b = 1;
  std::ostringstream why;
  while (true) {
    const RunResult& here = run(s, b);
    if (!here.ok) {
      why << "the " << s << "x" << b << " set itself fails (" << here.failure << " at " << here.t_reached << " s)";
      break;
    }
    bool all_ok = true, all_close = true;
    double worst = -1;
    int next_s = s, next_b = b;
    for (auto [ns, nb] : {std::pair{s + 1, b}, std::pair{s, b + 1}}) {
      if (ns > max_stretch || nb > max_bending) continue;
      const RunResult& other = run(ns, nb);
      ModeComparison c{s, b, ns, nb, NAN, NAN, other.ok};
      if (other.ok) {
        const RunDifference diff = compare_runs(here, other);
        c.tip = diff.tip_max;
        c.trajectory = diff.trajectory_max;
        const double d = std::max(c.tip, c.trajectory);
        if (d > tol) all_close = false;
        if (d > worst) {
          worst = d;
          next_s = ns;
          next_b = nb;
        }
      } else {
        all_ok = false;
      }
      choice.comparisons.push_back(c);
    }
    if (all_ok && all_close) {
      choice.converged = true;
      why << "its larger neighbours agree with it within " << tol << " m (tip and left-end trajectory)";
      break;
    }
    if (!all_ok && all_close) {
      why << "the neighbours that ran agree within " << tol << " m, but a larger set fails to integrate, so "
          << "convergence beyond it cannot be confirmed";
      break;
    }
    if (next_s == s && next_b == b) {
      why << "the mode-count caps (" << max_stretch << " stretch, " << max_bending << " bending) stop the search "
          << "before the outputs settled within " << tol << " m";
      break;
    }
    s = next_s;
    b = next_b;
  }
  choice.stretch = s;
  choice.bending = b;
  choice.why = why.str();
  return choice;
}

TreatmentChoice choose_stretch_treatment(const Scene& scene, double tol, const SimulateOptions& options) {
  TreatmentChoice c;
  std::ostringstream why;
  if (scene.stretch == 0) {
    c.why = "the set has no stretch modes";
    return c;
  }
  SimulateOptions o = options;
  o.mass_health = false;
  o.progress = {};
  Scene dynamic = scene, condensed = scene;
  dynamic.stretch_treatment = StretchTreatment::dynamic;
  condensed.stretch_treatment = StretchTreatment::quasi_static;
  const RunResult d = simulate_modal(dynamic, o);
  const RunResult q = simulate_modal(condensed, o);
  c.cpu_dynamic = d.cpu_s;
  c.cpu_quasi_static = q.cpu_s;
  if (!q.ok) {
    c.quasi_static_failure = q.failure;
    why << "the condensed run fails (" << q.failure << " at " << q.t_reached << " s)";
  } else if (!d.ok) {
    c.treatment = StretchTreatment::quasi_static;
    why << "the dynamic run fails (" << d.failure << " at " << d.t_reached << " s) and the condensed one does not";
  } else {
    c.compared = true;
    const RunDifference diff = compare_runs(d, q);
    c.difference = std::max(diff.tip_max, diff.trajectory_max);
    why << "condensing the stretch modes changes the outputs by " << c.difference << " m ("
        << (c.difference <= tol ? "within" : "more than") << " " << tol << " m); CPU " << q.cpu_s
        << " s condensed against " << d.cpu_s << " s dynamic";
    if (c.difference <= tol && q.cpu_s < d.cpu_s) c.treatment = StretchTreatment::quasi_static;
  }
  c.why = why.str();
  return c;
}

}  // namespace flexkane
