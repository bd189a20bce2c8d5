// The generic Eigen implementation of Seo & Yoo (2002) Eqs. (27)-(31) for any mode counts
// (generic_modal.cpp) against the generated kernels: every shipped set (present 0x1, 1x2,
// 2x3, 2x5, 3x5, present-sym, classical, and the sets with fewer load terms) and one set made
// on demand by the generator (present 4x8, through flexkane::find_kernel and the build's
// flexkane-gen), at seeded random states with every load nonzero and theta nonzero, with the
// real modal integrals (cantilever modes) of the paper's Problem 1 and Problem 2 beams
// (Table 1).
//
// State amplitudes are plausible ones (stretch coordinates ~1e-5 m, bending ~1e-3 m): M0 is
// ill-conditioned (cond ~1e5 at 2x3), so large random elastic states make M(q) singular.
//
// Tolerance 1e-12, relative, with the measures of test_handwritten.cpp:
//   M: |dM_rs| <= 1e-12 * max_s |M_rs|            (relative to the size of row r of M)
//   f: |df_r|  <= 1e-12 * S_r, S_r = |f_r| + sum_k |df_r/dz_k z_k| + sum_l |f_r(load l) - f_r(0)|
//      (z = [q, u]; S_r is the size of the terms that make up row r, so that a row whose terms
//      happen to cancel is not held to an impossible standard; the Jacobian is the kernel's).
//   udot: |du| / |u| <= cond(M) * 1e-12 (M and f agree to 1e-12; the solve amplifies by cond).
// Seed: FLEXKANE_TEST_SEED if set, else 20020427; printed.
//
// generic_modal.cpp is compiled into this test with EIGEN_RUNTIME_NO_MALLOC (and assertions
// on), so test NoHeapAllocationPerCall sees any Eigen heap allocation in mass, forcing, rhs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/model_id.hpp"
#include "flexkane/modes.hpp"
#include "generic_modal.hpp"
#include "test_support.hpp"

