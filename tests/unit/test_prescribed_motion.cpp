// Prescribed overall motion (issue 16, docs/prescribed_motion.md): the histories' closed forms,
// the drive's kinematics, the partition of Kane's equations into elastic rows (integrated) and
// rigid rows (the drive), and the in-plane (chordwise) natural frequencies of a steadily spinning
// cantilever with and without hub radius against Chung & Yoo (J. Sound Vib. 249(1), 2002,
// 147-164), Table 2.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "flexkane/kernels.hpp"
#include "flexkane/motion.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using flexkane::HistoryJet;
using flexkane::Motion;
using flexkane::Scene;
using flexkane::TimeHistory;

TimeHistory spin_up(double final, double duration) {
  TimeHistory h;
  h.kind = TimeHistory::Kind::spin_up;
  h.amplitude = final;
  h.t_rise = duration;
  return h;
}

// Every kind's closed-form jet against central differences of itself and a fine trapezoid rule
// for the integral, away from its breakpoints.
TEST(PrescribedMotion, HistoryJetsAreConsistent) {
  std::vector<TimeHistory> hs;
  hs.push_back(spin_up(6.0, 15.0));
  TimeHistory c;
  c.kind = TimeHistory::Kind::cosine_pulse;
  c.amplitude = 1.5;
  c.t_final = 4.0;
  hs.push_back(c);
  TimeHistory tz;
  tz.kind = TimeHistory::Kind::smooth_trapezoid;
  tz.amplitude = 2.0;
  tz.t_rise = 1.0;
  tz.t_final = 5.0;
  hs.push_back(tz);
  TimeHistory k;
  k.kind = TimeHistory::Kind::constant;
  k.amplitude = 3.0;
  hs.push_back(k);
  TimeHistory tab;
  tab.kind = TimeHistory::Kind::tabulated;
  tab.times = {0.0, 2.0, 5.0, 5.5};
  tab.values = {0.0, 4.0, 1.0, 0.0};
  hs.push_back(tab);
  for (std::size_t i = 0; i < hs.size(); ++i) {
    const TimeHistory& h = hs[i];
    double integral = 0, prev = flexkane::history_jet(h, 0.0).value;
    const double dt = 1e-4;
    for (int step = 1; step <= 60000; ++step) {
      const double t = step * dt;
      const HistoryJet j = flexkane::history_jet(h, t);
      integral += 0.5 * dt * (prev + j.value);
      prev = j.value;
      EXPECT_NEAR(j.value, flexkane::history_value(h, t), 1e-12) << "history " << i << " t " << t;
      if (step % 1500 != 7) continue;  // off the breakpoints
      EXPECT_NEAR(j.integral, integral, 1e-6 * (1 + std::abs(integral))) << "history " << i << " t " << t;
      const double e = 1e-6;
      const HistoryJet a = flexkane::history_jet(h, t - e), b = flexkane::history_jet(h, t + e);
      EXPECT_NEAR(j.rate, (b.value - a.value) / (2 * e), 1e-6 * (1 + std::abs(j.rate))) << "history " << i;
      EXPECT_NEAR(j.second, (b.rate - a.rate) / (2 * e), 1e-5 * (1 + std::abs(j.second))) << "history " << i;
      EXPECT_NEAR(j.value, (b.integral - a.integral) / (2 * e), 1e-6 * (1 + std::abs(j.value)));
    }
  }
  // Kane et al. 1987: theta = Omega_s/T_s (t^2/2 + (T_s/2pi)^2 (cos(2 pi t/T_s) - 1)) for t < T_s,
  // then Omega_s (t - T_s/2).
  const double pi = std::numbers::pi;
  const TimeHistory s = spin_up(6.0, 15.0);
  for (double t : {3.0, 7.5, 14.0})
    EXPECT_NEAR(flexkane::history_jet(s, t).integral,
                6.0 / 15.0 * (t * t / 2 + std::pow(15.0 / (2 * pi), 2) * (std::cos(2 * pi * t / 15.0) - 1)), 1e-12);
  EXPECT_NEAR(flexkane::history_jet(s, 20.0).integral, 6.0 * (20.0 - 7.5), 1e-12);
}

