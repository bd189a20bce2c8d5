#include "flexkane/mode_selection.hpp"

#include <algorithm>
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

namespace {
using RunMap = std::map<std::pair<int, int>, RunResult>;

// The searches run their trials keeping what a stop request (SIGINT, SIGTERM) leaves: a trial it
// ended stops the search there, and that trial's history so far is what the command writes.
std::string stop_note(const std::string& what, const RunResult& r) { return what + " was " + r.reason; }  // "... at t = T s"

// Whether the search ends at the current set, given what its larger neighbours said (all_ok:
// every checked one integrates; all_close: every one that ran agrees within tol; unchecked: those
// beyond the caps; no_larger: no larger set ran and differed, so there is none to move to).
// Says why in `why`; sets choice.converged where the set is confirmed.
bool search_ends(bool all_ok, bool all_close, const std::vector<std::string>& unchecked, bool no_larger,
                 double tol, int max_stretch, int max_bending, std::ostringstream& why, ModeChoice& choice) {
  if (all_ok && all_close && unchecked.empty()) {
    choice.converged = true;
    why << "its larger neighbours agree with it within " << tol << " m (tip and left-end trajectory)";
    return true;
  }
  if (all_ok && all_close) {
    // Only the checked neighbours agree: what lies beyond the caps was not compared.
    why << "the mode-count caps (" << max_stretch << " stretch, " << max_bending << " bending) leave "
        << join(unchecked) << " unchecked";
    if (unchecked.size() < 2) why << "; the neighbour that ran agrees within " << tol << " m";
    why << ": convergence within " << tol << " m is not checked";
    return true;
  }
  if (!all_ok && all_close) {
    why << "the neighbours that ran agree within " << tol << " m, but a larger set fails to integrate, so "
        << "convergence beyond it cannot be confirmed";
    return true;
  }
  if (no_larger) {
    why << "the mode-count caps (" << max_stretch << " stretch, " << max_bending
        << " bending) stop the search "
        << "before the outputs settled within " << tol << " m";
    return true;
  }
  return false;
}

// choose_modes, keeping every run it made in runs (by set).
ModeChoice search_modes(const Scene& scene, double tol, const SimulateOptions& options, int max_stretch,
                        int max_bending, RunMap& runs) {
  ModeChoice choice;
  auto run = [&](int s, int b) -> const RunResult& {
    auto key = std::make_pair(s, b);
    if (auto it = runs.find(key); it != runs.end()) return it->second;
    Scene sc = scene;
    sc.stretch = s;
    sc.bending = b;
    SimulateOptions o = options;
    o.mass_health = false;
    o.keep_interrupted = true;
    RunResult r = simulate_modal(sc, o);
    choice.trials.push_back({s, b, r.ok, r.failure, r.t_reached, r.wall_s});
    return runs.emplace(key, std::move(r)).first->second;
  };
  // A static-correction family needs a bending mode for each of its shapes (modes.hpp).
  int s = 0, b = scene.mode_family == ModeFamilyKind::static_correction
                     ? std::max(1, static_cast<int>(static_shapes(scene).size()))
                     : 1;
  std::ostringstream why;
  const auto interrupted = [&](int ts, int tb, const RunResult& r) {
    choice.interrupted = true;
    why << "the search stopped: " << stop_note("the run of " + set_name(ts, tb), r)
        << "; no set is confirmed, and that run's history so far is the one kept";
    s = ts;
    b = tb;
  };
  while (!choice.interrupted) {
    const RunResult& here = run(s, b);
    if (was_interrupted(here)) {
      interrupted(s, b, here);
      break;
    }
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
      if (was_interrupted(other)) {
        interrupted(ns, nb, other);
        break;
      }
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
    if (choice.interrupted) break;
    if (search_ends(all_ok, all_close, unchecked, next_s == s && next_b == b, tol, max_stretch, max_bending,
                    why, choice))
      break;
    s = next_s;
    b = next_b;
  }
  choice.stretch = s;
  choice.bending = b;
  choice.why = why.str();
  return choice;
}
}  // namespace

