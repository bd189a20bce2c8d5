#include "flexkane/generalized_alpha.hpp"

#include <gsl/gsl_errno.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>

#include "implicit_step.hpp"

namespace flexkane {

namespace {

using implicit_step::set_weights;

// Newton: at most this many iterations per step; converged when the estimated error left,
// theta / (1 - theta) times the last correction of (q, u) (Hairer & Wanner II, IV.8), is below
// kKappa times the larger of 1 and the step's own error estimate, both in the step's error
// weights (as RADAU5 and CVODE tie it to the local error test: at a fixed step the truncation
// error is far above the tolerance, and iterating below a small fraction of it buys nothing), or
// the first correction alone is below kKappa / 1000; an iteration that contracts by less than
// kDiverging is abandoned.
constexpr int kMaxIterations = 8;
constexpr double kKappa = 0.05;
constexpr double kDiverging = 0.9;
// The first iteration may stop on the contraction rate of the latest iterations (RADAU5:
// max(theta, kThetaFloor)^0.8); theta is forgotten when the matrix is refactorized.
constexpr double kThetaFloor = 1e-3;
// A converged step whose latest contraction rate is above kRefreshTheta, and above twice the
// one its Jacobian gave when fresh (so that an age the refresh can cure is what it sees), has the
// Jacobian evaluated again at the next step's start (CVODE and RADAU5 refresh on a slow
// contraction too).
constexpr double kRefreshTheta = 0.05;
// The kept iteration matrix serves steps whose h is within this ratio of the one it was
// factorized with; beyond it, it is refactorized (with the same Jacobian).
constexpr double kRefactorRatio = 0.2;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A step's start or end: time, state, pseudo-acceleration a, acceleration udot and the
// quadrature rows' derivatives w.
struct Point {
  double t = 0;
  Eigen::VectorXd y, a, udot, w;
  bool valid = false;
};

struct State {
  // dim rows: [q (m), u (m), k quadrature rows].
  State(std::size_t dim, int k)
      : dim(static_cast<int>(dim)),
        m((static_cast<int>(dim) - k) / 2),
        k(k),
        J(dim, dim),
        lu(m),
        perm(m),
        inverse_diagonal(m),
        x(m),
        dx(m),
        a(m),
        xi(m),
        residual(m),
        F(dim),
        trial(dim),
        weights(dim),
        dfdt(dim),
        udot_previous(m),
        udot_previous2(m),
        err(dim) {
    for (Point* p : {&start, &end}) {
      p->y.resize(this->dim);
      p->a.resize(m);
      p->udot.resize(m);
      p->w.resize(k);
    }
  }
  int dim, m, k;
  GeneralizedAlphaOptions options;
  AlphaCoefficients c{0.8};
  const gsl_odeiv2_driver* driver = nullptr;
  RowMatrix J;  // GSL's dfdy layout
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXi perm;  // lu's row permutation P: (P b)[perm[i]] = b[i]
  // 1 / U(i, i) of lu's factors (lu_solve_n's back substitution).
  Eigen::VectorXd inverse_diagonal;
  Eigen::VectorXd x, dx, a, xi, residual, F, trial, weights, dfdt;  // preallocated: no allocation in a step
  // The predictor's history: udot at the start of the step before and of the one before it
  // (valid while steps continue each other) and those steps' h.
  Eigen::VectorXd udot_previous, udot_previous2;
  double h_previous = 0, h_previous2 = 0;
  bool have_previous = false, have_previous2 = false;
  Eigen::VectorXd err;  // the step's local error estimate (q rows, then u rows)
  Point start, end;
  bool have_jacobian = false, fresh_jacobian = false, have_lu = false;
  bool refresh = false;  // evaluate the Jacobian at the next step's start
  double lu_h = 0;
  double cos_start = 1, sin_start = 0;  // of the start's attitude theta_n (the pose's rows)
  // cos and sin of the latest step's end attitude (finish_step's derivative), for the next step's
  // start: the same function of the same number (have_end_trig false: none yet).
  double theta_end = 0, cos_end = 1, sin_end = 0;
  bool have_end_trig = false;
  // eta = max(theta, kThetaFloor)^0.8 of the first iteration's test, made when theta is set
  // (-1: theta < 0, none).
  double eta = -1;
  double theta = -1;           // the latest contraction rate with the kept matrix (-1: none yet)
  double theta_jacobian = -1;  // the first one after the latest Jacobian
  GeneralizedAlphaCounters counters;
};

// S = I - h gamma' dF_u/du - h^2 beta' dF_u/dq dqdot/du.
void factorize(State& s, double h) {
  const int m = s.m;
  const double r = (1 - s.c.af) / (1 - s.c.am);
  const Eigen::MatrixXd Juq = s.J.block(m, 0, m, m), Juu = s.J.block(m, m, m, m), Jqu = s.J.block(0, m, m, m);
  s.lu.compute(Eigen::MatrixXd::Identity(m, m) - (h * s.c.gamma * r) * Juu -
               (h * h * s.c.beta * r) * (Juq * Jqu));
  s.perm = s.lu.permutationP().indices();
  for (int i = 0; i < m; ++i) s.inverse_diagonal[i] = 1 / s.lu.matrixLU()(i, i);
  s.lu_h = h;
  s.have_lu = true;
  s.theta = -1;
  s.eta = -1;
  ++s.counters.factorizations;
}

// x = S^-1 b from the kept factors P S = L U (column-major), by the column sweeps of Eigen's
// PartialPivLU::solve (each x[r] takes its products in the order of the columns), without its
// dynamic-size dispatch, which cost more than the arithmetic at these sizes; U's diagonal by its
// inverses (factorize's), so that the back substitution's dependent chain holds no division
// (docs/stepper_choice.md, "The back substitution without divisions"). Fixed > 0: m is that
// compile-time constant (the common sizes, below), so that the sweeps unroll.
template <int Fixed>
void lu_solve_n(const double* __restrict A, const double* __restrict inverse_diagonal, const int* perm,
                int m_any, const double* b, double* __restrict x) {
  const int m = Fixed > 0 ? Fixed : m_any;
  for (int i = 0; i < m; ++i) x[perm[i]] = b[i];
  for (int i = 0; i + 1 < m; ++i) {  // L, unit lower
    const double* __restrict col = A + static_cast<std::ptrdiff_t>(i) * m;
    const double xi = x[i];
    for (int r = i + 1; r < m; ++r) x[r] -= xi * col[r];
  }
  for (int i = m - 1; i >= 0; --i) {  // U
    const double* __restrict col = A + static_cast<std::ptrdiff_t>(i) * m;
    const double xi = x[i] *= inverse_diagonal[i];
    for (int r = 0; r < i; ++r) x[r] -= xi * col[r];
  }
}

// The unknowns of the modal sets 0x1, 1x2, 2x3, 2x5 and 3x5 at compile time.
void lu_solve(const State& s, const double* b, double* x) {
  const double* A = s.lu.matrixLU().data();
  const double* d = s.inverse_diagonal.data();
  const int* perm = s.perm.data();
  switch (s.m) {
    case 4:
      return lu_solve_n<4>(A, d, perm, 4, b, x);
    case 6:
      return lu_solve_n<6>(A, d, perm, 6, b, x);
    case 8:
      return lu_solve_n<8>(A, d, perm, 8, b, x);
    case 10:
      return lu_solve_n<10>(A, d, perm, 10, b, x);
    case 11:
      return lu_solve_n<11>(A, d, perm, 11, b, x);
    default:
      return lu_solve_n<0>(A, d, perm, s.m, b, x);
  }
}

// q of the step: q_n o exp(xi), xi = h dq_n; the planar pose on SE(2) (closed form), the rest
// q_n + xi.
void advance_coordinates(const State& s, const double* q0, const double* xi, double* q) {
  for (int i = 0; i < s.m; ++i) q[i] = q0[i] + xi[i];
  const int p = s.options.pose;
  if (p < 0) return;
  const double a = xi[p], b = xi[p + 1], phi = xi[p + 2];
  // V(phi) = [[sin(phi)/phi, -(1 - cos phi)/phi], [(1 - cos phi)/phi, sin(phi)/phi]]
  double sc, cc;
  if (std::abs(phi) < 1e-4) {
    const double p2 = phi * phi;
    sc = 1 - p2 / 6 * (1 - p2 / 20);
    cc = phi / 2 * (1 - p2 / 12);
  } else {
    sc = std::sin(phi) / phi;
    cc = (1 - std::cos(phi)) / phi;
  }
  const double bx = sc * a - cc * b, by = cc * a + sc * b;  // body frame at q_n
  const double ct = s.cos_start, st = s.sin_start;  // of q0[p + 2], once a step
  q[p] = q0[p] + ct * bx - st * by;
  q[p + 1] = q0[p + 1] + st * bx + ct * by;
}

// s.a, the pseudo-acceleration at the step's end for the end acceleration x (Arnold & Bruls).
// The vector expressions of these functions are written as loops over the rows (the same
// operations in the same order, so the same numbers): at m = 8 Eigen's dynamic-size expressions
// cost several times their arithmetic.
void set_pseudo_acceleration(State& s, const double* x) {
  const double af = s.c.af, am = s.c.am, ra = 1 - af, rm = 1 - am;
  const double* udot0 = s.start.udot.data();
  const double* a0 = s.start.a.data();
  double* __restrict a = s.a.data();
  for (int i = 0; i < s.m; ++i) a[i] = (ra * x[i] + af * udot0[i] - am * a0[i]) / rm;
}

// The state (into s.trial) and s.a of the acceleration x at the step's end; with a_current, s.a
// is already x's (correction_size made it from the same x: the same numbers).
void state_of(State& s, double h, const double* x, bool a_current = false) {
  const int m = s.m;
  const Point& p = s.start;
  if (!a_current) set_pseudo_acceleration(s, x);
  const double bq = 0.5 - s.c.beta, beta = s.c.beta, bu = 1 - s.c.gamma, gamma = s.c.gamma;
  const double* u0 = p.y.data() + m;
  const double* a0 = p.a.data();
  const double* a = s.a.data();
  double* __restrict xi = s.xi.data();
  double* __restrict u = s.trial.data() + m;
  for (int i = 0; i < m; ++i) {
    xi[i] = h * (u0[i] + h * (bq * a0[i] + beta * a[i]));
    u[i] = u0[i] + h * (bu * a0[i] + gamma * a[i]);
  }
  advance_coordinates(s, p.y.data(), xi, s.trial.data());
  // The quadratures do not enter F; they are integrated once the step has converged.
  for (int i = 2 * m; i < s.dim; ++i) s.trial[i] = p.y[i];
}

// The step's local error estimate (into s.err) for the end acceleration x with its s.a: the
// step against the same end accelerations under third-order quadrature (Zienkiewicz & Xie 1991):
// h^2 ((1/2 - beta) a_n + beta a_{n+1} - (2 udot_n + udot_{n+1}) / 6) in q (in the increment's
// coordinates: body frame for the pose), h ((1 - gamma) a_n + gamma a_{n+1} - (udot_n +
// udot_{n+1}) / 2) in u. Returns the larger of 1 and its weighted max norm.
double estimate_error(State& s, double h, const double* x) {
  const int m = s.m;
  const Point& p = s.start;
  const double hh = h * h, bq = 0.5 - s.c.beta, beta = s.c.beta, bu = 1 - s.c.gamma, gamma = s.c.gamma;
  const double* a0 = p.a.data();
  const double* udot0 = p.udot.data();
  const double* a = s.a.data();
  const double* w = s.weights.data();
  double* __restrict err = s.err.data();
  for (int i = 0; i < m; ++i) {
    err[i] = hh * (bq * a0[i] + beta * a[i] - (2 * udot0[i] + x[i]) / 6);
    err[m + i] = h * (bu * a0[i] + gamma * a[i] - 0.5 * (udot0[i] + x[i]));
  }
  for (int i = 2 * m; i < s.dim; ++i) err[i] = 0;
  double error = 1;
  for (int i = 0; i < 2 * m; ++i) error = std::max(error, std::abs(err[i]) * w[i]);
  return error;
}

// The weighted size of an acceleration correction's effect on (q, u), over the larger of 1 and
// the weighted error estimate of the step at the corrected s.x (left in s.err, with s.a).
double correction_size(State& s, double h, const double* dx) {
  const double r = (1 - s.c.af) / (1 - s.c.am);
  const double gq = h * h * s.c.beta * r, gu = h * s.c.gamma * r;
  const double* w = s.weights.data();
  double size = 0;
  for (int i = 0; i < s.m; ++i)
    size = std::max({size, std::abs(gq * dx[i]) * w[i], std::abs(gu * dx[i]) * w[s.m + i]});
  set_pseudo_acceleration(s, s.x.data());
  return size / estimate_error(s, h, s.x.data());
}

// A fresh Jacobian at (t, y); its contraction rate is measured again. dF/dt is not asked for: the
// iteration matrix does not use it (ModalSystem's costs two evaluations of F).
int update_jacobian(State& s, double t, const double* y, const gsl_odeiv2_system* sys) {
  s.theta_jacobian = -1;
  return implicit_step::update_jacobian(s, t, y, sys, false);
}

// The predictor of udot_{n+1}: the parabola through udot_{n-2}, udot_{n-1}, udot_n extrapolated
// to t_n + h while the steps continue each other with spacings within a factor kQuadraticSpread
// of each other (second order in h, as CVODE's and DASSL's predictors extrapolate their history
// polynomial); the line through udot_{n-1}, udot_n after one step (or with spacings farther
// apart: the parabola's weights grow with the ratios); udot_n after a start or restart.
constexpr double kQuadraticSpread = 2;
bool within_spread(double a, double b) { return a <= kQuadraticSpread * b && b <= kQuadraticSpread * a; }

void predict(State& s, double h) {
  const double* udot0 = s.start.udot.data();
  double* x = s.x.data();
  if (!s.have_previous) {
    for (int i = 0; i < s.m; ++i) x[i] = udot0[i];
    return;
  }
  const double* udot1 = s.udot_previous.data();
  if (s.have_previous2 && within_spread(h, s.h_previous) && within_spread(s.h_previous, s.h_previous2)) {
    // Lagrange weights at tau = h of the nodes 0, t1 = -h_{n-1}, t2 = -h_{n-1} - h_{n-2}.
    const double t1 = -s.h_previous, t2 = t1 - s.h_previous2;
    const double w0 = (h - t1) * (h - t2) / (t1 * t2);
    const double w1 = h * (h - t2) / (t1 * (t1 - t2));
    const double w2 = h * (h - t1) / (t2 * (t2 - t1));
    const double* udot2 = s.udot_previous2.data();
    for (int i = 0; i < s.m; ++i) x[i] = w0 * udot0[i] + w1 * udot1[i] + w2 * udot2[i];
    return;
  }
  const double ratio = h / s.h_previous;
  for (int i = 0; i < s.m; ++i) x[i] = udot0[i] + ratio * (udot0[i] - udot1[i]);
}

// Newton's residual at the iterate s.x (its state in s.trial) into s.residual: F_u - udot; in the
// mass form M_c^-1 (f - M(q) udot), M_c factorized at the step's first iterate (first) and kept
// for its other iterations. Both vanish at the same udot; they differ by (M_c^-1 M(q) - I) times
// the residual, the change of M within the step (Newton's own modification, like the kept
// iteration matrix's).
int residual(State& s, double t, bool first, const gsl_odeiv2_system* sys) {
  double* x = s.x.data();
  if (OdeSystem* form = s.options.mass_form) {
    try {
      return form->mass_residual(t, s.trial.data(), x, first, s.residual.data()) == 0 ? GSL_SUCCESS : GSL_FAILURE;
    } catch (...) {  // not expected (mass_residual does not throw); GSL's C frames must not see it
      return GSL_EBADFUNC;
    }
  }
  if (const int status = GSL_ODEIV_FN_EVAL(sys, t, s.trial.data(), s.F.data()); status != GSL_SUCCESS)
    return status;
  const double* Fu = s.F.data() + s.m;
  for (int i = 0; i < s.m; ++i) s.residual[i] = Fu[i] - x[i];
  return GSL_SUCCESS;
}

// Modified Newton for udot_{n+1} (s.x, from its predictor). GSL_SUCCESS with s.x, s.a, s.trial of
// the solution; GSL_CONTINUE when it did not converge; an evaluation's status.
int iterate(State& s, double t, double h, const gsl_odeiv2_system* sys) {
  double previous = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    state_of(s, h, s.x.data(), it > 0);  // after the first, correction_size made s.a of this s.x
    ++s.counters.newton_iterations;
    if (const int status = residual(s, t + h, it == 0, sys); status != GSL_SUCCESS) return status;
    double* x = s.x.data();
    double* dx = s.dx.data();
    lu_solve(s, s.residual.data(), dx);
    double dx_max = 0, x_max = 0;
    for (int i = 0; i < s.m; ++i) {
      x[i] += dx[i];
      dx_max = std::max(dx_max, std::abs(dx[i]));
      x_max = std::max(x_max, std::abs(x[i]));
    }
    const double size = correction_size(s, h, dx);
    if (!std::isfinite(size)) return GSL_CONTINUE;
    // A correction at round-off of the accelerations counts as converged whatever the weights
    // (atol = 0 on a component at rest asks for more than double precision holds).
    const bool round_off = dx_max <= 1e-13 * x_max;
    bool converged = size == 0 || round_off || (it == 0 && size <= 1e-3 * kKappa);
    if (it == 0 && !converged && s.theta >= 0) {
      if (s.eta < 0) s.eta = std::pow(std::max(s.theta, kThetaFloor), 0.8);  // once per theta
      converged = s.eta / (1 - s.eta) * size <= kKappa;
    }
    if (it > 0 && !converged) {
      const double theta = size / previous;
      if (theta >= kDiverging) return GSL_CONTINUE;
      s.theta = theta;
      s.eta = -1;
      if (s.theta_jacobian < 0) s.theta_jacobian = theta;
      converged = theta / (1 - theta) * size <= kKappa;
    }
    if (converged) {
      state_of(s, h, s.x.data(), true);  // s.a and s.err are already this s.x's (correction_size)
      return GSL_SUCCESS;
    }
    previous = size;
  }
  return GSL_CONTINUE;
}

// y at the step's end, its derivative (qdot from the kinematics of the layout, udot the solution,
// the quadratures' from the last evaluation) and the local error estimate (s.err, from the
// converged iteration's test at the same s.x). The quadrature rows
// (the drive's work under a prescribed motion) by the trapezoidal rule, second order as the
// scheme, with their derivative at the end from the last iteration's evaluation (within Newton's
// tolerance of the solution's); they do not enter F, so their error estimate is 0 (they do not
// steer the step).
void finish_step(State& s, double h, double* y, double* yerr, double* dydt_out) {
  const int m = s.m;
  const double* w1 = s.F.data() + 2 * m;  // the quadratures' derivatives, k rows
  for (int i = 0; i < s.k; ++i) s.trial[2 * m + i] = s.start.y[2 * m + i] + 0.5 * h * (s.start.w[i] + w1[i]);
  // Copies as loops (the same values): Eigen's dynamic-size assignments cost more than them here.
  std::copy(s.trial.data(), s.trial.data() + s.dim, y);
  if (dydt_out) {
    double* f = dydt_out;
    std::copy(s.trial.data() + m, s.trial.data() + 2 * m, f);
    std::copy(s.x.data(), s.x.data() + m, f + m);
    std::copy(w1, w1 + s.k, f + 2 * m);
    if (const int q = s.options.pose; q >= 0) {
      const double ct = std::cos(s.trial[q + 2]), st = std::sin(s.trial[q + 2]);
      s.theta_end = s.trial[q + 2];
      s.cos_end = ct;
      s.sin_end = st;
      s.have_end_trig = true;
      const double v1 = s.trial[m + q], v2 = s.trial[m + q + 1];
      f[q] = ct * v1 - st * v2;
      f[q + 1] = st * v1 + ct * v2;
    }
  }
  std::copy(s.err.data(), s.err.data() + s.dim, yerr);  // the converged iteration's estimate
}

void* alpha_alloc(std::size_t dim) {
  try {
    return new State(dim, 0);  // the layout's quadratures from configure_generalized_alpha
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

// The step's start: the last step's end when this step continues it, the same start when it
// retries it, else a fresh start with a = udot = F_u(t, y).
int set_start(State& s, double t, const double* y, const gsl_odeiv2_system* sys) {
  const Eigen::Map<const Eigen::VectorXd> yv(y, s.dim);
  if (s.end.valid && t == s.end.t && yv == s.end.y) {
    s.have_previous2 = s.have_previous && s.start.valid;
    if (s.have_previous2) {
      s.udot_previous2.swap(s.udot_previous);  // the history moves back a step
      s.h_previous2 = s.h_previous;
    }
    s.have_previous = s.start.valid;
    s.udot_previous = s.start.udot;
    s.h_previous = s.end.t - s.start.t;
    std::swap(s.start, s.end);
  } else if (!(s.start.valid && t == s.start.t && yv == s.start.y)) {
    ++s.counters.newton_iterations;  // one evaluation, counted with the iterations'
    if (const int status = GSL_ODEIV_FN_EVAL(sys, t, y, s.F.data()); status != GSL_SUCCESS) return status;
    s.start.t = t;
    s.start.y = yv;
    s.start.udot = s.F.segment(s.m, s.m);
    s.start.w = s.F.tail(s.k);
    s.start.a = s.start.udot;
    s.start.valid = true;
    s.have_previous = false;
    s.have_previous2 = false;
  }
  s.end.valid = false;
  return GSL_SUCCESS;
}

int alpha_apply(void* vstate, std::size_t, double t, double h, double y[], double yerr[], const double[],
                double dydt_out[], const gsl_odeiv2_system* sys) {
  State& s = *static_cast<State*>(vstate);
  s.counters.last_failed = false;
  if (const int status = set_start(s, t, y, sys); status != GSL_SUCCESS) return status;
  if (const int p = s.options.pose; p >= 0) {
    // A step that continues the last one starts at its end attitude: its cos and sin are known.
    const bool known = s.have_end_trig && std::memcmp(&y[p + 2], &s.theta_end, sizeof(double)) == 0;
    s.cos_start = known ? s.cos_end : std::cos(y[p + 2]);
    s.sin_start = known ? s.sin_end : std::sin(y[p + 2]);
  }
  set_weights(s, s.dim, h, y, nullptr);
  s.fresh_jacobian = false;
  if (!s.have_jacobian || s.refresh) {
    if (const int status = update_jacobian(s, t, y, sys); status != GSL_SUCCESS) return status;
    s.refresh = false;
  }
  // The kept matrix while it converges; a fresh Jacobian (at this step's start) when it does not;
  // GSL_FAILURE when not even that converges (evolve retries with half the step; at a fixed step
  // the driver reports it).
  for (;;) {
    if (!s.have_lu || std::abs(h / s.lu_h - 1) > kRefactorRatio) factorize(s, h);
    predict(s, h);
    const int status = iterate(s, t, h, sys);
    if (status == GSL_SUCCESS) break;
    if (status != GSL_CONTINUE) return status;  // an evaluation failed: GSL_FAILURE, or GSL_EBADFUNC
    ++s.counters.newton_failures;
    if (s.fresh_jacobian) {
      s.counters.last_failed = true;
      return GSL_FAILURE;
    }
    if (const int st = update_jacobian(s, t, y, sys); st != GSL_SUCCESS) return st;
  }
  s.refresh = s.theta > std::max(kRefreshTheta, 2 * s.theta_jacobian);
  finish_step(s, h, y, yerr, dydt_out);
  s.end.t = t + h;
  std::copy(s.trial.data(), s.trial.data() + s.dim, s.end.y.data());  // sized by State
  std::copy(s.a.data(), s.a.data() + s.m, s.end.a.data());
  std::copy(s.x.data(), s.x.data() + s.m, s.end.udot.data());
  std::copy(s.F.data() + 2 * s.m, s.F.data() + s.dim, s.end.w.data());
  s.end.valid = true;
  ++s.counters.steps;
  return GSL_SUCCESS;
}

int alpha_set_driver(void* vstate, const gsl_odeiv2_driver* d) {
  static_cast<State*>(vstate)->driver = d;
  return GSL_SUCCESS;
}

// A restart (the driver's, at a load breakpoint): the next step starts with a = udot there; the
// kept Jacobian and matrix stay.
int alpha_reset(void* vstate, std::size_t) {
  State& s = *static_cast<State*>(vstate);
  s.start.valid = s.end.valid = false;
  return GSL_SUCCESS;
}

// The error estimate is O(h^3).
unsigned int alpha_order(void*) { return 3; }

void alpha_free(void* vstate) { delete static_cast<State*>(vstate); }

// can_use_dydt_in 0: the stepper keeps udot_n itself (no evaluation at each step's start);
// dydt_out is exact up to the Newton tolerance.
const gsl_odeiv2_step_type kGeneralizedAlpha = {
    "generalized-alpha", 0,          1, &alpha_alloc, &alpha_apply, &alpha_set_driver, &alpha_reset,
    &alpha_order,        &alpha_free};

}  // namespace

const gsl_odeiv2_step_type* generalized_alpha_step_type() { return &kGeneralizedAlpha; }

void configure_generalized_alpha(gsl_odeiv2_step* step, const GeneralizedAlphaOptions& options) {
  if (!step || step->type != &kGeneralizedAlpha) return;
  State& s = *static_cast<State*>(step->state);
  if (options.quadratures != s.k) {
    const gsl_odeiv2_driver* driver = s.driver;
    s = State(static_cast<std::size_t>(s.dim), options.quadratures);
    s.driver = driver;
  }
  s.options = options;
  if (s.k != 0) s.options.mass_form = nullptr;  // the quadratures' derivatives come from F
  s.c = AlphaCoefficients(options.rho_infinity);
  s.start.valid = s.end.valid = false;
}

GeneralizedAlphaCounters generalized_alpha_counters(const gsl_odeiv2_step* step) {
  if (!step || step->type != &kGeneralizedAlpha) return {};
  return static_cast<const State*>(step->state)->counters;
}

}  // namespace flexkane
