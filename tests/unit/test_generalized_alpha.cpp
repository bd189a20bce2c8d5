// The generalized-alpha stepper of the modal models (runtime/include/flexkane/generalized_alpha.hpp;
// docs/stepper_choice.md "generalized-alpha"): its order of convergence measured at fixed steps
// on problems with a known answer (Arnold & Bruls 2007: second order in q and u for every
// rho_infinity; Bruls & Cardona 2010 for the SE(2) update), the decay of unresolved stiff
// components (spectral radius rho_infinity at h omega -> infinity, Chung & Hulbert 1993), the
// energy of a linear oscillator at rho_infinity = 1, its modified Newton keeping the factorized
// matrix (its predictor, its tolerance tied to the step's error, its Jacobian refresh), a state
// with a quadrature row and a time-dependent forcing (a prescribed motion's), its
// error-controlled step, the systems it refuses, and the start attitude's trig taken from the step
// before only when the step starts there.
#include <gsl/gsl_errno.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <vector>

#include "flexkane/driver.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/generalized_alpha.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "unit_scenes.hpp"

namespace {

using flexkane::Driver;
using flexkane::Failure;
using flexkane::StepLimits;

// A second-order system y = [q, u] from its accelerations udot = A(q, u) (and qdot = u, or the
// planar pose's kinematics when pose = 0), with a central-difference Jacobian.
class SecondOrder : public flexkane::OdeSystem {
 public:
  using Accelerations = std::function<void(const double* q, const double* u, double* udot)>;
  SecondOrder(int m, int pose, Accelerations a) : m_(m), pose_(pose), a_(std::move(a)) {}
  int dimension() const override { return 2 * m_; }
  int planar_pose_index() const override { return pose_; }
  int rhs(double, const double* y, double* f) override {
    ++evals_;
    for (int i = 0; i < m_; ++i) f[i] = y[m_ + i];
    if (pose_ == 0) {
      const double c = std::cos(y[2]), s = std::sin(y[2]);
      f[0] = c * y[m_] - s * y[m_ + 1];
      f[1] = s * y[m_] + c * y[m_ + 1];
    }
    a_(y, y + m_, f + m_);
    return 0;
  }
  int jacobian(double t, const double* y, double* J, double* dfdt) override {
    ++jacobians_;
    std::vector<double> work(4 * static_cast<std::size_t>(dimension()));
    return flexkane::central_difference_jacobian(*this, t, y, J, dfdt, work.data());
  }
  int model_dimension() const override { return 2 * m_; }
  int model_state(double, const double* y, double* state) override {
    std::copy(y, y + 2 * m_, state);
    return 0;
  }
  std::vector<double> integrated_state(const std::vector<double>& s) const override { return s; }
  const Failure& failure() const override { return failure_; }
  void clear_failure() override { failure_ = {}; }
  long rhs_evaluations() const override { return evals_; }
  long jacobians() const { return jacobians_; }

 private:
  int m_, pose_;
  Accelerations a_;
  Failure failure_;
  long evals_ = 0, jacobians_ = 0;
};

// Fixed steps of h (t_end / h whole) from y0, or error-controlled ones when h = 0; Newton's
// tolerance far below the steps' errors unless rtol is given.
std::vector<double> integrate(SecondOrder& sys, std::vector<double> y0, double t_end, double h, double rho,
                              double rtol = 1e-13, long* steps = nullptr,
                              flexkane::GeneralizedAlphaCounters* counters = nullptr) {
  StepLimits limits;
  limits.rtol = rtol;
  limits.atol = rtol;
  limits.fixed_step = h;
  limits.rho_infinity = rho;
  limits.first_step = h > 0 ? h : 1e-3;
  Driver d(sys, flexkane::generalized_alpha_step_type(), limits, std::move(y0));
  while (d.t() < t_end) {
    const Failure f = d.step(t_end);
    EXPECT_FALSE(f.failed()) << f.reason;
    if (f.failed()) break;
  }
  if (steps) *steps = d.steps();
  if (counters) *counters = flexkane::generalized_alpha_counters(d.gsl_step());
  return d.y();
}

std::vector<double> observed_orders(const std::vector<double>& errors) {
  std::vector<double> p;
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) p.push_back(std::log2(errors[i] / errors[i + 1]));
  return p;
}

