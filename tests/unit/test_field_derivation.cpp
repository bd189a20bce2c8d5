// Symbolic checks of the field models' pointwise derivation (generator level): the consistent
// model (Eq. 10 kinematics, exact inertia, strain energy to degree 4) and the nonlinear one
// (exact foreshortening, exact measures). Each against another side: the degree-4 density
// written out in docs/field_models.md, known limits (an inextensible field, the rigid section
// angle), finite differences, and the explicit mode sums behind the field values.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flexkane/generator/field_emit.hpp"
#include "flexkane/generator/field_model.hpp"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

fg::FieldSpec consistent(int s = 2, int b = 3) {
  fg::FieldSpec f;
  f.n_stretch = s;
  f.n_bending = b;
  return f;
}
fg::FieldSpec nonlinear(int s = 2, int b = 3) {
  fg::FieldSpec f = consistent(s, b);
  f.foreshortening = fg::Foreshortening::exact;
  f.strain = fg::StrainMeasure::exact;
  return f;
}

double eval(const ex& e, const GiNaC::exmap& m) {
  const ex v = GiNaC::evalf(e.subs(m).subs(m));
  if (!GiNaC::is_a<numeric>(v)) {
    ADD_FAILURE() << "not numeric: " << v;
    return 0;
  }
  return ex_to<numeric>(v).to_double();
}

// Field values at the node plus the auxiliary symbols' values (aux after the fields).
GiNaC::exmap field_point(const fg::FieldDerivation& d, double s1, double s2, double w, double w2) {
  const auto& p = d.node;
  GiNaC::exmap m{{p.s1, s1}, {p.s2, s2}, {p.w, w}, {p.w2, w2}, {d.EA, 3.0}, {d.EI, 0.7}};
  for (const auto& [k, v] : d.auxiliary_values(p)) m[k] = v.subs(m);
  return m;
}

TEST(GaussLegendre, IntegratesPolynomialsOfDegree2nMinus1Exactly) {
  for (int n : {1, 2, 5, 12, 16, 44, 84}) {
    const auto& r = fg::gauss_legendre(n);
    ASSERT_EQ(static_cast<int>(r.node.size()), n);
    for (int k = 0; k <= 2 * n - 1; k += std::max(1, (2 * n - 1) / 7)) {
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += r.weight[i] * std::pow(r.node[i], k);
      EXPECT_NEAR(sum, 1.0 / (k + 1), 4e-16 * n) << "order " << n << " degree " << k;
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(r.weight[i], 0);
      if (i) {
        EXPECT_LT(r.node[i - 1], r.node[i]);
      }
      EXPECT_NEAR(r.node[i] + r.node[n - 1 - i], 1.0, 1e-16);  // symmetric about 1/2
    }
  }
}

// docs/field_models.md, "The consistent model's strain energy": the exact planar measures of
// the Eq. 10 field expanded to degree 4 (the density an independent prototype used).
TEST(ConsistentModel, StrainEnergyDensityIsTheDegree4ExpansionOfTheDocs) {
  fg::FieldDerivation d(consistent());
  const auto& p = d.node;
  const ex s1 = p.s1, s2 = p.s2, w = p.w, w2 = p.w2;
  const ex documented =
      d.EA * (s1 * s1 / 2 - s1 * s1 * w * w / 2) +
      d.EI * (w2 * w2 / 2 + w * w * w2 * w2 / 2 - s1 * w2 * w2 - s2 * w * w2 + ex(3) / 2 * s1 * s1 * w2 * w2 +
              3 * s1 * s2 * w * w2 + s2 * s2 * w * w / 2);
  EXPECT_TRUE((d.strain_energy_density - documented).expand().is_zero())
      << "difference: " << (d.strain_energy_density - documented).expand();
}

// For an inextensible bending field (s = 0) Eq. 10 gives kappa = u2''(1 + u2'^2/2) + O(q^5)
// (docs/spec.md, the consistent model): the density is EI u2''^2 (1 + u2'^2) / 2 to degree 4.
TEST(ConsistentModel, BendingOnlyDensityIsCurvatureToDegree4) {
  fg::FieldDerivation d(consistent());
  const auto& p = d.node;
  const ex bending = d.strain_energy_density.subs(GiNaC::exmap{{p.s1, 0}, {p.s2, 0}}).expand();
  EXPECT_TRUE((bending - d.EI / 2 * p.w2 * p.w2 * (1 + p.w * p.w)).expand().is_zero()) << bending;
}

// The exact law keeps |r'| = 1 for a bending field without stretch: no axial strain at all,
// and kappa = u2'' / sqrt(1 - u2'^2) = d(asin u2')/dx, the rate of the section angle.
TEST(NonlinearModel, InextensibleFieldHasNoAxialStrainAndTheExactCurvature) {
  fg::FieldDerivation d(nonlinear());
  for (double w : {0.1, 0.5, 0.9}) {
    const double w2 = 0.37;
    const auto m = field_point(d, 0, 0, w, w2);
    EXPECT_NEAR(eval(d.node.nr, m), 1.0, 1e-15) << w;
    const double kappa = w2 / std::sqrt(1 - w * w);
    EXPECT_NEAR(eval(d.strain_energy_density, m), 0.7 / 2 * kappa * kappa, 1e-14) << w;
  }
}

