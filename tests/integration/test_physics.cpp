// Whole runs against physics: the rigid limit, conservation after the loads end, the
// classical method's divergence (paper Fig. 3), mode convergence.
#include <gtest/gtest.h>

#include <cmath>

#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"
#include "history_checks.hpp"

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

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

namespace {

// A free beam on the n1 axis from (0, 0), at rest, made nearly rigid, with one load.
Scene stiff_beam(flexkane::Load load, const std::string& method = "present") {
  Scene s;
  s.file = "stiff_beam";
  s.beam = {1.0, 1e10, 1e8, 10.0};  // rho kg/m, EA N, EI N m^2, L m: omega_1 = 352 rad/s
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = 0;
  s.bending = 1;
  s.loads = {load};
  s.output = {2.0, 0.01};
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-12;
  return s;
}

flexkane::Load constant(flexkane::Load::Kind kind, double value, flexkane::Direction dir = flexkane::Direction::n1) {
  flexkane::Load l;
  l.name = kind == flexkane::Load::Kind::torque ? "torque" : "force";
  l.kind = kind;
  l.location = 0.0;
  l.direction = dir;
  l.history.kind = flexkane::TimeHistory::Kind::constant;
  l.history.amplitude = value;
  return l;
}

// docs/reference-values.md "Rigid limit": under a pure torque a free beam turns about its centre
// of mass, theta'' = T / (m L^2 / 12), and the centre does not move. The elastic deviation
// scales like the static deflection T L^2 / EI: it must stay below that scale and fall about
// tenfold when EI grows tenfold.
TEST(Physics, RigidLimitUnderTorque) {
  const double T = 10.0, m = 10.0, I = m * 100.0 / 12.0, L = 10.0;
  auto deviation = [&](double EI) {
    Scene s = stiff_beam(constant(flexkane::Load::Kind::torque, T));
    s.beam.EI = EI;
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

// A force R through the left end, fixed along n2: m a_cm = R, and the moment (L/2) x R about
// the centre turns the beam: I theta'' = -(L/2) R cos(theta) (docs/reference-values.md). The rigid
// equations are integrated here by a fine classical RK4.
TEST(Physics, RigidLimitUnderForceThroughAnEnd) {
  const double R = 1.0, m = 10.0, I = m * 100.0 / 12.0;
  const Scene s = stiff_beam(constant(flexkane::Load::Kind::force, R, flexkane::Direction::n2));
  const RunResult r = flexkane::simulate_modal(s);
  ASSERT_TRUE(r.ok) << r.reason;
  double th = 0, w = 0, t = 0;
  const double h = 1e-4;
  std::size_t row = 1;
  const std::size_t ct = r.history.column("t"), cx = r.history.column("x_left"),
                    cy = r.history.column("y_left"), cth = r.history.column("theta");
  auto acc = [&](double theta) { return -5.0 * R * std::cos(theta) / I; };
  while (row < r.history.rows.size()) {
    // RK4 on (theta, w)
    const double k1t = w, k1w = acc(th);
    const double k2t = w + 0.5 * h * k1w, k2w = acc(th + 0.5 * h * k1t);
    const double k3t = w + 0.5 * h * k2w, k3w = acc(th + 0.5 * h * k2t);
    const double k4t = w + h * k3w, k4w = acc(th + h * k3t);
    th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
    w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    t += h;
    if (std::abs(t - r.history.rows[row][ct]) < 0.5 * h) {
      const auto& q = r.history.rows[row];
      const double ycm = 0.5 * R / m * t * t;
      // Elastic scale: R L^3 / EI = 1e-5 m, R L^2 / EI = 1e-6 rad.
      EXPECT_NEAR(q[cth], th, 1e-6) << "t " << t;
      EXPECT_NEAR(q[cx], 5.0 - 5.0 * std::cos(th), 1e-5) << "t " << t;
      EXPECT_NEAR(q[cy], ycm - 5.0 * std::sin(th), 1e-5) << "t " << t;
      ++row;
    }
  }
}

// Torque-free flight after the loads end (Problem 2, t > t_f = 5 s): linear momentum (frame
// N), angular momentum about O* and energy are constant up to the truncation. The kernels
// evaluate them to second order in the elastic coordinates while the equations keep first
// order, so their drift must scale at least like the square of the deformation: in the
// small-deflection regime (0.1 and 0.025 of the paper's load; tip 0.34 m and 0.08 m) a load 4
// times smaller must give a drift more than 8 times smaller (measured: 16 to 180 times). At
// the paper's load the response is strongly nonlinear (spin-stiffened, tip 3.3 m = L/3).
TEST(Physics, ConservationAfterTheLoadsEndScalesWithTheTruncation) {
  auto drift = [](double scale) {
    Scene s = scene("problem2.toml");
    for (auto& l : s.loads)
      if (l.history.kind != flexkane::TimeHistory::Kind::scaled) l.history.amplitude *= scale;
    const RunResult r = flexkane::simulate_modal(s);
    EXPECT_TRUE(r.ok) << r.reason;
    return flexkane_test::drift_of_conserved(r.history, 5.0, false);
  };
  const auto full = drift(1.0), big = drift(0.1), small = drift(0.025);
  const char* names[] = {"linear momentum n1", "linear momentum n2", "angular momentum", "energy"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(big[i], 0.0) << names[i];
    EXPECT_GT(big[i] / small[i], 8.0) << names[i] << ": drift " << big[i] << " at 0.1 of the load, " << small[i] << " at 0.025";
  }
  // At the paper's load the drift is still a small fraction of the quantity (measured: P 0.5 %
  // of 12 N s, H 0.9 % of 100 kg m^2/s, E 0.2 % of 139 J); held at twice that.
  EXPECT_LT(full[0], 0.01 * 12.0);
  EXPECT_LT(full[2], 0.02 * 100.0);
  EXPECT_LT(full[3], 0.004 * 139.0);
}

// Paper Fig. 3 (Problem 1 case 1, torque at the right end): the classical method diverges
// (it lacks the motion-induced stiffness; the beam spins at 15 rad/s, past its first bending
// frequency 3.8 rad/s), while the present method stays bounded.
TEST(Physics, ClassicalDivergesInProblem1Case1WhilePresentStaysBounded) {
  Scene s = scene("problem1_case1.toml");
  const RunResult present = flexkane::simulate_modal(s);
  ASSERT_TRUE(present.ok) << present.reason;
  const double bound = max_abs(column(present, "tip_lateral"));
  EXPECT_LT(bound, 0.5);
  s.method = flexkane::Method::classical;
  const RunResult classical = flexkane::simulate_modal(s);
  const double grown = max_abs(column(classical, "tip_lateral"));
  // It diverges: the run stops by a divergence criterion (measured: the step collapses at
  // 3.21 s, tip 0.43 m and growing, against the present method's bounded 0.26 m).
  EXPECT_FALSE(classical.ok) << "classical reached " << grown << " m and did not diverge";
  EXPECT_TRUE(classical.failure == "step_floor" || classical.failure == "not_finite") << classical.reason;
  EXPECT_GT(classical.t_reached, 1.0) << classical.reason;
  EXPECT_GT(grown, bound);
}

// Mode convergence (Problem 1, cases 1-3): 2 stretch + 3 bending modes (the paper's set)
// against 3 + 5. Measured differences of the tip deflection, max over time: case 1 0.010 m of
// 0.27 m, case 2 0.0004 m of 0.69 m, case 3 0.0017 m of 0.05 m (and, measured in the paper
// report's mode table, not here: 2x5 to 3x5 changes less than 4e-5 m, the third stretch mode adds
// nothing). The asserts hold each at twice that.
TEST(Physics, ModeConvergenceProblem1) {
  const double tol[] = {0.02, 0.001, 0.0035};
  for (int c = 1; c <= 3; ++c)
    for (const char* v : {"present", "present-sym"}) {
      Scene s = scene("problem1_case" + std::to_string(c) + ".toml");
      s.method = flexkane::choice_named<flexkane::Method>(v);
      const RunResult a = flexkane::simulate_modal(s);
      s.stretch = 3;
      s.bending = 5;
      const RunResult b = flexkane::simulate_modal(s);
      ASSERT_TRUE(a.ok && b.ok) << v << " case " << c;
      const auto ta = column(a, "tip_lateral"), tb = column(b, "tip_lateral");
      double d = 0;
      for (std::size_t i = 0; i < ta.size(); ++i) d = std::max(d, std::abs(ta[i] - tb[i]));
      EXPECT_LT(d, tol[c - 1]) << v << " case " << c;
    }
}

// Problem 2 (a very flexible beam, tip deflection a third of L): the present method with
// more than three bending modes fails early, because M(q) goes singular (det M / det M0 -> 0):
// the left-end frame's cantilever modes imitate the rigid lateral motions in the mass sense,
// cond(M0) grows from 4e3 (one mode) to 9e4 (three) and 4e5 (five), and the first-order M1(q)
// in the rigid columns tips it over (docs/spec.md). present-sym, with the symmetric first-order Gram
// matrix, integrates every set tried.
TEST(Physics, Problem2LargerModeSetsFailForPresentNotForPresentSym) {
  Scene s = scene("problem2.toml");
  const RunResult paper_set = flexkane::simulate_modal(s);
  EXPECT_TRUE(paper_set.ok) << paper_set.reason;
  s.stretch = 3;
  s.bending = 5;
  const RunResult larger = flexkane::simulate_modal(s);
  EXPECT_FALSE(larger.ok);
  EXPECT_LT(larger.t_reached, 2.0);
  EXPECT_LT(larger.extra["state_at_failure"]["mass_det_ratio"].get<double>(), 1e-3) << larger.reason;
  s.method = flexkane::Method::present_sym;
  const RunResult sym = flexkane::simulate_modal(s);
  EXPECT_TRUE(sym.ok) << sym.reason;
}

// The other steppers give rkf45's answer: the implicit ones (msbdf, rk4imp, bsimp, sdirk4) fed by the
// generated Jacobians, and the explicit rk8pd and rkck.
TEST(Physics, ImplicitSteppersAgreeWithRkf45) {
  Scene s = scene("problem1_case3.toml");
  s.output.t_end = 3.0;
  const RunResult ref = flexkane::simulate_modal(s);
  ASSERT_TRUE(ref.ok) << ref.reason;
  for (const char* st : {"msbdf", "rk4imp", "bsimp", "sdirk4", "rk8pd", "rkck"}) {
    s.integrator.stepper = flexkane::choice_named<flexkane::Stepper>(st);
    const RunResult r = flexkane::simulate_modal(s);
    ASSERT_TRUE(r.ok) << st << ": " << r.reason;
    const auto a = column(ref, "tip_lateral"), b = column(r, "tip_lateral");
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-6) << st << " sample " << i;
    if (std::string(st) == "msbdf" || std::string(st) == "rk4imp" || std::string(st) == "bsimp" ||
        std::string(st) == "sdirk4") {
      EXPECT_GT(r.extra["jacobian_evals"].get<long>(), 0) << st;
    }
  }
}

}  // namespace

namespace {

// The classical method in every Problem 1 case (the beam spins up to 15 rad/s, four times its
// first cantilever bending frequency): with 2x3 and with 3x5 modes it fails, so its mode
// convergence cannot be measured on these problems (measured: case 2 at 1.7 s and 1.1 s,
// case 3 at 4.1 s and 3.2 s for 2x3 and 3x5).
TEST(Physics, ClassicalFailsInEveryProblem1Case) {
  for (int c = 1; c <= 3; ++c)
    for (auto [ns, nb] : {std::pair{2, 3}, std::pair{3, 5}}) {
      Scene s = scene("problem1_case" + std::to_string(c) + ".toml");
      s.method = flexkane::Method::classical;
      s.stretch = ns;
      s.bending = nb;
      const RunResult r = flexkane::simulate_modal(s);
      EXPECT_FALSE(r.ok) << "case " << c << " " << ns << "x" << nb;
      EXPECT_LT(r.t_reached, 10.0) << "case " << c << " " << ns << "x" << nb;
    }
}

// Quasi-static stretch (condensed): the axial frequencies leave the integration, so far fewer
// steps (measured 2.7 to 12 times fewer; rkf45's step count for the dynamic stretch modes jumps
// by up to 2x with rounding and tolerance, the axial modes setting the step, so 2x is asserted);
// the tip deflection stays within 0.5 mm of the dynamic treatment in Problem 1 (measured
// 0.16 mm, 0.014 mm, 0.010 mm for cases 1-3).
TEST(Physics, QuasiStaticStretchCutsStepsAndKeepsTheDeflection) {
  for (int c = 1; c <= 3; ++c) {
    Scene s = scene("problem1_case" + std::to_string(c) + ".toml");
    const RunResult dyn = flexkane::simulate_modal(s);
    s.stretch_treatment = flexkane::StretchTreatment::quasi_static;
    const RunResult qs = flexkane::simulate_modal(s);
    ASSERT_TRUE(dyn.ok && qs.ok) << qs.reason;
    EXPECT_LT(qs.steps * 2, dyn.steps) << "case " << c;
    const auto a = column(dyn, "tip_lateral"), b = column(qs, "tip_lateral");
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
    EXPECT_LT(d, 5e-4) << "case " << c;
  }
}

}  // namespace