namespace {

using flexkane::reference::GenericModal;
using Variant = GenericModal::Variant;
using Solve = GenericModal::Solve;
using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kTol = 1e-12;
constexpr int kLoads = 5;  // T, Ra1, Ra2, Rn1, Rn2

using flexkane::reference::Beam;
using flexkane::reference::kBeams;
using flexkane::reference::test_seed;

bool carries(const fk_model_info& info, const char* load) {
  for (int i = 0; i < info.n_loads; ++i)
    if (std::strcmp(info.load_names[i], load) == 0) return true;
  return false;
}

GenericModal::LoadTerms load_terms(const fk_model_info& info) {
  return {carries(info, "T"), carries(info, "Ra1"), carries(info, "Rn1")};
}

// The kernel's load vector from the five loads: the slots it carries.
std::vector<double> kernel_loads(const fk_model_info& info, const std::array<double, kLoads>& all) {
  static const char* const names[kLoads] = {"T", "Ra1", "Ra2", "Rn1", "Rn2"};
  std::vector<double> v(static_cast<std::size_t>(std::max(1, info.n_loads)), 0.0);
  for (int i = 0; i < info.n_loads; ++i)
    for (int l = 0; l < kLoads; ++l)
      if (std::strcmp(info.load_names[i], names[l]) == 0)
        v[static_cast<std::size_t>(i)] = all[static_cast<std::size_t>(l)];
  return v;
}

struct Case {
  std::string label;
  std::vector<double> c;  // the kernel's constants
  std::unique_ptr<GenericModal> generic;
};

Case make_case(const fk_model_info& info, const Beam& b, double dT, double dR) {
  Case cs;
  std::ostringstream os;
  os << info.model << ", " << b.name << ", dT = " << dT << " m, dR = " << dR << " m";
  cs.label = os.str();
  const flexkane::ParameterInputs in{b.rho, b.E * b.S, b.E * b.I, b.L, dT, dR};
  const flexkane::CantileverModes modes;
  const auto p = flexkane::parameter_values(info, modes, in);
  cs.c.assign(static_cast<std::size_t>(std::max(1, info.n_constants)), 0.0);
  EXPECT_EQ(info.constants(p.data(), cs.c.data()), FK_OK);
  cs.generic = std::make_unique<GenericModal>(info.n_stretch, info.n_bending, modes, in,
                                              GenericModal::parse_variant(info.variant), load_terms(info));
  return cs;
}

// Both beams; the torque and the force each at an interior point and at an end.
std::vector<Case> all_cases(const fk_model_info& info) {
  std::vector<Case> out;
  for (const Beam& b : kBeams) {
    out.push_back(make_case(info, b, b.L, b.L / 2));
    out.push_back(make_case(info, b, 0.3 * b.L, b.L));
  }
  return out;
}

struct State {
  std::vector<double> q, u;
  std::array<double, kLoads> loads{};
  std::string describe() const { return flexkane::reference::state_text(q, u, loads); }
};

// A plausible random state, every component nonzero: stretch ~1e-5 m, bending ~1e-3 m, their
// rates ~1e-2 m/s, x*, y* ~20 m, theta in +-[0.1, 6.2] rad, v1, v2 ~10 m/s, w3 ~3 rad/s,
// T ~300 N m, Ra1, Ra2, Rn1, Rn2 ~100 N.
State random_state(std::mt19937_64& rng, int n1, int n2) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), mag(0.1, 1.0);
  std::bernoulli_distribution sign(0.5);
  auto nonzero = [&](double scale) { return (sign(rng) ? scale : -scale) * mag(rng); };
  const int n = n1 + n2 + 3;
  State s;
  s.q.assign(static_cast<std::size_t>(n), 0.0);
  s.u = s.q;
  for (int i = 0; i < n1; ++i) s.q[i] = nonzero(1e-5), s.u[i] = nonzero(1e-2);
  for (int i = n1; i < n1 + n2; ++i) s.q[i] = nonzero(1e-3), s.u[i] = nonzero(1e-2);
  s.q[n - 3] = 20 * U(rng);
  s.q[n - 2] = 20 * U(rng);
  s.q[n - 1] = (sign(rng) ? 1 : -1) * (0.1 + 6.1 * (U(rng) + 1) / 2);
  s.u[n - 3] = nonzero(10);
  s.u[n - 2] = nonzero(10);
  s.u[n - 1] = nonzero(3);
  s.loads[0] = nonzero(300);
  for (int l = 1; l < kLoads; ++l) s.loads[l] = nonzero(100);
  return s;
}