ModeChoice choose_modes(const Scene& scene, double tol, const SimulateOptions& options, int max_stretch, int max_bending) {
  RunMap runs;
  return search_modes(scene, tol, options, max_stretch, max_bending, runs);
}

namespace {
// choose_stretch_treatment, keeping the run a stop request ended in *stop.
TreatmentChoice compare_treatments(const Scene& scene, double tol, const SimulateOptions& options,
                                   std::optional<RunResult>* stop) {
  TreatmentChoice c;
  std::ostringstream why;
  if (scene.stretch == 0) {
    c.why = "the set has no stretch modes";
    return c;
  }
  SimulateOptions o = options;
  o.mass_health = false;
  o.progress = {};
  o.keep_interrupted = true;
  Scene dynamic = scene, condensed = scene;
  dynamic.stretch_treatment = StretchTreatment::dynamic;
  condensed.stretch_treatment = StretchTreatment::quasi_static;
  RunResult d = simulate_modal(dynamic, o);
  RunResult q = was_interrupted(d) ? RunResult{} : simulate_modal(condensed, o);
  c.cpu_dynamic = d.cpu_s;
  c.cpu_quasi_static = q.cpu_s;
  if (was_interrupted(d) || was_interrupted(q)) {
    c.interrupted = true;
    const bool dynamic_stopped = was_interrupted(d);
    c.treatment = dynamic_stopped ? StretchTreatment::dynamic : StretchTreatment::quasi_static;
    c.why = "not chosen: " +
            stop_note(dynamic_stopped ? "the dynamic run" : "the condensed run", dynamic_stopped ? d : q);
    if (stop) *stop = std::move(dynamic_stopped ? d : q);
    return c;
  }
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
}  // namespace

TreatmentChoice choose_stretch_treatment(const Scene& scene, double tol, const SimulateOptions& options) {
  return compare_treatments(scene, tol, options, nullptr);
}

namespace {

// --modes auto's generalized-alpha candidate on the chosen set (dynamic), against the richer
// neighbour that differs most from it (the set's error estimate, as the search made it), to beat
// the CPU of the chosen treatment's run. Sets the scene's stepper and step when it wins.
void try_fixed_step(Scene& scene, double tol, const SimulateOptions& options, const RunMap& runs, ModeSelection& sel) {
  const ModeChoice& m = sel.modes;
  const RunResult* reference = nullptr;
  double model_error = -1;
  for (const ModeComparison& c : m.comparisons) {
    if (c.stretch != m.stretch || c.bending != m.bending || !c.checked || !c.other_ok) continue;
    if (std::max(c.tip, c.trajectory) > model_error) {
      model_error = std::max(c.tip, c.trajectory);
      reference = &runs.at({c.other_stretch, c.other_bending});
    }
  }
  if (reference == nullptr) return;  // no richer set ran: the set's own error is not estimated
  const RunResult& chosen_run = runs.at({m.stretch, m.bending});
  const bool condensed = scene.stretch_treatment == StretchTreatment::quasi_static;
  const double cpu_to_beat = condensed ? sel.treatment.cpu_quasi_static
                             : sel.treatment.compared ? sel.treatment.cpu_dynamic
                                                      : chosen_run.cpu_s;
  Scene dynamic = scene;
  dynamic.stretch_treatment = StretchTreatment::dynamic;
  sel.fixed_step_tried = true;
  sel.fixed_step = choose_fixed_step(dynamic, tol, model_error, *reference, cpu_to_beat, options);
  if (sel.fixed_step.interrupted_run) {
    sel.interrupted_run = std::move(sel.fixed_step.interrupted_run);
    sel.fixed_step.interrupted_run.reset();
    return;
  }
  if (!sel.fixed_step.chosen || !(sel.fixed_step.cpu_s < cpu_to_beat)) return;
  const Stepper beaten = default_stepper(scene.integrator.rtol, scene.stretch_treatment).stepper;
  if (condensed) {
    sel.treatment.treatment = StretchTreatment::dynamic;
    sel.treatment.why += "; then dynamic: generalized-alpha at a fixed step, which steps over the stretch modes, is "
                         "cheaper within the tolerance (stepper)";
  }
  scene.stretch_treatment = StretchTreatment::dynamic;
  scene.integrator.stepper = Stepper::generalized_alpha;
  scene.integrator.step = sel.fixed_step.step;
  scene.integrator.rtol = sel.fixed_step.rtol;
  scene.integrator.atol = sel.fixed_step.atol;
  std::ostringstream why;
  why << "generalized-alpha at a fixed step of " << sel.fixed_step.step << " s, estimated error "
      << sel.fixed_step.error << " m, CPU " << sel.fixed_step.cpu_s << " s against " << cpu_to_beat << " s for the "
      << to_string(condensed ? StretchTreatment::quasi_static : StretchTreatment::dynamic) << " run with "
      << to_string(beaten);
  sel.stepper = {Stepper::generalized_alpha, why.str()};
}

}  // namespace

ModeSelection select_modes(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                           bool choose_stepper) {
  const double cpu0 = thread_cpu_seconds();
  ModeSelection sel;
  sel.tol = tol;
  // The stepper the search runs with is the one chosen for it: auto unless given.
  if (choose_stepper) scene.integrator.stepper = Stepper::automatic;
  RunMap runs;
  sel.modes = search_modes(scene, tol, options, 6, 10, runs);
  scene.stretch = sel.modes.stretch;
  scene.bending = sel.modes.bending;
  sel.treatment_chosen = choose_treatment && !sel.modes.interrupted;
  if (sel.modes.interrupted) {
    sel.interrupted_run = std::move(runs.at({scene.stretch, scene.bending}));
    sel.treatment.treatment = scene.stretch_treatment;
    sel.treatment.why = "not chosen: the mode search was interrupted";
  } else if (choose_treatment) {
    sel.treatment = compare_treatments(scene, tol, options, &sel.interrupted_run);
    scene.stretch_treatment = sel.treatment.treatment;
  } else {
    sel.treatment.treatment = scene.stretch_treatment;
    sel.treatment.why = "given by --stretch-treatment";
  }
  sel.stepper = scene.integrator.stepper == Stepper::automatic
                    ? default_stepper(scene.integrator.rtol, scene.stretch_treatment)
                    : StepperChoice{scene.integrator.stepper, "given by --stepper"};
  const bool dynamic_allowed = choose_treatment || scene.stretch_treatment == StretchTreatment::dynamic;
  if (choose_stepper && dynamic_allowed && !sel.interrupted_run) {
    SimulateOptions o = options;
    o.keep_interrupted = true;
    try_fixed_step(scene, tol, o, runs, sel);
  }
  sel.rtol = scene.integrator.rtol;
  sel.cpu_s = thread_cpu_seconds() - cpu0;
  return sel;
}

nlohmann::json mode_selection_record(const ModeSelection& sel) {
  const ModeChoice& c = sel.modes;
  nlohmann::json j = {{"stretch", c.stretch}, {"bending", c.bending}, {"tol_m", sel.tol},
                      {"converged", c.converged}, {"why", c.why}};
  const TreatmentChoice& t = sel.treatment;
  if (sel.interrupted_run) j["interrupted"] = true;  // the history kept is the stopped run's
  j["stretch_treatment"] = {{"chosen", to_string(t.treatment)}, {"why", t.why}};
  if (sel.treatment_chosen && t.compared)
    j["stretch_treatment"].update({{"max_difference_m", t.difference},
                                   {"cpu_s_dynamic", t.cpu_dynamic},
                                   {"cpu_s_quasi_static", t.cpu_quasi_static}});
  j["stepper"] = {{"chosen", to_string(sel.stepper.stepper)}, {"rtol", sel.rtol}, {"why", sel.stepper.why}};
  if (sel.stepper.stepper == Stepper::generalized_alpha && sel.fixed_step.chosen)
    j["stepper"]["step_s"] = sel.fixed_step.step;
  if (sel.fixed_step_tried) j["fixed_step"] = fixed_step_record(sel.fixed_step);
  j["cpu_s"] = sel.cpu_s;  // every run the selection made, on this thread; the chosen run's is the summary's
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
