// Limits with known answers, from the generated kernels: linear frequencies of the free
// beam and of the rotating cantilever (geometric stiffening), docs/reference-values.md.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"

namespace {

struct Linearized {
  Eigen::MatrixXd M, K;  // at rest, in the generalized speeds' order
};

// M0 and K = -df/dq at q = 0, u = (0, ..., 0, v1, v2, w3): the kernels' own linearization.
Linearized linearize(const fk_model_info& info, const flexkane::ParameterInputs& in, double w3) {
  const int n = info.n;
  const auto p = flexkane::parameter_values(info, flexkane::CantileverModes(), in);
  std::vector<double> c(static_cast<std::size_t>(std::max(1, info.n_constants)));
  EXPECT_EQ(info.constants(p.data(), c.data()), FK_OK);
  std::vector<double> q(n, 0.0), u(n, 0.0), loads(5, 0.0);
  u[n - 1] = w3;
  Linearized L;
  L.M = Eigen::MatrixXd::Zero(n, n);
  EXPECT_EQ(info.mass(q.data(), c.data(), L.M.data()), FK_OK);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, 2 * n);
  EXPECT_EQ(info.forcing_jacobian(0, q.data(), u.data(), loads.data(), c.data(), J.data()), FK_OK);
  L.K = -J.leftCols(n);
  return L;
}

// Generalized eigenvalues K x = w^2 M x, ascending.
Eigen::VectorXd squared_frequencies(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (K + K.transpose()),
                                                               0.5 * (M + M.transpose()));
  return es.eigenvalues();
}

// A free-free beam: the modal model (cantilever modes in the left-end frame plus the three
// rigid speeds) is a Rayleigh-Ritz model of it, so its frequencies approach the free-free
// ones from above: bending beta L = 4.730041, 7.853205 (docs/reference-values.md), axial
// w = k pi / L sqrt(EA / rho).
TEST(LinearLimits, FreeFreeFrequencies) {
  const fk_model_info* info = flexkane::find_shipped_kernel("present_3x5");
  ASSERT_NE(info, nullptr);
  const double rho = 1.0, EI = 500.0, EA = 1e4, L = 10.0;  // Problem 2's beam
  const Linearized lin = linearize(*info, {rho, EA, EI, L, 0, 0}, 0.0);
  const int n = info->n;
  // Rigid coordinates x*, y*, theta do not enter f; the rigid block of K is zero.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  K.topLeftCorner(n - 3, n - 3) = lin.K.topLeftCorner(n - 3, n - 3);
  const Eigen::VectorXd w2 = squared_frequencies(K, lin.M);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w2[i], 0.0, 1e-8) << "rigid mode " << i;
  std::vector<double> w;
  for (int i = 3; i < n; ++i) w.push_back(std::sqrt(w2[i]));
  const double unit = std::sqrt(EI / (rho * L * L * L * L));
  const double bending1 = 4.730041 * 4.730041 * unit, bending2 = 7.853205 * 7.853205 * unit;
  const double axial1 = std::numbers::pi / L * std::sqrt(EA / rho);
  // Bending and axial motions decouple at rest; find the nearest computed frequency.
  auto nearest = [&](double target) {
    double best = w[0];
    for (double x : w)
      if (std::abs(x - target) < std::abs(best - target)) best = x;
    return best;
  };
  EXPECT_GE(nearest(bending1), bending1 * (1 - 1e-7));
  EXPECT_NEAR(nearest(bending1) / bending1, 1.0, 2e-3);
  EXPECT_GE(nearest(bending2), bending2 * (1 - 1e-7));
  EXPECT_NEAR(nearest(bending2) / bending2, 1.0, 2e-2);
  EXPECT_GE(nearest(axial1), axial1 * (1 - 1e-7));
  EXPECT_NEAR(nearest(axial1) / axial1, 1.0, 2e-2);
}

// A cantilever spun about its root at Omega (hub radius 0): the in-plane bending equations
// of the present method at w3 = Omega, v = 0 carry Omega^2 (kgB - m22), so the first in-plane
// frequency is sqrt(flap^2 - gamma^2): 3.5432 (gamma 1), 4.0740 (5), 5.0519 (10). The
// classical method keeps only -Omega^2 m22: sqrt((beta_1 L)^4 - gamma^2), imaginary past 3.516.
// The bending block alone (no stretch rows) is the inextensible beam without Coriolis
// coupling that the reference values assume.
TEST(LinearLimits, RotatingCantileverInPlaneFrequencies) {
  const double gammas[] = {1, 5, 10};
  const double present_ref[] = {3.5432, 4.0740, 5.0519};
  for (const char* model : {"present_2x5", "classical_3x5"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr) << model;
    const int ns = info->n_stretch, nb = info->n_bending;
    for (int g = 0; g < 3; ++g) {
      // rho = L = EI = 1: gamma = Omega sqrt(rho L^4 / EI) = Omega.
      const Linearized lin = linearize(*info, {1.0, 1e6, 1.0, 1.0, 0, 0}, gammas[g]);
      const Eigen::MatrixXd M = lin.M.block(ns, ns, nb, nb), K = lin.K.block(ns, ns, nb, nb);
      const Eigen::VectorXd w2 = squared_frequencies(K, M);
      if (std::string(model) == "present_2x5") {
        EXPECT_NEAR(std::sqrt(w2[0]), present_ref[g], 2e-3 * present_ref[g]) << "gamma " << gammas[g];
      } else {
        // Classical: k2 and m22 are diagonal (orthogonal cantilever modes) and nothing couples
        // them, so w^2 = (beta_1 L)^4 - gamma^2 exactly, beta_1 L the first root of
        // cos b cosh b = -1 (docs/reference-values.md: 1.875104069); the tolerance is the
        // quadrature's and the eigensolver's rounding.
        double b1 = 1.875;
        for (int it = 0; it < 6; ++it)
          b1 -= (std::cos(b1) * std::cosh(b1) + 1) /
                (std::cos(b1) * std::sinh(b1) - std::sin(b1) * std::cosh(b1));
        const double b4 = std::pow(b1, 4);
        const double expect = b4 - gammas[g] * gammas[g];
        EXPECT_NEAR(w2[0], expect, 1e-9 * b4) << "gamma " << gammas[g];
        if (gammas[g] > 3.516) {
          EXPECT_LT(w2[0], 0.0) << "classical must lose stiffness past gamma 3.516";
        }
      }
    }
  }
}

}  // namespace
