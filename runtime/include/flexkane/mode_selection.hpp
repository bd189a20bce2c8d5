// Models no bigger than a scene needs: the smallest mode set whose outputs agree with the next
// larger sets within a tolerance.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "flexkane/simulate.hpp"

namespace flexkane {

struct ModeTrial {
  int stretch = 0, bending = 0;
  bool ok = false;
  std::string failure;  // when !ok
  double t_reached = 0;
  double wall_s = 0;
};

struct ModeComparison {
  int stretch = 0, bending = 0;              // the set
  int other_stretch = 0, other_bending = 0;  // the larger neighbour
  double tip = 0;                            // max over time |tip_lateral - other's|, m
  double trajectory = 0;                     // max over time |left end - other's|, m
  bool other_ok = false;
  bool checked = true;  // false: the neighbour lies beyond the mode caps and was not run
};

struct ModeChoice {
  int stretch = 0, bending = 0;
  bool converged = false;    // both larger neighbours ran and agree within tol (none skipped)
  bool interrupted = false;  // a stop request ended a trial: the search stopped there (why says where)
  std::string why;           // one sentence
  std::vector<ModeTrial> trials;
  std::vector<ModeComparison> comparisons;
};

// Starting from (0 stretch, 1 bending), compares each set with (stretch + 1, bending) and
// (stretch, bending + 1); stops at the first set that both agree with within tol (m, on the
// tip deflection and the left-end trajectory), else moves to the neighbour that differs more.
// A neighbour that fails to integrate cannot confirm convergence: the choice stops at the
// last set that ran, and says so. Mode counts are capped at max_stretch, max_bending: a
// neighbour beyond a cap is not run, its comparison is recorded as unchecked, and a set whose
// checked neighbours agree but which has an unchecked one is chosen without a claim of
// convergence (converged false, and why says which comparison was not made). A stop request
// (SIGINT, SIGTERM) that ends a trial stops the search at that trial: interrupted, stretch and
// bending are the trial's set, and why says which set, which signal and when.
ModeChoice choose_modes(const Scene& scene, double tol, const SimulateOptions& options, int max_stretch = 6,
                        int max_bending = 10);

// The stretch treatment for a mode set (scene.stretch, scene.bending) at tolerance tol (m):
// quasi-static (condensed) when the set has stretch modes, its outputs agree with the dynamic
// run's within tol (tip deflection and left-end trajectory), and it took less CPU time; else
// dynamic. Both runs use the scene's stepper ("auto" resolves per treatment).
struct TreatmentChoice {
  StretchTreatment treatment = StretchTreatment::dynamic;
  std::string why;                               // one sentence, with the figures
  bool compared = false;                         // both treatments were run
  double difference = 0;                         // m, max of tip and trajectory differences (when compared)
  double cpu_dynamic = 0, cpu_quasi_static = 0;  // s (when compared)
  std::string quasi_static_failure;              // when the condensed run failed
  bool interrupted = false;                      // a stop request ended one of the two runs
};
TreatmentChoice choose_stretch_treatment(const Scene& scene, double tol, const SimulateOptions& options);

// generalized-alpha at a fixed step chosen from an error target (issue 25 part 3, "auto chooses
// from the measured fronts"; docs/stepper_choice.md "generalized-alpha under auto"). The runs at
// fixed steps h0, h0/2, h0/4, ... of the set (scene.method, stretch, bending; dynamic) estimate each
// step's own error by Richardson: d_j = |run(h_j) - run(h_{j+1})| (max over the samples of the tip
// deflection and left-end trajectory differences) and, from the observed ratio r = d_j / d_{j+1}
// (at most 4: second order, never assumed faster), |run(h_j) - run(0)| <= d_j r / (r - 1). The
// step's estimated error is model_error (the set's own, estimated by the caller against its
// reference) plus that; the candidate's error is the larger of it and the run's difference from the
// reference itself. The largest step whose error is within tol is chosen; a step whose ratio shows
// no convergence (r < 1.5) is not. The ladder stops when a step is chosen, when a run would cost
// more than cpu_to_beat (s, the cheapest candidate within tol so far), or at the finest step.
struct StepProbe {
  double step = 0;  // s
  bool ok = false;
  std::string failure;  // when !ok
  double cpu_s = 0;
  double difference_from_coarser = NAN;  // m, d to the previous (twice as long) step's run
};
struct FixedStepChoice {
  bool applies = true;                // stepper_refusal found nothing against the stepper on this scene
  bool chosen = false;                // a step within tol was found
  double step = 0;                    // s, when chosen
  double step_error = NAN;            // m, the Richardson estimate at the chosen step
  double observed_order = NAN;        // log2 r at the chosen step
  double model_error = NAN;           // m, as given
  double reference_difference = NAN;  // m, the chosen run against the reference
  double error = NAN;                 // m, max(model_error + step_error, reference_difference)
  double cpu_s = 0;                   // s, the chosen step's run
  double rtol = 1e-6, atol = 1e-8;    // Newton's tolerance in the runs (docs/stepper_choice.md)
  std::string why;                    // one sentence
  std::vector<StepProbe> probes;
  bool interrupted = false;                  // a stop request ended a probe (why says which)
  std::optional<RunResult> interrupted_run;  // that run
};
FixedStepChoice choose_fixed_step(const Scene& scene, double tol, double model_error,
                                  const RunResult& reference, double cpu_to_beat,
                                  const SimulateOptions& options);
// Why the scene refuses stepper (its check's message), or empty when it takes it: the scene
// reader's own validation of the scene with that stepper, so that auto offers a stepper exactly
// where a user could ask for it (generalized-alpha under a prescribed motion, today).
std::string stepper_refusal(const Scene& scene, Stepper stepper);
nlohmann::json fixed_step_record(const FixedStepChoice& choice);

// `--method auto --tol X` (issue 25 part 5; docs/stepper_choice.md "--method auto"): the cheapest
// modal model within X m of the answer, with its method, mode set, stretch treatment and stepper.
//
// The answer is the nonlinear model (it converges to the FE as modes are added) at its richest
// set, 6x10, run at a fine fixed step; its own error is estimated, not assumed 0: half its
// difference from the half set 3x5 (the mode counts converge algebraically, so the next richer set
// is about as far from the answer as the set itself: measured, its difference underestimated the
// error vs the FE up to 5 times), plus its step's Richardson estimate (the same set at twice the
// step). A candidate's error estimate is its run's largest difference from that reference (tip
// deflection and left-end trajectory) plus the reference's own error: the triangle inequality, so
// a run is claimed within X only as far as the reference is known. Where the reference's own
// error alone exceeds X, nothing can be shown within X, and why says so.
//
// The candidates, cheapest first: for each method (present, present-sym, consistent, nonlinear,
// by kernel cost), mode sets from the smallest, each moving to the neighbour (one more stretch or
// bending mode) closer to the reference, run at a search step; the first set within X is then run
// at longer steps (2, 4, ... times, up to 40 ms) while it stays within X. A method's search stops
// when its error stops falling (its floor), at the mode caps, or when its run, even at the
// longest step, could not cost less than the cheapest candidate within X so far. Every run is
// kept once (by method, set and step): the nonlinear candidates reuse the reference's runs, and the
// chosen candidate's run is the command's run (not run again). Without generalized-alpha (the
// scene refuses it, or a stepper or the condensed treatment is given) every run is the scene's
// stepper at its tolerance and there are no step ladders.
struct MethodCandidate {
  Method method = Method::nonlinear;
  int stretch = 0, bending = 0;
  StretchTreatment treatment = StretchTreatment::dynamic;
  Stepper stepper = Stepper::automatic;  // the stepper its run used (resolved)
  bool ok = false;                       // the run reached the end
  bool modes_converged = false;          // this set is where its method's search reached X
  double error = NAN;                    // m, estimated against the reference (NaN: not estimated)
  double reference_difference = NAN;     // m, the run's largest difference from the reference
  double reference_tip = NAN, reference_trajectory = NAN;  // m, its two parts
  double cpu_s = 0;
  double t_reached = 0, wall_s = 0;  // its run's
  std::string note;           // why not estimated, or a failure, or the search's stop
  double step = 0;            // s: generalized-alpha's fixed step (0: none)
  nlohmann::json fixed_step;  // generalized-alpha's: how the step was reached
};
struct MethodSelection {
  double tol = 0;
  int reference_stretch = 0, reference_bending = 0;
  int lower_stretch = 0, lower_bending = 0;  // the half set the reference's error is taken from
  bool reference_checked = false;            // the reference's own error is estimated
  double reference_error = NAN;              // m: its estimate (modes plus step)
  double reference_mode_error = NAN, reference_step_error = NAN;  // m: its two parts
  double reference_step = 0;   // s: the reference runs' fixed step (0: the scene's stepper)
  double reference_cpu_s = 0;  // s: the reference's runs
  std::string reference_why;
  std::vector<MethodCandidate> candidates;
  int chosen = -1;      // index into candidates, -1: none ran
  bool within = false;  // the chosen candidate's estimate is within tol
  std::string why;
  StepperChoice stepper{Stepper::automatic, ""};
  double rtol = 0;
  double step = 0;   // s: the chosen generalized-alpha candidate's fixed step (0: none)
  double cpu_s = 0;  // s: the selection's own CPU time, every run it made (not the chosen run's)
  // After a stop request: the result (as ModeSelection's), the run the request stopped and the run
  // kept (method, set, role "reference" or "candidate", stepper, step_s, t_reached, ran_to_end; the
  // kept one's "stopped": whether it is the stopped run). --modes auto keeps a run of its one method:
  // the stopped run, or when that was the reference's of another method, its method's last trial.
  std::optional<RunResult> interrupted_run;
  nlohmann::json stopped_run, kept_run;
  // The chosen candidate's run, made with the caller's options (progress aside): the command's
  // run, so that it is not made twice.
  std::optional<RunResult> chosen_run;
};
// Sets the scene's method, modes, treatment (unless !choose_treatment) and stepper (unless
// !choose_stepper) to the choice; after a stop request, to the interrupted run's model.
MethodSelection select_method(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                              bool choose_stepper);
// select_method among the given methods only, each searched in the order given: --modes auto's, with
// the scene's one method. The reference and its estimated error are the same.
MethodSelection select_method_among(Scene& scene, double tol, const SimulateOptions& options,
                                    bool choose_treatment, bool choose_stepper,
                                    const std::vector<Method>& methods);
nlohmann::json method_selection_record(const MethodSelection& selection);

// `--modes auto --tol X` (Python modes="auto"): the cheapest mode set of the scene's method, with
// its stretch treatment and stepper, whose estimated error is within X (docs/stepper_choice.md
// "--modes auto against the estimated-error reference"). The estimate is --method auto's: the run's
// largest difference from the nonlinear reference plus that reference's own estimated error
// (select_method_among with the one method: the same reference, walk, steps and choice). When no set
// is shown within X (the method's floor or the reference's is above it) the set with the smallest
// estimate is chosen and why says so. The stretch treatment: generalized-alpha's runs are dynamic
// (it steps over the stretch modes); without it (a stepper given, or the scene refuses it), the
// condensed run of the chosen set replaces the dynamic one when it is cheaper and the chosen set's
// estimate plus the treatments' difference is still within X.
struct ModeSelection {
  double tol = 0;  // m
  // The chosen set; converged: its estimate is within tol; trials and comparisons: every run.
  ModeChoice modes;
  bool treatment_chosen = false;  // false: the scene's (given) treatment was kept
  TreatmentChoice treatment;
  StepperChoice stepper{Stepper::automatic, ""};
  double rtol = 0;  // the stepper's
  // Kept for choose_fixed_step's record: not made by the search since it runs fixed steps itself.
  bool fixed_step_tried = false;
  FixedStepChoice fixed_step;
  // The estimate: the reference, every candidate, the choice (select_method_among's).
  std::optional<MethodSelection> estimate;
  double cpu_s = 0;  // s: the selection's own CPU time, every run it made
  // A stop request during the search or the treatment comparison: the run it ended, with its
  // history so far (failure "interrupted"), to be written instead of a final run; the scene is
  // set to that run's model. stopped_run, kept_run: as MethodSelection's, for the condensed run
  // (role "condensed"; null when the search's were stopped: the estimate's say).
  std::optional<RunResult> interrupted_run;
  nlohmann::json stopped_run, kept_run;
  // The chosen run, made with the caller's options (progress aside): the command's run.
  std::optional<RunResult> chosen_run;
};
ModeSelection select_modes(Scene& scene, double tol, const SimulateOptions& options, bool choose_treatment,
                           bool choose_stepper);
// select_modes' stretch treatment without generalized-alpha (a stepper given, or the scene refuses
// it), for the chosen candidate whose run is sel.chosen_run (scene: its model): the set's condensed
// run replaces the dynamic one (sel.chosen_run, scene.stretch_treatment) when it took less CPU and
// chosen.error plus the two runs' largest difference (the triangle inequality) is within tol. Not
// compared without stretch modes, without the run, or when chosen.error leaves none of tol;
// sel.treatment says what was compared, the figures and why.
void choose_condensed_treatment(Scene& scene, double tol, const SimulateOptions& options,
                                const MethodCandidate& chosen, ModeSelection& sel);
// summary.json's "mode_selection": what was chosen, why, every comparison and every run, the
// reference and its estimated error, every candidate's estimate, and whether the choice is shown
// within tol.
nlohmann::json mode_selection_record(const ModeSelection& selection);

}  // namespace flexkane
