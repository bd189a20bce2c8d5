// Damping in the field models (issue 27, docs/damping.md "The field models"): Kelvin-Voigt in the
// models' own strain measures and the modal dashpots, on sets made on demand
// (consistent and nonlinear, every load term). Against an independent side:
// - the dissipation function D = 1/2 eta int (EA epsdot^2 + EI kappadot^2) dx + 1/2 sum c2_k q2dot_k^2
//   formed here from the mode functions, eps = |r'| - 1 and kappa = (r' x r'') / |r'|^2 of the
//   field r' = (1 + s' - f(u2'), u2'), their rates by central differences in time, summed over the
//   kernel's nodes: the kernels' damping forces (damped forcing minus the same set's
//   with eta = c2 = 0) are -dD/du (central differences in u) and deliver -2D, exactly for
//   nonlinear (the quadrature's error only); consistent's D is the degree-4 expansion, so there
//   they differ at degree 5 and beyond: the difference falls like the amplitude cubed;
// - the damping forces are linear and symmetric in u (D a quadratic form of the speeds), zero
//   on the rigid rows and for rigid motion;
// - the analytic Jacobians (df/dq, df/du, jacobians) against central differences, with the damping
//   terms a large part of df/du;
// - along a free motion (RK4 on the kernels), E(0) - E(t) = int 2D dt.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/model_id.hpp"
#include "flexkane/modes.hpp"

namespace fg = flexkane::gen;
using flexkane::CantileverModes;
using flexkane::ParameterInputs;

