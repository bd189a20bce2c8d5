// Seo & Yoo (2002) Eqs. (27)-(31), 2 stretch + 3 bending modes, written by hand.
//
// Notation (the paper's): phi1i = stretch modes, phi2i = bending modes, primes = d/dx;
//   s = sum phi1i q1i, u2 = sum phi2i q2i, u1 = s - 1/2 int_0^x (u2')^2 (Eq. 10);
//   m11, m12, m22 (Eq. 36), k1 (32), k2 (33), P (34), Q (35), kgA (37), kgB (38), kR (39).
// Degree = degree in {q, qdot, qddot}; every term of degree >= 2 is dropped; v1, v2, w3 and
// their rates are not small.
//
// Each equation is Eq. (26), -F*_r = F_r, with the accelerations on the left. The derivation
// that each term below was checked against:
//   v_P  = (v1 + u1dot - w3 u2) a1 + (v2 + u2dot + w3 (x + u1)) a2                    (Eq. 4)
//   a_P  = [v1dot + u1ddot - w3dot u2 - 2 w3 u2dot - w3 v2 - w3^2 (x + u1)] a1
//        + [v2dot + u2ddot + w3dot (x + u1) + 2 w3 u1dot + w3 v1 - w3^2 u2] a2          (Eq. 5)
//   partial velocities (Eq. 12, using Eq. 11 for u1dot):
//     v_P,q1dot_i = phi1i a1
//     v_P,q2dot_i = -(sum_j q2j G_ij(x)) a1 + phi2i a2,  G_ij(x) = int_0^x phi2i' phi2j'
//                   (the a1 part exists only in the present method: it is the u1-u2 coupling)
//     v_P,v1 = a1,  v_P,v2 = a2,  v_P,w3 = -u2 a1 + (x + u1) a2
//   w_B = (w3 + u2dot'(dT)) a3 (Eq. 6): w_B,q2dot_i = phi2i'(dT), w_B,w3 = 1.
//   Swapping the order of integration: int_0^L rho G_ij = kgA_ij, int_0^L rho x G_ij = kgB_ij,
//   and G_ij(dR) = kR_ij.
#include "handwritten_2x3.hpp"

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace flexkane::reference {

namespace {

double get(const std::map<std::string, double>& p, const std::string& name) {
  const auto it = p.find(name);
  if (it == p.end()) throw std::invalid_argument("Handwritten2x3: missing parameter \"" + name + "\"");
  return it->second;
}

// A kernel parameter name from a printf pattern with 1-based mode numbers.
std::string name(const char* fmt, int i, int j = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, i + 1, j + 1);
  return buf;
}

}  // namespace

