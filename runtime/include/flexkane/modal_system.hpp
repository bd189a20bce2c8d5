// A kernel set bound to a scene: the first-order system y' = F(t, y) that GSL integrates
// (ModalSystem), and the same system with its stretch modes condensed (CondensedStretch); both
// are OdeSystems (ode_system.hpp).
//
// State y = [q (n), u (n)] in the ABI's order (see kernel_abi.h). Each evaluation computes
// M(q) and f, solves M udot = f, and checks the mass matrix; nothing is allocated here.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "flexkane/kernel_abi.h"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/motion.hpp"
#include "flexkane/ode_system.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

// MassSolve (how M udot = f is solved) is a scene choice: flexkane/choices.hpp.

// Load magnitudes resolved once into the kernel's load slots (T, Ra1, Ra2, Rn1, Rn2; the hub's Th,
// Rha1, Rha2, Rhn1, Rhn2). Gravity is a kernel property (ParameterInputs), not a slot.
// The kernel input a load goes into: T, Ra1 .. Rn2 on the beam, Th, Rha1 .. Rhn2 on the hub,
// Da1 .. Dn2 for a distributed load (the one mapping; linearize uses it too).
const char* kernel_load_slot(const Load& l);

class KernelLoads {
 public:
  KernelLoads() = default;
  // Throws ModelError if the scene has loads the kernel does not carry, or two
  // torques (or forces) at different points.
  KernelLoads(const fk_model_info& info, const Scene& scene);
  void evaluate(double t, double* loads) const;
  double torque_location() const { return dT_; }
  double force_location() const { return dR_; }
  // The distributed loads' span [from, to] (one per kernel set), m.
  double span_from() const { return dD0_; }
  double span_to() const { return dD1_; }

 private:
  struct Term {
    int slot;
    const TimeHistory* history;
    double factor;
  };
  std::vector<Term> terms_;
  int n_slots_ = 0;
  double dT_ = 0, dR_ = 0;
  double dD0_ = 0, dD1_ = 0;
};

// The Failure of a kernel call that did not return FK_OK at time t (s): kind out_of_domain for
// FK_OUT_OF_DOMAIN, else kernel_failed; the reason names the kernel and the model.
Failure kernel_failure(const fk_model_info& info, fk_kernel id, int status, double t);

// Work vectors of the rcond estimate at every sample (ModalSystem::mass_health).
struct RcondWork {
  Eigen::VectorXd v, sign, old_sign, t;
};

class ModalSystem final : public OdeSystem {
 public:
  // The mode functions are the scene's family for this set (make_mode_family(scene,
  // info.n_bending)): every consumer of the system (runs, linear models, Python's model()) uses the
  // run's family through family().
  ModalSystem(const fk_model_info& info, const Scene& scene, MassSolve solve = MassSolve::automatic);
  const ModeFamily& family() const { return *family_; }

  const fk_model_info& info() const { return info_; }
  int n() const { return n_; }
  int dimension() const override { return 2 * n_; }
  int planar_pose_index() const override { return n_ - 3; }  // xs, ys, theta are the last coordinates
  MassSolve mass_solve() const { return solve_; }

