// The cantilever mode family and modal integrals against docs/reference-values.md.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace {

using flexkane::CantileverModes;

// A one-off integral descriptor: int_0^L w(x) prod factors dx on a beam of length L.
fk_param_info integral(std::initializer_list<fk_spatial_factor> factors, std::initializer_list<fk_weight_term> w = {}) {
  fk_param_info p{};
  p.name = "test";
  p.kind = FK_PARAM_INTEGRAL;
  p.location = FK_LOCATION_L;
  for (const auto& f : factors) p.factors[p.n_factors++] = f;
  for (const auto& t : w) p.weight[p.n_weight_terms++] = t;
  return p;
}

// With L = 1 the x-derivatives are the xi-derivatives of docs/reference-values.md.
double value(const fk_param_info& p, int order = 0) {
  flexkane::ParameterInputs in{1, 1, 1, 1.0, 0, 0};
  return flexkane::parameter_value(p, CantileverModes(), in, order);
}

// docs/reference-values.md, "Cantilever bending modes": beta_i L, sigma_i.
TEST(CantileverModes, RootsAndSigmas) {
  const double beta[] = {1.875104069, 4.694091133, 7.854757438, 10.995540735, 14.137168391};
  const double sigma[] = {0.734095514, 1.018467319, 0.999224497, 1.000033553, 0.999998550};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(CantileverModes::bending_root(i + 1), beta[i], 1e-9);
    EXPECT_NEAR(CantileverModes::bending_sigma(i + 1), sigma[i], 1e-9);
  }
}

// int phi^2 = 1, phi(1) = +-2, int phi''^2 = b^4, int phi, int xi phi (table).
TEST(CantileverModes, BendingIntegralsMatchTheTable) {
  const double int_phi[] = {0.78299176, 0.43393590, 0.25442530, 0.18189802, 0.14147084};
  const double int_xphi[] = {0.56882574, 0.09076679, 0.03241637, 0.01654234, 0.01000703};
  CantileverModes m;
  for (int i = 1; i <= 5; ++i) {
    const double b = CantileverModes::bending_root(i);
    EXPECT_NEAR(value(integral({{2, i, 0}, {2, i, 0}})), 1.0, 1e-12) << i;
    EXPECT_NEAR(std::abs(m.value(2, i, 0, 1.0, 1.0)), 2.0, 1e-12) << i;
    EXPECT_NEAR(value(integral({{2, i, 2}, {2, i, 2}})) / std::pow(b, 4), 1.0, 1e-12) << i;
    EXPECT_NEAR(value(integral({{2, i, 0}})), int_phi[i - 1], 5e-9) << i;
    EXPECT_NEAR(value(integral({{2, i, 0}}, {{1.0, 0, 1}})), int_xphi[i - 1], 5e-9) << i;
    for (int j = 1; j < i; ++j) EXPECT_NEAR(value(integral({{2, i, 0}, {2, j, 0}})), 0.0, 1e-12) << i << j;
  }
  // The clamped end: phi(0) = phi'(0) = 0.
  for (int i = 1; i <= 5; ++i) {
    EXPECT_NEAR(m.value(2, i, 0, 0.0, 1.0), 0.0, 1e-13);
    EXPECT_NEAR(m.value(2, i, 1, 0.0, 1.0), 0.0, 1e-12);
  }
}

// Geometric-stiffness integrals (derivatives in xi), docs/reference-values.md.
TEST(CantileverModes, GeometricStiffnessIntegralsMatchTheTable) {
  auto kgB = [](int i, int j) { return value(integral({{2, i, 1}, {2, j, 1}}, {{0.5, 2, 0}, {-0.5, 0, 2}})); };
  auto kgA = [](int i, int j) { return value(integral({{2, i, 1}, {2, j, 1}}, {{1.0, 1, 0}, {-1.0, 0, 1}})); };
  auto kR = [](int i, int j) { return value(integral({{2, i, 1}, {2, j, 1}})); };
  EXPECT_NEAR(kgB(1, 1), 1.193336, 1e-6);  // Southwell's coefficient
  EXPECT_NEAR(kgB(1, 2), -0.685855, 1e-6);
  EXPECT_NEAR(kgB(1, 3), -0.792379, 1e-6);
  EXPECT_NEAR(kgB(2, 2), 6.478225, 1e-6);
  EXPECT_NEAR(kgB(2, 3), 0.169408, 1e-6);
  EXPECT_NEAR(kgB(3, 3), 17.859520, 1e-6);
  EXPECT_NEAR(kgB(4, 4), 36.055388, 1e-6);
  EXPECT_NEAR(kgA(1, 1), 1.570878, 1e-6);
  EXPECT_NEAR(kgA(2, 2), 8.647143, 1e-6);
  EXPECT_NEAR(kgA(3, 3), 24.952113, 1e-6);
  EXPECT_NEAR(kR(1, 1), 4.647778, 1e-6);
  EXPECT_NEAR(kR(2, 2), 32.417399, 1e-6);
  EXPECT_NEAR(kR(3, 3), 77.298891, 1e-6);
  EXPECT_NEAR(kR(1, 2), -7.379875, 1e-6);
}

