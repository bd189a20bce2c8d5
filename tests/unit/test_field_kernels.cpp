// The field models' emitted kernels (consistent, nonlinear; docs/field_models.md), each checked
// against another side: GiNaC's own evaluation of the derived densities (assembled here by the
// same rules, and by rules of twice the order: the quadrature is converged), the kinetic and
// strain energies of the outputs kernel (M is the Hessian of T, the elastic forces are -dU/dq,
// free motion keeps E, P and H constant, loads deliver their power), the rigid limit, and the
// linearization of the paper's method (the models agree with it to first order).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "flexkane/generator/field_model.hpp"
#include "flexkane/model_id.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace fg = flexkane::gen;
using flexkane::CantileverModes;
using flexkane::ParameterInputs;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;

namespace {

// Every shipped field set (test_kernels_vs_ginac covers the modal-integral variants).
std::vector<std::string> shipped_field_sets() {
  std::vector<std::string> names;
  for (const fk_model_info* info : flexkane::shipped_kernels())
    if (fg::is_field_variant(flexkane::parse_variant(info->variant))) names.emplace_back(info->model);
  return names;
}
const std::vector<std::string> kSets = shipped_field_sets();

// Problem 2's beam (Table 1), the torque at 3 m and the force at 6 m so that every term acts.
const ParameterInputs kBeam{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};

struct Bound {
  const fk_model_info* info = nullptr;
  std::vector<double> c;
  int n = 0;
  Bound(const std::string& model, const ParameterInputs& in)
      : Bound(flexkane::find_shipped_kernel(model), in) {}
  Bound(const fk_model_info* set, const ParameterInputs& in) {
    info = set;
    if (!info) return;
    n = info->n;
    const auto p = flexkane::parameter_values(*info, CantileverModes(), in);
    c.assign(static_cast<std::size_t>(std::max(1, info->n_constants)), 0.0);
    EXPECT_EQ(info->constants(p.data(), c.data()), FK_OK);
  }
  Eigen::MatrixXd mass(const std::vector<double>& q) const {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    EXPECT_EQ(info->mass(q.data(), c.data(), M.data()), FK_OK);
    return M;
  }
  Eigen::VectorXd forcing(const std::vector<double>& q, const std::vector<double>& u,
                          const std::vector<double>& loads) const {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    EXPECT_EQ(info->forcing(0.0, q.data(), u.data(), loads.data(), c.data(), f.data()), FK_OK);
    return f;
  }
  std::vector<double> outputs(const std::vector<double>& q, const std::vector<double>& u) const {
    std::vector<double> o(FK_N_OUTPUTS, 0.0);
    EXPECT_EQ(info->outputs(q.data(), u.data(), c.data(), o.data()), FK_OK);
    return o;
  }
  std::vector<double> qdot(const std::vector<double>& q, const std::vector<double>& u) const {
    std::vector<double> d(n, 0.0);
    EXPECT_EQ(info->kinematics(q.data(), u.data(), d.data()), FK_OK);
    return d;
  }
  int loads() const { return info->n_loads; }
};

// A state of large deflection: tip deflection about `tip` m (Problem 2 reaches 3.3 m), some
// stretch, rigid motion and elastic rates; seeded.
struct State {
  std::vector<double> q, u;
};
// The largest bending slope |u2'| on the span (401 stations).
double max_slope(const Bound& b, const std::vector<double>& q) {
  const CantileverModes modes;
  const int m = b.info->n_stretch, nb = b.info->n_bending;
  double slope = 0;
  for (int j = 0; j <= 400; ++j) {
    double w = 0;
    for (int k = 0; k < nb; ++k) w += modes.value(2, k + 1, 1, kBeam.L * j / 400, kBeam.L) * q[m + k];
    slope = std::max(slope, std::abs(w));
  }
  return slope;
}
// Scales the bending coordinates down so that the largest slope is at most `limit`.
void limit_slope(const Bound& b, std::vector<double>& q, double limit) {
  const double slope = max_slope(b, q);
  if (slope > limit)
    for (int k = 0; k < b.info->n_bending; ++k) q[b.info->n_stretch + k] *= limit / slope;
}

State random_state(const Bound& b, std::mt19937& rng, double tip) {
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = b.n, m = b.info->n_stretch, nb = b.info->n_bending;
  State s{std::vector<double>(n), std::vector<double>(n)};
  for (int i = 0; i < m; ++i) s.q[i] = 1e-3 * U(rng) / (i + 1);
  for (int k = 0; k < nb; ++k) s.q[m + k] = tip / 2 * U(rng) / std::pow(k + 1, 2);
  s.q[n - 3] = 5 * U(rng);
  s.q[n - 2] = 5 * U(rng);
  s.q[n - 1] = 3 * U(rng);
  for (int i = 0; i < n; ++i) s.u[i] = U(rng) * (i < m ? 0.01 : 1.0);
  // The nonlinear model's exact foreshortening needs |u2'| < 1 on the span (issue 17): at most
  // 0.9 here (a section at 64 deg to the root; Problem 2 reaches about 0.46).
  if (b.info->variant == std::string("nonlinear")) limit_slope(b, s.q, 0.9);
  return s;
}

double rel(double a, double b, double scale) { return std::abs(a - b) / scale; }

class FieldKernels : public ::testing::TestWithParam<std::string> {};

// M(q) = int rho v_r . v_s by a rule with positive weights: symmetric and positive definite at
// every state, also far from q = 0 (docs/spec.md: the consistent model).
TEST_P(FieldKernels, MassIsSymmetricPositiveDefiniteAtRandomStates) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr) << GetParam();
  EXPECT_EQ(b.info->mass_symmetric, 1);
  std::mt19937 rng(11u);
  for (int trial = 0; trial < 20; ++trial) {
    const State s = random_state(b, rng, 4.0);
    const Eigen::MatrixXd M = b.mass(s.q);
    EXPECT_EQ((M - M.transpose()).norm(), 0.0) << "trial " << trial << " seed 11";
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success) << "trial " << trial << " seed 11";
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
  }
}

// M_rs = d^2 T / du_r du_s, T the outputs kernel's kinetic energy (computed from the velocity
// field, not from M): central second differences (T is quadratic in u: exact up to rounding).
void expect_mass_is_the_hessian(const Bound& b) {
  std::mt19937 rng(12u);
  const State s = random_state(b, rng, 3.0);
  const Eigen::MatrixXd M = b.mass(s.q);
  const double h = 0.1, scale = M.cwiseAbs().maxCoeff();
  for (int r = 0; r < b.n; ++r)
    for (int c = 0; c < b.n; ++c) {
      auto T = [&](double dr, double dc) {
        std::vector<double> u = s.u;
        u[r] += dr;
        u[c] += dc;
        return b.outputs(s.q, u)[FK_OUTPUT_KINETIC_ENERGY];
      };
      const double d2 = (T(h, h) - T(h, -h) - T(-h, h) + T(-h, -h)) / (4 * h * h);
      EXPECT_LT(rel(d2, M(r, c), scale), 1e-11) << b.info->model << " M(" << r << "," << c << ") seed 12";
    }
}
TEST_P(FieldKernels, MassIsTheHessianOfTheKineticEnergy) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  expect_mass_is_the_hessian(b);
}

// At rest speeds and without loads the forcing is the elastic force: f_r = -dU/dq_r for the
// elastic coordinates (U the outputs kernel's strain energy), and nothing in the rigid rows.
TEST_P(FieldKernels, ElasticForcesAreMinusTheStrainEnergyGradient) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(13u);
  const std::vector<double> none(std::max(1, b.loads()), 0.0);
  for (int trial = 0; trial < 3; ++trial) {
    State s = random_state(b, rng, 3.0);
    std::fill(s.u.begin(), s.u.end(), 0.0);
    const Eigen::VectorXd f = b.forcing(s.q, s.u, none);
    for (int r = 0; r < b.n; ++r) {
      if (r >= b.n - 3) {
        EXPECT_EQ(f[r], 0.0) << "rigid row " << r;
        continue;
      }
      // Fourth-order central difference; the step is relative to the coordinate's scale.
      const double h = 1e-4 * (r < b.info->n_stretch ? 1e-2 : 1.0);
      auto U = [&](double d) {
        std::vector<double> q = s.q;
        q[r] += d;
        return b.outputs(q, s.u)[FK_OUTPUT_STRAIN_ENERGY];
      };
      const double g = (-U(2 * h) + 8 * U(h) - 8 * U(-h) + U(-2 * h)) / (12 * h);
      EXPECT_LT(rel(-g, f[r], f.cwiseAbs().maxCoeff()), 1e-7) << "coordinate " << r << " trial " << trial;
    }
  }
}

