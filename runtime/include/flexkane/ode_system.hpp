// The first layer of the integration path (after GSL odeiv2's "system"): what a stepper
// integrates, y' = F(t, y), and the model state behind the integrated one.
//
//   OdeSystem (this file) -> stepper choice and Driver (driver.hpp: steps, dense output,
//   failure policy) -> simulate_modal (simulate.hpp: sampling, recording, the summary).
//
// ModalSystem integrates the whole modal state [q, u]; CondensedStretch integrates it without
// the stretch modes, which it solves for at every evaluation; PrescribedSystem
// (prescribed_system.hpp) integrates the elastic rows under a prescribed rigid motion. Each is an
// OdeSystem over a ModalSystem.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "flexkane/choices.hpp"

namespace flexkane {

// What ended a run, or failed an evaluation (docs/spec.md: failure criteria). Named (by the table
// below) only for output: RunResult::failure, summary.json, messages.
enum class FailureKind {
  none,           // all is well
  singular_mass,  // M(q) singular, or the condensed stretch solve did not converge
  not_finite,     // a derivative or the state is not finite
  out_of_domain,  // a kernel returned FK_OUT_OF_DOMAIN (kernels.hpp)
  kernel_failed,  // a kernel returned any other non-FK_OK status
  step_floor,     // the step size fell below the floor
  step_budget,    // the step budget is spent
  gsl,            // any other GSL status
  diverged,       // a prescribed-motion run's tip deflection exceeds the beam's length
  newton,         // the FE's Newton iteration did not converge
  interrupted     // a stop request (SIGINT, SIGTERM)
};

template <>
struct ChoiceNames<FailureKind> {
  static constexpr std::array<std::pair<FailureKind, std::string_view>, 11> table{
      {{FailureKind::none, ""},
       {FailureKind::singular_mass, "singular_mass"},
       {FailureKind::not_finite, "not_finite"},
       {FailureKind::out_of_domain, "out_of_domain"},
       {FailureKind::kernel_failed, "kernel_failed"},
       {FailureKind::step_floor, "step_floor"},
       {FailureKind::step_budget, "step_budget"},
       {FailureKind::gsl, "gsl"},
       {FailureKind::diverged, "diverged"},
       {FailureKind::newton, "newton"},
       {FailureKind::interrupted, "interrupted"}}};
};

// Why an evaluation or a run failed; kind none while all is well.
struct Failure {
  FailureKind kind = FailureKind::none;
  std::string reason;
  double t = 0;  // s
  int signal = 0;  // kind interrupted: the stop request's signal (SIGINT, SIGTERM)
  bool failed() const { return kind != FailureKind::none; }
};

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;

  // Length of the integrated state y.
  virtual int dimension() const = 0;
  // y' = F(t, y). Returns 0, or -1 after recording a Failure (never throws: it is called from
  // GSL's C callbacks).
  virtual int rhs(double t, const double* y, double* dydt) = 0;
  // dF/dy (row-major, as GSL wants) and dF/dt; dfdt may be null (not asked for: its evaluations
  // are skipped). Returns 0 or -1 like rhs.
  virtual int jacobian(double t, const double* y, double* dfdy, double* dfdt) = 0;

  // F(t, y) for output (dense output, checks): like rhs, but it leaves what the integration
  // carries from one evaluation to the next (warm starts, kept matrices) as it was, so that the
  // trajectory does not depend on where or how often it is sampled.
  virtual int rhs_for_output(double t, const double* y, double* dydt) { return rhs(t, y, dydt); }

  // The layout for second-order steppers (generalized_alpha.hpp): -1 when y = [q, u, w] with qdot =
  // u on every row; k >= 0 when rows k, k + 1, k + 2 of q are the planar pose (x, y, theta) with
  // body-frame speeds (v1, v2, w3) in u and qdot = u elsewhere; -2 when y is not of that form.
  virtual int planar_pose_index() const { return -2; }
  // The rows w at the end of y whose derivative depends on t, q and u only (quadratures: a
  // prescribed motion's drive work), not on w.
  virtual int quadrature_rows() const { return 0; }

  // The mass form of the speed rows, for generalized-alpha's Newton (generalized_alpha.hpp): true
  // when y = [q, u] (no quadratures) and F's u rows are udot = M(q)^-1 f(t, q, u) with M and f
  // evaluated apart and M factorized apart, so that the iterations of a step can keep one
  // factorization of M instead of one at every evaluation.
  virtual bool has_mass_form() const { return false; }
  // r = M_c^-1 (f(t, q, u) - M(q) udot) at y = [q, u] (dimension() / 2 values of udot and r):
  // M_c = M(q) of this call when refactor (it is then checked as rhs checks it), else the M of
  // the latest call with refactor. Counted as an evaluation of F. Returns 0, or -1 after recording
  // a Failure (never throws), like rhs.
  virtual int mass_residual(double /*t*/, const double* /*y*/, const double* /*udot*/, bool /*refactor*/,
                            double* /*r*/) {
    return -1;
  }

  // Length of the model state: [q, u] of the kernels, in the ABI's order.
  virtual int model_dimension() const = 0;
  // The model state behind the integrated state y at t (model_dimension() values). Returns 0,
  // or -1 after recording a Failure (a condensed solve that did not converge, say).
  virtual int model_state(double t, const double* y, double* state) = 0;
  // The integrated state of a model state (the inverse of model_state where both are defined).
  virtual std::vector<double> integrated_state(const std::vector<double>& state) const = 0;

  // The latest failed evaluation since clear_failure (the one nearest the accepted state).
  virtual const Failure& failure() const = 0;
  virtual void clear_failure() = 0;
  virtual long rhs_evaluations() const = 0;
};

// dF/dy (row-major) and dF/dt of a system without an emitted Jacobian, by central differences of
// its right-hand side; work holds 4 dimension() values. F(y) is evaluated first (it warm-starts
// a system that solves for something, and fails early when y itself is bad). Returns 0, or -1
// when an evaluation failed (its Failure is recorded by the system).
int central_difference_jacobian(OdeSystem& system, double t, const double* y, double* dfdy, double* dfdt,
                                double* work);

}  // namespace flexkane
