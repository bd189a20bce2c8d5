// Symbolic checks of the tapered beam's terms (issue 27, docs/tapered.md): with --taper the
// properties rho(x), EA(x), EI(x) stand inside the modal integrals (a factor, or inside the tail
// of a swapped double integral). With polynomial mode functions and polynomial profiles GiNaC
// integrates everything exactly, so every named integral can be checked against the integral it
// stands for: the inertia forces against -int rho(x) a_P . v_P,r dx, M against the Hessian of
// T = 1/2 int rho(x) v . v dx, U against 1/2 int EA(x) s'^2 + EI(x) u2''^2 dx, and the uniform
// limit (constant profiles) against the uniform derivation.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernel_abi.h"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

flexkane::ModelId spec(flexkane::Variant v, bool taper) {
  flexkane::ModelId m;
  m.variant = v;
  m.n_stretch = 2;
  m.n_bending = 2;
  m.taper = taper;
  m.loads = {false, false, false};  // gravity alone: the density's one load (point loads hold no integral)
  m.loads.gravity = true;
  return m;
}

// The beam's profiles as polynomials of x on [0, 1]: rho linear (a linear taper), EA linear, EI
// quadratic (E times a linear I: the product of two tables).
struct Profiles {
  std::function<ex(const ex&)> rho, EA, EI;
};
Profiles tapered_profiles() {
  return {[](const ex& x) { return 3 - 2 * x; }, [](const ex& x) { return 5 + x; },
          [](const ex& x) { return (2 - x) * (1 + x / 2); }};
}
Profiles uniform_profiles() {
  return {[](const ex&) { return numeric(3, 2); }, [](const ex&) { return ex(7); }, [](const ex&) { return ex(2); }};
}

struct Polynomials {
  GiNaC::exmap spatial;  // every spatial symbol -> its polynomial in x (inner integrals too), L -> 1
  std::function<ex(int, int, int, const ex&)> factor;  // (field, mode, derivative, at) -> value
};

Polynomials polynomials(const fg::Symbols& S, const Profiles& p) {
  Polynomials out;
  const symbol& x = S.x;
  auto mode = [](int field, int m, const ex& at) { return field == 1 ? pow(at, m) : pow(at, m + 1) - pow(at, m + 2) / 3; };
  out.factor = [=](int field, int m, int d, const ex& at) -> ex {
    if (field == FK_FIELD_RHO) return p.rho(at);
    if (field == FK_FIELD_EA) return p.EA(at);
    if (field == FK_FIELD_EI) return p.EI(at);
    const symbol t("t");
    return mode(field, m, t).diff(t, d).subs(t == at);
  };
  for (std::size_t d = 0; d < S.s.size(); ++d)
    for (int i = 0; i < S.n_stretch; ++i) out.spatial[S.s[d][i]] = out.factor(1, i + 1, static_cast<int>(d), x);
  for (std::size_t d = 0; d < S.b.size(); ++d)
    for (int k = 0; k < S.n_bending; ++k) out.spatial[S.b[d][k]] = out.factor(2, k + 1, static_cast<int>(d), x);
  const symbol xi("xi");
  for (int j = 0; j < S.n_bending; ++j)
    for (int k = j; k < S.n_bending; ++k)
      out.spatial[S.inner[j][k]] =
          GiNaC::integral(xi, 0, x, (out.factor(2, j + 1, 1, xi) * out.factor(2, k + 1, 1, xi)).expand()).eval_integ();
  out.spatial[S.L] = 1;
  return out;
}