Handwritten2x3::Handwritten2x3(const std::map<std::string, double>& p, Variant variant) : variant_(variant) {
  Modal& m = m_;
  m.rho = get(p, "rho");
  m.EA = get(p, "EA");
  m.EI = get(p, "EI");
  m.L = get(p, "L");
  m.dT = get(p, "dT");
  m.dR = get(p, "dR");
  const double rho = m.rho;
  // The kernel's tables list each symmetric pair once, with i <= j.
  auto sym = [&](const char* fmt, int i, int j) {
    return get(p, i <= j ? name(fmt, i, j) : name(fmt, j, i));
  };
  const bool present = variant == Variant::present;
  for (int i = 0; i < n_stretch; ++i) {
    m.P1(i) = rho * get(p, name("int(s%d)", i));
    m.Q1(i) = rho * get(p, name("int(x*s%d)", i));
    m.phi1_dR(i) = get(p, name("s%d(dR)", i));
    for (int j = 0; j < n_stretch; ++j) {
      m.m11(i, j) = rho * sym("int(s%d*s%d)", i, j);
      m.k1(i, j) = m.EA * sym("int(s%d'*s%d')", i, j);
    }
    for (int j = 0; j < n_bending; ++j) m.m12(i, j) = rho * get(p, name("int(s%d*b%d)", i, j));
  }
  for (int i = 0; i < n_bending; ++i) {
    m.P2(i) = rho * get(p, name("int(b%d)", i));
    m.Q2(i) = rho * get(p, name("int(x*b%d)", i));
    m.phi2_dR(i) = get(p, name("b%d(dR)", i));
    m.dphi2_dT(i) = get(p, name("b%d'(dT)", i));
    for (int j = 0; j < n_bending; ++j) {
      m.m22(i, j) = rho * sym("int(b%d*b%d)", i, j);
      m.k2(i, j) = m.EI * sym("int(b%d''*b%d'')", i, j);
      if (present) {
        m.kgA(i, j) = rho * sym("int((L-x)*b%d'*b%d')", i, j);
        m.kgB(i, j) = rho * sym("int((L^2-x^2)/2*b%d'*b%d')", i, j);
        m.kR(i, j) = sym("int_0^dR(b%d'*b%d')", i, j);
      } else {
        m.kgA(i, j) = m.kgB(i, j) = m.kR(i, j) = 0.0;
      }
    }
  }

  const double L = m.L;
  rhoL_ = rho * L;
  rhoL2_2_ = rho * L * L / 2.0;
  w2_ = m.m22 - m.kgB;
  kgA_eff_ = m.kgA;
  kR_eff_ = m.kR;

  // M at q = 0 (M0 = int rho v_r . v_s at q = 0, symmetric). Rows: Eq. 27 (q1), 28 (q2),
  // 29 (v1), 30 (v2), 31 (w3); columns: q1ddot, q2ddot, v1dot, v2dot, w3dot.
  M0_.setZero();
  M0_.block<2, 2>(0, 0) = m.m11;             // (27) sum m11_ij q1ddot_j
  M0_.block<2, 1>(0, 5) = m.P1;              // (27) v1dot P1i
  M0_.block<3, 3>(2, 2) = m.m22;             // (28) sum m22_ij q2ddot_j
  M0_.block<3, 1>(2, 6) = m.P2;              // (28) v2dot P2i
  M0_.block<3, 1>(2, 7) = m.Q2;              // (28) w3dot Q2i
  M0_.block<1, 2>(5, 0) = m.P1.transpose();  // (29) sum P1j q1ddot_j
  M0_(5, 5) = rhoL_;                         // (29) rho L v1dot
  M0_.block<1, 3>(6, 2) = m.P2.transpose();  // (30) sum P2j q2ddot_j
  M0_(6, 6) = rhoL_;                         // (30) rho L v2dot
  M0_(6, 7) = rhoL2_2_;                      // (30) 1/2 rho L^2 w3dot
  M0_.block<1, 3>(7, 2) = m.Q2.transpose();  // (31) sum Q2j q2ddot_j
  M0_(7, 6) = rhoL2_2_;                      // (31) 1/2 rho L^2 v2dot
  M0_(7, 7) = rho * L * L * L / 3.0;         // (31) 1/3 rho L^3 w3dot
}

void Handwritten2x3::mass(const double* q, double* Mout) const {
  Eigen::Map<Mat8> M(Mout);
  M = M0_;
  const Eigen::Map<const Vec2> q1(q);
  const Eigen::Map<const Vec3> q2(q + 2);
  const Modal& m = m_;
  // The degree-1 entries, all in the columns of the rigid accelerations (in the elastic columns
  // a q-term would multiply an elastic acceleration: degree 2).
  //  (27) -w3dot sum m12_ij q2j      from -int rho phi1i (-w3dot u2)  [a_P.a1 term -w3dot u2]
  M.block<2, 1>(0, 7) = -(m.m12 * q2);
  //  (28) -v1dot sum kgA_ij q2j      from the a1 part of v_P,q2dot_i times v1dot (present only)
  M.block<3, 1>(2, 5) = -(kgA_eff_ * q2);
  //  (28) w3dot (Q2i + sum m12_ji q1j)   from int rho phi2i w3dot (x + u1), u1 -> s
  M.block<3, 1>(2, 7) += m.m12.transpose() * q1;
  const double P2q2 = m.P2.dot(q2);
  const double P1q1 = m.P1.dot(q1);
  //  (29) -w3dot sum P2j q2j
  M(5, 7) = -P2q2;
  //  (30) w3dot (1/2 rho L^2 + sum P1j q1j)
  M(6, 7) += P1q1;
  //  (31) -(v1dot) sum P2j q2j, v2dot (1/2 rho L^2 + sum P1j q1j),
  //       w3dot (1/3 rho L^3 + 2 sum Q1j q1j)
  M(7, 5) = -P2q2;
  M(7, 6) += P1q1;
  M(7, 7) += 2.0 * m.Q1.dot(q1);
}

