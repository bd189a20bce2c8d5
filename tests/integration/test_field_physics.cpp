// Whole runs of the field models (consistent, nonlinear; docs/field_models.md) against physics:
// the rigid limit, and exact conservation of energy and both momenta once the loads end.
#include <gtest/gtest.h>

#include <cmath>

#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"
#include "history_checks.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) { return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name); }

const std::vector<std::string> kMethods = {"consistent", "nonlinear"};

class FieldPhysics : public ::testing::TestWithParam<std::string> {};

// docs/reference-values.md "Rigid limit": under a pure torque a free beam turns about its centre of
// mass, theta'' = T / (m L^2 / 12), and the centre does not move; made stiff (EI = 1e8, 1e9 N m^2)
// the deviation scales like the static deflection T L^2 / EI (one bending mode, as for present).
TEST_P(FieldPhysics, RigidLimitUnderTorque) {
  const double T = 10.0, m = 10.0, I = m * 100.0 / 12.0, L = 10.0;
  auto deviation = [&](double EI) {
    Scene s;
    s.file = "stiff_beam";
    s.beam = {1.0, 1e10, EI, L};
    s.method = flexkane::choice_named<flexkane::Method>(GetParam());
    s.stretch = 0;
    s.bending = 1;
    flexkane::Load l;
    l.name = "torque";
    l.kind = flexkane::Load::Kind::torque;
    l.history.kind = flexkane::TimeHistory::Kind::constant;
    l.history.amplitude = T;
    s.loads = {l};
    s.output = {2.0, 0.01};
    s.integrator.rtol = 1e-10;
    s.integrator.atol = 1e-12;
    const RunResult r = flexkane::simulate_modal(s);
    EXPECT_TRUE(r.ok) << r.reason;
    return flexkane_test::deviation_from_rigid_spin(r.history, T, I);
  };
  const auto [th8, pos8] = deviation(1e8);
  const auto [th9, pos9] = deviation(1e9);
  EXPECT_LT(pos8, T * L * L / 1e8);
  EXPECT_LT(th8, T * L / 1e8);
  EXPECT_LT(pos9, pos8 / 5);
  EXPECT_LT(th9, th8 / 5);
}

// Torque-free flight after the loads end (Problem 2 at the paper's load, tip 3.3 m, t > t_f =
// 5 s): the field models are Lagrange's equations of the energies the outputs report, so energy,
// linear momentum (frame N) and angular momentum about O* are constant to the integrator's
// tolerance, not to a truncation (present drifts 0.5 %, 0.9 % and 0.2 % there): the drift is
// below 1e-5 of each quantity at rtol 1e-8 and falls at least tenfold from rtol 1e-6 to 1e-8.
TEST_P(FieldPhysics, EnergyAndMomentaAreConservedAfterTheLoadsEnd) {
  auto drift = [&](double rtol) {
    Scene s = scene("problem2.toml");
    s.method = flexkane::choice_named<flexkane::Method>(GetParam());
    s.output.t_end = 8.0;
    s.integrator.rtol = rtol;
    s.integrator.atol = rtol / 100;
    const RunResult r = flexkane::simulate_modal(s);
    EXPECT_TRUE(r.ok) << r.reason;
    return flexkane_test::drift_of_conserved(r.history, 5.0, true);
  };
  const auto loose = drift(1e-6), tight = drift(1e-8);
  const char* names[] = {"linear momentum n1", "linear momentum n2", "angular momentum", "energy"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(tight[i], 1e-5) << names[i];
    EXPECT_GT(loose[i], 10 * tight[i]) << names[i] << ": drift " << loose[i] << " at rtol 1e-6, " << tight[i]
                                        << " at 1e-8";
  }
}

// The implicit sdirk4 (docs/stepper_choice.md "sdirk4") in torque-free flight (Problem 2 after
// the loads end, nonlinear 2x3, 148 J): an L-stable method damps what it does not resolve, yet
// here energy and both momenta stay constant to the tolerance's order (measured at rtol 1e-6:
// energy within 6.3e-7 J, 4e-9 of it; angular momentum within 7.4e-6 of 100 kg m^2/s), and
// energy does not grow beyond that.
TEST(FieldPhysicsSdirk4, EnergyAndMomentaInFreeFlight) {
  Scene s = scene("problem2.toml");
  s.method = flexkane::Method::nonlinear;
  s.output.t_end = 8.0;
  s.integrator.stepper = flexkane::Stepper::sdirk4;
  s.integrator.rtol = 1e-6;
  s.integrator.atol = 1e-8;
  const RunResult r = flexkane::simulate_modal(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto drift = flexkane_test::drift_of_conserved(r.history, 5.0, true);
  const char* names[] = {"linear momentum n1", "linear momentum n2", "angular momentum", "energy"};
  for (int i = 0; i < 4; ++i) EXPECT_LT(drift[i], 1e-6) << names[i];
  const std::size_t t = r.history.column("t"), k = r.history.column("kinetic_energy"),
                    u = r.history.column("strain_energy");
  double e5 = NAN;
  for (const auto& row : r.history.rows)
    if (row[t] >= 5.0 && std::isnan(e5)) e5 = row[k] + row[u];
  const auto& last = r.history.rows.back();
  EXPECT_LT(last[k] + last[u] - e5, 1e-6 * e5) << "energy grew in free flight";
}

INSTANTIATE_TEST_SUITE_P(FieldModels, FieldPhysics, ::testing::ValuesIn(kMethods),
                         [](const auto& info) { return info.param; });

}  // namespace
