// Linear models (issue 26, docs/linear.md): A and B against central differences of the full
// model; a small perturbation's linear response against the difference of two nonlinear runs;
// steady states that satisfy the equations; cantilever frequencies at rest (reference-values.md:
// (beta_k L)^2 sqrt(EI / rho L^4), axial (2k - 1) pi / 2 sqrt(EA / rho L^2)) for the modal
// methods and the FE's convergence to them; chordwise frequencies against Chung & Yoo (J. Sound
// Vib. 249(1), 2002) Table 2 and the FE; the errors of operating points that do not exist.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/simulate.hpp"
#include "unit_scenes.hpp"

namespace {

using namespace flexkane;
using linear::LinearModel;
using linear::Mode;

// A beam spun at a prescribed constant rate omega on hub radius r (no loads), of method m.
Scene spinning(const Beam& beam, double r, double omega, Method m, int stretch, int bending) {
  Scene s;
  s.file = "<test>";
  s.beam = beam;
  s.method = m;
  s.stretch = stretch;
  s.bending = bending;
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.hub_radius = r;
  s.motion.history.kind = TimeHistory::Kind::constant;
  s.motion.history.amplitude = omega;
  s.output.t_end = 1;
  return s;
}

Beam problem1_beam() { return {1.2, 70e9 * 4e-4, 70e9 * 2e-7, 10.0, 2e-7 / 4e-4}; }

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

const Mode& mode_of(const std::vector<Mode>& modes, const std::string& kind, int order) {
  for (const Mode& m : modes)
    if (m.kind == kind && m.order == order) return m;
  static const Mode none;
  ADD_FAILURE() << "no " << kind << " mode " << order;
  return none;
}

// A against central differences of ModalSystem::rhs (the free model) per column, relative to the
// column's size; B against the rhs of scenes whose load j is moved by +-h (constant histories).
void check_free_A_and_B(Scene scene, double T) {
  linear::LinearizeOptions o;
  o.at = T;
  const LinearModel lm = linear::linearize(scene, o);
  const fk_model_info& info = find_kernel(kernel_request(scene, true));
  const Eigen::MatrixXd Acd = linear::central_difference_A(info, scene, T, lm.point.state);
  for (int k = 0; k < lm.A.cols(); ++k) {
    const double size = std::max(lm.A.col(k).cwiseAbs().maxCoeff(), 1e-6 * max_abs(lm.A));
    EXPECT_LT((lm.A.col(k) - Acd.col(k)).cwiseAbs().maxCoeff(), 1e-5 * size)
        << scene.title << " " << lm.model << ": column " << lm.state_names[k] << " at t = " << T;
  }
  ASSERT_EQ(lm.B.cols(), static_cast<int>(scene.loads.size()));
  for (std::size_t j = 0; j < scene.loads.size(); ++j) {
    const double h = 1e-3 * (1 + std::abs(lm.point.inputs[j]));
    std::vector<double> F[2];
    for (int sign = 0; sign < 2; ++sign) {
      Scene s = scene;
      for (std::size_t i = 0; i < s.loads.size(); ++i) {
        TimeHistory c;
        c.kind = TimeHistory::Kind::constant;
        c.amplitude = lm.point.inputs[i] + (i == j ? (sign ? -h : h) : 0.0);
        s.loads[i].history = c;
      }
      ModalSystem sys(info, s);
      F[sign].resize(sys.dimension());
      ASSERT_EQ(sys.rhs(T, lm.point.state.data(), F[sign].data()), 0) << sys.failure().reason;
    }
    const double size = lm.B.col(j).cwiseAbs().maxCoeff();
    ASSERT_GT(size, 0) << "load " << scene.loads[j].name << " moves nothing";
    for (int r = 0; r < lm.B.rows(); ++r)
      EXPECT_NEAR(lm.B(r, j), (F[0][r] - F[1][r]) / (2 * h), 1e-6 * size) << "B row " << lm.state_names[r];
  }
}

TEST(Linearize, AAndBAgainstCentralDifferencesOfTheFreeModel) {
  Scene p2 = test::problem2();
  p2.title = "problem2";
  check_free_A_and_B(p2, 1.0);  // inside the torque's rise: loads, speeds and deflection all nonzero
  check_free_A_and_B(p2, 3.0);
  Scene nl = p2;
  nl.method = Method::nonlinear;
  check_free_A_and_B(nl, 1.0);
}

// Under a prescribed, accelerating spin (the spin-up of Kane et al. 1987) the elastic rows'
// Jacobian (the rigid accelerations enter through M_er a_r and its q-derivative) against central
// differences of PrescribedSystem::rhs.
TEST(Linearize, PrescribedAAgainstCentralDifferences) {
  for (Method m : {Method::present, Method::present_sym, Method::nonlinear}) {
    Scene s = spinning(problem1_beam(), 0.5, 0, m, 2, 3);
    s.motion.history = {};
    s.motion.history.kind = TimeHistory::Kind::spin_up;
    s.motion.history.amplitude = 6;
    s.motion.history.t_rise = 15;
    s.output.t_end = 20;
    linear::LinearizeOptions o;
    o.at = 5.0;
    const LinearModel lm = linear::linearize(s, o);
    const fk_model_info& info = find_kernel(kernel_request(s, true));
    ModalSystem full(info, s);
    PrescribedSystem sys(full, s);
    const int me = sys.elastic();
    std::vector<double> y = sys.integrated_state(lm.point.state), fp(sys.dimension()), fm(sys.dimension());
    // The reference is central differences of PrescribedSystem::rhs at h = 1e-6: exact for the
    // truncated variants (their f is affine in the elastic state), for the field models limited
    // by the rounding of their quadrature on this stiff beam (EA = 2.8e7 N; measured 1.4e-5).
    const double tol = is_field_variant(parse_variant(to_string(m))) ? 1e-4 : 1e-5;
    double measured = 0;
    for (int k = 0; k < 2 * me; ++k) {
      std::vector<double> yp = y, ym = y;
      const double h = 1e-6;
      yp[k] += h, ym[k] -= h;
      ASSERT_EQ(sys.rhs(5.0, yp.data(), fp.data()), 0);
      ASSERT_EQ(sys.rhs(5.0, ym.data(), fm.data()), 0);
      const double size = std::max(lm.A.col(k).cwiseAbs().maxCoeff(), 1e-6 * max_abs(lm.A));
      for (int r = 0; r < 2 * me; ++r) {
        EXPECT_NEAR(lm.A(r, k), (fp[r] - fm[r]) / (2 * h), tol * size)
            << to_string(m) << " row " << r << " col " << k;
        measured = std::max(measured, std::abs(lm.A(r, k) - (fp[r] - fm[r]) / (2 * h)) / size);
      }
    }
    std::printf("%s: A against central differences of the prescribed system, %.2e of a column\n",
                to_string(m).c_str(), measured);
  }
}

// A steady state satisfies the equations: under a prescribed constant spin the elastic
// accelerations vanish there (PrescribedSystem::rhs), in a steady free spin all of udot does
// and q_e does not move (ModalSystem::rhs).
TEST(Linearize, SteadyStatesSatisfyTheEquations) {
  for (Method m : {Method::present, Method::classical, Method::consistent, Method::nonlinear}) {
    Scene s = spinning(problem1_beam(), 1.0, 3.0, m, 2, 3);
    linear::LinearizeOptions o;
    o.steady = true;
    const LinearModel lm = linear::linearize(s, o);
    EXPECT_EQ(lm.point.kind, linear::PointKind::steady_prescribed);
    const fk_model_info& info = find_kernel(kernel_request(s, true));
    ModalSystem full(info, s);
    PrescribedSystem sys(full, s);
    std::vector<double> y = sys.integrated_state(lm.point.state), dy(sys.dimension());
    ASSERT_EQ(sys.rhs(1.0, y.data(), dy.data()), 0);
    const int me = sys.elastic();
    double acc = 0;
    for (int i = 0; i < me; ++i) acc = std::max(acc, std::abs(dy[me + i]));
    // Against the centripetal acceleration of the tip, (r + L) Omega^2 = 99 m/s^2.
    EXPECT_LT(acc, 1e-9 * 99) << to_string(m);
    EXPECT_GT(lm.point.state[0], 0) << to_string(m) << ": the spinning beam is stretched";

    Scene f = s;
    f.motion = {};
    f.initial.omega = 3.0;
    const LinearModel lf = linear::linearize(f, o);
    EXPECT_EQ(lf.point.kind, linear::PointKind::steady_free);
    ModalSystem free_sys(find_kernel(kernel_request(f, true)), f);
    std::vector<double> df(free_sys.dimension());
    ASSERT_EQ(free_sys.rhs(1.0, lf.point.state.data(), df.data()), 0);
    const int n = free_sys.n();
    double d = 0;
    for (int i = 0; i < n - 3; ++i) d = std::max(d, std::abs(df[i]));
    for (int i = n; i < 2 * n; ++i) d = std::max(d, std::abs(df[i]));
    EXPECT_LT(d, 1e-9 * 50) << to_string(m) << ": udot and q_e' vanish in a steady free spin";
    EXPECT_NEAR(lf.point.state[2 * n - 2], -3.0 * 5.0, 1e-2)
        << "O circles the centre of mass, v2 = -Omega L / 2";
  }
}

// At rest the cantilever modes are the models' own basis: every method's frequencies are the
// cantilever's to rounding; the FE's converge to them with its elements.
TEST(Linearize, FrequenciesAtRestAreTheCantilevers) {
  const Beam b = problem1_beam();
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4))), wa = std::sqrt(b.EA / (b.rho * b.L * b.L));
  for (Method m : {Method::present, Method::classical, Method::consistent, Method::nonlinear}) {
    linear::LinearizeOptions o;
    o.steady = true;
    const LinearModel lm = linear::linearize(spinning(b, 0, 0, m, 3, 5), o);
    for (int k = 1; k <= 5; ++k) {
      const double bk = CantileverModes::bending_root(k);
      EXPECT_NEAR(mode_of(lm.modes, "chordwise", k).frequency / (bk * bk * w0), 1, 1e-9)
          << to_string(m) << " mode " << k;
    }
    for (int k = 1; k <= 3; ++k)
      EXPECT_NEAR(mode_of(lm.modes, "axial", k).frequency / ((2 * k - 1) * std::numbers::pi / 2 * wa), 1,
                  1e-9)
          << to_string(m) << " axial " << k;
  }
  double previous[3] = {1, 1, 1};
  for (int elements : {2, 4, 8, 16}) {
    const linear::FeSpin fe = linear::fe_spin_modes(b, 0, 0, elements);
    for (int k = 1; k <= 3; ++k) {
      const double bk = CantileverModes::bending_root(k);
      const double e = std::abs(mode_of(fe.modes, "chordwise", k).frequency / (bk * bk * w0) - 1);
      std::printf("fe %2d elements: chordwise %d relative error %.3e\n", elements, k, e);
      if (elements >= 4) {
        EXPECT_LT(e, previous[k - 1]) << "the FE converges with elements, mode " << k;
      }
      previous[k - 1] = e;
    }
  }
  EXPECT_LT(previous[0], 1e-6);
  EXPECT_LT(previous[2], 1e-4);
}