void oscillator(const double* q, const double*, double* a) { a[0] = -q[0]; }

// Second order in q and u on x'' = -x, (x, v) = (cos t, -sin t), at every rho_infinity
// (Arnold & Bruls 2007, Theorem 1; the start a_0 = udot_0 perturbs only a, not the order of q, u).
TEST(GeneralizedAlpha, SecondOrderOnTheHarmonicOscillator) {
  const double t_end = 2 * M_PI;
  for (double rho : {0.0, 0.5, 0.8, 1.0}) {
    std::vector<double> errors;
    for (int steps : {50, 100, 200, 400}) {
      SecondOrder sys(1, -1, oscillator);
      const auto y = integrate(sys, {1.0, 0.0}, t_end, t_end / steps, rho);
      errors.push_back(std::hypot(y[0] - std::cos(t_end), y[1] + std::sin(t_end)));
    }
    for (double p : observed_orders(errors)) {
      EXPECT_GT(p, 1.9) << "rho_infinity " << rho;
      EXPECT_LT(p, 2.1) << "rho_infinity " << rho;
    }
  }
}

// A rigid body in free flight with constant spin (pose rows x, y, theta; body-frame speeds v1, v2,
// w): the centre moves on the straight line X0 + R(theta0) v0 t and theta = theta0 + w t, while the
// body-frame speeds turn, v' = w (v2, -v1). The SE(2) update is second order in the pose and the
// speeds (Bruls & Cardona 2010).
void free_flight(const double*, const double* u, double* a) {
  a[0] = u[2] * u[1];
  a[1] = -u[2] * u[0];
  a[2] = 0;
}
TEST(GeneralizedAlpha, SecondOrderOnSE2InFreeFlightWithSpin) {
  const double t_end = 2.0, w = 3.0, th0 = 0.3;
  const std::vector<double> y0 = {1.0, -2.0, th0, 0.7, 0.4, w};
  for (double rho : {0.5, 0.8}) {
    std::vector<double> errors;
    for (int steps : {40, 80, 160, 320}) {
      SecondOrder sys(3, 0, free_flight);
      const auto y = integrate(sys, y0, t_end, t_end / steps, rho);
      const double c = std::cos(th0), s = std::sin(th0);
      const double X = 1.0 + (c * 0.7 - s * 0.4) * t_end, Y = -2.0 + (s * 0.7 + c * 0.4) * t_end;
      const double v1 = std::cos(w * t_end) * 0.7 + std::sin(w * t_end) * 0.4;
      const double v2 = -std::sin(w * t_end) * 0.7 + std::cos(w * t_end) * 0.4;
      errors.push_back(std::max({std::hypot(y[0] - X, y[1] - Y), std::abs(y[2] - th0 - w * t_end),
                                 std::hypot(y[3] - v1, y[4] - v2)}));
    }
    for (double p : observed_orders(errors)) {
      EXPECT_GT(p, 1.9) << "rho_infinity " << rho;
      EXPECT_LT(p, 2.2) << "rho_infinity " << rho;
    }
  }
}

// An unresolved stiff component (x'' = -omega^2 x, h omega = 1e4) decays by rho_infinity a step
// for rho_infinity < 1: at h omega -> infinity the step's principal eigenvalues are the double root
// -rho_infinity (Chung & Hulbert 1993), so the amplitude goes like n rho^n and (A_2n / A_n)^(1/n)
// / 2^(1/n) is rho_infinity. At rho_infinity = 1 it keeps its energy (the average-acceleration
// rule conserves a linear oscillator's energy exactly; here to round-off at omega^2 = 1e12).
TEST(GeneralizedAlpha, UnresolvedStiffComponentsDecayAtRhoBelowOne) {
  const double omega = 1e6, h = 1e-2;
  auto amplitude_after = [&](double rho, int steps) {
    SecondOrder sys(1, -1, [&](const double* q, const double*, double* a) { a[0] = -omega * omega * q[0]; });
    const auto y = integrate(sys, {1.0, 0.0}, steps * h, h, rho);
    return std::sqrt(y[0] * y[0] + y[1] * y[1] / (omega * omega));
  };
  for (double rho : {0.5, 0.8}) {
    const int n = 20;
    const double factor = std::pow(amplitude_after(rho, 2 * n) / amplitude_after(rho, n) / 2, 1.0 / n);
    EXPECT_NEAR(factor, rho, 0.02 * rho) << "rho_infinity " << rho;
  }
  EXPECT_LT(amplitude_after(0.0, 10), 1e-12);
  EXPECT_NEAR(amplitude_after(1.0, 60), 1.0, 1e-8);
}

