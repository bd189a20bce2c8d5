// The hand-written Eigen implementation of Seo & Yoo (2002) Eqs. (27)-(31) (2 stretch + 3
// bending modes, handwritten_2x3.cpp) against the generated kernels present_2x3 and
// classical_2x3, at seeded random states, with the real modal integrals (cantilever modes) of
// the paper's Problem 1 and Problem 2 beams (Table 1), torque and force at x = 0, L/2, L.
//
// Tolerance 1e-12, relative:
//   M: |dM_rs| <= 1e-12 * max_s |M_rs|            (relative to the size of row r of M)
//   f: |df_r|  <= 1e-12 * S_r, S_r = |f_r| + sum_k |df_r/dz_k z_k| + sum_l |f_r(load l) - f_r(0)|
//      (z = [q, u]; S_r is the size of the terms that make up row r, so that a row whose terms
//      happen to cancel is not held to an impossible standard; the Jacobian is the kernel's).
// Seed: FLEXKANE_TEST_SEED if set, else 20020427; printed.
//
// ---- Where the printed Eqs. (27)-(31) and the derivation from the kinematics were compared
// (the derivation, Eqs. 4-6, 10-11, 19-25, is in handwritten_2x3.cpp; docs/spec.md: the derivation is the
// authority). The OCR copy garbles dots, signs and superscripts; each item says what was
// reconstructed and how the derivation decides it. Term by term, the equations below agree
// with the generated present_2x3 kernel to 1e-12 (test MatchesGeneratedPresent2x3).
//
// (D1) Eq. (28), the term "-R1 sum_j kR_ij q2j" on the right, and the classical method. The
//      paper (text after Eq. 39) says that the classical linear method lacks the terms with kgA
//      and kgB. The derivation with u1 = s also removes the kR term: kR comes from the same
//      u1-u2 coupling, the a1-component -sum_j q2j int_0^dR phi2i' phi2j' of the partial
//      velocity v_Q,q2dot_i of the load point (Eq. 10 -> Eq. 11 -> Eq. 12 at x = dR), dotted
//      with R1 a1 in Eq. 24. So classical Eq. (28) = present Eq. (28) without the kgA, kgB AND
//      kR terms; the generated classical_2x3 agrees (test MatchesGeneratedClassical2x3), and
//      keeping kR there would be detected (test ComparisonSeesEachGeometricStiffnessTerm).
// (D2) Eq. (31): no term w3^2 sum Q2j q2j appears, although both the a1 and the a2 parts of
//      -F*_w3 produce one: int rho (-u2)(-w3^2 x) = +w3^2 sum Q2j q2j (a1-component of
//      v_P,w3 = -u2 times the centripetal -w3^2 x) and int rho x (-w3^2 u2) = -w3^2 sum Q2j q2j;
//      they cancel, so the printed equation (without such a term) is right. Likewise the
//      coefficient 2 of "2 w3dot sum Q1j q1j" collects two contributions, int rho x w3dot s
//      (a2-acceleration times x) and int rho s w3dot x (a2 part of v_P,w3 = x + u1).
// (D3) Eq. (31), the load term "-R1 sum_j phi2j(dR) q2j": the OCR prints it before the
//      "+ sum Q2j q2ddot_j + 2 w3 sum Q1j q1dot_j =" line, which reads as if it were on the left
//      with a minus sign; the derivation (R . v_Q,w3, v_Q,w3 = -u2(dR) a1 + (dR + u1(dR)) a2)
//      puts it on the right: F_w3 = T - R1 sum phi2j(dR) q2j + R2 (dR + sum phi1j(dR) q1j),
//      as the dimensionless Eq. (51) also shows. Implemented on the right.
// (D4) Eq. (28), the coupling "w3dot sum m12_ji q1j + 2 w3 sum m12_ji q1dot_j": with m12_ij =
//      int rho phi1i phi2j (Eq. 36) the bending row needs the transpose (index j on the stretch
//      mode): from int rho phi2i (w3dot u1 + 2 w3 u1dot), u1 -> s and u1dot -> sdot at first
//      order (the -1/2 int (u2')^2 part of u1 and its rate are of degree 2).
// (D5) Eqs. (27)-(31) are the whole first-order content: the second-order parts of u1, u1dot,
//      u1ddot (Eqs. 10-11) never survive, and the q-terms of M sit only in the columns of the
//      rigid accelerations (v1dot, v2dot, w3dot): in Eq. (27) -w3dot sum m12 q2, Eq. (28)
//      -v1dot sum kgA q2 and w3dot sum m12_ji q1, Eq. (29) -w3dot sum P2 q2, Eq. (30)
//      w3dot sum P1 q1, Eq. (31) 2 w3dot sum Q1 q1, -v1dot sum P2 q2, v2dot sum P1 q1. M is
//      therefore not symmetric (e.g. M(w3 row, q1 column) = 0 but M(q1 row, w3 column) =
//      -sum m12 q2), as docs/spec.md says; the kernel agrees entry by entry.
// No term of Eqs. (27)-(31), as far as the OCR copy can be read, disagrees with the
// derivation; (D1) is a disagreement with the paper's description of the classical method.
// Modelling note (not a disagreement): Eq. (6) takes the rotation of cross section B as
// u2'(dT). The tangent angle of the deformed axis is atan(u2' / (1 + u1')) = u2' - u2' s' + ...,
// whose first-order partial angular velocities would add -T phi1i'(dT) sum phi2j'(dT) q2j to
// Eq. (27) and -T phi2i'(dT) sum phi1j'(dT) q1j to Eq. (28). The paper, docs/spec.md and the generator
// all use Eq. (6); so does this implementation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"
#include "handwritten_2x3.hpp"
#include "test_support.hpp"

