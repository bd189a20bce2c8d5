// Whole runs of the systems issue 27 adds (docs/systems.md): a pinned root with its torsional
// spring and damper, gravity, a tip body. Against physics -- conservation of energy (gravity and
// the spring included) and of angular momentum about the pin, the damper's dissipation, the
// rigid pendulum's period, the cantilever with a tip mass's frequency equation -- and against the
// FE reference.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double max_deviation(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x - v.front()));
  return m;
}

// A pendulum pinned at O = (0, 0): a beam of 1 m, 1 kg/m, released at rest at angle theta0. Its
// gravity and tip body are always there (g = 0, a massless tip where a test wants none), so that
// the tests share a few kernel sets made on demand.
Scene pendulum(const std::string& method, double EI, double theta0, double tip_mass, bool gravity = true) {
  Scene s;
  s.file = "pendulum";
  s.beam = {1.0, 1e7, EI, 1.0};  // rho kg/m, EA N, EI N m^2, L m
  s.beam.I_over_S = EI / 1e7;
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = 1;
  s.bending = 3;
  s.root.kind = flexkane::Root::Kind::pinned;
  s.initial.theta = theta0;
  s.gravity = {true, 0.0, gravity ? -9.81 : 0.0};
  s.tip = {true, tip_mass, 0.0, 0.0};
  s.output = {2.0, 0.002};
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-12;
  s.fe.elements = 16;
  s.fe.time_step = 2e-4;
  return s;
}

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

// Times where x rises through zero, by linear interpolation between samples.
std::vector<double> upward_crossings(const std::vector<double>& t, const std::vector<double>& x) {
  std::vector<double> c;
  for (std::size_t i = 1; i < x.size(); ++i)
    if (x[i - 1] < 0 && x[i] >= 0)
      c.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]));
  return c;
}

class PinnedModal : public ::testing::TestWithParam<std::string> {};

// Without loads and damping the pinned pendulum conserves its energy, gravity's potential and
// the tip mass included (kinetic + strain + gravity: the history's energy column), to the
// integrator's tolerance: the truncated variants' equations are not exactly Hamiltonian (their
// terms of degree 2 are dropped), so the check is at the level of the elastic energy's square.
TEST_P(PinnedModal, EnergyIsConservedUnderGravityWithATipMass) {
  Scene s = pendulum(GetParam(), 50.0, 0.0, 0.3);
  s.tip.inertia = 0.002;  // kg m^2: a tip body, not a point
  s.tip.offset = 0.05;    // m
  s.output.t_end = 1.0;
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> E = column(r, "energy"), K = column(r, "kinetic_energy");
  const double scale = max_abs(K);
  ASSERT_GT(scale, 1.0);  // it swings: 1.3 kg falling about half a metre
  EXPECT_LT(max_deviation(E) / scale, GetParam() == "present-sym" ? 2e-4 : 2e-3) << GetParam();
  // O stays at the pin.
  EXPECT_LT(max_abs(column(r, "x_left")), 1e-12);
  EXPECT_LT(max_abs(column(r, "y_left")), 1e-12);
}

// Without gravity a spinning pinned beam keeps its angular momentum about the pin (O* = O: the
// pin's force has no moment there) and its energy.
TEST_P(PinnedModal, AngularMomentumAboutThePinIsConservedWithoutGravity) {
  Scene s = pendulum(GetParam(), 50.0, 0.0, 0.3, false);
  s.initial.omega = 2.0;
  s.output.t_end = 1.0;
  // A torque pulse at the tip bends it first, so that the elastic terms take part.
  flexkane::Load push;
  push.name = "push";
  push.kind = flexkane::Load::Kind::torque;
  push.location = 1.0;
  push.history.kind = flexkane::TimeHistory::Kind::constant;
  push.history.amplitude = 2.0;
  push.history.t_end = 0.1;
  s.loads = {push};
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), H = column(r, "angular_momentum"), E = column(r, "energy");
  std::vector<double> Ha, Ea;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0.11) Ha.push_back(H[i]), Ea.push_back(E[i]);
  EXPECT_GT(max_abs(column(r, "tip_lateral")), 1e-3);
  // The truncated variants keep their momenta to their truncation (measured: 1.3e-4 and 3.7e-4
  // relative for present-sym, less for present and classical); the FE to its Newton tolerance.
  const double tol = GetParam() == "fe" ? 1e-5 : 1e-3;
  EXPECT_LT(max_deviation(Ha) / max_abs(Ha), tol);
  EXPECT_LT(max_deviation(Ea) / max_abs(Ea), tol);
}