// Modified Newton keeps its factorized matrix: a nonlinear pendulum x'' = -sin x over 2 000 fixed
// steps evaluates its Jacobian and factorizes a handful of times, and takes one to three F
// evaluations a step.
TEST(GeneralizedAlpha, ModifiedNewtonKeepsTheFactorizedMatrix) {
  SecondOrder sys(1, -1, [](const double* q, const double*, double* a) { a[0] = -std::sin(q[0]); });
  long steps = 0;
  flexkane::GeneralizedAlphaCounters c;
  integrate(sys, {1.0, 0.0}, 20.0, 0.01, 0.8, 1e-10, &steps, &c);
  EXPECT_EQ(steps, 2000);
  EXPECT_LE(c.jacobians, 3);
  EXPECT_LE(c.factorizations, 3);
  EXPECT_EQ(sys.jacobians(), c.jacobians);
  EXPECT_LE(c.newton_iterations, 3 * steps);
  EXPECT_EQ(c.newton_failures, 0);
}

// The scheme's own solution on x'' = g(x) (the step equations solved by full Newton to
// round-off; a_0 = udot_0 as the stepper starts): (x, v) after the steps.
std::vector<double> exactly_solved_scheme(const std::function<double(double)>& g,
                                          const std::function<double(double)>& dg, double x, double v,
                                          double h, int steps, double rho) {
  const flexkane::AlphaCoefficients c(rho);
  double udot = g(x), a = udot;
  for (int n = 0; n < steps; ++n) {
    double X = udot, a1 = 0, x1 = 0;
    for (int k = 0; k < 50; ++k) {
      a1 = ((1 - c.af) * X + c.af * udot - c.am * a) / (1 - c.am);
      x1 = x + h * v + h * h * ((0.5 - c.beta) * a + c.beta * a1);
      const double r = X - g(x1);
      X -= r / (1 - dg(x1) * h * h * c.beta * (1 - c.af) / (1 - c.am));
      if (std::abs(r) <= 1e-15 * (1 + std::abs(X))) break;
    }
    a1 = ((1 - c.af) * X + c.af * udot - c.am * a) / (1 - c.am);
    x = x + h * v + h * h * ((0.5 - c.beta) * a + c.beta * a1);
    v = v + h * ((1 - c.gamma) * a + c.gamma * a1);
    a = a1;
    udot = X;
  }
  return {x, v};
}

// Newton's tolerance at a fixed step is tied to the step's own error estimate (kKappa = 0.05 of
// it; docs/stepper_choice.md "generalized-alpha"): on a pendulum x'' = -25 sin x swinging to
// 2 rad at the sweep's rtol 1e-6 (far below these steps' truncation error), the stepper stays
// within 2 kKappa of the truncation error of the exactly solved scheme, and converges with
// order 2 (against the exactly solved scheme at 16 times the finest step).
TEST(GeneralizedAlpha, NewtonToleranceTiedToTheStepErrorKeepsOrderTwo) {
  auto g = [](double x) { return -25 * std::sin(x); };
  auto dg = [](double x) { return -25 * std::cos(x); };
  const double t_end = 4.0;
  const auto reference = exactly_solved_scheme(g, dg, 2.0, 0.0, t_end / 6400, 6400, 0.8);
  std::vector<double> errors;
  for (int steps : {50, 100, 200, 400}) {
    SecondOrder sys(1, -1, [&](const double* q, const double*, double* a) { a[0] = g(q[0]); });
    const auto y = integrate(sys, {2.0, 0.0}, t_end, t_end / steps, 0.8, 1e-6);
    const auto exact = exactly_solved_scheme(g, dg, 2.0, 0.0, t_end / steps, steps, 0.8);
    const double truncation = std::hypot(exact[0] - reference[0], exact[1] - reference[1]);
    EXPECT_LT(std::hypot(y[0] - exact[0], y[1] - exact[1]), 0.1 * truncation) << steps << " steps";
    errors.push_back(std::hypot(y[0] - reference[0], y[1] - reference[1]));
  }
  for (double p : observed_orders(errors)) {
    EXPECT_GT(p, 1.9);
    EXPECT_LT(p, 2.2);
  }
}