  // y' = F(t, y). Returns 0, or -1 after recording a Failure (never throws): a kernel that
  // does not return FK_OK (kernel_failure), or a mass matrix that fails its check. Checks the
  // sign of det M(q) against q = 0 (present, classical) or the Cholesky factorization
  // (present-sym) at every evaluation; the reciprocal-condition floor costs several solves, so
  // the driver checks it at every output sample instead (check_conditioning).
  int rhs(double t, const double* y, double* dydt) override;
  // rcond(M(q)) (LU estimate, the same for every solve strategy) against the floor; returns 0
  // or -1 after recording a singular_mass Failure. Writes the det ratio and rcond it found. Without
  // `values` (no mass_rcond column) the estimate is made only where none of rcond_lower_bounds
  // already clears the floor; *rcond is then NaN (the check's outcome is the same).
  // M: M(q) at y, n x n, already evaluated by mass_sample (mass_outputs' first part), else null.
  int check_conditioning(double t, const double* y, double* det_ratio, double* rcond, bool values = true,
                         const double* M = nullptr);
  // A sample's outputs (as outputs) and its check (as check_conditioning, *healthy whether it
  // passed). Where the set has mass_outputs (kernel_abi.h), one kernel call gives the outputs and
  // the check's M (mass_sample's: the same M, bounds and floor). Returns the outputs' status; where
  // it is not FK_OK, no check ran (the outputs kernel's status, as without the row).
  int sample(double t, const double* y, double* out, double* det_ratio, double* rcond, bool values,
             bool* healthy);
  // Lower bounds of rcond(M(q)) in the 1-norm for the M(q) of the last mass_health or
  // check_conditioning that evaluated M itself (not sample's M, which stays in its own buffer),
  // never above Eigen's estimate (which underestimates ||M^-1||); 0 where one
  // cannot be formed (n > 40, a zero pivot; ldlt: M not symmetric or not positive definite).
  // structured (present, classical with the structured solve: M(q) = M0 + dC E^T): Woodbury's
  // M^-1 = M0^-1 - M0^-1 dC K^-1 E^T M0^-1 with K = I + E^T M0^-1 dC (3 x 3), so ||M^-1||_1 <=
  // ||M0^-1||_1 (1 + ||dC||_1 ||K^-1||_1 ||E^T M0^-1||_1), and ||M||_1 exactly from M0's elastic
  // columns and M's rigid ones: K from M0^-1's three rigid rows, no factorization of M.
  // ldlt and lu_comparison: the comparison-matrix bounds of M = L D L^T and of P M = L U (two
  // triangular solves); lu_inverses: ||U^-1|| ||L^-1|| by the inverses' columns.
  // check_conditioning without values tries them in this order (docs/kernel_bench.md).
  struct RcondBounds {
    double structured = 0, ldlt = 0, lu_comparison = 0, lu_inverses = 0;
  };
  RcondBounds rcond_lower_bounds() const;
  // The largest of them.
  double rcond_lower_bound() const;
  // dF/dy (row-major, 2n x 2n, as GSL wants) and dF/dt. Returns 0 or -1 like rhs.
  int jacobian(double t, const double* y, double* dfdy, double* dfdt) override;
  // The mass form (ode_system.hpp) where M is solved by the small Cholesky (L D L^T) solve: the
  // symmetric field and present-sym sets up to 24 coordinates; not the LU and structured solves.
  bool has_mass_form() const override;
  int mass_residual(double t, const double* y, const double* udot, bool refactor, double* r) override;

  // The integrated state is the model state.
  int model_dimension() const override { return 2 * n_; }
  int model_state(double t, const double* y, double* state) override;
  std::vector<double> integrated_state(const std::vector<double>& state) const override { return state; }

  // FK_OUTPUT_* quantities at a state. Returns the outputs kernel's status (FK_OK, else
  // kernel_failure says why).
  int outputs(const double* y, double* out) const;
  // det M(q) / det M(0) and the reciprocal condition number of M(q) (L1 estimate). Returns the
  // mass kernel's status; when it is not FK_OK, both are NaN.
  // M: M(q) at y already evaluated by mass_sample (as check_conditioning's), else null.
  int mass_health(const double* y, double* det_ratio, double* rcond, const double* M = nullptr) const;
  // Smallest singular value of M(q) (an SVD: for charts, not for the hot path). Throws
  // KernelError when the mass kernel does not return FK_OK.
  double mass_smallest_singular_value(const double* y) const;

  // The equations of motion M(q) udot = f(t, q, u), qdot = kinematics(q, u), as the kernels give
  // them (q, u in the ABI's order: info().coordinate_names, speed_names). Each returns the
  // kernel's status (FK_OK, else kernel_status_message says why) and writes every entry.
  // M: n x n, column-major (kg, kg m, kg m^2 by the speeds' units).
  int mass(const double* q, double* M) const;
  // f: n values (N, N m), with the scene's loads at t.
  int forcing(double t, const double* q, const double* u, double* f) const;
  // qdot: n values (the rigid rows turn v1, v2 in A into xs', ys' in N).
  int kinematics(const double* q, const double* u, double* qdot) const;

  // Initial state from the scene (undeformed; rigid velocities resolved into frame A).
  std::vector<double> initial_state(const Scene& scene) const;

  const Failure& failure() const override { return failure_; }
  void clear_failure() override { failure_ = {}; }
  long rhs_evaluations() const override { return rhs_evals_; }
  long jacobian_evaluations() const { return jac_evals_; }
  double rcond_floor() const { return rcond_floor_; }

  // The kernel's load vector at time t (N m, N).
  void loads_at(double t, double* loads) const { loads_.evaluate(t, loads); }

  const std::vector<double>& constants() const { return c_; }
  // Damping (issue 27, docs/damping.md): the modal dashpots c2_k = 2 zeta_k sqrt(K_kk M0_kk) from
  // the scene's [damping] ratios (K_kk = int EI phi2_k''^2, M0_kk the model's mass at rest);
  // empty without ratios.
  const std::vector<double>& modal_dashpots() const { return c2_; }