namespace {

ParameterInputs beam(double eta, std::vector<double> c2) {
  ParameterInputs in{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};  // Problem 2's beam, torque at 3 m, force at 6 m
  in.eta_KV = eta;
  in.c2 = std::move(c2);
  return in;
}
const ParameterInputs kDamped = beam(0.05, {3.0, 2.0, 1.0});
const ParameterInputs kBare = beam(0.0, {});

struct Bound {
  const fk_model_info* info;
  std::vector<double> c;
  int n, m, nb;
  Bound(const fk_model_info& set, const ParameterInputs& in)
      : info(&set), n(set.n), m(set.n_stretch), nb(set.n_bending) {
    const auto p = flexkane::parameter_values(set, CantileverModes(), in);
    c.assign(static_cast<std::size_t>(std::max(1, set.n_constants)), 0.0);
    EXPECT_EQ(set.constants(p.data(), c.data()), FK_OK);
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
  double energy(const std::vector<double>& q, const std::vector<double>& u) const {
    std::vector<double> o(FK_N_OUTPUTS, 0.0);
    EXPECT_EQ(info->outputs(q.data(), u.data(), c.data(), o.data()), FK_OK);
    return o[FK_OUTPUT_KINETIC_ENERGY] + o[FK_OUTPUT_STRAIN_ENERGY];
  }
};

// The field's strains at x (exact measures of r' = (1 + s' - f(u2'), u2'), the model's law f).
struct Strains {
  double eps, kappa;
};
Strains strains(bool exact_law, const Bound& b, const std::vector<double>& q, double x, double L) {
  const CantileverModes modes;
  double s1 = 0, s2 = 0, w = 0, w2 = 0;
  for (int i = 0; i < b.m; ++i) {
    s1 += modes.value(1, i + 1, 1, x, L) * q[i];
    s2 += modes.value(1, i + 1, 2, x, L) * q[i];
  }
  for (int k = 0; k < b.nb; ++k) {
    w += modes.value(2, k + 1, 1, x, L) * q[b.m + k];
    w2 += modes.value(2, k + 1, 2, x, L) * q[b.m + k];
  }
  const double f = exact_law ? 1 - std::sqrt(1 - w * w) : w * w / 2;
  const double fs = exact_law ? w / std::sqrt(1 - w * w) : w;
  const double r1 = 1 + s1 - f, r1p = s2 - fs * w2;  // r' = (r1, w), r'' = (r1p, w2)
  const double rr = r1 * r1 + w * w;
  return {std::sqrt(rr) - 1, (r1 * w2 - w * r1p) / rr};
}

// D(q, u) formed here, by the kernel's own outer rule (the generator's Gauss-Legendre nodes, so that
// what is compared is the densities, not two quadratures), rates by central differences along u.
double dissipation(bool exact_law, const Bound& b, const ParameterInputs& in, const std::vector<double>& q,
                   const std::vector<double>& u) {
  const fg::GaussRule& rule = fg::gauss_legendre(fg::outer_order(fg::field_spec(flexkane::parse_model_entry(
      std::string(b.info->variant) + ":" + std::to_string(b.m) + ":" + std::to_string(b.nb)))));
  const double L = in.L, h = 1e-6;
  std::vector<double> qp = q, qm = q;
  for (int i = 0; i < b.m + b.nb; ++i) qp[i] += h * u[i], qm[i] -= h * u[i];
  auto density = [&](double x) {
    const Strains a = strains(exact_law, b, qp, x, L), c = strains(exact_law, b, qm, x, L);
    const double ed = (a.eps - c.eps) / (2 * h), kd = (a.kappa - c.kappa) / (2 * h);
    return 0.5 * in.eta_KV * (in.EA * ed * ed + in.EI * kd * kd);
  };
  double D = 0;
  for (std::size_t i = 0; i < rule.node.size(); ++i) D += L * rule.weight[i] * density(L * rule.node[i]);
  for (std::size_t k = 0; k < in.c2.size() && static_cast<int>(k) < b.nb; ++k)
    D += 0.5 * in.c2[k] * u[b.m + k] * u[b.m + k];
  return D;
}

// A state of large deflection (tip about `tip` m), elastic and rigid rates; seeded.
void random_state(const Bound& b, std::mt19937& rng, double tip, std::vector<double>& q,
                  std::vector<double>& u) {
  std::uniform_real_distribution<double> U(-1, 1);
  q.assign(b.n, 0.0);
  u.assign(b.n, 0.0);
  for (int i = 0; i < b.m; ++i) q[i] = 1e-3 * U(rng) / (i + 1);
  for (int k = 0; k < b.nb; ++k) q[b.m + k] = tip / 2 * U(rng) / std::pow(k + 1, 2);
  q[b.n - 3] = 5 * U(rng);
  q[b.n - 2] = 5 * U(rng);
  q[b.n - 1] = 3 * U(rng);
  for (int i = 0; i < b.n; ++i) u[i] = U(rng) * (i < b.m ? 0.01 : 1.0);
}

class FieldDamping : public ::testing::TestWithParam<std::string> {
 protected:
  const fk_model_info& set() const { return flexkane::find_kernel(flexkane::parse_model_entry(GetParam())); }
  bool exact() const { return GetParam().rfind("nonlinear", 0) == 0; }
};

Eigen::VectorXd damping_force(const Bound& d, const Bound& b, const std::vector<double>& q,
                              const std::vector<double>& u) {
  const std::vector<double> none(std::max(1, d.info->n_loads), 0.0);
  return d.forcing(q, u, none) - b.forcing(q, u, none);
}

// -dD/du, zero on the rigid rows, power -2D; for nonlinear to the quadrature's error.
TEST_P(FieldDamping, ForcesAreMinusTheSpeedGradientOfTheDissipationFunction) {
  const Bound d(set(), kDamped), b(set(), kBare);
  std::mt19937 rng(41u);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> q, u;
    random_state(d, rng, exact() ? 1.5 : 0.2, q, u);
    const Eigen::VectorXd fd = damping_force(d, b, q, u);
    const double D = dissipation(exact(), d, kDamped, q, u), scale = fd.cwiseAbs().maxCoeff();
    ASSERT_GT(D, 0);
    const double tol = exact() ? 1e-8 : 2e-3;
    for (int r = 0; r < d.n; ++r) {
      std::vector<double> up = u, um = u;
      const double h = 0.1 * (r < d.m ? 0.01 : 1.0);  // D is quadratic in u: a large step is exact
      up[r] += h;
      um[r] -= h;
      const double dD =
          (dissipation(exact(), d, kDamped, q, up) - dissipation(exact(), d, kDamped, q, um)) / (2 * h);
      EXPECT_LT(std::abs(fd[r] + dD), tol * scale) << GetParam() << " speed " << r << " trial " << trial;
      if (r >= d.n - 3) {
        EXPECT_EQ(fd[r], 0.0) << "rigid speed " << r;
      }
    }
    const double power = Eigen::Map<const Eigen::VectorXd>(u.data(), d.n).dot(fd);
    EXPECT_NEAR(power / (-2 * D), 1.0, tol) << GetParam() << " trial " << trial;
  }
}

// consistent: the kernel's D (its degree-4 expansion) against the exact measures' D, at a state
// and at half its amplitude: the relative difference falls at least 6-fold (degree 5 and beyond).
TEST_P(FieldDamping, ConsistentsExpansionDiffersFromTheExactMeasuresAtDegreeFive) {
  if (exact()) GTEST_SKIP() << "the nonlinear model's measures are exact: the test above";
  const Bound d(set(), kDamped), b(set(), kBare);
  std::mt19937 rng(42u);
  std::vector<double> q, u;
  random_state(d, rng, 1.0, q, u);
  double previous = 0;
  for (double a : {1.0, 0.5, 0.25}) {
    std::vector<double> qa = q, ua = u;
    for (int i = 0; i < d.m + d.nb; ++i) qa[i] *= a, ua[i] *= a;
    const double Dk =
        -0.5 * Eigen::Map<const Eigen::VectorXd>(ua.data(), d.n).dot(damping_force(d, b, qa, ua));
    const double De = dissipation(false, d, kDamped, qa, ua), diff = std::abs(Dk - De) / De;
    std::printf("amplitude %.2f: relative difference %.3g\n", a, diff);
    if (previous > 0) {
      EXPECT_LT(diff, previous / 6);
    }
    previous = diff;
  }
}

// A quadratic form of the speeds: linear, symmetric; and no force for a rigid motion.
TEST_P(FieldDamping, ForcesAreLinearSymmetricInTheSpeedsAndZeroForRigidMotion) {
  const Bound d(set(), kDamped), b(set(), kBare);
  std::mt19937 rng(43u);
  std::vector<double> q, u, v;
  random_state(d, rng, exact() ? 1.5 : 1.0, q, u);
  random_state(d, rng, exact() ? 1.5 : 1.0, v, v);
  std::vector<double> w(d.n);
  for (int i = 0; i < d.n; ++i) w[i] = 2 * u[i] - 3 * v[i];
  const Eigen::VectorXd fu = damping_force(d, b, q, u), fv = damping_force(d, b, q, v),
                        fw = damping_force(d, b, q, w);
  const double scale = fu.cwiseAbs().maxCoeff() + fv.cwiseAbs().maxCoeff();
  EXPECT_LT((fw - 2 * fu + 3 * fv).cwiseAbs().maxCoeff(), 1e-9 * scale);
  const Eigen::Map<const Eigen::VectorXd> U(u.data(), d.n), V(v.data(), d.n);
  EXPECT_NEAR(U.dot(fv), V.dot(fu), 1e-9 * scale * (U.norm() + V.norm()));
  std::vector<double> rigid(d.n, 0.0);
  rigid[d.n - 3] = 0.7, rigid[d.n - 2] = -0.4, rigid[d.n - 1] = 1.3;
  EXPECT_LT(damping_force(d, b, q, rigid).cwiseAbs().maxCoeff(), 1e-12 * scale);
}

// The analytic Jacobians against central differences (as FieldKernels' test, every load acting).
TEST_P(FieldDamping, AnalyticJacobiansEqualCentralDifferences) {
  const Bound d(set(), kDamped), b(set(), kBare);
  const int n = d.n;
  std::mt19937 rng(44u);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> q, u;
    random_state(d, rng, exact() ? 2.0 : 1.0, q, u);
    std::vector<double> loads(std::max(1, d.info->n_loads)), a(n);
    for (double& l : loads) l = 20 * U(rng);
    for (double& x : a) x = U(rng);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, 2 * n), Jb = J;
    ASSERT_EQ(d.info->forcing_jacobian(0, q.data(), u.data(), loads.data(), d.c.data(), J.data()), FK_OK);
    ASSERT_EQ(b.info->forcing_jacobian(0, q.data(), u.data(), loads.data(), b.c.data(), Jb.data()), FK_OK);
    // The damping is a large part of df/du.
    EXPECT_GT((J - Jb).rightCols(n).cwiseAbs().maxCoeff(), 0.1 * J.rightCols(n).cwiseAbs().maxCoeff());
    Eigen::MatrixXd Jn(n, 2 * n);
    for (int k = 0; k < 2 * n; ++k) {
      std::vector<double> qq = q, uu = u;
      double& x = k < n ? qq[k] : uu[k - n];
      const double x0 = x, h = 1e-6 * (1 + std::abs(x0));
      x = x0 + h;
      const Eigen::VectorXd fp = d.forcing(qq, uu, loads);
      x = x0 - h;
      Jn.col(k) = (fp - d.forcing(qq, uu, loads)) / (2 * h);
    }
    const double js = J.cwiseAbs().maxCoeff();
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-7 * js) << GetParam() << " trial " << trial << " seed 44";
    for (int k = 0; k < 2 * n; ++k)
      EXPECT_LT((J.col(k) - Jn.col(k)).cwiseAbs().maxCoeff(),
                1e-6 * J.col(k).cwiseAbs().maxCoeff() + 1e-9 * js)
          << GetParam() << " column " << k << " trial " << trial;
    Eigen::MatrixXd JDM = Eigen::MatrixXd::Zero(n, 4 * n);
    ASSERT_EQ(d.info->jacobians(0, q.data(), u.data(), loads.data(), d.c.data(), a.data(), JDM.data()),
              FK_OK);
    EXPECT_LT((JDM.leftCols(2 * n) - J).cwiseAbs().maxCoeff(), 1e-12 * js);
  }
}