// The predictor (udot extrapolated from the last three steps), the tolerance tied to the step's
// error and the contraction rate carried from step to step: on a smooth nonlinear motion
// (pendulum x'' = -sin x, 1 rad) at 20 ms steps and rtol 1e-6, about one F evaluation a step
// (measured 1 002 for 1 000 steps; 1 917 with the start's acceleration as the predictor).
TEST(GeneralizedAlpha, TwoEvaluationsAStepOnASmoothMotion) {
  SecondOrder sys(1, -1, [](const double* q, const double*, double* a) { a[0] = -std::sin(q[0]); });
  long steps = 0;
  flexkane::GeneralizedAlphaCounters c;
  integrate(sys, {1.0, 0.0}, 20.0, 0.02, 0.8, 1e-6, &steps, &c);
  EXPECT_EQ(steps, 1000);
  EXPECT_LE(c.newton_iterations, 1.5 * steps);
}

// The predictor is the parabola through the last three steps' udot: where udot is a quadratic in
// t (x'' = 1 + 2 c + 3 c^2 with a clock c'' = 0, c = t, which generalized-alpha integrates
// exactly), it is udot_{n+1} itself, and from the third step on every step converges at its
// first residual (the residual at round-off). The line through the last two (the predictor
// before) left a correction every step: 401 evaluations for 200 steps.
TEST(GeneralizedAlpha, ThePredictorIsExactForAQuadraticAccelerationHistory) {
  for (double h : {0.01, 0.05}) {
    SecondOrder sys(2, -1, [](const double* q, const double*, double* a) {
      a[0] = 1 + 2 * q[1] + 3 * q[1] * q[1];
      a[1] = 0;
    });
    long steps = 0;
    flexkane::GeneralizedAlphaCounters c;
    const auto y = integrate(sys, {0.0, 0.0, 0.0, 1.0}, 2.0, h, 0.8, 1e-10, &steps, &c);
    EXPECT_NEAR(y[1], 2.0, 1e-12);  // the clock
    // The start's evaluation, two iterations at each of the first two steps, one at each other.
    EXPECT_LE(c.newton_iterations, steps + 3) << "h = " << h;
    EXPECT_EQ(c.newton_failures, 0);
  }
}

// The Jacobian is evaluated again when the kept one's contraction slows (a stiff pendulum x'' =
// -100 sin x that turns over at 50 ms steps, h omega = 0.5, so dF/dq = -100 cos x changes sign
// within a few steps; the Jacobian of the start alone would serve, more slowly): again, but at
// a small fraction of the steps.
TEST(GeneralizedAlpha, SlowContractionRefreshesTheJacobian) {
  SecondOrder sys(1, -1, [](const double* q, const double*, double* a) { a[0] = -100 * std::sin(q[0]); });
  long steps = 0;
  flexkane::GeneralizedAlphaCounters c;
  integrate(sys, {0.0, 25.0}, 5.0, 0.05, 0.8, 1e-6, &steps, &c);
  EXPECT_EQ(steps, 100);
  EXPECT_GE(c.jacobians, 2);
  EXPECT_LE(c.jacobians, steps / 10);
  EXPECT_EQ(c.newton_failures, 0);
}

// The error-controlled step (h = 0): the error against the fixed-step limit falls with the
// tolerance and the steps grow roughly like rtol^(-1/3) (an O(h^3) local estimate).
TEST(GeneralizedAlpha, TheAdaptiveStepFollowsTheTolerance) {
  const double t_end = 2 * M_PI;
  std::vector<double> errors;
  std::vector<long> steps;
  for (double rtol : {1e-4, 1e-6, 1e-8}) {
    SecondOrder sys(1, -1, oscillator);
    long k = 0;
    const auto y = integrate(sys, {1.0, 0.0}, t_end, 0.0, 0.8, rtol, &k);
    errors.push_back(std::hypot(y[0] - std::cos(t_end), y[1] + std::sin(t_end)));
    steps.push_back(k);
  }
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    EXPECT_LT(errors[i + 1], errors[i] / 10) << "rtol step " << i;
    EXPECT_GT(steps[i + 1], 2 * steps[i]) << "rtol step " << i;
    EXPECT_LT(steps[i + 1], 10 * steps[i]) << "rtol step " << i;
  }
}