// A stiff beam on a pinned root swings with the rigid compound pendulum's period,
// T = 2 pi sqrt(I_O / (m g d)) (1 + theta_a^2 / 16) for the amplitude theta_a, with
// I_O = rho L^3 / 3 + m_tip L^2 and m d = rho L^2 / 2 + m_tip L.
TEST_P(PinnedModal, AStiffBeamSwingsWithTheRigidPendulumsPeriod) {
  const double amplitude = 0.1, m_tip = 0.5;
  Scene s = pendulum(GetParam(), 1e5, -std::numbers::pi / 2 + amplitude, m_tip);
  s.output.t_end = 6.0;  // three upward crossings of the 1.83 s swing
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), th = column(r, "theta");
  std::vector<double> x;
  for (double v : th) x.push_back(v + std::numbers::pi / 2);
  const std::vector<double> c = upward_crossings(t, x);
  ASSERT_GE(c.size(), 3u);
  const double period = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  const double I_O = 1.0 / 3 + m_tip, md = 0.5 + m_tip;
  const double rigid = 2 * std::numbers::pi * std::sqrt(I_O / (md * 9.81)) * (1 + amplitude * amplitude / 16);
  EXPECT_NEAR(period / rigid, 1.0, 2e-4) << "period " << period << " s, rigid " << rigid << " s";
}

// The root's damper removes energy at the rate its dissipation function gives: with
// D = 1/2 c w3^2, dE/dt = -2 D = -c w3^2, so E(t) - E(0) = -int c w3^2 dt (trapezoidal rule on
// the samples). The spring alone conserves the energy (its potential is in the energy column).
TEST_P(PinnedModal, TheRootDamperRemovesEnergyAtItsDissipationRate) {
  Scene s = pendulum(GetParam(), 50.0, 0.0, 0.3);
  s.root.stiffness = 20.0;
  s.root.damping = 0.5;
  s.output = {1.0, 0.001};
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), w = column(r, "omega"), E = column(r, "energy");
  double dissipated = 0;
  for (std::size_t i = 1; i < t.size(); ++i)
    dissipated += 0.5 * (t[i] - t[i - 1]) * s.root.damping * (w[i] * w[i] + w[i - 1] * w[i - 1]);
  ASSERT_GT(dissipated, 0.1);
  EXPECT_NEAR((E.front() - E.back()) / dissipated, 1.0, GetParam() == "present-sym" ? 2e-3 : 5e-3);
}