// Without loads, dE/dt = 0, dP/dt = 0 and dH/dt = 0 at every state, E = T + U, P and H the
// linear and angular momentum (about O*) as the outputs kernel computes them: the equations are
// Lagrange's for the discrete energies, so the conservation holds at each state, not only on
// average. d/dt = (d/dq) qdot + (d/du) udot with udot = M^-1 f, by central differences.
TEST_P(FieldKernels, FreeMotionConservesEnergyAndMomentaAtEveryState) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(14u);
  const std::vector<double> none(std::max(1, b.loads()), 0.0);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(b, rng, 3.0);
    const Eigen::VectorXd ud = b.mass(s.q).llt().solve(b.forcing(s.q, s.u, none));
    const std::vector<double> qd = b.qdot(s.q, s.u);
    auto rate = [&](int which) {
      // Fourth-order central difference: truncation O(h^4), rounding eps |E| / h.
      const double h = 1e-4;
      auto at = [&](double e) {
        std::vector<double> q = s.q, u = s.u;
        for (int i = 0; i < b.n; ++i) {
          q[i] += e * qd[i];
          u[i] += e * ud[i];
        }
        const auto o = b.outputs(q, u);
        return which < 0 ? o[FK_OUTPUT_KINETIC_ENERGY] + o[FK_OUTPUT_STRAIN_ENERGY] : o[which];
      };
      return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
    };
    // Scales: the power of the elastic forces, |u . f|; the momenta's rates of their parts.
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), b.n);
    const double power = std::abs(u.dot(b.forcing(s.q, s.u, none))) + 1;
    EXPECT_LT(std::abs(rate(-1)) / power, 1e-8) << "dE/dt, trial " << trial << " seed 14";
    const double mass = kBeam.rho * kBeam.L;
    const double force_scale = mass * ud.cwiseAbs().maxCoeff() + 1;
    EXPECT_LT(std::abs(rate(FK_OUTPUT_MOMENTUM_N1)) / force_scale, 1e-8) << "dP1/dt, trial " << trial;
    EXPECT_LT(std::abs(rate(FK_OUTPUT_MOMENTUM_N2)) / force_scale, 1e-8) << "dP2/dt, trial " << trial;
    EXPECT_LT(std::abs(rate(FK_OUTPUT_ANGULAR_MOMENTUM)) / (force_scale * kBeam.L * 3), 1e-8) << "dH/dt, trial " << trial;
  }
}

// The loads' generalized forces deliver their power: u . (f(loads) - f(0)) = T (w3 + d psi/dt)
// + R . v_Q, with psi the section's angle at dT and v_Q the velocity of the force's point, both
// from the field here (mode functions, the foreshortening integral by a 2000-point midpoint rule,
// whose error of order (dR/N)^2 is ~1e-8 of the power; 200 points left 3e-6) and
// differentiated numerically along the motion. The consistent model's torque acts through the
// angle to degree 4, so a small deflection is used (the gap is O(q^4)).
TEST_P(FieldKernels, LoadsDeliverTheirPower) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  // The sets with every load term (T, Ra1, Ra2, Rn1, Rn2); a subset set (_T, _TRn) emits the same
  // terms for the loads it carries.
  if (b.loads() != 5) GTEST_SKIP() << b.info->model << " carries a subset of the loads";
  const bool exact = b.info->variant == std::string("nonlinear");
  const CantileverModes modes;
  const int n = b.n, m = b.info->n_stretch, nb = b.info->n_bending;
  const double L = kBeam.L;
  auto field = [&](const std::vector<double>& q, int fld, int der, double x) {
    double v = 0;
    const int first = fld == 1 ? 0 : m, count = fld == 1 ? m : nb;
    for (int i = 0; i < count; ++i) v += modes.value(fld, i + 1, der, x, L) * q[first + i];
    return v;
  };
  auto f_law = [&](double w) { return exact ? 1 - std::sqrt(1 - w * w) : w * w / 2; };
  auto section_angle = [&](const std::vector<double>& q) {
    const double w = field(q, 2, 1, kBeam.dT);
    return std::atan2(w, 1 + field(q, 1, 1, kBeam.dT) - f_law(w)) + q[n - 1];
  };
  auto force_point = [&](const std::vector<double>& q) {
    double F = 0;
    const int N = 2000;
    for (int i = 0; i < N; ++i) F += f_law(field(q, 2, 1, (i + 0.5) * kBeam.dR / N)) * kBeam.dR / N;
    const double a1 = kBeam.dR + field(q, 1, 0, kBeam.dR) - F, a2 = field(q, 2, 0, kBeam.dR);
    const double th = q[n - 1];
    return std::pair{q[n - 3] + a1 * std::cos(th) - a2 * std::sin(th), q[n - 2] + a1 * std::sin(th) + a2 * std::cos(th)};
  };
  std::mt19937 rng(15u);
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(b, rng, exact ? 2.0 : 0.05);
    const std::vector<double> none(5, 0.0), loads = {7.0, 2.0, -3.0, 1.5, 4.0};
    const Eigen::VectorXd df = b.forcing(s.q, s.u, loads) - b.forcing(s.q, s.u, none);
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), n);
    const std::vector<double> qd = b.qdot(s.q, s.u);
    const double h = 1e-6;
    auto along = [&](double e) {
      std::vector<double> q = s.q;
      for (int i = 0; i < n; ++i) q[i] += e * qd[i];
      return q;
    };
    const double psi_rate = (section_angle(along(h)) - section_angle(along(-h))) / (2 * h);
    const auto [xp, yp] = force_point(along(h));
    const auto [xm, ym] = force_point(along(-h));
    const double vx = (xp - xm) / (2 * h), vy = (yp - ym) / (2 * h);
    // The force: Ra along a1, a2 (the root's frame), Rn along n1, n2.
    const double th = s.q[n - 1], c = std::cos(th), sn = std::sin(th);
    const double Rx = loads[1] * c - loads[2] * sn + loads[3], Ry = loads[1] * sn + loads[2] * c + loads[4];
    const double expected = loads[0] * psi_rate + Rx * vx + Ry * vy;
    EXPECT_NEAR(u.dot(df), expected, (exact ? 1e-7 : 1e-5) * (std::abs(expected) + 1))
        << "trial " << trial << " seed 15";
  }
}

// The rigid limit: at q = 0 the rigid block of M is the rigid beam's (rho L, rho L^2/2, rho L^3/3),
// and a rigid motion (q = 0, elastic rates 0, spin w3) feels only the centrifugal force
// rho L w3^2 L/2 along a1 in the v1 row (f_v1 = int rho w3^2 x) and nothing in v2, w3.
TEST_P(FieldKernels, RigidLimit) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  const int n = b.n;
  const std::vector<double> q(n, 0.0);
  const Eigen::MatrixXd M = b.mass(q);
  const double rho = kBeam.rho, L = kBeam.L;
  Eigen::Matrix3d rigid;
  rigid << rho * L, 0, 0, 0, rho * L, rho * L * L / 2, 0, rho * L * L / 2, rho * L * L * L / 3;
  EXPECT_LT((M.bottomRightCorner(3, 3) - rigid).norm(), 1e-12 * rigid.norm());
  std::vector<double> u(n, 0.0);
  u[n - 1] = 0.7;
  u[n - 3] = 0.3;
  const Eigen::VectorXd f = b.forcing(q, u, std::vector<double>(5, 0.0));
  EXPECT_NEAR(f[n - 3], rho * 0.49 * L * L / 2, 1e-12 * rho * L * L);
  EXPECT_NEAR(f[n - 2], -rho * L * 0.7 * 0.3, 1e-12 * rho * L);  // -w3 v1 int rho: Coriolis of the frame
  EXPECT_NEAR(f[n - 1], -rho * L * L / 2 * 0.7 * 0.3, 1e-12 * rho * L * L);
}

// To first order the field models are the paper's method: the linearization of M and f about
// q = 0, at rest and about a steady spin with a drift (v1, v2, w3 not small), equals present's
// (same modes). df/dq and df/du by the kernels' Jacobians; present's are exact, the field
// models' central differences, so the comparison is at 1e-6 of the largest entry.
TEST_P(FieldKernels, LinearizationEqualsThePresentMethods) {
  std::string present = GetParam();
  present.replace(0, present.find('_'), "present");
  const Bound b(GetParam(), kBeam), p(present, kBeam);
  ASSERT_NE(b.info, nullptr);
  ASSERT_NE(p.info, nullptr) << present;
  const int n = b.n;
  const std::vector<double> q(n, 0.0), loads(5, 0.0);
  EXPECT_LT((b.mass(q) - p.mass(q)).norm(), 1e-11 * p.mass(q).norm());
  for (double spin : {0.0, 0.8, 3.0}) {
    std::vector<double> u(n, 0.0);
    u[n - 3] = 0.4;
    u[n - 2] = -0.2;
    u[n - 1] = spin;
    Eigen::MatrixXd Jb = Eigen::MatrixXd::Zero(n, 2 * n), Jp = Jb;
    ASSERT_EQ(b.info->forcing_jacobian(0, q.data(), u.data(), loads.data(), b.c.data(), Jb.data()), FK_OK);
    ASSERT_EQ(p.info->forcing_jacobian(0, q.data(), u.data(), loads.data(), p.c.data(), Jp.data()), FK_OK);
    EXPECT_LT((Jb - Jp).cwiseAbs().maxCoeff(), 1e-6 * Jp.cwiseAbs().maxCoeff()) << "spin " << spin;
    EXPECT_LT((b.forcing(q, u, loads) - p.forcing(q, u, loads)).norm(), 1e-10 * (1 + p.forcing(q, u, loads).norm()));
    // And so the frequencies of the elastic block (K = -df/dq) agree.
    const int e = n - 3;
    auto freqs = [&](const Bound& k, const Eigen::MatrixXd& J) {
      const Eigen::MatrixXd K = -J.topLeftCorner(e, e), M = k.mass(q).topLeftCorner(e, e);
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (K + K.transpose()), M);
      return Eigen::VectorXd(es.eigenvalues());
    };
    const Eigen::VectorXd wb = freqs(b, Jb), wp = freqs(p, Jp);
    for (int i = 0; i < e; ++i) EXPECT_NEAR(wb[i] / wp[i], 1.0, 1e-6) << "spin " << spin << " mode " << i;
  }
}

