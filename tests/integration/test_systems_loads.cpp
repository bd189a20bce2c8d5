// Distributed loads (issue 27, docs/systems.md "Distributed loads"), through the kernels and the
// runtime: the generalized forces deliver the load's power int D . v_P dx (computed here from the
// mode functions, not from the kernels), an axial load carries Eq. 10's geometric stiffness, the
// shipped wind-gust scene follows the FE and the static cantilever deflection, and a follower
// load on a pinned root follows the FE.
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

RunResult run(const Scene& s) {
  return s.method == flexkane::Method::fe ? flexkane::fe::simulate(s) : flexkane::simulate_modal(s);
}

flexkane::Load distributed(const std::string& name, flexkane::Direction d, double from, double to,
                           double value) {
  flexkane::Load l;
  l.name = name;
  l.kind = flexkane::Load::Kind::distributed;
  l.direction = d;
  l.from = from;
  l.to = to;
  l.history.kind = flexkane::TimeHistory::Kind::constant;
  l.history.amplitude = value;
  return l;
}

// A free beam of 1 m with a load in each direction on [0.3, 0.8] m (N/m).
Scene four_loads(const std::string& method, double scale = 1.0) {
  Scene s;
  s.file = "four_loads";
  s.beam = {1.0, 1e4, 5.0, 1.0};
  s.beam.I_over_S = 5.0 / 1e4;
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = 2;
  s.bending = 3;
  using flexkane::Direction;
  s.loads = {distributed("a1", Direction::a1, 0.3, 0.8, 1.5 * scale),
             distributed("a2", Direction::a2, 0.3, 0.8, -0.7 * scale),
             distributed("n1", Direction::n1, 0.3, 0.8, 0.4 * scale),
             distributed("n2", Direction::n2, 0.3, 0.8, 2.1 * scale)};
  return s;
}

// f(loads) - f(no loads) at (q, u): the loads' generalized forces, from the kernels.
Eigen::VectorXd load_forces(const std::string& method, const std::vector<double>& q,
                            const std::vector<double>& u) {
  const Scene s = four_loads(method), s0 = four_loads(method, 0.0);
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  flexkane::ModalSystem with(info, s), without(info, s0);
  Eigen::VectorXd f(info.n), f0(info.n);
  EXPECT_EQ(with.forcing(0.0, q.data(), u.data(), f.data()), FK_OK);
  EXPECT_EQ(without.forcing(0.0, q.data(), u.data(), f0.data()), FK_OK);
  return f - f0;
}

// Gauss-Legendre on [a, b] of g(x).
template <class G>
double quadrature(double a, double b, G&& g) {
  gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(64);
  double sum = 0;
  for (std::size_t i = 0; i < t->n; ++i) {
    double x, w;
    gsl_integration_glfixed_point(a, b, i, &x, &w, t);
    sum += w * g(x);
  }
  gsl_integration_glfixed_table_free(t);
  return sum;
}

class DistributedModal : public ::testing::TestWithParam<std::string> {};

// At the undeformed shape v_P = (v1 + sum phi1_i q1d_i) a1 + (v2 + sum phi2_k q2d_k + x w3) a2
// exactly (Eq. 4), so the power of the loads, sum_r F_r u_r with F from the kernels, must be
// int_a^b D . v_P dx with D resolved in A (n1, n2 by theta) -- to quadrature accuracy.
TEST_P(DistributedModal, GeneralizedForcesDeliverTheLoadsPower) {
  const Scene s = four_loads(GetParam());
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  const int n = info.n, m1 = s.stretch, m2 = s.bending;
  std::vector<double> q(n, 0.0), u(n, 0.0);
  const double theta = 0.4;
  q[n - 1] = theta;
  for (int i = 0; i < n; ++i) u[i] = 0.3 + 0.17 * i * (i % 2 ? -1 : 1);
  const Eigen::VectorXd F = load_forces(GetParam(), q, u);
  const double power = F.dot(Eigen::Map<const Eigen::VectorXd>(u.data(), n));
  const flexkane::CantileverModes modes;
  const double c = std::cos(theta), sn = std::sin(theta);
  const double D1 = 1.5 + 0.4 * c + 2.1 * sn, D2 = -0.7 - 0.4 * sn + 2.1 * c;
  const double direct = quadrature(0.3, 0.8, [&](double x) {
    double va1 = u[n - 3], va2 = u[n - 2] + x * u[n - 1];
    for (int i = 0; i < m1; ++i) va1 += modes.value(1, i + 1, 0, x, 1.0) * u[i];
    for (int k = 0; k < m2; ++k) va2 += modes.value(2, k + 1, 0, x, 1.0) * u[m1 + k];
    return D1 * va1 + D2 * va2;
  });
  EXPECT_NEAR(power, direct, 1e-11 * std::abs(direct)) << GetParam();
  ASSERT_GT(std::abs(direct), 0.1);
}