// The exact value of every modal integral the derivation named (L = 1): the tail weight
// int_x^1 xi^p prod tail_factors(xi) dxi (or its polynomial (1 - x^(p+1))/(p+1)) times the factors.
GiNaC::exmap parameter_values(const fg::Derivation& d, const Polynomials& p, const Profiles& prof) {
  const auto& S = d.symbols();
  const symbol xi("xi");
  GiNaC::exmap m{{S.L, 1}, {S.rho, prof.rho(0)}, {S.EA, prof.EA(0)}, {S.EI, prof.EI(0)}};
  for (const fg::ParamDesc& q : d.params().ordered()) {
    if (q.kind == fg::ParamDesc::Kind::point_value) {  // at x = L = 1 (the tip outputs)
      const auto& f = q.factors.front();
      m[q.sym] = p.factor(f.field, f.mode, f.derivative, d.params().property(q.location).subs(GiNaC::exmap{{S.L, 1}}));
    }
    if (q.kind != fg::ParamDesc::Kind::integral) continue;
    ex w;
    if (q.weight.kind == fg::Weight::Kind::power_of_x) {
      w = pow(S.x, q.weight.power);
    } else {
      ex tail = pow(xi, q.weight.power);
      for (const auto& f : q.weight.tail_factors) tail *= p.factor(f.field, f.mode, f.derivative, xi);
      w = GiNaC::integral(xi, S.x, 1, tail.expand()).eval_integ();
    }
    for (const auto& f : q.factors) w *= p.factor(f.field, f.mode, f.derivative, S.x);
    m[q.sym] = GiNaC::integral(S.x, 0, 1, w.expand()).eval_integ();
  }
  return m;
}

// Every elastic coordinate and speed scaled by eps: the degree of a term is its power of eps.
GiNaC::exmap grading(const fg::Symbols& S, const symbol& eps) {
  GiNaC::exmap graded;
  for (int i = 0; i < S.n - 3; ++i) {
    graded[S.coordinates[i]] = eps * S.coordinates[i];
    graded[S.speeds[i]] = eps * S.speeds[i];
    graded[S.accelerations[i]] = eps * S.accelerations[i];
  }
  return graded;
}
ex upto(const ex& e, const GiNaC::exmap& graded, const symbol& eps, int degree) {
  const ex g = e.subs(graded).expand();
  ex r = 0;
  for (int k = 0; k <= degree; ++k) r += g.coeff(eps, k);
  return r.expand();
}

class TaperedDerivation : public ::testing::TestWithParam<flexkane::Variant> {};

// F*_r = -int rho(x) a_P . v_P,r dx, to degree 1 (Eq. 19 with the density inside), and the
// gravity forces int rho(x) g . v_P,r dx: every named integral against GiNaC's exact integral of
// the integrand it stands for (the swapped inner integrals of Eq. 10 included).
TEST_P(TaperedDerivation, InertiaAndGravityForcesAreTheirIntegralsWithTheDensityInside) {
  fg::Derivation d(spec(GetParam(), true));
  const auto& S = d.symbols();
  const Profiles prof = tapered_profiles();
  const Polynomials p = polynomials(S, prof);
  const GiNaC::exmap values = parameter_values(d, p, prof);
  const symbol eps("eps");
  const GiNaC::exmap graded = grading(S, eps);
  auto over_beam = [&](const ex& e) {
    return GiNaC::integral(S.x, 0, 1, (prof.rho(S.x) * e.subs(p.spatial)).expand()).eval_integ();
  };
  const ex g1 = S.gx * cos(S.theta) + S.gy * sin(S.theta), g2 = -S.gx * sin(S.theta) + S.gy * cos(S.theta);
  const GiNaC::exmap no_gravity{{S.gx, 0}, {S.gy, 0}};
  for (int r = 0; r < S.n; ++r) {
    const ex derived = d.generalized_inertia_force[r].subs(values).subs(GiNaC::exmap{{S.L, 1}});
    const ex direct = -over_beam(fg::dot(d.acceleration, d.partial_velocity[r], 1).upto(1));
    const ex diff = upto(derived - direct, graded, eps, 1);
    EXPECT_TRUE(diff.is_zero()) << "speed " << r << ": F*_r + int rho a . v_r = " << diff;
    const ex F = d.generalized_active_force[r];
    const ex gravity = (F - F.subs(no_gravity)).subs(values).subs(GiNaC::exmap{{S.L, 1}});
    const ex gdirect = over_beam(g1 * d.partial_velocity[r].a1.upto(1) + g2 * d.partial_velocity[r].a2.upto(1));
    EXPECT_TRUE(upto(gravity - gdirect, graded, eps, 1).is_zero()) << "speed " << r << ": gravity";
  }
}

