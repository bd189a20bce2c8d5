// Prescribed overall motion, whole runs (issue 16, docs/prescribed_motion.md): the spin-up of
// Kane, Ryan & Banerjee (J. Guidance 10(2), 1987) -- the classical method diverges, the present
// method stays bounded and the FE reference decides which is right; the drive's work against the
// change of kinetic plus strain energy; a steady spin with a hub radius.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) {
  return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name);
}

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

// Largest difference of a column over the samples both runs have (same sampling grid).
double max_difference(const RunResult& a, const RunResult& b, const std::string& name) {
  const auto x = column(a, name), y = column(b, name);
  double d = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) d = std::max(d, std::abs(x[i] - y[i]));
  return d;
}

// The largest |W - (K + U - K0 - U0)| over the samples (the drive's work against the change of
// energy), and the final work W, J.
std::pair<double, double> energy_residual(const RunResult& r) {
  const auto W = column(r, "drive_work");
  const auto K = column(r, "kinetic_energy"), U = column(r, "strain_energy");
  double worst = 0;
  for (std::size_t i = 0; i < W.size(); ++i)
    worst = std::max(worst, std::abs(W[i] - (K[i] + U[i] - K[0] - U[0])));
  return {worst, W.back()};
}

void print_summary(const char* what, const RunResult& r) {
  std::printf("%s: ok %d (%s) t %.3f s, steps %ld, peak tip %.5f m, peak drive torque %.3f N m, cpu %.3f s\n",
              what, r.ok, r.reason.c_str(), r.t_reached, r.steps, max_abs(column(r, "tip_lateral")),
              max_abs(column(r, "drive_torque")), r.cpu_s);
}

// The FE reference at a resolution converged for these runs: on the Kane spin-up 10 elements and a
// 5 ms energy-momentum step are within 0.1 mm (tip) and 0.11 N m (drive torque) of 40 elements and
// 1 ms (measured; docs/prescribed_motion.md), at a twentieth of the cost.
RunResult fe_run(Scene s) {
  s.method = flexkane::Method::fe;
  s.fe.scheme = flexkane::FeScheme::energy_momentum;
  s.fe.elements = 10;
  s.fe.time_step = 5e-3;
  return flexkane::fe::simulate(s);
}

// Kane et al. 1987, Omega_s = 6 rad/s, T_s = 15 s (scenes/spinup_kane1987.toml): past 3.8 rad/s,
// the first bending frequency, the classical method has lost its bending stiffness and diverges;
// the present method stays bounded, and the nonlinear FE, which needs no stiffening terms, agrees
// with it. Measured: peak tip 0.574 m (present and FE), present - FE 0.69 mm and 0.19 N m of a
// 321 N m peak drive torque; the classical tip passes L at 9.17 s. Held at about three times that.
TEST(Spinup, Kane1987ClassicalDivergesPresentAgreesWithTheFe) {
  Scene s = scene("spinup_kane1987.toml");
  const RunResult present = flexkane::simulate_modal(s);
  print_summary("present", present);
  ASSERT_TRUE(present.ok) << present.reason;
  s.method = flexkane::Method::classical;
  const RunResult classical = flexkane::simulate_modal(s);
  print_summary("classical", classical);
  const RunResult fe = fe_run(scene("spinup_kane1987.toml"));
  print_summary("fe", fe);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const double peak_fe = max_abs(column(fe, "tip_lateral"));
  const double d_tip = max_difference(present, fe, "tip_lateral");
  const double d_torque = max_difference(present, fe, "drive_torque");
  std::printf("present - fe: tip %.5f m, drive torque %.4f N m\n", d_tip, d_torque);
  EXPECT_NEAR(peak_fe, 0.574, 0.01);
  EXPECT_LT(d_tip, 2e-3);
  EXPECT_LT(d_torque, 0.6);
  // The drive's torque is led by the rigid body's J Omega_dot (J = rho L^3 / 3 = 400 kg m^2,
  // Omega_dot peaks at 2 Omega_s / T_s = 0.8 rad/s^2 at T_s / 2): 320 N m.
  EXPECT_NEAR(column(present, "drive_torque")[750], 400.0 * 0.8, 1.0);
  EXPECT_FALSE(classical.ok);
  EXPECT_EQ(classical.failure, "diverged") << classical.reason;
  EXPECT_GT(classical.t_reached, 7.0);
  EXPECT_LT(classical.t_reached, 12.0);
}