INSTANTIATE_TEST_SUITE_P(Methods, PinnedModal, ::testing::Values("present", "present-sym", "classical", "fe"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The first frequency of a cantilever with a tip mass m solves
//   1 + cos(b) cosh(b) + (m / (rho L)) b (cos(b) sinh(b) - sin(b) cosh(b)) = 0,
//   omega_1 = b^2 sqrt(EI / (rho L^4))   (e.g. Blevins, Formulas for natural frequency, Table 8-1).
double tip_mass_root(double ratio) {
  auto f = [&](double b) {
    return 1 + std::cos(b) * std::cosh(b) +
           ratio * b * (std::cos(b) * std::sinh(b) - std::sin(b) * std::cosh(b));
  };
  double lo = 0.3, hi = 1.8751;  // the root falls from 1.8751 (no tip mass) as the ratio grows
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// The linear frequencies of the clamped elastic block at rest: M_ee x = omega^-2 K_ee x, with
// K_ee = -df/dq from the kernels (the clamped root: the rigid speeds held at zero).
double first_clamped_frequency(const Scene& s) {
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  flexkane::ModalSystem sys(info, s);
  const int n = info.n, m = n - 3;
  std::vector<double> q(n, 0.0), u(n, 0.0), loads(std::max(1, info.n_loads), 0.0);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), J = Eigen::MatrixXd::Zero(n, 2 * n);
  flexkane::check_kernel_status(info, FK_KERNEL_mass, info.mass(q.data(), sys.constants().data(), M.data()));
  flexkane::check_kernel_status(
      info, FK_KERNEL_forcing_jacobian,
      info.forcing_jacobian(0, q.data(), u.data(), loads.data(), sys.constants().data(), J.data()));
  const Eigen::MatrixXd Mee = M.topLeftCorner(m, m), Kee = -J.topLeftCorner(m, m);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Kee + Kee.transpose()),
                                                                0.5 * (Mee + Mee.transpose()));
  double lowest = INFINITY;
  for (int i = 0; i < m; ++i)
    if (eig.eigenvalues()[i] > 1e-9) lowest = std::min(lowest, std::sqrt(eig.eigenvalues()[i]));
  return lowest;
}

// A tip mass lowers the first cantilever frequency as the frequency equation says (three bending
// modes of the bare cantilever: Rayleigh-Ritz from above, within 0.1 %), for the modal kernels
// (the field models' too: their tip body's mass and the analytic Jacobian's stiffness at rest)
// and the FE's tangent (16 elements).
TEST(TipMass, LowersTheFirstCantileverFrequencyAsTheFrequencyEquationSays) {
  for (double ratio : {0.0, 0.2, 1.0, 5.0}) {
    Scene s = pendulum("present", 2.0, 0.0, ratio);  // rho L = 1 kg: the ratio is the tip mass
    const double b = tip_mass_root(ratio), exact = b * b * std::sqrt(s.beam.EI);
    for (const char* method : {"present", "present-sym", "classical", "consistent", "nonlinear"}) {
      s.method = flexkane::choice_named<flexkane::Method>(method);
      const double w = first_clamped_frequency(s);
      EXPECT_GE(w / exact, 1 - 1e-9) << method << " ratio " << ratio;
      EXPECT_LT(w / exact, 1 + 1e-3) << method << " ratio " << ratio << ": " << w << " vs " << exact
                                     << " rad/s";
    }
    const flexkane::fe::LinearFrequencies fe =
        flexkane::fe::linear_frequencies(s.beam, 16, flexkane::fe::Support::cantilever, ratio);
    EXPECT_NEAR(fe.bending.at(0) / exact, 1.0, 1e-4) << "fe ratio " << ratio;
    // With the tip body's rotary inertia and offset (no closed form here), the field models'
    // tip body, derived exactly, linearizes to present's, derived truncated in derivation.cpp:
    // the same basis gives the same frequency.
    s.tip = {true, ratio, 0.05 * ratio, 0.2};
    s.method = flexkane::Method::present;
    const double w_present = first_clamped_frequency(s);
    EXPECT_LT(w_present, exact * (ratio > 0 ? 1 : 1 + 1e-3))
        << "ratio " << ratio;  // offset and inertia lower it
    for (const char* method : {"consistent", "nonlinear"}) {
      s.method = flexkane::choice_named<flexkane::Method>(method);
      EXPECT_NEAR(first_clamped_frequency(s) / w_present, 1.0, 1e-9) << method << " ratio " << ratio;
    }
  }
}

