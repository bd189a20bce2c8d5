// Time integration of the FE model: generalized-alpha (Arnold & Brüls 2007 form, Chung & Hulbert 1993
// parameters) or the energy-momentum midpoint rule (Simo & Tarnow 1992), Newton iterations on the
// consistent tangent, fixed or adaptive step, output sampling.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "driven_root.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/fe.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/ode_system.hpp"
#include "flexkane/sampling.hpp"
#include "flexkane/format.hpp"
#include "flexkane/generalized_alpha.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::fe {
namespace {

using Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

std::string fmt(double x) { return format_g(x); }

// LU factorization with partial pivoting of a band matrix (kl sub- and ku super-diagonals), in the
// manner of LAPACK's dgbtf2: the Newton matrices of the beam are banded (half-bandwidth 7) unless a
// follower force couples a distant element to the left end's slope.
class BandedLU {
 public:
  // Bandwidths of A's pattern.
  static int bandwidth(const SpMat& A) {
    int w = 0;
    for (int k = 0; k < A.outerSize(); ++k)
      for (SpMat::InnerIterator it(A, k); it; ++it)
        w = std::max(w, std::abs(static_cast<int>(it.row() - it.col())));
    return w;
  }
  explicit BandedLU(int n, int kl)
      : n_(n), kl_(kl), w_(3 * kl + 1), a_(static_cast<std::size_t>(n) * w_), piv_(n) {}

  // Row i keeps the columns i - kl .. i + 2 kl (fill-in from row interchanges included).
  double& at(int i, int j) { return a_[static_cast<std::size_t>(i) * w_ + (j - i + kl_)]; }

  bool factorize(const SpMat& A) {
    std::fill(a_.begin(), a_.end(), 0.0);
    for (int k = 0; k < A.outerSize(); ++k)
      for (SpMat::InnerIterator it(A, k); it; ++it)
        at(static_cast<int>(it.row()), static_cast<int>(it.col())) = it.value();
    for (int k = 0; k < n_; ++k) {
      const int last = std::min(n_ - 1, k + kl_);
      int p = k;
      for (int i = k + 1; i <= last; ++i)
        if (std::abs(at(i, k)) > std::abs(at(p, k))) p = i;
      piv_[k] = p;
      if (!(std::abs(at(p, k)) > 0) || !std::isfinite(at(p, k))) return false;
      const int jend = std::min(n_ - 1, k + 2 * kl_);
      if (p != k)
        for (int j = k; j <= jend; ++j) std::swap(at(k, j), at(p, j));
      const double inv = 1.0 / at(k, k);
      for (int i = k + 1; i <= last; ++i) {
        const double l = (at(i, k) *= inv);
        if (l == 0.0) continue;
        for (int j = k + 1; j <= jend; ++j) at(i, j) -= l * at(k, j);
      }
    }
    return true;
  }

  VectorXd solve(VectorXd b) {
    for (int k = 0; k < n_; ++k) {
      if (piv_[k] != k) std::swap(b[k], b[piv_[k]]);
      for (int i = k + 1; i <= std::min(n_ - 1, k + kl_); ++i) b[i] -= at(i, k) * b[k];
    }
    for (int k = n_ - 1; k >= 0; --k) {
      double x = b[k];
      for (int j = k + 1; j <= std::min(n_ - 1, k + 2 * kl_); ++j) x -= at(k, j) * b[j];
      b[k] = x / at(k, k);
    }
    return b;
  }

 private:
  int n_, kl_, w_;
  std::vector<double> a_;
  std::vector<int> piv_;
};

// The Newton matrix's solver: banded LU when the pattern is narrow, sparse LU otherwise.
class NewtonSolver {
 public:
  explicit NewtonSolver(const SpMat& pattern) {
    const int w = BandedLU::bandwidth(pattern);
    if (w <= 16) {
      band_.emplace(static_cast<int>(pattern.rows()), w);
    } else {
      lu_.analyzePattern(pattern);
    }
  }
  bool factorize(const SpMat& A) {
    if (band_) return band_->factorize(A);
    lu_.factorize(A);
    return lu_.info() == Eigen::Success;
  }
  VectorXd solve(const VectorXd& b) { return band_ ? band_->solve(b) : VectorXd(lu_.solve(b)); }
  const char* kind() const { return band_ ? "banded LU" : "sparse LU"; }

