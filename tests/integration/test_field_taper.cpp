// Tapered beams in the field models (issue 27, docs/tapered.md "The field models"): rho(x), EA(x),
// EI(x) at the outer quadrature nodes of consistent and nonlinear.
// - At rest the field models' linearization is the Rayleigh-Ritz model of present with the same
//   modes: their frequencies equal present's tapered ones (which split the integrals at the
//   tables' kinks) to the outer rule's error over the kink, and the shooting solution's;
// - M is the Hessian of T (the outputs kernel's, from the velocity field), the elastic forces are
//   -dU/dq, and the beam's mass sum W rho(x_g) is int rho (exact for a linear rho);
// - a tapered set fed constant tables is the uniform set;
// - the tapered blade's spin-up against the FE, with damping and taper together.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using namespace flexkane;

Scene shipped(const std::string& name) {
  return load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name);
}
RunResult run(const Scene& s) { return s.method == Method::fe ? fe::simulate(s) : simulate_modal(s); }

Scene at_rest(const Beam& b, Method m, int stretch, int bending) {
  Scene s;
  s.file = "<test>";
  s.beam = b;
  s.method = m;
  s.stretch = stretch;
  s.bending = bending;
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.history.kind = TimeHistory::Kind::constant;
  s.motion.history.amplitude = 0;
  s.output.t_end = 1;
  return s;
}

double chordwise(const std::vector<linear::Mode>& modes, int order) {
  for (const linear::Mode& m : modes)
    if (m.kind == "chordwise" && m.order == order) return m.frequency;
  ADD_FAILURE() << "no chordwise mode " << order;
  return 0;
}

const double kShooting[3] = {5.273470106, 25.99994533, 67.51773935};  // rad/s, docs/tapered.md

// A smooth taper (rho, S, I linear from root to tip, no interior table point): the field models'
// outer rule resolves EI(x) as present's integrals do, so the frequencies agree to the rules' error.
// The shipped blade's I has a kink at 5 m, which the outer Gauss rule integrates across (present
// splits its integrals there): measured, printed, and bounded by what was measured.
TEST(FieldTaper, FrequenciesAtRestAreTheTaperedRayleighRitzModels) {
  Beam smooth = shipped("tapered_blade_spinup.toml").beam;
  smooth.I_s = {{0.0, 10.0}, {4.0e-7, 1.0e-7}};
  const Beam blade = shipped("tapered_blade_spinup.toml").beam;
  linear::LinearizeOptions o;
  o.steady = true;
  const linear::FeSpin fe[2] = {linear::fe_spin_modes(smooth, 0, 0, 32),
                                linear::fe_spin_modes(blade, 0, 0, 32)};
  for (const auto& [name, b, tol] : {std::tuple<const char*, Beam, double>{"smooth", smooth, 1e-8},
                                     std::tuple<const char*, Beam, double>{"blade", blade, 5e-4}}) {
    for (int bending : {3, 5}) {
      const linear::LinearModel p = linear::linearize(at_rest(b, Method::present, 1, bending), o);
      for (Method m : {Method::consistent, Method::nonlinear}) {
        const linear::LinearModel f = linear::linearize(at_rest(b, m, 1, bending), o);
        for (int k = 1; k <= 3; ++k) {
          const double wf = chordwise(f.modes, k), wp = chordwise(p.modes, k);
          std::printf("%s, %s 1x%d: chordwise %d %.9g rad/s, present %.9g (%+.2e)", name,
                      to_string(m).c_str(), bending, k, wf, wp, wf / wp - 1);
          if (b.I_s.s.size() == 3) std::printf(", shooting %+.2e", wf / kShooting[k - 1] - 1);
          std::printf("\n");
          EXPECT_NEAR(wf / wp, 1.0, tol) << name << " " << to_string(m) << " 1x" << bending << " mode " << k;
          // And the FE's eigenvalues (32 elements; docs/tapered.md: within 2.5e-6 of the shooting
          // solution): Rayleigh-Ritz from above, within the basis's error (5 % on the third of three).
          EXPECT_GT(wf / chordwise(fe[name == std::string("smooth") ? 0 : 1].modes, k) - 1, -5e-4);
          EXPECT_LT(wf / chordwise(fe[name == std::string("smooth") ? 0 : 1].modes, k) - 1,
                    bending == 3 ? 6e-2 : 2e-3);
        }
      }
    }
  }
}

struct Bound {
  const fk_model_info* info;
  std::vector<double> c;
  int n;
  Bound(const Scene& s) : info(&find_kernel(kernel_request(s))), n(info->n) {
    ParameterInputs in{s.beam.rho, s.beam.EA, s.beam.EI, s.beam.L, 0.0, 0.0};
    in.beam = &s.beam;
    const auto p = parameter_values(*info, CantileverModes(), in);
    c.assign(static_cast<std::size_t>(std::max(1, info->n_constants)), 0.0);
    EXPECT_EQ(info->constants(p.data(), c.data()), FK_OK);
  }
  Eigen::MatrixXd mass(const std::vector<double>& q) const {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    EXPECT_EQ(info->mass(q.data(), c.data(), M.data()), FK_OK);
    return M;
  }
  Eigen::VectorXd forcing(const std::vector<double>& q, const std::vector<double>& u) const {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    const std::vector<double> none(std::max(1, info->n_loads), 0.0);
    EXPECT_EQ(info->forcing(0.0, q.data(), u.data(), none.data(), c.data(), f.data()), FK_OK);
    return f;
  }
  double output(const std::vector<double>& q, const std::vector<double>& u, int which) const {
    std::vector<double> o(FK_N_OUTPUTS, 0.0);
    EXPECT_EQ(info->outputs(q.data(), u.data(), c.data(), o.data()), FK_OK);
    return o[which];
  }
};