// Free motion from a bent, moving state (no loads; RK4 at a fixed step on M udot = f, qdot =
// kinematics, with int 2D dt alongside, D formed here): the energy lost is the dissipated energy.
TEST_P(FieldDamping, EnergyLostAlongAFreeMotionIsTheIntegralOfTwiceTheDissipationFunction) {
  const Bound d(set(), kDamped);
  const int n = d.n;
  std::mt19937 rng(45u);
  std::vector<double> q, u;
  random_state(d, rng, exact() ? 1.5 : 0.8, q, u);
  const std::vector<double> none(std::max(1, d.info->n_loads), 0.0);
  // z = [q, u, int 2D dt]
  auto deriv = [&](const std::vector<double>& z, std::vector<double>& dz) {
    const std::vector<double> zq(z.begin(), z.begin() + n), zu(z.begin() + n, z.begin() + 2 * n);
    dz.assign(2 * n + 1, 0.0);
    ASSERT_EQ(d.info->kinematics(zq.data(), zu.data(), dz.data()), FK_OK);
    const Eigen::VectorXd ud = d.mass(zq).llt().solve(d.forcing(zq, zu, none));
    for (int i = 0; i < n; ++i) dz[n + i] = ud[i];
    dz[2 * n] = 2 * dissipation(exact(), d, kDamped, zq, zu);
  };
  std::vector<double> z(2 * n + 1, 0.0), k1, k2, k3, k4, tmp(2 * n + 1);
  for (int i = 0; i < n; ++i) z[i] = q[i], z[n + i] = u[i];
  auto energy = [&](const std::vector<double>& s) {
    return d.energy(std::vector<double>(s.begin(), s.begin() + n),
                    std::vector<double>(s.begin() + n, s.begin() + 2 * n));
  };
  const double E0 = energy(z), h = 2e-4;
  for (int step = 0; step < 2000; ++step) {
    auto at = [&](const std::vector<double>& k, double c) {
      for (int j = 0; j <= 2 * n; ++j) tmp[j] = z[j] + c * h * k[j];
      return tmp;
    };
    deriv(z, k1);
    deriv(at(k1, 0.5), k2);
    deriv(at(k2, 0.5), k3);
    deriv(at(k3, 1.0), k4);
    for (int j = 0; j <= 2 * n; ++j) z[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  const double lost = E0 - energy(z), dissipated = z[2 * n];
  std::printf("%s: energy %.6g J, lost %.6g J, int 2D dt %.6g J\n", GetParam().c_str(), E0, lost, dissipated);
  EXPECT_GT(dissipated, 0.03 * E0);
  EXPECT_NEAR(lost / dissipated, 1.0, exact() ? 1e-8 : 1e-4);
}

INSTANTIATE_TEST_SUITE_P(OnDemand, FieldDamping,
                         ::testing::Values("nonlinear:1:3:all:damp", "consistent:1:3:all:damp"),
                         [](const auto& info) { return info.param.substr(0, info.param.find(':')); });

}  // namespace
