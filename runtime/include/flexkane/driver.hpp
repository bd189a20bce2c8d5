// The second layer of the integration path (after GSL odeiv2's step, control and evolve): the
// stepper chosen for a scene and a driver that takes accepted steps of an OdeSystem, says why it
// stopped, and interpolates inside its latest step (dense output). GSL's error handler is off;
// every status is mapped to a Failure.
#pragma once

#include <gsl/gsl_odeiv2.h>

#include <memory>
#include <string>
#include <vector>

#include "flexkane/ode_system.hpp"

#include "flexkane/choices.hpp"

namespace flexkane {

// Turns GSL's abort-on-error handler off, once per process (every status is mapped instead).
void gsl_errors_off();

// GSL's step type of a stepper; null for Stepper::automatic (resolve it with default_stepper).
const gsl_odeiv2_step_type* gsl_step_type(Stepper stepper);

// The stepper a scene gets when it asks for "auto" (the default): per tolerance and stretch
// treatment, the fastest on the measured work-precision fronts of the four paper scenes
// (docs/stepper_choice.md, scripts/stepper_fronts.py). `why` says so in one sentence.
struct StepperChoice {
  Stepper stepper;
  std::string why;
};
StepperChoice default_stepper(double rtol, StretchTreatment stretch_treatment);

// What the driver needs from the scene's [integrator] table.
struct StepLimits {
  double rtol = 1e-8, atol = 1e-10;  // local error control on y (GSL's control_y)
  double first_step = 1e-4;          // s
  double step_floor = 1e-12;         // s: a step forced below this is a failure
  long step_budget = 5'000'000;      // accepted steps
  // generalized-alpha only (generalized_alpha.hpp): a fixed step (s; 0: the step follows the
  // error estimate) and the spectral radius at infinity.
  double fixed_step = 0;
  double rho_infinity = 0.8;
};

// How a state inside an accepted step is found (dense output). GSL's steppers have no continuous
// extension of their own, so it is built from what the driver has: y and y' at the step's ends
// (evolve keeps both), at the previous step's start, and, for `extended`, y' evaluated inside
// the step.
enum class Interpolation {
  automatic,  // the measured choice per stepper (interpolation_for)
  cubic,      // Hermite from y and y' at the step's ends: error O(h^4)
  quintic,    // Hermite from y and y' at the step's ends and at the previous step's start (when
              // it lies in the same smooth stretch of the loads; else cubic): error O(h^6), no
              // evaluations beyond the stepper's own
  extended,   // the quintic (or cubic) refined by y' = F evaluated at 1/3 and 2/3 of the step,
              // twice (degree 7, or 5): four more evaluations for each step that holds samples,
              // for high-order steppers whose long steps the quintic does not resolve
  none        // no interpolation: the steps stop at every sample (bsimp, whose extrapolation
              // steps are too long for any of the above; and for comparisons)
};
std::string to_string(Interpolation interpolation);
// The interpolation `automatic` means for a stepper (by GSL's name of its step type).
Interpolation interpolation_for(const std::string& stepper);

class Driver {
 public:
  // Starts at (t0, y0); throws EnvironmentError when GSL cannot allocate.
  // A detached driver evaluates with rhs_for_output: it leaves the integration state of a system
  // another driver integrates as it was (for checks).
  Driver(OdeSystem& system, const gsl_odeiv2_step_type* type, const StepLimits& limits,
         std::vector<double> y0, double t0 = 0, Interpolation interpolation = Interpolation::automatic,
         bool detached = false);
  ~Driver();
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  // Takes one accepted step toward t_stop, never past it. Returns what ends the run, if
  // anything: every step down to rounding met a failed evaluation, the step fell below the
  // floor (by the failed evaluation's criterion when one forced it there), the state is not
  // finite, or the step budget is spent. An empty Failure: the step was accepted.
  Failure step(double t_stop);

  // Dense output: the integrated state at t in [t_start(), t()] of the latest accepted step,
  // written to y (dimension() values). Never fails: when an evaluation `extended` needs fails, it
  // keeps the interpolant it had (quintic or cubic) for this step.
  void interpolate(double t, double* y);

  double t() const { return t_; }                      // s, the time the integration has reached
  const std::vector<double>& y() const { return y_; }  // the integrated state there
  double t_start() const { return t0_; }               // s, the start of the latest accepted step
  const std::vector<double>& y_start() const { return y0_; }
  // The latest accepted, finite state and its time (the state at t() may not be, after a failure).
  double t_accepted() const { return t_accepted_; }
  const std::vector<double>& y_accepted() const { return y_accepted_; }
  long steps() const { return steps_; }
  Interpolation interpolation() const { return interpolation_; }
  std::string stepper_name() const;  // GSL's name of the step type
  const gsl_odeiv2_step* gsl_step() const;  // the step (its type's counters: sdirk.hpp, generalized_alpha.hpp)
  // Evaluations of F made for the interpolation only (extended).
  long interpolation_evaluations() const { return interpolation_evals_; }
  OdeSystem& system() { return system_; }

 private:
  struct Gsl;

  OdeSystem& system_;
  StepLimits limits_;
  Interpolation interpolation_;
  std::unique_ptr<Gsl> gsl_;
  std::vector<double> y_, y_accepted_;
  double t_ = 0, t_accepted_ = 0, step_size_ = 0;
  long steps_ = 0, interpolation_evals_ = 0;
  int apply(double t_stop);  // one step's GSL status (step's steps)
  // extended: fits the step's polynomial (coefficients_, in theta = (t - t0_) / h) once.
  void fit_extended();
  // The latest accepted step [t0_, t_] (states and derivatives at both ends) and the one before
  // it [tp_, t0_] (its start), when it lies in the same smooth stretch (have_previous_).
  double t0_ = 0, tp_ = 0;
  std::vector<double> y0_, f0_, f1_, yp_, fp_;
  bool have_previous_ = false, ended_at_stop_ = true;
  bool fitted_ = false;               // coefficients_ hold this step's extended polynomial
  std::vector<double> coefficients_;  // [k][i]: theta^k coefficient of component i
  int degree_ = 0;
};

}  // namespace flexkane