double rel(double diff, double scale) {
  if (scale > 0) return std::abs(diff) / scale;
  return diff == 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

std::string row_name(const fk_model_info& info, int r) {
  const int n1 = info.n_stretch, n2 = info.n_bending;
  if (r < n1) return "Eq.27 i=" + std::to_string(r + 1);
  if (r < n1 + n2) return "Eq.28 i=" + std::to_string(r - n1 + 1);
  return "Eq." + std::to_string(29 + r - n1 - n2);
}

struct Worst {
  double mass = 0, forcing = 0, accel_over_bound = 0, cond = 0;
  std::string mass_where, forcing_where, accel_where;
  void merge(const Worst& w) {
    if (w.mass > mass) mass = w.mass, mass_where = w.mass_where;
    if (w.forcing > forcing) forcing = w.forcing, forcing_where = w.forcing_where;
    if (w.accel_over_bound > accel_over_bound)
      accel_over_bound = w.accel_over_bound, accel_where = w.accel_where;
    cond = std::max(cond, w.cond);
  }
};

// M and f of the generic implementation against the kernel's at one state.
Worst compare(const fk_model_info& info, const Case& cs, const GenericModal& g, const State& s) {
  Worst w;
  const int n = info.n;
  const double* c = cs.c.data();
  MatrixXd Mk = MatrixXd::Zero(n, n), Mg(n, n);
  EXPECT_EQ(info.mass(s.q.data(), c, Mk.data()), FK_OK);
  g.mass(s.q.data(), Mg.data());
  for (int r = 0; r < n; ++r) {
    const double scale = Mk.row(r).cwiseAbs().maxCoeff();
    for (int col = 0; col < n; ++col) {
      const double e = rel(Mg(r, col) - Mk(r, col), scale);
      if (e > w.mass) {
        std::ostringstream os;
        os.precision(17);
        os << cs.label << ": M(" << row_name(info, r) << " row, column " << col << "): generic " << Mg(r, col)
           << ", kernel " << Mk(r, col) << " at " << s.describe();
        w.mass = e;
        w.mass_where = os.str();
      }
    }
  }
  const auto lk = kernel_loads(info, s.loads);
  VectorXd fk = VectorXd::Zero(n), fg(n);
  EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), lk.data(), c, fk.data()), FK_OK);
  g.forcing(s.q.data(), s.u.data(), s.loads.data(), fg.data());
  MatrixXd J = MatrixXd::Zero(n, 2 * n);
  EXPECT_EQ(info.forcing_jacobian(0.0, s.q.data(), s.u.data(), lk.data(), c, J.data()), FK_OK);
  VectorXd S = fk.cwiseAbs();
  for (int k = 0; k < 2 * n; ++k) S += (J.col(k) * (k < n ? s.q[k] : s.u[k - n])).cwiseAbs();
  {
    const std::vector<double> none(lk.size(), 0.0);
    VectorXd f0 = VectorXd::Zero(n);
    EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), none.data(), c, f0.data()), FK_OK);
    for (std::size_t l = 0; l < lk.size(); ++l) {
      std::vector<double> one(lk.size(), 0.0);
      one[l] = lk[l];
      VectorXd fl = VectorXd::Zero(n);
      EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), one.data(), c, fl.data()), FK_OK);
      S += (fl - f0).cwiseAbs();
    }
  }
  for (int r = 0; r < n; ++r) {
    const double e = rel(fg(r) - fk(r), S(r));
    if (e > w.forcing) {
      std::ostringstream os;
      os.precision(17);
      os << cs.label << ": f(" << row_name(info, r) << "): generic " << fg(r) << ", kernel " << fk(r)
         << ", term size " << S(r) << " at " << s.describe();
      w.forcing = e;
      w.forcing_where = os.str();
    }
  }
  return w;
}

// The whole right-hand side: the generic rhs (every solve the variant allows) against the
// kernel's kinematics and a partial-pivot LU solve of the kernel's M and f.
Worst compare_rhs(const fk_model_info& info, const Case& cs, GenericModal& g, const State& s) {
  Worst w;
  const int n = info.n;
  const double* c = cs.c.data();
  const auto lk = kernel_loads(info, s.loads);
  MatrixXd Mk = MatrixXd::Zero(n, n);
  VectorXd fk = VectorXd::Zero(n), qdot = VectorXd::Zero(n);
  EXPECT_EQ(info.mass(s.q.data(), c, Mk.data()), FK_OK);
  EXPECT_EQ(info.forcing(0.0, s.q.data(), s.u.data(), lk.data(), c, fk.data()), FK_OK);
  EXPECT_EQ(info.kinematics(s.q.data(), s.u.data(), qdot.data()), FK_OK);
  const VectorXd a = Eigen::PartialPivLU<MatrixXd>(Mk).solve(fk);
  const Eigen::JacobiSVD<MatrixXd> svd(Mk);
  const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
  w.cond = cond;
  std::vector<double> y(static_cast<std::size_t>(2 * n)), dy(y.size());
  for (int i = 0; i < n; ++i) y[i] = s.q[i], y[n + i] = s.u[i];
  std::vector<Solve> solves{Solve::lu};
  solves.push_back(g.variant() == Variant::present_sym ? Solve::cholesky : Solve::structured);
  for (Solve solve : solves) {
    std::fill(dy.begin(), dy.end(), std::nan(""));
    const int rc = g.rhs(0.0, y.data(), s.loads.data(), dy.data(), solve);
    EXPECT_EQ(rc, 0) << cs.label << " at " << s.describe();
    for (int i = 0; i < n; ++i) {
      // The kinematics: the same formulas; they agree to rounding.
      EXPECT_NEAR(dy[i], qdot(i),
                  4 * std::numeric_limits<double>::epsilon() *
                      (std::abs(s.u[n - 3]) + std::abs(s.u[n - 2]) + std::abs(qdot(i))))
          << cs.label << ", qdot " << i;
    }
    const Eigen::Map<const VectorXd> ag(dy.data() + n, n);
    const double e = (ag - a).norm() / a.norm();
    const double over = e / (cond * kTol);
    if (over > w.accel_over_bound) {
      std::ostringstream os;
      os << cs.label << ", solve "
         << (solve == Solve::lu         ? "lu"
             : solve == Solve::cholesky ? "cholesky"
                                        : "structured")
         << ": |du|/|u| = " << e << ", cond(M) = " << cond << " at " << s.describe();
      w.accel_over_bound = over;
      w.accel_where = os.str();
    }
  }
  return w;
}