void Handwritten2x3::forcing(const double* q, const double* u, const double* loads, double* fout) const {
  const Modal& m = m_;
  const Eigen::Map<const Vec2> q1(q);
  const Eigen::Map<const Vec3> q2(q + 2);
  const Eigen::Map<const Vec2> q1d(u);
  const Eigen::Map<const Vec3> q2d(u + 2);
  const double th = q[7];
  const double v1 = u[5], v2 = u[6], w3 = u[7];
  const double T = loads[0];
  // Measure numbers of R along a1, a2 (Eq. 24 needs R in frame A): the a-components plus the
  // n-components resolved with theta (a1 = cos th n1 + sin th n2, a2 = -sin th n1 + cos th n2).
  const double c = std::cos(th), s = std::sin(th);
  const double R1 = loads[1] + c * loads[3] + s * loads[4];
  const double R2 = loads[2] - s * loads[3] + c * loads[4];
  const double w3s = w3 * w3;

  Eigen::Map<Vec2> f1(fout);
  Eigen::Map<Vec3> f2(fout + 2);

  // Eq. (27), i = 1..mu1:
  //   sum m11 q1ddot - w3dot sum m12 q2 - 2 w3 sum m12 q2dot - w3^2 sum m11 q1 + sum k1 q1
  //     = -(v1dot - w3 v2) P1i + w3^2 Q1i + R1 phi1i(dR)
  f1 = w3 * v2 * m.P1 + w3s * (m.Q1 + m.m11 * q1) + 2.0 * w3 * (m.m12 * q2d) - m.k1 * q1 + R1 * m.phi1_dR;

  // Eq. (28), i = 1..mu2:
  //   sum m22 q2ddot - w3^2 sum m22 q2 + w3dot sum m12_ji q1 + 2 w3 sum m12_ji q1dot
  //   - (v1dot - w3 v2) sum kgA q2 + w3^2 sum kgB q2 + sum k2 q2
  //     = -(v2dot + w3 v1) P2i - w3dot Q2i - R1 sum kR q2 + R2 phi2i(dR) + T phi2i'(dT)
  // (classical: without the kgA, kgB and kR terms.)
  f2 = -w3 * v1 * m.P2 + w3s * (w2_ * q2) - 2.0 * w3 * (m.m12.transpose() * q1d) - w3 * v2 * (kgA_eff_ * q2) -
       m.k2 * q2 - R1 * (kR_eff_ * q2) + R2 * m.phi2_dR + T * m.dphi2_dT;

  const double P1q1 = m.P1.dot(q1), P2q2 = m.P2.dot(q2);
  // Eq. (29):
  //   (v1dot - w3 v2) rho L - w3dot sum P2 q2 + sum P1 q1ddot - 2 w3 sum P2 q2dot
  //   - 1/2 rho L^2 w3^2 - w3^2 sum P1 q1 = R1
  fout[5] = w3 * v2 * rhoL_ + 2.0 * w3 * m.P2.dot(q2d) + w3s * (rhoL2_2_ + P1q1) + R1;
  // Eq. (30):
  //   (v2dot + w3 v1) rho L + sum P2 q2ddot + 1/2 rho L^2 w3dot + w3dot sum P1 q1
  //   + 2 w3 sum P1 q1dot - w3^2 sum P2 q2 = R2
  fout[6] = -w3 * v1 * rhoL_ - 2.0 * w3 * m.P1.dot(q1d) + w3s * P2q2 + R2;
  // Eq. (31):
  //   1/3 rho L^3 w3dot + 2 w3dot sum Q1 q1 - (v1dot - w3 v2) sum P2 q2
  //   + 1/2 (v2dot + w3 v1) rho L^2 + (v2dot + w3 v1) sum P1 q1 + sum Q2 q2ddot
  //   + 2 w3 sum Q1 q1dot
  //     = -R1 sum phi2j(dR) q2j + R2 (dR + sum phi1j(dR) q1j) + T
  fout[7] = -w3 * v2 * P2q2 - w3 * v1 * (rhoL2_2_ + P1q1) - 2.0 * w3 * m.Q1.dot(q1d) -
            R1 * m.phi2_dR.dot(q2) + R2 * (m.dR + m.phi1_dR.dot(q1)) + T;
}

void Handwritten2x3::rhs(double /*t*/, const double* y, const double* loads, double* dydt) const {
  const double* q = y;
  const double* u = y + n;
  // Kinematics: the elastic coordinates' rates are the first five speeds (Eqs. 14-15).
  for (int i = 0; i < n_stretch + n_bending; ++i) dydt[i] = u[i];
  const double c = std::cos(q[7]), s = std::sin(q[7]);
  dydt[5] = u[5] * c - u[6] * s;
  dydt[6] = u[5] * s + u[6] * c;
  dydt[7] = u[7];
  Mat8 M;
  Vec8 f;
  mass(q, M.data());
  forcing(q, u, loads, f.data());
  const Eigen::PartialPivLU<Mat8> lu(M);
  Eigen::Map<Vec8>(dydt + n) = lu.solve(f);
}

}  // namespace flexkane::reference
