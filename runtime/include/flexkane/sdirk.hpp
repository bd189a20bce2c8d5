// An L-stable implicit stepper for the modal models, as a GSL odeiv2 step type so that the
// driver's control, evolve, breakpoints and dense output serve it unchanged: SDIRK of order 4
// (Hairer & Wanner II, Table IV.6.5; five stages, gamma = 1/4, stiffly accurate) with its
// embedded order-3 error estimate, filtered by the iteration matrix. Each stage is solved by
// modified Newton with the system's Jacobian (OdeSystem::jacobian: the generated kernels'); the
// factorized iteration matrix I - h gamma J is kept across stages and steps while the iteration
// converges, refactorized when h gamma moves by more than 20 %, and J is re-evaluated only when
// an iteration with the kept one fails (docs/stepper_choice.md).
#pragma once

#include <gsl/gsl_odeiv2.h>

namespace flexkane {

const gsl_odeiv2_step_type* sdirk4_step_type();

// What the stepper did (zero for another step type).
struct SdirkCounters {
  long steps = 0;              // accepted by the stepper (evolve may still reject them)
  long jacobians = 0;          // evaluations of dF/dy
  long factorizations = 0;     // of I - h gamma J
  long newton_iterations = 0;  // one F evaluation each
  long newton_failures = 0;    // stage iterations that did not converge
};
SdirkCounters sdirk_counters(const gsl_odeiv2_step* step);

}  // namespace flexkane