Scene spinning(double hub_radius, TimeHistory history, Motion::Given given = Motion::Given::angular_velocity) {
  Scene s;
  s.file = "spinning";
  s.beam = {1.2, 2.8e7, 1.4e4, 10.0};  // Kane's beam (the paper's Problem 1)
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.given = given;
  s.motion.history = history;
  s.motion.hub_radius = hub_radius;
  s.initial.x = 1.0;
  s.initial.y = -2.0;
  s.initial.theta = 0.3;
  s.loads.clear();
  return s;
}

// The drive's kinematics: O moves on the circle of radius r about the fixed axis; its velocity
// in N is v1 a1 + v2 a2, theta' = Omega, Omega' = Omega_dot, for both kinds of history.
TEST(PrescribedMotion, KinematicsOfTheDrive) {
  TimeHistory angle;
  angle.kind = TimeHistory::Kind::cosine_pulse;
  angle.amplitude = 0.7;
  angle.t_final = 3.0;
  for (const Scene& s : {spinning(0.5, spin_up(6.0, 15.0)), spinning(2.0, angle, Motion::Given::angle)}) {
    const flexkane::PrescribedMotion pm(s);
    const flexkane::RigidMotion m0 = pm.at(0.0);
    EXPECT_NEAR(m0.x, s.initial.x, 1e-15);
    EXPECT_NEAR(m0.y, s.initial.y, 1e-15);
    EXPECT_NEAR(m0.theta, s.initial.theta, 1e-15);
    for (double t : {0.37, 1.1, 2.2, 9.0}) {
      const flexkane::RigidMotion m = pm.at(t), a = pm.at(t - 1e-6), b = pm.at(t + 1e-6);
      const double r = std::hypot(m.x - pm.axis_x(), m.y - pm.axis_y());
      EXPECT_NEAR(r, s.motion.hub_radius, 1e-12);
      const double c = std::cos(m.theta), sn = std::sin(m.theta);
      EXPECT_NEAR((b.x - a.x) / 2e-6, m.v1 * c - m.v2 * sn, 1e-6);
      EXPECT_NEAR((b.y - a.y) / 2e-6, m.v1 * sn + m.v2 * c, 1e-6);
      EXPECT_NEAR((b.theta - a.theta) / 2e-6, m.omega, 1e-6);
      EXPECT_NEAR((b.omega - a.omega) / 2e-6, m.omega_dot, 1e-5);
      EXPECT_NEAR((b.v2 - a.v2) / 2e-6, m.v2_dot, 1e-5);
    }
  }
}

