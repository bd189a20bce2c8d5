// Seo & Yoo (2002) Eqs. (27)-(31) for any mu1 >= 0 stretch and mu2 >= 1 bending modes, in the
// paper's matrix notation with dynamic Eigen matrices.
//
// Notation (the paper's, as in handwritten_2x3.cpp, which derives every term below from the
// kinematics Eqs. 4-6, 10-11, 19-25): phi1i = stretch modes, phi2i = bending modes, primes =
// d/dx; s = sum phi1i q1i, u2 = sum phi2i q2i, u1 = s - 1/2 int_0^x (u2')^2 (Eq. 10); the
// partial velocities (first order)
//   v_P,q1dot_i = phi1i a1,  v_P,q2dot_i = -(sum_k q2k G_ik(x)) a1 + phi2i a2,
//   v_P,v1 = a1,  v_P,v2 = a2,  v_P,w3 = -u2 a1 + (x + s) a2,  G_ik(x) = int_0^x phi2i' phi2k'
// (the a1 part of v_P,q2dot_i exists only in the present methods), and the swaps of the order
// of integration int_0^L rho G = kgA, int_0^L rho x G = kgB... (see the .hpp).
// Nothing in this file depends on mu1 or mu2 being the paper's 2 and 3: every sum over modes
// of Eqs. (27)-(31) is a matrix-vector product or a dot product.
#include "generic_modal.hpp"

#include <cmath>
#include <stdexcept>

