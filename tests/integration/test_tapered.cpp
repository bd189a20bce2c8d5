// Tapered beams through the runtime and the FE (issue 27, docs/tapered.md):
// - the frequencies of a tapered cantilever (the blade of scenes/tapered_blade_spinup.toml) from an
//   independent shooting solution of (EI w'')'' = rho omega^2 w, from the FE's eigenvalues and
//   from the modal model (uniform cantilever modes, a Rayleigh-Ritz basis for the tapered beam),
//   each converging to it;
// - the analytic Jacobians of a tapered set against central differences of its right-hand side;
// - a table of one value throughout is the number, to the bit (modal and FE runs); a tapered set
//   with constant tables is the uniform set to rounding;
// - the tapered blade's spin-up against the FE.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/run.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using namespace flexkane;

Scene shipped(const std::string& name) { return load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name); }

// The blade of scenes/tapered_blade_spinup.toml.
Beam blade() { return shipped("tapered_blade_spinup.toml").beam; }

// Clamped-free frequencies of (EI w'')'' = rho omega^2 w by shooting: w'' = M / EI, M' = V,
// V' = rho omega^2 w from w = w' = 0 with (M, V) = (1, 0) and (0, 1); a frequency makes
// det [M(L) V(L)] vanish (free end). RK4 on a grid with the tables' points on it, roots bracketed
// on a scan and bisected. Independent of the modes, the kernels and the FE.
double shooting_det(const Beam& b, double omega, int steps) {
  auto rhs = [&](double x, const Eigen::Vector4d& y) {
    return Eigen::Vector4d(y[1], y[2] / b.EI_at(x), y[3], b.rho_at(x) * omega * omega * y[0]);
  };
  double det_cols[2][2];
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector4d y(0, 0, c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0);
    const double h = b.L / steps;
    for (int i = 0; i < steps; ++i) {
      const double x = i * h;
      const Eigen::Vector4d k1 = rhs(x, y), k2 = rhs(x + h / 2, y + h / 2 * k1), k3 = rhs(x + h / 2, y + h / 2 * k2),
                            k4 = rhs(x + h, y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    det_cols[c][0] = y[2];
    det_cols[c][1] = y[3];
  }
  return det_cols[0][0] * det_cols[1][1] - det_cols[1][0] * det_cols[0][1];
}
std::vector<double> shooting_frequencies(const Beam& b, int count, int steps = 4000) {
  std::vector<double> roots;
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  double lo = 0.5 * w0, dlo = shooting_det(b, lo, steps);
  for (double w = lo * 1.01; roots.size() < static_cast<std::size_t>(count); w *= 1.01) {
    const double d = shooting_det(b, w, steps);
    if ((d > 0) != (dlo > 0)) {
      double a = lo, c = w, fa = dlo;
      for (int it = 0; it < 200 && c - a > 1e-14 * c; ++it) {
        const double m = (a + c) / 2, fm = shooting_det(b, m, steps);
        if ((fm > 0) == (fa > 0)) a = m, fa = fm;
        else c = m;
      }
      roots.push_back((a + c) / 2);
    }
    lo = w, dlo = d;
  }
  return roots;
}

const linear::Mode& chordwise(const std::vector<linear::Mode>& modes, int order) {
  for (const linear::Mode& m : modes)
    if (m.kind == "chordwise" && m.order == order) return m;
  static const linear::Mode none;
  ADD_FAILURE() << "no chordwise mode " << order;
  return none;
}

// The beam held at rest by a prescribed motion (Omega = 0): its elastic rows are the cantilever.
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

// The shooting solution itself on the uniform cantilever: (beta_k L)^2 sqrt(EI / rho L^4)
// (docs/reference-values.md), so the tapered values below rest on a checked solver.
TEST(Tapered, ShootingReproducesTheUniformCantilever) {
  Beam b = blade();
  b.rho_s = b.E_s = b.S_s = b.I_s = {};
  const std::vector<double> w = shooting_frequencies(b, 3);
  const double w0 = std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  for (int k = 1; k <= 3; ++k) {
    const double bk = CantileverModes::bending_root(k);
    EXPECT_NEAR(w[k - 1] / (bk * bk * w0), 1, 1e-9) << "mode " << k;
  }
}

// Issue 27: "a tapered beam's frequencies match the FE's eigenvalues". The FE's converge to the
// shooting solution with its elements; the modal model's, with the uniform cantilever modes as a
// Rayleigh-Ritz basis, converge from above with the bending modes (measured errors printed;
// docs/tapered.md has the table).
TEST(Tapered, FrequenciesMatchTheFeAndTheShootingSolution) {
  const Beam b = blade();
  const std::vector<double> exact = shooting_frequencies(b, 3);
  std::printf("shooting: %.10g %.10g %.10g rad/s\n", exact[0], exact[1], exact[2]);
  double previous = 1;
  for (int elements : {8, 16, 32}) {
    const linear::FeSpin fe = linear::fe_spin_modes(b, 0, 0, elements);
    for (int k = 1; k <= 3; ++k) {
      const double e = chordwise(fe.modes, k).frequency / exact[k - 1] - 1;
      std::printf("fe %2d elements: chordwise %d relative error %+.3e\n", elements, k, e);
      if (k == 1) {
        EXPECT_LT(std::abs(e), previous) << elements << " elements";
        previous = std::abs(e);
      }
    }
  }
  EXPECT_LT(previous, 1e-7);  // 32 elements, mode 1
  const linear::FeSpin fe = linear::fe_spin_modes(b, 0, 0, 32);
  double last[3] = {1, 1, 1};
  for (int bending : {3, 5, 8}) {
    linear::LinearizeOptions o;
    o.steady = true;
    const linear::LinearModel lm = linear::linearize(at_rest(b, Method::present, 1, bending), o);
    for (int k = 1; k <= 3; ++k) {
      const double w = chordwise(lm.modes, k).frequency;
      const double e = w / exact[k - 1] - 1, efe = w / chordwise(fe.modes, k).frequency - 1;
      std::printf("present 1x%d: chordwise %d relative error %+.3e (against the FE, 32 elements: %+.3e)\n",
                  bending, k, e, efe);
      EXPECT_GT(e, -1e-9) << "Rayleigh-Ritz bounds from above, mode " << k;
      EXPECT_LT(e, last[k - 1] + 1e-12) << "converges with the modes, mode " << k;
      last[k - 1] = e;
    }
  }
  EXPECT_LT(last[0], 1e-5);
  EXPECT_LT(last[2], 1e-3);
}

// The tapered set's analytic Jacobians (the jacobians kernel: symbolic derivatives) against
// central differences of its right-hand side, free flight under Problem 2's loads (inside the
// torque's rise).
TEST(Tapered, AnalyticJacobiansMatchCentralDifferences) {
  Scene s = shipped("problem2.toml");
  const Beam b = blade();
  s.beam.L = b.L;
  s.beam.rho_s = {{0.0, 10.0}, {1.0, 0.7}};
  s.beam.E = 1e9, s.beam.S = 1e-5, s.beam.I = 5e-7;
  s.beam.I_s = {{0.0, 5.0, 10.0}, {5e-7, 4e-7, 3e-7}};
  s.output.t_end = 0.6;
  for (Method m : {Method::present, Method::present_sym, Method::classical}) {
    s.method = m;
    linear::LinearizeOptions o;
    o.at = 0.5;
    const linear::LinearModel lm = linear::linearize(s, o);
    const fk_model_info& info = find_kernel(kernel_request(s, true));
    EXPECT_NE(std::string(info.model).find("taper"), std::string::npos) << info.model;
    const Eigen::MatrixXd Acd = linear::central_difference_A(info, s, 0.5, lm.point.state);
    const double top = lm.A.cwiseAbs().maxCoeff();
    for (int k = 0; k < lm.A.cols(); ++k) {
      const double size = std::max(lm.A.col(k).cwiseAbs().maxCoeff(), 1e-6 * top);
      EXPECT_LT((lm.A.col(k) - Acd.col(k)).cwiseAbs().maxCoeff(), 1e-5 * size)
          << to_string(m) << ": column " << lm.state_names[k];
    }
  }
}

std::string blade_toml(const std::string& beam, const std::string& method) {
  return "[beam]\n" + beam +
         "L = 10.0\n"
         "[model]\nmethod = \"" + method + "\"\nstretch = 1\nbending = 3\n"
         "[motion]\ntype = \"prescribed\"\nhub_radius = 0.5\n"
         "[motion.angular_velocity]\nhistory = \"spin-up\"\nfinal = 6.0\nduration = 2.0\n"
         "[output]\nt_end = 0.5\ninterval = 0.01\n"
         "[fe]\nelements = 8\ntime_step = 1.0e-3\n";
}

// Issue 27's bit-identity: a table of one value throughout is that number (the scene reader
// makes it the number), so the runs are the uniform runs to the last bit, modal and FE.
TEST(Tapered, AUniformTableIsTheNumberToTheBit) {
  const std::string number = "rho = 1.62\nE = 70.0e9\nS = 6.0e-4\nI = 4.0e-7\n";
  const std::string table =
      "rho = { s = [0.0, 4.0, 10.0], value = [1.62, 1.62, 1.62] }\nE = { s = [0.0, 10.0], value = [70.0e9, 70.0e9] }\n"
      "S = 6.0e-4\nI = { s = [0.0, 10.0], value = [4.0e-7, 4.0e-7] }\n";
  for (const std::string method : {"present", "fe"}) {
    const RunResult a = run(parse_scene(blade_toml(number, method), "number.toml"));
    const RunResult b = run(parse_scene(blade_toml(table, method), "table.toml"));
    ASSERT_TRUE(a.ok && b.ok) << a.reason << b.reason;
    ASSERT_EQ(a.history.rows.size(), b.history.rows.size());
    for (std::size_t i = 0; i < a.history.rows.size(); ++i)
      ASSERT_EQ(a.history.rows[i], b.history.rows[i]) << method << " row " << i;
  }
}

double max_abs_column(const RunResult& r, const std::string& name) {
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

// A tapered set fed constant tables (set in code, so the reader does not fold them) runs the
// uniform beam: its integrals are the property times the uniform ones to rounding.
TEST(Tapered, ATaperedSetWithConstantTablesIsTheUniformSet) {
  Scene u = parse_scene(blade_toml("rho = 1.62\nE = 70.0e9\nS = 6.0e-4\nI = 4.0e-7\n", "present"), "u.toml");
  Scene t = u;
  t.beam.rho_s = {{0.0, 3.0, 10.0}, {1.62, 1.62, 1.62}};
  t.beam.I_s = {{0.0, 10.0}, {4.0e-7, 4.0e-7}};
  ASSERT_TRUE(t.beam.tapered());
  const RunResult a = run(u), b = run(t);
  ASSERT_TRUE(a.ok && b.ok) << a.reason << b.reason;
  EXPECT_EQ(b.extra.value("model", std::string()).find("taper") != std::string::npos, true) << b.extra.dump();
  const double peak = max_abs_column(a, "tip_lateral");
  ASSERT_GT(peak, 1e-6);
  EXPECT_LT(max_difference(a, b, "tip_lateral"), 1e-9 * peak);
}

// The tapered blade's spin-up (scenes/tapered_blade_spinup.toml) against the FE over the first
// 8 s of the spin-up (the full 20 s are in the report's systems section and docs/tapered.md).
TEST(Tapered, TaperedBladeSpinUpFollowsTheFe) {
  Scene s = shipped("tapered_blade_spinup.toml");
  s.output.t_end = 8.0;
  const RunResult modal = run(s);
  Scene f = s;
  f.method = Method::fe;
  f.fe.elements = 16;
  const RunResult fe = run(f);
  ASSERT_TRUE(modal.ok && fe.ok) << modal.reason << fe.reason;
  const double peak = max_abs_column(fe, "tip_lateral");
  const double diff = max_difference(modal, fe, "tip_lateral");
  std::printf("tapered spin-up to 8 s: peak tip %.4e m, present - fe %.3e m (%.2e of the peak)\n", peak, diff,
              diff / peak);
  ASSERT_GT(peak, 1e-3);
  EXPECT_LT(diff, 1e-3 * peak);
}

}  // namespace
