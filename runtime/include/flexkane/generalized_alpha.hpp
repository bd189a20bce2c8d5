// The generalized-alpha method for the modal models, in the form the FE reference uses (Arnold &
// Bruls 2007, "Convergence of the generalized-alpha scheme for constrained mechanical systems",
// Multibody Syst. Dyn. 18; Chung & Hulbert 1993 parameters from rho_infinity), with the planar
// rigid coordinates updated on SE(2) (Bruls & Cardona 2010, "On the use of Lie group time
// integrators in multibody dynamics", J. Comput. Nonlinear Dyn. 5): per step
//
//   q_{n+1} = q_n o exp(h dq_n),  dq_n = u_n + h (1/2 - beta) a_n + h beta a_{n+1},
//   u_{n+1} = u_n + h (1 - gamma) a_n + h gamma a_{n+1},
//   (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) udot_{n+1} + alpha_f udot_n,
//   udot_{n+1} = M(q_{n+1})^-1 f(t_{n+1}, q_{n+1}, u_{n+1}),
//
// n unknowns udot_{n+1} solved by modified Newton on r = udot - F_u(q, u) with the kept iteration
// matrix S = I - h gamma' dF_u/du - h^2 beta' dF_u/dq W(q) (gamma' = gamma (1 - alpha_f) /
// (1 - alpha_m), beta' likewise; W = dqdot/du; the tangent of exp taken as the identity), built
// from the system's Jacobian dF/dy (the generated kernels' for ModalSystem), factorized and kept
// across iterations and steps while the iteration converges; refactorized (same Jacobian) when h
// moves by more than 20 %, and the Jacobian evaluated again when an iteration with the kept one
// fails or contracts slowly (theta above 0.05 and twice its rate when fresh). Each iteration is
// one evaluation of F (M and f from mass_forcing, M's solve) and one triangular solve; on a
// system with a mass form (OdeSystem::has_mass_form: ModalSystem's symmetric sets) the residual is
// M_c^-1 (f - M(q) udot) instead, with M_c factorized at the step's first iterate and kept for its
// other iterations (docs/stepper_choice.md "Newton's residual in mass form"). The
// predictor extrapolates udot from the last two steps; the iteration stops when its estimated
// error is 5 % of the step's error estimate, or of the tolerance where that is larger (RADAU5's
// and CVODE's tie to the error test), and may stop after one iteration on the contraction rate
// carried from the latest steps. The local error estimate (for the adaptive mode) compares the step with the
// one that the same end accelerations give under third-order quadrature: for q, u_n h + h^2/6
// (2 udot_n + udot_{n+1}) (Zienkiewicz & Xie 1991, "A simple error estimator and adaptive time
// stepping procedure for dynamic analysis", Earthquake Eng. Struct. Dyn. 20, whose estimate
// h^2 (beta - 1/6)(udot_{n+1} - udot_n) it is for Newmark), for u the trapezoidal rule
// (docs/stepper_choice.md "generalized-alpha").
//
// A GSL odeiv2 step type, so that GSL's control, the driver's breakpoints and dense output serve
// it; the driver configures it (rho_infinity, the rows of the planar pose) and steps it with a
// fixed h when asked. The pseudo-acceleration a is kept between steps: a retry of a rejected
// step starts from the same a_n, a step from the last step's end continues it, anything else
// (the first step, after reset(): a load breakpoint) starts with a = udot.
#pragma once

#include <gsl/gsl_odeiv2.h>

#include "flexkane/ode_system.hpp"

namespace flexkane {

// Generalized-alpha's coefficients in terms of rho_infinity (Chung & Hulbert 1993): second order,
// the high-frequency dissipation optimal for that spectral radius; the FE's scheme uses them too.
struct AlphaCoefficients {
  double am, af, gamma, beta;
  explicit AlphaCoefficients(double rho)
      : am((2 * rho - 1) / (rho + 1)),
        af(rho / (rho + 1)),
        gamma(0.5 + af - am),
        beta(0.25 * (gamma + 0.5) * (gamma + 0.5)) {}
};

const gsl_odeiv2_step_type* generalized_alpha_step_type();

// The integrated state's layout: y = [q (m), u (m), w (quadratures)], qdot = u on every row except,
// when pose >= 0, rows pose, pose + 1, pose + 2 = (x, y, theta) of the planar rigid body in N with
// u's rows the body-frame speeds (v1, v2, w3): xdot = cos(theta) v1 - sin(theta) v2, ydot =
// sin(theta) v1 + cos(theta) v2, thetadot = w3 (kernel_abi.h's kinematics). The quadrature rows w
// (a prescribed motion's drive work) have a derivative that depends on (t, q, u) only: they are
// integrated by the trapezoidal rule from the converged step.
struct GeneralizedAlphaOptions {
  double rho_infinity = 0.8;  // spectral radius at infinity, in [0, 1]
  int pose = -1;              // first row of (x, y, theta) in q, or -1 (every row qdot = u)
  int quadratures = 0;        // rows after [q, u]; the state has 2 m + quadratures rows
  // The system's mass form (OdeSystem::has_mass_form), or null: Newton's residual is then
  // M_c^-1 (f - M(q) udot) with M_c = M at the step's first iterate, factorized once a step, not
  // udot - F_u with M factorized at every evaluation. Only without quadratures.
  OdeSystem* mass_form = nullptr;
};
// Sets the options of a generalized-alpha step (no effect on another step type).
void configure_generalized_alpha(gsl_odeiv2_step* step, const GeneralizedAlphaOptions& options);

// What the stepper did (zero for another step type).
struct GeneralizedAlphaCounters {
  long steps = 0;              // solved by the stepper (evolve may still reject them)
  long jacobians = 0;          // evaluations of dF/dy
  long factorizations = 0;     // of the iteration matrix S
  long newton_iterations = 0;  // one F evaluation each
  long newton_failures = 0;    // step iterations that did not converge
  bool last_failed = false;    // the latest apply's iteration did not converge even with a fresh Jacobian
};
GeneralizedAlphaCounters generalized_alpha_counters(const gsl_odeiv2_step* step);

}  // namespace flexkane