 private:
  std::optional<BandedLU> band_;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu_;
};

// Generalized-alpha coefficients (Chung & Hulbert 1993 in terms of rho_infinity), the modal
// stepper's too.
using Alpha = AlphaCoefficients;

struct State {
  double t = 0;
  VectorXd q, v, acc, a;  // coordinates, velocities, accelerations, pseudo-accelerations
};

// A pinned root (issue 27): node 0's position held at O's initial position, its slope free. The
// two constraints replace node 0's position equations in every Newton iteration (scaled to
// forces, as the driven root's); the pin's force is what those equations leave unbalanced.
//
// A pinned hub of radius r > 0 holds its centre H = r(0) - r r'(0), and the root's slope keeps
// |r'(0)| = 1 (docs/systems.md, "Hub"): the hub's mass (Model::add_rigid_body) is the quadratic
// form 1/2 m |r_dot - r r'_dot|^2 + 1/2 J |r'_dot|^2, the rigid body's energy only where
// |r'(0)| = 1; without that constraint a hub's J makes r'(0) a free particle that stretches
// instead of turning (measured: O moved on a straight line at its initial velocity, the root
// angle 0.89 rad off the driven root's after 1 s). Three constraints then: c = r(0) - r r'(0) - H0
// (multiplier l on the position rows, -r l on the slope rows) and 1/2 (|r'(0)|^2 - 1) (multiplier
// along r'(0) on the slope rows); node 0's four rows become c (2), the equilibrium normal to
// r'(0), n . (R_slope + r R_position) = 0 with n = (-y', x'), and |r'(0)|^2 - 1 = 0. What this
// neglects is the root's own axial strain at s = 0 (EA-limited).
class PinnedRoot {
 public:
  PinnedRoot(const Scene& scene, const Model& model)
      : r_(scene.hub.present ? scene.hub.radius : 0.0),
        x0_(scene.initial.x - r_ * std::cos(scene.initial.theta)),
        y0_(scene.initial.y - r_ * std::sin(scene.initial.theta)),
        k_(scene.beam.EA / (model.nodes()[1] - model.nodes()[0])),
        k_slope_(scene.beam.EA) {}
  void constrain_residual(const VectorXd& q, VectorXd& r) const {
    r[2] += r_ * r[0];
    r[3] += r_ * r[1];
    r[0] = k_ * (q[0] - r_ * q[2] - x0_);
    r[1] = k_ * (q[1] - r_ * q[3] - y0_);
    if (r_ == 0) return;
    slope_residual_ = {r[2], r[3]};  // for the tangent's d n / dq term
    r[2] = -q[3] * slope_residual_[0] + q[2] * slope_residual_[1];
    r[3] = k_slope_ * 0.5 * (q[2] * q[2] + q[3] * q[3] - 1);
  }
  // The same rows of K at the q of the latest constrain_residual (Newton evaluates the residual,
  // then the tangent, at one iterate).
  void constrain_tangent(SpMat& K, const VectorXd& q) const {
    for (int col = 0; col < K.outerSize(); ++col) {
      double* p[4] = {nullptr, nullptr, nullptr, nullptr};
      for (SpMat::InnerIterator it(K, col); it; ++it)
        if (it.row() < 4) p[it.row()] = &it.valueRef();
      if (p[2] && p[0]) *p[2] += r_ * *p[0];
      if (p[3] && p[1]) *p[3] += r_ * *p[1];
      for (int i = 0; i < 2; ++i)
        if (p[i]) *p[i] = col == i ? k_ : col == i + 2 ? -r_ * k_ : 0.0;
      if (r_ == 0 || !p[2] || !p[3]) continue;
      const double k2 = *p[2], k3 = *p[3];
      *p[2] = -q[3] * k2 + q[2] * k3 + (col == 2 ? slope_residual_[1] : col == 3 ? -slope_residual_[0] : 0.0);
      *p[3] = col == 2 ? k_slope_ * q[2] : col == 3 ? k_slope_ * q[3] : 0.0;
    }
  }
  // M acc = rhs with the pinned point's acceleration zero (and, with a hub, r'(0) . r''(0) =
  // -|r'_dot(0)|^2, the second derivative of |r'(0)|^2 = 1, and the equilibrium normal to r'(0)).
  std::optional<VectorXd> initial_acceleration(const SpMat& M, const VectorXd& rhs, const VectorXd& q,
                                               const VectorXd& v) const {
    std::vector<Eigen::Triplet<double>> trip;
    const double nx = -q[3], ny = q[2];
    for (int k = 0; k < M.outerSize(); ++k)
      for (SpMat::InnerIterator it(M, k); it; ++it) {
        const int row = static_cast<int>(it.row());
        const double value = it.value();
        if (r_ == 0) {
          if (row >= 2) trip.emplace_back(row, k, value);
          if (row < 2) trip.emplace_back(row + 2, k, r_ * value);
          continue;
        }
        if (row >= 4) trip.emplace_back(row, k, value);
        // Row 2: n . (M_slope + r M_position) acc.
        if (row == 0 || row == 1) trip.emplace_back(2, k, r_ * (row == 0 ? nx : ny) * value);
        if (row == 2 || row == 3) trip.emplace_back(2, k, (row == 2 ? nx : ny) * value);
      }
    for (int i = 0; i < 2; ++i) {
      trip.emplace_back(i, i, 1.0);
      if (r_ != 0) trip.emplace_back(i, i + 2, -r_);
    }
    VectorXd b = rhs;
    b[0] = b[1] = 0;
    if (r_ == 0) {
      b[2] = rhs[2];
      b[3] = rhs[3];
    } else {
      b[2] = nx * (rhs[2] + r_ * rhs[0]) + ny * (rhs[3] + r_ * rhs[1]);
      trip.emplace_back(3, 2, q[2]);
      trip.emplace_back(3, 3, q[3]);
      b[3] = -(v[2] * v[2] + v[3] * v[3]);
    }
    SpMat A(M.rows(), M.cols());
    A.setFromTriplets(trip.begin(), trip.end());
    Eigen::SparseLU<SpMat> lu(A);
    if (lu.info() != Eigen::Success) return std::nullopt;
    return VectorXd(lu.solve(b));
  }

