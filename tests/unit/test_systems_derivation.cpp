// Symbolic checks of the terms issue 27 adds to the Kane derivation (docs/systems.md): a tip body
// at s = L (mass, rotary inertia, offset) and gravity, each against another side -- the kinetic
// energy (M is its Hessian), the Gram matrix, the potential (the forces are -grad V and deliver
// the power -dV/dt), and the limit without the new terms.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_model.hpp"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::symbol;

namespace {

flexkane::ModelId spec(flexkane::Variant v, bool tip, bool gravity, bool hub = false) {
  flexkane::ModelId m;
  m.variant = v;
  m.n_stretch = 2;
  m.n_bending = 2;
  m.tip = tip;
  m.hub = hub;
  m.loads.gravity = gravity;
  m.loads.hub = hub;
  return m;
}

// Every elastic coordinate and speed scaled by eps: the degree of a term is its power of eps.
GiNaC::exmap grading(const fg::Symbols& S, const symbol& eps) {
  GiNaC::exmap graded;
  for (int i = 0; i < S.n - 3; ++i) {
    graded[S.coordinates[i]] = eps * S.coordinates[i];
    graded[S.speeds[i]] = eps * S.speeds[i];
  }
  return graded;
}

class SystemsDerivation : public ::testing::TestWithParam<flexkane::Variant> {};

// As DerivationTest.MassMatrixIsTheHessianOfTheKineticEnergy, with the tip body's kinetic energy
// 1/2 m_tip v_C . v_C + 1/2 J_tip w_tip^2 from its velocity alone (Eq. 4 at C), and the hub's
// 1/2 m_hub v_H . v_H + 1/2 J_hub w3^2, never from the accelerations that give M.
TEST_P(SystemsDerivation, MassMatrixIsTheHessianOfTheKineticEnergyWithATipBodyAndAHub) {
  fg::Derivation d(spec(GetParam(), true, true, true));
  const auto& S = d.symbols();
  const symbol eps("eps");
  const GiNaC::exmap graded = grading(S, eps);
  const ex v1 = d.velocity.a1.upto(2), v2 = d.velocity.a2.upto(2);
  const ex c1 = d.tip_velocity.a1.upto(2), c2 = d.tip_velocity.a2.upto(2), w = d.tip_angular_velocity.upto(2);
  const ex beam = (v1 * v1 + v2 * v2).subs(graded).expand();
  const ex h1 = d.hub_velocity.a1.upto(2), h2 = d.hub_velocity.a2.upto(2);
  const ex body = (S.m_tip / 2 * (c1 * c1 + c2 * c2) + S.J_tip / 2 * w * w +
                   S.m_hub / 2 * (h1 * h1 + h2 * h2) + S.J_hub / 2 * S.w3 * S.w3)
                      .subs(graded)
                      .expand();
  std::vector<ex> K(4);
  for (int k = 0; k <= 3; ++k)
    K[k] = (S.rho / 2 * d.integrate(beam.coeff(eps, k)) + body.coeff(eps, k)).expand();
  const bool sym = GetParam() == flexkane::Variant::present_sym;
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      const int er = r < S.n - 3 ? 1 : 0, es = s < S.n - 3 ? 1 : 0;
      const int keep = sym ? 1 : 1 - es;
      ex hessian = 0;
      for (int k = er + es; k <= std::min(3, keep + er + es); ++k)
        hessian += K[k].diff(ex_to<symbol>(S.speeds[r])).diff(ex_to<symbol>(S.speeds[s]));
      const ex diff = (d.mass[r][s] - hessian).expand();
      EXPECT_TRUE(diff.is_zero()) << "M(" << r << "," << s << ") - d2K/du_r du_s = " << diff;
    }
  // The tip body is in M: the rigid block carries m_tip and J_tip.
  EXPECT_TRUE(d.mass[S.n - 1][S.n - 1].has(S.m_tip));
  EXPECT_TRUE(d.mass[S.n - 1][S.n - 1].has(S.J_tip));
  EXPECT_TRUE(d.mass[S.n - 1][S.n - 1].has(S.J_hub));
  EXPECT_TRUE(d.mass[S.n - 2][S.n - 1].has(S.r_hub));
}

