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

// The selection's runs as the search's trials and comparisons (each against the reference).
void record_runs(const MethodSelection& ms, ModeChoice& m) {
  for (const MethodCandidate& c : ms.candidates) {
    const std::string failure = c.ok ? "" : c.note;
    m.trials.push_back({c.stretch, c.bending, c.ok, failure, c.t_reached, c.wall_s});
    if (c.ok)
      m.comparisons.push_back({c.stretch, c.bending, ms.reference_stretch, ms.reference_bending,
                               c.reference_tip, c.reference_trajectory, std::isfinite(c.reference_difference),
                               std::isfinite(c.reference_difference)});
  }
}

}  // namespace

void choose_condensed_treatment(Scene& scene, double tol, const SimulateOptions& options,
                                const MethodCandidate& chosen, ModeSelection& sel) {
  TreatmentChoice& t = sel.treatment;
  std::ostringstream why;
  const double budget = tol - chosen.error;
  if (scene.stretch == 0 || !sel.chosen_run) {
    t.why = scene.stretch == 0 ? "the set has no stretch modes" : "the set's run did not reach the end";
    return;
  }
  if (!(budget > 0)) {
    t.why = "not compared: the dynamic set's estimate leaves none of the tolerance to condensing";
    return;
  }
  Scene condensed = scene;
  condensed.stretch_treatment = StretchTreatment::quasi_static;
  SimulateOptions o = options;
  o.progress = {};
  o.keep_interrupted = true;
  RunResult q = simulate_modal(condensed, o);
  t.cpu_dynamic = sel.chosen_run->cpu_s;
  t.cpu_quasi_static = q.cpu_s;
  if (was_interrupted(q)) {
    t.interrupted = true;
    t.treatment = StretchTreatment::quasi_static;
    t.why = "not chosen: " + stop_note("the condensed run", q);
    sel.stopped_run = {{"method", to_string(condensed.method)},
                       {"set", set_name(condensed.stretch, condensed.bending)},
                       {"stretch", condensed.stretch},
                       {"bending", condensed.bending},
                       {"role", "condensed"},
                       {"stepper", to_string(sel.stepper.stepper)},
                       {"t_reached", q.t_reached},
                       {"ran_to_end", false}};
    sel.kept_run = sel.stopped_run;
    sel.kept_run["stopped"] = true;
    scene = condensed;
    sel.interrupted_run = std::move(q);
    return;
  }
  if (!q.ok) {
    t.quasi_static_failure = q.failure;
    why << "the condensed run fails (" << q.failure << " at " << q.t_reached << " s)";
  } else {
    t.compared = true;
    t.difference = largest_difference(*sel.chosen_run, q);
    const bool close = t.difference <= budget;
    why << "condensing the stretch modes changes the outputs by " << t.difference << " m ("
        << (close ? "within" : "more than") << " the " << budget << " m the dynamic set's estimate of "
        << chosen.error << " m leaves of " << tol << " m); CPU " << q.cpu_s << " s condensed against "
        << t.cpu_dynamic << " s dynamic";
    if (close && q.cpu_s < t.cpu_dynamic) {
      t.treatment = StretchTreatment::quasi_static;
      scene.stretch_treatment = StretchTreatment::quasi_static;
      sel.chosen_run = std::move(q);
    }
  }
  t.why = why.str();
}