// The partition is Kane's equations themselves: with udot = [qddot, a_r], the full system
// M(q) udot - f(t, q, u) has zero elastic rows, and its rigid rows are the drive's loads
// (F1, F2, T_A); the drive torque about the axis is T_A + r F2. At random states, for every
// variant (the structured and the Cholesky paths), against the full mass matrix.
TEST(PrescribedMotion, ElasticRowsHoldAndRigidRowsAreTheDrive) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const char* model : {"present_2x3", "present_sym_2x3", "classical_2x3", "present_3x5",
                            "consistent_2x3", "nonlinear_2x3"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr) << model;
    Scene s = spinning(1.5, spin_up(6.0, 15.0));
    flexkane::ModalSystem full(*info, s);
    flexkane::PrescribedSystem sys(full, s);
    const int n = info->n, m = n - 3, N = sys.dimension();
    ASSERT_EQ(N, 2 * m + 1);
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<double> y(N, 0.0);
      for (int i = 0; i < m; ++i) {
        y[i] = (i < info->n_stretch ? 1e-4 : 1e-2) * U(rng);
        y[m + i] = (i < info->n_stretch ? 1e-3 : 1e-1) * U(rng);
      }
      const double t = 2.0 + 3.0 * trial;
      std::vector<double> dy(N);
      ASSERT_EQ(sys.rhs(t, y.data(), dy.data()), 0) << sys.failure().reason;
      const std::vector<double> x = sys.expand(t, y.data());
      const flexkane::RigidMotion rm = sys.motion().at(t);
      std::vector<double> udot(n);
      for (int i = 0; i < m; ++i) udot[i] = dy[m + i];
      udot[n - 3] = rm.v1_dot;
      udot[n - 2] = rm.v2_dot;
      udot[n - 1] = rm.omega_dot;
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
      Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
      std::vector<double> loads(5, 0.0);
      ASSERT_EQ(info->mass(x.data(), full.constants().data(), M.data()), FK_OK);
      ASSERT_EQ(info->forcing(t, x.data(), x.data() + n, loads.data(), full.constants().data(), f.data()), FK_OK);
      const Eigen::VectorXd residual = M * Eigen::Map<Eigen::VectorXd>(udot.data(), n) - f;
      const double scale = f.cwiseAbs().maxCoeff() + (M * Eigen::Map<Eigen::VectorXd>(udot.data(), n)).cwiseAbs().maxCoeff();
      for (int i = 0; i < m; ++i) EXPECT_NEAR(residual[i], 0.0, 1e-12 * scale) << model << " row " << i;
      const flexkane::DriveLoads d = sys.drive(t, y.data());
      EXPECT_NEAR(d.force_a1, residual[n - 3], 1e-12 * scale) << model;
      EXPECT_NEAR(d.force_a2, residual[n - 2], 1e-12 * scale) << model;
      EXPECT_NEAR(d.torque_root, residual[n - 1], 1e-12 * scale) << model;
      EXPECT_NEAR(d.torque, d.torque_root + 1.5 * d.force_a2, 1e-12 * scale);
      EXPECT_NEAR(dy[2 * m], d.torque * rm.omega, 1e-12 * scale * (1 + rm.omega)) << "drive power";
    }
  }
}

// Rigid limit of the drive at rest in A (q = qdot = 0): the beam turns as a rigid body about the
// axis only if the elastic rows are ignored, so check the rigid-body part of the rigid rows: with
// qddot = 0 the drive torque is J Omega_dot, J = int rho (r + x)^2 dx, and the hub force is the
// centripetal and tangential m a_G: F1 = -Omega^2 S1, F2 = Omega_dot S1, S1 = int rho (r + x) dx.
TEST(PrescribedMotion, RigidRowsAtRestAreTheRigidBody) {
  const fk_model_info* info = flexkane::find_shipped_kernel("present_2x3");
  ASSERT_NE(info, nullptr);
  const double r = 2.0, rho = 1.2, L = 10.0;
  Scene s = spinning(r, spin_up(6.0, 15.0));
  flexkane::ModalSystem full(*info, s);
  flexkane::PrescribedSystem sys(full, s);
  const int n = info->n;
  for (double t : {4.0, 7.5, 12.0}) {
    const std::vector<double> y(sys.dimension(), 0.0);
    const std::vector<double> x = sys.expand(t, y.data());
    const flexkane::RigidMotion rm = sys.motion().at(t);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    std::vector<double> loads(5, 0.0);
    ASSERT_EQ(info->mass(x.data(), full.constants().data(), M.data()), FK_OK);
    ASSERT_EQ(info->forcing(t, x.data(), x.data() + n, loads.data(), full.constants().data(), f.data()), FK_OK);
    Eigen::VectorXd udot = Eigen::VectorXd::Zero(n);
    udot[n - 2] = rm.v2_dot;
    udot[n - 1] = rm.omega_dot;
    const Eigen::VectorXd g = M * udot - f;
    const double S1 = rho * (r * L + L * L / 2), J = rho * (r * r * L + r * L * L + L * L * L / 3);
    EXPECT_NEAR(g[n - 3], -rm.omega * rm.omega * S1, 1e-10 * S1 * 36);
    EXPECT_NEAR(g[n - 2], rm.omega_dot * S1, 1e-10 * S1);
    EXPECT_NEAR(g[n - 1] + r * g[n - 2], J * rm.omega_dot, 1e-10 * J);
  }
}