// M is the Hessian of T = 1/2 int rho(x) v . v dx in the speeds, truncated as the variant keeps it
// (DerivationTest.MassMatrixIsTheHessianOfTheKineticEnergy, with the density inside).
TEST_P(TaperedDerivation, MassMatrixIsTheHessianOfTheKineticEnergyWithTheDensityInside) {
  fg::Derivation d(spec(GetParam(), true));
  const auto& S = d.symbols();
  const Profiles prof = tapered_profiles();
  const Polynomials p = polynomials(S, prof);
  const GiNaC::exmap values = parameter_values(d, p, prof);
  const symbol eps("eps");
  GiNaC::exmap graded;
  for (int i = 0; i < S.n - 3; ++i) {
    graded[S.coordinates[i]] = eps * S.coordinates[i];
    graded[S.speeds[i]] = eps * S.speeds[i];
  }
  // The velocity to degree 2 squared in full: its degree-3 part holds the q * qdot products that
  // the first-order Gram matrix of present-sym keeps.
  const ex v1 = d.velocity.a1.upto(2), v2 = d.velocity.a2.upto(2);
  const ex vv = (v1 * v1 + v2 * v2).subs(graded).expand();
  std::vector<ex> K(4);
  for (int k = 0; k <= 3; ++k)
    K[k] = GiNaC::integral(S.x, 0, 1, (prof.rho(S.x) / 2 * vv.coeff(eps, k).subs(p.spatial)).expand()).eval_integ();
  const bool sym = GetParam() == flexkane::Variant::present_sym;
  for (int r = 0; r < S.n; ++r)
    for (int s = 0; s < S.n; ++s) {
      const int er = r < S.n - 3 ? 1 : 0, es = s < S.n - 3 ? 1 : 0;
      const int keep = sym ? 1 : 1 - es;
      ex hessian = 0;
      for (int k = er + es; k <= std::min(3, keep + er + es); ++k)
        hessian += K[k].diff(ex_to<symbol>(S.speeds[r])).diff(ex_to<symbol>(S.speeds[s]));
      const ex diff = (d.mass[r][s].subs(values).subs(GiNaC::exmap{{S.L, 1}}) - hessian).expand();
      EXPECT_TRUE(diff.is_zero()) << "M(" << r << "," << s << ") - d2T/du_r du_s = " << diff;
    }
  // The outputs' kinetic energy is T itself, to degree 2.
  const ex T = (K[0] + K[1] + K[2]).subs(GiNaC::exmap{{eps, 1}});
  const ex kinetic = d.outputs[5].subs(values).subs(GiNaC::exmap{{S.L, 1}});
  EXPECT_TRUE(upto(kinetic - T, graded, eps, 2).is_zero());
}