 private:
  double r_, x0_, y0_, k_, k_slope_;
  mutable Eigen::Vector2d slope_residual_ = Eigen::Vector2d::Zero();
};

// One time step of the scheme: the Newton iterations on the consistent tangent, and the local error
// estimate the adaptive step control uses.
class TimeStepper {
 public:
  // root: the left end driven by a prescribed motion, or null (free flight).
  TimeStepper(const Scene& scene, const Model& model, fe::Scheme scheme, DrivenRoot* root, const PinnedRoot* pin)
      : scene_(scene),
        model_(model),
        scheme_(scheme),
        root_(root),
        pin_(pin),
        alpha_(scene.fe.rho_infinity),
        eta_(scene.damping.eta_EI),
        loads_(resolve_loads(scene)),
        P_(load_pattern(scene, model)) {
    M_in_P_ = P_;
    M_in_P_.coeffs().setZero();
    const SpMat& M = model.mass();
    for (int k = 0; k < M.outerSize(); ++k)
      for (SpMat::InnerIterator it(M, k); it; ++it) M_in_P_.coeffRef(it.row(), it.col()) = it.value();
    K_ = P_;
  }

  // Consistent initial acceleration: M acc0 = f_ext(q0, t0) - f_int(q0).
  bool initialize(State& s, std::string& why) {
    VectorXd f_int, f_ext = VectorXd::Zero(model_.dofs());
    model_.internal_force(s.q, f_int, nullptr);
    if (eta_ > 0) model_.damping_force(s.q, s.v, eta_, f_int, nullptr, 0.0);
    add_load_forces(scene_, loads_, model_, s.q, s.t, f_ext, nullptr);
    add_root_torque(scene_, s.q, s.v, f_ext, nullptr, 0.0);
    ++residuals_;
    Eigen::SimplicialLDLT<SpMat> chol(model_.mass());
    if (chol.info() != Eigen::Success) {
      why = "the mass matrix is not positive definite";
      return false;
    }
    if (root_) {
      const std::optional<VectorXd> acc = root_->initial_acceleration(model_.mass(), f_ext - f_int);
      if (!acc) {
        why = "the driven root's initial acceleration is singular";
        return false;
      }
      s.acc = *acc;
    } else if (pin_) {
      const std::optional<VectorXd> acc = pin_->initial_acceleration(model_.mass(), f_ext - f_int, s.q, s.v);
      if (!acc) {
        why = "the pinned root's initial acceleration is singular";
        return false;
      }
      s.acc = *acc;
    } else {
      s.acc = chol.solve(f_ext - f_int);
    }
    s.a = s.acc;
    return s.acc.allFinite() || (why = "the initial acceleration is not finite", false);
  }

  // One step of size h from s to out. Returns false (with why) when Newton does not converge.
  bool step(const State& s, double h, State& out, std::string& why) {
    return scheme_ == fe::Scheme::energy_momentum ? step_energy_momentum(s, h, out, why)
                                                  : step_generalized_alpha(s, h, out, why);
  }

  // Generalized-alpha (Arnold & Brüls 2007): M acc_{n+1} + f_int(q_{n+1}) = f_ext(q_{n+1}, t_{n+1}),
  //   (1 - am) a_{n+1} + am a_n = (1 - af) acc_{n+1} + af acc_n,
  //   q_{n+1} = q_n + h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1},
  //   v_{n+1} = v_n + h (1 - gamma) a_n + h gamma a_{n+1};
  // Newton on q_{n+1} with acc += bp dq, v += gp dq; S = bp M + K_int - d f_ext / dq.
  bool step_generalized_alpha(const State& s, double h, State& out, std::string& why) {
    const Alpha& A = alpha_;
    const double bp = (1 - A.am) / (A.beta * h * h * (1 - A.af));
    const double gp = A.gamma / (A.beta * h);
    out.t = s.t + h;
    out.acc = s.acc;  // predictor: constant acceleration
    out.a = ((1 - A.af) * out.acc + A.af * s.acc - A.am * s.a) / (1 - A.am);
    out.q = s.q + h * s.v + (h * h * (0.5 - A.beta)) * s.a + (h * h * A.beta) * out.a;
    out.v = s.v + (h * (1 - A.gamma)) * s.a + (h * A.gamma) * out.a;
    const SpMat& M = model_.mass();
    const bool ok = newton(
        out.q,
        [&](VectorXd& r, double& scale) {
          VectorXd f_int, f_ext = VectorXd::Zero(model_.dofs());
          model_.internal_force(out.q, f_int, nullptr);
          if (eta_ > 0) model_.damping_force(out.q, out.v, eta_, f_int, nullptr, 0.0);
          add_load_forces(scene_, loads_, model_, out.q, out.t, f_ext, nullptr);
          add_root_torque(scene_, out.q, out.v, f_ext, nullptr, 0.0);
          const VectorXd inertia = M * out.acc;
          r = inertia + f_int - f_ext;
          scale = std::max({inertia.norm(), f_int.norm(), f_ext.norm()});
          if (root_) root_->constrain_residual(out.t, out.t, out.q, r);
          if (pin_) pin_->constrain_residual(out.q, r);
        },
        [&](SpMat& K) {
          VectorXd f_int, scratch = VectorXd::Zero(model_.dofs());
          model_.internal_force(out.q, f_int, &K);
          if (eta_ > 0) model_.damping_force(out.q, out.v, eta_, scratch, &K, gp);
          add_load_forces(scene_, loads_, model_, out.q, out.t, scratch, &K);
          add_root_torque(scene_, out.q, out.v, scratch, &K, gp);
          K.coeffs() += bp * M_in_P_.coeffs();
          if (root_) root_->constrain_tangent(out.t, out.t, K);
          if (pin_) pin_->constrain_tangent(K, out.q);
        },
        [&](const VectorXd& dq) {
          out.q += dq;
          out.v += gp * dq;
          out.acc += bp * dq;
        },
        why);
    out.a = ((1 - A.af) * out.acc + A.af * s.acc - A.am * s.a) / (1 - A.am);
    return ok;
  }

