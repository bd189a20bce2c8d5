#include "flexkane/prescribed_system.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"

namespace flexkane {

PrescribedSystem::PrescribedSystem(ModalSystem& full, const Scene& scene)
    : sys_(full),
      info_(full.info()),
      motion_(scene),
      n_(full.n()),
      m_(full.n() - 3),
      constant_elastic_block_(full.info().mass_elastic_columns_constant != 0) {
  const int n = n_, m = m_;
  q_.assign(n, 0.0);
  u_.assign(n, 0.0);
  a_.assign(n, 0.0);
  loads_.assign(std::max(1, info_.n_loads), 0.0);
  jacobian_work_.assign(static_cast<std::size_t>(4 * (2 * m + 1)), 0.0);
  Cf_ = Eigen::MatrixXd::Zero(n, 4);
  Mf_ = Eigen::MatrixXd::Zero(n, n + 1);
  rhs_e_ = Eigen::VectorXd::Zero(m);
  qdd_ = Eigen::VectorXd::Zero(m);
  // M at q = 0: its elastic block and the rigid rows' elastic columns.
  Eigen::MatrixXd M0 = Eigen::MatrixXd::Zero(n, n);
  check_kernel_status(info_, FK_KERNEL_mass, info_.mass(q_.data(), sys_.constants().data(), M0.data()));
  Mee_ = M0.topLeftCorner(m, m);
  llt_.compute(Mee_);
  if (llt_.info() != Eigen::Success)
    throw ModelError(std::string("the elastic block of the mass matrix of ") + info_.model +
                     " is not positive definite at rest");
  const Eigen::MatrixXd inv = llt_.solve(Eigen::MatrixXd::Identity(m, m));
  Mee_inv_rows_.resize(static_cast<std::size_t>(m * m));
  Mre0_rows_.resize(static_cast<std::size_t>(3 * m));
  for (int r = 0; r < m; ++r)
    for (int k = 0; k < m; ++k) Mee_inv_rows_[r * m + k] = inv(r, k);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < m; ++k) Mre0_rows_[r * m + k] = M0(n - 3 + r, k);
}

int PrescribedSystem::fail(FailureKind kind, std::string reason, double t) {
  failure_ = {kind, std::move(reason), t};
  return -1;
}

int PrescribedSystem::kernel_failed(fk_kernel id, int status, double t) {
  failure_ = kernel_failure(info_, id, status, t);
  return -1;
}

std::vector<double> PrescribedSystem::integrated_state(const std::vector<double>& state) const {
  std::vector<double> y(static_cast<std::size_t>(dimension()), 0.0);
  for (int i = 0; i < m_; ++i) {
    y[i] = state[i];
    y[m_ + i] = state[n_ + i];
  }
  return y;
}

int PrescribedSystem::model_state(double t, const double* y, double* state) {
  const std::vector<double> full = expand(t, y);
  std::copy(full.begin(), full.end(), state);
  return 0;
}

int PrescribedSystem::jacobian(double t, const double* y, double* dfdy, double* dfdt) {
  return central_difference_jacobian(*this, t, y, dfdy, dfdt, jacobian_work_.data());
}

std::vector<double> PrescribedSystem::expand(double t, const double* y) const {
  const int n = n_, m = m_;
  const RigidMotion rm = motion_.at(t);
  std::vector<double> full(static_cast<std::size_t>(2 * n), 0.0);
  for (int i = 0; i < m; ++i) {
    full[i] = y[i];
    full[n + i] = y[m + i];
  }
  full[n - 3] = rm.x;
  full[n - 2] = rm.y;
  full[n - 1] = rm.theta;
  full[2 * n - 3] = rm.v1;
  full[2 * n - 2] = rm.v2;
  full[2 * n - 1] = rm.omega;
  return full;
}

