// `--method auto --tol X` (mode_selection.hpp's select_method): candidates cheapest first, each
// error estimated against the richest nonlinear set with that set's own error added.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "flexkane/mode_selection.hpp"

namespace flexkane {

// A namespace of its own: the runtime is built as unity sources, beside mode_selection.cpp's and
// step_choice.cpp's helpers.
namespace method_auto {

// The reference: the nonlinear model at a rich set, and at about half its mode counts, whose
// difference bounds its error. The reference's error is at most kReferenceShare times that
// difference when halving the mode counts multiplies the error by at least 1 / kReferenceShare + 1
// = 3 (algebraic convergence of order 1.6 or faster; measured 4.0-10 from 3x5 to 6x10 on the paper
// scenes, docs/stepper_choice.md "--method auto"). Two tiers, the cheaper first: it serves when its
// own error leaves at least (1 - kReferenceBudget) of the tolerance to the candidates.
constexpr int kMaxStretch = 6, kMaxBending = 10;
struct ReferenceTier {
  int stretch, bending, lower_stretch, lower_bending;
  double step;  // s, its runs' fixed step (its step error, by Richardson from twice it)
};
constexpr ReferenceTier kTiers[] = {{3, 5, 1, 2, 0.005}, {kMaxStretch, kMaxBending, 3, 5, 0.0025}};
constexpr double kReferenceShare = 0.5;
constexpr double kReferenceBudget = 1.0 / 3;
// The searches' steps: from the longest, each a quarter of the one before, down to the finest.
constexpr double kLongestStep = 0.04;
constexpr double kFinestSearchStep = 0.0025;
// A search stops after this many moves without lowering its error below kProgress of its best.
constexpr int kStaleMoves = 3;
constexpr double kProgress = 0.95;
// generalized-alpha's Newton tolerance at a fixed step (docs/stepper_choice.md).
constexpr double kNewtonRtol = 1e-6, kNewtonAtol = 1e-8;

// The searches' longest step: 40 ms, or a tenth of the run (0: the scene's stepper).
double longest_step(bool fixed_steps, double t_end) {
  return fixed_steps ? std::min(kLongestStep, t_end / 10) : 0;
}

std::string set_name(int stretch, int bending) {
  return std::to_string(stretch) + "x" + std::to_string(bending);
}

// A stop request inside a run: the search ends there, keeping the run.
struct Stop {
  Scene scene;
  RunResult run;
};

// Every run of the selection, once each, by (method, set, step); a step of 0 is the scene's stepper.
class Runs {
 public:
  Runs(const Scene& base, const SimulateOptions& options, bool fixed_steps)
      : base_(base), options_(options), fixed_(fixed_steps) {
    options_.progress = {};
    options_.keep_interrupted = true;
  }
  bool fixed_steps() const { return fixed_; }
  // The fewest bending modes a set of the scene's mode family has (a static-correction family
  // needs one for each of its shapes, modes.hpp).
  int least_bending() const {
    return base_.mode_family == ModeFamilyKind::static_correction
               ? std::max(1, static_cast<int>(static_shapes(base_).size()))
               : 1;
  }
  Scene scene_for(Method m, int s, int b, double h) const {
    Scene sc = base_;
    sc.method = m;
    sc.stretch = s;
    sc.bending = b;
    if (h > 0) {
      sc.stretch_treatment = StretchTreatment::dynamic;
      sc.integrator.stepper = Stepper::generalized_alpha;
      sc.integrator.step = h;
      sc.integrator.rtol = kNewtonRtol;
      sc.integrator.atol = kNewtonAtol;
    }
    return sc;
  }
  // The run; throws Stop after a stop request.
  RunResult& run(Method m, int s, int b, double h) {
    const auto key = std::make_tuple(m, s, b, std::llround(h * 1e9));
    if (auto it = runs_.find(key); it != runs_.end()) return it->second;
    Scene sc = scene_for(m, s, b, h);
    RunResult r = simulate_modal(sc, options_);
    if (was_interrupted(r)) throw Stop{sc, std::move(r)};
    order_.push_back({sc, key});
    return runs_.emplace(key, std::move(r)).first->second;
  }
  // The last run made of method m (nullptr: none), with its scene.
  const RunResult* last_of(Method m, Scene* scene) const {
    for (auto it = order_.rbegin(); it != order_.rend(); ++it)
      if (it->first.method == m) {
        if (scene) *scene = it->first;
        return &runs_.at(it->second);
      }
    return nullptr;
  }
  Stepper stepper_of(const Scene& sc) const {
    return sc.integrator.stepper == Stepper::automatic
               ? default_stepper(sc.integrator.rtol, sc.stretch_treatment).stepper
               : sc.integrator.stepper;
  }