Scene free_blade(Method m) {
  Scene s = at_rest(shipped("tapered_blade_spinup.toml").beam, m, 1, 3);
  s.motion = {};
  return s;
}

TEST(FieldTaper, MassIsTheHessianOfTAndTheElasticForcesAreMinusTheGradientOfU) {
  for (Method m : {Method::consistent, Method::nonlinear}) {
    SCOPED_TRACE(to_string(m));
    const Scene s = free_blade(m);
    const Bound b(s);
    EXPECT_NE(std::string(b.info->model).find("taper"), std::string::npos) << b.info->model;
    const int n = b.n;
    // The beam's mass: sum W rho(x_g) = int rho = (1.62 + 0.81) / 2 * 10 kg (a linear rho).
    EXPECT_NEAR(b.mass(std::vector<double>(n, 0.0))(n - 3, n - 3), 12.15, 1e-10);
    std::mt19937 rng(51u);
    std::uniform_real_distribution<double> U(-1, 1);
    std::vector<double> q(n), u(n);
    q[0] = 1e-4 * U(rng);
    for (int k = 1; k <= 3; ++k) q[k] = 0.6 * U(rng) / (k * k);
    q[n - 3] = U(rng), q[n - 2] = U(rng), q[n - 1] = U(rng);
    for (int i = 0; i < n; ++i) u[i] = U(rng) * (i == 0 ? 0.01 : 1.0);
    const Eigen::MatrixXd M = b.mass(q);
    for (int r = 0; r < n; ++r)
      for (int t = 0; t < n; ++t) {
        auto T = [&](double a, double c) {
          std::vector<double> v = u;
          v[r] += a;
          v[t] += c;
          return b.output(q, v, FK_OUTPUT_KINETIC_ENERGY);
        };
        const double h = 0.1;  // T is quadratic in u
        const double d2 = (T(h, h) - T(h, -h) - T(-h, h) + T(-h, -h)) / (4 * h * h);
        EXPECT_NEAR(M(r, t), d2, 1e-9 * M.cwiseAbs().maxCoeff()) << r << ", " << t;
      }
    // The elastic forces: f(q, 0) at rest in N has only them; -dU/dq by central differences.
    std::vector<double> still(n, 0.0), qe = q;
    qe[n - 3] = qe[n - 2] = qe[n - 1] = 0;
    const Eigen::VectorXd f = b.forcing(qe, still);
    // (The exact measures' U carries rounding of about 1e-8 J at this state, eps = |r'| - 1 being a
    // difference: the steps and the nonlinear tolerance below are set by it, measured.)
    const double tol = m == Method::nonlinear ? 5e-5 : 1e-6;
    for (int r = 0; r < n - 3; ++r) {
      const double h = r == 0 ? 1e-6 : 1e-5;
      std::vector<double> qp = qe, qm = qe;
      qp[r] += h;
      qm[r] -= h;
      const double dU =
          (b.output(qp, still, FK_OUTPUT_STRAIN_ENERGY) - b.output(qm, still, FK_OUTPUT_STRAIN_ENERGY)) /
          (2 * h);
      EXPECT_NEAR(f[r], -dU, tol * f.cwiseAbs().maxCoeff()) << "coordinate " << r;
    }
  }
}

