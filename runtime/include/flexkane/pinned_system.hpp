// The modal system on a pinned root (issue 27, [root] type = "pinned"): the left end O is fixed in
// N (v_O = 0, so v1 = v2 = 0 for every attitude) and the angle theta is free. The constraint is
// holonomic and the remaining generalized speeds (the elastic ones and w3) keep their partial
// velocities, so Kane's equations of the pinned beam are the free model's rows and columns of
// those speeds (Kane & Levinson, Dynamics, sec. 6.1, constrained systems):
//
//   M_II(q) udot_I = f_I(t, q, u) + tau e_w3,   I = {q1dot.., q2dot.., w3},
//   tau = -stiffness (theta - theta0) - damping w3   (the root's torsional spring and damper),
//
// with x*, y* held at O's position and v1 = v2 = 0 in the kernels' inputs. With a hub of radius
// r the pin holds the hub's centre H = O - r a1 instead: v_H = v1 a1 + (v2 - r w3) a2 = 0, so
// v1 = 0 and v2 = r w3, u = R u_I with R's w3 column e_w3 + r e_v2, and the equations are
// R^T M R udot_I = R^T f (+ tau e_w3); O then moves on the circle x* = x_H + r cos theta.
// Partitioned in the
// runtime from the free model's kernels, so every variant works unchanged; the spring acts on
// the root cross section A, whose partial angular velocity is 1 for w3 and 0 for the others.
// The rows of v1 and v2 give the pin's force on the beam (reaction()).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "flexkane/modal_system.hpp"

namespace flexkane {

class PinnedSystem final : public OdeSystem {
 public:
  // full: the free model bound to the scene; the pin at the scene's initial (x, y), theta0 the
  // initial angle (the spring's rest angle).
  PinnedSystem(ModalSystem& full, const Scene& scene);

  // State y = [q_e (m), theta (rad), qdot_e (m/s), w3 (rad/s)], q_e the elastic coordinates.
  int dimension() const override { return 2 * (m_ + 1); }
  int planar_pose_index() const override { return -1; }  // thetadot = w3: every row qdot = u
  int rhs(double t, const double* y, double* dydt) override;                     // 0, or -1 with a Failure
  int jacobian(double t, const double* y, double* dfdy, double* dfdt) override;  // central differences
  int model_dimension() const override { return 2 * n_; }
  int model_state(double t, const double* y, double* state) override;
  std::vector<double> integrated_state(const std::vector<double>& state) const override;

  // The spring's potential 1/2 stiffness (theta - theta0)^2 at a model state (J).
  double spring_energy(const double* state) const;
  // The pin's force on the beam (at O, or on the hub at its centre), in A (N), at a model state
  // (solves again; for samples).
  Eigen::Vector2d reaction(double t, const double* state);

  const Failure& failure() const override { return failure_; }
  void clear_failure() override {
    failure_ = {};
    sys_.clear_failure();
  }
  long rhs_evaluations() const override { return rhs_evals_; }

 private:
  int evaluate(double t, const double* state, double* accel);  // accel: m + 1 values
  // The pinned block R^T M R (k x k) of a mass matrix whose first n columns are M.
  void pinned_block(const Eigen::MatrixXd& mass, Eigen::MatrixXd& block) const;
  int fail(FailureKind kind, std::string reason, double t);

  ModalSystem& sys_;
  const fk_model_info& info_;
  int n_, m_;
  double x0_, y0_, theta0_, stiffness_, damping_;
  double radius_;  // the hub's radius (0 without a hub): the pin holds H = O - radius a1
  bool symmetric_;
  double det0_sign_ = 1;
  Failure failure_;
  long rhs_evals_ = 0;
  std::vector<double> state_, loads_, jacobian_work_;
  Eigen::MatrixXd Mf_, M_;
  Eigen::VectorXd b_, a_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace flexkane