 private:
  Scene base_;
  SimulateOptions options_;
  bool fixed_;
  std::map<std::tuple<Method, int, int, long long>, RunResult> runs_;
  std::vector<std::pair<Scene, std::tuple<Method, int, int, long long>>> order_;  // in the order made
};

// One tier's reference and its own error estimate into sel; the reference run.
const RunResult& reference_tier(Runs& runs, const ReferenceTier& t, MethodSelection& sel, double t_end) {
  const double h = runs.fixed_steps() ? std::min(t.step, t_end / 100) : 0;
  sel.reference_stretch = t.stretch;
  sel.reference_bending = t.bending;
  sel.lower_stretch = t.lower_stretch;
  sel.lower_bending = std::max(t.lower_bending, runs.least_bending());
  sel.reference_step = h;
  sel.reference_checked = false;
  sel.reference_error = sel.reference_mode_error = sel.reference_step_error = NAN;
  const RunResult& hi = runs.run(Method::nonlinear, t.stretch, t.bending, h);
  std::ostringstream why;
  why << "nonlinear " << set_name(t.stretch, t.bending);
  if (h > 0) why << " with generalized-alpha at a fixed step of " << h << " s";
  if (!hi.ok) {
    why << " fails (" << hi.failure << " at " << hi.t_reached << " s): no error can be estimated";
    sel.reference_why = why.str();
    return hi;
  }
  const RunResult& lo = runs.run(Method::nonlinear, sel.lower_stretch, sel.lower_bending, h);
  sel.reference_step_error = 0;
  if (h > 0) {
    const RunResult& coarse = runs.run(Method::nonlinear, t.stretch, t.bending, 2 * h);
    // Second order: the error at h is a third of its difference from the run at 2h.
    sel.reference_step_error = coarse.ok ? largest_difference(coarse, hi) / 3 : NAN;
  }
  if (lo.ok && std::isfinite(sel.reference_step_error)) {
    sel.reference_mode_error = kReferenceShare * largest_difference(lo, hi);
    sel.reference_error = sel.reference_mode_error + sel.reference_step_error;
    sel.reference_checked = true;
    why << " is the reference; its own error is estimated at " << sel.reference_error
        << " m: half its difference "
        << "from " << set_name(sel.lower_stretch, sel.lower_bending) << " (" << sel.reference_mode_error
        << " m; halving the mode counts is taken to triple the error at least) plus its step's "
        << sel.reference_step_error << " m (Richardson from twice the step)";
  } else {
    why << " is the reference, but its own error is not estimated (the "
        << (lo.ok ? "run at twice the step" : set_name(sel.lower_stretch, sel.lower_bending) + " run")
        << " failed): the errors below are differences from it";
  }
  sel.reference_why = why.str();
  return hi;
}

// The reference: the cheaper tier when its error leaves enough of tol, else the richer one.
const RunResult& make_reference(Runs& runs, MethodSelection& sel, double tol, double t_end) {
  const double cpu0 = thread_cpu_seconds();
  const RunResult* hi = &reference_tier(runs, kTiers[0], sel, t_end);
  if (!(sel.reference_checked && sel.reference_error <= kReferenceBudget * tol)) {
    std::ostringstream first;
    first << "nonlinear " << set_name(sel.reference_stretch, sel.reference_bending) << " first: "
          << (sel.reference_checked ? "its estimated error " + std::to_string(sel.reference_error) +
                                          " m leaves too "
                                          "little of the tolerance"
                                    : std::string("its error is not estimated"));
    hi = &reference_tier(runs, kTiers[1], sel, t_end);
    sel.reference_why = first.str() + "; then " + sel.reference_why;
  }
  sel.reference_cpu_s = thread_cpu_seconds() - cpu0;
  return *hi;
}

// What a method's search shares.
struct Search {
  Runs& runs;
  const RunResult& reference;
  double reference_error;  // 0 when not estimated
  double tol;
  double t_end;
  std::vector<MethodCandidate>& out;
  double cheapest = INFINITY;  // CPU of the cheapest candidate within tol so far
};

// The candidate of one run, its error estimated, appended to the search's list once (a set that two
// moves reach is one candidate): its index.
std::size_t candidate(Search& se, Method m, int s, int b, double h) {
  for (std::size_t i = 0; i < se.out.size(); ++i) {
    const MethodCandidate& o = se.out[i];
    if (o.method == m && o.stretch == s && o.bending == b && o.step == h) return i;
  }
  const RunResult& r = se.runs.run(m, s, b, h);
  const Scene sc = se.runs.scene_for(m, s, b, h);
  MethodCandidate c;
  c.method = m;
  c.stretch = s;
  c.bending = b;
  c.treatment = sc.stretch_treatment;
  c.stepper = se.runs.stepper_of(sc);
  c.step = h;
  c.ok = r.ok;
  c.cpu_s = r.cpu_s;
  c.t_reached = r.t_reached;
  c.wall_s = r.wall_s;
  if (!r.ok) {
    std::ostringstream o;
    o << r.failure << " at " << r.t_reached << " s";
    c.note = o.str();
  } else if (!se.reference.ok) {
    c.note = "the reference failed";
  } else {
    const RunDifference d = compare_runs(r, se.reference);
    c.reference_tip = d.tip_max;
    c.reference_trajectory = d.trajectory_max;
    c.reference_difference = std::max(d.tip_max, d.trajectory_max);
    c.error = c.reference_difference + se.reference_error;
    if (c.error <= se.tol) se.cheapest = std::min(se.cheapest, c.cpu_s);
  }
  if (h > 0) c.fixed_step = {{"step_s", h}, {"newton_rtol", kNewtonRtol}, {"newton_atol", kNewtonAtol}};
  se.out.push_back(std::move(c));
  return se.out.size() - 1;
}

bool within(const MethodCandidate& c, double tol) { return c.ok && c.error <= tol; }

// The least CPU a set's run could take at the longest step, from its run at step h: the fixed
// steps' cost falls at most in proportion to the step (set-up and samples do not fall at all).
double least_cost(const MethodCandidate& c, double h, double longest) {
  return h > 0 ? c.cpu_s * h / longest : c.cpu_s;
}

// The ladder: the set within tol at step h run at 2h, 4h, ... up to the longest step while it stays
// within tol (each longer step is cheaper).
void ladder(Search& se, Method m, int s, int b, double h, double longest) {
  for (double step = 2 * h; step <= longest * (1 + 1e-9); step *= 2) {
    if (!within(se.out[candidate(se, m, s, b, step)], se.tol)) break;
  }
}

// One method's walk at step h from the set (s, b): each move to the neighbour closer to the
// reference, until a set within tol (then true), the mode caps, a failure, the method's floor or the
// budget (false). (s, b) ends at the last set reached.
bool walk(Search& se, Method m, int& s, int& b, double h, double longest) {
  int stale = 0;
  std::size_t here = candidate(se, m, s, b, h);
  double best = se.out[here].ok ? se.out[here].error : INFINITY;
  while (true) {
    MethodCandidate& c = se.out[here];
    if (!c.ok) return false;  // a set that fails: larger ones are not tried at this step (the note says why)
    if (within(c, se.tol)) {
      c.modes_converged = true;
      c.note = "its method's search reached the tolerance here";
      return true;
    }
    if (least_cost(c, h, longest) > se.cheapest) {
      c.note =
          "its method's search stopped here: a larger set costs more than the cheapest candidate within the "
          "tolerance";
      return false;
    }
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::size_t next = kNone;
    int ns_best = s, nb_best = b;
    for (auto [ns, nb] : {std::pair{s + 1, b}, std::pair{s, b + 1}}) {
      if (ns > kMaxStretch || nb > kMaxBending) continue;
      const std::size_t i = candidate(se, m, ns, nb, h);
      const MethodCandidate& n = se.out[i];
      if (n.ok && (next == kNone || n.error < se.out[next].error)) {
        next = i;
        ns_best = ns;
        nb_best = nb;
      }
    }
    if (next == kNone) {
      se.out[here].note = "its method's search stopped here: no larger set within the mode caps runs";
      return false;
    }
    stale = se.out[next].error < kProgress * best ? 0 : stale + 1;
    best = std::min(best, se.out[next].error);
    here = next;
    s = ns_best;
    b = nb_best;
    if (stale >= kStaleMoves) {
      se.out[here].note =
          "its method's search stopped here: its error stopped falling at this step (the method's "
          "floor, the step's or the reference's)";
      return false;
    }
  }
}

// Where the walk at the finer step h starts again (false: it does not, see search_method): at the first
// finer step, the smallest set; after it, the cheapest set (by its run at 4h) that ran at both coarser
// steps and whose error could still fall within tol at h: its error at 4h less its fall from 16h to
// 4h at most tol (a step's own error falls no less from 16h to 4h than from 4h to h, at any order of
// convergence; a set whose error did not fall is limited by its modes).
bool finer_start(const Search& se, Method m, double h, double longest, int b0, int& s, int& b) {
  if (h >= longest / 4 * (1 - 1e-9)) {
    s = 0;
    b = b0;
    return true;
  }
  const auto at = [&](const MethodCandidate& c, double step) -> const MethodCandidate* {
    for (const MethodCandidate& o : se.out)
      if (o.method == m && o.stretch == c.stretch && o.bending == c.bending &&
          std::abs(o.step - step) < 1e-12 * step && o.ok && std::isfinite(o.error))
        return &o;
    return nullptr;
  };
  const MethodCandidate* best = nullptr;
  for (const MethodCandidate& c : se.out) {
    if (c.method != m || std::abs(c.step - 4 * h) > 1e-12 * h || !c.ok || !std::isfinite(c.error)) continue;
    const MethodCandidate* coarser = at(c, 16 * h);
    if (!coarser || c.error - std::max(0.0, coarser->error - c.error) > se.tol) continue;
    if (!best || c.cpu_s < best->cpu_s) best = &c;
  }
  if (!best) return false;
  s = best->stretch;
  b = best->bending;
  return true;
}

// One method's search, cheapest first: the walk at the longest step, then at a quarter of the step,
// down to the finest search step, each walk from the smallest set (then from where the coarser walk
// ended, if it stopped short elsewhere); the first set within tol is then tried at twice its step
// (cheaper) while it stays within tol.
void search_method(Search& se, Method m, int b0) {
  if (!se.runs.fixed_steps()) {
    int s = 0, b = b0;
    walk(se, m, s, b, 0, 0);
    return;
  }
  const double longest = longest_step(true, se.t_end);
  int s = 0, b = b0;
  double ended = NAN;  // the error of the set the last walk ended at
  for (double h = longest; h >= kFinestSearchStep * (1 - 1e-9); h /= 4) {
    if (std::isfinite(ended)) {
      // The same set at the finer step: unless its error falls, the walk stopped at the method's
      // floor (or the reference's), not the step's, and finer steps would only cost more.
      MethodCandidate& finer = se.out[candidate(se, m, s, b, h)];
      if (finer.ok && !(finer.error < kProgress * ended)) {
        finer.note =
            "its method's search stopped here: at a quarter of the step its error does not fall (the "
            "method's floor or the reference's, not the step's)";
        return;
      }
    }
    // Again from a cheaper set at every finer step: the coarser walk chose its moves among errors its
    // step's own error may have dominated (it ends where that error stops falling), so a cheaper set
    // off its path may be within tol at the finer step (Problem 2 at 1 %: 2x3, where the walk from
    // 40 ms's 5x2 reached 5x3 at twice the CPU). From the smallest set at the first finer step, then
    // from the cheapest that can still fall within tol (finer_start); then onward from where the
    // coarser walk ended, as before, when that walk stopped short of tol elsewhere. Not where the
    // reference's own error alone is above tol: no set can be shown within it.
    int ws = 0, wb = b0;
    const bool again =
        h == longest || (se.reference_error < se.tol && finer_start(se, m, h, longest, b0, ws, wb));
    if (!again) {
      ws = s;
      wb = b;
    }
    bool reached = walk(se, m, ws, wb, h, longest);
    if (!reached && again && h < longest && (ws != s || wb != b)) {
      ws = s;
      wb = b;
      reached = walk(se, m, ws, wb, h, longest);
    }
    s = ws;
    b = wb;
    if (reached) {
      if (h < longest) ladder(se, m, s, b, h, h * 2);
      return;
    }
    const MethodCandidate& last = se.out[candidate(se, m, s, b, h)];
    if (!last.ok) {  // the set fails at this step: tried again at the finer one
      ended = NAN;
      continue;
    }
    if (least_cost(last, h, longest) > se.cheapest) return;  // finer steps cost more still
    ended = last.error;
  }
}

// "the generalized-alpha run of nonlinear 3x5 at a fixed step of 0.005 s"
std::string run_name(const Scene& sc, const Runs& runs) {
  std::ostringstream o;
  o << "the " << to_string(runs.stepper_of(sc)) << " run of " << to_string(sc.method) << " "
    << set_name(sc.stretch, sc.bending);
  if (sc.integrator.stepper == Stepper::generalized_alpha && sc.integrator.step > 0)
    o << " at a fixed step of " << sc.integrator.step << " s";
  return o.str();
}
nlohmann::json run_record(const Scene& sc, const RunResult& r, const std::string& role, const Runs& runs) {
  nlohmann::json j = {{"method", to_string(sc.method)},
                      {"set", set_name(sc.stretch, sc.bending)},
                      {"stretch", sc.stretch},
                      {"bending", sc.bending},
                      {"role", role},
                      {"stepper", to_string(runs.stepper_of(sc))},
                      {"t_reached", r.t_reached},
                      {"ran_to_end", r.ok}};
  if (sc.integrator.stepper == Stepper::generalized_alpha && sc.integrator.step > 0)
    j["step_s"] = sc.integrator.step;
  return j;
}

// After a stop request: the run kept as the result, its record and why. The stopped run, with its
// history so far, unless it is a run of another method than --modes auto's one (the reference's
// nonlinear runs for present, present-sym or consistent): then that method's last trial (its first
// set is run before the reference for this), so that the result is a run of the method asked for
// and the summary names it; its reason says where the signal came. --method auto keeps the
// stopped run, whatever its method.
void keep_after_stop(MethodSelection& sel, Runs& runs, Stop& stop, bool in_reference,
                     const std::vector<Method>& methods, Scene& scene) {
  const std::string role = in_reference ? "reference" : "candidate";
  const std::string stopped = run_name(stop.scene, runs) + (in_reference ? " (the reference's)" : "");
  sel.stopped_run = run_record(stop.scene, stop.run, role, runs);
  Scene own;
  const RunResult* mine =
      methods.size() == 1 && stop.scene.method != methods[0] ? runs.last_of(methods[0], &own) : nullptr;
  std::ostringstream why;
  why << "the selection stopped: " << stopped << " was " << stop.run.reason;
  if (!mine) {
    why << "; no " << (methods.size() == 1 ? "set" : "method")
        << " is chosen, and that run's history so far is the one kept";
    sel.kept_run = sel.stopped_run;
    sel.kept_run["stopped"] = true;
    scene = stop.scene;
    sel.interrupted_run = std::move(stop.run);
    sel.why = why.str();
    return;
  }
  const std::string own_name = run_name(own, runs);
  const std::string outcome =
      mine->ok ? "which had run to its end" : "which had failed (" + mine->reason + ")";
  why << "; no set is chosen, and the history kept is " << to_string(methods[0]) << "'s last trial, "
      << own_name << ", " << outcome << " (a trial of the search, not a chosen set)";
  sel.kept_run = run_record(own, *mine, "candidate", runs);
  sel.kept_run["stopped"] = false;
  RunResult kept = *mine;
  kept.ok = false;
  kept.failure = stop.run.failure;
  kept.signal = stop.run.signal;
  kept.reason = stop.run.reason + " in " + stopped + ", before any set of " + to_string(methods[0]) +
                " was chosen: the history is " + own_name + ", " + outcome;
  scene = own;
  sel.interrupted_run = std::move(kept);
  sel.why = why.str();
}

// The index of the cheapest candidate within tol, else of the smallest error (-1: none ran).
int cheapest_within(const std::vector<MethodCandidate>& cs, double tol, bool& found) {
  int best = -1, closest = -1;
  for (int i = 0; i < static_cast<int>(cs.size()); ++i) {
    const MethodCandidate& c = cs[static_cast<std::size_t>(i)];
    if (!c.ok || !std::isfinite(c.error)) continue;
    if (c.error <= tol && (best < 0 || c.cpu_s < cs[static_cast<std::size_t>(best)].cpu_s)) best = i;
    if (closest < 0 || c.error < cs[static_cast<std::size_t>(closest)].error) closest = i;
  }
  found = best >= 0;
  return found ? best : closest;
}

// The chosen candidate into the scene (its run's settings exactly), and the stepper's why.
void apply_choice(const MethodCandidate& c, Runs& runs, Scene& scene, MethodSelection& sel) {
  const Scene sc = runs.scene_for(c.method, c.stretch, c.bending, c.step);
  scene.method = sc.method;
  scene.stretch = sc.stretch;
  scene.bending = sc.bending;
  scene.stretch_treatment = sc.stretch_treatment;
  scene.integrator = sc.integrator;
  if (c.step > 0) {
    sel.step = c.step;
    std::ostringstream why;
    why << "the generalized-alpha candidate at a fixed step of " << c.step
        << (sel.within ? " s (the longest its set stayed within the tolerance at) was the cheapest"
                       : " s had the smallest estimated error");
    sel.stepper = {Stepper::generalized_alpha, why.str()};
  } else {
    sel.stepper = scene.integrator.stepper == Stepper::automatic
                      ? default_stepper(scene.integrator.rtol, scene.stretch_treatment)
                      : StepperChoice{scene.integrator.stepper, "given by --stepper"};
  }
}

void explain(MethodSelection& sel, std::ostringstream& why) {
  const MethodCandidate& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
  why << (sel.within ? "the cheapest candidate within " : "no candidate is shown within ") << sel.tol << " m";
  if (!sel.within && sel.reference_checked && !(sel.reference_error < sel.tol))
    why << " (the reference's own estimated error, " << sel.reference_error
        << " m, is already above it: below "
        << "what the modal models are shown to reach here)";
  why << (sel.within ? "" : "; the one with the smallest error") << ": " << to_string(c.method) << " "
      << set_name(c.stretch, c.bending) << " " << to_string(c.treatment) << " " << to_string(c.stepper);
  if (c.step > 0) why << " at a fixed step of " << c.step << " s";
  why << ", estimated error " << c.error << " m (" << c.reference_difference
      << " m from the reference plus its "
      << (sel.reference_checked ? "estimated error" : "error, not estimated") << "), CPU " << c.cpu_s << " s";
}

}  // namespace method_auto

MethodSelection select_method(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                              bool choose_stepper) {
  return select_method_among(scene, tol, options, choose_treatment, choose_stepper,
                             {Method::present, Method::present_sym, Method::consistent, Method::nonlinear});
}

MethodSelection select_method_among(Scene& scene, double tol, const SimulateOptions& options,
                                    bool choose_treatment, bool choose_stepper,
                                    const std::vector<Method>& methods) {
  using namespace method_auto;
  const double cpu0 = thread_cpu_seconds();
  MethodSelection sel;
  sel.tol = tol;
  if (choose_stepper) scene.integrator.stepper = Stepper::automatic;
  if (choose_treatment) scene.stretch_treatment = StretchTreatment::dynamic;
  // generalized-alpha at fixed steps, unless a stepper or the condensed treatment is given or the
  // scene refuses it (stepper_refusal: exactly where a user could not ask for it).
  const bool fixed = choose_stepper && scene.stretch_treatment == StretchTreatment::dynamic &&
                     stepper_refusal(scene, Stepper::generalized_alpha).empty();
  Runs runs(scene, options, fixed);
  const int b0 = runs.least_bending();
  bool in_reference = false;
  try {
    // --modes auto: its method's first set (the walk's first run) before the reference, so that a
    // stop request during the reference still leaves a run of that method (keep_after_stop).
    if (methods.size() == 1) runs.run(methods[0], 0, b0, longest_step(fixed, scene.output.t_end));
    in_reference = true;
    const RunResult& reference = make_reference(runs, sel, tol, scene.output.t_end);
    in_reference = false;
    Search se{runs, reference,          sel.reference_checked ? sel.reference_error : 0.0,
              tol,  scene.output.t_end, sel.candidates};
    for (Method m : methods) search_method(se, m, b0);
  } catch (Stop& stop) {
    keep_after_stop(sel, runs, stop, in_reference, methods, scene);
    sel.cpu_s = thread_cpu_seconds() - cpu0;
    return sel;
  }
  sel.chosen = cheapest_within(sel.candidates, tol, sel.within);
  std::ostringstream why;
  if (sel.chosen < 0) {
    why << "no candidate ran to the end";
    sel.stepper = {scene.integrator.stepper, "no candidate ran to the end"};
  } else {
    explain(sel, why);
    const MethodCandidate& c = sel.candidates[static_cast<std::size_t>(sel.chosen)];
    apply_choice(c, runs, scene, sel);
    sel.chosen_run = runs.run(c.method, c.stretch, c.bending, c.step);
  }
  sel.rtol = scene.integrator.rtol;
  sel.cpu_s = thread_cpu_seconds() - cpu0;
  why << "; the choice took " << sel.cpu_s << " s CPU";
  sel.why = why.str();
  return sel;
}

nlohmann::json method_selection_record(const MethodSelection& sel) {
  using method_auto::set_name;
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"tol_m", sel.tol},
                      {"reference",
                       {{"method", "nonlinear"},
                        {"set", set_name(sel.reference_stretch, sel.reference_bending)},
                        {"lower_set", set_name(sel.lower_stretch, sel.lower_bending)},
                        {"step_s", sel.reference_step},
                        {"checked", sel.reference_checked},
                        {"error_estimate_m", num(sel.reference_error)},
                        {"mode_error_m", num(sel.reference_mode_error)},
                        {"step_error_m", num(sel.reference_step_error)},
                        {"cpu_s", sel.reference_cpu_s},
                        {"why", sel.reference_why}}},
                      {"why", sel.why}};
  if (sel.interrupted_run) {
    j["interrupted"] = true;  // the history kept is kept_run's
    j["stopped_run"] = sel.stopped_run;
    j["kept_run"] = sel.kept_run;
  }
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
      r["reference_difference_m"] = c.reference_difference;
      r["reference_tip_difference_m"] = c.reference_tip;
      r["reference_trajectory_difference_m"] = c.reference_trajectory;
      r["within_tol"] = c.error <= sel.tol;
    }
    if (!c.note.empty()) r["note"] = c.note;
    if (c.step > 0) {
      r["step_s"] = c.step;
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
                   {"within_tol", c.error <= sel.tol},
                   {"cpu_s", c.cpu_s}};
    if (c.step > 0) j["chosen"]["step_s"] = c.step;
  }
  j["stepper"] = {{"chosen", to_string(sel.stepper.stepper)}, {"rtol", sel.rtol}, {"why", sel.stepper.why}};
  if (sel.step > 0) j["stepper"]["step_s"] = sel.step;
  // Every run the selection made (the reference, the searches, the ladders), on this thread; the
  // chosen run is one of them and is not made again, so the command's CPU is about this.
  j["cpu_s"] = sel.cpu_s;
  return j;
}

}  // namespace flexkane
