// The static-correction mode family (issue 25; docs/field_models.md, "The static-correction mode
// family"): the static deflection shapes of the scene's loads away from the root appended to the
// cantilever bending modes. Checked: the clamped conditions, mass orthogonality and normalization,
// derivatives against central differences of the values, which scenes ask for which shapes, and the
// static tip deflection under an end moment (T L^2 / (2 EI)), a mid-span moment and an end force
// (P L^3 / (3 EI)) from the family's own modal integrals, against the cantilever family's.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace {

using flexkane::Beam;
using flexkane::CantileverModes;
using flexkane::ModeFamily;
using flexkane::StaticCorrectionModes;
using flexkane::StaticShape;

// The Problem 1 beam (docs/spec.md, Table 1).
Beam problem1_beam() {
  Beam b;
  b.rho = 1.2;
  b.L = 10;
  b.EA = 70e9 * 4e-4;
  b.EI = 70e9 * 2e-7;
  return b;
}

StaticCorrectionModes family(std::vector<StaticShape> shapes, int n_bending,
                             const Beam& b = problem1_beam()) {
  return StaticCorrectionModes(std::move(shapes), n_bending, b);
}

// int_0^L rho(x) phi_i phi_j dx by a fine composite midpoint rule, independent of the family's own
// Gauss rule (the kink of an interior shape costs it only O(h^2)).
double mass_product(const ModeFamily& m, const Beam& b, int i, int j) {
  const int n = 20000;
  const double h = b.L / n;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) * h;
    sum += h * b.rho_at(x) * m.value(2, i, 0, x, b.L) * m.value(2, j, 0, x, b.L);
  }
  return sum;
}

TEST(StaticCorrection, ShapesAreClampedAtTheRoot) {
  const Beam b = problem1_beam();
  for (const auto& shapes : {std::vector<StaticShape>{{StaticShape::Kind::moment, b.L, "torque"}},
                             std::vector<StaticShape>{{StaticShape::Kind::moment, b.L / 2, "torque"}},
                             std::vector<StaticShape>{{StaticShape::Kind::moment, b.L, "torque"},
                                                      {StaticShape::Kind::force, 0.7 * b.L, "force"}}}) {
    const StaticCorrectionModes m = family(shapes, 4);
    for (int mode = 1; mode <= 4; ++mode) {
      EXPECT_NEAR(m.value(2, mode, 0, 0.0, b.L), 0.0, 1e-12) << mode;
      EXPECT_NEAR(m.value(2, mode, 1, 0.0, b.L), 0.0, 1e-12) << mode;
    }
  }
}

// Mass-orthogonal and normalized as the cantilever modes are: int rho phi_i phi_j = delta_ij int rho.
TEST(StaticCorrection, MassOrthonormalOnUniformAndTaperedBeams) {
  Beam tapered = problem1_beam();
  tapered.rho_s.s = {0.0, 10.0};
  tapered.rho_s.value = {1.8, 0.6};
  for (const Beam& b : {problem1_beam(), tapered}) {
    const StaticCorrectionModes m = family(
        {{StaticShape::Kind::moment, b.L / 2, "torque"}, {StaticShape::Kind::force, b.L, "force"}}, 5, b);
    double mass = 0;
    for (int k = 0; k < 20000; ++k) mass += b.L / 20000 * b.rho_at((k + 0.5) * b.L / 20000);
    // The shapes (modes 4, 5) against every mode before them and themselves.
    for (int j = 4; j <= 5; ++j)
      for (int i = 1; i <= j; ++i)
        EXPECT_NEAR(mass_product(m, b, i, j) / mass, i == j ? 1.0 : 0.0, 1e-6) << i << " " << j;
  }
}

TEST(StaticCorrection, DerivativesMatchCentralDifferences) {
  const Beam b = problem1_beam();
  const StaticCorrectionModes m = family(
      {{StaticShape::Kind::moment, 0.5 * b.L, "torque"}, {StaticShape::Kind::force, 0.8 * b.L, "force"}}, 6);
  const double h = 1e-4;
  for (int mode = 5; mode <= 6; ++mode)
    for (double x : {0.7, 2.3, 4.1, 6.2, 7.5, 9.3})  // away from the breaks at 5 and 8 m
      for (int d = 0; d < 3; ++d) {
        const double fd = (m.value(2, mode, d, x + h, b.L) - m.value(2, mode, d, x - h, b.L)) / (2 * h);
        const double exact = m.value(2, mode, d + 1, x, b.L);
        EXPECT_NEAR(fd, exact, 1e-6 * (1 + std::abs(exact)))
            << "mode " << mode << " derivative " << d + 1 << " x " << x;
      }
  // The breaks are the load points inside the span; a shape at the free end has none.
  EXPECT_EQ(m.breaks(b.L), (std::vector<double>{5.0, 8.0}));
  EXPECT_TRUE(family({{StaticShape::Kind::moment, b.L, "torque"}}, 3).breaks(b.L).empty());
}