// A second-order state with a quadrature row and a time-dependent forcing, as a prescribed
// motion's (prescribed_system.hpp: the elastic rows under a given rigid motion, the drive's work
// W' = P(t, q, u)): x'' = -x + sin 2t, W' = x v, from x = 1, v = 0: x = cos t + (2/3) sin t -
// (1/3) sin 2t and W = (x^2 - 1) / 2 (Arnold & Bruls 2007: second order with the forcing at
// t_{n+1}; the trapezoidal rule for W, second order too).
class ForcedWithWork : public SecondOrder {
 public:
  ForcedWithWork() : SecondOrder(1, -1, oscillator) {}
  int dimension() const override { return 3; }
  int planar_pose_index() const override { return -1; }
  int quadrature_rows() const override { return 1; }
  int rhs(double t, const double* y, double* f) override {
    f[0] = y[1];
    f[1] = -y[0] + std::sin(2 * t);
    f[2] = y[0] * y[1];
    return 0;
  }
  int model_dimension() const override { return 3; }
  int model_state(double, const double* y, double* state) override {
    std::copy(y, y + 3, state);
    return 0;
  }
};
TEST(GeneralizedAlpha, SecondOrderWithAQuadratureAndATimeDependentForcing) {
  for (double rho : {0.5, 0.8}) {
    std::vector<double> errors, work_errors;  // the largest at t = 1, 2, ..., 5
    for (double h : {0.05, 0.025, 0.0125, 0.00625}) {
      double e = 0, e_work = 0;
      for (int t_end = 1; t_end <= 5; ++t_end) {
        const double x = std::cos(t_end) + 2.0 / 3 * std::sin(t_end) - std::sin(2.0 * t_end) / 3;
        const double v = -std::sin(t_end) + 2.0 / 3 * std::cos(t_end) - 2 * std::cos(2.0 * t_end) / 3;
        ForcedWithWork sys;
        const auto y = integrate(sys, {1.0, 0.0, 0.0}, t_end, h, rho);
        e = std::max(e, std::hypot(y[0] - x, y[1] - v));
        e_work = std::max(e_work, std::abs(y[2] - (x * x - 1) / 2));
      }
      errors.push_back(e);
      work_errors.push_back(e_work);
    }
    for (const auto& e : {errors, work_errors})
      for (double p : observed_orders(e)) {
        EXPECT_GT(p, 1.9) << "rho_infinity " << rho;
        EXPECT_LT(p, 2.2) << "rho_infinity " << rho;
      }
  }
}

// A state that is not [q, u] of second order (with quadratures) is refused before any step.
class FirstOrder : public SecondOrder {
 public:
  FirstOrder() : SecondOrder(1, -1, oscillator) {}
  int planar_pose_index() const override { return -2; }
};
// udot = A q + B u with its exact Jacobian [0 I; A B] (so that one Newton correction with the
// kept matrix solves a step to rounding).
class Linear : public SecondOrder {
 public:
  Linear(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B)
      : SecondOrder(static_cast<int>(A.rows()), -1,
                    [A, B](const double* q, const double* u, double* a) {
                      const auto m = A.rows();
                      Eigen::Map<Eigen::VectorXd>(a, m) = A * Eigen::Map<const Eigen::VectorXd>(q, m) +
                                                          B * Eigen::Map<const Eigen::VectorXd>(u, m);
                    }),
        A_(A),
        B_(B) {}
  int jacobian(double, const double*, double* J, double* dfdt) override {
    const int m = static_cast<int>(A_.rows()), N = 2 * m;
    for (int r = 0; r < N; ++r)
      for (int k = 0; k < N; ++k)
        J[r * N + k] = r < m ? (k == m + r ? 1.0 : 0.0) : (k < m ? A_(r - m, k) : B_(r - m, k - m));
    if (dfdt) std::fill(dfdt, dfdt + N, 0.0);
    return 0;
  }

