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
bool stopped(const RunResult& r) { return r.failure == to_string(FailureKind::interrupted); }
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
    if (stopped(here)) {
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
      if (stopped(other)) {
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
  RunResult q = stopped(d) ? RunResult{} : simulate_modal(condensed, o);
  c.cpu_dynamic = d.cpu_s;
  c.cpu_quasi_static = q.cpu_s;
  if (stopped(d) || stopped(q)) {
    c.interrupted = true;
    c.treatment = stopped(d) ? StretchTreatment::dynamic : StretchTreatment::quasi_static;
    c.why = "not chosen: " + stop_note(stopped(d) ? "the dynamic run" : "the condensed run", stopped(d) ? d : q);
    if (stop) *stop = std::move(stopped(d) ? d : q);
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

double difference(const RunResult& a, const RunResult& b) {
  const RunDifference d = compare_runs(a, b);
  return std::max(d.tip_max, d.trajectory_max);
}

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


// ---------------------------------------------------------------- --method auto

namespace {

// The reference of select_method: of the nonlinear set's richer neighbours that ran, the one
// that differs most from it (the larger error estimate); else the set itself, unchecked.
const RunResult& pick_reference(const ModeChoice& nl, const RunMap& runs, MethodSelection& sel) {
  double worst = -1;
  std::pair<int, int> key{nl.stretch, nl.bending};
  for (const ModeComparison& c : nl.comparisons) {
    if (c.stretch != nl.stretch || c.bending != nl.bending || !c.checked || !c.other_ok) continue;
    const double d = std::max(c.tip, c.trajectory);
    if (d > worst) {
      worst = d;
      key = {c.other_stretch, c.other_bending};
    }
  }
  sel.reference_stretch = key.first;
  sel.reference_bending = key.second;
  sel.reference_checked = worst >= 0;
  std::ostringstream why;
  why << "nonlinear " << set_name(nl.stretch, nl.bending) << " is the nonlinear mode search's choice at " << sel.tol
      << " m (" << nl.why << "); ";
  if (sel.reference_checked)
    why << "its richer neighbour " << set_name(key.first, key.second) << " differs most from it and is the reference";
  else
    why << "no richer nonlinear set ran, so the reference is that set itself and every error below is a difference "
           "from it, not an estimate";
  sel.reference_why = why.str();
  return runs.at(key);
}

MethodCandidate candidate_of(Method method, const Scene& s, const RunResult& r, bool converged,
                             const RunResult& reference) {
  MethodCandidate c;
  c.method = method;
  c.stretch = s.stretch;
  c.bending = s.bending;
  c.treatment = s.stretch_treatment;
  c.stepper = s.integrator.stepper == Stepper::automatic
                  ? default_stepper(s.integrator.rtol, s.stretch_treatment).stepper
                  : s.integrator.stepper;
  c.ok = r.ok;
  c.modes_converged = converged;
  c.cpu_s = r.cpu_s;
  if (!r.ok) {
    std::ostringstream o;
    o << r.failure << " at " << r.t_reached << " s";
    c.note = o.str();
  } else if (!reference.ok) {
    c.note = "the reference failed";
  } else {
    const RunDifference d = compare_runs(r, reference);
    c.error = std::max(d.tip_max, d.trajectory_max);
  }
  return c;
}

// The index of the cheapest candidate within tol, else of the smallest error (-1: none ran).
int cheapest_within(const std::vector<MethodCandidate>& cs, double tol, bool& within) {
  int best = -1, closest = -1;
  for (int i = 0; i < static_cast<int>(cs.size()); ++i) {
    const MethodCandidate& c = cs[static_cast<std::size_t>(i)];
    if (!c.ok || !std::isfinite(c.error)) continue;
    if (c.error <= tol && (best < 0 || c.cpu_s < cs[static_cast<std::size_t>(best)].cpu_s)) best = i;
    if (closest < 0 || c.error < cs[static_cast<std::size_t>(closest)].error) closest = i;
  }
  within = best >= 0;
  return within ? best : closest;
}

}  // namespace

namespace {

// What one method's candidates share: the settings of the selection and its reference.
struct CandidateRuns {
  double tol;
  const SimulateOptions& options;
  bool choose_treatment, choose_stepper;
  StretchTreatment given;
  const RunResult& reference;
};

double cheapest_cpu_within(const std::vector<MethodCandidate>& cs, double tol) {
  double best = INFINITY;
  for (const MethodCandidate& c : cs)
    if (c.ok && c.error <= tol) best = std::min(best, c.cpu_s);
  return best;
}

// generalized-alpha at a fixed step chosen from tol (choose_fixed_step) on the dynamic set s,
// whose own error is its dynamic run's difference from the reference.
MethodCandidate fixed_step_candidate(const Scene& s, const RunResult& dynamic, bool converged, const CandidateRuns& cr,
                                     const std::vector<MethodCandidate>& so_far, std::optional<RunResult>* stop) {
  MethodCandidate c;
  c.method = s.method;
  c.stretch = s.stretch;
  c.bending = s.bending;
  c.treatment = StretchTreatment::dynamic;
  c.stepper = Stepper::generalized_alpha;
  c.modes_converged = converged;
  const double model_error = dynamic.ok && cr.reference.ok ? difference(dynamic, cr.reference) : NAN;
  FixedStepChoice f = choose_fixed_step(s, cr.tol, model_error, cr.reference, cheapest_cpu_within(so_far, cr.tol),
                                        cr.options);
  if (f.interrupted_run) *stop = std::move(f.interrupted_run);
  c.ok = f.chosen;
  c.step = f.step;
  c.error = f.error;
  c.cpu_s = f.cpu_s;
  if (!f.chosen) c.note = f.why;
  c.fixed_step = fixed_step_record(f);
  return c;
}

// sdirk4 on the dynamic set i_scene, whose rk8pd run is dynamic. Not run when that run is not
// within tol: sdirk4 at the same tolerance integrates the same set to the same answer, so its
// error would be the set's (measured: within 1e-7 m of the rk8pd run's on the paper scenes).
// Run with a step budget past which it cannot beat the cheapest candidate within tol so far: each
// of its steps costs at least its five stages' evaluations, each as dear as one of rk8pd's, and
// the budget allows twice that. Returns the run a stop request ended, if one did.
std::optional<std::pair<Scene, RunResult>> sdirk4_candidate(Scene& i_scene, const RunResult& dynamic, bool converged,
                                                            const CandidateRuns& cr,
                                                            std::vector<MethodCandidate>& out) {
  const double set_error = dynamic.ok && cr.reference.ok ? difference(dynamic, cr.reference) : NAN;
  if (dynamic.ok && !(set_error <= cr.tol)) {
    MethodCandidate c = candidate_of(i_scene.method, i_scene, RunResult{}, converged, cr.reference);
    std::ostringstream note;
    note << "not run: the set's own error " << set_error << " m (its rk8pd run) is above " << cr.tol << " m";
    c.note = note.str();
    out.push_back(std::move(c));
    return std::nullopt;
  }
  const double to_beat = cheapest_cpu_within(out, cr.tol);
  const long scene_budget = i_scene.integrator.step_budget;
  long budget = scene_budget;
  if (std::isfinite(to_beat) && dynamic.ok && dynamic.rhs_evals > 0) {
    const double per_evaluation = dynamic.cpu_s / static_cast<double>(dynamic.rhs_evals);
    budget = std::min(budget, static_cast<long>(std::ceil(2 * to_beat / (5 * per_evaluation))) + 1);
  }
  i_scene.integrator.step_budget = std::max(1L, budget);
  RunResult r = simulate_modal(i_scene, cr.options);
  if (stopped(r)) return std::pair{i_scene, std::move(r)};
  MethodCandidate c = candidate_of(i_scene.method, i_scene, r, converged, cr.reference);
  if (!r.ok && r.failure == to_string(FailureKind::step_budget) && budget < scene_budget) {
    std::ostringstream note;
    note << "stopped at " << budget << " steps (t = " << r.t_reached << " s): past them it costs more than "
         << "the cheapest candidate within " << cr.tol << " m (" << to_beat << " s)";
    c.note = note.str();
  }
  out.push_back(std::move(c));
  return std::nullopt;
}

// One method's candidates at the set its own mode search chose (mc): dynamic, condensed,
// sdirk4 and generalized-alpha at a fixed step, as the given treatment and stepper allow.
// Returns the run a stop request ended, if one did (the candidates so far stay).
std::optional<std::pair<Scene, RunResult>> method_candidates(const Scene& s, RunResult& dynamic, const ModeChoice& mc,
                                                             const CandidateRuns& cr,
                                                             std::vector<MethodCandidate>& out) {
  const Method m = s.method;
  const bool dynamic_allowed = cr.choose_treatment || cr.given == StretchTreatment::dynamic;
  if (dynamic_allowed || s.stretch == 0) out.push_back(candidate_of(m, s, dynamic, mc.converged, cr.reference));
  if (s.stretch > 0 && (cr.choose_treatment || cr.given == StretchTreatment::quasi_static)) {
    Scene q_scene = s;
    q_scene.stretch_treatment = StretchTreatment::quasi_static;
    RunResult q = simulate_modal(q_scene, cr.options);
    if (stopped(q)) return std::pair{q_scene, std::move(q)};
    out.push_back(candidate_of(m, q_scene, q, mc.converged, cr.reference));
  }
  if (!cr.choose_stepper || !dynamic_allowed) return std::nullopt;
  // The implicit steppers on the dynamic set, unless a stepper was given: generalized-alpha first,
  // so that sdirk4 knows the cost to beat.
  std::optional<RunResult> stop;
  MethodCandidate ga = fixed_step_candidate(s, dynamic, mc.converged, cr, out, &stop);
  if (stop) {
    Scene g_scene = s;
    g_scene.integrator.stepper = Stepper::generalized_alpha;
    return std::pair{g_scene, std::move(*stop)};
  }
  out.push_back(std::move(ga));
  Scene i_scene = s;
  i_scene.integrator.stepper = Stepper::sdirk4;
  return sdirk4_candidate(i_scene, dynamic, mc.converged, cr, out);
}

// The chosen candidate into the scene, and the stepper it runs with.
void apply_choice(const MethodCandidate& c, bool choose_stepper, Scene& scene, MethodSelection& sel) {
  scene.method = c.method;
  scene.stretch = c.stretch;
  scene.bending = c.bending;
  scene.stretch_treatment = c.treatment;
  std::ostringstream why;
  if (choose_stepper && c.stepper == Stepper::sdirk4) {
    scene.integrator.stepper = Stepper::sdirk4;
    sel.stepper = {Stepper::sdirk4, "the implicit candidate (sdirk4, dynamic stretch) was the cheapest within the tolerance"};
  } else if (choose_stepper && c.stepper == Stepper::generalized_alpha) {
    scene.integrator.stepper = Stepper::generalized_alpha;
    scene.integrator.step = c.step;
    scene.integrator.rtol = c.fixed_step.value("newton_rtol", scene.integrator.rtol);
    scene.integrator.atol = c.fixed_step.value("newton_atol", scene.integrator.atol);
    sel.step = c.step;
    why << "the generalized-alpha candidate at a fixed step of " << c.step
        << " s (the longest whose estimated error is within the tolerance) was the cheapest within it";
    sel.stepper = {Stepper::generalized_alpha, why.str()};
  } else {
    sel.stepper = scene.integrator.stepper == Stepper::automatic
                      ? default_stepper(scene.integrator.rtol, scene.stretch_treatment)
                      : StepperChoice{scene.integrator.stepper, "given by --stepper"};
  }
}

}  // namespace

MethodSelection select_method(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                              bool choose_stepper) {
  const double cpu0 = thread_cpu_seconds();
  MethodSelection sel;
  sel.tol = tol;
  if (choose_stepper) scene.integrator.stepper = Stepper::automatic;
  SimulateOptions o = options;
  o.mass_health = false;
  o.progress = {};
  const StretchTreatment given = scene.stretch_treatment;
  Scene base = scene;
  base.stretch_treatment = StretchTreatment::dynamic;  // the searches; condensing comes after
  Scene nl = base;
  nl.method = Method::nonlinear;
  o.keep_interrupted = true;  // a stop request ends the selection at the run it stopped
  // After a stop request: the stopped run is kept, the scene set to its model.
  const auto interrupted = [&](const Scene& s, RunResult& r, const std::string& where) -> MethodSelection {
    sel.why = "the selection stopped: " + stop_note(where, r) + "; no method is chosen, and that run's history so far is the one kept";
    scene.method = s.method;
    scene.stretch = s.stretch;
    scene.bending = s.bending;
    scene.stretch_treatment = s.stretch_treatment;
    sel.interrupted_run = std::move(r);
    sel.cpu_s = thread_cpu_seconds() - cpu0;
    return std::move(sel);
  };
  RunMap nl_runs;
  const ModeChoice nl_choice = search_modes(nl, tol, o, 6, 10, nl_runs);
  if (nl_choice.interrupted) {
    nl.stretch = nl_choice.stretch;
    nl.bending = nl_choice.bending;
    return interrupted(nl, nl_runs.at({nl.stretch, nl.bending}), "the nonlinear mode search's run of " + set_name(nl.stretch, nl.bending));
  }
  const RunResult& reference = pick_reference(nl_choice, nl_runs, sel);
  const CandidateRuns cr{tol, o, choose_treatment, choose_stepper, given, reference};
  for (Method m : {Method::present, Method::present_sym, Method::consistent, Method::nonlinear}) {
    Scene s = base;
    s.method = m;
    RunMap own;
    const ModeChoice mc = m == Method::nonlinear ? nl_choice : search_modes(s, tol, o, 6, 10, own);
    RunMap& runs = m == Method::nonlinear ? nl_runs : own;
    s.stretch = mc.stretch;
    s.bending = mc.bending;
    RunResult& dynamic = runs.at({mc.stretch, mc.bending});
    if (mc.interrupted) return interrupted(s, dynamic, "the " + to_string(m) + " mode search's run of " + set_name(s.stretch, s.bending));
    if (auto stop = method_candidates(s, dynamic, mc, cr, sel.candidates))
      return interrupted(stop->first, stop->second,
                         "the " + to_string(stop->first.integrator.stepper) + " " +
                             to_string(stop->first.stretch_treatment) + " run of " + to_string(m) + " " +
                             set_name(s.stretch, s.bending));
  }
  bool within = false;
  sel.chosen = cheapest_within(sel.candidates, tol, within);
  std::ostringstream why;
  if (sel.chosen < 0) {
    why << "no candidate ran to the end";
    sel.stepper = {scene.integrator.stepper, "no candidate ran to the end"};
  } else {
    const MethodCandidate& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
    why << (within ? "the cheapest candidate within " : "no candidate is within ") << tol << " m"
        << (within ? "" : "; the one with the smallest error") << ": " << to_string(c.method) << " "
        << set_name(c.stretch, c.bending) << " " << to_string(c.treatment) << " " << to_string(c.stepper);
    if (c.step > 0) why << " at a fixed step of " << c.step << " s";
    why << ", estimated error " << c.error << " m, CPU " << c.cpu_s << " s"
        << (sel.reference_checked ? "" : " (errors against an unchecked reference)");
    apply_choice(c, choose_stepper, scene, sel);
  }
  sel.rtol = scene.integrator.rtol;
  sel.cpu_s = thread_cpu_seconds() - cpu0;
  why << "; the choice took " << sel.cpu_s << " s CPU";
  sel.why = why.str();
  return sel;
}

nlohmann::json method_selection_record(const MethodSelection& sel) {
  nlohmann::json j = {{"tol_m", sel.tol},
                      {"reference", {{"method", "nonlinear"},
                                     {"set", set_name(sel.reference_stretch, sel.reference_bending)},
                                     {"checked", sel.reference_checked},
                                     {"why", sel.reference_why}}},
                      {"why", sel.why}};
  if (sel.interrupted_run) j["interrupted"] = true;  // the history kept is the stopped run's
  j["candidates"] = nlohmann::json::array();
  for (const MethodCandidate& c : sel.candidates) {
    nlohmann::json r = {{"method", to_string(c.method)},
                        {"set", set_name(c.stretch, c.bending)},
                        {"stretch_treatment", to_string(c.treatment)},
                        {"stepper", to_string(c.stepper)},
                        {"ok", c.ok},
                        {"modes_converged", c.modes_converged},
                        {"cpu_s", c.cpu_s}};
    if (std::isfinite(c.error)) {
      r["error_estimate_m"] = c.error;
      r["within_tol"] = c.error <= sel.tol;
    }
    if (!c.note.empty()) r["note"] = c.note;
    if (c.stepper == Stepper::generalized_alpha && !c.fixed_step.is_null()) {
      if (c.step > 0) r["step_s"] = c.step;
      r["fixed_step"] = c.fixed_step;
    }
    j["candidates"].push_back(r);
  }
  if (sel.chosen >= 0) {
    const MethodCandidate& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
    j["chosen"] = {{"method", to_string(c.method)},
                   {"stretch", c.stretch},
                   {"bending", c.bending},
                   {"stretch_treatment", to_string(c.treatment)},
                   {"stepper", to_string(c.stepper)},
                   {"error_estimate_m", c.error},
                   {"within_tol", c.error <= sel.tol}};
    if (c.step > 0) j["chosen"]["step_s"] = c.step;
  }
  j["stepper"] = {{"chosen", to_string(sel.stepper.stepper)}, {"rtol", sel.rtol}, {"why", sel.stepper.why}};
  if (sel.step > 0) j["stepper"]["step_s"] = sel.step;
  // Every run the selection made (mode searches, candidates, generalized-alpha's probes), on this
  // thread; the chosen run's own cpu_s is the summary's.
  j["cpu_s"] = sel.cpu_s;
  return j;
}

}  // namespace flexkane