// The analytic Jacobians (issue 25; docs/field_models.md "Analytic Jacobians") against central
// differences of the kernels they differentiate, on every shipped set, at states of large
// deflection with every load acting: [df/dq | df/du] of the forcing, D = d(M a)/dq of the mass,
// and the combined kernel equal to its parts. The differences' own error (h = 1e-6 (1 + |x|):
// truncation ~h^2, rounding ~1e-16 |f| / h) is below 1e-7 of the largest entry; a dropped term
// of the derivative densities shows as 1e-3 or more.
void expect_analytic_jacobians(const Bound& b) {
  const std::string model = b.info->model;
  const int n = b.n;
  std::mt19937 rng(25u);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(b, rng, 2.0);
    std::vector<double> loads(std::max(1, b.loads())), a(n);
    for (double& l : loads) l = 20 * U(rng);
    for (double& x : a) x = U(rng);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, 2 * n), D = Eigen::MatrixXd::Zero(n, n);
    EXPECT_EQ(b.info->forcing_jacobian(0, s.q.data(), s.u.data(), loads.data(), b.c.data(), J.data()), FK_OK);
    EXPECT_EQ(b.info->mass_jacobian(s.q.data(), b.c.data(), a.data(), D.data()), FK_OK);
    Eigen::MatrixXd Jn(n, 2 * n), Dn(n, n);
    const Eigen::Map<const Eigen::VectorXd> av(a.data(), n);
    for (int k = 0; k < 2 * n; ++k) {
      std::vector<double> q = s.q, u = s.u;
      double& x = k < n ? q[k] : u[k - n];
      const double x0 = x, h = 1e-6 * (1 + std::abs(x0));
      x = x0 + h;
      const Eigen::VectorXd fp = b.forcing(q, u, loads);
      const Eigen::VectorXd Map = k < n ? Eigen::VectorXd(b.mass(q) * av) : Eigen::VectorXd();
      x = x0 - h;
      Jn.col(k) = (fp - b.forcing(q, u, loads)) / (2 * h);
      if (k < n) Dn.col(k) = (Map - b.mass(q) * av) / (2 * h);
    }
    const double js = J.cwiseAbs().maxCoeff(), ds = D.cwiseAbs().maxCoeff();
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-7 * js) << model << " trial " << trial << " seed 25";
    EXPECT_LT((D - Dn).cwiseAbs().maxCoeff(), 1e-7 * ds) << model << " trial " << trial << " seed 25";
    // Columns of small entries too (the rates' columns are much smaller than the stiffness').
    for (int k = 0; k < 2 * n; ++k)
      EXPECT_LT((J.col(k) - Jn.col(k)).cwiseAbs().maxCoeff(),
                1e-6 * J.col(k).cwiseAbs().maxCoeff() + 1e-9 * js)
          << model << " column " << k << " trial " << trial;
    Eigen::MatrixXd JDM = Eigen::MatrixXd::Zero(n, 4 * n);
    EXPECT_EQ(b.info->jacobians(0, s.q.data(), s.u.data(), loads.data(), b.c.data(), a.data(), JDM.data()),
              FK_OK);
    EXPECT_LT((JDM.leftCols(2 * n) - J).cwiseAbs().maxCoeff(), 1e-12 * js) << model;
    EXPECT_LT((JDM.middleCols(2 * n, n) - D).cwiseAbs().maxCoeff(), 1e-12 * ds) << model;
    EXPECT_LT((JDM.rightCols(n) - b.mass(s.q)).cwiseAbs().maxCoeff(), 1e-12 * b.mass(s.q).cwiseAbs().maxCoeff());
  }
}

TEST_P(FieldKernels, AnalyticJacobiansEqualCentralDifferences) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr);
  expect_analytic_jacobians(b);
}

// ---------------------------------------------------------------- GiNaC's evaluation

// M, f and the outputs assembled here from the derivation's densities, each evaluated by GiNaC
// (subs and evalf) at the nodes of the rules of `spec` (the kernel's own orders, or others):
// an implementation of the quadrature independent of the emitted code.
struct Assembled {
  Eigen::MatrixXd M;
  Eigen::VectorXd f;
  double kinetic = 0, strain = 0;
};
Assembled ginac_assembly(const fg::FieldSpec& spec, const ParameterInputs& in, const std::vector<double>& q,
                         const std::vector<double>& u, const std::vector<double>& loads) {
  const fg::FieldDerivation d(spec);
  const CantileverModes modes;
  const int n = d.n(), m = spec.n_stretch, nb = spec.n_bending;
  const double L = in.L;
  auto eval = [](const ex& e, const GiNaC::exmap& map) {
    return ex_to<numeric>(GiNaC::evalf(e.subs(map))).to_double();
  };
  GiNaC::exmap common{{d.rho, in.rho},  {d.EA, in.EA}, {d.EI, in.EI},       {d.L, L},
                      {d.dT, in.dT},    {d.dR, in.dR}, {d.theta, q[n - 1]}, {d.xs, q[n - 3]},
                      {d.ys, q[n - 2]}, {d.gx, in.gx}, {d.gy, in.gy}};
  for (int i = 0; i < n; ++i) {
    common[d.coordinates[i]] = q[i];
    common[d.speeds[i]] = u[i];
  }
  for (std::size_t i = 0; i < d.loads.size(); ++i) common[d.loads[i]] = loads[i];
  // Field values and auxiliary symbols of a point p at x.
  auto point_map = [&](const fg::PointSymbols& p, double x, double F, const std::vector<double>& Fk, double G) {
    GiNaC::exmap map = common;
    double s = 0, s1 = 0, s2 = 0, u2 = 0, w = 0, w2 = 0, sd = 0, u2d = 0, wd = 0, Fd = 0;
    map[p.x] = x;
    for (int i = 0; i < m; ++i)
      for (int der = 0; der < 3; ++der) map[p.phi1[der][i]] = modes.value(1, i + 1, der, x, L);
    for (int k = 0; k < nb; ++k)
      for (int der = 0; der < 3; ++der) map[p.phi2[der][k]] = modes.value(2, k + 1, der, x, L);
    for (int i = 0; i < m; ++i) {
      s += modes.value(1, i + 1, 0, x, L) * q[i];
      s1 += modes.value(1, i + 1, 1, x, L) * q[i];
      s2 += modes.value(1, i + 1, 2, x, L) * q[i];
      sd += modes.value(1, i + 1, 0, x, L) * u[i];
    }
    for (int k = 0; k < nb; ++k) {
      u2 += modes.value(2, k + 1, 0, x, L) * q[m + k];
      w += modes.value(2, k + 1, 1, x, L) * q[m + k];
      w2 += modes.value(2, k + 1, 2, x, L) * q[m + k];
      u2d += modes.value(2, k + 1, 0, x, L) * u[m + k];
      wd += modes.value(2, k + 1, 1, x, L) * u[m + k];
      Fd += Fk[k] * u[m + k];
    }
    const std::pair<const GiNaC::symbol*, double> vals[] = {{&p.s, s},   {&p.s1, s1}, {&p.s2, s2}, {&p.u2, u2},
                                                            {&p.w, w},   {&p.w2, w2}, {&p.sd, sd}, {&p.u2d, u2d},
                                                            {&p.wd, wd}, {&p.F, F},   {&p.Fd, Fd}, {&p.G, G}};
    for (const auto& [sym, v] : vals) map[*sym] = v;
    for (int k = 0; k < nb; ++k) map[p.Fk[k]] = Fk[k];
    for (const auto& [sym, v] : d.auxiliary_values(p)) map[sym] = GiNaC::evalf(v.subs(map));
    return map;
  };
  // The nested integrals over [a, b] by an order-`order` rule, added to F, Fk, G.
  auto nested = [&](double a, double b, int order, double& F, std::vector<double>& Fk, double& G) {
    const fg::GaussRule& r = fg::gauss_legendre(order);
    for (int i = 0; i < order; ++i) {
      const double x = a + (b - a) * r.node[i], wgt = r.weight[i] * (b - a);
      const GiNaC::exmap map = point_map(d.node, x, 0, std::vector<double>(nb, 0.0), 0);
      F += wgt * eval(d.foreshortening, map);
      const double slope = eval(d.foreshortening_slope, map);
      for (int k = 0; k < nb; ++k) Fk[k] += wgt * slope * modes.value(2, k + 1, 1, x, L);
      G += wgt * eval(d.foreshortening_rate, map);
    }
  };
  Assembled out;
  out.M = Eigen::MatrixXd::Zero(n, n);
  out.f = Eigen::VectorXd::Zero(n);
  const int No = fg::outer_order(spec), Ni = fg::inner_order(spec);
  const fg::GaussRule& outer = fg::gauss_legendre(No);
  double F = 0, G = 0;
  std::vector<double> Fk(nb, 0.0);
  for (int g = 0; g < No; ++g) {
    nested(L * (g == 0 ? 0.0 : outer.node[g - 1]), L * outer.node[g], Ni, F, Fk, G);
    const double x = L * outer.node[g], W = L * outer.weight[g];
    GiNaC::exmap map = point_map(d.node, x, F, Fk, G);
    map[d.A1] = eval(d.remainder_a1, map);
    map[d.A2] = eval(d.remainder_a2, map);
    const GiNaC::symbol* E[4] = {&d.E_s1, &d.E_s2, &d.E_w, &d.E_w2};
    for (int j = 0; j < 4; ++j) map[*E[j]] = eval(d.energy_gradient[j], map);
    for (int r = 0; r < n; ++r) {
      for (int c = r; c < n; ++c) out.M(r, c) += W * eval(d.mass_density[r][c], map);
      out.f[r] += W * eval(d.inertia_force_density[r] + d.elastic_force_density[r], map);
    }
    out.kinetic += W * eval(d.kinetic_energy_density, map);
    out.strain += W * eval(d.strain_energy_density + d.gravity_potential_density, map);
  }
  out.M.triangularView<Eigen::StrictlyLower>() = out.M.transpose().triangularView<Eigen::StrictlyLower>();
  // Loads: the torque's section at dT, the force's point at dR (nested integrals over [0, dR]).
  GiNaC::exmap lm = point_map(d.torque_point, in.dT, 0, std::vector<double>(nb, 0.0), 0);
  double FR = 0, GR = 0;
  std::vector<double> FkR(nb, 0.0);
  if (in.dR > 0) nested(0, in.dR, fg::force_order(spec), FR, FkR, GR);
  for (const auto& [k, v] : point_map(d.force_point, in.dR, FR, FkR, GR)) lm[k] = v;
  for (int r = 0; r < n; ++r) out.f[r] += eval(d.active_force[r], lm);
  // The hub's point terms (zero without a hub).
  GiNaC::exmap hm = common;
  hm.insert({{d.m_hub, in.m_hub}, {d.J_hub, in.J_hub}, {d.r_hub, in.r_hub}});
  for (int r = 0; r < n; ++r) {
    out.f[r] += eval(d.hub_force[r], hm);
    for (int c = 0; c < n; ++c) out.M(r, c) += eval(d.hub_mass[r][c], hm);
  }
  out.kinetic += eval(d.hub_kinetic_energy, hm);
  out.strain += eval(d.hub_potential, hm);
  // The distributed load by the kernels' rules: the outer rule over [0, dD1] minus over [0, dD0],
  // each with its own nested pass from 0.
  if (spec.loads.distributed) {
    for (int rule = 0; rule < 2; ++rule) {
      const double b = rule == 0 ? in.dD1 : in.dD0, sign = rule == 0 ? 1.0 : -1.0;
      double FD = 0, GD = 0;
      std::vector<double> FkD(nb, 0.0);
      for (int g = 0; g < No; ++g) {
        nested(b * (g == 0 ? 0.0 : outer.node[g - 1]), b * outer.node[g], Ni, FD, FkD, GD);
        const GiNaC::exmap map = point_map(d.node, b * outer.node[g], FD, FkD, GD);
        for (int r = 0; r < n; ++r)
          out.f[r] += sign * b * outer.weight[g] * eval(d.distributed_density[r], map);
      }
    }
  }
  // The tip body's point terms at L, with the nested integrals continued over [x_N, L].
  if (spec.tip) {
    nested(L * outer.node[No - 1], L, Ni, F, Fk, G);
    GiNaC::exmap tm = point_map(d.tip_point, L, F, Fk, G);
    tm.insert({{d.m_tip, in.m_tip}, {d.J_tip, in.J_tip}, {d.e_tip, in.e_tip}});
    double s1d = 0;
    for (int i = 0; i < m; ++i) s1d += modes.value(1, i + 1, 1, L, L) * u[i];
    tm[d.tip_s1d] = s1d;
    for (int r = 0; r < n; ++r) {
      out.f[r] += eval(d.tip_force[r], tm);
      for (int c = 0; c < n; ++c) out.M(r, c) += eval(d.tip_mass[r][c], tm);
    }
    out.kinetic += eval(d.tip_kinetic_energy, tm);
    out.strain += eval(d.tip_potential, tm);
  }
  return out;
}

