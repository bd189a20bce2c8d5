// Whole runs with the generalized-alpha stepper (docs/stepper_choice.md "generalized-alpha") on
// the paper's scenes: agreement with rk8pd at a tight tolerance (Problem 1 case 2, nonlinear 2x3,
// at small fixed steps, with the error falling like h^2 and the Jacobian evaluated far less often
// than the steps), energy and momenta in free flight after the loads end (Problem 2), and the
// order under a prescribed motion (the spin-up of Kane et al. 1987).
#include <gtest/gtest.h>

#include <cmath>

#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"
#include "history_checks.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) {
  return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name);
}

RunResult alpha_run(Scene s, double h, double rho) {
  s.integrator.stepper = flexkane::Stepper::generalized_alpha;
  s.integrator.step = h;
  s.integrator.rho_infinity = rho;
  return flexkane::simulate_modal(s);
}

// Problem 1 case 2 (docs/spec.md), nonlinear 2x3 with dynamic stretch modes (760 and 2 280 rad/s,
// stepped over): at fixed steps of 4 and 1 ms the tip deflection differs from rk8pd at rtol
// 1e-10 by an amount that falls at least 6-fold (measured 9.7: 6.0e-5 and 6.2e-6 m, peak tip
// 0.69 m), and the modified Newton evaluates the Jacobian in fewer than 1 % of the steps.
TEST(GeneralizedAlphaRuns, AgreesWithRk8pdOnProblem1Case2) {
  Scene s = scene("problem1_case2.toml");
  s.method = flexkane::Method::nonlinear;
  s.stretch = 2;
  s.bending = 3;
  Scene tight = s;
  tight.integrator.stepper = flexkane::Stepper::rk8pd;
  tight.integrator.rtol = 1e-10;
  tight.integrator.atol = 1e-12;
  const RunResult ref = flexkane::simulate_modal(tight);
  ASSERT_TRUE(ref.ok) << ref.reason;
  std::vector<double> d;
  for (double h : {4e-3, 1e-3}) {
    const RunResult r = alpha_run(s, h, 0.8);
    ASSERT_TRUE(r.ok) << r.reason;
    d.push_back(flexkane::compare_runs(r, ref).tip_max);
    EXPECT_LT(r.extra["jacobian_evals"].get<long>(), r.steps / 100) << "h = " << h;
    EXPECT_EQ(r.extra["stepper"], "generalized-alpha");
  }
  EXPECT_LT(d[1], 2e-5);  // m
  EXPECT_LT(d[1], d[0] / 6) << "the difference did not fall with h: " << d[0] << ", " << d[1];
}

// Torque-free flight after the loads end (Problem 2, t = 5-8 s, nonlinear 2x3, 148 J). The
// Lie-group update conserves neither momentum nor the energy exactly: their drifts are the
// scheme's truncation, falling like h^2 (measured 4.0 times from 2 to 1 ms), below 1e-4 of each
// at 1 ms (angular momentum 1.4e-4 of 105 kg m^2/s, energy 1.7e-6 J). rho_infinity = 1 keeps the
// energy to 1e-8 at the end; rho_infinity = 0.5 damps, the energy at the end is below its start.
TEST(GeneralizedAlphaRuns, EnergyAndMomentaInFreeFlight) {
  Scene s = scene("problem2.toml");
  s.method = flexkane::Method::nonlinear;
  s.output.t_end = 8.0;
  const char* names[] = {"linear momentum n1", "linear momentum n2", "angular momentum", "energy"};
  for (double rho : {0.5, 1.0}) {
    std::vector<std::vector<double>> drifts;
    double change = 0, e5 = NAN;
    for (double h : {2e-3, 1e-3}) {
      const RunResult r = alpha_run(s, h, rho);
      ASSERT_TRUE(r.ok) << r.reason;
      drifts.push_back(flexkane_test::drift_of_conserved(r.history, 5.0, true));
      const std::size_t t = r.history.column("t"), k = r.history.column("kinetic_energy"),
                        u = r.history.column("strain_energy");
      e5 = NAN;
      for (const auto& row : r.history.rows)
        if (row[t] >= 5.0 && std::isnan(e5)) e5 = row[k] + row[u];
      change = r.history.rows.back()[k] + r.history.rows.back()[u] - e5;
    }
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT(drifts[1][i], 1e-4) << names[i] << ", rho_infinity " << rho;
      EXPECT_LT(drifts[1][i], drifts[0][i] / 3) << names[i] << ", rho_infinity " << rho << ": not O(h^2)";
    }
    if (rho == 1.0) {
      EXPECT_LT(std::abs(change), 1e-8 * e5) << "energy at rho_infinity = 1";
    } else {
      EXPECT_LT(change, 0.0) << "energy at rho_infinity = " << rho << " grew";
    }
  }
}

