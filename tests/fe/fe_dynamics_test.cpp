// Dynamics of the FE model: the rigid limit (docs/reference-values.md "Rigid limit"), conservation of
// energy and momenta after the loads vanish, the observed order in the time step, failure
// reporting, the output contract and input checks.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <functional>
#include <numbers>

#include "fe_scenes.hpp"
#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"


namespace {

using namespace flexkane;
using flexkane::fe_test::problem1;
using flexkane::fe_test::problem2;

// A very stiff free beam for the rigid limit: m = 2 kg, L = 1 m, I_cm = m L^2 / 12 = 1/6 kg m^2;
// the first free-free bending frequency 22.4 sqrt(EI / (rho L^4)) ~ 1.6e4 rad/s, the axial one
// ~ 7e4 rad/s, far above the loading (1 s).
Scene stiff_scene() {
  Scene s;
  s.beam.rho = 2;
  s.beam.L = 1;
  s.beam.EI = 1e6;
  s.beam.EA = 1e10;
  s.fe.elements = 4;
  s.fe.time_step = 1e-3;
  s.output.t_end = 1.5;
  s.output.interval = 0.01;
  return s;
}

Load cosine_pulse(const std::string& name, Load::Kind kind, double at, Direction dir, double amp, double tf) {
  Load l;
  l.name = name;
  l.kind = kind;
  l.location = at;
  l.direction = dir;
  l.history.kind = TimeHistory::Kind::cosine_pulse;
  l.history.amplitude = amp;
  l.history.t_final = tf;
  return l;
}

double col(const RunResult& r, std::size_t row, const std::string& name) {
  return r.history.rows[row][r.history.column(name)];
}

TEST(FeDynamics, RigidLimitUnderATorqueTurnsAboutTheFixedCentreOfMass) {
  // docs/reference-values.md: theta'' = T / (m L^2 / 12), centre of mass fixed. T = T0 (1 - cos(2 pi t/tf))
  // integrates to theta = theta0 + (T0 / I)(t^2 / 2 + (tf / 2 pi)^2 (cos(2 pi t / tf) - 1)) for t <= tf,
  // then free rotation at T0 tf / I (3 rad/s here).
  // Flexibility adds ~T L / EI <= 1e-6 rad; the rest is the time discretization, O(h^2): we assert
  // the error at h = 1 ms is below 2e-5 rad, that it falls as h^2 (ratio >= 3.5 from 2 ms to 1 ms), and
  // that it does not grow with the stiffness (EI 1e6 and 1e8: the unresolved elastic modes, up to
  // 1e6 rad/s, must not pollute the rigid motion).
  for (double EI : {1e6, 1e8}) {
    double previous = 0;
    for (double h : {2e-3, 1e-3}) {
      Scene s = stiff_scene();
      s.beam.EI = EI;
      s.beam.EA = 1e4 * EI;
      s.fe.time_step = h;
      const double T0 = 0.5, tf = 1.0, I = s.beam.rho * s.beam.L * s.beam.L * s.beam.L / 12;
      s.loads = {cosine_pulse("torque", Load::Kind::torque, 0.3, Direction::n1, T0, tf)};
      s.initial.theta = 0.3;
      const RunResult r = fe::simulate(s);
      ASSERT_TRUE(r.ok) << r.reason;
      const double c = tf / (2 * std::numbers::pi);
      double worst_theta = 0, worst_cm = 0;
      for (std::size_t k = 0; k < r.history.rows.size(); ++k) {
        const double t = col(r, k, "t");
        const double tt = std::min(t, tf);
        double theta = 0.3 + (T0 / I) * (tt * tt / 2 + c * c * (std::cos(tt / c) - 1));
        if (t > tf) theta += (T0 * tf / I) * (t - tf);
        worst_theta = std::max(worst_theta, std::abs(col(r, k, "theta") - theta));
        // Momentum balance: the torque has no resultant, so the centre of mass stays put (exactly, to
        // the Newton tolerance).
        worst_cm = std::max(worst_cm, std::hypot(col(r, k, "x_cm") - 0.5 * std::cos(0.3),
                                                 col(r, k, "y_cm") - 0.5 * std::sin(0.3)));
      }
      std::printf("torque, EI %g, h %g: max |theta - rigid| %.2e rad, max centre-of-mass drift %.2e m\n", EI,
                  h, worst_theta, worst_cm);
      EXPECT_LT(worst_cm, 1e-9);
      if (h == 1e-3) {
        EXPECT_LT(worst_theta, 2e-5) << "EI " << EI;
      }
      if (previous > 0) {
        EXPECT_GT(previous / worst_theta, 3.5) << "EI " << EI;
      }
      previous = worst_theta;
    }
  }
}

TEST(FeDynamics, InitialVelocitiesGiveTheRigidFreeFlight) {
  // Initial state (scene [initial]): left end at (x, y), velocity (vx, vy) in N, angular velocity
  // omega. With no loads a stiff beam flies rigidly: the centre of mass moves at
  // v_O + omega n3 x (r_cm - r_O) (exactly: linear momentum is conserved and the mass matrix is
  // constant), and theta = theta0 + omega t up to the O(h^2) phase error of the rotation.
  Scene s = stiff_scene();
  s.initial = {1.0, -2.0, 0.7, 0.3, -0.4, 2.0};
  s.output.t_end = 2;
  const RunResult r = fe::simulate(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const double L = s.beam.L, th0 = 0.7, w = 2.0;
  const double cx0 = 1.0 + L / 2 * std::cos(th0), cy0 = -2.0 + L / 2 * std::sin(th0);
  const double vcx = 0.3 - w * L / 2 * std::sin(th0), vcy = -0.4 + w * L / 2 * std::cos(th0);
  double worst_theta = 0;
  for (std::size_t k = 0; k < r.history.rows.size(); ++k) {
    const double t = col(r, k, "t");
    EXPECT_NEAR(col(r, k, "x_cm"), cx0 + vcx * t, 1e-9) << "t = " << t;
    EXPECT_NEAR(col(r, k, "y_cm"), cy0 + vcy * t, 1e-9) << "t = " << t;
    worst_theta = std::max(worst_theta, std::abs(col(r, k, "theta") - (th0 + w * t)));
  }
  EXPECT_NEAR(col(r, 0, "omega"), w, 1e-12);
  EXPECT_NEAR(col(r, 0, "x_left"), 1.0, 1e-15);
  // Phase lag of the average-acceleration rule for this rotation: (omega h)^2 / 3 per radian turned
  // (measured: 2.13e-5, 5.33e-6, 1.33e-6 rad at h = 2, 1, 0.5 ms over the 4 rad turned, exactly
  // proportional to h^2). Bound at h = 1 ms: 1e-5 rad.
  std::printf("free flight: max |theta - (theta0 + omega t)| %.2e rad\n", worst_theta);
  EXPECT_LT(worst_theta, 1e-5);
}

// Rigid beam ODE (state theta, omega, x_cm, y_cm, vx, vy) integrated with classical RK4 at a fine
// step, for the force tests. accel(t, theta) returns (theta'', a_x, a_y).
std::vector<std::array<double, 6>> rigid(std::array<double, 6> y, double t_end, double dt,
                                         const std::function<std::array<double, 3>(double, double)>& accel,
                                         double sample) {
  const auto f = [&](double t, const std::array<double, 6>& s) {
    const auto a = accel(t, s[0]);
    return std::array<double, 6>{s[1], a[0], s[4], s[5], a[1], a[2]};
  };
  std::vector<std::array<double, 6>> out{y};
  const long n = std::lround(t_end / dt), every = std::lround(sample / dt);
  for (long i = 0; i < n; ++i) {
    const double t = i * dt;
    const auto k1 = f(t, y);
    std::array<double, 6> y2, y3, y4;
    for (int j = 0; j < 6; ++j) y2[j] = y[j] + 0.5 * dt * k1[j];
    const auto k2 = f(t + 0.5 * dt, y2);
    for (int j = 0; j < 6; ++j) y3[j] = y[j] + 0.5 * dt * k2[j];
    const auto k3 = f(t + 0.5 * dt, y3);
    for (int j = 0; j < 6; ++j) y4[j] = y[j] + dt * k3[j];
    const auto k4 = f(t + dt, y4);
    for (int j = 0; j < 6; ++j) y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    if ((i + 1) % every == 0) out.push_back(y);
  }
  return out;
}

void expect_rigid(const Scene& s, const std::function<std::array<double, 3>(double, double)>& accel) {
  const RunResult r = fe::simulate(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const double L = s.beam.L, th0 = s.initial.theta;
  const auto ref =
      rigid({th0, 0, s.initial.x + L / 2 * std::cos(th0), s.initial.y + L / 2 * std::sin(th0), 0, 0},
            s.output.t_end, 1e-4, accel, s.output.interval);
  ASSERT_EQ(ref.size(), r.history.rows.size());
  double worst_theta = 0, worst_cm = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    worst_theta = std::max(worst_theta, std::abs(col(r, k, "theta") - ref[k][0]));
    worst_cm = std::max(worst_cm, std::hypot(col(r, k, "x_cm") - ref[k][2], col(r, k, "y_cm") - ref[k][3]));
    // Tolerances: flexibility ~R L^2 / EI ~ 1e-6; the time discretization error at h = 1 ms is
    // ~8e-6 rad for the torque case above (same rates here).
    EXPECT_NEAR(col(r, k, "theta"), ref[k][0], 2e-5) << "t = " << col(r, k, "t");
    EXPECT_NEAR(col(r, k, "x_cm"), ref[k][2], 2e-5) << "t = " << col(r, k, "t");
    EXPECT_NEAR(col(r, k, "y_cm"), ref[k][3], 2e-5) << "t = " << col(r, k, "t");
  }
  std::printf("force: max |theta - rigid| %.2e rad, max |r_cm - rigid| %.2e m\n", worst_theta, worst_cm);
}

TEST(FeDynamics, RigidLimitUnderAFixedDirectionForceThroughTheLeftEnd) {
  // docs/reference-values.md: m a_cm = R, and the moment (r_O - r_cm) x R = (L/2) R sin(theta) about the
  // centre: theta'' = 6 R sin(theta) / (m L).
  Scene s = stiff_scene();
  const double R0 = 0.8, tf = 1.0, m = s.beam.rho * s.beam.L;
  s.loads = {cosine_pulse("force", Load::Kind::force, 0.0, Direction::n1, R0, tf)};
  s.initial.theta = std::numbers::pi / 2;
  expect_rigid(s, [&](double t, double th) {
    const double R = (t > 0 && t < tf) ? R0 * (1 - std::cos(2 * std::numbers::pi * t / tf)) : 0.0;
    return std::array<double, 3>{6 * R * std::sin(th) / (m * s.beam.L), R / m, 0.0};
  });
}

TEST(FeDynamics, RigidLimitUnderFollowerForcesAtTheLeftEnd) {
  // Along a1 the force passes through the centre: no rotation, a_cm = R a1 / m. Along a2 it has the
  // moment -(L/2) R: theta'' = -6 R / (m L), a_cm = R a2(theta) / m.
  Scene s = stiff_scene();
  const double R0 = 0.6, tf = 1.0, m = s.beam.rho * s.beam.L;
  const auto R = [&](double t) {
    return (t > 0 && t < tf) ? R0 * (1 - std::cos(2 * std::numbers::pi * t / tf)) : 0.0;
  };
  s.initial.theta = 0.4;
  s.loads = {cosine_pulse("force", Load::Kind::force, 0.0, Direction::a1, R0, tf)};
  expect_rigid(s, [&](double t, double th) {
    return std::array<double, 3>{0.0, R(t) * std::cos(th) / m, R(t) * std::sin(th) / m};
  });
  s.loads = {cosine_pulse("force", Load::Kind::force, 0.0, Direction::a2, R0, tf)};
  expect_rigid(s, [&](double t, double th) {
    return std::array<double, 3>{-6 * R(t) / (m * s.beam.L), -R(t) * std::sin(th) / m,
                                 R(t) * std::cos(th) / m};
  });
}

// Largest deviation of a column from its value at row k0, over rows k0..end.
double deviation(const RunResult& r, const std::string& name, std::size_t k0) {
  double d = 0;
  for (std::size_t k = k0; k < r.history.rows.size(); ++k)
    d = std::max(d, std::abs(col(r, k, name) - col(r, k0, name)));
  return d;
}

TEST(FeDynamics, EnergyAndMomentaAreConservedAfterTheLoadsVanish) {
  // Problem 2's beam, loads off after t_f = 5 s, free flight to 8 s (large rotation and deflection).
  // Linear momentum: the internal forces have no resultant and the mass matrix is constant, so
  // generalized-alpha conserves it exactly: tolerance 1e-9 relative (Newton tolerance 1e-10).
  // Energy and angular momentum: the average-acceleration rule (rho_inf = 1) conserves them for
  // linear systems only; for this nonlinear one the error is O(h^2) and bounded (no drift). We assert
  // the relative deviation is below 1e-6 at h = 4 ms (measured 1e-7) and that it falls as h^2
  // (ratio >= 3 when h halves). Samples fall on step times (interval a multiple of h).
  double previous_E = 0, previous_H = 0;
  for (double h : {4e-3, 2e-3}) {
    Scene s = problem2();
    s.fe.elements = 20;
    s.fe.time_step = h;
    s.output.t_end = 8;
    s.output.interval = 0.04;
    const RunResult r = fe::simulate(s);
    ASSERT_TRUE(r.ok) << r.reason;
    const std::size_t k0 = 125;  // t = 5 s
    ASSERT_NEAR(col(r, k0, "t"), 5.0, 1e-12);
    const double E = col(r, k0, "energy"), H = col(r, k0, "angular_momentum"), px = col(r, k0, "momentum_n1");
    const double dE = deviation(r, "energy", k0) / E, dH = deviation(r, "angular_momentum", k0) / std::abs(H);
    std::printf("h = %g s: energy %.6f J, relative deviation %.2e; angular momentum %.6f, %.2e\n", h, E, dE,
                H, dH);
    EXPECT_LT(deviation(r, "momentum_n1", k0), 1e-9 * std::abs(px));
    EXPECT_LT(deviation(r, "momentum_n2", k0), 1e-9 * std::abs(px));
    EXPECT_LT(dE, 1e-6);
    EXPECT_LT(dH, 1e-6);
    if (previous_E > 0) {
      EXPECT_GT(previous_E / dE, 3.0);
      EXPECT_GT(previous_H / dH, 3.0);
    }
    previous_E = dE;
    previous_H = dH;
    // The impulse of the force R = T / 10 along n1: 0.1 Tmax (t_f - t_r) = 12 N s.
    EXPECT_NEAR(px, 12.0, 1e-6);
  }
}

TEST(FeDynamics, EnergyMomentumSchemeConservesExactlyAfterTheLoadsVanish) {
  // The discrete-gradient midpoint rule conserves energy, linear and angular momentum exactly in
  // free flight (Simo & Tarnow 1992), whatever the step: only the Newton tolerance (1e-10 relative
  // residual, accumulated over the steps) and round-off remain. Tolerance 1e-9 relative at h = 8 ms,
  // where generalized-alpha's energy error is 4e-7.
  Scene s = problem2();
  s.fe.elements = 20;
  s.fe.time_step = 8e-3;
  s.output.t_end = 10;
  s.output.interval = 0.04;
  fe::Options em;
  em.scheme = fe::Scheme::energy_momentum;
  const RunResult r = fe::simulate(s, em);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.summary()["scheme"], "energy-momentum");
  const std::size_t k0 = 125;  // t = 5 s
  ASSERT_NEAR(col(r, k0, "t"), 5.0, 1e-12);
  const double E = col(r, k0, "energy"), H = col(r, k0, "angular_momentum"), px = col(r, k0, "momentum_n1");
  std::printf("energy-momentum, h = 8 ms: energy deviation %.2e, angular momentum %.2e, px %.2e (relative)\n",
              deviation(r, "energy", k0) / E, deviation(r, "angular_momentum", k0) / H,
              deviation(r, "momentum_n1", k0) / px);
  EXPECT_LT(deviation(r, "energy", k0), 1e-9 * E);
  EXPECT_LT(deviation(r, "angular_momentum", k0), 1e-9 * std::abs(H));
  EXPECT_LT(deviation(r, "momentum_n1", k0), 1e-9 * std::abs(px));
  EXPECT_LT(deviation(r, "momentum_n2", k0), 1e-9 * std::abs(px));
}

TEST(FeDynamics, TimeStepConvergenceOrderIsTwo) {
  // Generalized-alpha is second-order accurate for any rho_inf (Chung & Hulbert 1993; Arnold & Brüls
  // 2007). Richardson estimate from h, h/2, h/4 on Problem 2 (20 elements) at t = 3 s, the state
  // (x_left, y_left, theta, tip_lateral, tip_axial) in the max norm.
  // The energy-momentum midpoint rule is second order too (rho = -1 below stands for it).
  for (double rho : {1.0, 0.6, -1.0}) {
    std::vector<std::vector<double>> ends;
    fe::Options options;
    if (rho < 0) options.scheme = fe::Scheme::energy_momentum;
    for (double h : {8e-3, 4e-3, 2e-3, 1e-3}) {
      Scene s = problem2();
      s.fe.elements = 20;
      s.fe.time_step = h;
      s.fe.rho_infinity = std::max(rho, 0.0);
      s.output.t_end = 3;
      s.output.interval = 0.1;
      const RunResult r = fe::simulate(s, options);
      ASSERT_TRUE(r.ok) << r.reason;
      ends.push_back(r.history.rows.back());
    }
    const auto diff = [&](int a, int b) {
      double d = 0;
      for (int c = 1; c <= 5; ++c) d = std::max(d, std::abs(ends[a][c] - ends[b][c]));
      return d;
    };
    for (int j = 0; j + 2 < 4; ++j) {
      const double order = std::log2(diff(j, j + 1) / diff(j + 1, j + 2));
      std::printf("%s: order %.3f\n",
                  rho < 0 ? "energy-momentum" : ("rho_inf " + std::to_string(rho)).c_str(), order);
      EXPECT_NEAR(order, 2.0, 0.15) << "rho_inf " << rho;
    }
  }
}

TEST(FeDynamics, NewtonFailureStopsTheRunAndKeepsTheHistory) {
  // A step far too large for two Newton iterations: the run must stop, report why and when, and
  // keep the samples so far.
  Scene s = problem2();
  s.fe.elements = 10;
  s.fe.time_step = 0.25;
  s.fe.newton_max_iterations = 2;
  const RunResult r = fe::simulate(s);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, "newton");
  EXPECT_NE(r.reason.find("t = "), std::string::npos) << r.reason;
  EXPECT_LT(r.t_reached, s.output.t_end);
  ASSERT_FALSE(r.history.rows.empty());
  EXPECT_LE(col(r, r.history.rows.size() - 1, "t"), r.t_reached + 1e-12);
  EXPECT_EQ(r.summary()["status"], "failed");
}