// Chung & Yoo (J. Sound Vib. 249(1), 2002, 147-164), Table 2, column "Present" (their 100-element
// FE of the same linear stretch-based model, with the Coriolis coupling of stretch and chordwise
// bending): the first chordwise natural frequency times sqrt(rho L^4 / EI) of a uniform cantilever
// with slenderness alpha = sqrt(EA L^2 / EI) = 70, spinning steadily at gamma = Omega sqrt(rho L^4 /
// EI) with hub radius delta L.
const double kDelta[3] = {0, 1, 5}, kGamma[3] = {2, 10, 50};
const double kTable2[3][3] = {{3.6196, 4.9700, 7.3337}, {4.3978, 13.0482, 41.2275}, {6.6430, 27.2660, 74.0031}};

// The eigenvalues of the Jacobian of the prescribed system's elastic rows at a steady spin, about
// its equilibrium (the beam stretched by the centrifugal load, at rest in A): +-i omega. The
// present and classical methods are linear in the elastic state, so their Jacobian is the same
// everywhere; the field models (consistent, nonlinear) are not, and are linearized where the
// spinning beam rests (found by Newton's method on qddot(q, 0) = 0).
Eigen::VectorXcd spectrum(const fk_model_info& info, double delta, double gamma) {
  TimeHistory steady;
  steady.kind = TimeHistory::Kind::constant;
  steady.amplitude = gamma;
  Scene s = spinning(delta, steady);
  s.beam = {1.0, 70.0 * 70.0, 1.0, 1.0};  // rho = EI = L = 1: gamma = Omega, EA = alpha^2
  s.initial = {};
  flexkane::ModalSystem full(info, s);
  flexkane::PrescribedSystem sys(full, s);
  const int m = sys.elastic(), N = 2 * m;
  std::vector<double> y(sys.dimension(), 0.0), yp, ym, fp(sys.dimension()), fm(sys.dimension());
  auto jacobian = [&](int columns, double h) {
    Eigen::MatrixXd A(N, columns);
    for (int k = 0; k < columns; ++k) {
      yp = ym = y;
      yp[k] += h;
      ym[k] -= h;
      EXPECT_EQ(sys.rhs(0.5, yp.data(), fp.data()), 0) << sys.failure().reason;
      EXPECT_EQ(sys.rhs(0.5, ym.data(), fm.data()), 0) << sys.failure().reason;
      for (int r = 0; r < N; ++r) A(r, k) = (fp[r] - fm[r]) / (2 * h);
    }
    return A;
  };
  if (flexkane::is_field_variant(flexkane::parse_variant(info.variant))) {
    for (int iteration = 0; iteration < 20; ++iteration) {
      EXPECT_EQ(sys.rhs(0.5, y.data(), fp.data()), 0);
      const Eigen::VectorXd residual = Eigen::Map<Eigen::VectorXd>(fp.data() + m, m);
      if (residual.norm() < 1e-12 * (1 + gamma * gamma)) break;
      const Eigen::MatrixXd K = jacobian(m, 1e-7).bottomRows(m);
      const Eigen::VectorXd step = K.partialPivLu().solve(residual);
      for (int i = 0; i < m; ++i) y[i] -= step[i];
    }
    EXPECT_EQ(sys.rhs(0.5, y.data(), fp.data()), 0);
    EXPECT_LT(Eigen::Map<Eigen::VectorXd>(fp.data() + m, m).norm(), 1e-9 * (1 + gamma * gamma))
        << info.model << ": no equilibrium at gamma " << gamma;
  }
  return Eigen::EigenSolver<Eigen::MatrixXd>(jacobian(N, 1e-4)).eigenvalues();
}

struct Mode {
  double omega = INFINITY, growth = 0;  // lowest frequency, largest real part
};
Mode first_mode(const Eigen::VectorXcd& ev) {
  Mode m;
  for (int k = 0; k < ev.size(); ++k) {
    m.growth = std::max(m.growth, ev[k].real());
    if (ev[k].imag() > 1e-6) m.omega = std::min(m.omega, ev[k].imag());
  }
  return m;
}