  // Energy-momentum midpoint rule (Simo & Tarnow 1992, discrete gradient of Gonzalez 1996):
  //   q_{n+1} - q_n = h (v_n + v_{n+1}) / 2,
  //   M (v_{n+1} - v_n) / h + f_bar(q_n, q_{n+1}) = f_ext(q_{n+1/2}, t_{n+1/2}),
  // with f_bar . (q_{n+1} - q_n) = U(q_{n+1}) - U(q_n): energy, linear and angular momentum are
  // conserved exactly (to the Newton tolerance) once the loads vanish, with no numerical dissipation.
  // Newton on q_{n+1}: S = 2 M / h^2 + d f_bar / d q_{n+1} - 1/2 d f_ext / dq.
  bool step_energy_momentum(const State& s, double h, State& out, std::string& why) {
    out.t = s.t + h;
    const double tm = s.t + 0.5 * h;
    out.q = s.q + h * s.v + (0.5 * h * h) * s.acc;  // predictor
    const SpMat& M = model_.mass();
    const auto velocity = [&] { out.v = (2 / h) * (out.q - s.q) - s.v; };
    velocity();
    const bool ok = newton(
        out.q,
        [&](VectorXd& r, double& scale) {
          VectorXd f_int, f_ext = VectorXd::Zero(model_.dofs());
          const VectorXd qm = 0.5 * (s.q + out.q);
          model_.discrete_internal_force(s.q, out.q, f_int, nullptr);
          // Kelvin-Voigt at the midpoint with the mean rate: it takes out h v_bar . f_d >= 0 per step.
          if (eta_ > 0) model_.damping_force(qm, (out.q - s.q) / h, eta_, f_int, nullptr, 0.0);
          add_load_forces(scene_, loads_, model_, qm, tm, f_ext, nullptr);
          // The spring and damper at the midpoint, with the step's mean rate (q_{n+1} - q_n) / h.
          add_root_torque(scene_, qm, (out.q - s.q) / h, f_ext, nullptr, 0.0);
          const VectorXd inertia = M * ((out.v - s.v) / h);
          r = inertia + f_int - f_ext;
          scale = std::max({inertia.norm(), f_int.norm(), f_ext.norm()});
          if (root_) root_->constrain_residual(out.t, tm, out.q, r);
          if (pin_) pin_->constrain_residual(out.q, r);
        },
        [&](SpMat& K) {
          VectorXd f_int, scratch = VectorXd::Zero(model_.dofs());
          const VectorXd qm = 0.5 * (s.q + out.q);
          add_load_forces(scene_, loads_, model_, qm, tm, scratch, &K);
          add_root_torque(scene_, qm, (out.q - s.q) / h, scratch, &K, 2.0 / h);
          if (eta_ > 0) model_.damping_force(qm, (out.q - s.q) / h, eta_, scratch, &K, 2.0 / h);
          K.coeffs() *= 0.5;  // d q_{n+1/2} / d q_{n+1} = 1/2
          model_.discrete_internal_force(s.q, out.q, f_int, &K);
          K.coeffs() += (2 / (h * h)) * M_in_P_.coeffs();
          if (root_) root_->constrain_tangent(out.t, tm, K);
          if (pin_) pin_->constrain_tangent(K, out.q);
        },
        [&](const VectorXd& dq) {
          out.q += dq;
          velocity();
        },
        why);
    out.acc = (out.v - s.v) / h;
    out.a = out.acc;
    return ok;
  }

  // The residual's rigid-body part: resultant force and moment about O* / L (N). The round-off in
  // the internal forces has none (they are exactly self-equilibrated: B annihilates translations,
  // and psi is rotation invariant), so this part can meet the tolerance when the whole cannot.
  double rigid_part(const VectorXd& q, const VectorXd& r) const {
    double fx = 0, fy = 0, m = 0;
    for (int k = 0; k < r.size(); k += 2) {
      if (k % 4 == 0) fx += r[k], fy += r[k + 1];
      m += q[k] * r[k + 1] - q[k + 1] * r[k];
    }
    return std::sqrt(fx * fx + fy * fy + (m / scene_.beam.L) * (m / scene_.beam.L));
  }

  // Newton iterations: residual(r, scale) evaluates the residual and its force scale, tangent(K)
  // adds the iteration matrix into the zeroed pattern K, update(dq) applies an increment to q.
  // Converged when |r| <= newton_tol * scale; or, when round-off keeps |r| above that (stiff beams:
  // the strains carry an error of eps |x| / h, times EA), after at least one Newton step, when |r|
  // is at the round-off level and either has stopped falling (a step reduced it by less than 10x)
  // or its rigid-body part, which carries no round-off, meets the tolerance; or when the increment
  // is at the round-off level of q.
  template <class Residual, class Tangent, class Update>
  bool newton(const VectorXd& q, Residual residual, Tangent tangent, Update update, std::string& why) {
    VectorXd r;
    double previous = std::numeric_limits<double>::infinity();
    for (int it = 0; it <= scene_.fe.newton_max_iterations; ++it) {
      double scale = 0;
      residual(r, scale);
      ++residuals_;
      const double res = r.norm();
      const double tol = scene_.fe.newton_tol * scale;
      if (!std::isfinite(res)) {
        why = "the residual is not finite after " + std::to_string(it) + " Newton iterations";
        return false;
      }
      if (res <= tol) return true;
      const double noise = model_.force_roundoff(q);
      if (it > 0 && res <= noise && (res > 0.1 * previous || rigid_part(q, r) <= tol)) return true;
      if (it == scene_.fe.newton_max_iterations) {
        why = "no convergence in " + std::to_string(it) + " Newton iterations (residual " + fmt(res) +
              " N, tolerance " + fmt(tol) + " N, round-off level " + fmt(noise) + " N)";
        return false;
      }
      previous = res;
      K_.coeffs().setZero();
      tangent(K_);
      ++factorizations_;
      if (!solver_.factorize(K_)) {
        why = "the Newton iteration matrix is singular";
        return false;
      }
      const VectorXd dq = -solver_.solve(r);
      if (!dq.allFinite()) {
        why = "the Newton increment is not finite";
        return false;
      }
      ++newton_iterations_;
      update(dq);
      if (dq.lpNorm<Eigen::Infinity>() <=
          64 * std::numeric_limits<double>::epsilon() * std::max(1.0, q.lpNorm<Eigen::Infinity>()))
        return true;
    }
    return false;
  }