 private:
  int fail(FailureKind kind, std::string reason, double t);
  // Records kernel_failure(id, status, t); returns -1.
  int kernel_failed(fk_kernel id, int status, double t);
  // c2_ from the ratios and the model's M0 and K_kk, then the constants again with them.
  void set_modal_dashpots(const std::vector<double>& ratios, const Eigen::MatrixXd& M0, const ModeFamily& modes,
                          ParameterInputs in);
  // The structured solve's blocks of M0 with their inverses, and the rigid columns at rest C0.
  void factor_mass_blocks(const Eigen::MatrixXd& M0, const Eigen::MatrixXd& C0);
  // PartialPivLU::rcond() of lu_, which holds M_'s factors, without allocating (mass_health).
  double factorized_rcond() const;
  // rhs's structured solve: udot; 0, or -1 with the failure recorded.
  int structured_accelerations(double t, const double* q, const double* u, double* udot);

  const fk_model_info& info_;
  int n_;
  MassSolve solve_;
  std::shared_ptr<const ModeFamily> family_;
  KernelLoads loads_;
  std::vector<double> c_;  // the kernels' constants (from the parameters)
  std::vector<double> c2_;  // modal dashpots (damping ratios), N s/m per unit q2_k
  double rcond_floor_ = 1e-13;
  Failure failure_;
  long rhs_evals_ = 0, jac_evals_ = 0;
  // mass_residual's kept L D L^T of M_c (the small Cholesky's layout) and its inverse pivots.
  std::vector<double> kept_ldlt_, kept_inv_d_;
  bool have_kept_ldlt_ = false;

  // Preallocated work (mutable: const queries reuse it).
  mutable Eigen::MatrixXd M_;  // the const queries' M(q)
  std::vector<double> mass_outputs_;  // [M | outputs] from mass_outputs (sample), n * n + FK_N_OUTPUTS
  // rhs: [M | f] from mass_forcing (LU and Cholesky solves), n x (n + 1); f alone is its last
  // column. The combined kernels compute what is used together in one scope (kernel_abi.h).
  Eigen::MatrixXd Mf_;
  mutable Eigen::VectorXd loads_buf_;
  mutable Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  mutable Eigen::LLT<Eigen::MatrixXd> llt_;
  mutable RcondWork rcond_work_;
  double det0_sign_ = 1, det_M0inv_ = 1;
  // jacobian: [df/dq | df/du | D | M] from the jacobians kernel, n x 4n; J_ = [df/dq - D | df/du].
  Eigen::MatrixXd JDM_;
  mutable Eigen::MatrixXd J_, Jk_, dfdu_;
  std::vector<double> work_dy_, work_fp_, work_fm_;
  // Structured solve (rhs): [C(q) | f] from rigid_columns_forcing (n x 4, column-major), the
  // rigid columns at rest (C0, n x 3), E^T M0^-1 and M0^-1 as the dense inverses of M0's
  // decoupled blocks.
  std::vector<double> C0_, Cf_;
  struct RigidRow {  // the row of E^T M0^-1 of a rigid acceleration: nonzero in its block only
    int first = 0, size = 0;          // the block: block_order_[first, first + size)
    std::size_t inverse = 0;          // its row of the block's inverse: block_inverses_[inverse ...]
  };
  RigidRow rigid_rows_[3];
  // For the structured rcond bound: ||M0^-1||_1, ||E^T M0^-1||_1 and the largest 1-norm of M0's
  // elastic columns (M(q)'s too); E^T M0^-1 dense (3 x n, row-major).
  double m0inv_norm_ = 0, rigid_rows_norm_ = 0, elastic_columns_norm_ = 0;
  std::vector<double> rigid_rows_dense_;
  // The structured bound of M (column-major, M(q)), *det = det K = det M / det M0; 0 where K's
  // determinant is not positive (rhs fails there) or the set has no structured solve.
  double structured_rcond_bound(const double* M, double* det) const;
  std::vector<int> block_order_;        // the coordinates block by block
  std::vector<int> block_starts_;       // block b is block_order_[starts[b], starts[b + 1])
  std::vector<double> block_inverses_;  // each block's inverse, row-major, one after another
  // f and the three columns of dC = C(q) - C0 in block_order_ (4 x n, one after another), then
  // g = f - dC a in place of f; and a block's product before it is scattered to udot.
  std::vector<double> ordered_, block_product_;
};

