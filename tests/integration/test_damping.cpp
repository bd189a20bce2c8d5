// Structural damping (issue 27, docs/damping.md): Kelvin-Voigt ([beam] eta_EI) and modal ratios
// ([damping] ratios) in the modal methods, Kelvin-Voigt in the FE. Against physics: the damping
// forces' power is -2R of the dissipation function at every state, and along a run the energy
// balance dE/dt = P_loads - 2R holds to the integration's accuracy; a clamped beam's free
// vibration decays with the modal ratio (logarithmic decrement; Kelvin-Voigt: zeta_k = eta
// omega_k / 2); the FE's Kelvin-Voigt damps no rigid motion of a prestressed beam, and its decay
// agrees with the modal models'.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/prescribed_system.hpp"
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

// Problem 2's beam (Table 1) clamped at rest (a prescribed motion that holds the root), pushed
// at its tip along a2 by a smooth 3 s pulse, then ringing freely; its first cantilever frequency
// is 1.8751^2 sqrt(EI / (rho L^4)) = 0.786 rad/s (period 8 s).
// With `pull`, an axial pull at the tip for the first second too (it excites the stretch mode).
std::string clamped(const std::string& method, const std::string& damping, double t_end = 60.0,
                    bool pull = true) {
  const std::string pull_load = R"(
[loads.pull]
type = "force"
direction = "a1"
at = 10.0
history = "smooth-trapezoid"
max = 50.0
rise = 0.5
duration = 1.0
)";
  return R"(
[beam]
rho = 1.0
EA = 1.0e4
EI = 500.0
L = 10.0
)" + damping +
         R"(
[model]
method = ")" +
         method + R"("
stretch = 1
bending = 3
[motion]
type = "prescribed"
[motion.angular_velocity]
history = "constant"
value = 0.0
[loads.push]
type = "force"
direction = "a2"
at = 10.0
history = "smooth-trapezoid"
max = 0.5
rise = 1.0
duration = 3.0
)" + (pull ? pull_load : "") +
         R"(
[integrator]
rtol = 1.0e-10
atol = 1.0e-12
[output]
t_end = )" +
         std::to_string(t_end) + R"(
interval = 0.01
[fe]
elements = 8
time_step = 2.0e-3
)";
}

Scene scene_of(const std::string& text) { return flexkane::parse_scene(text, "damping_test.toml", {}); }

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

// Gauss-Legendre on [0, L] by composite 3-point rules: int f, accurate for the modes' products.
template <class F>
double integrate(double L, F&& f) {
  const int panels = 200;
  const double h = L / panels, g = std::sqrt(0.6);
  double s = 0;
  for (int i = 0; i < panels; ++i) {
    const double m = (i + 0.5) * h, r = 0.5 * h;
    s += r * (5 * f(m - g * r) + 8 * f(m) + 5 * f(m + g * r)) / 9;
  }
  return s;
}

// R = 1/2 eta (EA int s_dot'^2 + EI int u2_dot''^2) + 1/2 sum c2_k q2dot_k^2 at the elastic speeds
// u (stretch first), with the mode functions' integrals formed here: independent of the kernels.
class Dissipation {
 public:
  Dissipation(const Scene& s, std::vector<double> c2) : s_(s), c2_(std::move(c2)) {
    const flexkane::CantileverModes modes;
    const int m = s.stretch + s.bending;
    K_ = Eigen::MatrixXd::Zero(m, m);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const bool sa = a < s.stretch, sb = b < s.stretch;
        if (sa != sb) continue;
        const int field = sa ? 1 : 2, d = sa ? 1 : 2, ma = sa ? a + 1 : a - s.stretch + 1,
                  mb = sb ? b + 1 : b - s.stretch + 1;
        K_(a, b) = (sa ? s.beam.EA : s.beam.EI) * integrate(s.beam.L, [&](double x) {
                     return modes.value(field, ma, d, x, s.beam.L) * modes.value(field, mb, d, x, s.beam.L);
                   });
      }
  }
  double operator()(const double* u) const {
    const int m = static_cast<int>(K_.rows());
    const Eigen::Map<const Eigen::VectorXd> v(u, m);
    double R = 0.5 * s_.damping.eta_EI * v.dot(K_ * v);
    for (std::size_t k = 0; k < c2_.size(); ++k) R += 0.5 * c2_[k] * u[s_.stretch + k] * u[s_.stretch + k];
    return R;
  }

 private:
  const Scene& s_;
  std::vector<double> c2_;
  Eigen::MatrixXd K_;
};