// Chung & Yoo (2002), Table 2, "Present" column: first chordwise frequency times sqrt(rho L^4 /
// EI) of a cantilever with alpha = 70 spun at gamma = Omega sqrt(rho L^4 / EI) on hub radius
// delta L (as tests/unit/test_prescribed_motion.cpp, here through linearize --steady).
const double kDelta[3] = {0, 1, 5}, kGamma[2] = {2, 10};
const double kTable2[3][2] = {{3.6196, 4.9700}, {4.3978, 13.0482}, {6.6430, 27.2660}};

TEST(Linearize, ChordwiseFrequenciesAgainstChungAndYooAndTheFe) {
  const Beam b{1.0, 70.0 * 70.0, 1.0, 1.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      const double ref = kTable2[i][j], eps = kGamma[j] * kGamma[j] * (kDelta[i] + 0.5) / (70.0 * 70.0);
      linear::LinearizeOptions o;
      o.steady = true;
      const double p =
          mode_of(linear::linearize(spinning(b, kDelta[i], kGamma[j], Method::present, 3, 5), o).modes,
                  "chordwise", 1)
              .frequency;
      const double nl =
          mode_of(linear::linearize(spinning(b, kDelta[i], kGamma[j], Method::nonlinear, 3, 5), o).modes,
                  "chordwise", 1)
              .frequency;
      const double fe =
          mode_of(linear::fe_spin_modes(b, kDelta[i], kGamma[j], 16).modes, "chordwise", 1).frequency;
      std::printf("delta %g gamma %g (eps %.2g): table %.4f present %.5f nonlinear %.5f fe(16) %.5f\n",
                  kDelta[i], kGamma[j], eps, ref, p, nl, fe);
      // The Ritz model with cantilever modes is a little stiff; the table is rounded to 4 decimals.
      EXPECT_NEAR(p / ref, 1, 3.5e-3) << "present, delta " << kDelta[i] << " gamma " << kGamma[j];
      // The FE and the nonlinear modal model keep the stretched geometry the table (small strain)
      // does not: below it by the order of the steady root strain eps (docs/prescribed_motion.md).
      EXPECT_LT(fe, ref * (1 + 1e-4));
      EXPECT_GT(fe, ref * (1 - eps));
      EXPECT_NEAR(nl / fe, 1, 3.5e-3)
          << "nonlinear against the FE, delta " << kDelta[i] << " gamma " << kGamma[j];
    }
}