 private:
  Eigen::MatrixXd A_, B_;
};

// The stepper's own solve with the kept factors (a fixed-size sweep for m = 4, 6, 8, 10 and 11, the
// modal sets 0x1 to 3x5, and a loop for any other m) against the scheme's recursion solved exactly:
// on a linear system udot = A q + B u the end acceleration of each step solves (I - r (h^2 beta A +
// h gamma B)) x = A q* + B u* with q*, u* the step's parts that do not depend on x
// (generalized_alpha.hpp's equations). A = -K with K = 1000 R R^T, R's rows scaled from 1 to 100, so that
// h^2 K dominates and the factorization pivots; B = -0.1 I + G with G skew (gyroscopic): stable.
TEST(GeneralizedAlpha, EverySizeOfTheKeptSolveGivesTheExactLinearStep) {
  const double h = 0.05, rho = 0.8;
  const int steps = 100;
  const flexkane::AlphaCoefficients c(rho);
  const double r = (1 - c.af) / (1 - c.am);
  for (int m : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 17}) {
    unsigned seed = 12345u + static_cast<unsigned>(m);
    auto uniform = [&seed] {
      seed = seed * 1664525u + 1013904223u;
      return static_cast<double>(seed >> 8) / static_cast<double>(1u << 24) - 0.5;
    };
    Eigen::MatrixXd R(m, m), G(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) R(i, j) = std::pow(100.0, (i % 5) / 4.0) * uniform();
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j) G(i, j) = -(G(j, i) = i == j ? 0.0 : uniform());
    const Eigen::MatrixXd A = -1e3 * R * R.transpose() - Eigen::MatrixXd::Identity(m, m);
    const Eigen::MatrixXd B = -0.1 * Eigen::MatrixXd::Identity(m, m) + G;
    Linear sys(A, B);
    std::vector<double> y0(2 * static_cast<std::size_t>(m));
    for (double& v : y0) v = uniform();
    const auto y = integrate(sys, y0, steps * h, h, rho);
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(y0.data(), m);
    Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(y0.data() + m, m);
    Eigen::VectorXd udot = A * q + B * u, a = udot;
    const Eigen::PartialPivLU<Eigen::MatrixXd> S(Eigen::MatrixXd::Identity(m, m) -
                                                 r * (h * h * c.beta * A + h * c.gamma * B));
    if (m > 3) {
      EXPECT_TRUE((S.permutationP().indices().array() != Eigen::ArrayXi::LinSpaced(m, 0, m - 1)).any())
          << "m = " << m << ": the factorization should pivot";
    }
    for (int n = 0; n < steps; ++n) {
      const Eigen::VectorXd c0 = (c.af * udot - c.am * a) / (1 - c.am);
      const Eigen::VectorXd qs = q + h * u + h * h * ((0.5 - c.beta) * a + c.beta * c0);
      const Eigen::VectorXd us = u + h * ((1 - c.gamma) * a + c.gamma * c0);
      const Eigen::VectorXd x = S.solve(A * qs + B * us);
      const Eigen::VectorXd a1 = r * x + c0;
      q = q + h * u + h * h * ((0.5 - c.beta) * a + c.beta * a1);
      u = u + h * ((1 - c.gamma) * a + c.gamma * a1);
      a = a1;
      udot = x;
    }
    double scale = 0, difference = 0;
    for (int i = 0; i < m; ++i) {
      scale = std::max({scale, std::abs(q[i]), std::abs(u[i])});
      difference = std::max({difference, std::abs(y[i] - q[i]), std::abs(y[m + i] - u[i])});
    }
    EXPECT_LT(difference, 1e-6 * scale) << "m = " << m;
  }
}

// A modal system seen without its mass form: the stepper then iterates on udot - F_u (M solved at
// every evaluation), the form before the mass form.
class WithoutMassForm : public flexkane::OdeSystem {
 public:
  explicit WithoutMassForm(flexkane::ModalSystem& s) : s_(s) {}
  int dimension() const override { return s_.dimension(); }
  int rhs(double t, const double* y, double* f) override { return s_.rhs(t, y, f); }
  int jacobian(double t, const double* y, double* J, double* dfdt) override { return s_.jacobian(t, y, J, dfdt); }
  int planar_pose_index() const override { return s_.planar_pose_index(); }
  int model_dimension() const override { return s_.model_dimension(); }
  int model_state(double t, const double* y, double* x) override { return s_.model_state(t, y, x); }
  std::vector<double> integrated_state(const std::vector<double>& x) const override { return x; }
  const Failure& failure() const override { return s_.failure(); }
  void clear_failure() override { s_.clear_failure(); }
  long rhs_evaluations() const override { return s_.rhs_evaluations(); }