// U = 1/2 int EA(x) s'^2 + EI(x) u2''^2 dx exactly (Eq. 25 with the stiffnesses inside), so the
// elastic forces -dU/dq are its gradient.
TEST_P(TaperedDerivation, StrainEnergyHasTheStiffnessesInside) {
  fg::Derivation d(spec(GetParam(), true));
  const auto& S = d.symbols();
  const Profiles prof = tapered_profiles();
  const Polynomials p = polynomials(S, prof);
  const GiNaC::exmap values = parameter_values(d, p, prof);
  ex s = 0, u = 0;
  for (int i = 0; i < S.n_stretch; ++i) s += p.factor(1, i + 1, 1, S.x) * S.q1[i];
  for (int k = 0; k < S.n_bending; ++k) u += p.factor(2, k + 1, 2, S.x) * S.q2[k];
  const ex U = GiNaC::integral(S.x, 0, 1, ((prof.EA(S.x) * s * s + prof.EI(S.x) * u * u) / 2).expand()).eval_integ();
  const ex derived = d.strain_energy.subs(values).subs(GiNaC::exmap{{S.L, 1}});
  EXPECT_TRUE((derived - U).expand().is_zero()) << (derived - U).expand();
  // No property symbol is left in the tapered equations: the profiles are all inside.
  for (int r = 0; r < S.n; ++r) {
    EXPECT_FALSE(d.forcing[r].has(S.rho) || d.forcing[r].has(S.EA) || d.forcing[r].has(S.EI)) << "row " << r;
    for (int c = 0; c < S.n; ++c) EXPECT_FALSE(d.mass[r][c].has(S.rho)) << r << "," << c;
  }
}

// Constant profiles: the tapered derivation's M and f equal the uniform derivation's exactly.
TEST_P(TaperedDerivation, ConstantProfilesGiveTheUniformEquations) {
  fg::Derivation t(spec(GetParam(), true)), u(spec(GetParam(), false));
  const Profiles prof = uniform_profiles();
  const Polynomials pt = polynomials(t.symbols(), prof), pu = polynomials(u.symbols(), prof);
  const GiNaC::exmap vt = parameter_values(t, pt, prof), vu = parameter_values(u, pu, prof);
  const GiNaC::exmap L1{{t.symbols().L, 1}};
  const auto& S = t.symbols();
  // The two derivations' symbols are distinct objects of the same names: u's renamed to t's.
  GiNaC::exmap rename{{u.symbols().gx, S.gx}, {u.symbols().gy, S.gy}};
  for (int i = 0; i < S.n; ++i) {
    rename[u.symbols().coordinates[i]] = S.coordinates[i];
    rename[u.symbols().speeds[i]] = S.speeds[i];
    rename[u.symbols().accelerations[i]] = S.accelerations[i];
  }
  auto uniform = [&](const ex& e) { return e.subs(vu).subs(GiNaC::exmap{{u.symbols().L, 1}}).subs(rename); };
  for (int r = 0; r < S.n; ++r) {
    const ex df = (t.forcing[r].subs(vt).subs(L1) - uniform(u.forcing[r])).expand();
    EXPECT_TRUE(df.is_zero()) << "f_" << r << ": " << df;
    for (int c = 0; c < S.n; ++c) {
      const ex dm = (t.mass[r][c].subs(vt).subs(L1) - uniform(u.mass[r][c])).expand();
      EXPECT_TRUE(dm.is_zero()) << "M(" << r << "," << c << "): " << dm;
    }
  }
  for (std::size_t k = 0; k < t.outputs.size(); ++k)
    EXPECT_TRUE((t.outputs[k].subs(vt).subs(L1) - uniform(u.outputs[k])).expand().is_zero()) << "output " << k;
}

INSTANTIATE_TEST_SUITE_P(Variants, TaperedDerivation,
                         ::testing::Values(flexkane::Variant::present, flexkane::Variant::present_sym, flexkane::Variant::classical),
                         [](const auto& info) {
                           std::string n = flexkane::variant_name(info.param);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// The field models carry a tapered beam at their quadrature nodes (tests/integration/
// test_field_taper.cpp): asked for one, the spec says so; the modal forms (measurements) refuse it.
TEST(TaperedDerivation, FieldModelsCarryATaperedBeamAtTheirNodes) {
  for (auto v : {flexkane::Variant::consistent, flexkane::Variant::nonlinear}) {
    flexkane::ModelId m = spec(v, true);
    m.loads.gravity = false;
    EXPECT_TRUE(fg::field_spec(m).taper);
    m.taper = false;
    EXPECT_FALSE(fg::field_spec(m).taper);
  }
}

}  // namespace