// The tapered sets' analytic Jacobians (df/dq, df/du; every density reads the node's rho, EA, EI)
// against central differences of the forcing, with Kelvin-Voigt on (damping and taper together).
TEST(FieldTaper, AnalyticJacobiansEqualCentralDifferences) {
  for (Method m : {Method::consistent, Method::nonlinear}) {
    SCOPED_TRACE(to_string(m));
    Scene s = free_blade(m);
    s.damping.eta_EI = 2e-3;
    const fk_model_info& info = find_kernel(kernel_request(s));
    ParameterInputs in{s.beam.rho, s.beam.EA, s.beam.EI, s.beam.L, 0.0, 0.0};
    in.beam = &s.beam;
    in.eta_KV = s.damping.eta_EI;
    const auto p = parameter_values(info, CantileverModes(), in);
    std::vector<double> c(static_cast<std::size_t>(std::max(1, info.n_constants)));
    ASSERT_EQ(info.constants(p.data(), c.data()), FK_OK);
    const int n = info.n;
    const std::vector<double> none(std::max(1, info.n_loads), 0.0);
    auto forcing = [&](const std::vector<double>& q, const std::vector<double>& u) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
      EXPECT_EQ(info.forcing(0.0, q.data(), u.data(), none.data(), c.data(), f.data()), FK_OK);
      return f;
    };
    std::mt19937 rng(52u);
    std::uniform_real_distribution<double> U(-1, 1);
    std::vector<double> q(n), u(n);
    q[0] = 1e-4 * U(rng);
    for (int k = 1; k <= 3; ++k) q[k] = 0.6 * U(rng) / (k * k);
    q[n - 3] = U(rng), q[n - 2] = U(rng), q[n - 1] = U(rng);
    for (int i = 0; i < n; ++i) u[i] = U(rng) * (i == 0 ? 0.01 : 1.0);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, 2 * n), Jn(n, 2 * n);
    ASSERT_EQ(info.forcing_jacobian(0, q.data(), u.data(), none.data(), c.data(), J.data()), FK_OK);
    for (int k = 0; k < 2 * n; ++k) {
      std::vector<double> qq = q, uu = u;
      double& x = k < n ? qq[k] : uu[k - n];
      const double x0 = x, h = 1e-6 * (1 + std::abs(x0)) * (k == 0 || k == n ? 1e-2 : 1.0);
      x = x0 + h;
      const Eigen::VectorXd fp = forcing(qq, uu);
      x = x0 - h;
      Jn.col(k) = (fp - forcing(qq, uu)) / (2 * h);
    }
    const double js = J.cwiseAbs().maxCoeff();
    for (int k = 0; k < 2 * n; ++k)
      EXPECT_LT((J.col(k) - Jn.col(k)).cwiseAbs().maxCoeff(),
                1e-6 * J.col(k).cwiseAbs().maxCoeff() + 1e-8 * js)
          << "column " << k;
  }
}

TEST(FieldTaper, ATaperedSetWithConstantTablesIsTheUniformSet) {
  for (Method m : {Method::consistent, Method::nonlinear}) {
    Scene u = free_blade(m);
    u.beam = Beam{};
    u.beam.rho = 1.62, u.beam.E = 70e9, u.beam.S = 6e-4, u.beam.I = 4e-7, u.beam.L = 10.0;
    u.beam.EA = u.beam.E * u.beam.S, u.beam.EI = u.beam.E * u.beam.I;
    Scene t = u;
    t.beam.rho_s = {{0.0, 3.0, 10.0}, {1.62, 1.62, 1.62}};
    t.beam.I_s = {{0.0, 10.0}, {4.0e-7, 4.0e-7}};
    ASSERT_TRUE(t.beam.tapered());
    const Bound a(u), b(t);
    const int n = a.n;
    std::vector<double> q(n, 0.0), v(n, 0.0);
    q[0] = 2e-5, q[1] = 0.4, q[2] = -0.1, q[3] = 0.02, q[n - 1] = 0.3;
    for (int i = 0; i < n; ++i) v[i] = 0.3 * std::cos(1.3 * i) * (i == 0 ? 0.01 : 1.0);
    const Eigen::MatrixXd Ma = a.mass(q), Mb = b.mass(q);
    const Eigen::VectorXd fa = a.forcing(q, v), fb = b.forcing(q, v);
    EXPECT_LT((Ma - Mb).cwiseAbs().maxCoeff(), 1e-12 * Ma.cwiseAbs().maxCoeff()) << to_string(m);
    EXPECT_LT((fa - fb).cwiseAbs().maxCoeff(), 1e-12 * fa.cwiseAbs().maxCoeff()) << to_string(m);
  }
}

double max_abs(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  double m = 0;
  for (const auto& row : r.history.rows) m = std::max(m, std::abs(row[c]));
  return m;
}
double max_difference(const RunResult& a, const RunResult& b, const std::string& name) {
  const std::size_t ca = a.history.column(name), cb = b.history.column(name);
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.history.rows.size(), b.history.rows.size()); ++i)
    d = std::max(d, std::abs(a.history.rows[i][ca] - b.history.rows[i][cb]));
  return d;
}

// The shipped tapered blade's spin-up over its first 12 s (past the first frequency at 10.8 s),
// undamped and with Kelvin-Voigt (damping and taper together), nonlinear 2x3 against the FE.
TEST(FieldTaper, TaperedBladeSpinUpFollowsTheFeWithAndWithoutDamping) {
  for (double eta : {0.0, 2e-3}) {
    Scene s = shipped("tapered_blade_spinup.toml");
    s.method = Method::nonlinear;
    s.output.t_end = 12.0;
    s.damping.eta_EI = eta;
    Scene f = s;
    f.method = Method::fe;
    f.fe.elements = 16;
    const RunResult modal = run(s), fe = run(f);
    ASSERT_TRUE(modal.ok && fe.ok) << modal.reason << fe.reason;
    const double peak = max_abs(fe, "tip_lateral"), diff = max_difference(modal, fe, "tip_lateral");
    std::printf("eta_EI %.3g s: peak tip %.5g m, nonlinear - fe %.3e m (%.2e of the peak)\n", eta, peak, diff,
                diff / peak);
    ASSERT_GT(peak, 1e-2);
    EXPECT_LT(diff, 2e-3 * peak);
  }
}

}  // namespace