 private:
  flexkane::ModalSystem& s_;
};

// Newton's residual in the mass form (docs/stepper_choice.md "Newton's residual in mass form"):
// M_c^-1 (f - M udot) with M_c refactorized on request and kept otherwise: F_u - udot where M_c is
// this state's M, and M_c^-1 M (F_u - udot) at another state; and a run of Problem 2's field set
// nonlinear 2x3 at the sweep's 20 ms step with the mass form reaches the same states as the form
// udot - F_u, within the effect of Newton's tolerance (rtol 1e-6: both iterations stop at 5 % of
// the step's error estimate), with the same iterations and Jacobians.
TEST(GeneralizedAlpha, TheMassFormResidualConvergesToTheSameSteps) {
  flexkane::Scene scene = flexkane::test::problem2();
  const fk_model_info* info = flexkane::find_shipped_kernel("nonlinear_2x3");
  ASSERT_NE(info, nullptr);
  flexkane::ModalSystem sys(*info, scene), other(*info, scene);
  ASSERT_TRUE(sys.has_mass_form());
  const int n = sys.n(), N = 2 * n;
  std::vector<double> y = sys.initial_state(scene), y2;
  y[n] = 0.3;  // a deflected, moving state, and a second one further on
  y[0] = 1e-3;
  y[N - 1] = 0.7;
  y2 = y;
  y2[1] = 0.05;
  y2[N - 1] = 0.9;
  std::vector<double> F(N), F2(N), r(n), x(n), M(n * n), M2(n * n);
  ASSERT_EQ(sys.rhs(1.0, y.data(), F.data()), 0);
  ASSERT_EQ(sys.rhs(1.0, y2.data(), F2.data()), 0);
  ASSERT_EQ(sys.mass(y.data(), M.data()), 0);
  ASSERT_EQ(sys.mass(y2.data(), M2.data()), 0);
  for (int i = 0; i < n; ++i) x[i] = F[n + i] + 0.1 * (i + 1);
  ASSERT_EQ(sys.mass_residual(1.0, y.data(), x.data(), true, r.data()), 0);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r[i], -0.1 * (i + 1), 1e-9) << "row " << i;
  // Kept M_c = M(y), evaluated at y2: r = M(y)^-1 M(y2) (F_u(y2) - x).
  ASSERT_EQ(sys.mass_residual(1.0, y2.data(), x.data(), false, r.data()), 0);
  Eigen::Map<const Eigen::MatrixXd> Mm(M.data(), n, n), M2m(M2.data(), n, n);
  Eigen::VectorXd g(n);
  for (int i = 0; i < n; ++i) g[i] = F2[n + i] - x[i];
  const Eigen::VectorXd expected = Mm.ldlt().solve(M2m * g);
  const double scale = expected.cwiseAbs().maxCoeff();
  EXPECT_GT((expected - g).cwiseAbs().maxCoeff(), 1e-6 * scale);  // the kept M is not y2's
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r[i], expected[i], 1e-9 * scale) << "row " << i;

  StepLimits limits;
  limits.rtol = 1e-6;
  limits.atol = 1e-8;
  limits.fixed_step = 0.02;
  limits.first_step = 0.02;
  WithoutMassForm plain(other);
  const std::vector<double> y0 = sys.initial_state(scene);
  Driver a(sys, flexkane::generalized_alpha_step_type(), limits, y0);
  Driver b(plain, flexkane::generalized_alpha_step_type(), limits, y0);
  const double t_end = 3.0;  // through the torque's rise and most of its plateau
  double difference = 0, size = 0;
  while (a.t() < t_end - 1e-9) {
    const double t_stop = a.t() + 0.5;
    for (Driver* d : {&a, &b})
      while (d->t() < t_stop - 1e-9) {
        const Failure f = d->step(t_stop);
        ASSERT_FALSE(f.failed()) << (d == &a ? "mass form: " : "F_u form: ") << f.reason;
      }
    for (int i = 0; i < N; ++i) {
      difference = std::max(difference, std::abs(a.y()[i] - b.y()[i]) / (1e-8 / 1e-6 + std::abs(b.y()[i])));
      size = std::max(size, std::abs(b.y()[i]));
    }
  }
  const auto ca = flexkane::generalized_alpha_counters(a.gsl_step());
  const auto cb = flexkane::generalized_alpha_counters(b.gsl_step());
  EXPECT_EQ(ca.steps, cb.steps);
  EXPECT_LT(difference, 1e-4) << "largest relative difference of the states";
  std::printf("mass form: %ld iterations, %ld Jacobians; F_u form: %ld, %ld; largest relative difference %.3g\n",
              ca.newton_iterations, ca.jacobians, cb.newton_iterations, cb.jacobians, difference);
}

