// The condensed (quasi-static) stretch treatment for every modal model, in free flight and under
// a prescribed motion (issue 25 part 3(a), issue 30 item 4; docs/field_models.md "Condensed
// stretch"): condensed and dynamic stretch agree on every paper scene and the spin-up, for the
// field models too, whose condensation used to fail (singular_mass) with a Jacobian that was
// exact only for an affine forcing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) { return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name); }

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

double max_difference(const RunResult& a, const RunResult& b, const std::string& name) {
  const auto x = column(a, name), y = column(b, name);
  EXPECT_EQ(x.size(), y.size()) << name;
  double d = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) d = std::max(d, std::abs(x[i] - y[i]));
  return d;
}

struct Case {
  const char* scene;
  double t_end;      // s: the scene's own
  // m: on the tip deflection, condensed against dynamic (docs/field_models.md), for the field
  // models and for present (whose truncation moves it more on Problem 1 case 1)
  double field_tolerance, present_tolerance;
};

// Measured differences (docs/field_models.md "Condensed stretch"), held at about twice each:
// field models 8.1e-6, 1.3e-5, 3.3e-7, 0.028, 6.0e-5 m; present 1.6e-4, 1.4e-5, 9.8e-6, 0.014,
// 6.0e-5 m.
const Case kCases[] = {
    {"problem1_case1.toml", 15.0, 2e-5, 3.5e-4},
    {"problem1_case2.toml", 15.0, 3e-5, 3e-5},
    {"problem1_case3.toml", 15.0, 1e-6, 2e-5},
    {"problem2.toml", 15.0, 0.06, 0.03},
    {"spinup_kane1987.toml", 20.0, 1.2e-4, 1.2e-4},
};

class CondensedStretch : public ::testing::TestWithParam<std::string> {};

TEST_P(CondensedStretch, AgreesWithTheDynamicStretchOnEveryPaperScene) {
  for (const Case& c : kCases) {
    Scene s = scene(c.scene);
    s.method = flexkane::choice_named<flexkane::Method>(GetParam());
    s.output.t_end = c.t_end;
    s.integrator.stepper = flexkane::Stepper::rk8pd;
    const RunResult dynamic = flexkane::simulate_modal(s);
    s.stretch_treatment = flexkane::StretchTreatment::quasi_static;
    const RunResult condensed = flexkane::simulate_modal(s);
    ASSERT_TRUE(dynamic.ok) << c.scene << ": " << dynamic.reason;
    ASSERT_TRUE(condensed.ok) << c.scene << ": " << condensed.reason;
    EXPECT_EQ(condensed.extra["motion"], s.motion.kind == flexkane::Motion::Kind::prescribed ? "prescribed" : "free");
    const bool field = GetParam() != "present";
    EXPECT_LT(max_difference(dynamic, condensed, "tip_lateral"), field ? c.field_tolerance : c.present_tolerance)
        << c.scene;
    // The field models' kept Newton matrix (whose Jacobians cost 2n forcings): refactorized far
    // less often than the equations are solved (present refactorizes at will: it is cheap).
    if (field) {
      EXPECT_LT(condensed.extra["condensed_factorizations"].get<long>() * 5, condensed.rhs_evals) << c.scene;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, CondensedStretch, ::testing::Values("present", "consistent", "nonlinear"));

// Under a prescribed motion the condensed run is driven, not free (issue 30 item 4: it used to
// integrate free flight, 49 RHS and a tip error equal to the whole deflection): its rigid
// coordinates follow the motion, and the drive's work equals the change of kinetic plus strain
// energy as in the dynamic run.
TEST(CondensedStretchPrescribed, FollowsTheMotionAndBalancesTheDrivesWork) {
  Scene s = scene("spinup_kane1987.toml");
  s.method = flexkane::Method::nonlinear;  // its energies are exact: the balance is the integration's
  s.stretch_treatment = flexkane::StretchTreatment::quasi_static;
  const RunResult r = flexkane::simulate_modal(s);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.extra["motion"], "prescribed");
  EXPECT_GT(r.rhs_evals, 1000);
  const auto t = column(r, "t"), omega = column(r, "omega"), work = column(r, "drive_work");
  const auto kinetic = column(r, "kinetic_energy"), strain = column(r, "strain_energy");
  // Kane's spin-up law: Omega(t) = Omega_s / T_s (t - T_s / (2 pi) sin(2 pi t / T_s)), then Omega_s.
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double w = t[i] < 15 ? 6.0 / 15 * (t[i] - 15 / (2 * M_PI) * std::sin(2 * M_PI * t[i] / 15)) : 6.0;
    ASSERT_NEAR(omega[i], w, 1e-9) << "t " << t[i];
  }
  const double energy = kinetic.back() + strain.back() - kinetic.front() - strain.front();
  EXPECT_GT(energy, 100.0);  // 1/2 I Omega_s^2 = 1/2 (1.2 * 10^3 / 3) 36 = 7 200 J for the rigid beam
  // Measured: 7 203.8 J of work against 7 204.7 J (1.2e-4; the dynamic run 1e-9): the condensed
  // stretch modes carry no kinetic energy of their own.
  EXPECT_NEAR(work.back(), energy, 3e-4 * energy);
}

}  // namespace