fg::FieldSpec spec_of(const fk_model_info& info) {
  flexkane::ModelId id;
  id.variant = flexkane::parse_variant(info.variant);
  id.n_stretch = info.n_stretch;
  id.n_bending = info.n_bending;
  return fg::field_spec(id);
}

// The emitted kernels equal GiNaC's evaluation of the same densities by the same rules (the
// consistent model's inner integrals come from tables there and from the cumulative pass here).
TEST(FieldKernelsVsGinac, MassForcingAndEnergiesAgree) {
  for (const std::string model : {"consistent_2x3", "nonlinear_2x3", "nonlinear_3x5"}) {
    const Bound b(model, kBeam);
    ASSERT_NE(b.info, nullptr);
    std::mt19937 rng(16u);
    const State s = random_state(b, rng, 3.0);
    const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0};
    const Assembled a = ginac_assembly(spec_of(*b.info), kBeam, s.q, s.u, loads);
    const Eigen::MatrixXd M = b.mass(s.q);
    const Eigen::VectorXd f = b.forcing(s.q, s.u, loads);
    const auto o = b.outputs(s.q, s.u);
    EXPECT_LT((M - a.M).cwiseAbs().maxCoeff(), 1e-12 * a.M.cwiseAbs().maxCoeff()) << model;
    EXPECT_LT((f - a.f).cwiseAbs().maxCoeff(), 1e-11 * a.f.cwiseAbs().maxCoeff()) << model;
    EXPECT_NEAR(o[FK_OUTPUT_KINETIC_ENERGY], a.kinetic, 1e-12 * a.kinetic) << model;
    EXPECT_NEAR(o[FK_OUTPUT_STRAIN_ENERGY], a.strain, 1e-11 * a.strain) << model;
  }
}

// The quadrature orders are chosen by the error they add against the model's own error against
// the FE (issue 25; docs/field_models.md "Quadrature orders"): at a state of Problem 2's size
// (tip 3.5 m; the nonlinear sets' slope at 0.6, Problem 2 reaching 0.46) the accelerations
// M^-1 f move, against rules of twice the orders (evaluated by GiNaC), by less than a twentieth of
// the model's relative tip error against the FE on Problem 2 (docs/field_models.md: consistent 2x3
// 0.295 m, nonlinear 2x3 0.0193 m, 3x5 0.0054 m, of a 3.3 m peak). The state excites every mode
// with rates of order one, so this bounds more than the runs show (their tips move by 1e-7 m).
TEST(FieldKernelsVsGinac, QuadratureErrorIsBelowTheModelsError) {
  const std::pair<std::string, double> sets[] = {
      {"consistent_2x3", 0.295}, {"nonlinear_2x3", 0.0193}, {"nonlinear_3x5", 0.0054}};
  for (const auto& [model, tip_error] : sets) {
    const Bound b(model, kBeam);
    ASSERT_NE(b.info, nullptr);
    fg::FieldSpec fine = spec_of(*b.info);
    fine.outer_order = 2 * fg::outer_order(fine);
    fine.inner_order = 2 * fg::inner_order(fine);
    fine.force_order = 2 * fg::force_order(fine);
    std::mt19937 rng(17u);
    State s = random_state(b, rng, 3.5);
    if (b.info->variant == std::string("nonlinear")) limit_slope(b, s.q, 0.6);
    const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0};
    const Assembled a = ginac_assembly(fine, kBeam, s.q, s.u, loads);
    const Eigen::VectorXd ud = b.mass(s.q).llt().solve(b.forcing(s.q, s.u, loads));
    const Eigen::VectorXd ua = a.M.llt().solve(a.f);
    const double bound = tip_error / 3.3 / 20;
    EXPECT_LT((ud - ua).norm(), bound * ua.norm()) << model << ": " << (ud - ua).norm() / ua.norm();
  }
}