// The gradient of the density (through the auxiliary symbols) against central differences of
// the density itself, at random field values, for both models.
TEST(FieldModels, EnergyGradientMatchesFiniteDifferences) {
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> U(-0.4, 0.4);
  for (const auto& spec : {consistent(), nonlinear()}) {
    fg::FieldDerivation d(spec);
    const auto& p = d.node;
    const symbol fields[4] = {p.s1, p.s2, p.w, p.w2};
    for (int trial = 0; trial < 5; ++trial) {
      double v[4];
      for (double& x : v) x = U(rng);
      for (int j = 0; j < 4; ++j) {
        const double h = 1e-6;
        double vp[4], vm[4];
        std::copy(v, v + 4, vp);
        std::copy(v, v + 4, vm);
        vp[j] += h;
        vm[j] -= h;
        const double fd = (eval(d.strain_energy_density, field_point(d, vp[0], vp[1], vp[2], vp[3])) -
                           eval(d.strain_energy_density, field_point(d, vm[0], vm[1], vm[2], vm[3]))) /
                          (2 * h);
        const double an = eval(d.energy_gradient[j], field_point(d, v[0], v[1], v[2], v[3]));
        EXPECT_NEAR(an, fd, 1e-8 * (1 + std::abs(fd))) << "field " << j << " trial " << trial << " seed 7";
      }
    }
    (void)fields;
  }
}

// The torque acts on the cross section at dT; its angle psi to a1 satisfies tan psi = u2'/(1+u1').
// Nonlinear: the slopes are those of the exact atan2 (finite differences), and with s = 0 the
// angle is asin(u2'), d psi/d u2' = 1/sqrt(1 - u2'^2). Consistent: the degree-4 angle's slopes
// differ from the exact ones by O(q^4) (halving the amplitude divides the gap by ~16).
TEST(FieldModels, CrossSectionAngleSlopes) {
  {
    fg::FieldDerivation d(nonlinear());
    const auto& p = d.torque_point;
    auto at = [&](double s1, double w) {
      GiNaC::exmap m{{p.s1, s1}, {p.w, w}};
      for (const auto& [k, v] : d.auxiliary_values(p)) m[k] = v.subs(m);
      return m;
    };
    auto psi = [&](double s1, double w) { return std::atan2(w, s1 + std::sqrt(1 - w * w)); };
    for (auto [s1, w] : {std::pair{0.0, 0.6}, {0.01, -0.3}, {-0.02, 0.8}}) {
      const double h = 1e-6;
      EXPECT_NEAR(eval(d.cross_section_angle_slope[0], at(s1, w)), (psi(s1 + h, w) - psi(s1 - h, w)) / (2 * h), 1e-8);
      EXPECT_NEAR(eval(d.cross_section_angle_slope[1], at(s1, w)), (psi(s1, w + h) - psi(s1, w - h)) / (2 * h), 1e-8);
    }
    EXPECT_NEAR(eval(d.cross_section_angle_slope[1], at(0, 0.6)), 1 / std::sqrt(1 - 0.36), 1e-14);
  }
  {
    fg::FieldDerivation d(consistent());
    const auto& p = d.torque_point;
    // Exact angle of the Eq. 10 field: r' = (1 + s' - w^2/2, w).
    auto psi = [](double s1, double w) { return std::atan2(w, 1 + s1 - w * w / 2); };
    auto gap = [&](double a) {
      const double s1 = 0.3 * a, w = a, h = 1e-7;
      GiNaC::exmap m{{p.s1, s1}, {p.w, w}};
      const double e0 = eval(d.cross_section_angle_slope[0], m) - (psi(s1 + h, w) - psi(s1 - h, w)) / (2 * h);
      const double e1 = eval(d.cross_section_angle_slope[1], m) - (psi(s1, w + h) - psi(s1, w - h)) / (2 * h);
      return std::hypot(e0, e1);
    };
    const double ratio = gap(0.1) / gap(0.05);
    EXPECT_GT(ratio, 12);
    EXPECT_LT(ratio, 20);
    EXPECT_LT(gap(0.05), 1e-4);
  }
}