ModeSelection select_modes(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                           bool choose_stepper) {
  const double cpu0 = thread_cpu_seconds();
  ModeSelection sel;
  sel.tol = tol;
  const Method method = scene.method;
  sel.estimate = select_method_among(scene, tol, options, choose_treatment, choose_stepper, {method});
  MethodSelection& ms = *sel.estimate;
  record_runs(ms, sel.modes);
  sel.modes.stretch = scene.stretch;
  sel.modes.bending = scene.bending;
  sel.treatment.treatment = scene.stretch_treatment;
  sel.stepper = ms.stepper;
  if (ms.interrupted_run) {
    sel.modes.interrupted = true;
    sel.modes.why = ms.why;
    // The kept run's trial as it ran (a trial that had run to its end before the reference was
    // stopped is ok; the summary's status is the command's: interrupted).
    const bool ran = ms.kept_run.value("ran_to_end", false) && !ms.kept_run.value("stopped", true);
    sel.modes.trials.push_back({scene.stretch, scene.bending, ran, ran ? "" : ms.interrupted_run->failure,
                                ms.interrupted_run->t_reached, ms.interrupted_run->wall_s});
    sel.interrupted_run = std::move(ms.interrupted_run);
    ms.interrupted_run.reset();
    sel.treatment.why = "not chosen: the mode search was interrupted";
    sel.cpu_s = thread_cpu_seconds() - cpu0;
    return sel;
  }
  sel.modes.converged = ms.within;
  sel.modes.why = ms.why;
  if (!ms.within && ms.chosen >= 0 && !(ms.reference_checked && !(ms.reference_error < tol))) {
    // Before "; the choice took ...": the method's floor, not the reference's, is what stops it.
    const std::size_t at = std::min(sel.modes.why.find("; the choice took"), sel.modes.why.size());
    sel.modes.why.insert(at, "; " + to_string(method) +
                                 "'s own floor is above the tolerance here: its sets' estimated errors stop "
                                 "falling above it");
  }
  sel.chosen_run = std::move(ms.chosen_run);
  ms.chosen_run.reset();
  sel.treatment_chosen = choose_treatment && ms.chosen >= 0;
  if (ms.chosen < 0) {
    sel.treatment.why = "no set ran to the end";
  } else if (!choose_treatment) {
    sel.treatment.why = "given by --stretch-treatment";
  } else {
    const MethodCandidate& c = ms.candidates[static_cast<std::size_t>(ms.chosen)];
    if (c.step > 0)
      sel.treatment.why = "dynamic: generalized-alpha at a fixed step steps over the stretch modes";
    else
      choose_condensed_treatment(scene, tol, options, c, sel);
    if (!sel.interrupted_run && scene.stretch_treatment == StretchTreatment::quasi_static &&
        scene.integrator.stepper == Stepper::automatic)
      sel.stepper = default_stepper(scene.integrator.rtol, scene.stretch_treatment);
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
  if (sel.interrupted_run) {
    j["interrupted"] = true;                      // the history kept is kept_run's
    const bool own = !sel.stopped_run.is_null();  // the condensed comparison's, else the search's
    j["stopped_run"] = own ? sel.stopped_run : sel.estimate ? sel.estimate->stopped_run : nlohmann::json();
    j["kept_run"] = own ? sel.kept_run : sel.estimate ? sel.estimate->kept_run : nlohmann::json();
  }
  j["stretch_treatment"] = {{"chosen", to_string(t.treatment)}, {"why", t.why}};
  if (sel.treatment_chosen && t.compared)
    j["stretch_treatment"].update({{"max_difference_m", t.difference},
                                   {"cpu_s_dynamic", t.cpu_dynamic},
                                   {"cpu_s_quasi_static", t.cpu_quasi_static}});
  j["stepper"] = {{"chosen", to_string(sel.stepper.stepper)}, {"rtol", sel.rtol}, {"why", sel.stepper.why}};
  if (sel.stepper.stepper == Stepper::generalized_alpha && sel.fixed_step.chosen)
    j["stepper"]["step_s"] = sel.fixed_step.step;
  if (sel.fixed_step_tried) j["fixed_step"] = fixed_step_record(sel.fixed_step);
  const MethodSelection* ms = sel.estimate ? &*sel.estimate : nullptr;
  if (ms) {
    // The estimate (docs/stepper_choice.md "--modes auto against the estimated-error reference").
    const nlohmann::json m = method_selection_record(*ms);
    j["within_tol"] = ms->within;
    j["reference"] = m["reference"];
    j["candidates"] = m["candidates"];
    if (m.contains("chosen")) j["chosen"] = m["chosen"];
    if (m.contains("chosen") && sel.treatment_chosen && t.compared &&
        t.treatment == StretchTreatment::quasi_static) {
      // The condensed run replaced the chosen candidate's: the command's run is that one, its
      // estimate the candidate's plus the two runs' difference (within tol by the rule).
      nlohmann::json& ch = j["chosen"];
      ch["condensed_from"] = {{"stretch_treatment", ch["stretch_treatment"]},
                              {"cpu_s", ch["cpu_s"]},
                              {"error_estimate_m", ch["error_estimate_m"]}};
      ch["stretch_treatment"] = to_string(StretchTreatment::quasi_static);
      ch["cpu_s"] = t.cpu_quasi_static;
      ch["error_estimate_m"] = ch["condensed_from"]["error_estimate_m"].get<double>() + t.difference;
      ch["within_tol"] = ch["error_estimate_m"].get<double>() <= sel.tol;
    }
    if (ms->chosen >= 0 && ms->step > 0) {
      const MethodCandidate& c = ms->candidates[static_cast<std::size_t>(ms->chosen)];
      j["fixed_step"] = c.fixed_step;
      j["fixed_step"].update({{"chosen", true},
                              {"error_estimate_m", c.error},
                              {"reference_difference_m", c.reference_difference},
                              {"cpu_s", c.cpu_s},
                              {"why", sel.stepper.why}});
      j["stepper"]["step_s"] = c.step;
    }
  }
  j["cpu_s"] = sel.cpu_s;  // every run the selection made, on this thread; the chosen run's is the summary's
  j["comparisons"] = nlohmann::json::array();
  for (const ModeComparison& cmp : c.comparisons) {
    nlohmann::json r = {{"set", set_name(cmp.stretch, cmp.bending)},
                        {"against", set_name(cmp.other_stretch, cmp.other_bending)},
                        {"checked", cmp.checked}};
    if (ms) r["against_reference"] = true;  // the reference's set, nonlinear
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
