// Validation of the FE model against published and closed-form values (docs/reference-values.md):
// Mattiasson's large-deflection cantilever, cantilever and free-free linear frequencies, and the
// observed convergence order in the element count.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "flexkane/fe.hpp"

namespace {

using flexkane::Beam;
using namespace flexkane::fe;

// EI = 1, L = 1, rho = 1; EA from the slenderness alpha = sqrt(EA L^2 / EI).
Beam unit_beam(double alpha) {
  Beam b;
  b.rho = 1;
  b.L = 1;
  b.EI = 1;
  b.EA = alpha * alpha;
  return b;
}

// docs/reference-values.md, "Large static deflection of a cantilever with a vertical tip load"
// (Mattiasson 1981, rechecked by shooting): k = P L^2 / EI, u/L, w/L, phi.
struct Elastica {
  double k, u, w, phi;
};
constexpr Elastica kMattiasson[] = {{1, 0.05643, 0.30172, 0.46135},
                                    {2, 0.16064, 0.49346, 0.78175},
                                    {5, 0.38763, 0.71379, 1.21537},
                                    {10, 0.55500, 0.81061, 1.43029}};

TEST(FeValidation, MattiassonCantileverTipWithinHalfAPercent) {
  // The elastica is inextensible; alpha = 1000 makes the extension's effect on the tip ~k / alpha^2
  // = 1e-5, far below the 0.5 % asked. 16 elements (measured error <= 0.03 %, docs/fe.md).
  const Beam b = unit_beam(1000);
  for (const Elastica& r : kMattiasson) {
    const StaticSolution s = cantilever_tip_force(b, 16, r.k);
    ASSERT_TRUE(s.ok) << s.reason;
    EXPECT_NEAR(s.u, r.u, 0.005 * r.u) << "k = " << r.k;
    EXPECT_NEAR(s.w, r.w, 0.005 * r.w) << "k = " << r.k;
    EXPECT_NEAR(s.phi, r.phi, 0.005 * r.phi) << "k = " << r.k;
    std::printf("k = %4.1f: u/L %.5f (%.5f)  w/L %.5f (%.5f)  phi %.5f (%.5f)\n", r.k, s.u, r.u, s.w, r.w,
                s.phi, r.phi);
  }
}

TEST(FeValidation, StaticConvergenceOrderInElementsIsAtLeastFour) {
  // Cubic Hermite elements interpolate r with an O(h^4) error, so the tip converges at least at
  // order 4 (nodal values of Hermite elements superconverge, so more is allowed). Measured at a
  // moderate slenderness (alpha = 100) where membrane locking is not pre-asymptotic at these
  // meshes; against a fine mesh (128 elements, error below 1e-9 of the differences used).
  const Beam b = unit_beam(100);
  for (double k : {2.0, 10.0}) {
    const StaticSolution ref = cantilever_tip_force(b, 128, k);
    ASSERT_TRUE(ref.ok);
    double previous = 0;
    for (int n : {8, 16, 32}) {
      const StaticSolution s = cantilever_tip_force(b, n, k);
      ASSERT_TRUE(s.ok);
      const double err = std::hypot(s.u - ref.u, s.w - ref.w);
      if (previous > 0) {
        const double order = std::log2(previous / err);
        std::printf("k = %g, %d elements: error %.3e, order %.2f\n", k, n, err, order);
        EXPECT_GE(order, 3.8) << "k = " << k << ", " << n << " elements";
      }
      previous = err;
    }
  }
}

// Cantilever bending: omega_i = (beta_i L)^2 sqrt(EI / (rho L^4)) (docs/reference-values.md).
constexpr double kCantileverBetaL[] = {1.875104069, 4.694091133, 7.854757438};
// Free-free bending: beta L = 4.730041, 7.853205, 10.995608 (docs/reference-values.md).
constexpr double kFreeFreeBetaL[] = {4.730041, 7.853205, 10.995608};

TEST(FeValidation, CantileverFrequencies) {
  Beam b;  // Problem 1's beam: rho 1.2, EA 2.8e7, EI 1.4e4, L 10.
  b.rho = 1.2;
  b.EA = 70e9 * 4e-4;
  b.EI = 70e9 * 2e-7;
  b.L = 10;
  const LinearFrequencies f = linear_frequencies(b, 16, Support::cantilever);
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  for (int i = 0; i < 3; ++i) {
    const double exact = kCantileverBetaL[i] * kCantileverBetaL[i] * w0;
    // Rayleigh-Ritz: the consistent-mass FE frequencies bound the exact ones from above.
    EXPECT_GE(f.bending[i], exact * (1 - 1e-9)) << "mode " << i + 1;
    EXPECT_NEAR(f.bending[i], exact, 1e-4 * exact) << "mode " << i + 1;
  }
  // Axial: omega_k = (2k - 1) pi / (2L) sqrt(EA / rho); about 760 rad/s for k = 1.
  for (int k = 1; k <= 2; ++k) {
    const double exact = (2 * k - 1) * std::numbers::pi / (2 * b.L) * std::sqrt(b.EA / b.rho);
    EXPECT_NEAR(f.axial[k - 1], exact, 1e-6 * exact) << "axial mode " << k;
  }
}

TEST(FeValidation, FreeFreeFrequencies) {
  Beam b;  // Problem 2's beam: rho 1, EA 1e4, EI 500, L 10.
  b.rho = 1;
  b.EA = 1e4;
  b.EI = 500;
  b.L = 10;
  const LinearFrequencies f = linear_frequencies(b, 32, Support::free_free);
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  // The reference beta L are given to 7 digits: omega known to ~3e-7.
  for (int i = 0; i < 3; ++i) {
    const double exact = kFreeFreeBetaL[i] * kFreeFreeBetaL[i] * w0;
    EXPECT_NEAR(f.bending[i], exact, 2e-5 * exact) << "mode " << i + 1;
  }
  // Free-free axial: omega_k = k pi / L sqrt(EA / rho).
  for (int k = 1; k <= 2; ++k) {
    const double exact = k * std::numbers::pi / b.L * std::sqrt(b.EA / b.rho);
    EXPECT_NEAR(f.axial[k - 1], exact, 1e-6 * exact) << "axial mode " << k;
  }
  // Translation along a1, along a2, rotation: frequency 0 up to the eigensolver's round-off,
  // |lambda| <~ eps lambda_max, i.e. omega <~ sqrt(eps) omega_max (1.5e-8 times ~8e3 rad/s here).
  ASSERT_EQ(f.rigid.size(), 3u);
  const double w_max = std::max(f.bending.back(), f.axial.back());
  for (double w : f.rigid) EXPECT_LT(w, 10 * std::sqrt(std::numeric_limits<double>::epsilon()) * w_max);
}

// Root of the frequency equation cos(b) cosh(b) = s (s = 1 free-free, -1 cantilever; the equations
// behind the tables of docs/reference-values.md) in [lo, hi], by bisection on cos(b) - s / cosh(b):
// exact to double precision, where the tables give 7 to 10 digits.
double beta_root(double s, double lo, double hi) {
  const auto g = [s](double b) { return std::cos(b) - s / std::cosh(b); };
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((g(lo) < 0) == (g(mid) < 0) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(FeValidation, FrequencyEquationRootsMatchTheTables) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(beta_root(-1, kCantileverBetaL[i] - 0.2, kCantileverBetaL[i] + 0.2), kCantileverBetaL[i],
                1e-9);
    EXPECT_NEAR(beta_root(1, kFreeFreeBetaL[i] - 0.2, kFreeFreeBetaL[i] + 0.2), kFreeFreeBetaL[i], 1e-6);
  }
}

TEST(FeValidation, FrequencyConvergenceOrderInElementsIsFour) {
  // Eigenvalue error of conforming elements of degree p for a 2m-th order operator:
  // O(h^(2(p + 1 - m))) = O(h^4) for cubic Hermite bending (p = 3, m = 2) (Strang & Fix, ch. 6).
  // Measured on 8, 16, 32 elements (asymptotic for the first three modes) against the roots of the
  // frequency equations.
  Beam b;
  b.rho = 1;
  b.EA = 1e4;
  b.EI = 500;
  b.L = 10;
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  for (Support sup : {Support::cantilever, Support::free_free}) {
    const double* table = sup == Support::cantilever ? kCantileverBetaL : kFreeFreeBetaL;
    double beta[3];
    for (int i = 0; i < 3; ++i)
      beta[i] = beta_root(sup == Support::cantilever ? -1 : 1, table[i] - 0.2, table[i] + 0.2);
    std::vector<double> err[3];
    for (int n : {8, 16, 32}) {
      const LinearFrequencies f = linear_frequencies(b, n, sup);
      for (int i = 0; i < 3; ++i) err[i].push_back(f.bending[i] / (beta[i] * beta[i] * w0) - 1);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j + 1 < 3; ++j) {
        const double order = std::log2(err[i][j] / err[i][j + 1]);
        std::printf("%s mode %d: order %.2f (errors %.2e -> %.2e)\n",
                    sup == Support::cantilever ? "cantilever" : "free-free", i + 1, order, err[i][j],
                    err[i][j + 1]);
        EXPECT_GT(order, 3.7);
        EXPECT_LT(order, 4.3);
      }
  }
}

}  // namespace