// The partial velocities, derived through the field symbols' chain rule, against the velocity
// written with explicit mode sums and differentiated by GiNaC directly.
TEST(FieldModels, PartialVelocitiesMatchTheExplicitModeSums) {
  for (const auto& spec : {consistent(2, 3), nonlinear(1, 2)}) {
    fg::FieldDerivation d(spec);
    const auto& p = d.node;
    const int m = spec.n_stretch, nb = spec.n_bending;
    ex sd = 0, u2d = 0, wd = 0, Fd = 0;
    for (int i = 0; i < m; ++i) sd += p.phi1[0][i] * d.q1d[i];
    for (int k = 0; k < nb; ++k) {
      u2d += p.phi2[0][k] * d.q2d[k];
      wd += p.phi2[1][k] * d.q2d[k];
      Fd += p.Fk[k] * d.q2d[k];
    }
    GiNaC::exmap sums{{p.sd, sd}, {p.u2d, u2d}, {p.wd, wd}, {p.Fd, Fd}};
    for (int c = 0; c < 2; ++c) {
      const ex v = (c == 0 ? d.velocity_a1 : d.velocity_a2).subs(sums);
      for (int r = 0; r < d.n(); ++r) {
        const ex direct = v.diff(ex_to<symbol>(d.speeds[r]));
        const ex derived = (c == 0 ? d.partial_velocity_a1 : d.partial_velocity_a2)[r];
        EXPECT_TRUE((direct - derived).expand().is_zero()) << "speed " << r << " component a" << c + 1;
      }
      // The velocity is linear in the speeds: v = sum_r u_r v_r (no velocity without speeds).
      ex rebuilt = 0;
      for (int r = 0; r < d.n(); ++r) rebuilt += d.speeds[r] * (c == 0 ? d.partial_velocity_a1 : d.partial_velocity_a2)[r];
      EXPECT_TRUE((rebuilt.subs(sums) - v).expand().is_zero()) << "component a" << c + 1;
    }
  }
}

// The mass density is rho v_r . v_s: symmetric, and at q = 0 it keeps only the rigid and the
// mode-function parts (the rest value carries no F, F_k, s or u2).
TEST(FieldModels, MassDensityIsSymmetricAndItsRestValueIsFreeOfTheDeformation) {
  fg::FieldDerivation d(consistent());
  const auto& p = d.node;
  for (int r = 0; r < d.n(); ++r)
    for (int s = 0; s < d.n(); ++s) {
      EXPECT_TRUE((d.mass_density[r][s] - d.mass_density[s][r]).expand().is_zero());
      for (const ex& e : {ex(p.s), ex(p.u2), ex(p.F)}) EXPECT_FALSE(d.mass_density_at_rest[r][s].has(e));
      for (const auto& f : p.Fk) EXPECT_FALSE(d.mass_density_at_rest[r][s].has(f));
    }
  // The w3-w3 entry is rho |r_OP|^2 = rho ((x + u1)^2 + u2^2): the rotary inertia of the point.
  const ex j = d.mass_density[d.n() - 1][d.n() - 1];
  EXPECT_TRUE((j - d.rho * (GiNaC::pow(p.x + p.s - p.F, 2) + p.u2 * p.u2)).expand().is_zero()) << j;
}

// The measurement variations of flexkane-gen (--foreshortening series, --quadrature; issue 17,
// docs/field_models.md): the shipped model keeps its identity's hash and header; a variation says
// what it is in the header and has a hash of its own, so no cache or registry takes it for the
// model itself.
TEST(FieldModels, MeasurementVariationsAreNamedAndHashedApart) {
  flexkane::ModelId id;
  id.variant = flexkane::Variant::nonlinear;
  id.n_stretch = 1;
  id.n_bending = 2;
  const fg::EmittedKernelSet standard = fg::emit_field_kernel_set(id);
  EXPECT_NE(standard.text.find("Model hash " + id.hash()), std::string::npos);
  EXPECT_EQ(standard.text.find("measurement variation"), std::string::npos);
  EXPECT_NE(standard.text.find("std::sqrt(cw)"), std::string::npos);
  fg::FieldSpec series = fg::field_spec(id);
  series.foreshortening = fg::Foreshortening::series;
  const fg::EmittedKernelSet s = fg::emit_field_kernel_set(id, series);
  EXPECT_NE(s.text.find("measurement variation: foreshortening=series"), std::string::npos);
  EXPECT_EQ(s.text.find("Model hash " + id.hash()), std::string::npos);
  EXPECT_EQ(s.text.find("std::sqrt(cw)"), std::string::npos);  // no domain limit without the root
  // Its own name (symbols and file), so that it never binds to or passes for the shipped set.
  EXPECT_EQ(standard.file_name, "fk_nonlinear_1x2.cpp");
  EXPECT_EQ(s.file_name.rfind("fk_nonlinear_1x2_v", 0), 0u) << s.file_name;
  EXPECT_NE(s.text.find("fk_" + s.file_name.substr(3, s.file_name.size() - 7) + "_info"), std::string::npos);
  EXPECT_EQ(s.text.find("fk_nonlinear_1x2_info"), std::string::npos);
  fg::FieldSpec finer = fg::field_spec(id);
  finer.outer_order = 40;
  const fg::EmittedKernelSet f = fg::emit_field_kernel_set(id, finer);
  EXPECT_NE(f.text.find("quadrature: 40 outer Gauss nodes"), std::string::npos);
  EXPECT_EQ(f.text.find("Model hash " + id.hash()), std::string::npos);
}

}  // namespace
