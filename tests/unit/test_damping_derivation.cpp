// Damping in the Kane derivation (issue 27, docs/damping.md): the generalized forces of Rayleigh's
// dissipation function R = 1/2 eta int (EA s_dot'^2 + EI u2_dot''^2) dx + 1/2 sum c2_k q2dot_k^2
// (Kelvin-Voigt in the model's strain measures, and modal dashpots), each against another side:
// R formed here from the strain fields with polynomial mode functions and integrated by GiNaC,
// its numeric speed derivatives (central differences) against the derived forces, their power
// against -2R, the limit without damping, and the emitted kernels against GiNaC's evaluation.
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernels.hpp"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

flexkane::ModelId spec(flexkane::Variant v, bool damping, int n_stretch = 2, int n_bending = 2) {
  flexkane::ModelId m;
  m.variant = v;
  m.n_stretch = n_stretch;
  m.n_bending = n_bending;
  m.damping = damping;
  return m;
}

// eta_KV = c2_k = 0: the model without damping's terms.
GiNaC::exmap no_damping(const fg::Symbols& S) {
  GiNaC::exmap z{{S.eta_KV, 0}};
  for (const symbol& c : S.c2) z[c] = 0;
  return z;
}

// The damping's part of F_r.
ex damping_force(const fg::Derivation& d, int r) {
  const ex& F = d.generalized_active_force[r];
  return (F - F.subs(no_damping(d.symbols()))).expand();
}

// phi1_i = x^i, phi2_k = x^(k+1), as in SystemsDerivation's distributed-load test: every modal
// integral the derivation named, and R from the strain fields directly, in closed form.
double num(const ex& e) {
  const ex v = GiNaC::evalf(e);
  if (!GiNaC::is_a<numeric>(v)) throw std::runtime_error("not a number: symbols left in the expression");
  return ex_to<numeric>(v).to_double();
}

struct Fixture {
  fg::Derivation d;
  GiNaC::exmap values;  // integrals (for the polynomial modes) and properties -> numbers
  ex R_direct;          // R from the fields, properties as numbers, speeds symbolic

  explicit Fixture(const flexkane::ModelId& m) : d(m) {
    const auto& S = d.symbols();
    GiNaC::exmap props{{S.L, numeric(13, 10)},
                       {S.EA, numeric(7, 2)},
                       {S.EI, numeric(9, 4)},
                       {S.eta_KV, numeric(3, 100)},
                       {S.rho, numeric(6, 5)}};
    for (int k = 0; k < S.n_bending; ++k) props[S.c2[k]] = numeric(k + 2, 10);
    auto mode = [&](int field, int i) { return field == 1 ? pow(S.x, i) : pow(S.x, i + 1); };
    for (const fg::ParamDesc& q : d.params().ordered()) {
      if (q.kind != fg::ParamDesc::Kind::integral || q.weight.kind != fg::Weight::Kind::power_of_x) continue;
      ex f = pow(S.x, q.weight.power);
      for (const auto& sf : q.factors) f *= mode(sf.field, sf.mode).diff(S.x, sf.derivative);
      values[q.sym] =
          GiNaC::integral(S.x, 0, d.params().property(q.location), f.expand()).eval_integ().subs(props);
    }
    for (const auto& [k, v] : props) values[k] = v;
    ex sdot = 0, u2dot = 0, modal = 0;
    for (int i = 0; i < S.n_stretch; ++i) sdot += mode(1, i + 1) * S.q1d[i];
    for (int k = 0; k < S.n_bending; ++k) {
      u2dot += mode(2, k + 1) * S.q2d[k];
      modal += S.c2[k] * S.q2d[k] * S.q2d[k];
    }
    const ex density = S.EA * pow(sdot.diff(S.x), 2) + S.EI * pow(u2dot.diff(S.x, 2), 2);
    R_direct = (S.eta_KV / 2 * GiNaC::integral(S.x, 0, S.L, density.expand()).eval_integ() + modal / 2)
                   .subs(props)
                   .expand();
  }
};

class DampingDerivation : public ::testing::TestWithParam<flexkane::Variant> {};

// The derived forces are -dR/du_r, R taken from the strain fields: central differences of R in
// each speed (exact for a quadratic, to round-off) against the derived F_d,r, at a seeded state.
TEST_P(DampingDerivation, ForcesAreMinusTheNumericSpeedDerivativesOfTheDissipationFunction) {
  Fixture f(spec(GetParam(), true));
  const auto& S = f.d.symbols();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  GiNaC::exmap state;
  for (int i = 0; i < S.n; ++i) {
    state[S.coordinates[i]] = numeric(0.3 * U(rng));
    state[S.speeds[i]] = numeric(U(rng));
  }
  const double h = 1e-4;
  double worst = 0, largest = 0;
  for (int r = 0; r < S.n; ++r) {
    GiNaC::exmap plus = state, minus = state;
    const double u = num(state[S.speeds[r]]);
    plus[S.speeds[r]] = numeric(u + h);
    minus[S.speeds[r]] = numeric(u - h);
    const double numeric_force = -(num(f.R_direct.subs(plus)) - num(f.R_direct.subs(minus))) / (2 * h);
    const double derived = num(damping_force(f.d, r).subs(f.values).subs(state));
    worst = std::max(worst, std::abs(derived - numeric_force));
    largest = std::max(largest, std::abs(numeric_force));
    if (r >= S.n - 3) {
      EXPECT_EQ(derived, 0.0) << "rigid speed " << r << ": damping acts on the strains only";
    }
  }
  EXPECT_GT(largest, 0.1);
  EXPECT_LT(worst, 1e-8 * largest);
}