// Gravity's generalized active forces are -grad V of its potential V = -g . (m r_cm) (the
// derivation forms them from g . v_P,r, never from V): for an elastic coordinate dV/dq_r, for the
// rigid speeds the gradient in x*, y*, theta resolved by the kinematics (v1 = a1 . dr_O/dt, ...),
// each to degree 1. And they deliver V's rate: sum_r F_r u_r = -dV/dt to degree 1.
TEST_P(SystemsDerivation, GravityForcesAreMinusTheGradientOfItsPotentialAndDeliverItsPower) {
  fg::Derivation d(spec(GetParam(), true, true, true));
  const auto& S = d.symbols();
  const symbol eps("eps");
  const GiNaC::exmap graded = grading(S, eps);
  GiNaC::exmap others{{S.T, 0},  {S.Ra1, 0},  {S.Ra2, 0},  {S.Rn1, 0},  {S.Rn2, 0},
                      {S.Th, 0}, {S.Rha1, 0}, {S.Rha2, 0}, {S.Rhn1, 0}, {S.Rhn2, 0}};
  const ex V = d.gravity_potential;
  ASSERT_FALSE(V.is_zero());
  const ex c = cos(S.theta), sn = sin(S.theta);
  const ex dVx = V.diff(S.xs), dVy = V.diff(S.ys);
  auto upto1 = [&](const ex& e) {
    const ex g = e.subs(graded).expand();
    return (g.coeff(eps, 0) + g.coeff(eps, 1)).expand();
  };
  ex power = 0;
  for (int r = 0; r < S.n; ++r) {
    ex F = d.generalized_active_force[r].subs(others);
    if (r < S.n - 3) F += d.strain_energy.diff(ex_to<symbol>(S.coordinates[r]));  // gravity's part alone
    ex gradient;
    if (r < S.n - 3)
      gradient = V.diff(ex_to<symbol>(S.coordinates[r]));
    else if (r == S.n - 3)
      gradient = dVx * c + dVy * sn;
    else if (r == S.n - 2)
      gradient = -dVx * sn + dVy * c;
    else
      gradient = V.diff(S.theta);
    const ex diff = (upto1(F) + upto1(gradient)).expand();
    EXPECT_TRUE(diff.is_zero()) << "speed " << r << ": F_r + dV = " << diff;
    power += F * S.speeds[r];
  }
  const ex rate = d.time_derivative(V);
  EXPECT_TRUE((upto1(power) + upto1(rate)).expand().is_zero());
}

// The truncation's structure holds with the tip body: M_rs = Gram_rs (tip included) truncated to
// degree 1 - deg(udot_s) (the whole first order for present-sym); M0 = Gram at q = 0.
TEST_P(SystemsDerivation, MassMatrixIsTheTruncatedGramMatrixWithATipBodyAndAHub) {
  fg::Derivation d(spec(GetParam(), true, false, true));
  const auto& S = d.symbols();
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      const int order = GetParam() == flexkane::Variant::present_sym ? 1 : (s < S.n - 3 ? 0 : 1);
      EXPECT_TRUE((d.mass[r][s] - d.gram_entry(r, s, order)).expand().is_zero()) << r << "," << s;
    }
}

// Without the new terms the derivation is what it was: the tip's properties and gravity's slots
// set to zero give the model without them. The two derivations' symbols are distinct objects with
// the same names, so both are evaluated at one value per name (a hash of the name).
double value_by_name(const ex& e) {
  GiNaC::exmap m;
  for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<symbol>(*it)) {
      const std::string name = ex_to<symbol>(*it).get_name();
      m[*it] = GiNaC::numeric(static_cast<double>(std::hash<std::string>{}(name) % 1000) / 997.0 + 0.1);
    }
  return ex_to<GiNaC::numeric>(GiNaC::evalf(e.subs(m))).to_double();
}

TEST_P(SystemsDerivation, ZeroTipAndZeroGravityGiveTheBareModel) {
  fg::Derivation bare(spec(GetParam(), false, false)), full(spec(GetParam(), true, true, true));
  const auto& S = full.symbols();
  GiNaC::exmap zero{{S.m_tip, 0}, {S.J_tip, 0}, {S.e_tip, 0}, {S.gx, 0}, {S.gy, 0},
                    {S.m_hub, 0}, {S.J_hub, 0}, {S.r_hub, 0}, {S.Th, 0}, {S.Rha1, 0},
                    {S.Rha2, 0},  {S.Rhn1, 0},  {S.Rhn2, 0}};
  for (int r = 0; r < S.n; ++r) {
    EXPECT_NEAR(value_by_name(full.forcing[r].subs(zero)), value_by_name(bare.forcing[r]), 1e-9) << r;
    for (int s = 0; s < S.n; ++s)
      EXPECT_NEAR(value_by_name(full.mass[r][s].subs(zero)), value_by_name(bare.mass[r][s]), 1e-9)
          << r << "," << s;
  }
  // And the terms are there when their values are not zero.
  EXPECT_TRUE(full.forcing[S.n - 1].has(S.gx));
  EXPECT_TRUE(full.mass[S.n - 1][S.n - 1].has(S.m_tip));
}