// Elastic accelerations (and, if asked, the drive's loads) at (t, y).
int PrescribedSystem::evaluate(double t, const double* y, double* qddot, DriveLoads* drive) {
  const int n = n_, m = m_;
  const double* c = sys_.constants().data();
  const RigidMotion rm = motion_.at(t);
  // Local pointers: the buffers do not alias, and the compiler may then keep them in registers.
  double* __restrict q = q_.data();
  double* __restrict u = u_.data();
  double* __restrict b = rhs_e_.data();
  for (int i = 0; i < m; ++i) {
    q[i] = y[i];
    u[i] = y[m + i];
  }
  q[n - 3] = rm.x;
  q[n - 2] = rm.y;
  q[n - 1] = rm.theta;
  u[n - 3] = rm.v1;
  u[n - 2] = rm.v2;
  u[n - 1] = rm.omega;
  const double a0 = rm.v1_dot, a1 = rm.v2_dot, a2 = rm.omega_dot;
  if (info_.n_loads > 0) sys_.loads_at(t, loads_.data());
  double g[3];  // rigid rows: (F1, F2, T_A) = M_re qddot + M_rr a_r - f_r
  if (constant_elastic_block_) {
    // M = M0 + [0 | C(q) - C0]: the rigid columns are all that depends on q. Plain loops: at
    // these sizes they beat Eigen's dynamic-size products.
    if (const int st = info_.rigid_columns_forcing(t, q, u, loads_.data(), c, Cf_.data()); st != FK_OK)
      return kernel_failed(FK_KERNEL_rigid_columns_forcing, st, t);
    const double* __restrict C = Cf_.data();  // n x 3, column-major
    const double* __restrict f = C + 3 * n;
    for (int r = 0; r < m; ++r) b[r] = f[r] - C[r] * a0 - C[n + r] * a1 - C[2 * n + r] * a2;
    const double* __restrict Mi = Mee_inv_rows_.data();
    for (int r = 0; r < m; ++r) {
      double sum = 0;
      for (int k = 0; k < m; ++k) sum += Mi[r * m + k] * b[k];
      qddot[r] = sum;
    }
    if (!drive) return 0;
    const double* __restrict Mre = Mre0_rows_.data();
    for (int k = 0; k < 3; ++k) {
      const int r = n - 3 + k;
      double sum = C[r] * a0 + C[n + r] * a1 + C[2 * n + r] * a2 - f[r];
      for (int j = 0; j < m; ++j) sum += Mre[k * m + j] * qddot[j];
      g[k] = sum;
    }
  } else {
    if (const int st = info_.mass_forcing(t, q, u, loads_.data(), c, Mf_.data()); st != FK_OK)
      return kernel_failed(FK_KERNEL_mass_forcing, st, t);
    const auto M = Mf_.leftCols(n);
    const double* __restrict f = Mf_.data() + n * n;
    for (int r = 0; r < m; ++r) b[r] = f[r] - M(r, n - 3) * a0 - M(r, n - 2) * a1 - M(r, n - 1) * a2;
    Mee_ = M.topLeftCorner(m, m);
    llt_.compute(Mee_);
    if (llt_.info() != Eigen::Success)
      return fail(FailureKind::singular_mass,
                  "the Cholesky factorization of the elastic block of M(q) failed (not positive definite)",
                  t);
    Eigen::Map<Eigen::VectorXd>(qddot, m).noalias() = llt_.solve(rhs_e_);
    if (!drive) return 0;
    for (int k = 0; k < 3; ++k) {
      const int r = n - 3 + k;
      double sum = M(r, n - 3) * a0 + M(r, n - 2) * a1 + M(r, n - 1) * a2 - f[r];
      for (int j = 0; j < m; ++j) sum += M(r, j) * qddot[j];
      g[k] = sum;
    }
  }
  drive->force_a1 = g[0];
  drive->force_a2 = g[1];
  drive->torque_root = g[2];
  drive->torque = g[2] + motion_.hub_radius() * g[1];
  drive->power = drive->torque * rm.omega;
  return 0;
}

int PrescribedSystem::rhs(double t, const double* y, double* dydt) {
  ++rhs_evals_;
  const int m = m_;
  DriveLoads d;
  if (evaluate(t, y, dydt + m, &d) != 0) return -1;
  for (int i = 0; i < m; ++i) dydt[i] = y[m + i];
  dydt[2 * m] = d.power;
  for (int i = 0; i < 2 * m + 1; ++i)
    if (!std::isfinite(dydt[i])) return fail(FailureKind::not_finite, "a derivative is not finite", t);
  return 0;
}

DriveLoads PrescribedSystem::drive(double t, const double* y) {
  DriveLoads d;
  qdd_.setZero();
  if (evaluate(t, y, qdd_.data(), &d) != 0) return DriveLoads{NAN, NAN, NAN, NAN, NAN};
  return d;
}

}  // namespace flexkane