TEST(StaticCorrection, ShapesFollowTheScenesLoads) {
  flexkane::Scene s;
  s.beam = problem1_beam();
  s.mode_family = flexkane::ModeFamilyKind::static_correction;
  using K = flexkane::Load::Kind;
  const auto load = [](const char* name, K kind, double at, flexkane::Direction d = flexkane::Direction::n1) {
    flexkane::Load l;
    l.name = name;
    l.kind = kind;
    l.location = at;
    l.direction = d;
    return l;
  };
  s.loads = {load("torque", K::torque, 0.0), load("force", K::force, 0.0)};
  EXPECT_TRUE(flexkane::static_shapes(s).empty());  // Problem 2: both at the root
  EXPECT_EQ(flexkane::make_mode_family(s, 3)->name(), "cantilever");
  s.loads = {load("force", K::force, 10.0, flexkane::Direction::a1), load("torque", K::torque, 10.0)};
  auto shapes = flexkane::static_shapes(s);  // an axial force bends nothing
  ASSERT_EQ(shapes.size(), 1u);
  EXPECT_EQ(shapes[0].kind, StaticShape::Kind::moment);
  EXPECT_EQ(shapes[0].load, "torque");
  s.loads = {load("force", K::force, 7.0), load("torque", K::torque, 5.0)};
  shapes = flexkane::static_shapes(s);  // the moment's first
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[0].kind, StaticShape::Kind::moment);
  EXPECT_EQ(shapes[1].at, 7.0);
  EXPECT_EQ(flexkane::make_mode_family(s, 4)->name(), "static-correction");
  EXPECT_THROW(flexkane::make_mode_family(s, 1), flexkane::ModelError);  // 2 shapes, 1 bending mode
  s.mode_family = flexkane::ModeFamilyKind::cantilever;
  EXPECT_EQ(flexkane::make_mode_family(s, 4)->name(), "cantilever");
}

// The Ritz static deflection of the clamped beam, K q = F, with the family's modal integrals as the
// kernels get them (parameter_value: K_ij = EI int phi_i'' phi_j''), a moment T at d (F_i = T
// phi_i'(d)) or a lateral force P at d (F_i = P phi_i(d)); the tip is sum phi_i(L) q_i.
double ritz_tip(const ModeFamily& m, const Beam& b, StaticShape::Kind kind, double d, double load, int n) {
  flexkane::ParameterInputs in{b.rho, b.EA, b.EI, b.L, d, d};
  Eigen::MatrixXd K(n, n);
  Eigen::VectorXd F(n), tip(n);
  for (int i = 1; i <= n; ++i) {
    for (int j = 1; j <= n; ++j) {
      fk_param_info p{};
      p.name = "K";
      p.kind = FK_PARAM_INTEGRAL;
      p.location = FK_LOCATION_L;
      p.n_factors = 2;
      p.factors[0] = {2, i, 2};
      p.factors[1] = {2, j, 2};
      K(i - 1, j - 1) = b.EI * flexkane::parameter_value(p, m, in);
    }
    F[i - 1] = load * m.value(2, i, kind == StaticShape::Kind::moment ? 1 : 0, d, b.L);
    tip[i - 1] = m.value(2, i, 0, b.L, b.L);
  }
  return tip.dot(K.ldlt().solve(F));
}

// Exact: a moment T at d gives u2(L) = T d (L - d/2) / EI (T L^2 / (2 EI) at d = L); a force P at L,
// P L^3 / (3 EI). The static-correction family carries the exact shape, so its Ritz answer is exact
// to rounding; the cantilever family with the same count is off by the nb^-2 of docs/fastest.md
// ("What bounds it"). The mid-span moment's curvature jumps at L/2: exact only because the modal
// integrals split their rule there (modal_integrals.cpp).
TEST(StaticCorrection, StaticTipDeflectionIsExact) {
  const Beam b = problem1_beam();
  const double T = 1.0, P = 1.0, L = b.L;
  struct Case {
    StaticShape::Kind kind;
    double d, load, exact;
  };
  for (const Case& c : {Case{StaticShape::Kind::moment, L, T, T * L * L / (2 * b.EI)},
                        Case{StaticShape::Kind::moment, L / 2, T, T * (L / 2) * (L - L / 4) / b.EI},
                        Case{StaticShape::Kind::force, L, P, P * L * L * L / (3 * b.EI)}}) {
    for (int n : {3, 5}) {
      const StaticCorrectionModes sc = family({{c.kind, c.d, "load"}}, n);
      const double with = ritz_tip(sc, b, c.kind, c.d, c.load, n);
      const double without = ritz_tip(CantileverModes(), b, c.kind, c.d, c.load, n);
      const double e_with = std::abs(with / c.exact - 1), e_without = std::abs(without / c.exact - 1);
      std::printf(
          "%s at %g m, %d bending modes: static tip error %.3g (static-correction), %.3g (cantilever)\n",
          flexkane::to_string(c.kind), c.d, n, e_with, e_without);
      EXPECT_LT(e_with, 1e-9);
      if (c.kind == StaticShape::Kind::moment && c.d == L) {
        EXPECT_GT(e_without, 1e-3);
      }
      EXPECT_LT(e_with, 1e-4 * e_without);
    }
  }
}

}  // namespace
