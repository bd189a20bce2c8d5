// The FE's linear model (issue 26 item 2, docs/linear.md "The FE's linear model"): A and B against
// central differences of the FE's right-hand side in its turning frame; at rest the cantilever's
// (beta_k L)^2 sqrt(EI / rho L^4) (reference-values.md) and the free-free beam's, to which the FE
// converges with elements; about a prescribed steady spin the same frequencies as the Campbell
// diagram's FE (fe_spin_modes), with loads a steady state that satisfies the equations; against the
// nonlinear modal model's linearization at matching states; and a small-perturbation run of the FE
// itself against the linear model's response.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "flexkane/fe.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/run.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using namespace flexkane;
using linear::LinearModel;
using linear::Mode;

const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes";

Scene problem1(int elements) {
  Scene s = load_scene(kScenes + "/problem1_case1.toml");
  s.method = Method::fe;
  s.fe.elements = elements;
  return s;
}

// Problem 1's beam spun at a constant omega on hub radius r, of method m.
Scene spinning(double r, double omega, Method m, int elements) {
  Scene s = problem1(elements);
  s.loads.clear();
  s.method = m;
  s.stretch = 3;
  s.bending = 5;
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.hub_radius = r;
  s.motion.history = {};
  s.motion.history.kind = TimeHistory::Kind::constant;
  s.motion.history.amplitude = omega;
  s.output.t_end = 1;
  return s;
}

Load tip_torque(double value) {
  Load l;
  l.name = "tip_torque";
  l.kind = Load::Kind::torque;
  l.location = 10.0;
  l.history.kind = TimeHistory::Kind::constant;
  l.history.amplitude = value;
  return l;
}

const Mode& mode_of(const std::vector<Mode>& modes, const std::string& kind, int order) {
  for (const Mode& m : modes)
    if (m.kind == kind && m.order == order) return m;
  static const Mode none;
  ADD_FAILURE() << "no " << kind << " mode " << order;
  return none;
}

// The free coordinates (the columns of A) of the point's frame.
std::vector<int> free_coordinates(int dofs, const std::vector<int>& fixed) {
  std::vector<int> out;
  for (int i = 0; i < dofs; ++i)
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) out.push_back(i);
  return out;
}

// A against central differences of fe_frame_rhs, each column relative to its size, and B against
// the rhs of scenes whose load is moved by +-1 (the generalized forces are linear in the loads).
double check_A_and_B(const Scene& scene, double T) {
  linear::LinearizeOptions o;
  o.at = T;
  const LinearModel lm = linear::linearize(scene, o);
  const linear::FePoint p = linear::fe_operating_point(scene, o);
  const int n = static_cast<int>(p.x.size() / 2);
  const std::vector<int> idx = free_coordinates(n, p.frame.fixed);
  const int F = static_cast<int>(idx.size());
  EXPECT_EQ(lm.A.rows(), 2 * F);
  EXPECT_LT((lm.A - linear::fe_frame_jacobian(scene, p.frame, T, p.x)).cwiseAbs().maxCoeff(),
            1e-9 * lm.A.cwiseAbs().maxCoeff());
  double worst = 0;
  for (int k = 0; k < 2 * F; ++k) {
    const int i = (k < F ? 0 : n) + idx[k % F];
    const double h = 1e-6 * (idx[k % F] % 4 < 2 ? scene.beam.L : 1.0);
    Eigen::VectorXd xp = p.x, xm = p.x;
    xp[i] += h;
    xm[i] -= h;
    const Eigen::VectorXd d =
        (linear::fe_frame_rhs(scene, p.frame, T, xp) - linear::fe_frame_rhs(scene, p.frame, T, xm)) / (2 * h);
    Eigen::VectorXd col(2 * F);
    for (int a = 0; a < F; ++a) col[a] = (k - F == a) ? 1.0 : 0.0, col[F + a] = d[idx[a]];
    const double size = std::max(lm.A.col(k).cwiseAbs().maxCoeff(), 1e-6 * lm.A.cwiseAbs().maxCoeff());
    Eigen::Index row = 0;
    const double e = (lm.A.col(k) - col).cwiseAbs().maxCoeff(&row) / size;
    if (e > worst && std::getenv("FK_DEBUG"))
      std::printf("col %d (%s) row %d (%s): A %.9g cd %.9g size %.3g\n", k, lm.state_names[k].c_str(),
                  int(row), lm.state_names[row].c_str(), lm.A(row, k), col[row], size);
    worst = std::max(worst, e);
  }
  for (std::size_t j = 0; j < scene.loads.size(); ++j) {
    Eigen::VectorXd f[2];
    for (int sign = 0; sign < 2; ++sign) {
      Scene s = scene;
      s.loads[j].history = {};
      s.loads[j].history.kind = TimeHistory::Kind::constant;
      s.loads[j].history.amplitude = lm.point.inputs[j] + (sign ? -1.0 : 1.0);
      f[sign] = linear::fe_frame_rhs(s, p.frame, T, p.x);
    }
    const double size = lm.B.col(j).cwiseAbs().maxCoeff();
    EXPECT_GT(size, 0) << "load " << scene.loads[j].name << " moves nothing";
    for (int a = 0; a < F; ++a)
      EXPECT_NEAR(lm.B(F + a, j), (f[0][idx[a]] - f[1][idx[a]]) / 2, 1e-6 * size) << lm.state_names[F + a];
  }
  return worst;
}