namespace flexkane::reference {

namespace {

constexpr const char* kName = "generic-modal integral";

fk_spatial_factor stretch(int i, int d = 0) { return {1, i + 1, d}; }  // 0-based mode i
fk_spatial_factor bending(int i, int d = 0) { return {2, i + 1, d}; }

// int_0^upper w(x) prod factors, with w = sum coefficient L^a x^b (none: 1).
fk_param_info integral(std::initializer_list<fk_spatial_factor> factors, int location = FK_LOCATION_L,
                       std::initializer_list<fk_weight_term> weight = {}) {
  fk_param_info p{};
  p.name = kName;
  p.kind = FK_PARAM_INTEGRAL;
  p.location = location;
  for (const auto& f : factors) p.factors[p.n_factors++] = f;
  for (const auto& w : weight) p.weight[p.n_weight_terms++] = w;
  return p;
}

fk_param_info point(fk_spatial_factor f, int location) {
  fk_param_info p{};
  p.name = kName;
  p.kind = FK_PARAM_POINT_VALUE;
  p.location = location;
  p.n_factors = 1;
  p.factors[0] = f;
  return p;
}

}  // namespace

GenericModal::Variant GenericModal::parse_variant(const std::string& name) {
  if (name == "present") return Variant::present;
  if (name == "present-sym" || name == "present_sym") return Variant::present_sym;
  if (name == "classical") return Variant::classical;
  throw std::invalid_argument("GenericModal: unknown variant '" + name +
                              "' (present, present-sym, classical)");
}

GenericModal::Modal GenericModal::modal_quantities(int n1, int n2, const ModeFamily& modes,
                                                   const ParameterInputs& in, Variant variant) {
  if (n1 < 0 || n2 < 1)
    throw std::invalid_argument("GenericModal: needs mu1 >= 0 stretch and mu2 >= 1 bending modes");
  auto value = [&](const fk_param_info& p) { return parameter_value(p, modes, in); };
  Modal m;
  m.n_stretch = n1;
  m.n_bending = n2;
  m.rho = in.rho;
  m.EA = in.EA;
  m.EI = in.EI;
  m.L = in.L;
  m.dT = in.dT;
  m.dR = in.dR;
  const double rho = in.rho;
  const bool present = variant != Variant::classical;
  m.m11.resize(n1, n1);
  m.k1.resize(n1, n1);
  m.m12.resize(n1, n2);
  m.m22.resize(n2, n2);
  m.k2.resize(n2, n2);
  m.kgA = Eigen::MatrixXd::Zero(n2, n2);
  m.kgB = Eigen::MatrixXd::Zero(n2, n2);
  m.kR = Eigen::MatrixXd::Zero(n2, n2);
  m.P1.resize(n1);
  m.Q1.resize(n1);
  m.phi1_dR.resize(n1);
  m.P2.resize(n2);
  m.Q2.resize(n2);
  m.phi2_dR.resize(n2);
  m.dphi2_dT.resize(n2);
  const fk_weight_term x{1.0, 0, 1};
  for (int i = 0; i < n1; ++i) {
    m.P1(i) = rho * value(integral({stretch(i)}));                      // (34)
    m.Q1(i) = rho * value(integral({stretch(i)}, FK_LOCATION_L, {x}));  // (35)
    m.phi1_dR(i) = value(point(stretch(i), FK_LOCATION_FORCE));
    for (int j = i; j < n1; ++j) {
      m.m11(i, j) = m.m11(j, i) = rho * value(integral({stretch(i), stretch(j)}));        // (36)
      m.k1(i, j) = m.k1(j, i) = in.EA * value(integral({stretch(i, 1), stretch(j, 1)}));  // (32)
    }
    for (int j = 0; j < n2; ++j) m.m12(i, j) = rho * value(integral({stretch(i), bending(j)}));  // (36)
  }
  const fk_weight_term L_minus_x[] = {{1.0, 1, 0}, {-1.0, 0, 1}};
  const fk_weight_term half_L2_minus_x2[] = {{0.5, 2, 0}, {-0.5, 0, 2}};
  for (int i = 0; i < n2; ++i) {
    m.P2(i) = rho * value(integral({bending(i)}));
    m.Q2(i) = rho * value(integral({bending(i)}, FK_LOCATION_L, {x}));
    m.phi2_dR(i) = value(point(bending(i), FK_LOCATION_FORCE));
    m.dphi2_dT(i) = value(point(bending(i, 1), FK_LOCATION_TORQUE));
    for (int j = i; j < n2; ++j) {
      m.m22(i, j) = m.m22(j, i) = rho * value(integral({bending(i), bending(j)}));        // (36)
      m.k2(i, j) = m.k2(j, i) = in.EI * value(integral({bending(i, 2), bending(j, 2)}));  // (33)
      if (present) {
        m.kgA(i, j) = m.kgA(j, i) = rho * value(integral({bending(i, 1), bending(j, 1)}, FK_LOCATION_L,
                                                         {L_minus_x[0], L_minus_x[1]}));  // (37)
        m.kgB(i, j) = m.kgB(j, i) =
            rho * value(integral({bending(i, 1), bending(j, 1)}, FK_LOCATION_L,
                                 {half_L2_minus_x2[0], half_L2_minus_x2[1]}));                         // (38)
        m.kR(i, j) = m.kR(j, i) = value(integral({bending(i, 1), bending(j, 1)}, FK_LOCATION_FORCE));  // (39)
      }
    }
  }
  if (variant == Variant::present_sym) {
    m.Tsym.assign(static_cast<std::size_t>(n1), Eigen::MatrixXd::Zero(n2, n2));
    for (int i = 0; i < n1; ++i)
      for (int j = 0; j < n2; ++j)
        for (int k = j; k < n2; ++k) {
          fk_param_info p = integral({bending(j, 1), bending(k, 1)});
          p.n_tail_factors = 1;  // weight int_x^L phi1i(xi) dxi
          p.tail_factors[0] = stretch(i);
          p.tail_power_of_x = 0;
          m.Tsym[i](j, k) = m.Tsym[i](k, j) = rho * value(p);
        }
  }
  return m;
}

GenericModal::GenericModal(Modal modal, Variant variant, LoadTerms loads)
    : variant_(variant), load_terms_(loads), m_(std::move(modal)) {
  m1_ = m_.n_stretch;
  m2_ = m_.n_bending;
  ne_ = m1_ + m2_;
  n_ = ne_ + 3;
  const int m1 = m1_, m2 = m2_, n = n_, iv1 = ne_, iv2 = ne_ + 1, iw = ne_ + 2;
  if (m1 < 0 || m2 < 1)
    throw std::invalid_argument("GenericModal: needs mu1 >= 0 stretch and mu2 >= 1 bending modes");
  if (variant_ == Variant::present_sym && static_cast<int>(m_.Tsym.size()) != m1)
    throw std::invalid_argument("GenericModal: present-sym needs the Tsym integrals");
  if (variant_ == Variant::classical) {
    // The classical equations have no kgA, kgB, kR terms (handwritten_2x3.hpp, D1 in its test).
    m_.kgA.setZero();
    m_.kgB.setZero();
    m_.kR.setZero();
  }
  const Modal& m = m_;
  const double rho = m.rho, L = m.L;
  rhoL_ = rho * L;
  rhoL2_2_ = rho * L * L / 2.0;
  rhoL3_3_ = rho * L * L * L / 3.0;
  w2_ = m.m22 - m.kgB;
  if (variant_ == Variant::present_sym) {
    Tstack_.resize(m1 * m2, m2);
    for (int i = 0; i < m1; ++i) Tstack_.middleRows(i * m2, m2) = m.Tsym[static_cast<std::size_t>(i)];
  }

  // M at q = 0 (int rho v_r . v_s at q = 0, symmetric). Rows: Eq. 27 (q1), 28 (q2), 29 (v1),
  // 30 (v2), 31 (w3); columns: q1ddot, q2ddot, v1dot, v2dot, w3dot.
  M0_ = Eigen::MatrixXd::Zero(n, n);
  M0_.block(0, 0, m1, m1) = m.m11;               // (27) sum m11_ij q1ddot_j
  M0_.block(0, iv1, m1, 1) = m.P1;               // (27) v1dot P1i
  M0_.block(m1, m1, m2, m2) = m.m22;             // (28) sum m22_ij q2ddot_j
  M0_.block(m1, iv2, m2, 1) = m.P2;              // (28) v2dot P2i
  M0_.block(m1, iw, m2, 1) = m.Q2;               // (28) w3dot Q2i
  M0_.block(iv1, 0, 1, m1) = m.P1.transpose();   // (29) sum P1j q1ddot_j
  M0_(iv1, iv1) = rhoL_;                         // (29) rho L v1dot
  M0_.block(iv2, m1, 1, m2) = m.P2.transpose();  // (30) sum P2j q2ddot_j
  M0_(iv2, iv2) = rhoL_;                         // (30) rho L v2dot
  M0_(iv2, iw) = rhoL2_2_;                       // (30) 1/2 rho L^2 w3dot
  M0_.block(iw, m1, 1, m2) = m.Q2.transpose();   // (31) sum Q2j q2ddot_j
  M0_(iw, iv2) = rhoL2_2_;                       // (31) 1/2 rho L^2 v2dot
  M0_(iw, iw) = rhoL3_3_;                        // (31) 1/3 rho L^3 w3dot

  const Eigen::PartialPivLU<Eigen::MatrixXd> lu0(M0_);
  const double det0 = lu0.determinant();
  if (!std::isfinite(det0) || det0 == 0) throw std::invalid_argument("GenericModal: M(0) is singular");
  det0_sign_ = det0 > 0 ? 1.0 : -1.0;
  M0inv_ = lu0.inverse();

  // Structured solve (present, classical). C(q) - C0, the change of M's rigid columns
  // [v1dot | v2dot | w3dot] (see mass()), is
  //   v1 column: rows q2 -kgA q2, row w3 -P2.q2
  //   v2 column: row w3 +P1.q1
  //   w3 column: rows q1 -m12 q2, rows q2 +m12^T q1, row v1 -P2.q2, row v2 +P1.q1, row w3 +2 Q1.q1
  // so Z = M0^-1 (C(q) - C0) = [Zv1 q2 | zv2 (P1.q1) | Zw1 q1 + Zw2 q2] with
  const auto Mq1 = M0inv_.leftCols(m1);
  const auto Mq2 = M0inv_.middleCols(m1, m2);
  Zv1_ = -Mq2 * m.kgA - M0inv_.col(iw) * m.P2.transpose();
  zv2_ = M0inv_.col(iw);
  Zw1_ =
      Mq2 * m.m12.transpose() + M0inv_.col(iv2) * m.P1.transpose() + 2.0 * M0inv_.col(iw) * m.Q1.transpose();
  Zw2_ = -Mq1 * m.m12 - M0inv_.col(iv1) * m.P2.transpose();

  tsym_ = Eigen::VectorXd::Zero(m1 * m2);
  M_ = M0_;
  Z_ = Eigen::MatrixXd::Zero(n, 3);
  f_ = Eigen::VectorXd::Zero(n);
  yv_ = Eigen::VectorXd::Zero(n);
  // Factorize once so the factorizations own their storage before the hot path.
  lu_.compute(M0_);
  llt_.compute(M0_);
}

void GenericModal::mass(const double* q, double* Mout) const {
  const int m1 = m1_, m2 = m2_, n = n_, iv1 = ne_, iv2 = ne_ + 1, iw = ne_ + 2;
  Eigen::Map<Eigen::MatrixXd> M(Mout, n, n);
  M = M0_;
  const Eigen::Map<const Eigen::VectorXd> q1(q, m1);
  const Eigen::Map<const Eigen::VectorXd> q2(q + m1, m2);
  const Modal& m = m_;
  // The degree-1 entries of the paper's equations, all in the rigid columns (in an elastic
  // column a q-term would multiply an elastic acceleration: degree 2). M0 is zero where a
  // "-=" starts.
  //  (27) -w3dot sum m12_ij q2j
  M.col(iw).head(m1).noalias() -= m.m12 * q2;
  //  (28) -v1dot sum kgA_ij q2j (present only; kgA = 0 for classical)
  if (variant_ != Variant::classical) M.col(iv1).segment(m1, m2).noalias() -= m.kgA * q2;
  //  (28) w3dot (Q2i + sum m12_ji q1j)
  M.col(iw).segment(m1, m2).noalias() += m.m12.transpose() * q1;
  const double P2q2 = m.P2.dot(q2);
  const double P1q1 = m.P1.dot(q1);
  M(iv1, iw) = -P2q2;               // (29) -w3dot sum P2j q2j
  M(iv2, iw) += P1q1;               // (30) w3dot (1/2 rho L^2 + sum P1j q1j)
  M(iw, iv1) = -P2q2;               // (31) -v1dot sum P2j q2j
  M(iw, iv2) += P1q1;               //      v2dot (1/2 rho L^2 + sum P1j q1j)
  M(iw, iw) += 2.0 * m.Q1.dot(q1);  //      w3dot (1/3 rho L^3 + 2 sum Q1j q1j)
  if (variant_ == Variant::present_sym) {
    // The whole first-order Gram matrix: the rows of the rigid speeds get the transposes of
    // the columns above, and the q1-q2 block the coupling
    //   int rho v_q1i . v_q2j = -sum_k q2k int rho phi1i G_jk = -sum_k Tsym[i](j, k) q2k.
    M.row(iw).head(m1) = M.col(iw).head(m1).transpose();
    M.row(iv1).segment(m1, m2) = M.col(iv1).segment(m1, m2).transpose();
    M.row(iw).segment(m1, m2) = M.col(iw).segment(m1, m2).transpose();
    tsym_.noalias() = Tstack_ * q2;
    const Eigen::Map<const Eigen::MatrixXd> T(tsym_.data(), m2, m1);  // T(j, i)
    M.block(m1, 0, m2, m1) = -T;
    M.block(0, m1, m1, m2) = -T.transpose();
  }
}

void GenericModal::forcing(const double* q, const double* u, const double* loads, double* fout) const {
  const Modal& m = m_;
  const int m1 = m1_, m2 = m2_, iv1 = ne_, iv2 = ne_ + 1, iw = ne_ + 2;
  const Eigen::Map<const Eigen::VectorXd> q1(q, m1), q2(q + m1, m2);
  const Eigen::Map<const Eigen::VectorXd> q1d(u, m1), q2d(u + m1, m2);
  const double th = q[iw];
  const double v1 = u[iv1], v2 = u[iv2], w3 = u[iw];
  const double T = load_terms_.torque ? loads[0] : 0.0;
  // Measure numbers of R along a1, a2 (Eq. 24): the a-components plus the n-components
  // resolved with theta (a1 = cos th n1 + sin th n2, a2 = -sin th n1 + cos th n2).
  double R1 = 0, R2 = 0;
  if (load_terms_.force_a) R1 += loads[1], R2 += loads[2];
  if (load_terms_.force_n) {
    const double c = std::cos(th), s = std::sin(th);
    R1 += c * loads[3] + s * loads[4];
    R2 += -s * loads[3] + c * loads[4];
  }
  const bool force = load_terms_.force_a || load_terms_.force_n;
  const bool coupled = variant_ != Variant::classical;
  const double w3s = w3 * w3;
  Eigen::Map<Eigen::VectorXd> f1(fout, m1), f2(fout + m1, m2);

  // Eq. (27), i = 1..mu1:
  //   sum m11 q1ddot - w3dot sum m12 q2 - 2 w3 sum m12 q2dot - w3^2 sum m11 q1 + sum k1 q1
  //     = -(v1dot - w3 v2) P1i + w3^2 Q1i + R1 phi1i(dR)
  if (m1 > 0) {
    f1 = (w3 * v2) * m.P1 + w3s * m.Q1;
    if (force) f1 += R1 * m.phi1_dR;
    f1.noalias() += w3s * (m.m11 * q1);
    f1.noalias() += (2.0 * w3) * (m.m12 * q2d);
    f1.noalias() -= m.k1 * q1;
  }
  // Eq. (28), i = 1..mu2:
  //   sum m22 q2ddot - w3^2 sum m22 q2 + w3dot sum m12_ji q1 + 2 w3 sum m12_ji q1dot
  //   - (v1dot - w3 v2) sum kgA q2 + w3^2 sum kgB q2 + sum k2 q2
  //     = -(v2dot + w3 v1) P2i - w3dot Q2i - R1 sum kR q2 + R2 phi2i(dR) + T phi2i'(dT)
  // (classical: without the kgA, kgB and kR terms.)
  f2 = (-w3 * v1) * m.P2;
  if (force) f2 += R2 * m.phi2_dR;
  if (load_terms_.torque) f2 += T * m.dphi2_dT;
  f2.noalias() += w3s * (w2_ * q2);
  f2.noalias() -= m.k2 * q2;
  if (m1 > 0) f2.noalias() -= (2.0 * w3) * (m.m12.transpose() * q1d);
  if (coupled) {
    f2.noalias() -= (w3 * v2) * (m.kgA * q2);
    if (force) f2.noalias() -= R1 * (m.kR * q2);
  }

  const double P1q1 = m.P1.dot(q1), P2q2 = m.P2.dot(q2);
  // Eq. (29): (v1dot - w3 v2) rho L - w3dot sum P2 q2 + sum P1 q1ddot - 2 w3 sum P2 q2dot
  //           - 1/2 rho L^2 w3^2 - w3^2 sum P1 q1 = R1
  fout[iv1] = w3 * v2 * rhoL_ + 2.0 * w3 * m.P2.dot(q2d) + w3s * (rhoL2_2_ + P1q1) + R1;
  // Eq. (30): (v2dot + w3 v1) rho L + sum P2 q2ddot + 1/2 rho L^2 w3dot + w3dot sum P1 q1
  //           + 2 w3 sum P1 q1dot - w3^2 sum P2 q2 = R2
  fout[iv2] = -w3 * v1 * rhoL_ - 2.0 * w3 * m.P1.dot(q1d) + w3s * P2q2 + R2;
  // Eq. (31): 1/3 rho L^3 w3dot + 2 w3dot sum Q1 q1 - (v1dot - w3 v2) sum P2 q2
  //           + 1/2 (v2dot + w3 v1) rho L^2 + (v2dot + w3 v1) sum P1 q1 + sum Q2 q2ddot
  //           + 2 w3 sum Q1 q1dot = -R1 sum phi2j(dR) q2j + R2 (dR + sum phi1j(dR) q1j) + T
  double fw = -w3 * v2 * P2q2 - w3 * v1 * (rhoL2_2_ + P1q1) - 2.0 * w3 * m.Q1.dot(q1d) + T;
  if (force) fw += -R1 * m.phi2_dR.dot(q2) + R2 * (m.dR + m.phi1_dR.dot(q1));
  fout[iw] = fw;
}

void GenericModal::kinematics(const double* q, const double* u, double* qdot) const {
  // The elastic coordinates' rates are the elastic speeds (Eqs. 14-15); the rigid part:
  // x*' = v1 cos th - v2 sin th, y*' = v1 sin th + v2 cos th, th' = w3.
  for (int i = 0; i < ne_; ++i) qdot[i] = u[i];
  const double th = q[ne_ + 2];
  const double c = std::cos(th), s = std::sin(th);
  qdot[ne_] = u[ne_] * c - u[ne_ + 1] * s;
  qdot[ne_ + 1] = u[ne_] * s + u[ne_ + 1] * c;
  qdot[ne_ + 2] = u[ne_ + 2];
}

int GenericModal::rhs(double /*t*/, const double* y, const double* loads, double* dydt, Solve solve) {
  const int n = n_, m1 = m1_, m2 = m2_;
  const double* q = y;
  const double* u = y + n;
  kinematics(q, u, dydt);
  forcing(q, u, loads, f_.data());
  Eigen::Map<Eigen::VectorXd> udot(dydt + n, n);
  switch (solve) {
    case Solve::lu: {
      mass(q, M_.data());
      lu_.compute(M_);
      if (!(lu_.determinant() * det0_sign_ > 0)) return -1;
      udot.noalias() = lu_.solve(f_);
      break;
    }
    case Solve::cholesky: {
      if (variant_ != Variant::present_sym)
        throw std::invalid_argument(
            "GenericModal: a Cholesky solve needs the symmetric mass matrix (present-sym)");
      mass(q, M_.data());
      llt_.compute(M_);
      if (llt_.info() != Eigen::Success) return -1;
      udot.noalias() = llt_.solve(f_);
      break;
    }
    case Solve::structured: {
      if (variant_ == Variant::present_sym)
        throw std::invalid_argument(
            "GenericModal: the structured solve needs constant elastic columns (not present-sym)");
      // M = M0 + dC E^T, E^T picking the rigid accelerations: M^-1 f = y - Z K^-1 E^T y with
      // y = M0^-1 f, Z = M0^-1 dC, K = I + E^T Z (Woodbury); det M / det M0 = det K.
      const Eigen::Map<const Eigen::VectorXd> q1(q, m1), q2(q + m1, m2);
      yv_.noalias() = M0inv_ * f_;
      Z_.col(0).noalias() = Zv1_ * q2;
      Z_.col(1) = zv2_ * m_.P1.dot(q1);
      Z_.col(2).noalias() = Zw2_ * q2;
      Z_.col(2).noalias() += Zw1_ * q1;
      const Eigen::Matrix3d K = Eigen::Matrix3d::Identity() + Z_.bottomRows<3>();
      const double det = K.determinant();
      if (!(det > 0)) return -1;
      const Eigen::Vector3d w = K.inverse() * yv_.tail<3>();
      udot = yv_;
      udot.noalias() -= Z_ * w;
      break;
    }
  }
  for (int i = 0; i < 2 * n; ++i)
    if (!std::isfinite(dydt[i])) return -1;
  return 0;
}

}  // namespace flexkane::reference
