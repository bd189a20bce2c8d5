// What flexkane's own implicit GSL step types share (sdirk.cpp, generalized_alpha.cpp): the error
// weights of GSL's control for their Newton iterations, and a fresh Jacobian into their state.
#pragma once

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

namespace flexkane::implicit_step {

// The weight of each of the n components: 1 / GSL's control's error level (eps_abs + eps_rel (a_y
// |y| + a_dydt h |y'|)); dydt may be null (y' taken as 0).
template <class State>
void set_weights(State& s, int n, double h, const double* y, const double* dydt) {
  for (int i = 0; i < n; ++i) {
    double level = 1;
    if (s.driver && s.driver->c)
      gsl_odeiv2_control_errlevel(s.driver->c, y[i], dydt ? dydt[i] : 0.0, h, static_cast<std::size_t>(i), &level);
    s.weights[i] = level > 0 ? 1 / level : 1;
  }
}

// dF/dy at (t, y) into s.J (GSL's row-major layout), counted; the kept factorization is dropped.
// dF/dt into s.dfdt when time_derivative (else not asked for: flexkane's systems then skip its
// evaluations, OdeSystem::jacobian).
template <class State>
int update_jacobian(State& s, double t, const double* y, const gsl_odeiv2_system* sys,
                    bool time_derivative = true) {
  if (!sys->jacobian) return GSL_EFAULT;
  const int status = GSL_ODEIV_JA_EVAL(sys, t, y, s.J.data(), time_derivative ? s.dfdt.data() : nullptr);
  if (status != GSL_SUCCESS) return status;
  ++s.counters.jacobians;
  s.have_jacobian = s.fresh_jacobian = true;
  s.have_lu = false;
  return GSL_SUCCESS;
}

}  // namespace flexkane::implicit_step