// The Ritz model (cantilever modes) approaches the table from above as bending modes are added;
// the table is rounded to 4 decimals. Measured (docs/prescribed_motion.md): present 3x5 within
// 3.0e-3 at gamma 2 and 10; at gamma 50 the shape departs far from the cantilever modes (3x5 is
// 16 % high at delta 0), and an on-demand present 2x16 is within 6.3e-3. Held at 3.5e-3 and 8e-3.
// The classical method has no stiffening: past gamma = 3.516 it has a real positive eigenvalue,
// whatever the hub radius.
TEST(PrescribedMotion, ChordwiseFrequenciesAgainstChungAndYooTable2) {
  const fk_model_info* present = flexkane::find_shipped_kernel("present_3x5");
  const fk_model_info* classical = flexkane::find_shipped_kernel("classical_3x5");
  ASSERT_TRUE(present && classical);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double ref = kTable2[i][j];
      const Mode p = first_mode(spectrum(*present, kDelta[i], kGamma[j]));
      EXPECT_LT(p.growth, 1e-8 * ref) << "a steady spin is neutrally stable";
      EXPECT_GT(p.omega, ref - 5e-5) << "a Ritz model is stiffer than the converged one";
      if (kGamma[j] < 20) {
        EXPECT_NEAR(p.omega / ref, 1.0, 3.5e-3) << "delta " << kDelta[i] << " gamma " << kGamma[j];
      }
      const Mode c = first_mode(spectrum(*classical, kDelta[i], kGamma[j]));
      if (kGamma[j] > 3.516)
        EXPECT_GT(c.growth, 1.0) << "classical diverges at gamma " << kGamma[j];
      else
        EXPECT_LT(c.growth, 1e-8 * ref);
    }
}

// The field models under the same steady spin, linearized about the stretched beam at rest, against
// the same table and beside present's with the same modes. The table is a small-strain model
// (linearized about the undeformed beam); the field models keep the geometry of the stretched beam,
// so they depart from it by the order of the steady strain at the root, eps = gamma^2 (delta +
// 1/2) / alpha^2 (4e-4 at gamma 2, delta 0; 0.11 at gamma 10, delta 5), from below. Measured, 3x5
// (consistent and nonlinear alike to 3e-3 up to gamma 10): f / present - 1 = -0.30 eps to -0.66 eps;
// against the table -2.8e-4 (gamma 2, delta 0) to -3.1e-2 (gamma 10, delta 5, eps = 0.11). At gamma
// 50 (eps = 0.26 to 2.8) nonlinear stays neutrally stable (8.349, 33.83, 50.41 against 7.334,
// 41.23, 74.00); consistent, whose energy is a degree-4 expansion, has a real positive eigenvalue
// there (its equilibrium is out of its domain) and is not checked.
TEST(PrescribedMotion, FieldModelsChordwiseFrequenciesAgainstChungAndYooTable2) {
  const fk_model_info* present = flexkane::find_shipped_kernel("present_3x5");
  ASSERT_NE(present, nullptr);
  for (const char* model : {"consistent_3x5", "nonlinear_3x5"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr) << model;
    const bool exact = std::string(model) == "nonlinear_3x5";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double ref = kTable2[i][j];
        const double eps = kGamma[j] * kGamma[j] * (kDelta[i] + 0.5) / (70.0 * 70.0);
        if (kGamma[j] > 20 && !exact) continue;
        const Mode f = first_mode(spectrum(*info, kDelta[i], kGamma[j]));
        const Mode p = first_mode(spectrum(*present, kDelta[i], kGamma[j]));
        std::printf(
            "%s delta %g gamma %g (eps %.3g): %.5f, present %.5f, table %.4f: %+.2e of the table, %+.2f eps "
            "of present\n",
            model, kDelta[i], kGamma[j], eps, f.omega, p.omega, ref, f.omega / ref - 1,
            (f.omega / p.omega - 1) / eps);
        EXPECT_LT(f.growth, 1e-6 * ref) << model << ": a steady spin is neutrally stable";
        if (kGamma[j] > 20) continue;
        EXPECT_LT(f.omega, p.omega) << model << ": the stretched beam is softer than the small-strain model";
        EXPECT_LT(p.omega - f.omega, eps * p.omega)
            << model << " delta " << kDelta[i] << " gamma " << kGamma[j];
        EXPECT_NEAR(f.omega / ref, 1.0, 3.5e-3 + eps)
            << model << " delta " << kDelta[i] << " gamma " << kGamma[j];
      }
  }
}