  // Local error estimate of the step s -> out (h^2 (beta - 1/6) (a_{n+1} - a_n)), normalized by the
  // tolerance: atol + rtol L for positions, atol + rtol for slopes. <= 1 accepts the step.
  double error_norm(const State& s, const State& out, double h) const {
    // The midpoint rule's error constant is that of the trapezoidal rule (beta = 1/4).
    const double c = h * h * ((scheme_ == fe::Scheme::energy_momentum ? 0.25 : alpha_.beta) - 1.0 / 6.0);
    const double L = scene_.beam.L;
    double e = 0;
    for (int i = 0; i < model_.dofs(); ++i) {
      const double tol = scene_.integrator.atol + scene_.integrator.rtol * ((i % 4) < 2 ? L : 1.0);
      e = std::max(e, std::abs(c * (out.a[i] - s.a[i])) / tol);
    }
    return e;
  }

  // max |q_i - q_ref_i| over the coordinates in the units of error_norm.
  double position_error_norm(const VectorXd& q, const VectorXd& q_ref) const {
    const double L = scene_.beam.L;
    double e = 0;
    for (int i = 0; i < model_.dofs(); ++i) {
      const double tol = scene_.integrator.atol + scene_.integrator.rtol * ((i % 4) < 2 ? L : 1.0);
      e = std::max(e, std::abs(q[i] - q_ref[i]) / tol);
    }
    return e;
  }

  // An accepted step s -> out: the driven root's reaction refers to t_{n+1} (generalized-alpha) or
  // to the midpoint (energy-momentum).
  void accepted(const State& s, const State& out) {
    const bool midpoint = scheme_ == fe::Scheme::energy_momentum;
    if (root_) root_->accept_step(s.q, out.q, s.t, out.t, midpoint ? 0.5 * (s.t + out.t) : out.t, midpoint);
  }

  long residuals() const { return residuals_; }
  long newton_iterations() const { return newton_iterations_; }
  long factorizations() const { return factorizations_; }
  const char* linear_solver() const { return solver_.kind(); }

 private:
  const Scene& scene_;
  const Model& model_;
  fe::Scheme scheme_;
  DrivenRoot* root_;
  const PinnedRoot* pin_;  // null: the root is not pinned
  Alpha alpha_;
  double eta_ = 0;  // Kelvin-Voigt time (s), [beam] eta_EI
  std::vector<ResolvedHistory> loads_;  // the scaled chains resolved once
  SpMat P_, M_in_P_, K_;
  NewtonSolver solver_{P_};
  long residuals_ = 0, newton_iterations_ = 0, factorizations_ = 0;
};

double unwrap(double raw, double previous) {
  const double two_pi = 2 * std::numbers::pi;
  return raw + two_pi * std::round((previous - raw) / two_pi);
}

State initial_state(const Scene& scene, const Model& model, const DrivenRoot* root) {
  State s;
  s.t = 0;
  s.q = root ? root->initial_coordinates() : model.straight(scene.initial.x, scene.initial.y, scene.initial.theta);
  // A pinned hub holds its centre: O on its rim moves at r omega a2.
  const double r = scene.root.kind == Root::Kind::pinned && scene.hub.present ? scene.hub.radius : 0.0;
  const double th = scene.initial.theta, w = scene.initial.omega;
  s.v = root ? root->initial_velocities(s.q)
             : model.rigid_velocity(s.q, scene.initial.vx - r * w * std::sin(th), scene.initial.vy + r * w * std::cos(th), w);
  return s;
}

// The FE run's samples: the step's end state, or cubic Hermite interpolation in time inside the
// step (q from q, v at both ends; v from its derivative), with theta unwrapped against the step's
// start to stay continuous.
class Sampler {
 public:
  // root: the driven left end (null: free flight); states: where to keep q at every sample (null:
  // not kept).
  Sampler(const Scene& scene, const Model& model, History& history, const DrivenRoot* root,
          std::vector<std::vector<double>>* states)
      : scene_(scene),
        model_(model),
        root_(root),
        recorder_(history, {.centre_of_mass = true, .drive = root != nullptr},
                  SampleTimes{scene.output.t_end, scene.output.interval}.count()),
        theta_(scene.initial.theta),
        states_(states),
        q_(model.dofs()),
        v_(model.dofs()),
        Mv_(model.dofs()) {}