// The derivation's own R is the one from the fields, and its forces' power is -2R exactly (R is
// a quadratic form of the elastic speeds, with no coordinate and no rigid speed in it).
TEST_P(DampingDerivation, PowerOfTheDampingForcesIsMinusTwiceTheDissipationFunction) {
  Fixture f(spec(GetParam(), true));
  const auto& S = f.d.symbols();
  ASSERT_FALSE(f.d.dissipation.is_zero());
  EXPECT_TRUE((f.d.dissipation.subs(f.values) - f.R_direct).expand().is_zero());
  ex power = 0;
  for (int r = 0; r < S.n; ++r) {
    const ex Fd = damping_force(f.d, r);
    power += Fd * S.speeds[r];
    for (const ex& q : S.coordinates) EXPECT_FALSE(Fd.has(q)) << "speed " << r;
    for (const ex& v : {ex(S.v1), ex(S.v2), ex(S.w3)}) EXPECT_FALSE(Fd.has(v)) << "speed " << r;
  }
  EXPECT_TRUE((power + 2 * f.d.dissipation).expand().is_zero()) << (power + 2 * f.d.dissipation).expand();
  // Both parts are there: Kelvin-Voigt on the stretch and bending rows, a dashpot per bending mode.
  EXPECT_TRUE(damping_force(f.d, 0).has(S.eta_KV));
  EXPECT_TRUE(damping_force(f.d, S.n_stretch).has(S.eta_KV));
  EXPECT_TRUE(damping_force(f.d, S.n_stretch + 1).has(S.c2[1]));
  EXPECT_FALSE(damping_force(f.d, 0).has(S.c2[0]));
}

// Without damping's values the damped derivation is the bare one; without the flag no damping
// symbol is emitted (the model carries no more than a scene needs). The two derivations' symbols
// are distinct objects with the same names: both are evaluated at one value per name.
double value_by_name(const ex& e) {
  GiNaC::exmap m;
  for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<symbol>(*it)) {
      const std::string name = ex_to<symbol>(*it).get_name();
      m[*it] = numeric(static_cast<double>(std::hash<std::string>{}(name) % 1000) / 997.0 + 0.1);
    }
  return num(e.subs(m));
}

TEST_P(DampingDerivation, ZeroDampingGivesTheBareModel) {
  fg::Derivation bare(spec(GetParam(), false)), damped(spec(GetParam(), true));
  const auto& S = damped.symbols();
  const GiNaC::exmap zero = no_damping(S);
  for (int r = 0; r < S.n; ++r) {
    EXPECT_NEAR(value_by_name(damped.forcing[r].subs(zero)), value_by_name(bare.forcing[r]), 1e-9) << r;
    for (int s = 0; s < S.n; ++s)
      EXPECT_NEAR(value_by_name(damped.mass[r][s]), value_by_name(bare.mass[r][s]), 1e-9) << r << "," << s;
  }
  EXPECT_TRUE(bare.dissipation.is_zero());
  for (const fg::ParamDesc& p : bare.params().ordered()) EXPECT_NE(p.name, "eta_KV");
  bool has_eta = false, has_c2 = false;
  for (const fg::ParamDesc& p : damped.params().ordered()) {
    has_eta = has_eta || p.name == "eta_KV";
    has_c2 = has_c2 || p.name == "c2_2";
  }
  EXPECT_TRUE(has_eta);
  EXPECT_TRUE(has_c2);
}

INSTANTIATE_TEST_SUITE_P(Variants, DampingDerivation,
                         ::testing::Values(flexkane::Variant::present, flexkane::Variant::present_sym,
                                           flexkane::Variant::classical),
                         [](const auto& info) {
                           return info.param == flexkane::Variant::present       ? std::string("present")
                                  : info.param == flexkane::Variant::present_sym ? std::string("present_sym")
                                                                           : std::string("classical");
                         });