// The nonlinear model's exact foreshortening 1 - sqrt(1 - u2'^2) has no value where |u2'| >= 1
// (a section turned past 90 degrees from the root; issue 17): there every kernel that integrates
// over the span returns FK_OUT_OF_DOMAIN, and just inside (|u2'| = 0.99 at the tip) FK_OK.
TEST(NonlinearDomain, KernelsReturnOutOfDomainWhereTheSlopeReachesOne) {
  for (const std::string model : {"nonlinear_0x1", "nonlinear_2x3", "nonlinear_3x5"}) {
    const Bound b(model, kBeam);
    ASSERT_NE(b.info, nullptr) << model;
    const int n = b.n, m = b.info->n_stretch;
    // The first mode's slope is largest at the free end (u2' = phi2_1'(L) q2_1).
    const double tip_slope = CantileverModes().value(2, 1, 1, kBeam.L, kBeam.L);
    for (double slope : {0.99, 1.01}) {
      std::vector<double> q(n, 0.0), u(n, 0.1), out(FK_N_OUTPUTS), f(n);
      std::vector<double> M(n * n), loads(std::max(1, b.loads()), 1.0);
      q[m] = slope / tip_slope;
      const int expected = slope < 1 ? FK_OK : FK_OUT_OF_DOMAIN;
      EXPECT_EQ(b.info->mass(q.data(), b.c.data(), M.data()), expected) << model << " slope " << slope;
      EXPECT_EQ(b.info->forcing(0, q.data(), u.data(), loads.data(), b.c.data(), f.data()), expected)
          << model << " slope " << slope;
      EXPECT_EQ(b.info->outputs(q.data(), u.data(), b.c.data(), out.data()), expected) << model << " slope " << slope;
      std::vector<double> J(2 * n * n), D(n * n), JDM(4 * n * n), a(n, 1.0);
      EXPECT_EQ(b.info->forcing_jacobian(0, q.data(), u.data(), loads.data(), b.c.data(), J.data()), expected)
          << model << " slope " << slope;
      EXPECT_EQ(b.info->mass_jacobian(q.data(), b.c.data(), a.data(), D.data()), expected) << model << " slope " << slope;
      EXPECT_EQ(b.info->jacobians(0, q.data(), u.data(), loads.data(), b.c.data(), a.data(), JDM.data()), expected)
          << model << " slope " << slope;
    }
  }
}

// The outputs' kinetic energy and momenta are M(q)'s (exact inertia: v_P is linear in the speeds,
// so T = u^T M u / 2 and the generalized momenta M u are the rigid speeds' momenta: a1, a2 and the
// angular momentum about O), although the outputs kernel sums its own densities (in lanes where
// they run: docs/kernel_bench.md, "The per-sample cost of a modal run") and M another rule's
// order. Momenta in N from a1, a2; the angular momentum about O* adds r_O x p.
TEST_P(FieldKernels, OutputsAreTheMassMatrixsEnergyAndMomenta) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr) << GetParam();
  std::mt19937 rng(23u);
  const int n = b.n;
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(b, rng, 0.5 + trial);
    const Eigen::MatrixXd M = b.mass(s.q);
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), n);
    const Eigen::VectorXd p = M * u;
    const auto o = b.outputs(s.q, s.u);
    const double T = 0.5 * u.dot(p), theta = s.q[n - 1];
    const double ct = std::cos(theta), st = std::sin(theta);
    const double p1 = ct * p[n - 3] - st * p[n - 2], p2 = st * p[n - 3] + ct * p[n - 2];
    const double scale = p.cwiseAbs().maxCoeff() * (1 + std::abs(s.q[n - 3]) + std::abs(s.q[n - 2]));
    EXPECT_NEAR(o[FK_OUTPUT_KINETIC_ENERGY], T, 1e-12 * T) << GetParam();
    EXPECT_NEAR(o[FK_OUTPUT_MOMENTUM_N1], p1, 1e-12 * scale) << GetParam();
    EXPECT_NEAR(o[FK_OUTPUT_MOMENTUM_N2], p2, 1e-12 * scale) << GetParam();
    EXPECT_NEAR(o[FK_OUTPUT_ANGULAR_MOMENTUM], s.q[n - 3] * p2 - s.q[n - 2] * p1 + p[n - 1], 1e-12 * scale)
        << GetParam();
  }
}

// mass_sample (kernel_abi.h, the per-sample check's M: mass's sums with the nodes in lanes) is
// M(q) to rounding, entry by entry and on the same pattern; and a set without the optional row is
// a valid set whose mass_sample is mass (docs/kernel_bench.md, "The per-sample cost of a modal run").
TEST_P(FieldKernels, MassSampleIsTheMassToRounding) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr) << GetParam();
  ASSERT_NE(b.info->mass_sample, nullptr) << GetParam();
  const fk_pattern &ps = b.info->mass_sample_pattern, &pm = b.info->mass_pattern;
  ASSERT_EQ(ps.nnz, pm.nnz) << GetParam();
  for (int i = 0; i < ps.nnz; ++i) EXPECT_EQ(ps.index[i], pm.index[i]) << GetParam();
  std::mt19937 rng(41u);
  const int n = b.n;
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(b, rng, 0.5 + trial);
    const Eigen::MatrixXd M = b.mass(s.q);
    Eigen::MatrixXd Ms = Eigen::MatrixXd::Zero(n, n);  // a kernel writes its pattern's entries
    ASSERT_EQ(b.info->mass_sample(s.q.data(), b.c.data(), Ms.data()), FK_OK) << GetParam();
    const double scale = M.cwiseAbs().maxCoeff();
    for (int k = 0; k < n * n; ++k)
      EXPECT_NEAR(Ms.data()[k], M.data()[k], 1e-13 * scale) << GetParam() << " entry " << k;
  }
  fk_model_info without = *b.info;
  without.mass_sample = nullptr;
  EXPECT_NO_THROW(flexkane::check_kernel_set(without)) << GetParam();
  const State s = random_state(b, rng, 1.0);
  flexkane::KernelArguments in;
  in.q = s.q.data();
  in.c = b.c.data();
  Eigen::MatrixXd Mn = Eigen::MatrixXd::Zero(n, n);
  flexkane::call_kernel(without, FK_KERNEL_mass_sample, in, Mn.data());
  EXPECT_EQ((Mn - b.mass(s.q)).cwiseAbs().maxCoeff(), 0.0) << GetParam();
  without.mass = nullptr;
  EXPECT_THROW(flexkane::check_kernel_set(without), flexkane::KernelError) << GetParam();
}

// mass_outputs (kernel_abi.h, the per-sample pair in one pass) is mass_sample's M and the outputs
// kernel's entries to rounding: M entry by entry (1e-13 of max |M|), the tip and the strain energy
// (1e-13 relative), the kinetic energy and momenta, which it takes from M u (1e-13 of the scales of
// OutputsAreTheMassMatrixsEnergyAndMomenta); its pattern is mass's and the outputs' at n * n. A
// set without the optional row is valid, and call_kernel gives mass_sample and outputs there
// (docs/kernel_bench.md, "One pass for a sample's M and outputs").
TEST_P(FieldKernels, MassOutputsIsMassSampleAndOutputs) {
  const Bound b(GetParam(), kBeam);
  ASSERT_NE(b.info, nullptr) << GetParam();
  ASSERT_NE(b.info->mass_outputs, nullptr) << GetParam();
  const int n = b.n, nn = n * n;
  const fk_pattern &po = b.info->mass_outputs_pattern, &pm = b.info->mass_pattern;
  ASSERT_EQ(po.nnz, pm.nnz + FK_N_OUTPUTS) << GetParam();
  for (int i = 0; i < pm.nnz; ++i) EXPECT_EQ(po.index[i], pm.index[i]) << GetParam();
  for (int i = 0; i < FK_N_OUTPUTS; ++i) EXPECT_EQ(po.index[pm.nnz + i], nn + i) << GetParam();
  std::mt19937 rng(59u);
  for (int trial = 0; trial < 6; ++trial) {
    const State s = random_state(b, rng, 0.25 + trial);
    Eigen::MatrixXd Ms = Eigen::MatrixXd::Zero(n, n);
    ASSERT_EQ(b.info->mass_sample(s.q.data(), b.c.data(), Ms.data()), FK_OK) << GetParam();
    const auto o = b.outputs(s.q, s.u);
    std::vector<double> MO(nn + FK_N_OUTPUTS, 0.0);
    ASSERT_EQ(b.info->mass_outputs(s.q.data(), s.u.data(), b.c.data(), MO.data()), FK_OK) << GetParam();
    const double mscale = Ms.cwiseAbs().maxCoeff();
    for (int k = 0; k < nn; ++k)
      EXPECT_NEAR(MO[k], Ms.data()[k], 1e-13 * mscale) << GetParam() << " entry " << k;
    const double* out = MO.data() + nn;
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), n);
    const Eigen::VectorXd p = Ms * u;
    const double pscale = p.cwiseAbs().maxCoeff() * (1 + std::abs(s.q[n - 3]) + std::abs(s.q[n - 2]));
    for (int i :
         {FK_OUTPUT_TIP_LATERAL, FK_OUTPUT_TIP_AXIAL, FK_OUTPUT_KINETIC_ENERGY, FK_OUTPUT_STRAIN_ENERGY})
      EXPECT_NEAR(out[i], o[i], 1e-13 * std::abs(o[i])) << GetParam() << " output " << i;
    for (int i : {FK_OUTPUT_MOMENTUM_N1, FK_OUTPUT_MOMENTUM_N2, FK_OUTPUT_ANGULAR_MOMENTUM})
      EXPECT_NEAR(out[i], o[i], 1e-13 * pscale) << GetParam() << " output " << i;
  }
  fk_model_info without = *b.info;
  without.mass_outputs = nullptr;
  EXPECT_NO_THROW(flexkane::check_kernel_set(without)) << GetParam();
  const State s = random_state(b, rng, 1.0);
  flexkane::KernelArguments in;
  in.q = s.q.data();
  in.u = s.u.data();
  in.c = b.c.data();
  std::vector<double> MO(nn + FK_N_OUTPUTS, 0.0);
  flexkane::call_kernel(without, FK_KERNEL_mass_outputs, in, MO.data());
  Eigen::MatrixXd Ms = Eigen::MatrixXd::Zero(n, n);
  ASSERT_EQ(b.info->mass_sample(s.q.data(), b.c.data(), Ms.data()), FK_OK) << GetParam();
  for (int k = 0; k < nn; ++k) EXPECT_EQ(MO[k], Ms.data()[k]) << GetParam() << " entry " << k;
  const auto o = b.outputs(s.q, s.u);
  for (int i = 0; i < FK_N_OUTPUTS; ++i) EXPECT_EQ(MO[nn + i], o[i]) << GetParam() << " output " << i;
}