// Energy balance: the drive's work equals the change of kinetic plus strain energy. For the FE's
// energy-momentum scheme it is the scheme's discrete energy balance, exact to the Newton tolerance
// (measured 1e-6 J, the history's precision). For the present method the rigid rows that give the
// drive torque are truncated to first order in the elastic coordinates, so the balance holds to
// second order: measured 1.7 J of 7203 J (2.4e-4) at Omega_s = 6 rad/s and 0.14 J of 1800 J at 3
// rad/s. Halving the spin divides the residual by 12 (the square of the deformation, ~1.9x, times
// Omega^2, 4x); a first-order error would fall 8x.
TEST(Spinup, DriveWorkIsTheChangeOfEnergy) {
  const auto residual = energy_residual;
  Scene s = scene("spinup_kane1987.toml");
  const RunResult fast = flexkane::simulate_modal(s);
  ASSERT_TRUE(fast.ok) << fast.reason;
  const RunResult fe = fe_run(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  s.motion.history.amplitude = 3.0;
  const RunResult slow = flexkane::simulate_modal(s);
  ASSERT_TRUE(slow.ok) << slow.reason;
  const auto [r_fast, w_fast] = residual(fast);
  const auto [r_slow, w_slow] = residual(slow);
  const auto [r_fe, w_fe] = residual(fe);
  std::printf("energy balance: present %.4g J of %.1f J (6 rad/s), %.4g J of %.1f J (3 rad/s); fe %.3g J of %.1f J\n",
              r_fast, w_fast, r_slow, w_slow, r_fe, w_fe);
  EXPECT_NEAR(w_fast, w_fe, 5e-4 * w_fe) << "the drives' work";
  EXPECT_LT(r_fe, 1e-8 * w_fe);
  EXPECT_LT(r_fast, 5e-4 * w_fast);
  EXPECT_GT(r_fast / r_slow, 10.0);
}

// The field models (docs/field_models.md) under the same spin-up: PrescribedSystem takes their
// kernels as they are (M_ee(q) factorized at every evaluation). Their tip deflection against the
// FE, their drive torque, and the energy balance: their rigid rows are not truncated in the
// elastic coordinates (the field models' equations are not series in them), so the drive's work
// is the change of energy to the integration's accuracy. Measured (2x3, FE 10 elements, 5 ms):
// tip off the FE by 0.91 mm (consistent) and 0.20 mm (nonlinear; present 0.65 mm), drive torque
// by 0.18 and 0.14 N m of 321, energy balance 2.1e-10 J and 7.8e-9 J of 7205 J (present: 1.7 J).
TEST(Spinup, FieldModelsOnKane1987AgreeWithTheFeAndBalanceEnergy) {
  Scene s = scene("spinup_kane1987.toml");
  const RunResult fe = fe_run(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const RunResult present = flexkane::simulate_modal(s);
  ASSERT_TRUE(present.ok) << present.reason;
  const double d_present = max_difference(present, fe, "tip_lateral");
  for (const flexkane::Method method : {flexkane::Method::consistent, flexkane::Method::nonlinear}) {
    s.method = method;
    const RunResult r = flexkane::simulate_modal(s);
    print_summary(flexkane::to_string(method).c_str(), r);
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_EQ(r.extra["motion"], "prescribed");
    const double d_tip = max_difference(r, fe, "tip_lateral");
    const double d_torque = max_difference(r, fe, "drive_torque");
    const auto [residual, work] = energy_residual(r);
    std::printf("%s - fe: tip %.5f m (present %.5f m), drive torque %.4f N m; energy %.4g J of %.1f J\n",
                flexkane::to_string(method).c_str(), d_tip, d_present, d_torque, residual, work);
    EXPECT_NEAR(max_abs(column(r, "tip_lateral")), 0.574, 0.01);
    EXPECT_LT(d_tip, method == flexkane::Method::nonlinear ? 6e-4 : 2e-3);
    if (method == flexkane::Method::nonlinear) {
      EXPECT_LT(d_tip, d_present) << "the exact law comes closer";
    }
    EXPECT_LT(d_torque, 0.6);
    EXPECT_LT(residual, 1e-10 * work);
  }
}

// Upward zero crossings of the tip deflection (less its mean) after t_from: the mean angular
// frequency, rad/s.
double chordwise_frequency(const RunResult& r, double t_from) {
  const auto t = column(r, "t"), y = column(r, "tip_lateral");
  double mean = 0;
  int count = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > t_from) {
      mean += y[k];
      ++count;
    }
  mean /= std::max(count, 1);
  std::vector<double> up;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double a = y[k - 1] - mean, b = y[k] - mean;
    if (t[k - 1] > t_from && a < 0 && b >= 0) up.push_back(t[k - 1] + (t[k] - t[k - 1]) * -a / (b - a));
  }
  EXPECT_GE(up.size(), 5u);
  return up.size() < 2 ? NAN : 2 * M_PI * (up.size() - 1) / (up.back() - up.front());
}