TEST(GeneralizedAlpha, RefusesAStateThatIsNotSecondOrder) {
  FirstOrder sys;
  StepLimits limits;
  EXPECT_THROW(Driver(sys, flexkane::generalized_alpha_step_type(), limits, {1.0, 0.0}),
               flexkane::ModelError);
}

}  // namespace

namespace {

int second_order_rhs(double t, const double* y, double* f, void* p) {
  return static_cast<SecondOrder*>(p)->rhs(t, y, f) == 0 ? GSL_SUCCESS : GSL_EBADFUNC;
}
int second_order_jacobian(double t, const double* y, double* J, double* dfdt, void* p) {
  return static_cast<SecondOrder*>(p)->jacobian(t, y, J, dfdt) == 0 ? GSL_SUCCESS : GSL_EBADFUNC;
}

// One step of h from (t, y) by GSL's step interface on the stepper given; y is the step's end.
void alpha_step(gsl_odeiv2_step* step, gsl_odeiv2_system& sys, double t, double h, std::vector<double>& y) {
  std::vector<double> err(y.size()), out(y.size());
  ASSERT_EQ(gsl_odeiv2_step_apply(step, t, h, y.data(), err.data(), nullptr, out.data(), &sys), GSL_SUCCESS);
}

}  // namespace

// A step reuses the cos and sin of the previous step's end attitude only when it starts there
// (docs/kernel_bench.md "The sweep's cheapest Problem 2 runs, again"): after a step, a step of the
// same stepper from another attitude (a retry or a restart elsewhere) gives what a fresh stepper
// gives there, to Newton's tolerance. The free flight's accelerations do not depend on the pose, so both
// steppers solve the same Newton problem; trig of the old attitude would move the pose by about h |v|
// |dtheta|.
TEST(GeneralizedAlpha, TheStartAttitudesTrigIsThatOfTheStepsOwnStart) {
  const int m = 3;
  const double h = 0.1;
  SecondOrder sys(m, 0, free_flight);
  gsl_odeiv2_system g{second_order_rhs, second_order_jacobian, 2 * m, &sys};
  auto make = [&] {
    gsl_odeiv2_step* s = gsl_odeiv2_step_alloc(flexkane::generalized_alpha_step_type(), 2 * m);
    flexkane::configure_generalized_alpha(s, {0.8, 0, 0, nullptr});
    return s;
  };
  gsl_odeiv2_step* used = make();
  std::vector<double> y = {1.0, -2.0, 0.3, 0.7, 0.4, 3.0};
  alpha_step(used, g, 0, h, y);  // ends at theta = 0.6
  alpha_step(used, g, h, h, y);  // continues from there: its start's trig is the end's
  const std::vector<double> other = {1.0, -2.0, 2.1, 0.7, 0.4, 3.0};
  std::vector<double> from_used = other, from_fresh = other;
  alpha_step(used, g, 2 * h, h, from_used);
  gsl_odeiv2_step* fresh = make();
  alpha_step(fresh, g, 2 * h, h, from_fresh);
  for (int i = 0; i < 2 * m; ++i) EXPECT_NEAR(from_used[i], from_fresh[i], 1e-9) << "row " << i;
  gsl_odeiv2_step_free(used);
  gsl_odeiv2_step_free(fresh);
}