INSTANTIATE_TEST_SUITE_P(Variants, SystemsDerivation,
                         ::testing::Values(flexkane::Variant::present, flexkane::Variant::present_sym,
                                           flexkane::Variant::classical),
                         [](const auto& info) {
                           return info.param == flexkane::Variant::present       ? std::string("present")
                                  : info.param == flexkane::Variant::present_sym ? std::string("present_sym")
                                                                           : std::string("classical");
                         });

// The loads on the hub deliver their power: sum_r F_r u_r = Th w3 + R . v_H (exactly: the hub is
// rigid), with R's measure numbers in A.
TEST_P(SystemsDerivation, LoadsOnTheHubDeliverTheirPower) {
  fg::Derivation d(spec(GetParam(), false, false, true));
  const auto& S = d.symbols();
  GiNaC::exmap beam{{S.T, 0}, {S.Ra1, 0}, {S.Ra2, 0}, {S.Rn1, 0}, {S.Rn2, 0}};
  ex power = 0;
  for (int r = 0; r < S.n; ++r) {
    ex F = d.generalized_active_force[r].subs(beam);
    if (r < S.n - 3) F += d.strain_energy.diff(ex_to<symbol>(S.coordinates[r]));
    power += F * S.speeds[r];
  }
  const ex c = cos(S.theta), sn = sin(S.theta);
  const ex H1 = S.Rha1 + S.Rhn1 * c + S.Rhn2 * sn, H2 = S.Rha2 - S.Rhn1 * sn + S.Rhn2 * c;
  const ex expected = S.Th * S.w3 + H1 * d.hub_velocity.a1.upto(1) + H2 * d.hub_velocity.a2.upto(1);
  EXPECT_TRUE((power - expected).expand().is_zero()) << (power - expected).expand();
}

// A distributed load's generalized forces (slot D), against the kinematics directly: with
// polynomial mode functions (phi1_i = x^i, phi2_k = x^(k+1)) and the inner integrals
// I_jk(x) = int_0^x phi2_j' phi2_k' formed as polynomials, F_r = int_a^b D . v_P,r dx is
// integrated by GiNaC, and the derivation's F_r -- its modal integrals over [0, dD1] minus
// [0, dD0], the inner ones swapped into plain ones -- evaluated for the same functions must equal
// it, term by term to degree 1 (the a1 load's -D1 int I_jk q2_k included). Their power
// sum_r F_r u_r is then int_a^b D . v_P dx to degree 1.
struct PolynomialModes {
  GiNaC::exmap spatial;  // every spatial symbol of the derivation -> its polynomial in x
  std::function<ex(int, int)> mode;  // (field, mode) -> phi(x)
};

PolynomialModes polynomial_modes(const fg::Symbols& S) {
  PolynomialModes p;
  p.mode = [&S](int field, int m) { return field == 1 ? pow(S.x, m) : pow(S.x, m + 1); };
  for (std::size_t d = 0; d < S.s.size(); ++d)
    for (int i = 0; i < S.n_stretch; ++i) p.spatial[S.s[d][i]] = p.mode(1, i + 1).diff(S.x, static_cast<int>(d));
  for (std::size_t d = 0; d < S.b.size(); ++d)
    for (int k = 0; k < S.n_bending; ++k) p.spatial[S.b[d][k]] = p.mode(2, k + 1).diff(S.x, static_cast<int>(d));
  const symbol xi("xi");
  for (int j = 0; j < S.n_bending; ++j)
    for (int k = j; k < S.n_bending; ++k) {
      const ex f = (p.mode(2, j + 1).diff(S.x) * p.mode(2, k + 1).diff(S.x)).subs(S.x == xi);
      p.spatial[S.inner[j][k]] = GiNaC::integral(xi, 0, S.x, f).eval_integ();
    }
  return p;
}