INSTANTIATE_TEST_SUITE_P(Shipped, FieldKernels, ::testing::ValuesIn(kSets),
                         [](const auto& info) { return info.param; });

// ---------------------------------------------------------------- gravity (issue 27)

// Gravity in the field models (docs/systems.md, "Gravity"): sets made on demand with every load
// and gravity, g with both components so that both of its resolutes in A act.
ParameterInputs with_gravity(ParameterInputs in, double gx, double gy) {
  in.gx = gx;
  in.gy = gy;
  return in;
}
const ParameterInputs kBeamG = with_gravity(kBeam, 3.0, -9.81);

class FieldGravity : public ::testing::TestWithParam<std::string> {
 protected:
  const fk_model_info& set() const { return flexkane::find_kernel(flexkane::parse_model_entry(GetParam())); }
};

// The emitted kernels equal GiNaC's evaluation of the derivation's densities, gravity and its
// potential included (the outputs' energy entry is U + V).
TEST_P(FieldGravity, KernelsEqualGinacsEvaluation) {
  const Bound b(&set(), kBeamG);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(27u);
  const State s = random_state(b, rng, 3.0);
  const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0};
  const Assembled a =
      ginac_assembly(fg::field_spec(flexkane::parse_model_entry(GetParam())), kBeamG, s.q, s.u, loads);
  const Eigen::VectorXd f = b.forcing(s.q, s.u, loads);
  const auto o = b.outputs(s.q, s.u);
  EXPECT_LT((b.mass(s.q) - a.M).cwiseAbs().maxCoeff(), 1e-12 * a.M.cwiseAbs().maxCoeff());
  EXPECT_LT((f - a.f).cwiseAbs().maxCoeff(), 1e-11 * a.f.cwiseAbs().maxCoeff());
  EXPECT_NEAR(o[FK_OUTPUT_STRAIN_ENERGY], a.strain, 1e-11 * std::abs(a.strain));
  // And the potential is there: the same kernel with g = 0 gives another energy.
  const Bound b0(&set(), kBeam);
  EXPECT_GT(std::abs(o[FK_OUTPUT_STRAIN_ENERGY] - b0.outputs(s.q, s.u)[FK_OUTPUT_STRAIN_ENERGY]), 1.0);
}

// Gravity's generalized forces are -grad V mapped by the kinematics, V the outputs' energy entry
// with g minus the same without: for each speed r, F_r = -dV/dq . qdot(q, e_r) (fourth-order
// central differences along qdot(q, e_r)), so they also deliver V's rate -dV/dt = u . F for every
// u. F = f(g) - f(0) at the same state; the speeds' own terms cancel in the difference.
TEST_P(FieldGravity, ForcesAreMinusTheGradientOfThePotential) {
  const Bound bg(&set(), kBeamG), b0(&set(), kBeam);
  ASSERT_NE(bg.info, nullptr);
  const int n = bg.n;
  std::mt19937 rng(28u);
  const std::vector<double> none(std::max(1, bg.loads()), 0.0);
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(bg, rng, 3.0);
    const Eigen::VectorXd F = bg.forcing(s.q, s.u, none) - b0.forcing(s.q, s.u, none);
    auto V = [&](const std::vector<double>& q) {
      return bg.outputs(q, s.u)[FK_OUTPUT_STRAIN_ENERGY] - b0.outputs(q, s.u)[FK_OUTPUT_STRAIN_ENERGY];
    };
    const double scale = F.cwiseAbs().maxCoeff();
    double power = 0, rate = 0;
    for (int r = 0; r < n; ++r) {
      std::vector<double> e(n, 0.0);
      e[r] = 1;
      const std::vector<double> qd = bg.qdot(s.q, e);
      const double h = 1e-4 * (r < bg.info->n_stretch ? 1e-2 : 1.0);
      auto along = [&](double t) {
        std::vector<double> q = s.q;
        for (int i = 0; i < n; ++i) q[i] += t * qd[i];
        return V(q);
      };
      const double dV = (-along(2 * h) + 8 * along(h) - 8 * along(-h) + along(-2 * h)) / (12 * h);
      EXPECT_LT(std::abs(F[r] + dV), 1e-7 * scale) << GetParam() << " speed " << r << " trial " << trial;
      power += s.u[r] * F[r];
      rate += s.u[r] * dV;
    }
    EXPECT_LT(std::abs(power + rate), 1e-7 * (std::abs(power) + scale)) << GetParam() << " trial " << trial;
  }
}

// Without loads E = T + U + V is constant at every state (dE/dt = 0 by central differences along
// the motion, as FreeMotionConservesEnergyAndMomentaAtEveryState): gravity's forces and its
// potential are of one kind. The momenta are not conserved under gravity: dP/dt = m g.
TEST_P(FieldGravity, EnergyWithGravityIsConservedAtEveryState) {
  const Bound b(&set(), kBeamG);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(29u);
  const std::vector<double> none(std::max(1, b.loads()), 0.0);
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(b, rng, 3.0);
    const Eigen::VectorXd ud = b.mass(s.q).llt().solve(b.forcing(s.q, s.u, none));
    const std::vector<double> qd = b.qdot(s.q, s.u);
    auto at = [&](double e, int which) {
      std::vector<double> q = s.q, u = s.u;
      for (int i = 0; i < b.n; ++i) {
        q[i] += e * qd[i];
        u[i] += e * ud[i];
      }
      const auto o = b.outputs(q, u);
      return which < 0 ? o[FK_OUTPUT_KINETIC_ENERGY] + o[FK_OUTPUT_STRAIN_ENERGY] : o[which];
    };
    auto rate = [&](int which) {
      const double h = 1e-4;
      return (-at(2 * h, which) + 8 * at(h, which) - 8 * at(-h, which) + at(-2 * h, which)) / (12 * h);
    };
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), b.n);
    const double power = std::abs(u.dot(b.forcing(s.q, s.u, none))) + 1;
    EXPECT_LT(std::abs(rate(-1)) / power, 1e-8) << GetParam() << " trial " << trial;
    const double weight = kBeam.rho * kBeam.L;  // dP/dt = m g
    EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N1), weight * kBeamG.gx, 1e-6 * weight * 10) << GetParam();
    EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N2), weight * kBeamG.gy, 1e-6 * weight * 10) << GetParam();
  }
}

// The analytic Jacobians carry gravity's terms (its d/dtheta): against central differences.
TEST_P(FieldGravity, AnalyticJacobiansEqualCentralDifferences) {
  const Bound b(&set(), kBeamG);
  ASSERT_NE(b.info, nullptr);
  expect_analytic_jacobians(b);
}

// ---------------------------------------------------------------- the hub (issue 27)

// A rigid hub at the left end (docs/systems.md, "Hub"), with gravity and every load, the hub's
// included: sets made on demand.
ParameterInputs with_hub(ParameterInputs in) {
  in.m_hub = 12.0;
  in.J_hub = 3.0;
  in.r_hub = 0.7;
  return in;
}
const ParameterInputs kBeamGH = with_hub(kBeamG);

class FieldHub : public FieldGravity {};

// The kernels equal GiNaC's evaluation of the derivation's densities and the hub's point terms.
TEST_P(FieldHub, KernelsEqualGinacsEvaluation) {
  const Bound b(&set(), kBeamGH);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(31u);
  const State s = random_state(b, rng, 3.0);
  const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0, 5.0, -2.0, 1.0, 3.0, -4.0};
  ASSERT_EQ(b.loads(), 10);
  const Assembled a =
      ginac_assembly(fg::field_spec(flexkane::parse_model_entry(GetParam())), kBeamGH, s.q, s.u, loads);
  const auto o = b.outputs(s.q, s.u);
  EXPECT_LT((b.mass(s.q) - a.M).cwiseAbs().maxCoeff(), 1e-12 * a.M.cwiseAbs().maxCoeff());
  EXPECT_LT((b.forcing(s.q, s.u, loads) - a.f).cwiseAbs().maxCoeff(), 1e-11 * a.f.cwiseAbs().maxCoeff());
  EXPECT_NEAR(o[FK_OUTPUT_KINETIC_ENERGY], a.kinetic, 1e-12 * a.kinetic);
  EXPECT_NEAR(o[FK_OUTPUT_STRAIN_ENERGY], a.strain, 1e-11 * std::abs(a.strain));
  // The hub is there: its mass in the rigid block.
  const Bound b0(&set(), kBeamG);
  EXPECT_NEAR(b.mass(s.q)(b.n - 1, b.n - 1) - b0.mass(s.q)(b.n - 1, b.n - 1),
              kBeamGH.J_hub + kBeamGH.m_hub * kBeamGH.r_hub * kBeamGH.r_hub, 1e-9);
}