// The largest difference of a history column between two runs sampled at the same times.
double column_difference(const RunResult& a, const RunResult& b, const std::string& name) {
  const std::size_t i = a.history.column(name), j = b.history.column(name);
  EXPECT_EQ(a.history.rows.size(), b.history.rows.size()) << name;
  double d = 0;
  for (std::size_t k = 0; k < std::min(a.history.rows.size(), b.history.rows.size()); ++k)
    d = std::max(d, std::abs(a.history.rows[k][i] - b.history.rows[k][j]));
  return d;
}

// The spin-up of Kane et al. 1987 (scenes/spinup_kane1987.toml: prescribed hub angle, present
// 2x3): under a prescribed motion the stepper integrates the elastic rows, the rigid motion
// entering the forcing at t_{n+1}, and the drive's work as a trapezoidal quadrature. With the
// stretch modes dynamic (PrescribedSystem) and condensed (CondensedStretch), the tip deflection
// and the drive's work differ from rk8pd at rtol 1e-10 by amounts that fall like h^2 from 4 to
// 2 ms (measured 4.0 times: tip 7.3e-6 and 1.8e-6 m of a 0.57 m peak, work 6.7e-3 and 1.7e-3 J of
// 7 203 J).
TEST(GeneralizedAlphaRuns, OrderTwoOnTheSpinUpUnderAPrescribedMotion) {
  for (auto treatment : {flexkane::StretchTreatment::dynamic, flexkane::StretchTreatment::quasi_static}) {
    Scene s = scene("spinup_kane1987.toml");
    s.stretch_treatment = treatment;
    Scene tight = s;
    tight.integrator.stepper = flexkane::Stepper::rk8pd;
    tight.integrator.rtol = 1e-10;
    tight.integrator.atol = 1e-12;
    const RunResult ref = flexkane::simulate_modal(tight);
    ASSERT_TRUE(ref.ok) << ref.reason;
    std::vector<double> tip, work;
    for (double h : {4e-3, 2e-3}) {
      Scene a = s;
      a.integrator.rtol = 1e-6;  // the sweep's Newton tolerance
      a.integrator.atol = 1e-8;
      const RunResult r = alpha_run(a, h, 0.8);
      ASSERT_TRUE(r.ok) << r.reason;
      EXPECT_EQ(r.extra["stepper"], "generalized-alpha");
      tip.push_back(flexkane::compare_runs(r, ref).tip_max);
      work.push_back(column_difference(r, ref, "drive_work"));
    }
    const std::string what = "stretch " + flexkane::to_string(treatment);
    EXPECT_LT(tip[1], 1e-5) << what;  // m
    EXPECT_LT(tip[1], tip[0] / 3.5) << what << ": tip " << tip[0] << ", " << tip[1];
    EXPECT_LT(work[1], 1e-2) << what;  // J
    EXPECT_LT(work[1], work[0] / 3.5) << what << ": work " << work[0] << ", " << work[1];
  }
}

// A run that fails at a fixed step (docs/stepper_choice.md "generalized-alpha"; docs/cli.md "Bad
// input": a failed run says why and when): the steady spin-up at 0.3 s steps with rho_infinity = 0
// diverges (measured: the tip past the beam's length at t = 15.18 s), and the reason names the
// fixed step as the likely cause and what to change; the samples before it are kept.
TEST(GeneralizedAlphaRuns, AFailureAtAFixedStepSaysWhatToChange) {
  const RunResult r = alpha_run(scene("spin_hub_steady.toml"), 0.3, 0.0);
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.reason.find(" at t = "), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("generalized-alpha at a fixed step of 0.3 s"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("expected a smaller integrator.step, or 0"), std::string::npos) << r.reason;
  EXPECT_GT(r.history.rows.size(), 1u);
}

}  // namespace