// The flexible pendulum against the FE: a soft beam (first clamped frequency 7 rad/s, slower
// than the swing's 6 rad/s peak rate) with a tip mass released from horizontal. Over its first
// swing the modal models' root angle and tip deflection follow the converged FE's.
TEST(FlexiblePendulum, ModalModelsFollowTheFe) {
  Scene fe = pendulum("fe", 5.0, 0.0, 0.5);
  fe.output.t_end = 0.8;
  fe.fe.elements = 16;
  fe.fe.time_step = 2e-4;
  const RunResult ref = run(fe);
  ASSERT_TRUE(ref.ok) << ref.reason;
  const std::vector<double> th_ref = column(ref, "theta"), tip_ref = column(ref, "tip_lateral");
  const double peak_tip = max_abs(tip_ref);
  ASSERT_GT(peak_tip, 0.02);
  for (const char* method : {"present", "present-sym"}) {
    Scene s = fe;
    s.method = flexkane::choice_named<flexkane::Method>(method);
    const RunResult r = run(s);
    ASSERT_TRUE(r.ok) << method << ": " << r.reason;
    const std::vector<double> th = column(r, "theta"), tip = column(r, "tip_lateral");
    ASSERT_EQ(th.size(), th_ref.size());
    double e_th = 0, e_tip = 0;
    for (std::size_t i = 0; i < th.size(); ++i) {
      e_th = std::max(e_th, std::abs(th[i] - th_ref[i]));
      e_tip = std::max(e_tip, std::abs(tip[i] - tip_ref[i]));
    }
    EXPECT_LT(e_th, 0.02) << method;
    // Measured: 12.3 % (present-sym) and 12.5 % (present) of the peak with 1 + 3 modes (docs/systems.md).
    EXPECT_LT(e_tip / peak_tip, 0.15) << method << ": peak tip " << peak_tip << " m";
  }
}

// ---------------------------------------------------------------- the hub

// A beam on a pinned hub of radius 0.5 m spinning at 2 rad/s under gravity (which bends it as it
// turns).
Scene on_hub(const std::string& method) {
  Scene s = pendulum(method, 50.0, 0.3, 0.0);
  // kg, kg m^2 (a million times the beam's: gravity's torque turns it by 1e-5 rad in 1 s), m.
  // Far larger inertias swamp the FE's Newton tolerance, which scales with the inertia forces.
  s.hub = {true, 5.0, 1e6, 0.5};
  s.initial.omega = 2.0;
  s.initial.x = 0.5 * std::cos(0.3);  // O on the hub's rim, its centre at (0, 0)
  s.initial.y = 0.5 * std::sin(0.3);
  s.output = {1.0, 0.002};
  return s;
}

class HubModal : public ::testing::TestWithParam<std::string> {};

// A hub of infinite inertia reproduces today's clamped-root results: a pinned hub (its centre
// fixed) of 1e6 kg m^2 turning at 2 rad/s gives the tip deflection of the beam whose root is
// driven at a constant 2 rad/s about an axis 0.5 m away ([motion] prescribed, hub_radius 0.5).
TEST_P(HubModal, AHubOfInfiniteInertiaReproducesTheDrivenRoot) {
  const Scene hub = on_hub(GetParam());
  Scene driven = hub;
  driven.hub = {};
  driven.root = {};
  driven.motion.kind = flexkane::Motion::Kind::prescribed;
  driven.motion.given = flexkane::Motion::Given::angular_velocity;
  driven.motion.hub_radius = 0.5;
  driven.motion.history.kind = flexkane::TimeHistory::Kind::constant;
  driven.motion.history.amplitude = 2.0;
  driven.initial.omega = 0.0;  // the motion gives it
  const RunResult a = run(hub), b = run(driven);
  ASSERT_TRUE(a.ok) << a.reason;
  ASSERT_TRUE(b.ok) << b.reason;
  const std::vector<double> ta = column(a, "tip_lateral"), tb = column(b, "tip_lateral");
  const std::vector<double> tha = column(a, "theta"), thb = column(b, "theta");
  ASSERT_EQ(ta.size(), tb.size());
  const double peak = max_abs(tb);
  ASSERT_GT(peak, 1e-3);
  double e = 0, eth = 0;
  for (std::size_t i = 0; i < ta.size(); ++i) {
    e = std::max(e, std::abs(ta[i] - tb[i]));
    eth = std::max(eth, std::abs(tha[i] - thb[i]));
  }
  EXPECT_LT(e / peak, 1e-3) << GetParam() << ": peak " << peak << " m";
  EXPECT_LT(eth, 1e-4) << GetParam();
}