Worst compare_all(const fk_model_info& info, std::mt19937_64& rng, int per_case) {
  Worst worst;
  for (Case& cs : all_cases(info)) {
    for (int k = 0; k < per_case; ++k) {
      const State s = random_state(rng, info.n_stretch, info.n_bending);
      worst.merge(compare(info, cs, *cs.generic, s));
      worst.merge(compare_rhs(info, cs, *cs.generic, s));
    }
  }
  return worst;
}

void check(const fk_model_info& info, unsigned seed, const Worst& w) {
  std::printf(
      "[%s] seed %u: max |dM_rs|/max_s|M_rs| = %.3e, max |df_r|/S_r = %.3e, "
      "max (|du|/|u|)/(cond(M) 1e-12) = %.3e (max cond(M) %.2e)\n",
      info.model, seed, w.mass, w.forcing, w.accel_over_bound, w.cond);
  EXPECT_LE(w.mass, kTol) << "seed " << seed << ": " << w.mass_where;
  EXPECT_LE(w.forcing, kTol) << "seed " << seed << ": " << w.forcing_where;
  EXPECT_LE(w.accel_over_bound, 1.0) << "seed " << seed << ": " << w.accel_where;
}

// An on-demand set: generated and compiled by find_kernel with the build's flexkane-gen (cached
// in $FLEXKANE_CACHE_DIR, else ~/.cache/flexkane), or nullptr with the reason.
const fk_model_info* on_demand(int n1, int n2, std::string* why) {
#ifdef FLEXKANE_GEN_EXE
  const flexkane::ModelId r{.variant = flexkane::Variant::present, .n_stretch = n1, .n_bending = n2, .loads = {}};
  flexkane::KernelOptions o;
  o.generator = {FLEXKANE_GEN_EXE};
  o.log = [](const std::string& m) { std::printf("[on demand] %s\n", m.c_str()); };
  try {
    return &flexkane::find_kernel(r, o);
  } catch (const std::exception& e) {
    *why = e.what();
    return nullptr;
  }
#else
  (void)n1, (void)n2;
  *why = "this build has no generator (FLEXKANE_GEN_EXE undefined)";
  return nullptr;
#endif
}

}  // namespace

// Every shipped kernel set, by name: the brief's present 2x3, 3x5, 2x5, 1x2, 0x1 and the rest.
TEST(GenericModal, MatchesEveryShippedKernelSet) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  int present_sets = 0;
  for (const fk_model_info* info : flexkane::shipped_kernels()) {
    // The generic equations are those of the modal-integral variants; the field models
    // (consistent, nonlinear) are checked by tests/unit/test_field_kernels.cpp.
    if (flexkane::is_field_variant(flexkane::parse_variant(info->variant))) continue;
    SCOPED_TRACE(info->model);
    const auto t0 = std::chrono::steady_clock::now();
    check(*info, seed, compare_all(*info, rng, 25));
    std::printf("    (%.2f s)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (const char* name : {"present_2x3", "present_3x5", "present_2x5", "present_1x2", "present_0x1"})
      if (std::strcmp(info->model, name) == 0) ++present_sets;
  }
  EXPECT_EQ(present_sets, 5) << "a shipped present set of the brief is missing";
}