struct Case {
  std::string name, method, damping;
};
std::string case_name(const ::testing::TestParamInfo<Case>& i) { return i.param.name; }
const std::vector<Case> kCases = {
    {"present_kelvin_voigt", "present", "eta_EI = 0.05"},
    {"present_sym_kelvin_voigt", "present-sym", "eta_EI = 0.05"},
    {"classical_kelvin_voigt", "classical", "eta_EI = 0.05"},
    {"present_ratios", "present", "[damping]\nratios = [0.02, 0.1, 0.1]"},
    {"present_both", "present", "eta_EI = 0.02\n[damping]\nratios = [0.01, 0.02, 0.03]"},
};

class DampingPower : public ::testing::TestWithParam<Case> {};

// At seeded states the damping forces from the kernels (the damped model's forcing minus the same
// kernel's with the damping's parameters zero) deliver the power -2R, R from the mode functions.
TEST_P(DampingPower, TheDampingForcesPowerIsMinusTwiceTheDissipationFunction) {
  const Scene s = scene_of(clamped(GetParam().method, GetParam().damping));
  Scene bare = s;
  bare.damping = {};
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  flexkane::ModalSystem damped(info, s), undamped(info, bare);
  const int n = info.n;
  std::vector<double> q(n), u(n), fd(n), fu(n);
  std::srand(5);
  for (int trial = 0; trial < 5; ++trial) {
    for (int i = 0; i < n; ++i) {
      q[i] = 0.1 * (std::rand() / double(RAND_MAX) - 0.5);
      u[i] = std::rand() / double(RAND_MAX) - 0.5;
    }
    ASSERT_EQ(damped.forcing(0.5, q.data(), u.data(), fd.data()), FK_OK);
    ASSERT_EQ(undamped.forcing(0.5, q.data(), u.data(), fu.data()), FK_OK);
    double power = 0;
    for (int r = 0; r < n; ++r) power += (fd[r] - fu[r]) * u[r];
    for (int r = n - 3; r < n; ++r) EXPECT_EQ(fd[r] - fu[r], 0.0) << "no damping force on rigid speed " << r;
    const double R = Dissipation(s, damped.modal_dashpots())(u.data());
    ASSERT_GT(R, 0);
    EXPECT_NEAR(power / (-2 * R), 1.0, 1e-9);
  }
}

