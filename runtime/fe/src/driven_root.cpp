#include "driven_root.hpp"

#include <Eigen/SparseLU>
#include <cmath>
#include <vector>

namespace flexkane::fe {

DrivenRoot::DrivenRoot(const Scene& scene, const Model& model)
    : model_(model),
      motion_(scene),
      k_position_(scene.beam.EA / (model.nodes()[1] - model.nodes()[0])),
      k_slope_(scene.beam.EA) {}

Eigen::VectorXd DrivenRoot::initial_coordinates() const {
  const RigidMotion m = motion_.at(0.0);
  return model_.straight(m.x, m.y, m.theta);
}

Eigen::VectorXd DrivenRoot::initial_velocities(const Eigen::VectorXd& q0) const {
  const RigidMotion m = motion_.at(0.0);
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  // v_O = v1 a1 + v2 a2 in N.
  return model_.rigid_velocity(q0, m.v1 * c - m.v2 * s, m.v1 * s + m.v2 * c, m.omega);
}

std::optional<Eigen::VectorXd> DrivenRoot::initial_acceleration(const Eigen::SparseMatrix<double>& M,
                                                                const Eigen::VectorXd& rhs) {
  const RigidMotion m = motion_.at(0.0);
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < M.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) {
      const int row = static_cast<int>(it.row());
      if (row >= 4) trip.emplace_back(row, k, it.value());
      if (row == 2) trip.emplace_back(2, k, c * it.value());  // a1 . (rows of r'(0))
      if (row == 3) trip.emplace_back(2, k, s * it.value());
    }
  trip.emplace_back(0, 0, 1.0);
  trip.emplace_back(1, 1, 1.0);
  trip.emplace_back(3, 2, -s);  // a2 . r''(0)
  trip.emplace_back(3, 3, c);
  Eigen::SparseMatrix<double> A(M.rows(), M.cols());
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd b = rhs;
  // a_O = (v1dot - w3 v2) a1 + (v2dot + w3 v1) a2 (Eq. 5), in N.
  const double a1 = m.v1_dot - m.omega * m.v2, a2 = m.v2_dot + m.omega * m.v1;
  b[0] = a1 * c - a2 * s;
  b[1] = a1 * s + a2 * c;
  b[2] = c * rhs[2] + s * rhs[3];
  b[3] = m.omega_dot;  // r'(0) = p a1 with p = 1, pdot = 0: a2 . r'' = 2 pdot Omega + p Omega_dot
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(A);
  if (lu.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd acc = lu.solve(b);
  reaction_ = (M * acc - rhs).head<4>();
  r0_ = r1_ = reaction_;
  return acc;
}

void DrivenRoot::constrain_residual(double t_position, double t_direction, const Eigen::VectorXd& q,
                                    Eigen::VectorXd& r) {
  reaction_ = r.head<4>();
  const RigidMotion mp = motion_.at(t_position), md = motion_.at(t_direction);
  r[0] = k_position_ * (q[0] - mp.x);
  r[1] = k_position_ * (q[1] - mp.y);
  r[2] = std::cos(md.theta) * reaction_[2] + std::sin(md.theta) * reaction_[3];
  r[3] = k_slope_ * (-std::sin(mp.theta) * q[2] + std::cos(mp.theta) * q[3]);
}

void DrivenRoot::constrain_tangent(double t_position, double t_direction, Eigen::SparseMatrix<double>& K) const {
  const double tp = motion_.at(t_position).theta, td = motion_.at(t_direction).theta;
  const double c = std::cos(td), s = std::sin(td), a2x = -std::sin(tp), a2y = std::cos(tp);
  for (int col = 0; col < K.outerSize(); ++col) {
    double* p[4] = {nullptr, nullptr, nullptr, nullptr};
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, col); it; ++it)
      if (it.row() < 4) p[it.row()] = &it.valueRef();
    const double v2 = p[2] ? *p[2] : 0.0, v3 = p[3] ? *p[3] : 0.0;
    if (p[2]) *p[2] = c * v2 + s * v3;
    if (p[0]) *p[0] = col == 0 ? k_position_ : 0.0;
    if (p[1]) *p[1] = col == 1 ? k_position_ : 0.0;
    if (p[3]) *p[3] = col == 2 ? k_slope_ * a2x : col == 3 ? k_slope_ * a2y : 0.0;
  }
}

DrivenRoot::Loads DrivenRoot::loads(double t, const Eigen::VectorXd& q, const Eigen::Vector4d& R) const {
  const double th = motion_.at(t).theta, c = std::cos(th), s = std::sin(th);
  Loads out;
  out.force_a1 = c * R[0] + s * R[1];
  out.force_a2 = -s * R[0] + c * R[1];
  out.torque_root = std::hypot(q[2], q[3]) * (-s * R[2] + c * R[3]);
  out.torque = out.torque_root + motion_.hub_radius() * out.force_a2;
  return out;
}

void DrivenRoot::accept_step(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double t0, double t1,
                             double t_equation, bool midpoint) {
  const Eigen::Vector4d dq = q1.head<4>() - q0.head<4>();
  work0_ = work1_;
  work1_ += midpoint ? reaction_.dot(dq) : 0.5 * (r1_ + reaction_).dot(dq);
  t_step0_ = t0;
  t_step1_ = t1;
  t_r0_ = t_r1_;
  r0_ = r1_;
  t_r1_ = t_equation;
  r1_ = reaction_;
}

DrivenRoot::Loads DrivenRoot::loads_at(double t, const Eigen::VectorXd& q) const {
  const double x = t_r1_ > t_r0_ ? (t - t_r0_) / (t_r1_ - t_r0_) : 1.0;
  return loads(t, q, r0_ + x * (r1_ - r0_));
}

double DrivenRoot::work_at(double t) const {
  const double x = t_step1_ > t_step0_ ? (t - t_step0_) / (t_step1_ - t_step0_) : 1.0;
  return work0_ + x * (work1_ - work0_);
}

}  // namespace flexkane::fe