namespace {

using flexkane::reference::Handwritten2x3;
using Variant = Handwritten2x3::Variant;
constexpr int n = Handwritten2x3::n;
constexpr int n_loads = Handwritten2x3::n_loads;
constexpr double kTol = 1e-12;
using Mat8 = Eigen::Matrix<double, n, n>;
using Vec8 = Eigen::Matrix<double, n, 1>;

using flexkane::reference::Beam;
using flexkane::reference::kBeams;
using flexkane::reference::test_seed;

struct Case {
  std::string label;
  std::vector<double> p, c;
  std::map<std::string, double> by_name;
};

Case make_case(const fk_model_info& info, const Beam& b, double dT, double dR) {
  Case cs;
  std::ostringstream os;
  os << b.name << ", dT = " << dT << " m, dR = " << dR << " m";
  cs.label = os.str();
  const flexkane::ParameterInputs in{b.rho, b.E * b.S, b.E * b.I, b.L, dT, dR};
  cs.p = flexkane::parameter_values(info, flexkane::CantileverModes(), in);
  cs.c.assign(static_cast<std::size_t>(std::max(1, info.n_constants)), 0.0);
  EXPECT_EQ(info.constants(cs.p.data(), cs.c.data()), FK_OK);
  for (int k = 0; k < info.n_params; ++k) cs.by_name[info.params[k].name] = cs.p[static_cast<std::size_t>(k)];
  return cs;
}

// Both beams, torque and force each at x = 0, L/2, L.
std::vector<Case> all_cases(const fk_model_info& info) {
  std::vector<Case> out;
  for (const Beam& b : kBeams)
    for (double dT : {0.0, b.L / 2, b.L})
      for (double dR : {0.0, b.L / 2, b.L}) out.push_back(make_case(info, b, dT, dR));
  return out;
}

struct State {
  std::array<double, n> q{}, u{};
  std::array<double, n_loads> loads{};
  std::string describe() const { return flexkane::reference::state_text(q, u, loads); }
};

// A random state with every component nonzero (all five loads, theta in (-2 pi, 2 pi));
// with `thin`, each group of components is zeroed with probability 0.3, so that every group of
// terms is also seen on its own.
State random_state(std::mt19937_64& rng, bool thin) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::bernoulli_distribution drop(thin ? 0.3 : 0.0);
  State s;
  for (int i = 0; i < 2; ++i) s.q[i] = 0.01 * U(rng);           // q1 (m)
  for (int i = 2; i < 5; ++i) s.q[i] = 0.5 * U(rng);            // q2 (m)
  s.q[5] = 20 * U(rng);                                         // x* (m)
  s.q[6] = 20 * U(rng);                                         // y* (m)
  s.q[7] = 6.283 * U(rng);                                      // theta (rad)
  for (int i = 0; i < 2; ++i) s.u[i] = 0.1 * U(rng);            // q1dot
  for (int i = 2; i < 5; ++i) s.u[i] = 2.0 * U(rng);            // q2dot
  s.u[5] = 10 * U(rng);                                         // v1
  s.u[6] = 10 * U(rng);                                         // v2
  s.u[7] = 3 * U(rng);                                          // w3
  s.loads[0] = 300 * U(rng);                                    // T
  for (int l = 1; l < n_loads; ++l) s.loads[l] = 100 * U(rng);  // Ra1, Ra2, Rn1, Rn2
  if (thin) {
    auto zero = [&](auto& a, int lo, int hi) {
      if (drop(rng))
        for (int i = lo; i < hi; ++i) a[i] = 0.0;
    };
    zero(s.q, 0, 2);
    zero(s.q, 2, 5);
    zero(s.q, 7, 8);
    zero(s.u, 0, 2);
    zero(s.u, 2, 5);
    zero(s.u, 5, 7);
    zero(s.u, 7, 8);
    zero(s.loads, 0, 1);
    zero(s.loads, 1, 3);
    zero(s.loads, 3, 5);
  }
  return s;
}

