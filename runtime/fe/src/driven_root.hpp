// The FE beam's left end driven by a prescribed motion (issue 16, motion.hpp): node 0's position
// follows O(t) and its slope r'(0) stays along a1(theta(t)) -- the lateral component a2 . r'(0)
// vanishes, the axial one (the root's axial strain) is free, as for the modal model's cantilever
// modes (s(0) = u2(0) = u2'(0) = 0). The three constraints replace three of node 0's four
// equations in every Newton iteration (scaled to forces); the fourth is the equilibrium along the
// free direction a1 . (residual of r'(0)) = 0. The residual of the unconstrained equations at
// node 0 is then what the drive supplies: a force F on the beam at O and, on the slope, a
// generalized force whose a2 component times |r'(0)| is the torque on the root cross section.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <optional>

#include "flexkane/fe.hpp"
#include "flexkane/motion.hpp"

namespace flexkane::fe {

class DrivenRoot {
 public:
  DrivenRoot(const Scene& scene, const Model& model);

  // Straight, unstressed beam at the motion's t = 0 attitude, and its rigid velocity field.
  Eigen::VectorXd initial_coordinates() const;
  Eigen::VectorXd initial_velocities(const Eigen::VectorXd& q0) const;
  // The constrained initial acceleration: M acc = rhs on the free equations, the root's
  // acceleration prescribed (O's, and a2 . r''(0) = Omega_dot for r'(0) = a1 at rest in A);
  // rhs = f_ext - f_int. Keeps the reaction M acc - rhs at node 0. Empty when the constrained
  // matrix is singular: a numerical failure at t0, which the run reports (exit 1), no exception.
  std::optional<Eigen::VectorXd> initial_acceleration(const Eigen::SparseMatrix<double>& M, const Eigen::VectorXd& rhs);

  // Replaces node 0's rows of the residual r (of the unconstrained equations at q) with the
  // constraints at time t_position and the equilibrium along a1(t_direction); the replaced
  // values (the drive's generalized forces on node 0, N) are kept as reaction().
  void constrain_residual(double t_position, double t_direction, const Eigen::VectorXd& q, Eigen::VectorXd& r);
  // The same rows of the iteration matrix K (its pattern holds node 0's 4 x 8 block).
  void constrain_tangent(double t_position, double t_direction, Eigen::SparseMatrix<double>& K) const;
  const Eigen::Vector4d& reaction() const { return reaction_; }

  // The drive's loads from a reaction at time t on configuration q: force on the beam at O in A,
  // torque on the root cross section, torque about the axis (N, N m).
  struct Loads {
    double force_a1 = 0, force_a2 = 0, torque_root = 0, torque = 0;
  };
  Loads loads(double t, const Eigen::VectorXd& q, const Eigen::Vector4d& reaction) const;

  // An accepted step q0 -> q1 (t0 -> t1) whose equations hold at t_equation, with reaction():
  // the drive's work grows by reaction . (q1 - q0) over the root's coordinates (midpoint: the
  // energy the scheme's discrete balance says the beam gained) or by the trapezoidal rule of the
  // last two reactions (generalized-alpha).
  void accept_step(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double t0, double t1, double t_equation,
                   bool midpoint);
  // The drive at a sample t inside the latest accepted step (t0, t1] on configuration q: the
  // reaction interpolated (or extrapolated) between the last two equation times, the work
  // between the step's ends. At t = 0 before any step: the initial reaction.
  Loads loads_at(double t, const Eigen::VectorXd& q) const;
  double work_at(double t) const;

  const PrescribedMotion& motion() const { return motion_; }

 private:
  const Model& model_;
  PrescribedMotion motion_;
  double k_position_, k_slope_;  // N/m and N: the constraint rows' scales
  Eigen::Vector4d reaction_ = Eigen::Vector4d::Zero();
  // The last two equation times and their reactions; the latest step's ends and the work there.
  double t_r0_ = 0, t_r1_ = 0, t_step0_ = 0, t_step1_ = 0, work0_ = 0, work1_ = 0;
  Eigen::Vector4d r0_ = Eigen::Vector4d::Zero(), r1_ = Eigen::Vector4d::Zero();
};

}  // namespace flexkane::fe