// The value of each modal integral and point value the derivation named, for these modes.
GiNaC::exmap parameter_values(const fg::Derivation& d, const PolynomialModes& p) {
  const auto& S = d.symbols();
  GiNaC::exmap m;
  for (const fg::ParamDesc& q : d.params().ordered()) {
    if (q.kind != fg::ParamDesc::Kind::integral || q.weight.kind != fg::Weight::Kind::power_of_x) continue;
    ex f = pow(S.x, q.weight.power);
    for (const auto& sf : q.factors) f *= p.mode(sf.field, sf.mode).diff(S.x, sf.derivative);
    const ex upper = d.params().property(q.location);
    m[q.sym] = GiNaC::integral(S.x, 0, upper, f.expand()).eval_integ();
  }
  return m;
}

TEST_P(SystemsDerivation, DistributedLoadForcesAreTheLoadDottedWithThePartialVelocities) {
  flexkane::ModelId m = spec(GetParam(), false, false);
  m.loads.distributed = true;
  fg::Derivation d(m);
  const auto& S = d.symbols();
  const PolynomialModes modes = polynomial_modes(S);
  const GiNaC::exmap values = parameter_values(d, modes);
  GiNaC::exmap off{{S.Da1, 0}, {S.Da2, 0}, {S.Dn1, 0}, {S.Dn2, 0}};
  const symbol eps("eps");
  const GiNaC::exmap graded = grading(S, eps);
  auto upto1 = [&](const ex& e) {
    const ex g = e.subs(graded).expand();
    return (g.coeff(eps, 0) + g.coeff(eps, 1)).expand();
  };
  const ex c = cos(S.theta), sn = sin(S.theta);
  const ex D1 = S.Da1 + S.Dn1 * c + S.Dn2 * sn, D2 = S.Da2 - S.Dn1 * sn + S.Dn2 * c;
  const GiNaC::exmap span{{S.dD0, GiNaC::numeric(3, 10)}, {S.dD1, GiNaC::numeric(4, 5)}};
  auto over_span = [&](const ex& e) {
    return GiNaC::integral(S.x, GiNaC::numeric(3, 10), GiNaC::numeric(4, 5), e.subs(modes.spatial).expand()).eval_integ();
  };
  ex power = 0;
  bool geometric = false;
  for (int r = 0; r < S.n; ++r) {
    const ex F = (d.generalized_active_force[r] - d.generalized_active_force[r].subs(off)).expand();
    const ex derived = F.subs(values).subs(span).expand();
    const ex direct = (D1 * over_span(d.partial_velocity[r].a1.upto(1)) +
                       D2 * over_span(d.partial_velocity[r].a2.upto(1))).expand();
    const ex diff = upto1(derived - direct);
    EXPECT_TRUE(diff.is_zero()) << "speed " << r << ": F_r - int D . v_P,r = " << diff;
    if (r == S.n_stretch)  // the first bending speed's force under an axial load Da1
      geometric = F.subs(GiNaC::exmap{{S.Da2, 0}, {S.Dn1, 0}, {S.Dn2, 0}}).has(S.q2[0]);
    power += derived * S.speeds[r];
  }
  const ex v = (D1 * d.velocity.a1.upto(1) + D2 * d.velocity.a2.upto(1)).expand();
  EXPECT_TRUE((upto1(power) - upto1(over_span(v))).expand().is_zero());
  // Eq. 10's foreshortening: an axial load acts on the bending coordinates (not in classical).
  EXPECT_EQ(geometric, GetParam() != flexkane::Variant::classical);
}

// The field models carry gravity, the hub, the tip body and distributed loads
// (tests/unit/test_field_kernels.cpp, FieldGravity, FieldHub, FieldTip and FieldDistributed).
TEST(SystemsDerivation, FieldModelsCarryATipBodyAHubAndDistributedLoads) {
  for (auto v : {flexkane::Variant::consistent, flexkane::Variant::nonlinear}) {
    EXPECT_NO_THROW(fg::field_spec(spec(v, true, false)));  // the tip body (test_field_kernels FieldTip)
    EXPECT_TRUE(fg::field_spec(spec(v, true, false)).tip);
    EXPECT_NO_THROW(fg::field_spec(spec(v, false, true)));
    EXPECT_NO_THROW(fg::field_spec(spec(v, false, false, true)));  // the hub (test_field_kernels FieldHub)
    flexkane::ModelId distributed = spec(v, false, false);
    distributed.loads.distributed = true;
    EXPECT_TRUE(fg::field_spec(distributed).loads.distributed);  // test_field_kernels FieldDistributed
    EXPECT_NO_THROW(fg::field_spec(spec(v, false, false)));
  }
}

}  // namespace