TEST(FeDynamics, OutputContract) {
  Scene s = problem2();
  s.fe.elements = 8;
  s.fe.time_step = 4e-3;
  s.output.t_end = 6;
  s.output.interval = 0.03;  // not a multiple of the step: samples are interpolated
  const RunResult r = fe::simulate(s);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto& c = r.history.columns;
  const std::vector<std::string> head(c.begin(), c.begin() + 6);
  EXPECT_EQ(head, contract_columns());
  ASSERT_EQ(r.history.rows.size(), 201u);  // t = 0, 0.03, ..., 6
  for (std::size_t k = 0; k < r.history.rows.size(); ++k) {
    EXPECT_NEAR(col(r, k, "t"), 0.03 * k, 1e-12);
    ASSERT_EQ(r.history.rows[k].size(), c.size());
    if (k > 0) {
      EXPECT_LT(std::abs(col(r, k, "theta") - col(r, k - 1, "theta")), 1.0);  // unwrapped
    }
  }
  EXPECT_NEAR(col(r, 0, "theta"), std::atan2(8.0, 6.0), 1e-15);
  EXPECT_GT(col(r, r.history.rows.size() - 1, "theta"), 2 * std::numbers::pi);  // it has spun past 2 pi
  const nlohmann::json j = r.summary();
  EXPECT_EQ(j["method"], "fe");
  EXPECT_EQ(j["elements"], 8);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j.contains("newton_iterations"));
  EXPECT_TRUE(j.contains("wall_s"));
  EXPECT_EQ(r.steps, 1500);
}