TEST(FeLinear, AAndBAgainstCentralDifferencesOfTheFeEquations) {
  // Free flight under Problem 1's torque at t = 2 s (spinning, deflected, loaded).
  const double free = check_A_and_B(problem1(6), 2.0);
  EXPECT_LT(free, 1e-6);
  // The spin-up of Kane et al. (1987) at t = 5 s: a driven root, accelerating.
  Scene spin = load_scene(kScenes + "/spinup_kane1987.toml");
  spin.method = Method::fe;
  spin.fe.elements = 6;
  const double driven = check_A_and_B(spin, 5.0);
  EXPECT_LT(driven, 1e-6);
  // A pinned root with a torsional spring and damper (issue 27), under a tip force along a2.
  Scene pinned = problem1(6);
  pinned.root.kind = Root::Kind::pinned;
  pinned.root.stiffness = 2000;
  pinned.root.damping = 300;
  pinned.loads[0].direction = Direction::a2;
  pinned.loads[0].kind = Load::Kind::force;
  const double pin = check_A_and_B(pinned, 2.0);
  EXPECT_LT(pin, 1e-6);
  std::printf(
      "A against central differences of the FE's equations (max over columns, relative): free %.2e, "
      "driven %.2e, pinned %.2e\n",
      free, driven, pin);
}

// At rest: a beam on a hub at Omega = 0 is the cantilever; the free beam (Problem 1 at t = 0) is the
// free-free beam with its three rigid modes.
TEST(FeLinear, AtRestTheCantileverAndTheFreeFreeBeam) {
  const Beam b = problem1(2).beam;
  const double scale = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  const double cantilever[3] = {1.8751040687119611, 4.6940911329741745, 7.8547574382376126};
  const double free_free[3] = {4.7300407448627040, 7.8532046240958376, 10.995607838001671};
  double previous = 1;
  for (int e : {2, 4, 8, 16}) {
    const LinearModel lm = linear::linearize(spinning(0, 0, Method::fe, e), {});
    const double err =
        std::abs(mode_of(lm.modes, "chordwise", 1).frequency / (cantilever[0] * cantilever[0] * scale) - 1);
    std::printf("FE %2d elements at rest, cantilever mode 1: relative error %.2e\n", e, err);
    EXPECT_LT(err, previous);
    previous = err;
  }
  EXPECT_LT(previous, 1e-6);
  const LinearModel lm = linear::linearize(spinning(0, 0, Method::fe, 16), {});
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mode_of(lm.modes, "chordwise", k + 1).frequency / (cantilever[k] * cantilever[k] * scale), 1,
                1e-4);
  const LinearModel ff = linear::linearize(problem1(16), {});
  int rigid = 0;
  for (const Mode& m : ff.modes) rigid += m.kind == "rigid";
  EXPECT_EQ(rigid, 3) << "two translations and a rotation";
  const fe::LinearFrequencies lf = fe::linear_frequencies(b, 16, fe::Support::free_free);
  for (int k = 0; k < 3; ++k) {
    const double f = mode_of(ff.modes, "chordwise", k + 1).frequency;
    std::printf("free-free chordwise %d: %.9f rad/s, fe::linear_frequencies %.9f, beam theory %.9f\n", k + 1,
                f, lf.bending[k], free_free[k] * free_free[k] * scale);
    EXPECT_NEAR(f, lf.bending[k], 1e-8 * f) << "the FE's own undeformed frequencies";
    EXPECT_NEAR(f / (free_free[k] * free_free[k] * scale), 1, 2e-4);
  }
  EXPECT_NEAR(mode_of(ff.modes, "axial", 1).frequency, M_PI * std::sqrt(b.EA / (b.rho * b.L * b.L)),
              1e-4 * 3e3);
}

