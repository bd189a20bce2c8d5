#include "flexkane/sdirk.hpp"

#include <gsl/gsl_errno.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <new>
#include <vector>

#include "implicit_step.hpp"

namespace flexkane {

namespace {

using implicit_step::set_weights;
using implicit_step::update_jacobian;

// Hairer & Wanner, Solving ODEs II, IV.6 (Table 6.5): SDIRK of order 4, five stages, gamma = 1/4,
// stiffly accurate (b = the last row of A) and L-stable; the embedded b-hat is of order 3.
constexpr int kStages = 5;
constexpr double kGamma = 0.25;
constexpr double kA[kStages][kStages] = {{0.25, 0, 0, 0, 0},
                                         {0.5, 0.25, 0, 0, 0},
                                         {17.0 / 50, -1.0 / 25, 0.25, 0, 0},
                                         {371.0 / 1360, -137.0 / 2720, 15.0 / 544, 0.25, 0},
                                         {25.0 / 24, -49.0 / 48, 125.0 / 16, -85.0 / 12, 0.25}};
constexpr double kC[kStages] = {0.25, 0.75, 11.0 / 20, 0.5, 1.0};
// b - b-hat: the error estimate's weights (b-hat = 59/48, -17/96, 225/32, -85/12, 0).
constexpr double kE[kStages] = {25.0 / 24 - 59.0 / 48, -49.0 / 48 + 17.0 / 96, 125.0 / 16 - 225.0 / 32, 0, 0.25};

// Newton: at most this many iterations per stage; converged when the estimated error left,
// theta / (1 - theta) times the last correction (Hairer & Wanner IV.8), is below kKappa in the
// step's error weights; an iteration that contracts by less than kDiverging is abandoned.
constexpr int kMaxIterations = 7;
constexpr double kKappa = 0.05;
constexpr double kDiverging = 0.9;
// The kept iteration matrix I - h gamma J serves steps whose h gamma is within this ratio of
// the one it was factorized with; beyond it, it is refactorized (with the same J).
constexpr double kRefactorRatio = 0.2;

struct State {
  explicit State(std::size_t dim)
      : n(static_cast<int>(dim)),
        J(n, n),
        lu(n),
        k(n, kStages),
        y0(n),
        base(n),
        z(n),
        dz(n),
        f(n),
        residual(n),
        weights(n),
        dfdt(n) {}
  int n;
  const gsl_odeiv2_driver* driver = nullptr;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J;  // GSL's dfdy layout
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::MatrixXd k;  // the stages' derivatives, one column each
  Eigen::VectorXd y0, base, z, dz, f, residual, weights, dfdt;
  bool have_jacobian = false;  // J holds dF/dy at some earlier state
  bool fresh_jacobian = false; // ... at this step's start
  bool have_lu = false;
  double lu_hgamma = 0;
  SdirkCounters counters;
};


double weighted_norm(const State& s, const Eigen::VectorXd& v) {
  return (v.cwiseProduct(s.weights)).lpNorm<Eigen::Infinity>();
}

int evaluate(const gsl_odeiv2_system* sys, double t, const double* y, double* out) {
  return GSL_ODEIV_FN_EVAL(sys, t, y, out);
}

void factorize(State& s, double hgamma) {
  s.lu.compute(Eigen::MatrixXd::Identity(s.n, s.n) - hgamma * Eigen::MatrixXd(s.J));
  s.lu_hgamma = hgamma;
  s.have_lu = true;
  ++s.counters.factorizations;
}

// Stage i: z = h gamma F(t_i, base + z), by modified Newton with the kept matrix. Returns
// GSL_SUCCESS, GSL_CONTINUE when the iteration did not converge, or an evaluation's status.
int solve_stage(State& s, int i, double t, double h, const gsl_odeiv2_system* sys) {
  const double hgamma = h * kGamma, ti = t + kC[i] * h;
  double previous = 0, theta = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    s.f = s.base + s.z;
    ++s.counters.newton_iterations;
    if (const int status = evaluate(sys, ti, s.f.data(), s.residual.data()); status != GSL_SUCCESS) return status;
    s.residual = hgamma * s.residual - s.z;  // -G(z)
    s.dz = s.lu.solve(s.residual);
    s.z += s.dz;
    const double size = weighted_norm(s, s.dz);
    if (!std::isfinite(size)) return GSL_CONTINUE;
    if (size == 0) return GSL_SUCCESS;
    if (it > 0) {
      theta = size / previous;
      if (theta >= kDiverging) return GSL_CONTINUE;
      if (theta / (1 - theta) * size <= kKappa) return GSL_SUCCESS;
    } else if (size <= 1e-3 * kKappa) {
      return GSL_SUCCESS;  // the first correction alone is far inside the tolerance
    }
    previous = size;
  }
  return GSL_CONTINUE;
}

// One step from (t, y0) of length h: the stages, y at t + h in y, the error estimate in yerr.
int try_step(State& s, double t, double h, double* y, double* yerr, const double* dydt_in,
             const gsl_odeiv2_system* sys) {
  const int n = s.n;
  const double hgamma = h * kGamma;
  Eigen::Map<const Eigen::VectorXd> f0(dydt_in, n);
  for (int i = 0; i < kStages; ++i) {
    s.base = s.y0;
    for (int j = 0; j < i; ++j) s.base += h * kA[i][j] * s.k.col(j);
    s.z = hgamma * (i == 0 ? Eigen::VectorXd(f0) : Eigen::VectorXd(s.k.col(i - 1)));
    if (const int status = solve_stage(s, i, t, h, sys); status != GSL_SUCCESS) return status;
    s.k.col(i) = s.z / hgamma;
  }
  // Stiffly accurate: y(t + h) is the last stage.
  Eigen::Map<Eigen::VectorXd>(y, n) = s.base + s.z;
  // The embedded difference h (b - b-hat) k, filtered by the iteration matrix (Hairer & Wanner
  // IV.8, (8.19)), so that stiff components do not inflate the estimate.
  s.residual.setZero();
  for (int i = 0; i < kStages; ++i) s.residual += h * kE[i] * s.k.col(i);
  Eigen::Map<Eigen::VectorXd>(yerr, n) = s.lu.solve(s.residual);
  return GSL_SUCCESS;
}

void* sdirk_alloc(std::size_t dim) {
  try {
    return new State(dim);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

int sdirk_apply(void* vstate, std::size_t dim, double t, double h, double y[], double yerr[],
                const double dydt_in[], double dydt_out[], const gsl_odeiv2_system* sys) {
  State& s = *static_cast<State*>(vstate);
  const int n = static_cast<int>(dim);
  s.y0 = Eigen::Map<const Eigen::VectorXd>(y, n);
  Eigen::VectorXd f0(n);
  if (dydt_in) {
    f0 = Eigen::Map<const Eigen::VectorXd>(dydt_in, n);
  } else if (const int status = evaluate(sys, t, y, f0.data()); status != GSL_SUCCESS) {
    return status;
  }
  set_weights(s, s.n, h, y, f0.data());
  s.fresh_jacobian = false;
  if (!s.have_jacobian)
    if (const int status = update_jacobian(s, t, y, sys); status != GSL_SUCCESS) return status;
  const double hgamma = h * kGamma;
  // The kept matrix while it converges; a fresh Jacobian (at this step's start) when it does not;
  // GSL_FAILURE when not even that converges, so that evolve retries with half the step.
  for (int attempt = 0;; ++attempt) {
    if (!s.have_lu || std::abs(hgamma / s.lu_hgamma - 1) > kRefactorRatio) factorize(s, hgamma);
    const int status = try_step(s, t, h, y, yerr, f0.data(), sys);
    if (status == GSL_SUCCESS) break;
    Eigen::Map<Eigen::VectorXd>(y, n) = s.y0;
    if (status != GSL_CONTINUE) return status;  // an evaluation failed: GSL_FAILURE, or GSL_EBADFUNC
    ++s.counters.newton_failures;
    if (s.fresh_jacobian) return GSL_FAILURE;
    if (const int st = update_jacobian(s, t, y, sys); st != GSL_SUCCESS) return st;
  }
  ++s.counters.steps;
  if (dydt_out) {
    if (const int status = evaluate(sys, t + h, y, dydt_out); status != GSL_SUCCESS) {
      Eigen::Map<Eigen::VectorXd>(y, n) = s.y0;
      return status;
    }
  }
  return GSL_SUCCESS;
}

int sdirk_set_driver(void* vstate, const gsl_odeiv2_driver* d) {
  static_cast<State*>(vstate)->driver = d;
  return GSL_SUCCESS;
}

int sdirk_reset(void* vstate, std::size_t) {
  State& s = *static_cast<State*>(vstate);
  s.have_jacobian = s.fresh_jacobian = s.have_lu = false;
  return GSL_SUCCESS;
}

// The error estimate is of the embedded third-order solution: O(h^4).
unsigned int sdirk_order(void*) { return 4; }

void sdirk_free(void* vstate) { delete static_cast<State*>(vstate); }

const gsl_odeiv2_step_type kSdirk4 = {"sdirk4", 1, 1,          &sdirk_alloc, &sdirk_apply,
                                      &sdirk_set_driver, &sdirk_reset, &sdirk_order, &sdirk_free};

}  // namespace

const gsl_odeiv2_step_type* sdirk4_step_type() { return &kSdirk4; }

SdirkCounters sdirk_counters(const gsl_odeiv2_step* step) {
  if (!step || step->type != &kSdirk4) return {};
  return static_cast<const State*>(step->state)->counters;
}

}  // namespace flexkane