TEST(FeDynamics, AdaptiveStepAgreesWithTheFixedStep) {
  Scene s = problem2();
  s.fe.elements = 10;
  s.output.t_end = 4;
  s.fe.time_step = 5e-4;
  const RunResult fixed = fe::simulate(s);
  s.fe.adaptive = true;
  s.fe.time_step = 1e-3;  // the first step
  s.integrator.rtol = 1e-7;
  s.integrator.atol = 0;
  const RunResult adaptive = fe::simulate(s);
  ASSERT_TRUE(fixed.ok && adaptive.ok) << adaptive.reason;
  EXPECT_LT(adaptive.steps, fixed.steps);
  double d = 0;
  for (std::size_t k = 0; k < fixed.history.rows.size(); ++k)
    d = std::max(d, std::abs(col(fixed, k, "tip_lateral") - col(adaptive, k, "tip_lateral")));
  std::printf("adaptive: %ld steps (fixed %ld), max tip difference %.2e m\n", adaptive.steps, fixed.steps, d);
  // The fixed run's own error at h = 0.5 ms is ~1e-6 m (TimeStepConvergenceOrderIsTwo); a local
  // tolerance of 1e-7 L per step accumulates to well under 1 mm over 4 s.
  EXPECT_LT(d, 1e-3);
}