  // The sample at ts of the accepted step s -> next: next's state (at_end), else interpolated.
  void sample(double ts, const State& s, const State& next, bool at_end) {
    double theta = theta_;
    if (at_end) {
      record(ts, next.q, next.v, theta);
      return;
    }
    const double h = next.t - s.t;
    const double x = (ts - s.t) / h, x2 = x * x;
    // In the sampler's own vectors: a sample allocates nothing but its history row.
    interpolate_q(s, next, ts, q_);
    v_ = ((6 * x2 - 6 * x) / h) * (s.q - next.q) + (3 * x2 - 4 * x + 1) * s.v + (3 * x2 - 2 * x) * next.v;
    record(ts, q_, v_, theta);
  }
  void keep_velocities() { velocities_ = true; }
  // After the samples of a step: its end state's angle is the reference for the next step's.
  void advance(const State& end) { theta_ = unwrap(tip_outputs(model_, end.q).theta, theta_); }

  // Cubic Hermite in time from q, v at the step's ends.
  static VectorXd interpolated_q(const State& s, const State& next, double t) {
    VectorXd q;
    interpolate_q(s, next, t, q);
    return q;
  }
  static void interpolate_q(const State& s, const State& next, double t, VectorXd& q) {
    const double h = next.t - s.t;
    const double x = (t - s.t) / h, x2 = x * x, x3 = x2 * x;
    q = (2 * x3 - 3 * x2 + 1) * s.q + (x3 - 2 * x2 + x) * h * s.v + (-2 * x3 + 3 * x2) * next.q +
        (x3 - x2) * h * next.v;
  }

 private:
  // theta_reference: the continuous angle near t, replaced by this sample's.
  void record(double t, const VectorXd& q, const VectorXd& v, double& theta_reference) {
    const TipOutputs o = tip_outputs(model_, q);
    Sample s;
    s.t = t;
    s.x_left = o.x_left;
    s.y_left = o.y_left;
    s.theta = theta_reference = unwrap(o.theta, theta_reference);
    s.tip_lateral = o.tip_lateral;
    s.tip_axial = o.tip_axial;
    // The rate of the left-end slope's angle: (g x g') / |g|^2.
    const Eigen::Vector2d g0 = q.segment<2>(2), gd0 = v.segment<2>(2);
    s.omega = (g0[0] * gd0[1] - g0[1] * gd0[0]) / g0.squaredNorm();
    const Eigen::Vector2d p = model_.linear_momentum(v);
    s.momentum_n1 = p[0];
    s.momentum_n2 = p[1];
    Mv_.noalias() = model_.mass() * v;
    s.angular_momentum = model_.angular_momentum_of(q, Mv_);
    s.kinetic_energy = model_.kinetic_energy_of(v, Mv_);
    // With gravity or a root spring the column holds the whole potential energy (docs/systems.md),
    // as the modal runs' does.
    s.strain_energy = model_.strain_energy(q) + root_spring_energy(scene_, q);
    if (scene_.gravity.present) s.strain_energy += model_.gravity_potential(q, scene_.gravity.gx, scene_.gravity.gy);
    const Eigen::Vector2d cm = model_.centre_of_mass(q);
    s.x_cm = cm[0];
    s.y_cm = cm[1];
    if (root_) {
      const DrivenRoot::Loads d = root_->loads_at(t, q);
      s.drive_torque = d.torque;
      s.drive_torque_root = d.torque_root;
      s.drive_force_a1 = d.force_a1;
      s.drive_force_a2 = d.force_a2;
      s.drive_work = root_->work_at(t);
    }
    recorder_.record(s);
    if (states_) {
      states_->emplace_back(q.data(), q.data() + q.size());
      if (velocities_) states_->back().insert(states_->back().end(), v.data(), v.data() + v.size());
    }
  }

  const Scene& scene_;
  const Model& model_;
  const DrivenRoot* root_;  // null: free flight
  Recorder recorder_;
  double theta_;  // the continuous angle at the latest accepted step
  std::vector<std::vector<double>>* states_;
  bool velocities_ = false;  // each kept state is [q, v] (Options::keep_velocities)
  VectorXd q_, v_, Mv_;      // an interpolated sample's q and v, and M v of every sample
};

// Step sizes: fixed (t_n = n h exactly, no drift, the last step clipped to t_end), or adaptive
// (the local error estimate against rtol/atol; a step never crosses t_stop, a load breakpoint or
// the end time, and the output interval does not limit it: the samples are interpolated inside
// the steps).
class StepSizes {
 public:
  explicit StepSizes(const Scene& scene)
      : scene_(scene),
        adaptive_(scene.fe.adaptive),
        size_(scene.fe.time_step),
        t_tol_(1e-12 * std::max(1.0, scene.output.t_end)) {}

  bool adaptive() const { return adaptive_; }
  double t_tol() const { return t_tol_; }

  // The next trial step from s after `steps` accepted ones, toward t_stop (adaptive only).
  double trial(const State& s, long steps, double t_stop) const {
    const double t_end = scene_.output.t_end;
    double h;
    if (adaptive_) {
      h = size_;
      if (s.t + h > t_stop - t_tol_) h = t_stop - s.t;
    } else {
      h = std::min(static_cast<double>(steps + 1) * scene_.fe.time_step, t_end) - s.t;
    }
    if (s.t + h > t_end - t_tol_) h = t_end - s.t;
    return h;
  }

  // A rejected trial of size h: Newton did not converge, or (converged) the error estimate
  // err > 1. Returns false when the next trial would fall below the floor (at time t).
  bool reject(double h, bool converged, double err, double t) {
    size_ = converged ? h * std::clamp(0.8 * std::cbrt(1 / err), 0.2, 0.9) : 0.25 * h;
    just_rejected_ = true;
    return !(size_ < scene_.integrator.step_floor || size_ < 1e-14 * std::max(1.0, t));
  }