// Along a run (the clamped beam, RK4 at a fixed step on the prescribed system's state, with the
// loads' work W and the dissipated energy D = int 2R dt integrated alongside), the energy balance
// E(t) - E(0) = W(t) - D(t) holds: for the clamped linear model the energy E = kinetic + strain is
// exact, so what is left is RK4's error.
TEST_P(DampingPower, EnergyFollowsTheLoadsWorkMinusTheDissipatedEnergyAlongARun) {
  if (GetParam().method == "present-sym")
    GTEST_SKIP()
        << "present-sym's M_ee(q) has first-order terms that its second-order kinetic energy does not "
           "follow: its balance holds to degree 3 only (the power test above holds exactly)";
  const Scene s = scene_of(clamped(GetParam().method, GetParam().damping, 12.0));
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  flexkane::ModalSystem full(info, s);
  flexkane::PrescribedSystem sys(full, s);
  const flexkane::CantileverModes modes;
  const int m = sys.elastic(), d = sys.dimension();
  ASSERT_EQ(m, s.stretch + s.bending);
  // z = [y, W, D]; the tip forces' power R2 u2dot(L) + R1 u1dot(L), u1dot(L) = sum phi1_i(L) q1dot_i
  // - sum I_jk(L) q2_j q2dot_k with Eq. 10 (I_jk(L) = int phi2_j' phi2_k'; none in classical).
  const Dissipation R(s, full.modal_dashpots());
  Eigen::MatrixXd I = Eigen::MatrixXd::Zero(s.bending, s.bending);
  if (s.method != flexkane::Method::classical)
    for (int j = 0; j < s.bending; ++j)
      for (int k = 0; k < s.bending; ++k)
        I(j, k) = integrate(s.beam.L, [&](double x) {
          return modes.value(2, j + 1, 1, x, s.beam.L) * modes.value(2, k + 1, 1, x, s.beam.L);
        });
  auto load = [&](const std::string& name) -> const flexkane::Load& {
    for (const auto& l : s.loads)
      if (l.name == name) return l;
    throw std::runtime_error("no load " + name);
  };
  auto deriv = [&](double t, const std::vector<double>& z, std::vector<double>& dz) {
    dz.assign(z.size(), 0.0);
    ASSERT_EQ(sys.rhs(t, z.data(), dz.data()), 0);
    const double* u = z.data() + m;
    double tip2 = 0, tip1 = 0;
    for (int k = 0; k < s.bending; ++k)
      tip2 += modes.value(2, k + 1, 0, s.beam.L, s.beam.L) * u[s.stretch + k];
    for (int i = 0; i < s.stretch; ++i) tip1 += modes.value(1, i + 1, 0, s.beam.L, s.beam.L) * u[i];
    for (int j = 0; j < s.bending; ++j)
      for (int k = 0; k < s.bending; ++k) tip1 -= I(j, k) * z[s.stretch + j] * u[s.stretch + k];
    dz[d] = flexkane::load_value(s, load("push"), t) * tip2 + flexkane::load_value(s, load("pull"), t) * tip1;
    dz[d + 1] = 2 * R(u);
  };
  auto energy = [&](double t, const std::vector<double>& z) {
    std::vector<double> state(full.dimension()), out(FK_N_OUTPUTS);
    sys.model_state(t, z.data(), state.data());
    EXPECT_EQ(full.outputs(state.data(), out.data()), FK_OK);
    return out[FK_OUTPUT_KINETIC_ENERGY] + out[FK_OUTPUT_STRAIN_ENERGY];
  };
  std::vector<double> z(d + 2, 0.0), k1, k2, k3, k4, tmp(d + 2);
  const double h = 1e-3, E0 = energy(0, z);
  double worst = 0, work = 0;
  for (int i = 0; i < 12000; ++i) {
    const double t = i * h;
    auto at = [&](const std::vector<double>& k, double c) {
      for (int j = 0; j < d + 2; ++j) tmp[j] = z[j] + c * h * k[j];
      return tmp;
    };
    deriv(t, z, k1);
    deriv(t + h / 2, at(k1, 0.5), k2);
    deriv(t + h / 2, at(k2, 0.5), k3);
    deriv(t + h, at(k3, 1.0), k4);
    for (int j = 0; j < d + 2; ++j) z[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    worst = std::max(worst, std::abs(energy(t + h, z) - E0 - z[d] + z[d + 1]));
    work = std::max(work, std::abs(z[d]));
  }
  ASSERT_GT(work, 0.1);
  // The damping takes out a measurable part of the work (modal ratios leave the stretch mode,
  // which the pull excites, undamped), so the balance below checks the dissipation too.
  EXPECT_GT(z[d + 1], 0.1 * z[d]);
  EXPECT_LT(worst, 1e-8 * work) << "largest imbalance " << worst << " J, work " << work << " J, dissipated "
                                << z[d + 1];
  std::printf("energy balance: imbalance %.3g J of work %.3g J, dissipated %.3g J\n", worst, work, z[d + 1]);
}

INSTANTIATE_TEST_SUITE_P(Damping, DampingPower, ::testing::ValuesIn(kCases), case_name);

// Peaks (local maxima, parabola through three samples) of x after t_from.
std::vector<std::pair<double, double>> peaks(const std::vector<double>& t, const std::vector<double>& x,
                                             double t_from) {
  std::vector<std::pair<double, double>> p;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    if (t[i] < t_from || !(x[i] > x[i - 1] && x[i] >= x[i + 1])) continue;
    const double a = 0.5 * (x[i - 1] - 2 * x[i] + x[i + 1]), b = 0.5 * (x[i + 1] - x[i - 1]);
    const double s = -b / (2 * a);
    p.emplace_back(t[i] + s * (t[i + 1] - t[i]), x[i] + b * s + a * s * s);
  }
  return p;
}

