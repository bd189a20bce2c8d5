// The implicit stepper sdirk4 (runtime/include/flexkane/sdirk.hpp; docs/stepper_choice.md):
// its order of convergence measured at fixed steps on problems with a known answer, its
// stiff decay (L-stability), and its modified Newton keeping the factorized matrix.
#include <gtest/gtest.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "flexkane/driver.hpp"
#include "flexkane/sdirk.hpp"

namespace {

// Prothero & Robinson's test equation y' = lambda (y - g(t)) + g'(t), g = sin t: the exact
// solution from y(0) = g(0) is g for every lambda; lambda = -1e4 makes it stiff, lambda = -1 not.
struct ProtheroRobinson {
  double lambda;
};
int pr_rhs(double t, const double y[], double f[], void* p) {
  const double lambda = static_cast<ProtheroRobinson*>(p)->lambda;
  f[0] = lambda * (y[0] - std::sin(t)) + std::cos(t);
  return GSL_SUCCESS;
}
int pr_jac(double t, const double*, double* J, double dfdt[], void* p) {
  const double lambda = static_cast<ProtheroRobinson*>(p)->lambda;
  J[0] = lambda;
  dfdt[0] = -lambda * std::cos(t) - std::sin(t);
  return GSL_SUCCESS;
}

// The harmonic oscillator x'' = -x: (x, v) = (cos t, -sin t).
int ho_rhs(double, const double y[], double f[], void*) {
  f[0] = y[1];
  f[1] = -y[0];
  return GSL_SUCCESS;
}
int ho_jac(double, const double*, double* J, double dfdt[], void*) {
  J[0] = 0, J[1] = 1, J[2] = -1, J[3] = 0;
  dfdt[0] = dfdt[1] = 0;
  return GSL_SUCCESS;
}

// Fixed steps of h from t = 0 to t_end (GSL's driver supplies the error weights for Newton:
// tolerances far below the steps' errors, so that the iteration error does not mix in).
std::vector<double> integrate_fixed(gsl_odeiv2_system sys, std::vector<double> y, double h, double t_end) {
  flexkane::gsl_errors_off();
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, flexkane::sdirk4_step_type(), h, 1e-14, 1e-14);
  const std::size_t n = y.size();
  std::vector<double> err(n), f0(n), f1(n);
  GSL_ODEIV_FN_EVAL(&sys, 0.0, y.data(), f0.data());
  const long steps = std::lround(t_end / h);
  for (long k = 0; k < steps; ++k) {
    const int status = gsl_odeiv2_step_apply(d->s, k * h, h, y.data(), err.data(), f0.data(), f1.data(), &sys);
    EXPECT_EQ(status, GSL_SUCCESS) << "step " << k;
    f0 = f1;
  }
  gsl_odeiv2_driver_free(d);
  return y;
}

// The slope of log(error) against log(h) between successive halvings.
std::vector<double> observed_orders(const std::vector<double>& errors) {
  std::vector<double> p;
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) p.push_back(std::log2(errors[i] / errors[i + 1]));
  return p;
}

// Order 4 on a non-stiff problem with a known answer: the error falls by 2^4 with every halving
// of h (measured: 3.9-4.0 on the oscillator over [0, 2 pi]).
TEST(Sdirk4, FourthOrderOnTheHarmonicOscillator) {
  std::vector<double> errors;
  for (double h : {0.2, 0.1, 0.05, 0.025}) {
    gsl_odeiv2_system sys{ho_rhs, ho_jac, 2, nullptr};
    const double t_end = 2 * M_PI;
    const std::vector<double> y = integrate_fixed(sys, {1.0, 0.0}, t_end / std::round(t_end / h), t_end);
    errors.push_back(std::hypot(y[0] - std::cos(t_end), y[1] + std::sin(t_end)));
  }
  for (double p : observed_orders(errors)) {
    std::printf("harmonic oscillator: observed order %.3f\n", p);
    EXPECT_GT(p, 3.7) << "errors " << errors[0] << " ... " << errors.back();
    EXPECT_LT(p, 4.4);
  }
}

// Order 4 on Prothero-Robinson with lambda = -1 (known answer sin t).
TEST(Sdirk4, FourthOrderOnProtheroRobinsonNonStiff) {
  ProtheroRobinson p{-1.0};
  std::vector<double> errors;
  for (double h : {0.1, 0.05, 0.025, 0.0125}) {
    gsl_odeiv2_system sys{pr_rhs, pr_jac, 1, &p};
    const std::vector<double> y = integrate_fixed(sys, {0.0}, h, 4.0);
    errors.push_back(std::abs(y[0] - std::sin(4.0)));
  }
  for (double o : observed_orders(errors)) {
    std::printf("Prothero-Robinson (lambda -1): observed order %.3f\n", o);
    EXPECT_GT(o, 3.7);
    EXPECT_LT(o, 4.4);
  }
}

// Stiff (lambda = -1e4, h lambda from -2000 to -250): L-stability and stiff accuracy keep the
// error at the stage order's level and far below the explicit stability limit h < 2.8e-4; an
// A-stable method that is not L-stable (the trapezoidal rule) would carry an undamped error.
TEST(Sdirk4, StiffProtheroRobinsonStaysOnTheSolution) {
  ProtheroRobinson p{-1e4};
  for (double h : {0.2, 0.1, 0.05, 0.025}) {
    gsl_odeiv2_system sys{pr_rhs, pr_jac, 1, &p};
    const std::vector<double> y = integrate_fixed(sys, {0.5}, h, 4.0);  // starts 0.5 off the solution
    EXPECT_LT(std::abs(y[0] - std::sin(4.0)), 1e-5) << "h " << h;
  }
}

// Modified Newton: over a run of constant steps the iteration matrix is factorized once and the
// Jacobian evaluated once (the problem is linear: every stage converges with them).
TEST(Sdirk4, KeepsTheFactorizedMatrixWhileItConverges) {
  gsl_odeiv2_system sys{ho_rhs, ho_jac, 2, nullptr};
  flexkane::gsl_errors_off();
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, flexkane::sdirk4_step_type(), 0.01, 1e-10, 1e-10);
  std::vector<double> y{1.0, 0.0}, err(2), f0{0.0, -1.0}, f1(2);
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(gsl_odeiv2_step_apply(d->s, k * 0.01, 0.01, y.data(), err.data(), f0.data(), f1.data(), &sys), GSL_SUCCESS);
    f0 = f1;
  }
  const flexkane::SdirkCounters c = flexkane::sdirk_counters(d->s);
  EXPECT_EQ(c.steps, 100);
  EXPECT_EQ(c.jacobians, 1);
  EXPECT_EQ(c.factorizations, 1);
  EXPECT_EQ(c.newton_failures, 0);
  gsl_odeiv2_driver_free(d);
}

}  // namespace