  // An accepted step of size h with error estimate err: control for a third-order local error,
  // growing by at most 1.5, and not right after a rejection.
  void accept(double h, double err) {
    if (adaptive_)
      size_ = h * std::clamp(0.8 * std::cbrt(1 / std::max(err, 1e-12)), 0.2, just_rejected_ ? 1.0 : 1.5);
    just_rejected_ = false;
  }

 private:
  const Scene& scene_;
  bool adaptive_;
  double size_, t_tol_;
  bool just_rejected_ = false;
};

// What the stepping loop counts, for the summary.
struct StepStatistics {
  long steps = 0, rejected = 0;
  int max_newton_iterations = 0;
  double min_step = std::numeric_limits<double>::infinity(), max_step = 0;
};

// The FE as the sampling loop steps it (sampling.hpp): trial steps until one is accepted (Newton
// converged, and in adaptive mode the error estimate within the tolerance), the samples inside it.
// With interpolation_errors, also measures the interpolation at every interpolated sample
// (Options::measure_interpolation).
class FeStepping : public SteppedMethod {
 public:
  FeStepping(const Scene& scene, TimeStepper& stepper, Sampler& sampler, State start,
             std::vector<double>* interpolation_errors)
      : scene_(scene),
        stepper_(stepper),
        sampler_(sampler),
        sizes_(scene),
        times_{scene.output.t_end, scene.output.interval},
        s_(std::move(start)),
        interpolation_errors_(interpolation_errors) {}

  Failure step(double t_stop) override;
  double t() const override { return s_.t; }
  long steps() const override { return stats_.steps; }
  double time_tolerance() const override { return sizes_.t_tol() + 1e-9 * h_; }
  Failure sample(double ts, bool at_step_end) override {
    sampler_.sample(ts, at_step_end ? s_ : prev_, s_, at_step_end);
    ++samples_;
    return {};
  }
  const State& state() const { return s_; }  // the latest accepted state
  const StepStatistics& statistics() const { return stats_; }

 private:
  void probe_interpolation(const State& s, const State& next);

  const Scene& scene_;
  TimeStepper& stepper_;
  Sampler& sampler_;
  StepSizes sizes_;
  SampleTimes times_;
  State prev_, s_, next_;  // the latest accepted step prev_ -> s_, and a trial's scratch
  double h_ = 0;           // s, the latest accepted step's size
  long samples_ = 0;       // samples recorded: the index of the next one
  StepStatistics stats_;
  std::vector<double>* interpolation_errors_;
};

Failure FeStepping::step(double t_stop) {
  if (stats_.steps > 0) sampler_.advance(s_);
  while (true) {
    if (stats_.steps >= scene_.integrator.step_budget)
      return {FailureKind::step_budget,
              "the step budget of " + std::to_string(scene_.integrator.step_budget) +
                  " steps ran out at t = " + fmt(s_.t) + " s",
              s_.t};
    const double h = sizes_.trial(s_, stats_.steps, t_stop);
    const long iterations_before = stepper_.newton_iterations();
    std::string newton_why;
    const bool converged = stepper_.step(s_, h, next_, newton_why);
    const double err = converged && sizes_.adaptive() ? stepper_.error_norm(s_, next_, h) : 0.0;
    if (!converged || err > 1) {
      if (!sizes_.adaptive())
        return {FailureKind::newton,
                "Newton failed in the step from t = " + fmt(s_.t) + " s (h = " + fmt(h) + " s): " + newton_why,
                s_.t};
      ++stats_.rejected;
      if (!sizes_.reject(h, converged, err, s_.t))
        return {converged ? FailureKind::step_floor : FailureKind::newton,
                "the step fell below the floor of " + fmt(scene_.integrator.step_floor) +
                    " s at t = " + fmt(s_.t) + " s" + (converged ? "" : " (Newton: " + newton_why + ")"),
                s_.t};
      continue;
    }
    ++stats_.steps;
    stats_.max_newton_iterations = std::max(stats_.max_newton_iterations,
                                            static_cast<int>(stepper_.newton_iterations() - iterations_before));
    stats_.min_step = std::min(stats_.min_step, h);
    stats_.max_step = std::max(stats_.max_step, h);
    sizes_.accept(h, err);
    if (next_.t > scene_.output.t_end - sizes_.t_tol()) next_.t = scene_.output.t_end;
    // Before any probe: a probe's Newton solve overwrites the driven root's last reaction.
    stepper_.accepted(s_, next_);
    h_ = h;
    if (interpolation_errors_) probe_interpolation(s_, next_);
    std::swap(prev_, s_);
    std::swap(s_, next_);
    return {};
  }
}

// The samples strictly inside the accepted step s -> next (interpolated ones), each against one
// step of the scheme from s to it.
void FeStepping::probe_interpolation(const State& s, const State& next) {
  for (long k = samples_;; ++k) {
    const double ts = times_(k);
    if (ts >= next.t - sizes_.t_tol() - 1e-9 * (next.t - s.t)) break;
    if (!(ts > s.t)) continue;
    State probe;
    std::string why;
    if (stepper_.step(s, ts - s.t, probe, why))
      interpolation_errors_->push_back(stepper_.position_error_norm(Sampler::interpolated_q(s, next, ts), probe.q));
  }
}

void summarize(RunResult& result, const Scene& scene, const Model& model, const Options& options,
               const TimeStepper& stepper, const StepStatistics& stats, const Failure& stop,
               double t_reached) {
  result.ok = !stop.failed();
  result.failure = to_string(stop.kind);
  result.reason = stop.reason;
  result.signal = stop.signal;
  result.t_reached = t_reached;
  result.steps = stats.steps;
  result.rhs_evals = stepper.residuals();
  result.extra = {
      {"elements", model.elements()},
      {"nodes", model.nodes().size()},
      {"dofs", model.dofs()},
      {"formulation", "planar ANCF cable (cubic Hermite, Euler-Bernoulli, no rotary inertia)"},
      {"scheme", scheme_name(options.scheme)},
      {"integrator", options.scheme == Scheme::energy_momentum
                         ? "energy-momentum midpoint rule (Simo-Tarnow), Newton on the consistent tangent"
                         : "generalized-alpha (Arnold-Bruls form), Newton on the consistent tangent"},
      {"rho_infinity", scene.fe.rho_infinity},
      {"time_step", scene.fe.time_step},
      {"adaptive", scene.fe.adaptive},
      {"newton_tol", scene.fe.newton_tol},
      {"newton_iterations", stepper.newton_iterations()},
      {"max_newton_iterations_in_a_step", stats.max_newton_iterations},
      {"factorizations", stepper.factorizations()},
      {"linear_solver", stepper.linear_solver()},
      {"rejected_steps", stats.rejected},
      {"min_step", stats.steps ? stats.min_step : 0.0},
      {"max_step", stats.max_step}};
}

}  // namespace