// A free hub (spacecraft) with the beam and a tip mass, slewed by a torque pulse on the hub: the
// linear momentum stays zero, the angular momentum about O* grows by the torque's impulse, and
// after the pulse the energy stays.
TEST_P(HubModal, AFreeHubSlewedByATorqueKeepsItsMomentaAndEnergy) {
  Scene s = on_hub(GetParam());
  s.root = {};
  s.gravity = {};
  s.hub = {true, 5.0, 2.0, 0.5};
  s.tip = {true, 0.3, 0.0, 0.0};
  s.initial = {};
  s.initial.x = 0.5;
  flexkane::Load torque;
  torque.name = "motor";
  torque.kind = flexkane::Load::Kind::torque;
  torque.on_hub = true;
  torque.history.kind = flexkane::TimeHistory::Kind::constant;
  torque.history.amplitude = 3.0;
  torque.history.t_end = 0.2;
  s.loads = {torque};
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const std::vector<double> t = column(r, "t"), H = column(r, "angular_momentum"), E = column(r, "energy");
  const std::vector<double> px = column(r, "momentum_n1"), py = column(r, "momentum_n2");
  // Classical and the FE conserve linear momentum exactly; present and present-sym only to their
  // truncation (measured 5e-4 and 9e-3 kg m/s here: Eq. 10's second-order terms in the momentum
  // that the first-order equations do not balance; docs/systems.md).
  const bool exact = GetParam() == "classical" || GetParam() == "fe";
  if (exact) {
    EXPECT_LT(max_abs(px) + max_abs(py), 1e-6);
  }
  // The impulse 0.6 N m s: the modal runs stop at the torque's end; the FE's fixed step of 0.2 ms
  // takes it to within a step's impulse h T = 6e-4.
  EXPECT_NEAR(H.back(), 3.0 * 0.2, GetParam() == "fe" ? 6e-4 : 5e-4);
  std::vector<double> Ea;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0.21) Ea.push_back(E[i]);
  EXPECT_LT(max_deviation(Ea) / max_abs(Ea), GetParam() == "fe" ? 1e-5 : 1e-3);
  EXPECT_GT(max_abs(column(r, "tip_lateral")), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Methods, HubModal, ::testing::Values("present", "present-sym", "classical", "fe"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The hub slew of scenes/hub_slew.toml: the modal methods follow the FE.
TEST(HubSlew, ModalModelsFollowTheFe) {
  Scene fe = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/hub_slew.toml");
  fe.method = flexkane::Method::fe;
  const RunResult ref = run(fe);
  ASSERT_TRUE(ref.ok) << ref.reason;
  const std::vector<double> th_ref = column(ref, "theta"), tip_ref = column(ref, "tip_lateral");
  const double peak = max_abs(tip_ref);
  for (const char* method : {"present", "present-sym"}) {
    Scene s = fe;
    s.method = flexkane::choice_named<flexkane::Method>(method);
    const RunResult r = run(s);
    ASSERT_TRUE(r.ok) << method << ": " << r.reason;
    const std::vector<double> th = column(r, "theta"), tip = column(r, "tip_lateral");
    double e_th = 0, e_tip = 0;
    for (std::size_t i = 0; i < std::min(th.size(), th_ref.size()); ++i) {
      e_th = std::max(e_th, std::abs(th[i] - th_ref[i]));
      e_tip = std::max(e_tip, std::abs(tip[i] - tip_ref[i]));
    }
    EXPECT_LT(e_th, 0.01) << method;
    EXPECT_LT(e_tip / peak, 0.05) << method << ": peak tip " << peak << " m";
  }
}

}  // namespace