// Who is right where the steady strain is not small: Chung & Yoo's beam (slenderness alpha = 70,
// rho = EI = L = 1) spun up slowly to gamma = 10 on a hub of 5 L (root strain eps = 0.11), nudged
// at the tip, vibrates in the plane of rotation at a frequency that the geometrically exact FE
// puts 3.2 % below their small-strain table (27.2660) and the present method's linear model: the
// field models, which keep the stretched geometry, agree with the FE (test_prescribed_motion has
// their linearizations below the table by the order of eps). Measured (3x5; FE 10 elements, 1 ms,
// within 2e-4 of 20 elements and 0.5 ms): FE 26.411, consistent 26.414, nonlinear 26.478, present
// 27.339 rad/s.
TEST(Spinup, FieldModelsMatchTheFeWhereTheSteadyStrainIsLarge) {
  const std::string text = R"(
[beam]
rho = 1.0
EA = 4900.0
EI = 1.0
L = 1.0
[model]
method = "present"
stretch = 3
bending = 5
[motion]
type = "prescribed"
hub_radius = 5.0
[motion.angular_velocity]
history = "spin-up"
final = 10.0
duration = 10.0
[loads.nudge]
type = "torque"
at = 1.0
history = "table"
times = [10.5, 10.55, 10.6]
values = [0.0, 0.02, 0.0]
[integrator]
stepper = "rkf45"
rtol = 1.0e-9
atol = 1.0e-12
[output]
t_end = 13.0
interval = 5.0e-4
[fe]
scheme = "energy-momentum"
elements = 10
time_step = 1.0e-3
)";
  Scene s = flexkane::parse_scene(text, "alpha70.toml");
  const double table = 27.2660;  // Chung & Yoo 2002, Table 2: delta 5, gamma 10
  Scene f = s;
  f.method = flexkane::Method::fe;
  const RunResult fe = flexkane::fe::simulate(f);
  ASSERT_TRUE(fe.ok) << fe.reason;
  const double w_fe = chordwise_frequency(fe, 10.7);
  std::map<flexkane::Method, double> w;
  for (const flexkane::Method method :
       {flexkane::Method::present, flexkane::Method::consistent, flexkane::Method::nonlinear}) {
    s.method = method;
    const RunResult r = flexkane::simulate_modal(s);
    ASSERT_TRUE(r.ok) << flexkane::to_string(method) << ": " << r.reason;
    w[method] = chordwise_frequency(r, 10.7);
  }
  std::printf(
      "chordwise frequency at eps = 0.11: fe %.4f, consistent %.4f, nonlinear %.4f, present %.4f, table "
      "%.4f\n",
      w_fe, w[flexkane::Method::consistent], w[flexkane::Method::nonlinear], w[flexkane::Method::present],
      table);
  EXPECT_LT(w_fe / table - 1, -0.02) << "the stretched beam is softer than the small-strain table";
  EXPECT_GT(w[flexkane::Method::present] / w_fe - 1, 0.02) << "present is the small-strain model";
  EXPECT_NEAR(w[flexkane::Method::present] / table, 1.0, 5e-3);
  EXPECT_NEAR(w[flexkane::Method::consistent] / w_fe, 1.0, 2e-3);
  EXPECT_NEAR(w[flexkane::Method::nonlinear] / w_fe, 1.0, 8e-3);
}

