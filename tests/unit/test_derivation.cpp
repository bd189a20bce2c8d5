// Symbolic checks of the Kane derivation (generator level), each against another side:
// finite differences, the kinetic energy, the Gram matrix int rho v_r . v_s, and the structure
// of M that the truncation implies (README, "The model and its variants").
#include <gtest/gtest.h>

#include <random>

#include "flexkane/generator/derivation.hpp"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

flexkane::ModelId spec(flexkane::Variant v, int s, int b) {
  flexkane::ModelId m;
  m.variant = v;
  m.n_stretch = s;
  m.n_bending = b;
  return m;
}

// Random numeric values for every symbol of the derivation (seed printed on failure).
struct Point {
  GiNaC::exmap values;
  unsigned seed;
  Point(fg::Derivation& d, unsigned seed_) : seed(seed_) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const fg::Symbols& S = d.symbols();
    auto set = [&](const ex& e) { values[e] = numeric(U(rng)); };
    for (const auto& e : S.coordinates) set(e);
    for (const auto& e : S.speeds) set(e);
    for (const auto& e : S.accelerations) set(e);
    for (const ex& e : {ex(S.T), ex(S.Ra1), ex(S.Ra2), ex(S.Rn1), ex(S.Rn2), ex(S.x)}) set(e);
    for (const auto& row : S.s)
      for (const auto& e : row) set(e);
    for (const auto& row : S.b)
      for (const auto& e : row) set(e);
    for (int j = 0; j < S.n_bending; ++j)
      for (int k = j; k < S.n_bending; ++k) set(S.inner[j][k]);
    for (const auto& p : d.params().ordered()) values[p.sym] = numeric(0.5 + std::abs(U(rng)));
  }
  double eval(const ex& e) const {
    const ex v = GiNaC::evalf(e.subs(values));
    if (!GiNaC::is_a<numeric>(v)) {
      ADD_FAILURE() << "not numeric after substitution: " << v;
      return 0;
    }
    return ex_to<numeric>(v).to_double();
  }
  double eval_with(const ex& e, const ex& sym, double value) const {
    GiNaC::exmap m = values;
    m[sym] = value;
    return ex_to<numeric>(GiNaC::evalf(e.subs(m))).to_double();
  }
};

class DerivationTest : public ::testing::TestWithParam<flexkane::Variant> {};

// Eq. 12: v_P,r = dv_P/dp_r, checked by central differences of v_P in each generalized speed.
TEST_P(DerivationTest, PartialVelocitiesMatchFiniteDifferencesOfTheVelocity) {
  fg::Derivation d(spec(GetParam(), 2, 3));
  const Point pt(d, 1234u);
  const auto& S = d.symbols();
  const double h = 1e-4;
  for (int r = 0; r < S.n; ++r) {
    const ex& u = S.speeds[r];
    const double u0 = pt.eval(u);
    for (int c = 0; c < 2; ++c) {
      const ex v = (c == 0 ? d.velocity.a1 : d.velocity.a2).upto(2);
      const ex vr = (c == 0 ? d.partial_velocity[r].a1 : d.partial_velocity[r].a2).upto(2);
      const double fd = (pt.eval_with(v, u, u0 + h) - pt.eval_with(v, u, u0 - h)) / (2 * h);
      EXPECT_NEAR(pt.eval(vr), fd, 1e-9) << "speed " << r << " component a" << c + 1 << " seed " << pt.seed;
    }
    // The partial angular velocity of B (Eq. 13) likewise.
    const ex w = d.angular_velocity_B.upto(2);
    const double fd = (pt.eval_with(w, u, u0 + h) - pt.eval_with(w, u, u0 - h)) / (2 * h);
    EXPECT_NEAR(pt.eval(d.partial_angular_velocity[r].upto(2)), fd, 1e-9) << "speed " << r;
  }
}