struct Worst {
  double mass = 0, forcing = 0;             // the asserted, row-relative measures
  double mass_matrix = 0, forcing_vec = 0;  // for information: relative to max|M|, max|f|
  std::string mass_where, forcing_where;
  void merge(const Worst& w) {
    if (w.mass > mass) mass = w.mass, mass_where = w.mass_where;
    if (w.forcing > forcing) forcing = w.forcing, forcing_where = w.forcing_where;
    mass_matrix = std::max(mass_matrix, w.mass_matrix);
    forcing_vec = std::max(forcing_vec, w.forcing_vec);
  }
};

double rel(double diff, double scale) {
  if (scale > 0) return std::abs(diff) / scale;
  return diff == 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

const char* const kRowNames[n] = {"Eq.27 i=1", "Eq.27 i=2", "Eq.28 i=1", "Eq.28 i=2",
                                  "Eq.28 i=3", "Eq.29",     "Eq.30",     "Eq.31"};

// One state: the hand-written M and f against the kernel's.
Worst compare(const fk_model_info& info, const Case& cs, const Handwritten2x3& hw, const State& s) {
  Worst w;
  const double* c = cs.c.data();
  Mat8 Mk = Mat8::Zero(), Mh;
  EXPECT_EQ(info.mass(s.q.data(), c, Mk.data()), FK_OK);
  hw.mass(s.q.data(), Mh.data());
  for (int r = 0; r < n; ++r) {
    const double scale = Mk.row(r).cwiseAbs().maxCoeff();
    for (int col = 0; col < n; ++col) {
      const double e = rel(Mh(r, col) - Mk(r, col), scale);
      if (e > w.mass) {
        w.mass = e;
        w.mass_where = std::string("M(") + kRowNames[r] + " row, column " + std::to_string(col) +
                       "): hand-written " + std::to_string(Mh(r, col)) + ", kernel " +
                       std::to_string(Mk(r, col));
      }
    }
  }
  w.mass_matrix = (Mh - Mk).cwiseAbs().maxCoeff() / Mk.cwiseAbs().maxCoeff();

  Vec8 fk = Vec8::Zero(), fh;
  EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), s.loads.data(), c, fk.data()), FK_OK);
  hw.forcing(s.q.data(), s.u.data(), s.loads.data(), fh.data());
  // The size of the terms of each row (see the header).
  Eigen::Matrix<double, n, 2 * n> J = Eigen::Matrix<double, n, 2 * n>::Zero();
  EXPECT_EQ(info.forcing_jacobian(0.0, s.q.data(), s.u.data(), s.loads.data(), c, J.data()), FK_OK);
  Vec8 S = fk.cwiseAbs();
  for (int k = 0; k < 2 * n; ++k) S += (J.col(k) * (k < n ? s.q[k] : s.u[k - n])).cwiseAbs();
  {
    const std::array<double, n_loads> none{};
    Vec8 f0 = Vec8::Zero();
    EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), none.data(), c, f0.data()), FK_OK);
    for (int l = 0; l < n_loads; ++l) {
      std::array<double, n_loads> one{};
      one[l] = s.loads[l];
      Vec8 fl = Vec8::Zero();
      EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), one.data(), c, fl.data()), FK_OK);
      S += (fl - f0).cwiseAbs();
    }
  }
  for (int r = 0; r < n; ++r) {
    const double e = rel(fh(r) - fk(r), S(r));
    if (e > w.forcing) {
      w.forcing = e;
      std::ostringstream os;
      os.precision(17);
      os << "f(" << kRowNames[r] << "): hand-written " << fh(r) << ", kernel " << fk(r) << ", term size "
         << S(r);
      w.forcing_where = os.str();
    }
  }
  w.forcing_vec = (fh - fk).cwiseAbs().maxCoeff() / std::max(fk.cwiseAbs().maxCoeff(), 1e-300);
  return w;
}