// About a prescribed steady spin: the same frequencies as the Campbell diagram's FE; with a tip
// torque the stretched, bent equilibrium satisfies the equations, and its frequencies are the
// nonlinear modal model's.
TEST(FeLinear, SteadySpinWithAndWithoutLoads) {
  linear::LinearizeOptions steady;
  steady.steady = true;
  const LinearModel lm = linear::linearize(spinning(1, 3, Method::fe, 12), steady);
  const linear::FeSpin ref = linear::fe_spin_modes(problem1(2).beam, 1, 3, 12);
  for (int k = 1; k <= 3; ++k)
    EXPECT_NEAR(mode_of(lm.modes, "chordwise", k).frequency, mode_of(ref.modes, "chordwise", k).frequency,
                1e-7 * mode_of(ref.modes, "chordwise", k).frequency);
  Scene loaded = spinning(1, 3, Method::fe, 12);
  loaded.loads = {tip_torque(300)};
  const linear::FePoint p = linear::fe_operating_point(loaded, steady);
  // The free coordinates' forces M q~'' at the point (q~' = 0), against the scale of the
  // centrifugal force rho L (r + L) Omega^2.
  const Eigen::VectorXd acc = linear::fe_frame_rhs(loaded, p.frame, p.frame.t0, p.x);
  const fe::Model model = fe::scene_model(loaded);
  const Eigen::VectorXd force = Eigen::MatrixXd(model.mass()) * acc;
  const double scale = 1.2 * 10 * 11 * 9,
               roundoff =
                   model.force_roundoff(linear::fe_to_newtonian(p.frame, p.frame.t0, p.x).head(model.dofs()));
  std::printf(
      "FE steady spin with a tip torque: |M q~''| = %.2e N, %.2e of the centrifugal force, %.2f of the FE's "
      "round-off level\n",
      force.norm(), force.norm() / scale, force.norm() / roundoff);
  EXPECT_LT(force.norm(), 10 * roundoff) << "the steady state satisfies the equations to the FE's round-off";
  EXPECT_LT(force.norm(), 1e-7 * scale);
  const LinearModel fe = linear::linearize(loaded, steady);
  EXPECT_GT(std::abs(fe.point.outputs[0]), 0.05) << "the torque bends the beam";
  Scene modal = loaded;
  modal.method = Method::nonlinear;
  const LinearModel nl = linear::linearize(modal, steady);
  std::printf("steady spin 3 rad/s, tip torque 300 N m: tip %.6f m (FE) / %.6f m (nonlinear 3x5)\n",
              fe.point.outputs[0], nl.point.outputs[0]);
  EXPECT_NEAR(fe.point.outputs[0], nl.point.outputs[0], 1e-2 * std::abs(nl.point.outputs[0]));
  for (int k = 1; k <= 3; ++k) {
    const double f = mode_of(fe.modes, "chordwise", k).frequency,
                 m = mode_of(nl.modes, "chordwise", k).frequency;
    std::printf("  chordwise %d: FE %.6f, nonlinear %.6f rad/s\n", k, f, m);
    EXPECT_NEAR(f / m, 1, 1e-3);
  }
}