TEST(FeDynamics, BadSettingsThrowNamingTheSetting) {
  const auto message = [](Scene s) {
    try {
      fe::simulate(s);
    } catch (const InputError& e) {  // the scene's own checks (validate_scene), exit 2
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  Scene s = problem2();
  s.fe.elements = 0;
  EXPECT_NE(message(s).find("fe.elements"), std::string::npos);
  s = problem2();
  s.fe.time_step = 0;
  EXPECT_NE(message(s).find("fe.time_step"), std::string::npos);
  s.fe.time_step = -1e-3;
  EXPECT_NE(message(s).find("fe.time_step"), std::string::npos);
  s = problem2();
  s.fe.rho_infinity = 1.5;
  EXPECT_NE(message(s).find("fe.rho_infinity"), std::string::npos);
  s = problem2();
  s.loads[0].location = 11;
  EXPECT_NE(message(s).find("location"), std::string::npos);
  s = problem2();
  for (Load& l : s.loads)
    if (l.name == "force") l.history.source = "nothing";  // the force scales an unknown load
  EXPECT_NE(message(s).find("loads.force.of"), std::string::npos);
}

TEST(FeDynamics, ALoadBetweenUniformNodesGetsANode) {
  // Problem 1 case 3 (torque at L/2) with an odd element count: the mesh puts a node at 5 m, and
  // the early response agrees with the even mesh.
  Scene s = problem1(5.0);
  s.output.t_end = 2;
  s.output.interval = 0.1;
  s.fe.time_step = 1e-3;
  s.fe.elements = 21;
  const RunResult odd = fe::simulate(s);
  s.fe.elements = 20;
  const RunResult even = fe::simulate(s);
  ASSERT_TRUE(odd.ok && even.ok);
  EXPECT_EQ(odd.summary()["elements"], 21);
  const std::vector<double> mesh = fe::make_mesh(10.0, 21, {5.0});  // as simulate builds it
  EXPECT_NE(std::find(mesh.begin(), mesh.end(), 5.0), mesh.end()) << "no node at the load";
  const std::size_t k = odd.history.rows.size() - 1;
  EXPECT_NEAR(col(odd, k, "tip_lateral"), col(even, k, "tip_lateral"), 1e-5);
  EXPECT_NEAR(col(odd, k, "theta"), col(even, k, "theta"), 1e-6);
}

}  // namespace

// fe::initial_state is the state a run starts from (linear's FE operating point at t = 0 is built
// from it without a run): equal to the run's first sample, [q, v], for a free beam in flight and
// for a driven root (docs/linear.md "The FE's linear model").
TEST(FeDynamics, InitialStateIsTheRunsFirstSample) {
  Scene free_flight = stiff_scene();
  free_flight.initial = {1.0, -2.0, 0.7, 0.3, -0.4, 2.0};
  Scene driven = load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/spinup_kane1987.toml");
  driven.method = Method::fe;
  for (Scene s : {free_flight, driven}) {
    s.output.t_end = 0.01;
    s.output.interval = 0.01;
    fe::Options o{s.fe.scheme};
    o.keep_states = o.keep_velocities = true;
    const RunResult r = fe::simulate(s, o);
    ASSERT_FALSE(r.states.empty()) << r.reason;
    const Eigen::VectorXd y = fe::initial_state(s, fe::scene_model(s));
    const std::vector<double>& first = r.states.front();
    ASSERT_EQ(static_cast<std::size_t>(y.size()), first.size());
    for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(y[static_cast<Eigen::Index>(i)], first[i]) << "entry " << i;
  }
}