// The mass matrix against the kinetic energy, which the derivation never uses to form M:
// K = 1/2 int rho v_P . v_P dx from the velocity field alone (Eq. 4), and
// d^2 K / du_r du_s = int rho v_r . v_s (v_P is linear in the speeds), whereas M comes from the
// acceleration terms of F*_r = -int rho a_P . v_P,r dx (Eq. 19). With the paper's truncation
// M_rs keeps the part of that Hessian of degree <= 1 - deg(udot_s) in the elastic quantities
// (deg = 1 for an elastic speed); present-sym keeps degree <= 1 everywhere. A Hessian part of
// degree k comes from the part of K of degree k + deg(u_r) + deg(u_s), so K is needed to
// degree 3 (graded here by scaling every elastic coordinate and speed by eps).
TEST_P(DerivationTest, MassMatrixIsTheHessianOfTheKineticEnergy) {
  fg::Derivation d(spec(GetParam(), 2, 3));
  const auto& S = d.symbols();
  const symbol eps("eps");
  GiNaC::exmap graded;
  for (int i = 0; i < S.n - 3; ++i) {
    graded[S.coordinates[i]] = eps * S.coordinates[i];
    graded[S.speeds[i]] = eps * S.speeds[i];
  }
  const ex v1 = d.velocity.a1.upto(2), v2 = d.velocity.a2.upto(2);
  const ex vv = (v1 * v1 + v2 * v2).subs(graded).expand();
  std::vector<ex> K(4);  // K[k]: the part of degree k
  for (int k = 0; k <= 3; ++k) K[k] = (S.rho / 2 * d.integrate(vv.coeff(eps, k))).expand();
  const bool sym = GetParam() == flexkane::Variant::present_sym;
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      const int er = r < S.n - 3 ? 1 : 0, es = s < S.n - 3 ? 1 : 0;
      const int keep = sym ? 1 : 1 - es;  // the degree M_rs keeps
      ex hessian = 0;
      for (int k = er + es; k <= std::min(3, keep + er + es); ++k)
        hessian += K[k].diff(ex_to<symbol>(S.speeds[r])).diff(ex_to<symbol>(S.speeds[s]));
      const ex diff = (d.mass[r][s] - hessian).expand();
      EXPECT_TRUE(diff.is_zero()) << "M(" << r << "," << s << ") - d2K/du_r du_s = " << diff;
    }
}

// The truncation's structure of M: M_rs = int rho v_r . v_s truncated to degree 1 - deg(udot_s)
// for the paper's truncation (and for classical); the whole first-order Gram matrix for
// present-sym. At q = 0 every variant has M0 = int rho v_r . v_s.
TEST_P(DerivationTest, MassMatrixIsTheTruncatedGramMatrix) {
  fg::Derivation d(spec(GetParam(), 2, 3));
  const auto& S = d.symbols();
  GiNaC::exmap rest;
  for (const auto& q : S.coordinates) rest[q] = 0;
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      const bool elastic_column = s < S.n - 3;
      const int order = GetParam() == flexkane::Variant::present_sym ? 1 : (elastic_column ? 0 : 1);
      const ex diff = (d.mass[r][s] - d.gram_entry(r, s, order)).expand();
      EXPECT_TRUE(diff.is_zero()) << "M(" << r << "," << s << ") - Gram = " << diff;
      const ex diff0 = (d.mass[r][s].subs(rest) - d.gram_entry(r, s, 0).subs(rest)).expand();
      EXPECT_TRUE(diff0.is_zero()) << "M0(" << r << "," << s << ") - Gram at q = 0 = " << diff0;
    }
}

