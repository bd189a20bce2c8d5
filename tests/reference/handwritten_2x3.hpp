// A hand-written Eigen implementation of the equations of motion of Seo & Yoo (AIAA J. 40(2),
// 2002), Eqs. (27)-(31), for 2 stretch and 3 bending modes: an independent check of the
// generated kernels and the baseline of the kernel benchmark.
//
// Written from the paper's equations in its notation (modal integrals Eqs. 32-39), each term
// re-derived from the kinematics Eqs. 4-6, 10-11 and 19-25 (see handwritten_2x3.cpp); it does
// not use the generator or the generated code. Same layout as the kernel ABI
// (flexkane/kernel_abi.h):
//   q = [q1_1, q1_2, q2_1, q2_2, q2_3, x*, y*, theta]
//   u = [q1dot_1, q1dot_2, q2dot_1, q2dot_2, q2dot_3, v1, v2, w3]
//   loads = [T, Ra1, Ra2, Rn1, Rn2]
//   M(q) udot = f(q, u, loads), M column-major.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>

namespace flexkane::reference {

class Handwritten2x3 {
 public:
  static constexpr int n_stretch = 2;
  static constexpr int n_bending = 3;
  static constexpr int n = n_stretch + n_bending + 3;  // 8
  static constexpr int n_loads = 5;

  enum class Variant {
    present,   // the paper's method: u1 = s - 1/2 int_0^x (u2')^2 (Eq. 10)
    classical  // the foil: u1 = s, so no kgA, kgB (Eq. 28) and no kR term either (see .cpp)
  };

  using Mat8 = Eigen::Matrix<double, n, n>;
  using Vec8 = Eigen::Matrix<double, n, 1>;
  using Mat2 = Eigen::Matrix<double, 2, 2>;
  using Mat3 = Eigen::Matrix<double, 3, 3>;
  using Mat23 = Eigen::Matrix<double, 2, 3>;
  using Vec2 = Eigen::Matrix<double, 2, 1>;
  using Vec3 = Eigen::Matrix<double, 3, 1>;

  // params_by_name: the generated kernel's parameter names (rho, EA, EI, L, dT, dR,
  // "int(s1*s2)", "int(b1''*b2'')", "int((L-x)*b1'*b2')", "int_0^dR(b1'*b2')", "b2'(dT)", ...).
  // Throws std::invalid_argument naming the first missing one. The classical variant does not
  // need the kgA, kgB and kR integrals.
  explicit Handwritten2x3(const std::map<std::string, double>& params_by_name,
                          Variant variant = Variant::present);

  void mass(const double* q, double* M) const;  // 8 x 8 column-major, every entry written
  void forcing(const double* q, const double* u, const double* loads, double* f) const;
  // The whole right-hand side for y = [q(8), u(8)]: the kinematics
  //   q1dot, q2dot = the first five speeds, x*' = v1 cos th - v2 sin th,
  //   y*' = v1 sin th + v2 cos th, th' = w3,
  // and udot = M^-1 f by partial-pivot LU. No heap allocation.
  void rhs(double t, const double* y, const double* loads, double* dydt) const;

  Variant variant() const { return variant_; }

  // The paper's modal quantities (Eqs. 32-39), SI units, rho and the stiffnesses included.
  struct Modal {
    double rho = 0, EA = 0, EI = 0, L = 0, dT = 0, dR = 0;
    Mat2 m11, k1;            // int rho phi1i phi1j, int EA phi1i' phi1j'            (36), (32)
    Mat23 m12;               // int rho phi1i phi2j                                  (36)
    Mat3 m22, k2;            // int rho phi2i phi2j, int EI phi2i'' phi2j''          (36), (33)
    Mat3 kgA, kgB;           // int rho (L-x) phi2i' phi2j', 1/2 int rho (L^2-x^2) .. (37), (38)
    Mat3 kR;                 // int_0^dR phi2i' phi2j'                               (39)
    Vec2 P1, Q1;             // int rho phi1i, int rho x phi1i                       (34), (35)
    Vec3 P2, Q2;             // int rho phi2i, int rho x phi2i
    Vec2 phi1_dR;            // phi1i(dR)
    Vec3 phi2_dR, dphi2_dT;  // phi2i(dR), phi2i'(dT)
  };
  const Modal& modal() const { return m_; }

 private:
  Variant variant_;
  Modal m_;
  // Constant parts, precomputed once.
  Mat8 M0_;  // M at q = 0
  double rhoL_ = 0, rhoL2_2_ = 0;
  Mat3 w2_;       // coefficient of w3^2 q2 in f_q2: m22 - kgB (present) or m22 (classical)
  Mat3 kgA_eff_;  // kgA (present) or 0
  Mat3 kR_eff_;   // kR (present) or 0
};

}  // namespace flexkane::reference