TEST(PrescribedMotion, ChordwiseFrequenciesAtHighSpinOnDemand) {
#ifdef FLEXKANE_GEN_EXE
  const flexkane::ModelId r{.variant = flexkane::Variant::present, .n_stretch = 2, .n_bending = 16,
                                  .loads = {false, false, false}};
  flexkane::KernelOptions o;
  o.generator = {FLEXKANE_GEN_EXE};
  const fk_model_info& fine = flexkane::find_kernel(r, o);
  const fk_model_info* coarse = flexkane::find_shipped_kernel("present_3x5");
  ASSERT_NE(coarse, nullptr);
  for (int i = 0; i < 3; ++i) {
    const double ref = kTable2[i][2];
    const Mode p = first_mode(spectrum(fine, kDelta[i], kGamma[2]));
    const Mode q = first_mode(spectrum(*coarse, kDelta[i], kGamma[2]));
    EXPECT_LT(p.growth, 1e-7 * ref);
    EXPECT_GT(p.omega, ref - 5e-5);
    EXPECT_LT(p.omega, q.omega) << "more bending modes come closer (from above)";
    EXPECT_NEAR(p.omega / ref, 1.0, 8e-3) << "delta " << kDelta[i] << " gamma 50";
  }
#else
  GTEST_SKIP() << "this build has no generator (FLEXKANE_GEN_EXE undefined)";
#endif
}

// ---------------------------------------------------------------- scenes

const std::string kPrescribed = R"(
[beam]
rho = 1.2
EI = 1.4e4
EA = 2.8e7
L = 10.0
[motion]
type = "prescribed"
hub_radius = 0.5
[motion.angular_velocity]
history = "spin-up"
final = 6.0
duration = 15.0
[output]
t_end = 20.0
)";