// An axial load D1 on [a, b] does work on the foreshortening u1 = -1/2 int_0^x (u2')^2 (Eq. 10):
// dF_j / dq2_k = -D1 int_a^b I_jk(x) dx, I_jk(x) = int_0^x phi2_j' phi2_k' (present, present-sym,
// and at q = 0 consistent and nonlinear, whose f''(0) = 1); the classical method has no such term.
TEST_P(DistributedModal, AnAxialLoadCarriesTheForeshorteningsGeometricStiffness) {
  const Scene s = four_loads(GetParam());
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s));
  const int n = info.n, m1 = s.stretch, m2 = s.bending;
  const flexkane::CantileverModes modes;
  const double D1 = 1.5 + 0.4;  // theta = 0: a1 = n1
  const std::vector<double> u(n, 0.0);
  for (int k = 0; k < m2; ++k) {
    std::vector<double> q(n, 0.0), qm(n, 0.0);
    // F is linear in q2 for the truncated methods and the quadratic law (the difference quotient
    // is exact) and odd in q2 for the exact law (the central one leaves O(h^2)).
    const double h = 1e-4;
    q[m1 + k] = h;
    qm[m1 + k] = -h;
    const Eigen::VectorXd dF = (load_forces(GetParam(), q, u) - load_forces(GetParam(), qm, u)) / (2 * h);
    for (int j = 0; j < m2; ++j) {
      const double expected = GetParam() == "classical" ? 0.0 : -D1 * quadrature(0.3, 0.8, [&](double x) {
        return quadrature(0.0, x, [&](double xi) {
          return modes.value(2, j + 1, 1, xi, 1.0) * modes.value(2, k + 1, 1, xi, 1.0);
        });
      });
      // The exact law's kernels take I_jk from their cumulative pass, 3 Gauss points a panel
      // (docs/field_models.md, "Quadrature orders"; measured 1.0e-6 of the entry at most here),
      // the others from tables of 12 a panel or modal integrals.
      const double rel = GetParam() == "nonlinear" ? 3e-6 : 1e-8;
      EXPECT_NEAR(dF[m1 + j], expected, 1e-8 + rel * std::abs(expected))
          << GetParam() << " j " << j << " k " << k;
    }
  }
}

// The shipped wind gust (scenes/wind_gust.toml, a blade on a stiff pivot): at the gust's hold the
// tip deflection in the root's frame is the static cantilever's under q on [a, L],
// q (3 L^4 - 4 a^3 L + a^4) / (24 EI), and every method follows the FE sample by sample.
TEST_P(DistributedModal, TheWindGustFollowsTheStaticDeflectionAndTheFe) {
  Scene s = flexkane::load_scene(kScenes + "wind_gust.toml");
  s.method = flexkane::choice_named<flexkane::Method>(GetParam());
  static const RunResult ref = [&] {
    Scene fe = s;
    fe.method = flexkane::Method::fe;
    return run(fe);
  }();
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_TRUE(ref.ok) << ref.reason;
  const std::vector<double> t = column(r, "t"), tip = column(r, "tip_lateral"),
                            tip_fe = column(ref, "tip_lateral");
  ASSERT_EQ(tip.size(), tip_fe.size());
  const double L = s.beam.L, a = s.loads[0].from, q = s.loads[0].history.amplitude;
  const double statics = q * (3 * std::pow(L, 4) - 4 * a * a * a * L + std::pow(a, 4)) / (24 * s.beam.EI);
  // The mean over two periods of the first cantilever mode (from 1 s, inside the hold) is close to
  // the static value: most of the ringing the rise left averages out (the pivot's spring lowers
  // the mode's frequency a little, so not all of it).
  const double period =
      2 * std::numbers::pi / (1.8751 * 1.8751 * std::sqrt(s.beam.EI / (s.beam.rho * std::pow(L, 4))));
  auto hold_mean = [&](const std::vector<double>& y) {
    double area = 0, span = 0;
    for (std::size_t i = 1; i < t.size(); ++i)
      if (t[i - 1] >= 1.0 && t[i] <= 1.0 + 2 * period) {
        area += (t[i] - t[i - 1]) * (y[i] + y[i - 1]) / 2;
        span += t[i] - t[i - 1];
      }
    return area / span;
  };
  double e = 0, peak = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    e = std::max(e, std::abs(tip[i] - tip_fe[i]));
    peak = std::max(peak, std::abs(tip_fe[i]));
  }
  const double hold = hold_mean(tip), hold_fe = hold_mean(tip_fe);
  // Measured: 5.0e-3 (modal, 1 + 3 modes) and 4.9e-3 (FE, 16 elements) below the static value.
  EXPECT_NEAR(hold / statics, 1.0, 1e-2) << GetParam() << ": " << hold << " m vs " << statics << " m";
  EXPECT_NEAR(hold_fe / statics, 1.0, 1e-2) << "fe: " << hold_fe << " m vs " << statics << " m";
  // Measured: 1.4e-4 (present, present-sym) and 1.5e-4 (classical) of the peak.
  EXPECT_LT(e / peak, 1e-3) << GetParam() << ": max difference " << e << " m of a peak of " << peak << " m";
}