// The damping ratio from the logarithmic decrement over the peaks: delta = ln(x_0 / x_N) / N,
// zeta = delta / sqrt(4 pi^2 + delta^2).
double log_decrement_ratio(const std::vector<std::pair<double, double>>& p) {
  const double delta = std::log(p.front().second / p.back().second) / double(p.size() - 1);
  return delta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + delta * delta);
}

const double kOmega1 = 1.8751040687 * 1.8751040687 * std::sqrt(500.0 / 1e4);  // rad/s

// The free vibration after the lateral pulse decays with the first mode's ratio: the cantilever
// modes are the clamped beam's own, so mode 1 decouples (the higher modes, given larger ratios, have died
// out by t = 15 s). Modal ratio 0.02 as given; Kelvin-Voigt eta = 0.05 s: zeta_1 = eta omega_1 / 2.
TEST(DampedFreeVibration, DecaysWithTheFirstModesRatio) {
  struct Row {
    std::string method, damping;
    double zeta;
  };
  for (const Row& row : {Row{"present", "[damping]\nratios = [0.02, 0.3, 0.3]", 0.02},
                         Row{"classical", "[damping]\nratios = [0.02, 0.3, 0.3]", 0.02},
                         Row{"present-sym", "[damping]\nratios = [0.02, 0.3, 0.3]", 0.02},
                         Row{"present", "eta_EI = 0.05", 0.05 * kOmega1 / 2}}) {
    SCOPED_TRACE(row.method + ": " + row.damping);
    const RunResult r = run(scene_of(clamped(row.method, row.damping, 60.0, false)));
    ASSERT_TRUE(r.ok) << r.reason;
    const auto p = peaks(column(r, "t"), column(r, "tip_lateral"), 15.0);
    ASSERT_GE(p.size(), 5u);
    EXPECT_NEAR(log_decrement_ratio(p) / row.zeta, 1.0, 2e-3);
    // The peaks' spacing is the damped period 2 pi / (omega_1 sqrt(1 - zeta^2)).
    const double period = (p.back().first - p.front().first) / double(p.size() - 1);
    EXPECT_NEAR(period * kOmega1 * std::sqrt(1 - row.zeta * row.zeta) / (2 * std::numbers::pi), 1.0, 1e-3);
  }
}

// The FE's Kelvin-Voigt force eta K_mat(q) v: zero for a rigid motion of a bent and stretched
// beam (the strains' rates vanish; the full tangent K(q) v would not), power v . f_d = 2R >= 0,
// linear and symmetric in v (a quadratic R).
TEST(FeKelvinVoigt, DampsNoRigidMotionOfAPrestressedBeamAndDissipatesPositively) {
  const Scene s = scene_of(clamped("fe", "eta_EI = 0.05"));
  const flexkane::fe::Model model = flexkane::fe::scene_model(s);
  Eigen::VectorXd q = model.straight(0.3, -0.2, 0.4);
  const int n = model.dofs();
  for (int i = 0; i < n; ++i) q[i] += 0.05 * std::sin(1.7 * i);  // bent and stretched
  const Eigen::VectorXd rigid = model.rigid_velocity(q, 0.7, -0.4, 1.3);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  const double power = model.damping_force(q, rigid, 0.05, f, nullptr, 0.0);
  Eigen::VectorXd fi;
  Eigen::SparseMatrix<double> K = model.pattern();
  model.internal_force(q, fi, &K);
  const double full = (Eigen::MatrixXd(K) * rigid).norm();
  EXPECT_LT(f.norm(), 1e-9 * 0.05 * full) << "the full tangent's K v is " << full;
  EXPECT_LT(std::abs(power), 1e-9 * 0.05 * full * rigid.norm());
  Eigen::VectorXd v(n), w(n), fv = Eigen::VectorXd::Zero(n), fw = Eigen::VectorXd::Zero(n),
                              f2 = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) v[i] = std::cos(0.9 * i), w[i] = std::sin(2.3 * i + 0.1);
  const double pv = model.damping_force(q, v, 0.05, fv, nullptr, 0.0);
  model.damping_force(q, w, 0.05, fw, nullptr, 0.0);
  model.damping_force(q, 2 * v + w, 0.05, f2, nullptr, 0.0);
  EXPECT_GT(pv, 0);
  EXPECT_NEAR(pv, v.dot(fv), 1e-12 * std::abs(pv));
  EXPECT_NEAR(w.dot(fv), v.dot(fw), 1e-10 * std::abs(v.dot(fw)) + 1e-12);
  EXPECT_LT((f2 - 2 * fv - fw).norm(), 1e-10 * f2.norm());
}

