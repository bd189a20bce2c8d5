// The modal system under a prescribed overall motion (issue 16, motion.hpp): the rigid speeds
// v1, v2, w3 and their derivatives are given functions of time, so of Kane's equations
// M(q) udot = f only the elastic rows are integrated,
//
//   M_ee(q) qddot = f_e(t, q, u) - M_er(q) a_r(t),      a_r = (v1dot, v2dot, w3dot),
//
// and the rigid rows give what the drive must supply (its generalized active forces: a force on
// the beam at O along a1, a2 and a torque on the left-end cross section about a3):
//
//   (F1, F2, T_A) = M_re(q) qddot + M_rr(q) a_r - f_r,
//   drive torque about the axis  T = T_A + r F2,   drive power  T Omega = T_A w3 + F . v_O.
//
// Partitioned in the runtime from the free model's kernels, so every variant (present,
// present-sym, classical, and any later one) works unchanged. For present and classical M_ee is
// M0's elastic block, constant (M1 lives in the rigid columns), so it is factorized once and a
// prescribed motion cannot make M singular; present-sym's M_ee(q) is factorized (Cholesky) at
// every evaluation. The drive's work int T Omega dt is integrated with the elastic state.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "flexkane/modal_system.hpp"
#include "flexkane/motion.hpp"

namespace flexkane {

// What the drive supplies at one instant.
struct DriveLoads {
  double force_a1 = 0, force_a2 = 0;  // N, the hub's force on the beam at O, in frame A
  double torque_root = 0;             // N m, the hub's torque on the left-end cross section (T_A)
  double torque = 0;                  // N m, about the axis: T_A + r F2 (what a motor supplies)
  double power = 0;                   // W, torque * Omega
};

class PrescribedSystem final : public OdeSystem {
 public:
  // full: the free model bound to the scene (kernels, constants, loads); motion from the scene.
  PrescribedSystem(ModalSystem& full, const Scene& scene);

  // State y = [q_e (m), qdot_e (m), drive work W (J)], q_e = the elastic coordinates.
  int dimension() const override { return 2 * m_ + 1; }
  // Second order: qdot_e = u_e on every row, and the work a quadrature (generalized_alpha.hpp).
  int planar_pose_index() const override { return -1; }
  int quadrature_rows() const override { return 1; }
  int elastic() const { return m_; }
  // y' = F(t, y); 0, or -1 after recording a Failure (never throws).
  int rhs(double t, const double* y, double* dydt) override;
  // No emitted Jacobian: central differences of rhs.
  int jacobian(double t, const double* y, double* dfdy, double* dfdt) override;
  // The free model's full state [q, u] at (t, y): the rigid part from the motion.
  int model_dimension() const override { return 2 * n_; }
  int model_state(double t, const double* y, double* state) override;
  std::vector<double> expand(double t, const double* y) const;
  // The elastic part of a model state, with no work done yet (the undeformed state at rest in A
  // for the model's initial state).
  std::vector<double> integrated_state(const std::vector<double>& state) const override;
  // The drive's loads at (t, y) (solves for qddot again; for samples, not the hot path).
  DriveLoads drive(double t, const double* y);

  const PrescribedMotion& motion() const { return motion_; }
  const Failure& failure() const override { return failure_; }
  void clear_failure() override {
    failure_ = {};
    sys_.clear_failure();
  }
  long rhs_evaluations() const override { return rhs_evals_; }

 private:
  int evaluate(double t, const double* y, double* qddot, DriveLoads* drive);
  int fail(FailureKind kind, std::string reason, double t);
  int kernel_failed(fk_kernel id, int status, double t);  // records kernel_failure; returns -1

  ModalSystem& sys_;
  const fk_model_info& info_;
  PrescribedMotion motion_;
  int n_, m_;
  bool constant_elastic_block_;  // M_ee = M0_ee (present, classical)
  Failure failure_;
  long rhs_evals_ = 0;
  // Work buffers (allocated once).
  std::vector<double> q_, u_, loads_, a_, jacobian_work_;
  // From the combined kernels (kernel_abi.h): [C | f] (n x 4, the rigid columns and the forcing)
  // for a constant elastic block, else [M | f] (n x (n + 1), present-sym).
  Eigen::MatrixXd Cf_, Mf_;
  // The constant elastic block's inverse and M0's rigid rows in its elastic columns, row-major.
  std::vector<double> Mee_inv_rows_, Mre0_rows_;
  Eigen::MatrixXd Mee_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd rhs_e_, qdd_;
};

}  // namespace flexkane
