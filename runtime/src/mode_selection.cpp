#include "flexkane/mode_selection.hpp"

#include <cmath>
#include <map>
#include <sstream>

namespace flexkane {

namespace {
std::string set_name(int stretch, int bending) { return std::to_string(stretch) + "x" + std::to_string(bending); }
std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? " and " : "") + names[i];
  return out;
}
}  // namespace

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
    std::vector<std::string> unchecked;  // neighbours beyond the caps
    double worst = -1;
    int next_s = s, next_b = b;
    for (auto [ns, nb] : {std::pair{s + 1, b}, std::pair{s, b + 1}}) {
      ModeComparison c{s, b, ns, nb, NAN, NAN, false, false};
      if (ns > max_stretch || nb > max_bending) {
        unchecked.push_back(set_name(ns, nb));
        choice.comparisons.push_back(c);
        continue;
      }
      const RunResult& other = run(ns, nb);
      c.other_ok = other.ok;
      c.checked = true;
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
    if (all_ok && all_close && unchecked.empty()) {
      choice.converged = true;
      why << "its larger neighbours agree with it within " << tol << " m (tip and left-end trajectory)";
      break;
    }
    if (all_ok && all_close) {
      // Only the checked neighbours agree: what lies beyond the caps was not compared.
      why << "the mode-count caps (" << max_stretch << " stretch, " << max_bending << " bending) leave "
          << join(unchecked) << " unchecked";
      if (unchecked.size() < 2)
        why << "; the neighbour that ran agrees within " << tol << " m";
      why << ": convergence within " << tol << " m is not checked";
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

ModeSelection select_modes(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                           bool choose_stepper) {
  ModeSelection sel;
  sel.tol = tol;
  // The stepper the search runs with is the one chosen for it: auto unless given.
  if (choose_stepper) scene.integrator.stepper = Stepper::automatic;
  sel.modes = choose_modes(scene, tol, options);
  scene.stretch = sel.modes.stretch;
  scene.bending = sel.modes.bending;
  sel.treatment_chosen = choose_treatment;
  if (choose_treatment) {
    sel.treatment = choose_stretch_treatment(scene, tol, options);
    scene.stretch_treatment = sel.treatment.treatment;
  } else {
    sel.treatment.treatment = scene.stretch_treatment;
    sel.treatment.why = "given by --stretch-treatment";
  }
  sel.stepper = scene.integrator.stepper == Stepper::automatic
                    ? default_stepper(scene.integrator.rtol, scene.stretch_treatment)
                    : StepperChoice{scene.integrator.stepper, "given by --stepper"};
  sel.rtol = scene.integrator.rtol;
  return sel;
}

nlohmann::json mode_selection_record(const ModeSelection& sel) {
  const ModeChoice& c = sel.modes;
  nlohmann::json j = {{"stretch", c.stretch}, {"bending", c.bending}, {"tol_m", sel.tol},
                      {"converged", c.converged}, {"why", c.why}};
  const TreatmentChoice& t = sel.treatment;
  j["stretch_treatment"] = {{"chosen", to_string(t.treatment)}, {"why", t.why}};
  if (sel.treatment_chosen && t.compared)
    j["stretch_treatment"].update({{"max_difference_m", t.difference},
                                   {"cpu_s_dynamic", t.cpu_dynamic},
                                   {"cpu_s_quasi_static", t.cpu_quasi_static}});
  j["stepper"] = {{"chosen", to_string(sel.stepper.stepper)}, {"rtol", sel.rtol}, {"why", sel.stepper.why}};
  j["comparisons"] = nlohmann::json::array();
  for (const ModeComparison& cmp : c.comparisons) {
    nlohmann::json r = {{"set", set_name(cmp.stretch, cmp.bending)},
                        {"against", set_name(cmp.other_stretch, cmp.other_bending)},
                        {"checked", cmp.checked}};
    if (cmp.checked)
      r.update({{"against_ok", cmp.other_ok},
                {"max_tip_difference_m", cmp.tip},
                {"max_trajectory_difference_m", cmp.trajectory}});
    else
      r["why_unchecked"] = "beyond the mode-count caps: not run";
    j["comparisons"].push_back(r);
  }
  j["trials"] = nlohmann::json::array();
  for (const ModeTrial& tr : c.trials)
    j["trials"].push_back({{"set", set_name(tr.stretch, tr.bending)},
                           {"ok", tr.ok},
                           {"failure", tr.failure},
                           {"t_reached", tr.t_reached},
                           {"wall_s", tr.wall_s}});
  return j;
}

}  // namespace flexkane