// A set no one shipped, made by the generator on demand: the generic equations are not
// tied to the shipped sizes.
TEST(GenericModal, MatchesOnDemandPresent4x8) {
  std::string why;
  const auto t0 = std::chrono::steady_clock::now();
  const fk_model_info* info = on_demand(4, 8, &why);
  if (!info) GTEST_SKIP() << "no present 4x8 kernels: " << why;
  std::printf("[on demand] present 4x8 ready in %.2f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const unsigned seed = test_seed() + 1;
  std::mt19937_64 rng(seed);
  check(*info, seed, compare_all(*info, rng, 25));
}

// The comparisons can fail: the generic equations of another variant, held against a kernel,
// differ far above the tolerance (the classical equations lack kgA, kgB, kR; the symmetric
// mass matrix has q-terms the present one lacks).
TEST(GenericModal, ComparisonSeesTheVariantTerms) {
  const Beam& b = kBeams[1];
  const flexkane::ParameterInputs in{b.rho, b.E * b.S, b.E * b.I, b.L, b.L, b.L / 2};
  const flexkane::CantileverModes modes;
  std::mt19937_64 rng(test_seed() + 2);
  for (const char* model : {"present_3x5", "present_sym_3x5"}) {
    const fk_model_info& info = *flexkane::find_shipped_kernel(model);
    Case cs = make_case(info, b, in.dT, in.dR);
    const State s = random_state(rng, info.n_stretch, info.n_bending);
    EXPECT_LE(compare(info, cs, *cs.generic, s).mass, kTol);
    EXPECT_LE(compare(info, cs, *cs.generic, s).forcing, kTol);
    const Variant other = std::strcmp(model, "present_3x5") == 0 ? Variant::classical : Variant::present;
    const GenericModal wrong(3, 5, modes, in, other);
    const Worst w = compare(info, cs, wrong, s);
    std::printf("[sensitivity] %s kernel vs generic %s: mass %.3e, forcing %.3e\n", model,
                other == Variant::classical ? "classical" : "present", w.mass, w.forcing);
    if (other == Variant::classical) {
      EXPECT_GT(w.mass, 1e-6) << "-v1dot sum kgA q2 in the v1 column";
      EXPECT_GT(w.forcing, 1e-6) << "kgA, kgB, kR in Eq. 28";
    } else {
      EXPECT_GT(w.mass, 1e-6) << "the symmetric mass matrix's extra q-terms";
      EXPECT_LE(w.forcing, kTol) << "present and present-sym share f";
    }
  }
}

// mass, forcing and rhs allocate nothing on the heap (every solve, a few sizes).
TEST(GenericModal, NoHeapAllocationPerCall) {
#ifndef EIGEN_RUNTIME_NO_MALLOC
  GTEST_SKIP() << "built without EIGEN_RUNTIME_NO_MALLOC";
#else
  const Beam& b = kBeams[0];
  const flexkane::ParameterInputs in{b.rho, b.E * b.S, b.E * b.I, b.L, b.L / 2, b.L};
  const flexkane::CantileverModes modes;
  std::mt19937_64 rng(test_seed() + 3);
  struct C {
    int n1, n2;
    Variant v;
  };
  for (const C c : {C{0, 1, Variant::present}, C{2, 3, Variant::present}, C{6, 10, Variant::present},
                    C{2, 3, Variant::classical}, C{2, 3, Variant::present_sym}}) {
    GenericModal g(c.n1, c.n2, modes, in, c.v);
    const int n = g.n();
    const State s = random_state(rng, c.n1, c.n2);
    std::vector<double> y(static_cast<std::size_t>(2 * n)), dy(y.size()), M(static_cast<std::size_t>(n * n)),
        f(n);
    for (int i = 0; i < n; ++i) y[i] = s.q[i], y[n + i] = s.u[i];
    const Solve other = c.v == Variant::present_sym ? Solve::cholesky : Solve::structured;
    Eigen::internal::set_is_malloc_allowed(false);
    g.mass(s.q.data(), M.data());
    g.forcing(s.q.data(), s.u.data(), s.loads.data(), f.data());
    const int rc1 = g.rhs(0.0, y.data(), s.loads.data(), dy.data(), Solve::lu);
    const int rc2 = g.rhs(0.0, y.data(), s.loads.data(), dy.data(), other);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(rc1, 0);
    EXPECT_EQ(rc2, 0);
  }
#endif
}