TEST_P(DerivationTest, ElasticColumnsOfMDependOnQOnlyForPresentSym) {
  fg::Derivation d(spec(GetParam(), 2, 3));
  const auto& S = d.symbols();
  bool elastic_columns_vary = false, rigid_columns_vary = false, symmetric = true;
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      for (const auto& q : S.coordinates)
        if (d.mass[r][s].has(q)) (s < S.n - 3 ? elastic_columns_vary : rigid_columns_vary) = true;
      if (!(d.mass[r][s] - d.mass[s][r]).expand().is_zero()) symmetric = false;
    }
  EXPECT_TRUE(rigid_columns_vary);  // M1(q) lives in the columns of v1dot, v2dot, w3dot
  EXPECT_EQ(elastic_columns_vary, GetParam() == flexkane::Variant::present_sym);
  EXPECT_EQ(symmetric, GetParam() == flexkane::Variant::present_sym);  // present, classical: not symmetric
}

INSTANTIATE_TEST_SUITE_P(Variants, DerivationTest,
                         ::testing::Values(flexkane::Variant::present, flexkane::Variant::present_sym, flexkane::Variant::classical),
                         [](const auto& info) {
                           return info.param == flexkane::Variant::present       ? std::string("present")
                                  : info.param == flexkane::Variant::present_sym ? std::string("present_sym")
                                                                           : std::string("classical");
                         });

// Eq. 28's motion-induced stiffness: the q2 equations of the present method carry
// w3^2 kgB (Eq. 38, int rho (L^2 - x^2)/2 phi' phi') and (v1dot - w3 v2) kgA (Eq. 37); the
// classical method (u1 = s) has neither.
TEST(Derivation, StiffnessVariationTermsOnlyInThePresentMethod) {
  for (auto v : {flexkane::Variant::present, flexkane::Variant::classical}) {
    fg::Derivation d(spec(v, 1, 2));
    bool has_kgA = false, has_kgB = false;
    for (const auto& p : d.params().ordered()) {
      if (p.name == "int((L-x)*b1'*b1')")
        for (int r = 0; r < d.symbols().n; ++r) has_kgA = has_kgA || d.forcing[r].has(p.sym) || d.mass[r][d.symbols().n - 3].has(p.sym);
      if (p.name == "int((L^2-x^2)/2*b1'*b1')")
        for (int r = 0; r < d.symbols().n; ++r) has_kgB = has_kgB || d.forcing[r].has(p.sym);
    }
    EXPECT_EQ(has_kgA, v == flexkane::Variant::present);
    EXPECT_EQ(has_kgB, v == flexkane::Variant::present);
  }
}

// Eq. 10: tip_axial = s(L) - 1/2 int_0^L (u2')^2 for present, s(L) for classical.
TEST(Derivation, TipAxialCarriesTheGeometricShortening) {
  fg::Derivation p(spec(flexkane::Variant::present, 1, 1)), c(spec(flexkane::Variant::classical, 1, 1));
  const ex q2 = p.symbols().q2[0];
  EXPECT_EQ(p.outputs[1].degree(q2), 2);
  EXPECT_EQ(c.outputs[1].degree(c.symbols().q2[0]), 0);
}

// Free flight without loads: every generalized active force but the elastic ones vanishes,
// and the elastic ones are -K q (Eqs. 21-25: U is quadratic).
TEST(Derivation, ActiveForcesWithoutLoadsAreTheStrainEnergyGradient) {
  fg::Derivation d(spec(flexkane::Variant::present, 2, 3));
  const auto& S = d.symbols();
  GiNaC::exmap noload{{S.T, 0}, {S.Ra1, 0}, {S.Ra2, 0}, {S.Rn1, 0}, {S.Rn2, 0}};
  for (int r = 0; r < S.n; ++r) {
    const ex F = d.generalized_active_force[r].subs(noload).expand();
    if (r >= S.n - 3) {
      EXPECT_TRUE(F.is_zero()) << r;
      continue;
    }
    EXPECT_TRUE((F + d.strain_energy.diff(ex_to<symbol>(S.coordinates[r]))).expand().is_zero()) << r;
    for (const auto& q : S.coordinates) EXPECT_LE(F.degree(q), 1);
  }
}

}  // namespace