const fk_model_info& kernel(const char* name) {
  const fk_model_info* info = flexkane::find_shipped_kernel(name);
  if (!info) throw std::runtime_error(std::string("no shipped kernel ") + name);
  return *info;
}

// Every case, `per_case` full random states, as many thinned ones, and the rest state.
Worst compare_all(const fk_model_info& info, Variant hw_variant, unsigned seed, int per_case) {
  Worst worst;
  std::mt19937_64 rng(seed);
  for (const Case& cs : all_cases(info)) {
    const Handwritten2x3 hw(cs.by_name, hw_variant);
    Worst wc;
    std::vector<State> states;
    states.push_back(State{});  // q = 0, u = 0, no loads
    for (int k = 0; k < per_case; ++k) states.push_back(random_state(rng, false));
    for (int k = 0; k < per_case; ++k) states.push_back(random_state(rng, true));
    for (const State& s : states) {
      Worst w = compare(info, cs, hw, s);
      if (w.mass > wc.mass) w.mass_where = cs.label + ": " + w.mass_where + " at " + s.describe();
      if (w.forcing > wc.forcing) w.forcing_where = cs.label + ": " + w.forcing_where + " at " + s.describe();
      wc.merge(w);
    }
    worst.merge(wc);
  }
  return worst;
}

void report(const char* what, unsigned seed, const Worst& w) {
  std::printf(
      "[%s] seed %u: max |dM_rs| / max_s|M_rs| = %.3e, max |df_r| / S_r = %.3e "
      "(matrix-relative %.3e, vector-relative %.3e)\n",
      what, seed, w.mass, w.forcing, w.mass_matrix, w.forcing_vec);
}

}  // namespace