// A steady spin on a hub (scenes/spin_hub_steady.toml: 4 rad/s reached in 10 s, r = 2 m): nudged at
// the tip at 12 s, the beam vibrates in the plane of rotation at its chordwise natural frequency,
// the linear value of the prescribed system at that spin (Chung & Yoo's kind, test_prescribed_motion),
// in the present method's run and in the FE's alike (measured 4.7176 and 4.7161 rad/s against
// 4.7177 linear for 2x3 and 4.7164 converged, 4x16); present and FE within 1.7 mm (peak 0.73 m)
// and 0.82 N m (peak 565 N m). The classical method, past its first bending frequency, diverges
// (its tip passes L at 8.88 s).
TEST(Spinup, SteadySpinOnAHubVibratesAtTheChordwiseFrequency) {
  Scene s = scene("spin_hub_steady.toml");
  auto frequency = [](const RunResult& r) {
    const auto t = column(r, "t"), y = column(r, "tip_lateral");
    std::vector<double> up;  // upward zero crossings after the nudge
    for (std::size_t k = 1; k < t.size(); ++k)
      if (t[k - 1] > 12.6 && y[k - 1] < 0 && y[k] >= 0) up.push_back(t[k - 1] + (t[k] - t[k - 1]) * -y[k - 1] / (y[k] - y[k - 1]));
    EXPECT_GE(up.size(), 5u);
    return 2 * M_PI * (up.size() - 1) / (up.back() - up.front());
  };
  const RunResult present = flexkane::simulate_modal(s);
  ASSERT_TRUE(present.ok) << present.reason;
  const RunResult fe = fe_run(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  // The linear chordwise frequency: the prescribed system's Jacobian at the spin, no load.
  const fk_model_info* info = flexkane::find_shipped_kernel("present_2x3");
  ASSERT_NE(info, nullptr);
  Scene quiet = s;
  quiet.loads.clear();
  flexkane::ModalSystem full(*info, quiet);
  flexkane::PrescribedSystem sys(full, quiet);
  const int N = 2 * sys.elastic();
  std::vector<double> y(sys.dimension(), 0.0), yp, ym, fp(sys.dimension()), fm(sys.dimension());
  Eigen::MatrixXd A(N, N);
  for (int k = 0; k < N; ++k) {
    yp = ym = y;
    yp[k] += 1e-6;
    ym[k] -= 1e-6;
    ASSERT_EQ(sys.rhs(20.0, yp.data(), fp.data()), 0);
    ASSERT_EQ(sys.rhs(20.0, ym.data(), fm.data()), 0);
    for (int r = 0; r < N; ++r) A(r, k) = (fp[r] - fm[r]) / 2e-6;
  }
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  double linear = INFINITY;
  for (int k = 0; k < ev.size(); ++k)
    if (ev[k].imag() > 1e-6) linear = std::min(linear, ev[k].imag());
  EXPECT_LT(max_difference(present, fe, "tip_lateral"), 5e-3);
  EXPECT_LT(max_difference(present, fe, "drive_torque"), 2.5);
  const double wp = frequency(present), wf = frequency(fe);
  std::printf("chordwise frequency: linear %.5f, present %.5f, fe %.5f rad/s\n", linear, wp, wf);
  EXPECT_NEAR(wp / linear, 1.0, 1e-3);
  EXPECT_NEAR(wf / linear, 1.0, 1e-3);
  s.method = flexkane::Method::classical;
  const RunResult classical = flexkane::simulate_modal(s);
  EXPECT_EQ(classical.failure, "diverged") << classical.reason;
  EXPECT_LT(classical.t_reached, 12.0);
}

// Bad combinations are bad input: exit 2, the key named, nothing written.
TEST(Spinup, CommandLineRefusesAnImpulsiveDrive) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(FLEXKANE_BINARY_DIR) / "test-output" / "spinup-bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/spinup_kane1987.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string t = text.str();
  t.replace(t.find("history = \"spin-up\""), 19, "history = \"table\"\ntimes = [0.0, 1.0]\nvalues = [0.0, 6.0]");
  t.replace(t.find("final = 6.0"), 11, "# final");
  t.replace(t.find("duration = 15.0"), 15, "# duration");
  std::ofstream(dir / "bad.toml") << t;
  const std::string cmd = std::string(FLEXKANE_EXE) + " simulate " + (dir / "bad.toml").string() + " --out " +
                          (dir / "out").string() + " 2> " + (dir / "err.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(dir / "err.txt");
  std::stringstream e;
  e << err.rdbuf();
  EXPECT_NE(e.str().find("motion.angular_velocity: the angular velocity jumps at t = 1 s"), std::string::npos) << e.str();
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