// The FE (Kelvin-Voigt, 8 elements) decays like the modal models on the clamped beam: the same
// logarithmic decrement of the first mode, and the same tip history.
TEST(FeKelvinVoigt, DecaysLikeTheModalModelOnTheClampedBeam) {
  const RunResult fe = run(scene_of(clamped("fe", "eta_EI = 0.05")));
  const RunResult modal = run(scene_of(clamped("present", "eta_EI = 0.05")));
  ASSERT_TRUE(fe.ok) << fe.reason;
  ASSERT_TRUE(modal.ok) << modal.reason;
  const auto pf = peaks(column(fe, "t"), column(fe, "tip_lateral"), 15.0);
  const auto pm = peaks(column(modal, "t"), column(modal, "tip_lateral"), 15.0);
  ASSERT_GE(pf.size(), 5u);
  EXPECT_NEAR(log_decrement_ratio(pf) / log_decrement_ratio(pm), 1.0, 5e-3);
  const std::vector<double> a = column(fe, "tip_lateral"), b = column(modal, "tip_lateral");
  double diff = 0, peak = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    peak = std::max(peak, std::abs(b[i]));
  }
  EXPECT_LT(diff, 0.01 * peak);
  // And the energy falls once the loads stop.
  const std::vector<double> E = column(fe, "energy"), t = column(fe, "t");
  double e4 = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] <= 4.0) e4 = E[i];
  EXPECT_LT(E.back(), 0.5 * e4);
}

}  // namespace

// The shipped damped slew (scenes/hub_slew_damped.toml, docs/damping.md): its keys read, the
// present method within 1 % of the FE's tip deflection (measured 0.34 % over 6 s), and both ring
// down once the torque ends at 2 s (the amplitude decays at about 0.25 1/s: the energy by e^-0.5 a
// second; without damping it stays).
TEST(ShippedDampedSlew, PresentFollowsTheFeAndBothRingDown) {
  Scene s = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/hub_slew_damped.toml");
  EXPECT_DOUBLE_EQ(s.damping.eta_EI, 1.2e-3);
  EXPECT_TRUE(s.damping.ratios.empty());
  s.output.t_end = 3.0;
  Scene fe_scene = s;
  fe_scene.method = flexkane::Method::fe;
  const RunResult modal = run(s), fe = run(fe_scene);
  ASSERT_TRUE(modal.ok) << modal.reason;
  ASSERT_TRUE(fe.ok) << fe.reason;
  const std::vector<double> a = column(modal, "tip_lateral"), b = column(fe, "tip_lateral");
  double diff = 0, peak = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    peak = std::max(peak, std::abs(b[i]));
  }
  EXPECT_LT(diff, 0.01 * peak);
  for (const RunResult* r : {&modal, &fe}) {
    const std::vector<double> t = column(*r, "t"), E = column(*r, "energy");
    double e2 = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] <= 2.0) e2 = E[i];
    EXPECT_LT(E.back(), 0.75 * e2);
  }
}
