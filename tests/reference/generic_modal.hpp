// A generic Eigen implementation of the equations of motion of Seo & Yoo (AIAA J. 40(2), 2002),
// Eqs. (27)-(31), for ANY number of stretch modes mu1 >= 0 and bending modes mu2 >= 1: the
// hand-written 2x3 equations (handwritten_2x3.cpp, which derives each term) with the modal
// integrals held as dynamic Eigen matrices. It does not use the generator or the generated
// code; the modal integrals are evaluated with the runtime's quadrature
// (flexkane::parameter_value), from fk_param_info records built here.
//
// Two uses: an independent check of the generated kernels at every size
// (test_generic_modal.cpp), and the "generic evaluation" baseline of the kernel benchmark
// (bench/bench_kernels.cpp).
//
// Layout as in the kernel ABI (flexkane/kernel_abi.h), with n = mu1 + mu2 + 3:
//   q = [q1 (mu1), q2 (mu2), x*, y*, theta],  u = [q1dot, q2dot, v1, v2, w3],
//   loads = [T, Ra1, Ra2, Rn1, Rn2] (always all five here; a model without some load terms
//   simply never reads them),  M(q) udot = f(q, u, loads), M column-major.
//
// Variants (docs/spec.md "The model"):
//   present      the paper's method, u1 = s - 1/2 int_0^x (u2')^2 (Eq. 10);
//   classical    u1 = s: Eq. (28) without its kgA, kgB and kR terms;
//   present_sym  present with the whole first-order Gram matrix M_rs = int rho v_r . v_s
//                (symmetric; adds the q-terms the paper drops from the elastic columns).
//
// After construction nothing is allocated: mass(), forcing() and rhs() work in
// preallocated storage (test_generic_modal.cpp checks it with EIGEN_RUNTIME_NO_MALLOC).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace flexkane::reference {

// Which load terms the equations carry (like a kernel's --loads); the others are skipped.
struct GenericLoadTerms {
  bool torque = true, force_a = true, force_n = true;
};

class GenericModal {
 public:
  enum class Variant { present, present_sym, classical };
  // How rhs() solves M(q) udot = f:
  //   lu          partial-pivot LU of M(q) every call (any variant);
  //   structured  the runtime's Woodbury solve (present, classical: M = M0 + [0 | C(q) - C0]
  //               with C the rigid columns, linear in q): M0^-1 once, then a 3x3 capacitance
  //               system per call; Z = M0^-1 (C(q) - C0) from precomputed n x mu blocks;
  //   cholesky    LLT of M(q) every call (present_sym only).
  enum class Solve { lu, structured, cholesky };
  using LoadTerms = GenericLoadTerms;

  // The paper's modal quantities (Eqs. 32-39), SI units, rho and the stiffnesses included.
  struct Modal {
    int n_stretch = 0, n_bending = 0;
    double rho = 0, EA = 0, EI = 0, L = 0, dT = 0, dR = 0;
    Eigen::MatrixXd m11, k1;   // mu1 x mu1: int rho phi1i phi1j, int EA phi1i' phi1j'   (36), (32)
    Eigen::MatrixXd m12;       // mu1 x mu2: int rho phi1i phi2j                         (36)
    Eigen::MatrixXd m22, k2;   // mu2 x mu2: int rho phi2i phi2j, int EI phi2i'' phi2j'' (36), (33)
    Eigen::MatrixXd kgA, kgB;  // int rho (L-x) phi2i' phi2j', 1/2 int rho (L^2-x^2) ..  (37), (38)
    Eigen::MatrixXd kR;        // int_0^dR phi2i' phi2j'                                 (39)
    Eigen::VectorXd P1, Q1;    // int rho phi1i, int rho x phi1i                         (34), (35)
    Eigen::VectorXd P2, Q2;    // int rho phi2i, int rho x phi2i
    Eigen::VectorXd phi1_dR, phi2_dR, dphi2_dT;  // phi1i(dR), phi2i(dR), phi2i'(dT)
    // present_sym only: Tsym[i](j, k) = int rho phi1i(x) int_0^x phi2j' phi2k' dxi dx
    //   = int rho (int_x^L phi1i) phi2j' phi2k' dx (order of integration swapped).
    std::vector<Eigen::MatrixXd> Tsym;
  };

  // The modal quantities of mu1 stretch and mu2 bending modes of `modes` for a beam and load
  // locations. Integrals by the runtime's Gauss-Legendre rule (flexkane::parameter_value).
  static Modal modal_quantities(int n_stretch, int n_bending, const ModeFamily& modes,
                                const ParameterInputs& in, Variant variant);

  GenericModal(Modal modal, Variant variant = Variant::present, LoadTerms loads = {});
  GenericModal(int n_stretch, int n_bending, const ModeFamily& modes, const ParameterInputs& in,
               Variant variant = Variant::present, LoadTerms loads = {})
      : GenericModal(modal_quantities(n_stretch, n_bending, modes, in, variant), variant, loads) {}

  static Variant parse_variant(const std::string& name);  // present | present-sym | classical

  int n() const { return n_; }
  int n_stretch() const { return m1_; }
  int n_bending() const { return m2_; }
  Variant variant() const { return variant_; }
  const Modal& modal() const { return m_; }
  const Eigen::MatrixXd& mass_at_rest() const { return M0_; }

  void mass(const double* q, double* M) const;  // n x n column-major, every entry written
  void forcing(const double* q, const double* u, const double* loads, double* f) const;
  void kinematics(const double* q, const double* u, double* qdot) const;
  // The whole right-hand side for y = [q, u]: kinematics and udot = M^-1 f. Returns 0, or -1
  // when M(q) is singular by the solve's own test (det M(q)/det M(0) <= 0 for lu and
  // structured, like the runtime; a failed factorization for cholesky) or a derivative is not
  // finite. Throws std::invalid_argument for a solve the variant does not allow.
  int rhs(double t, const double* y, const double* loads, double* dydt, Solve solve = Solve::lu);

 private:
  Variant variant_;
  LoadTerms load_terms_;
  Modal m_;
  int m1_, m2_, ne_, n_;
  double rhoL_ = 0, rhoL2_2_ = 0, rhoL3_3_ = 0;
  Eigen::MatrixXd M0_;      // M at q = 0
  Eigen::MatrixXd w2_;      // coefficient of w3^2 q2 in f_q2: m22 - kgB (present) or m22
  Eigen::MatrixXd Tstack_;  // present_sym: the Tsym[i] stacked, (mu1 mu2) x mu2
  double det0_sign_ = 1;
  // Structured solve: Z = M0^-1 (C(q) - C0) = [Zv1 q2 | M0^-1 e_w3 (P1.q1) | Zw1 q1 + Zw2 q2].
  Eigen::MatrixXd M0inv_, Zv1_, Zw1_, Zw2_;
  Eigen::VectorXd zv2_;
  // Preallocated work.
  mutable Eigen::VectorXd tsym_;
  Eigen::MatrixXd M_, Z_;
  Eigen::VectorXd f_, yv_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace flexkane::reference