// M is the Hessian of T, the hub's 1/2 m_hub |v_H|^2 + 1/2 J_hub w3^2 (from its velocity) included.
TEST_P(FieldHub, MassIsTheHessianOfTheKineticEnergy) {
  const Bound b(&set(), kBeamGH);
  ASSERT_NE(b.info, nullptr);
  expect_mass_is_the_hessian(b);
}

// Without loads E = T + U + V is constant at every state, the hub's energies included, and the
// momenta change at the weight's rate, dP/dt = (m + m_hub) g.
TEST_P(FieldHub, EnergyIsConservedAtEveryState) {
  const Bound b(&set(), kBeamGH);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(32u);
  const std::vector<double> none(std::max(1, b.loads()), 0.0);
  for (int trial = 0; trial < 4; ++trial) {
    const State s = random_state(b, rng, 3.0);
    const Eigen::VectorXd ud = b.mass(s.q).llt().solve(b.forcing(s.q, s.u, none));
    const std::vector<double> qd = b.qdot(s.q, s.u);
    auto at = [&](double e, int which) {
      std::vector<double> q = s.q, u = s.u;
      for (int i = 0; i < b.n; ++i) {
        q[i] += e * qd[i];
        u[i] += e * ud[i];
      }
      const auto o = b.outputs(q, u);
      return which < 0 ? o[FK_OUTPUT_KINETIC_ENERGY] + o[FK_OUTPUT_STRAIN_ENERGY] : o[which];
    };
    auto rate = [&](int which) {
      const double h = 1e-4;
      return (-at(2 * h, which) + 8 * at(h, which) - 8 * at(-h, which) + at(-2 * h, which)) / (12 * h);
    };
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), b.n);
    const double power = std::abs(u.dot(b.forcing(s.q, s.u, none))) + 1;
    EXPECT_LT(std::abs(rate(-1)) / power, 1e-8) << GetParam() << " trial " << trial;
    const double weight = kBeam.rho * kBeam.L + kBeamGH.m_hub;
    EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N1), weight * kBeamG.gx, 1e-5 * weight) << GetParam();
    EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N2), weight * kBeamG.gy, 1e-5 * weight) << GetParam();
  }
}

// The hub's loads deliver their power: u . (f(hub loads) - f(0)) = Th w3 + R_h . v_H, with
// v_H = v1 a1 + (v2 - r_hub w3) a2 and R_h's n1, n2 parts resolved by theta here.
TEST_P(FieldHub, HubLoadsDeliverTheirPower) {
  const Bound b(&set(), kBeamGH);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(33u);
  const int n = b.n;
  const std::vector<double> none(10, 0.0);
  const std::vector<double> hub = {0, 0, 0, 0, 0, 5.0, -2.0, 1.0, 3.0, -4.0};  // Th, Rha1, Rha2, Rhn1, Rhn2
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(b, rng, 3.0);
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), n);
    const double power = u.dot(b.forcing(s.q, s.u, hub) - b.forcing(s.q, s.u, none));
    const double th = s.q[n - 1], v1 = s.u[n - 3], v2 = s.u[n - 2], w3 = s.u[n - 1];
    const double R1 = hub[6] + hub[8] * std::cos(th) + hub[9] * std::sin(th);
    const double R2 = hub[7] - hub[8] * std::sin(th) + hub[9] * std::cos(th);
    const double expected = hub[5] * w3 + R1 * v1 + R2 * (v2 - kBeamGH.r_hub * w3);
    EXPECT_NEAR(power, expected, 1e-12 * (std::abs(expected) + 10)) << GetParam() << " trial " << trial;
  }
}

// The analytic Jacobians carry the hub's terms (its remainder's d/du, the loads' d/dtheta).
TEST_P(FieldHub, AnalyticJacobiansEqualCentralDifferences) {
  const Bound b(&set(), kBeamGH);
  ASSERT_NE(b.info, nullptr);
  expect_analytic_jacobians(b);
}

INSTANTIATE_TEST_SUITE_P(OnDemand, FieldHub,
                         ::testing::Values("consistent:2:3:TRaRnGH:hub", "nonlinear:2:3:TRaRnGH:hub"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find(':'));
                           return name + "_2x3_GH_hub";
                         });

// ---------------------------------------------------------------- the tip body (issue 27)

// A rigid body at s = L (docs/systems.md, "Tip body"): its centre 0.4 m beyond the end along the
// end section, so that the section's turning and stretching move it; with gravity and every load.
ParameterInputs with_tip(ParameterInputs in) {
  in.m_tip = 3.0;
  in.J_tip = 0.8;
  in.e_tip = 0.4;
  return in;
}
const ParameterInputs kBeamGT = with_tip(kBeamG), kBeamT = with_tip(kBeam);

class FieldTip : public FieldGravity {};

// The kernels equal GiNaC's evaluation of the derivation's densities and the tip's point terms
// (M, f, T, U + V), and the tip is there: v1's diagonal carries m_tip.
TEST_P(FieldTip, KernelsEqualGinacsEvaluation) {
  const Bound b(&set(), kBeamGT);
  ASSERT_NE(b.info, nullptr);
  std::mt19937 rng(41u);
  for (int trial = 0; trial < 2; ++trial) {
    const State s = random_state(b, rng, 3.0);
    const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0};
    ASSERT_EQ(b.loads(), 5);
    const Assembled a =
        ginac_assembly(fg::field_spec(flexkane::parse_model_entry(GetParam())), kBeamGT, s.q, s.u, loads);
    const auto o = b.outputs(s.q, s.u);
    EXPECT_LT((b.mass(s.q) - a.M).cwiseAbs().maxCoeff(), 1e-12 * a.M.cwiseAbs().maxCoeff()) << trial;
    EXPECT_LT((b.forcing(s.q, s.u, loads) - a.f).cwiseAbs().maxCoeff(), 1e-11 * a.f.cwiseAbs().maxCoeff())
        << trial;
    EXPECT_NEAR(o[FK_OUTPUT_KINETIC_ENERGY], a.kinetic, 1e-12 * a.kinetic) << trial;
    EXPECT_NEAR(o[FK_OUTPUT_STRAIN_ENERGY], a.strain, 1e-11 * std::abs(a.strain)) << trial;
    const Bound b0(&set(), kBeamG);
    EXPECT_NEAR(b.mass(s.q)(b.n - 3, b.n - 3) - b0.mass(s.q)(b.n - 3, b.n - 3), kBeamGT.m_tip, 1e-9);
  }
}

// M is the Hessian of T, the tip's 1/2 m_tip |v_C|^2 + 1/2 J_tip w_C^2 (from its velocity) included.
TEST_P(FieldTip, MassIsTheHessianOfTheKineticEnergy) {
  const Bound b(&set(), kBeamGT);
  ASSERT_NE(b.info, nullptr);
  expect_mass_is_the_hessian(b);
}

// Without loads E = T + U + V is constant at every state, the tip's energies included, and
// dP/dt = (m + m_tip) g; with g = 0 the momenta P and H (about O*) are constant too.
TEST_P(FieldTip, EnergyAndMomentaAreConservedAtEveryState) {
  for (const ParameterInputs& in : {kBeamGT, kBeamT}) {
    const Bound b(&set(), in);
    ASSERT_NE(b.info, nullptr);
    std::mt19937 rng(42u);
    const std::vector<double> none(std::max(1, b.loads()), 0.0);
    for (int trial = 0; trial < 4; ++trial) {
      const State s = random_state(b, rng, 3.0);
      const Eigen::VectorXd ud = b.mass(s.q).llt().solve(b.forcing(s.q, s.u, none));
      const std::vector<double> qd = b.qdot(s.q, s.u);
      auto at = [&](double e, int which) {
        std::vector<double> q = s.q, u = s.u;
        for (int i = 0; i < b.n; ++i) {
          q[i] += e * qd[i];
          u[i] += e * ud[i];
        }
        const auto o = b.outputs(q, u);
        return which < 0 ? o[FK_OUTPUT_KINETIC_ENERGY] + o[FK_OUTPUT_STRAIN_ENERGY] : o[which];
      };
      auto rate = [&](int which) {
        const double h = 1e-4;
        return (-at(2 * h, which) + 8 * at(h, which) - 8 * at(-h, which) + at(-2 * h, which)) / (12 * h);
      };
      const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), b.n);
      const double power = std::abs(u.dot(b.forcing(s.q, s.u, none))) + 1;
      EXPECT_LT(std::abs(rate(-1)) / power, 1e-8) << GetParam() << " g " << in.gy << " trial " << trial;
      const double weight = kBeam.rho * kBeam.L + in.m_tip;
      const double force_scale = weight * ud.cwiseAbs().maxCoeff() + 1;
      EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N1), weight * in.gx, 1e-8 * force_scale)
          << GetParam() << " " << trial;
      EXPECT_NEAR(rate(FK_OUTPUT_MOMENTUM_N2), weight * in.gy, 1e-8 * force_scale)
          << GetParam() << " " << trial;
      if (in.gy == 0) {
        EXPECT_LT(std::abs(rate(FK_OUTPUT_ANGULAR_MOMENTUM)) / (force_scale * kBeam.L * 3), 1e-8)
            << GetParam() << " dH/dt, trial " << trial;
      }
    }
  }
}