// The stretch modes treated quasi-statically (condensed): q1dot = q1ddot = 0 and q1 follows
// the stretch equations at every instant, so the axial frequencies no longer limit the step.
// The state is y_r = [q2, x*, y*, theta, q2dot, v1, v2, w3]. At each evaluation the n
// equations M(q) udot = f with q1ddot = 0 are solved for [q1; the other accelerations] by
// Newton's method with the kernel set's Jacobians (df/dq and D = d(M a)/dq; the equations are
// bilinear for present and classical, nonlinear in q1 for the field models), warm-started from
// the previous solution and iterated to 1e-10 (relative). The iteration
// matrix is kept across evaluations (a chord method: it changes slowly along the trajectory)
// and refactorized when it is missing or the iteration contracts too slowly, so that most
// evaluations cost two iterations of one mass matrix, one forcing and a triangular solve.
//
// Under a prescribed motion (prescribed_system.hpp) the rigid coordinates, speeds and
// accelerations are given: only the n - 3 elastic rows are solved, for [q1; q2ddot], and the
// state is y_r = [q2, q2dot, W] with the drive's work W, as PrescribedSystem's without q1.
class CondensedStretch final : public OdeSystem {
 public:
  // prescribed: the scene whose [motion] is prescribed; null for free flight.
  explicit CondensedStretch(ModalSystem& full, const Scene* prescribed = nullptr);

  int dimension() const override { return 2 * nr_ + (motion_ ? 1 : 0); }
  // y_r = [q2, x*, y*, theta, q2dot, v1, v2, w3] in free flight; [q2, q2dot, W] under a prescribed
  // motion, qdot = u on every row and the drive's work W a quadrature.
  int planar_pose_index() const override { return motion_ ? -1 : nr_ - 3; }
  int quadrature_rows() const override { return motion_ ? 1 : 0; }
  int rhs(double t, const double* yr, double* dyr) override;  // 0, or -1 with a Failure (never throws)
  // The same from copies of the warm start and the kept matrix (for output).
  int rhs_for_output(double t, const double* yr, double* dyr) override;
  // The condensed system has no emitted Jacobian: central differences of its right-hand side.
  int jacobian(double t, const double* yr, double* dfdy, double* dfdt) override;

  // The full state [q, u] at (t, y_r): q1 solved (warm-started from the latest solution), q1dot
  // = 0. Returns -1 with the solve's Failure when it does not converge.
  int model_dimension() const override { return 2 * n_; }
  int model_state(double t, const double* yr, double* state) override;
  // y_r of a full state (q1 and q1dot dropped).
  std::vector<double> integrated_state(const std::vector<double>& state) const override;

  const Failure& failure() const override { return failure_; }
  // Clears the full system's record too (the conditioning check records there).
  void clear_failure() override {
    failure_ = {};
    sys_.clear_failure();
  }
  long rhs_evaluations() const override { return rhs_evals_; }
  long newton_iterations() const { return newton_; }
  long factorizations() const { return factorizations_; }

 private:
  // The kept (chord) iteration matrix, factorized.
  struct Chord {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    bool valid = false;  // lu holds a factorized iteration matrix
  };
  int solve(double t, const double* yr, double* q1, double* accel, Chord& chord);
  // solve's steps: the state's given parts (q_, u_, a_, the loads), and the iteration matrix.
  void set_given_state(double t, const double* yr);
  int refactorize(double t, const double* c, Chord& chord);
  int fail(FailureKind kind, std::string reason, double t);
  int kernel_failed(fk_kernel id, int status, double t);  // records kernel_failure; returns -1
  // dy_r from the accelerations of a solve (kinematics at the state it left in q_, u_).
  int derivatives(double t, const double* accel, double* dyr);

  ModalSystem& sys_;
  const fk_model_info& info_;
  std::unique_ptr<PrescribedMotion> motion_;  // null: free flight
  int n_, m_;
  int rows_;  // the equations solved: n, or the n - 3 elastic rows under a prescribed motion
  int nr_;    // the integrated coordinates (rows_ - m_), whose accelerations the solve finds
  RigidMotion rigid_;  // the prescribed motion at the latest solve's time
  double contraction_ = 3e-4;  // the kept matrix is refactorized when an iteration contracts less
  Failure failure_;
  long rhs_evals_ = 0, newton_ = 0, factorizations_ = 0;
  std::vector<double> q1_, accel_;                // warm start
  std::vector<double> q1_good_, accel_good_;      // the last converged solution
  std::vector<double> q1_expand_, accel_expand_;  // model_state's own solution (not a warm start)
  std::vector<double> jacobian_work_;             // y_r + h e_k, F(+), F(-), F(y_r): 4 x 2 nr
  std::vector<double> q_, u_, a_, fk_, loads_;
  Eigen::MatrixXd JDM_;     // [df/dq | df/du | D | M] from the jacobians kernel, n x 4n
  std::vector<double> Mf_;  // [M | f] from mass_forcing, n x (n + 1) column-major
  Eigen::MatrixXd J_;
  Eigen::VectorXd G_, dz_;
  Chord chord_, sample_chord_;  // the integration's, and model_state's copy
};

}  // namespace flexkane