std::string error_of(const std::string& text) {
  try {
    flexkane::parse_scene(text, "spin.toml");
  } catch (const flexkane::SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(PrescribedMotion, SceneReadsTheMotionTable) {
  const Scene s = flexkane::parse_scene(kPrescribed, "spin.toml");
  EXPECT_EQ(s.motion.kind, Motion::Kind::prescribed);
  EXPECT_EQ(s.motion.given, Motion::Given::angular_velocity);
  EXPECT_EQ(s.motion.history.kind, TimeHistory::Kind::spin_up);
  EXPECT_DOUBLE_EQ(s.motion.history.amplitude, 6.0);
  EXPECT_DOUBLE_EQ(s.motion.history.t_rise, 15.0);
  EXPECT_DOUBLE_EQ(s.motion.hub_radius, 0.5);
  const Scene free = flexkane::parse_scene(with(kPrescribed, "type = \"prescribed\"\nhub_radius = 0.5\n[motion.angular_velocity]\nhistory = \"spin-up\"\nfinal = 6.0\nduration = 15.0\n", "type = \"free\"\n"), "free.toml");
  EXPECT_EQ(free.motion.kind, Motion::Kind::free);
  const Scene angle = flexkane::parse_scene(
      with(kPrescribed, "[motion.angular_velocity]\nhistory = \"spin-up\"\nfinal = 6.0\nduration = 15.0\n",
           "[motion.angle]\nhistory = \"cosine-pulse\"\nmax = 0.5\nduration = 4.0\n"),
      "angle.toml");
  EXPECT_EQ(angle.motion.given, Motion::Given::angle);
}

// Bad combinations are refused (exit 2 at the command line) with the file, line and key.
TEST(PrescribedMotion, BadCombinationsNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with(kPrescribed, "hub_radius = 0.5", "hub_radius = -1.0"),
       "spin.toml:9: motion.hub_radius: expected a hub radius >= 0 m; got -1"},
      {kPrescribed + "[initial]\nomega = 2.0\n",
       "spin.toml:17: initial.omega: contradicts motion.type = \"prescribed\" (line 8), which sets the rigid velocities; give initial x, y and theta only"},
      {with(kPrescribed, "history = \"spin-up\"\nfinal = 6.0\nduration = 15.0\n",
            "history = \"constant\"\nvalue = 6.0\nend = 5.0\n"),
       "spin.toml:10: motion.angular_velocity: the angular velocity jumps at t = 5 s (an impulsive drive); expected a "
       "continuous history"},
      {with(kPrescribed, "[motion.angular_velocity]\nhistory = \"spin-up\"\nfinal = 6.0\nduration = 15.0\n",
            "[motion.angle]\nhistory = \"table\"\ntimes = [0.0, 1.0, 30.0]\nvalues = [0.0, 1.0, 2.0]\n"),
       "motion.angle: the angle's rate jumps at t = 1 s (an impulsive drive)"},
      {with(kPrescribed, "hub_radius = 0.5", "hub_radius = 0.5\n[motion.angle]\nhistory = \"constant\"\nvalue = 1.0"),
       "motion.angle: give angular_velocity or angle, not both"},
      {with(kPrescribed, "[motion.angular_velocity]\nhistory = \"spin-up\"\nfinal = 6.0\nduration = 15.0\n", ""),
       "spin.toml:7: motion.angular_velocity: missing; a prescribed motion needs [motion.angular_velocity] (rad/s) or "
       "[motion.angle] (rad)"},
      {with(kPrescribed, "duration = 15.0", "duration = 15.0\nmax = 3.0"),
       "motion.angular_velocity.max: unknown key; expected one of: duration, final, history"},
      {with(kPrescribed, "type = \"prescribed\"", "type = \"driven\""),
       "spin.toml:8: motion.type: 'driven'; expected \"free\" or \"prescribed\""},
      {with(kPrescribed, "type = \"prescribed\"", "type = \"free\""), "unknown key; expected one of: type"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(expected), std::string::npos) << "got: " << e << "\nexpected: " << expected;
  }
}

}  // namespace

namespace {
// Issue 30 item 10: a prescribed motion's table cost O(table) on every right-hand side (a
// 50 000-point angular-velocity table took 188 s instead of 0.04 s). Its running integrals are
// computed once; the jet then bisects. The same sums in the same order: equal to the bit to
// summing the pieces one by one (the former code, written out here).
TEST(PrescribedMotion, TableJetBisectsAndEqualsThePieceByPieceSum) {
  TimeHistory tab;
  tab.kind = TimeHistory::Kind::tabulated;
  for (int i = 0; i < 2000; ++i) {
    tab.times.push_back(-0.5 + 0.01 * i);
    tab.values.push_back(std::sin(0.37 * i) + 0.001 * i);
  }
  const std::vector<double> integrals = flexkane::table_integrals(tab);
  ASSERT_EQ(integrals.size(), tab.times.size());
  for (double t = -1.0; t < 21.0; t += 0.00731) {
    double by_pieces = 0;
    for (std::size_t k = 1; k < tab.times.size(); ++k) {
      const double a = std::max(0.0, tab.times[k - 1]), b = std::min(t, tab.times[k]);
      if (b <= a) continue;
      const double slope = (tab.values[k] - tab.values[k - 1]) / (tab.times[k] - tab.times[k - 1]);
      const double va = tab.values[k - 1] + slope * (a - tab.times[k - 1]);
      const double vb = tab.values[k - 1] + slope * (b - tab.times[k - 1]);
      by_pieces += 0.5 * (va + vb) * (b - a);
    }
    const flexkane::HistoryJet j = flexkane::table_jet(tab, t, integrals);
    ASSERT_EQ(j.integral, by_pieces) << "t = " << t;
    ASSERT_EQ(j.value, flexkane::history_value(tab, t)) << "t = " << t;
    const flexkane::HistoryJet h = flexkane::history_jet(tab, t);
    ASSERT_EQ(h.integral, j.integral);
    ASSERT_EQ(h.rate, j.rate);
  }
}
}  // namespace