Scheme parse_scheme(const std::string& name) {
  if (const auto s = parse_choice<FeScheme>(name)) return *s;
  throw ModelError("fe.scheme: expected " + choice_list<FeScheme>() + ", got '" + name + "'");
}

std::string scheme_name(Scheme s) { return to_string(s); }

RunResult simulate(const Scene& scene) { return simulate(scene, Options{scene.fe.scheme}); }

Eigen::VectorXd initial_state(const Scene& scene, const Model& model) {
  std::optional<DrivenRoot> root;
  if (scene.motion.kind == Motion::Kind::prescribed) root.emplace(scene, model);
  const State s = initial_state(scene, model, root ? &*root : nullptr);
  Eigen::VectorXd y(s.q.size() + s.v.size());
  y << s.q, s.v;
  return y;
}

Model scene_model(const Scene& scene) {
  std::vector<double> load_points;
  // A distributed load's span ends are nodes, so that no element carries the load's jump.
  for (const Load& l : scene.loads)
    if (l.kind == Load::Kind::distributed) load_points.insert(load_points.end(), {l.from, l.to});
    else load_points.push_back(l.location);
  Model model(scene.beam, make_mesh(scene.beam.L, scene.fe.elements, load_points));
  if (scene.tip.present)
    model.add_rigid_body(static_cast<int>(model.nodes().size()) - 1, scene.tip.mass, scene.tip.inertia, scene.tip.offset);
  if (scene.hub.present) model.add_rigid_body(0, scene.hub.mass, scene.hub.inertia, -scene.hub.radius);
  return model;
}

RunResult simulate(const Scene& scene, const Options& options) {
  // The scene's own checks (scene_io.cpp), those of method fe: one validation for every front.
  Scene as_fe = scene;
  as_fe.method = Method::fe;
  validate_scene(as_fe);
  const Model model = scene_model(scene);
  RunResult result;
  result.method = "fe";
  std::optional<DrivenRoot> root;  // a prescribed motion drives the left end
  if (scene.motion.kind == Motion::Kind::prescribed) root.emplace(scene, model);
  DrivenRoot* driven = root ? &*root : nullptr;
  std::optional<PinnedRoot> pin;  // [root] type = "pinned"
  if (scene.root.kind == Root::Kind::pinned) pin.emplace(scene, model);
  Sampler sampler(scene, model, result.history, driven, options.keep_states ? &result.states : nullptr);
  if (options.keep_velocities) sampler.keep_velocities();
  TimeStepper stepper(scene, model, options.scheme, driven, pin ? &*pin : nullptr);
  State s = initial_state(scene, model, driven);

  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  Failure stop;
  std::string why;
  std::vector<double> interpolation_errors;
  const bool measure = options.measure_interpolation && scene.fe.adaptive;
  std::optional<FeStepping> stepping;
  if (stepper.initialize(s, why)) {
    stepping.emplace(scene, stepper, sampler, std::move(s), measure ? &interpolation_errors : nullptr);
    stop = step_and_sample(*stepping, scene,
                           {.stop_at_samples = options.stop_at_samples && scene.fe.adaptive,
                            .keep_interrupted = options.keep_interrupted,
                            .progress = options.progress})
               .failure;
    if (stop.kind == FailureKind::interrupted) stop.reason += " at t = " + fmt(stop.t) + " s";
  } else {
    stop = {FailureKind::not_finite, why, s.t};
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.cpu_s = thread_cpu_seconds() - cpu0;
  const StepStatistics none;
  summarize(result, scene, model, options, stepper, stepping ? stepping->statistics() : none, stop,
            stepping ? stepping->state().t : s.t);
  if (measure) {
    std::sort(interpolation_errors.begin(), interpolation_errors.end());
    const std::vector<double>& e = interpolation_errors;
    result.extra["interpolation_error"] = {
        {"samples", e.size()},
        {"max", e.empty() ? 0.0 : e.back()},
        {"median", e.empty() ? 0.0 : e[e.size() / 2]},
        {"unit", "atol + rtol L (positions), atol + rtol (slopes): the step control's"}};
  }
  return result;
}

}  // namespace flexkane::fe
