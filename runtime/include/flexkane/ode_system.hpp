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

#include <string>
#include <vector>

namespace flexkane {

// Why an evaluation or a run failed (docs/spec.md: failure criteria); kind is empty while all is well.
struct Failure {
  // singular_mass | not_finite | out_of_domain | kernel_failed (a kernel's status, kernels.hpp) |
  // step_floor | step_budget | gsl
  std::string kind;
  std::string reason;
  double t = 0;  // s
  bool failed() const { return !kind.empty(); }
};

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;

  // Length of the integrated state y.
  virtual int dimension() const = 0;
  // y' = F(t, y). Returns 0, or -1 after recording a Failure (never throws: it is called from
  // GSL's C callbacks).
  virtual int rhs(double t, const double* y, double* dydt) = 0;
  // dF/dy (row-major, as GSL wants) and dF/dt. Returns 0 or -1 like rhs.
  virtual int jacobian(double t, const double* y, double* dfdy, double* dfdt) = 0;

  // F(t, y) for output (dense output, checks): like rhs, but it leaves what the integration
  // carries from one evaluation to the next (warm starts, kept matrices) as it was, so that the
  // trajectory does not depend on where or how often it is sampled.
  virtual int rhs_for_output(double t, const double* y, double* dydt) { return rhs(t, y, dydt); }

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