// A follower load (along a2, turning with the root cross section) on a pinned beam with a root
// spring: it turns the beam and bends it; the modal methods follow the FE (whose Newton matrix
// carries the load's tangent through r'(0)).
TEST_P(DistributedModal, AFollowerLoadOnAPinnedBeamFollowsTheFe) {
  Scene s;
  s.file = "follower";
  s.beam = {0.81, 2.1e7, 63.0, 1.2};
  s.beam.I_over_S = 3e-6;
  s.method = flexkane::choice_named<flexkane::Method>(GetParam());
  s.stretch = 1;
  s.bending = 3;
  s.root.kind = flexkane::Root::Kind::pinned;
  s.root.stiffness = 20.0;
  flexkane::Load l = distributed("push", flexkane::Direction::a2, 0.4, 1.2, 3.0);
  l.history.t_end = 0.5;
  s.loads = {l};
  s.output = {1.5, 0.005};
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-12;
  s.fe.elements = 16;
  s.fe.time_step = 2e-4;
  static const RunResult ref = [&] {
    Scene fe = s;
    fe.method = flexkane::Method::fe;
    return run(fe);
  }();
  const RunResult r = run(s);
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_TRUE(ref.ok) << ref.reason;
  const std::vector<double> th = column(r, "theta"), th_fe = column(ref, "theta");
  const std::vector<double> tip = column(r, "tip_lateral"), tip_fe = column(ref, "tip_lateral");
  ASSERT_EQ(th.size(), th_fe.size());
  double e_th = 0, e_tip = 0, peak_th = 0, peak_tip = 0;
  for (std::size_t i = 0; i < th.size(); ++i) {
    e_th = std::max(e_th, std::abs(th[i] - th_fe[i]));
    e_tip = std::max(e_tip, std::abs(tip[i] - tip_fe[i]));
    peak_th = std::max(peak_th, std::abs(th_fe[i]));
    peak_tip = std::max(peak_tip, std::abs(tip_fe[i]));
  }
  ASSERT_GT(peak_th, 0.05);
  // Measured (1 + 3 modes, FE 16 elements): theta within 9.4e-4 (present, present-sym) and 1.3e-3
  // (classical) of its peak, the tip within 0.57 % and 0.75 %.
  EXPECT_LT(e_th / peak_th, 3e-3) << GetParam() << ": peak " << peak_th << " rad";
  EXPECT_LT(e_tip / peak_tip, 1.5e-2) << GetParam() << ": peak " << peak_tip << " m";
}

INSTANTIATE_TEST_SUITE_P(Methods, DistributedModal,
                         ::testing::Values("present", "present-sym", "classical", "consistent", "nonlinear"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// Two spans are one kernel's limit: the runtime refuses them by name (the scene reader first).
TEST(DistributedLoads, TwoSpansAreRefusedForTheModalMethods) {
  Scene s = four_loads("present");
  s.loads[1].to = 0.9;
  EXPECT_THROW(flexkane::validate_scene(s), flexkane::InputError);
  s.method = flexkane::Method::fe;
  EXPECT_NO_THROW(flexkane::validate_scene(s));
}

}  // namespace