// The analytic Jacobians carry the tip's terms (d/dq through F, F_k, G and H at L, the end
// section's direction; d/du through its rates): against central differences.
TEST_P(FieldTip, AnalyticJacobiansEqualCentralDifferences) {
  const Bound b(&set(), kBeamGT);
  ASSERT_NE(b.info, nullptr);
  expect_analytic_jacobians(b);
}

// ---------------------------------------------------------------- distributed loads (issue 27)

// A load per unit length on [2, 7] m of the 10 m beam (docs/systems.md, "Distributed loads"), with
// gravity and every other load: Da1, Da2 along the root's a1, a2, Dn1, Dn2 fixed in N.
ParameterInputs with_span(ParameterInputs in) {
  in.dD0 = 2.0;
  in.dD1 = 7.0;
  return in;
}
const ParameterInputs kBeamGD = with_span(kBeamG);
const std::vector<double> kLoadsD = {7.0, 2.0, -3.0, 1.5, 4.0, 0.8, -1.2, 0.5, 1.1};  // T R R R R Da Da Dn Dn

class FieldDistributed : public FieldGravity {};

// The kernels equal GiNaC's evaluation of the derivation's densities by the same rules.
TEST_P(FieldDistributed, KernelsEqualGinacsEvaluation) {
  const Bound b(&set(), kBeamGD);
  ASSERT_NE(b.info, nullptr);
  ASSERT_EQ(b.loads(), 9);
  std::mt19937 rng(51u);
  const State s = random_state(b, rng, 3.0);
  const Assembled a =
      ginac_assembly(fg::field_spec(flexkane::parse_model_entry(GetParam())), kBeamGD, s.q, s.u, kLoadsD);
  EXPECT_LT((b.forcing(s.q, s.u, kLoadsD) - a.f).cwiseAbs().maxCoeff(), 1e-11 * a.f.cwiseAbs().maxCoeff());
  // mass_forcing's f (the SIMD lanes' loop, then the load's) equals forcing's.
  Eigen::MatrixXd Mf = Eigen::MatrixXd::Zero(b.n, b.n + 1);
  ASSERT_EQ(b.info->mass_forcing(0, s.q.data(), s.u.data(), kLoadsD.data(), b.c.data(), Mf.data()), FK_OK);
  EXPECT_LT((Mf.col(b.n) - b.forcing(s.q, s.u, kLoadsD)).cwiseAbs().maxCoeff(),
            1e-12 * a.f.cwiseAbs().maxCoeff());
}

// The load delivers its power: u . (f(D) - f(0)) = int_dD0^dD1 D . v_P dx, with v_P the velocity of
// the span's points in N from the field here (mode functions, F by a 2000-point midpoint rule,
// differentiated numerically along the motion; the span by a 40-point Gauss rule).
TEST_P(FieldDistributed, TheLoadDeliversItsPower) {
  const Bound b(&set(), kBeamGD);
  ASSERT_NE(b.info, nullptr);
  const bool exact = b.info->variant == std::string("nonlinear");
  const CantileverModes modes;
  const int n = b.n, m = b.info->n_stretch, nb = b.info->n_bending;
  const double L = kBeam.L;
  auto field = [&](const std::vector<double>& q, int fld, int der, double x) {
    double v = 0;
    const int first = fld == 1 ? 0 : m, count = fld == 1 ? m : nb;
    for (int i = 0; i < count; ++i) v += modes.value(fld, i + 1, der, x, L) * q[first + i];
    return v;
  };
  auto f_law = [&](double w) { return exact ? 1 - std::sqrt(1 - w * w) : w * w / 2; };
  auto point = [&](const std::vector<double>& q, double x) {
    double F = 0;
    const int N = 2000;
    for (int i = 0; i < N; ++i) F += f_law(field(q, 2, 1, (i + 0.5) * x / N)) * x / N;
    const double a1 = x + field(q, 1, 0, x) - F, a2 = field(q, 2, 0, x), th = q[n - 1];
    return std::pair{q[n - 3] + a1 * std::cos(th) - a2 * std::sin(th),
                     q[n - 2] + a1 * std::sin(th) + a2 * std::cos(th)};
  };
  std::mt19937 rng(52u);
  const fg::GaussRule& rule = fg::gauss_legendre(40);
  for (int trial = 0; trial < 2; ++trial) {
    const State s = random_state(b, rng, 2.0);
    std::vector<double> none = kLoadsD;
    for (int i = 5; i < 9; ++i) none[i] = 0;
    const Eigen::VectorXd df = b.forcing(s.q, s.u, kLoadsD) - b.forcing(s.q, s.u, none);
    const Eigen::Map<const Eigen::VectorXd> u(s.u.data(), n);
    const std::vector<double> qd = b.qdot(s.q, s.u);
    const double h = 1e-6, th = s.q[n - 1], c = std::cos(th), sn = std::sin(th);
    const double Dx = kLoadsD[5] * c - kLoadsD[6] * sn + kLoadsD[7],
                 Dy = kLoadsD[5] * sn + kLoadsD[6] * c + kLoadsD[8];
    auto along = [&](double e) {
      std::vector<double> q = s.q;
      for (int i = 0; i < n; ++i) q[i] += e * qd[i];
      return q;
    };
    const std::vector<double> qp = along(h), qm = along(-h);
    double expected = 0;
    const double a = kBeamGD.dD0, w = kBeamGD.dD1 - kBeamGD.dD0;
    for (std::size_t i = 0; i < rule.node.size(); ++i) {
      const double x = a + w * rule.node[i];
      const auto [xp, yp] = point(qp, x);
      const auto [xm, ym] = point(qm, x);
      expected += w * rule.weight[i] * (Dx * (xp - xm) + Dy * (yp - ym)) / (2 * h);
    }
    EXPECT_NEAR(u.dot(df), expected, 1e-6 * (std::abs(expected) + 1)) << GetParam() << " trial " << trial;
    EXPECT_GT(std::abs(expected), 1.0);
  }
}

// The analytic Jacobians carry the load's terms (d/dtheta of its n1, n2 parts, d/dq through
// F_k and H at the load rule's nodes): against central differences, every load acting.
TEST_P(FieldDistributed, AnalyticJacobiansEqualCentralDifferences) {
  const Bound b(&set(), kBeamGD);
  ASSERT_NE(b.info, nullptr);
  expect_analytic_jacobians(b);
}

INSTANTIATE_TEST_SUITE_P(OnDemand, FieldDistributed,
                         ::testing::Values("consistent:2:3:TRaRnGD", "nonlinear:2:3:TRaRnGD"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find(':'));
                           return name + "_2x3_GD";
                         });

INSTANTIATE_TEST_SUITE_P(OnDemand, FieldTip,
                         ::testing::Values("consistent:2:3:TRaRnG:tip", "nonlinear:2:3:TRaRnG:tip"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find(':'));
                           return name + "_2x3_G_tip";
                         });

INSTANTIATE_TEST_SUITE_P(OnDemand, FieldGravity,
                         ::testing::Values("consistent:2:3:TRaRnG", "nonlinear:2:3:TRaRnG"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find(':'));
                           return name + "_2x3_G";
                         });

}  // namespace

namespace {
// Measurement (issue 17, docs/field_models.md "Quadrature orders"): the relative change of the
// accelerations M^-1 f when the outer or the inner order is raised, at the QuadratureErrorIsBelowTheModelsError
// state. Run with --gtest_also_run_disabled_tests --gtest_filter='*QuadratureOrders*'.
TEST(FieldKernelsVsGinac, DISABLED_QuadratureOrders) {
  for (const std::string model : {"nonlinear_2x3", "nonlinear_3x5", "consistent_3x5"}) {
    const Bound b(model, kBeam);
    ASSERT_NE(b.info, nullptr);
    for (double slope : {0.5, 0.7, 0.9}) {
    std::mt19937 rng(17u);
    State s = random_state(b, rng, 3.5);
    if (b.info->variant == std::string("nonlinear")) {
      for (int k = 0; k < b.info->n_bending; ++k) s.q[b.info->n_stretch + k] *= slope / max_slope(b, s.q);
    } else if (slope != 0.9) {
      continue;
    }
    const std::vector<double> loads = {7.0, 2.0, -3.0, 1.5, 4.0};
    const fg::FieldSpec base = spec_of(*b.info);
    fg::FieldSpec ref = base;
    ref.outer_order = 3 * fg::outer_order(base);
    ref.inner_order = 16;
    ref.force_order = 3 * fg::force_order(base);
    const Assembled r = ginac_assembly(ref, kBeam, s.q, s.u, loads);
    const Eigen::VectorXd ur = r.M.llt().solve(r.f);
    for (int outer : {12, 16, 20, 24, 28, 32, 36, 40, 48})
      for (int inner : {3, 4, 6}) {
        fg::FieldSpec t = base;
        t.outer_order = outer;
        t.force_order = outer;
        t.inner_order = inner;
        const Assembled a = ginac_assembly(t, kBeam, s.q, s.u, loads);
        const Eigen::VectorXd ua = a.M.llt().solve(a.f);
        std::printf("%s slope %.1f outer %d inner %d: |du|/|u| = %.3g\n", model.c_str(), slope, outer, inner,
                    (ua - ur).norm() / ur.norm());
      }
    }
  }
}
}  // namespace