// The field models carry damping when asked (their checks: tests/unit/test_field_damping.cpp):
// its symbols in the forces only then, and a derivation without it is the bare one.
TEST(DampingDerivationFields, FieldModelsCarryDampingOnlyWhenAsked) {
  for (auto v : {flexkane::Variant::consistent, flexkane::Variant::nonlinear}) {
    const fg::FieldSpec with = fg::field_spec(spec(v, true)), without = fg::field_spec(spec(v, false));
    EXPECT_TRUE(with.damping);
    EXPECT_FALSE(without.damping);
    const fg::FieldDerivation d(with), b(without);
    EXPECT_TRUE(d.energy_gradient[3].has(d.eta_KV));
    EXPECT_TRUE(d.active_force[d.spec().n_stretch].has(d.c2[0]));
    EXPECT_TRUE(b.dissipation_density.is_zero());
    for (int j = 0; j < 4; ++j) EXPECT_FALSE(b.energy_gradient[j].has(b.eta_KV));
    // eta_KV = c2 = 0 gives the strain energy's own gradient back.
    GiNaC::exmap zero{{d.eta_KV, 0}};
    for (const symbol& c : d.c2) zero[c] = 0;
    const symbol fields[4] = {d.node.s1, d.node.s2, d.node.w, d.node.w2};
    for (int j = 0; j < 4; ++j)
      EXPECT_TRUE(
          (d.energy_gradient[j].subs(zero) - d.field_derivative(d.strain_energy_density, d.node, fields[j]))
              .expand()
              .is_zero())
          << j;
    // The modal dashpots: -c2_k q2dot_k on row k of the bending coordinates, nothing else.
    const int m = d.spec().n_stretch;
    for (int r = 0; r < d.n(); ++r)
      for (std::size_t k = 0; k < d.c2.size(); ++k)
        EXPECT_TRUE(
            (d.active_force[r].diff(d.c2[k]) - (r == m + int(k) ? ex(-d.q2d[k]) : ex(0))).expand().is_zero())
            << "row " << r << " dashpot " << k;
  }
}

// The emitted kernels of damped sets (made on demand) against GiNaC's evaluation of the derived
// forcing and its Jacobian, at seeded states and parameter values, as KernelsVsGinac does for the
// shipped sets.
class DampedKernelsVsGinac : public ::testing::TestWithParam<flexkane::Variant> {};

TEST_P(DampedKernelsVsGinac, ForcingAndItsJacobianAgreeWithTheDerivation) {
#ifdef FLEXKANE_GEN_EXE
  const flexkane::ModelId m = spec(GetParam(), true, 1, 2);
  flexkane::KernelOptions o;
  o.generator = {FLEXKANE_GEN_EXE};
  const fk_model_info& info = flexkane::find_kernel(m, o);
  fg::Derivation d(m);
  const fg::Symbols& S = d.symbols();
  const int n = info.n;
  ASSERT_EQ(n, S.n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> p(static_cast<std::size_t>(info.n_params));
  GiNaC::exmap values;
  const auto params = d.params().ordered();
  for (int i = 0; i < info.n_params; ++i) {
    p[i] = 0.5 + std::abs(U(rng));
    bool found = false;
    for (const auto& pd : params)
      if (pd.name == info.params[i].name) values[pd.sym] = numeric(p[i]), found = true;
    ASSERT_TRUE(found) << info.params[i].name;
  }
  std::vector<double> q(n), u(n), loads(std::max(1, info.n_loads));
  for (int i = 0; i < n; ++i) {
    q[i] = 0.3 * U(rng);
    u[i] = U(rng);
    values[S.coordinates[i]] = numeric(q[i]);
    values[S.speeds[i]] = numeric(u[i]);
  }
  for (int i = 0; i < info.n_loads; ++i) values[S.loads[i]] = numeric(loads[i] = U(rng));
  std::vector<double> cc(static_cast<std::size_t>(std::max(1, info.n_constants)));
  ASSERT_EQ(info.constants(p.data(), cc.data()), FK_OK);
  std::vector<double> f(n), J(n * 2 * n);
  ASSERT_EQ(info.forcing(0.0, q.data(), u.data(), loads.data(), cc.data(), f.data()), FK_OK);
  ASSERT_EQ(info.forcing_jacobian(0.0, q.data(), u.data(), loads.data(), cc.data(), J.data()), FK_OK);
  auto eval = [&](const ex& e) { return num(e.subs(values)); };
  double worst = 0, damping_part = 0;
  for (int r = 0; r < n; ++r) {
    worst = std::max(worst, std::abs(f[r] - eval(d.forcing[r])) / (1 + std::abs(f[r])));
    damping_part = std::max(damping_part, std::abs(eval(damping_force(d, r))));
    for (int k = 0; k < 2 * n; ++k) {
      const symbol& v = ex_to<symbol>(k < n ? S.coordinates[k] : S.speeds[k - n]);
      worst =
          std::max(worst, std::abs(J[r + n * k] - eval(d.forcing[r].diff(v))) / (1 + std::abs(J[r + n * k])));
    }
  }
  EXPECT_GT(damping_part, 0.1) << "the damping terms are exercised";
  EXPECT_LT(worst, 1e-13) << info.model;
#else
  GTEST_SKIP() << "this build has no generator (FLEXKANE_GEN_EXE undefined)";
#endif
}

INSTANTIATE_TEST_SUITE_P(Variants, DampedKernelsVsGinac,
                         ::testing::Values(flexkane::Variant::present, flexkane::Variant::present_sym,
                                           flexkane::Variant::classical),
                         [](const auto& info) {
                           return info.param == flexkane::Variant::present       ? std::string("present")
                                  : info.param == flexkane::Variant::present_sym ? std::string("present_sym")
                                                                           : std::string("classical");
                         });

}  // namespace