// Cantilever axial modes, sqrt(2) normalisation (docs/reference-values.md).
TEST(CantileverModes, AxialIntegralsMatchTheTable) {
  const double int_psi[] = {0.90031632, 0.30010544, 0.18006326};
  const double int_xpsi[] = {0.57315917, -0.06368435, 0.02292637};
  EXPECT_NEAR(value(integral({{1, 1, 1}, {1, 1, 1}})), 2.467401, 1e-6);
  EXPECT_NEAR(value(integral({{1, 2, 1}, {1, 2, 1}})), 22.206610, 1e-6);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(value(integral({{1, k, 0}, {1, k, 0}})), 1.0, 1e-12);
    EXPECT_NEAR(value(integral({{1, k, 0}})), int_psi[k - 1], 5e-9);
    EXPECT_NEAR(value(integral({{1, k, 0}}, {{1.0, 0, 1}})), int_xpsi[k - 1], 5e-9);
  }
}

// High modes stay accurate (no cosh - sinh cancellation) and the default quadrature order
// is converged: doubling it changes nothing that matters.
TEST(CantileverModes, HighModesAndQuadratureConvergence) {
  for (int i : {10, 15, 20}) {
    EXPECT_NEAR(value(integral({{2, i, 0}, {2, i, 0}})), 1.0, 1e-10) << i;
    EXPECT_NEAR(value(integral({{2, i, 0}, {2, i - 1, 0}})), 0.0, 1e-10) << i;
    const double b = CantileverModes::bending_root(i);
    EXPECT_NEAR(value(integral({{2, i, 2}, {2, i, 2}})) / std::pow(b, 4), 1.0, 1e-10) << i;
    const auto p = integral({{2, i, 1}, {2, i - 2, 1}}, {{0.5, 2, 0}, {-0.5, 0, 2}});
    const int n = flexkane::default_order(p);
    EXPECT_NEAR(value(p, n), value(p, 2 * n), 1e-10 * (1 + std::abs(value(p, 2 * n)))) << i;
  }
}

// A tail weight, w(x) = int_x^L g: checked against the same double integral in the other
// order, int_0^L g(x) int_0^x f(xi) dxi dx, done by brute force.
TEST(ModalIntegrals, TailWeightEqualsTheDoubleIntegral) {
  fk_param_info p = integral({{2, 1, 1}, {2, 2, 1}});
  p.n_tail_factors = 1;
  p.tail_factors[0] = {1, 1, 0};
  p.tail_power_of_x = 1;
  const double swapped = value(p);
  CantileverModes m;
  const int N = 4000;  // midpoint rule on the triangle
  double brute = 0, inner = 0;
  for (int i = 0; i < N; ++i) {
    const double x = (i + 0.5) / N;
    brute += x * m.value(1, 1, 0, x, 1) * (inner + 0.5 / N * m.value(2, 1, 1, x, 1) * m.value(2, 2, 1, x, 1)) / N;
    inner += m.value(2, 1, 1, x, 1) * m.value(2, 2, 1, x, 1) / N;
  }
  EXPECT_NEAR(swapped, brute, 1e-5 * (1 + std::abs(brute)));
}

// A node value (the quadrature kernels of the consistent and nonlinear models) is its factor at
// a fraction of the location's x: here of dR = 6 m on a 10 m beam, and of L.
TEST(ModalIntegrals, NodeValueIsTheFactorAtAFractionOfItsLocation) {
  fk_param_info p{};
  p.name = "test";
  p.kind = FK_PARAM_NODE_VALUE;
  p.location = FK_LOCATION_FORCE;
  p.n_factors = 1;
  p.factors[0] = {2, 3, 1};
  p.node = 0.25;
  const flexkane::ParameterInputs in{1, 1, 1, 10.0, 0, 6.0};
  CantileverModes m;
  EXPECT_DOUBLE_EQ(flexkane::parameter_value(p, m, in), m.value(2, 3, 1, 1.5, 10.0));
  p.location = FK_LOCATION_L;
  EXPECT_DOUBLE_EQ(flexkane::parameter_value(p, m, in), m.value(2, 3, 1, 2.5, 10.0));
  p.node = 1.5;  // outside the location's span
  EXPECT_THROW(flexkane::parameter_value(p, m, in), flexkane::KernelError);
}

// The modal integrals evaluate a factor at all of a rule's nodes at once (ModeFamily::values,
// docs/kernel_bench.md "Whole-run overhead"): the same numbers as value at each point, to the bit,
// for both fields, every derivative the kernels read, low and high modes (tabulated constants and
// beyond), points across the span.
TEST(CantileverModes, ValuesAtManyPointsAreValueAtEach) {
  const CantileverModes m;
  const double L = 10;
  std::vector<double> x;
  for (int i = 0; i <= 40; ++i) x.push_back(L * (0.5 - 0.5 * std::cos(i * 3.14159 / 40)));
  std::vector<double> out(x.size());
  for (int field : {1, 2})
    for (int mode : {1, 2, 3, 7, 20, 64, 65, 80})
      for (int d = 0; d <= 4; ++d) {
        m.values(field, mode, d, x.data(), static_cast<int>(x.size()), L, out.data());
        for (std::size_t i = 0; i < x.size(); ++i)
          ASSERT_EQ(out[i], m.value(field, mode, d, x[i], L))
              << field << " " << mode << " " << d << " x " << x[i];
      }
}

}  // namespace