// The classical method has no geometric stiffening: its lowest chordwise frequency squared falls
// as omega_1^2 - Omega^2 and the mode is lost past Omega = omega_1 (the divergence of Fig. 3).
TEST(Linearize, ClassicalLosesItsLowestModeAtTheFirstBendingFrequency) {
  const Beam b = problem1_beam();
  const double b1 = CantileverModes::bending_root(1),
               w1 = b1 * b1 * std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  linear::CampbellSpec spec;
  spec.omega_min = 0;
  spec.omega_max = 2 * w1;
  spec.count = 10;  // no rate at omega_1 itself
  spec.methods = {Method::present, Method::classical};
  Scene s = spinning(b, 0, 0, Method::present, 2, 3);
  const linear::CampbellResult r = linear::campbell(s, spec, {});
  bool classical_lost = false, present_lost = false;
  for (const auto& [method, at] : r.lost_at) {
    if (method == "classical") {
      classical_lost = std::isfinite(at);
      EXPECT_NEAR(at / w1, 1, 2e-2) << "classical loses mode 1 at omega_1";
    }
    if (method == "present") present_lost = std::isfinite(at);
  }
  EXPECT_TRUE(classical_lost);
  EXPECT_FALSE(present_lost);
  int nan_rows = 0;
  for (const auto& row : r.rows)
    if (row.method == "classical" && row.kind == "chordwise" && row.order == 1 && row.omega > w1) {
      EXPECT_TRUE(std::isnan(row.frequency)) << "Omega " << row.omega;
      ++nan_rows;
    }
  EXPECT_GT(nan_rows, 0);
  EXPECT_FALSE(r.crossings.empty()) << "present's stiffened first mode crosses 1P";
}