// The FE's and the nonlinear modal model's linearizations at matching states: a steady free spin,
// and Problem 1 case 1 after its torque.
TEST(FeLinear, MatchesTheModalModelAtMatchingStates) {
  linear::LinearizeOptions steady;
  steady.steady = true;
  Scene spin = problem1(16);
  spin.loads.clear();
  spin.initial.omega = 2.0;
  const LinearModel fe = linear::linearize(spin, steady);
  Scene modal = spin;
  modal.method = Method::nonlinear;
  modal.stretch = 3;
  modal.bending = 5;
  const LinearModel nl = linear::linearize(modal, steady);
  for (int k = 1; k <= 3; ++k) {
    const double f = mode_of(fe.modes, "chordwise", k).frequency,
                 m = mode_of(nl.modes, "chordwise", k).frequency;
    std::printf("steady free spin 2 rad/s, chordwise %d: FE %.6f, nonlinear %.6f rad/s\n", k, f, m);
    EXPECT_NEAR(f / m, 1, k < 3 ? 1e-3 : 2e-3);
  }
  // Problem 1 case 1 after its torque (t = 12 s: spinning at 15 rad/s and vibrating), each about
  // its own run's state there.
  linear::LinearizeOptions at;
  at.at = 12.0;
  Scene p1 = problem1(16);
  const LinearModel fe12 = linear::linearize(p1, at);
  p1.method = Method::nonlinear;
  p1.stretch = 3;
  p1.bending = 5;
  const LinearModel nl12 = linear::linearize(p1, at);
  int rigid = 0;
  for (const Mode& m : fe12.modes) rigid += m.kind == "rigid";
  EXPECT_EQ(rigid, 3) << "the translations at +-i Omega and the turn (slow, off a steady state)";
  for (int k = 1; k <= 3; ++k) {
    const double f = mode_of(fe12.modes, "chordwise", k).frequency,
                 m = mode_of(nl12.modes, "chordwise", k).frequency;
    std::printf("problem 1 case 1 at t = 12 s, chordwise %d: FE %.6f, nonlinear %.6f rad/s\n", k, f, m);
    EXPECT_NEAR(f / m, 1, 2e-3);
  }
}

// The FE's own small perturbation: Problem 1's beam spinning freely at 1 rad/s, run twice, once
// with an extra tip torque (a cosine pulse of peak 0.5 N m over 2 s); the difference of the tips against the
// linear model's response x' = A x + B w from x = 0 (RK4), over 4 s.
void small_perturbation(double omega, double tolerance) {
  Scene base = problem1(8);
  base.loads = {tip_torque(0)};
  base.loads[0].history.kind = TimeHistory::Kind::cosine_pulse;  // smooth: the FE's step resolves it
  base.loads[0].history.t_final = 2;
  base.initial.omega = omega;
  base.output.t_end = 4;
  base.output.interval = 0.01;
  Scene pushed = base;
  pushed.loads[0].history.amplitude = 0.25;  // peak 0.5 N m
  const RunResult r0 = run(base), r1 = run(pushed);
  ASSERT_TRUE(r0.ok && r1.ok) << r0.reason << r1.reason;
  linear::LinearizeOptions o;
  o.at = 0.0;
  const LinearModel lm = linear::linearize(base, o);
  const Eigen::MatrixXd& A = lm.A;
  const auto Bw = [&](double t) -> Eigen::VectorXd {
    return lm.B.col(0) * load_value(pushed, pushed.loads[0], t);
  };
  const double lmax = lm.eigenvalues.cwiseAbs().maxCoeff();
  const int sub = static_cast<int>(std::ceil(0.01 * lmax / 2.0));
  const double h = 0.01 / sub;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(A.rows());
  const std::size_t col = r0.history.column("tip_lateral");
  ASSERT_EQ(r0.history.rows.size(), r1.history.rows.size());
  double err = 0, peak = 0;
  for (std::size_t row = 0; row < r0.history.rows.size(); ++row) {
    const double linear_tip = lm.C.row(0).dot(x),
                 nonlinear_tip = r1.history.rows[row][col] - r0.history.rows[row][col];
    err = std::max(err, std::abs(linear_tip - nonlinear_tip));
    peak = std::max(peak, std::abs(nonlinear_tip));
    for (int s = 0; s < sub; ++s) {
      const double t = 0.01 * static_cast<double>(row) + h * s;
      const Eigen::VectorXd k1 = A * x + Bw(t), k2 = A * (x + 0.5 * h * k1) + Bw(t + h / 2),
                            k3 = A * (x + 0.5 * h * k2) + Bw(t + h / 2), k4 = A * (x + h * k3) + Bw(t + h);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  std::printf(
      "FE small perturbation at %g rad/s: linear tip response within %.3e m of the difference of two FE "
      "runs (peak %.3e m, %.2e of it)\n",
      omega, err, peak, err / peak);
  EXPECT_GT(peak, 1e-4);
  EXPECT_LT(err, tolerance * peak);
}

TEST(FeLinear, SmallPerturbationRunOfTheFe) {
  small_perturbation(0.0, 1e-3);
  // Spinning: the reference run starts straight, not stretched, and the model is frozen at t = 0.
  small_perturbation(1.0, 1e-2);
}

}  // namespace
