#include "flexkane/pinned_system.hpp"

#include <cmath>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"

namespace flexkane {

PinnedSystem::PinnedSystem(ModalSystem& full, const Scene& scene)
    : sys_(full),
      info_(full.info()),
      n_(full.n()),
      m_(full.n() - 3),
      x0_(scene.initial.x - scene.hub.radius * std::cos(scene.initial.theta)),
      y0_(scene.initial.y - scene.hub.radius * std::sin(scene.initial.theta)),
      theta0_(scene.initial.theta),
      stiffness_(scene.root.stiffness),
      damping_(scene.root.damping),
      radius_(scene.hub.present ? scene.hub.radius : 0.0),
      symmetric_(full.info().mass_symmetric != 0) {
  const int n = n_, k = m_ + 1;
  state_.assign(static_cast<std::size_t>(2 * n), 0.0);
  loads_.assign(static_cast<std::size_t>(std::max(1, info_.n_loads)), 0.0);
  jacobian_work_.assign(static_cast<std::size_t>(4 * 2 * k), 0.0);
  Mf_ = Eigen::MatrixXd::Zero(n, n + 1);
  M_ = Eigen::MatrixXd::Zero(k, k);
  b_ = Eigen::VectorXd::Zero(k);
  a_ = Eigen::VectorXd::Zero(k);
  // The pinned block at rest: its determinant's sign is the reference of the singularity check.
  Eigen::MatrixXd M0 = Eigen::MatrixXd::Zero(n, n);
  check_kernel_status(info_, FK_KERNEL_mass, info_.mass(state_.data(), sys_.constants().data(), M0.data()));
  Eigen::MatrixXd B(k, k);
  pinned_block(M0, B);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu0(B);
  const double det0 = lu0.determinant();
  if (!(std::isfinite(det0) && det0 != 0 && lu0.rcond() > 1e-14))
    throw ModelError(std::string("the pinned block of the mass matrix of ") + info_.model +
                     " is singular at rest");
  det0_sign_ = det0 > 0 ? 1 : -1;
}

void PinnedSystem::pinned_block(const Eigen::MatrixXd& mass, Eigen::MatrixXd& block) const {
  // R^T M R over the free speeds [q_e dot, w3]: w3's column and row take r times v2's (v1 = 0,
  // v2 = r w3 with the pin fixed).
  const int n = n_, m = m_, k = m + 1;
  const double rad = radius_;
  auto MR = [&](int row, int s) { return s < m ? mass(row, s) : mass(row, n - 1) + rad * mass(row, n - 2); };
  for (int r = 0; r < k; ++r)
    for (int s = 0; s < k; ++s) block(r, s) = r < m ? MR(r, s) : MR(n - 1, s) + rad * MR(n - 2, s);
}

int PinnedSystem::fail(FailureKind kind, std::string reason, double t) {
  failure_ = {kind, std::move(reason), t};
  return -1;
}

std::vector<double> PinnedSystem::integrated_state(const std::vector<double>& state) const {
  const int n = n_, m = m_;
  std::vector<double> y(static_cast<std::size_t>(dimension()), 0.0);
  for (int i = 0; i < m; ++i) {
    y[i] = state[i];
    y[m + 1 + i] = state[n + i];
  }
  y[m] = state[n - 1];
  y[2 * m + 1] = state[2 * n - 1];
  return y;
}

int PinnedSystem::model_state(double, const double* y, double* state) {
  const int n = n_, m = m_;
  for (int i = 0; i < 2 * n; ++i) state[i] = 0;
  for (int i = 0; i < m; ++i) {
    state[i] = y[i];
    state[n + i] = y[m + 1 + i];
  }
  state[n - 3] = x0_ + radius_ * std::cos(y[m]);  // O = H + r a1
  state[n - 2] = y0_ + radius_ * std::sin(y[m]);
  state[n - 1] = y[m];
  state[2 * n - 2] = radius_ * y[2 * m + 1];  // v1 = 0, v2 = r w3: H is fixed
  state[2 * n - 1] = y[2 * m + 1];
  return 0;
}

double PinnedSystem::spring_energy(const double* state) const {
  const double d = state[n_ - 1] - theta0_;
  return 0.5 * stiffness_ * d * d;
}

// The accelerations of the free speeds [q_e ddot, w3dot] at a model state.
int PinnedSystem::evaluate(double t, const double* state, double* accel) {
  const int n = n_, m = m_, k = m + 1;
  if (info_.n_loads > 0) sys_.loads_at(t, loads_.data());
  if (const int st =
          info_.mass_forcing(t, state, state + n, loads_.data(), sys_.constants().data(), Mf_.data());
      st != FK_OK) {
    failure_ = kernel_failure(info_, FK_KERNEL_mass_forcing, st, t);
    return -1;
  }
  pinned_block(Mf_, M_);  // the first n columns of [M | f]
  const double rad = radius_;
  for (int r = 0; r < k; ++r) b_[r] = r < m ? Mf_(r, n) : Mf_(n - 1, n) + rad * Mf_(n - 2, n);
  b_[m] += -stiffness_ * (state[n - 1] - theta0_) - damping_ * state[2 * n - 1];
  if (symmetric_) {
    llt_.compute(M_);
    if (llt_.info() != Eigen::Success)
      return fail(FailureKind::singular_mass, "the Cholesky factorization of the pinned block of M(q) failed",
                  t);
    a_ = llt_.solve(b_);
  } else {
    lu_.compute(M_);
    const double det = lu_.determinant();
    if (!(det * det0_sign_ > 0))
      return fail(FailureKind::singular_mass, "det of the pinned block of M(q) left its sign at rest", t);
    a_ = lu_.solve(b_);
  }
  for (int i = 0; i < k; ++i) accel[i] = a_[i];
  return 0;
}

int PinnedSystem::rhs(double t, const double* y, double* dydt) {
  ++rhs_evals_;
  const int m = m_, k = m + 1;
  model_state(t, y, state_.data());
  if (evaluate(t, state_.data(), dydt + k) != 0) return -1;
  for (int i = 0; i < k; ++i) dydt[i] = y[k + i];  // qdot_e, theta' = w3
  for (int i = 0; i < 2 * k; ++i)
    if (!std::isfinite(dydt[i])) return fail(FailureKind::not_finite, "a derivative is not finite", t);
  return 0;
}

int PinnedSystem::jacobian(double t, const double* y, double* dfdy, double* dfdt) {
  return central_difference_jacobian(*this, t, y, dfdy, dfdt, jacobian_work_.data());
}

Eigen::Vector2d PinnedSystem::reaction(double t, const double* state) {
  const int n = n_, m = m_;
  std::vector<double> accel(static_cast<std::size_t>(m + 1));
  if (evaluate(t, state, accel.data()) != 0) return {NAN, NAN};
  // Rows v1, v2: M_r,I udot_I - f_r is what the pin supplies (its generalized active force).
  Eigen::Vector2d R;
  for (int j = 0; j < 2; ++j) {
    const int r = n - 3 + j;
    double sum = -Mf_(r, n);
    for (int i = 0; i <= m; ++i)
      sum += (i < m ? Mf_(r, i) : Mf_(r, n - 1) + radius_ * Mf_(r, n - 2)) * accel[i];
    R[j] = sum;
  }
  return R;
}

}  // namespace flexkane