// A small perturbation about a steady free spin: the linear model's response against the
// difference of two nonlinear runs (one from the steady state, one from it moved by dx, with a
// small torque dw), over a few periods of the first mode. RK4 at a fixed step for both.
TEST(Linearize, SmallPerturbationAgainstTwoNonlinearRuns) {
  Scene s = spinning(problem1_beam(), 0, 0, Method::present, 2, 3);
  s.motion = {};
  s.initial.omega = 1.0;
  Load torque;
  torque.name = "torque";
  torque.kind = Load::Kind::torque;
  torque.location = s.beam.L;
  torque.history.kind = TimeHistory::Kind::constant;
  torque.history.amplitude = 1.0;
  torque.history.t_start =
      100;  // zero over the scene's run (1 s) and the test's (4 s): the steady spin exists
  s.loads = {torque};
  linear::LinearizeOptions o;
  o.steady = true;
  const LinearModel lm = linear::linearize(s, o);
  const fk_model_info& info = find_kernel(kernel_request(s, true));
  const int N = static_cast<int>(lm.A.rows());
  const double dw = 0.5;  // N m
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(N);
  dx[2] = 1e-4;  // q2_1, m
  Scene pushed = s;
  pushed.loads[0].history.t_start = 0;
  pushed.loads[0].history.amplitude = dw;
  ModalSystem base(info, s), moved(info, pushed);
  const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(lm.point.state.data(), N);
  Eigen::VectorXd ya = x0, yb = x0 + dx, z = dx, k[4], l[4];
  auto F = [&](ModalSystem& sys, double t, const Eigen::VectorXd& y) {
    Eigen::VectorXd d(N);
    EXPECT_EQ(sys.rhs(t, y.data(), d.data()), 0);
    return d;
  };
  const Eigen::VectorXd Bw = lm.B.col(0) * dw;
  auto G = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return lm.A * x + Bw; };
  const double h = 2e-4, t_end = 4.0;  // two periods of the stiffened first mode (~3.9 rad/s)
  double worst = 0, biggest = 0;
  for (double t = 0; t < t_end - 1e-12; t += h) {
    k[0] = F(base, t, ya), k[1] = F(base, t, ya + h / 2 * k[0]), k[2] = F(base, t, ya + h / 2 * k[1]),
    k[3] = F(base, t, ya + h * k[2]);
    ya += h / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
    k[0] = F(moved, t, yb), k[1] = F(moved, t, yb + h / 2 * k[0]), k[2] = F(moved, t, yb + h / 2 * k[1]),
    k[3] = F(moved, t, yb + h * k[2]);
    yb += h / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
    l[0] = G(z), l[1] = G(z + h / 2 * l[0]), l[2] = G(z + h / 2 * l[1]), l[3] = G(z + h * l[2]);
    z += h / 6 * (l[0] + 2 * l[1] + 2 * l[2] + l[3]);
    const double tip_nl = (lm.C.row(0) * (yb - ya))(0), tip_lin = (lm.C.row(0) * z)(0);
    worst = std::max(worst, std::abs(tip_nl - tip_lin));
    biggest = std::max(biggest, std::abs(tip_nl));
  }
  std::printf("small perturbation: max tip deviation %.4e m, linear model off by %.3e m (%.2e of it)\n",
              biggest, worst, worst / biggest);
  EXPECT_GT(biggest, 1e-4);
  // The difference is second order in the perturbation (measured 1.8e-3 of the response: the
  // torque's spin-up, 0.005 rad/s over the 4 s, changes the centrifugal stiffening).
  EXPECT_LT(worst, 1e-2 * biggest);
}