// The modal quantities the implementation reads, in the paper's notation, against the
// closed-form and tabulated values of docs/reference-values.md ("Cantilever bending modes",
// "Cantilever axial modes"; x = L xi, so d/dx = (1/L) d/dxi). Checks the reading of the
// kernel's parameter names (and the runtime's quadrature) before the equations are compared.
TEST(Handwritten2x3, ModalQuantitiesMatchReferenceValues) {
  const Beam& b = kBeams[1];  // Problem 2: rho = 1 kg/m, L = 10 m
  const Case cs = make_case(kernel("present_2x3"), b, b.L / 2, b.L);
  const Handwritten2x3 hw(cs.by_name);
  const auto& m = hw.modal();
  const double rho = b.rho, L = b.L, EA = b.E * b.S, EI = b.E * b.I;
  auto near = [](double got, double want, double rtol, const char* what) {
    EXPECT_NEAR(got, want, rtol * std::abs(want)) << what;
  };
  const double tab = 2e-7;  // the tables' digits
  near(m.P2(0), rho * L * 0.78299176, tab, "P2_1 = int rho phi21 (Eq. 34)");
  near(m.P2(1), rho * L * 0.43393590, tab, "P2_2");
  near(m.P2(2), rho * L * 0.25442530, tab, "P2_3");
  near(m.Q2(0), rho * L * L * 0.56882574, tab, "Q2_1 = int rho x phi21 (Eq. 35)");
  near(m.Q2(2), rho * L * L * 0.03241637, 1e-6, "Q2_3");
  near(m.P1(0), rho * L * 0.90031632, tab, "P1_1");
  near(m.P1(1), rho * L * 0.30010544, tab, "P1_2");
  near(m.Q1(0), rho * L * L * 0.57315917, tab, "Q1_1");
  near(m.Q1(1), rho * L * L * -0.06368435, 1e-6, "Q1_2");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(m.m22(i, j), i == j ? rho * L : 0.0, 1e-10 * rho * L) << "m22 (Eq. 36)";
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(m.m11(i, j), i == j ? rho * L : 0.0, 1e-10 * rho * L) << "m11 (Eq. 36)";
  near(m.k1(0, 0), EA * 2.467401 / L, 1e-6, "k1_11 = int EA phi11'^2 (Eq. 32)");
  near(m.k1(1, 1), EA * 22.206610 / L, 1e-6, "k1_22");
  const double b1 = 1.875104069;
  near(m.k2(0, 0), EI * std::pow(b1, 4) / (L * L * L), 1e-8, "k2_11 = int EI phi21''^2 (Eq. 33)");
  near(m.kgA(0, 0), rho * 1.570878, 1e-6, "kgA_11 = int rho (L-x) phi21'^2 (Eq. 37)");
  near(m.kgA(2, 2), rho * 24.952113, 1e-6, "kgA_33");
  near(m.kgB(0, 0), rho * L * 1.193336, 1e-6, "kgB_11 = 1/2 int rho (L^2-x^2) phi21'^2 (Eq. 38), Southwell");
  near(m.kgB(0, 1), rho * L * -0.685855, 1e-6, "kgB_12");
  near(m.kgB(1, 2), rho * L * 0.169408, 1e-5, "kgB_23");
  near(m.kgB(2, 1), rho * L * 0.169408, 1e-5, "kgB_32 (symmetric)");
  near(m.kR(0, 0), 4.647778 / L, 1e-6, "kR_11 = int_0^L phi21'^2 (Eq. 39, dR = L)");
  near(m.kR(0, 1), -7.379875 / L, 1e-6, "kR_12");
  for (int i = 0; i < 3; ++i) near(std::abs(m.phi2_dR(i)), 2.0, 1e-9, "|phi2i(L)| = 2");
  near(m.phi1_dR(0), std::sqrt(2.0), 1e-12, "phi11(L) = sqrt(2) sin(pi/2)");
  near(m.phi1_dR(1), -std::sqrt(2.0), 1e-12, "phi12(L) = sqrt(2) sin(3 pi/2)");
  EXPECT_EQ(m.dT, L / 2);
  EXPECT_EQ(m.dR, L);
  // A missing name is an error that names it.
  auto p = cs.by_name;
  p.erase("int((L-x)*b2'*b3')");
  try {
    Handwritten2x3 bad(p);
    ADD_FAILURE() << "no exception for a missing parameter";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("int((L-x)*b2'*b3')"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Handwritten2x3(p, Variant::classical));  // classical needs no kgA
}

// Eqs. (27)-(31), present method, against the generated present_2x3 mass and forcing kernels.
TEST(Handwritten2x3, MatchesGeneratedPresent2x3) {
  const unsigned seed = test_seed();
  const Worst w = compare_all(kernel("present_2x3"), Variant::present, seed, 150);
  report("present_2x3", seed, w);
  EXPECT_LE(w.mass, kTol) << "seed " << seed << ": " << w.mass_where;
  EXPECT_LE(w.forcing, kTol) << "seed " << seed << ": " << w.forcing_where;
}

// The classical method (u1 = s): Eqs. (27)-(31) without the kgA, kgB and kR terms of Eq. (28)
// (see D1 above), against the generated classical_2x3 kernels.
TEST(Handwritten2x3, MatchesGeneratedClassical2x3) {
  const unsigned seed = test_seed() + 1;
  const Worst w = compare_all(kernel("classical_2x3"), Variant::classical, seed, 150);
  report("classical_2x3", seed, w);
  EXPECT_LE(w.mass, kTol) << "seed " << seed << ": " << w.mass_where;
  EXPECT_LE(w.forcing, kTol) << "seed " << seed << ": " << w.forcing_where;
}

// The comparison can fail: each of the three geometric-stiffness terms of Eq. (28) makes a
// difference far above the tolerance when the hand-written classical equations are held against
// the present kernel: kgA alone in M (-v1dot sum kgA q2, the v1 column), kgB alone in f
// (w3^2 sum kgB q2: only w3 nonzero), kgA with kgB in f (w3 v2 sum kgA q2), kR alone in f
// (-R1 sum kR q2: only Ra1 nonzero, force at L/2).
TEST(Handwritten2x3, ComparisonSeesEachGeometricStiffnessTerm) {
  const fk_model_info& info = kernel("present_2x3");
  const Beam& b = kBeams[1];
  const Case cs = make_case(info, b, b.L, b.L / 2);
  const Handwritten2x3 classical(cs.by_name, Variant::classical);
  const Handwritten2x3 present(cs.by_name, Variant::present);
  State base;
  base.q = {0, 0, 0.2, -0.1, 0.05, 0, 0, 0.3};
  State kgB = base, kgA = base, kR = base;
  kgB.u[7] = 1.0;      // w3
  kgA.u[6] = 5.0;      // v2
  kgA.u[7] = 1.0;      // w3
  kR.loads[1] = 10.0;  // Ra1 = R1
  for (const auto& [name, s] : {std::pair{"kgB", kgB}, std::pair{"kgA+kgB", kgA}, std::pair{"kR", kR}}) {
    EXPECT_LE(compare(info, cs, present, s).forcing, kTol) << name;
    const Worst w = compare(info, cs, classical, s);
    EXPECT_GT(w.forcing, 1e-4) << name << ": the classical equations should differ from the present kernel";
    std::printf("[sensitivity] %s: classical equations vs present kernel, max |df_r| / S_r = %.3e\n", name,
                w.forcing);
  }
  EXPECT_LE(compare(info, cs, present, base).mass, kTol);
  const double dm = compare(info, cs, classical, base).mass;
  EXPECT_GT(dm, 1e-4) << "-v1dot sum kgA q2 in the v1 column of M";
  std::printf(
      "[sensitivity] kgA in M: classical equations vs present kernel, max |dM_rs| / max_s|M_rs| = %.3e\n",
      dm);
}

// The whole right-hand side for the benchmarks: kinematics as in docs/spec.md and udot = M^-1 f. Against
// the kernel's kinematics and an LU solve of the kernel's M and f. The accelerations agree to
// the perturbation bound cond(M) * 1e-12 (M and f agree to 1e-12, tested above).
TEST(Handwritten2x3, RhsMatchesKernelKinematicsAndSolve) {
  const fk_model_info& info = kernel("present_2x3");
  const unsigned seed = test_seed() + 2;
  std::mt19937_64 rng(seed);
  double worst_kin = 0, worst_acc_over_bound = 0, worst_cond = 0;
  for (const Case& cs : all_cases(info)) {
    const Handwritten2x3 hw(cs.by_name);
    for (int k = 0; k < 40; ++k) {
      const State s = random_state(rng, false);
      std::array<double, 2 * n> y{}, dy{};
      for (int i = 0; i < n; ++i) y[i] = s.q[i], y[n + i] = s.u[i];
      hw.rhs(0.0, y.data(), s.loads.data(), dy.data());

      Vec8 qdot = Vec8::Zero();
      EXPECT_EQ(info.kinematics(s.q.data(), s.u.data(), qdot.data()), FK_OK);
      const double vscale = std::abs(s.u[5]) + std::abs(s.u[6]) + 1e-300;
      for (int i = 0; i < n; ++i)
        worst_kin = std::max(worst_kin, std::abs(dy[i] - qdot(i)) / std::max(vscale, std::abs(qdot(i))));

      Mat8 M = Mat8::Zero();
      Vec8 f = Vec8::Zero();
      EXPECT_EQ(info.mass(s.q.data(), cs.c.data(), M.data()), FK_OK);
      EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), s.loads.data(), cs.c.data(), f.data()), FK_OK);
      const Vec8 a = Eigen::PartialPivLU<Mat8>(M).solve(f);
      const Eigen::JacobiSVD<Mat8> svd(M);
      const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
      worst_cond = std::max(worst_cond, cond);
      const Eigen::Map<const Vec8> ah(dy.data() + n);
      const double e = (ah - a).norm() / a.norm();
      worst_acc_over_bound = std::max(worst_acc_over_bound, e / (cond * kTol));
      ASSERT_LE(e, cond * kTol) << cs.label << ", seed " << seed << ", " << s.describe();
    }
  }
  std::printf(
      "[rhs] seed %u: kinematics max rel diff %.3e; accelerations max rel diff / (cond(M) 1e-12) = %.3e "
      "(max cond(M) %.3e)\n",
      seed, worst_kin, worst_acc_over_bound, worst_cond);
  EXPECT_LE(worst_kin, 4 * std::numeric_limits<double>::epsilon());
}