TEST(Linearize, OperatingPointsThatDoNotExistAreInputErrors) {
  Scene p2 = test::problem2();
  linear::LinearizeOptions o;
  o.at = 16;  // after t_end = 15
  try {
    linear::linearize(p2, o);
    FAIL() << "T outside the run";
  } catch (const InputError& e) {
    EXPECT_EQ(e.origin, "--at");
  }
  o.at = -1;
  EXPECT_THROW(linear::linearize(p2, o), InputError);
  o.at.reset();
  o.steady = true;
  Scene torqued = p2;
  torqued.loads.resize(1);
  torqued.loads[0].history = {};
  torqued.loads[0].history.kind = TimeHistory::Kind::constant;
  torqued.loads[0].history.amplitude = 5;
  try {
    linear::linearize(torqued, o);
    FAIL() << "a free beam under a constant torque has no steady state";
  } catch (const InputError& e) {
    EXPECT_EQ(e.origin, "--steady");
    EXPECT_NE(std::string(e.what()).find("no steady state"), std::string::npos) << e.what();
  }
  if (linear::have_fe()) {
    Scene fe = torqued;  // the FE's linear model refuses the same point, before any FE run
    fe.method = Method::fe;
    try {
      linear::linearize(fe, o);
      FAIL() << "fe: a free beam under a constant torque has no steady state";
    } catch (const InputError& e) {
      EXPECT_EQ(e.origin, "--steady");
    }
  }
  linear::CampbellSpec c;
  c.omega_min = 5, c.omega_max = 1, c.count = 10, c.methods = {Method::present};
  EXPECT_THROW(linear::check_campbell(c), InputError);
  c.omega_min = 0, c.count = 0;
  EXPECT_THROW(linear::check_campbell(c), InputError);
}

TEST(Linearize, NpzIsAZipOfNpyFiles) {
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  const std::string z = linear::npz_bytes({linear::npz_matrix("A", m)});
  EXPECT_EQ(z.substr(0, 4), std::string("PK\x03\x04", 4));
  EXPECT_NE(z.find("A.npy"), std::string::npos);
  EXPECT_NE(z.find("'shape': (2,3)"), std::string::npos);
  const std::size_t data = z.find("\n", z.find("'descr'")) + 1;  // the header ends in a newline
  EXPECT_EQ((data - z.find("\x93NUMPY")) % 64, 0u) << "the .npy header is padded to 64 bytes";
  double first;
  std::memcpy(&first, z.data() + data, 8);
  EXPECT_EQ(first, 1.0);
  double second;
  std::memcpy(&second, z.data() + data + 8, 8);
  EXPECT_EQ(second, 2.0) << "C order";
}

}  // namespace
