// The runtime's system: mass-solve strategies agree, the Jacobian matches finite differences
// of the right-hand side, a singular mass matrix is detected, loads resolve as scenes say.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#include "unit_scenes.hpp"

namespace {

using flexkane::MassSolve;
using flexkane::ModalSystem;
using flexkane::test::problem2;

// A random state of plausible size: M0 is ill-conditioned (cond 9e4 at 2x3 for Problem 2's
// beam, docs/spec.md), so det M / det M0 moves by ~450 per metre of the first stretch coordinate;
// stretch 1e-5 m and bending 1e-3 m keep M(q) far from singular.
std::vector<double> random_state(const fk_model_info& info, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = info.n;
  std::vector<double> y(2 * n);
  for (int i = 0; i < n; ++i) {
    const double a = i < info.n_stretch ? 1e-5 : i < n - 3 ? 1e-3 : 3.0;
    y[i] = a * U(rng);
    y[n + i] = (i < n - 3 ? 10 * a : 1.0) * U(rng);
  }
  return y;
}

// The structured (Woodbury) solve and partial-pivot LU give the same accelerations.
TEST(ModalSystem, StructuredSolveAgreesWithLu) {
  const auto scene = problem2();
  // Every branch of the structured solve (issue 29): the sizes below kPackedSize (0x1: n = 1,
  // 1x2: n = 3, 2x3: 5, 2x5: 7, the shipped small sets) and the packed products (3x5: n = 8).
  for (const char* model : {"present_0x1", "present_1x2", "present_2x3", "present_2x5", "classical_2x3", "present_3x5"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr);
    ModalSystem a(*info, scene, MassSolve::structured), b(*info, scene, MassSolve::lu);
    const int N = a.dimension();
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const auto y = random_state(*info, seed);
      std::vector<double> da(N), db(N);
      ASSERT_EQ(a.rhs(1.0, y.data(), da.data()), 0) << a.failure().reason;
      ASSERT_EQ(b.rhs(1.0, y.data(), db.data()), 0) << b.failure().reason;
      double scale = 0;
      for (double v : db) scale = std::max(scale, std::abs(v));
      for (int i = 0; i < N; ++i)
        EXPECT_NEAR(da[i], db[i], 1e-10 * scale) << model << " seed " << seed << " i " << i;
    }
  }
  // present-sym: Cholesky against LU.
  const fk_model_info* sym = flexkane::find_shipped_kernel("present_sym_2x3");
  ModalSystem a(*sym, scene, MassSolve::cholesky), b(*sym, scene, MassSolve::lu);
  const auto y = random_state(*sym, 9);
  std::vector<double> da(a.dimension()), db(a.dimension());
  ASSERT_EQ(a.rhs(0.5, y.data(), da.data()), 0);
  ASSERT_EQ(b.rhs(0.5, y.data(), db.data()), 0);
  for (int i = 0; i < a.dimension(); ++i) EXPECT_NEAR(da[i], db[i], 1e-10 * (1 + std::abs(db[i])));
}

// dF/dy assembled from the emitted Jacobians (M^-1 (df/dq - dM/dq udot), M^-1 df/du) against
// central differences of F itself.
TEST(ModalSystem, JacobianMatchesFiniteDifferencesOfTheRhs) {
  const auto scene = problem2();
  for (const char* model : {"present_2x3", "present_sym_2x3", "classical_2x3"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ModalSystem sys(*info, scene);
    const int N = sys.dimension();
    const auto y = random_state(*info, 3);
    std::vector<double> J(N * N), dfdt(N);
    ASSERT_EQ(sys.jacobian(1.0, y.data(), J.data(), dfdt.data()), 0);
    const double h = 1e-6;
    for (int k = 0; k < N; ++k) {
      auto yp = y, ym = y;
      yp[k] += h;
      ym[k] -= h;
      std::vector<double> fp(N), fm(N);
      ASSERT_EQ(sys.rhs(1.0, yp.data(), fp.data()), 0);
      ASSERT_EQ(sys.rhs(1.0, ym.data(), fm.data()), 0);
      for (int r = 0; r < N; ++r) {
        const double fd = (fp[r] - fm[r]) / (2 * h);
        EXPECT_NEAR(J[r * N + k], fd, 1e-5 * (1 + std::abs(fd))) << model << " dF" << r << "/dy" << k;
      }
    }
  }
}

// docs/spec.md failure criterion: det M(q) leaving its sign at q = 0 (present) or Cholesky failing
// (present-sym) stops the evaluation with kind singular_mass. A large deflection in the first
// bending mode makes M1(q) = -kgA q2 in the v1dot column large enough.
TEST(ModalSystem, SingularMassMatrixIsDetected) {
  const auto scene = problem2();
  for (const char* model : {"present_2x3", "present_sym_2x3"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ModalSystem sys(*info, scene);
    const int n = info->n, N = sys.dimension();
    std::vector<double> y(N, 0.0), d(N);
    bool failed = false;
    for (double a = 0.1; a < 1000 && !failed; a *= 1.2) {
      y[info->n_stretch] = a;  // q2_1
      double det = 0, rc = 0;
      sys.mass_health(y.data(), &det, &rc);
      if (sys.rhs(0.0, y.data(), d.data()) != 0) {
        failed = true;
        EXPECT_EQ(sys.failure().kind, flexkane::FailureKind::singular_mass) << model;
        // present: det M/det M0 changed sign (or rcond below the floor); present-sym: Cholesky
        // failed, so M(q) has a non-positive eigenvalue -- with one eigenvalue crossing zero
        // between samples, det M/det M0 <= 0 as well.
        EXPECT_TRUE(det <= 0 || rc < sys.rcond_floor()) << model << " det " << det << " rcond " << rc;
      } else {
        EXPECT_GT(det, 0) << model << " a = " << a;
      }
    }
    EXPECT_TRUE(failed) << model << ": the mass matrix never went singular";
    (void)n;
  }
}

// The per-sample rcond floor without the mass_rcond column (docs/kernel_bench.md, "Whole-run
// overhead" and "The per-sample cost of a modal run"): check_conditioning makes Eigen's estimate
// only where none of the bounds (the structured solve's Woodbury bound for present and classical,
// L D L^T's comparison bound for a symmetric M, the LU's comparison bound, the LU's inverses)
// clears the floor, so its outcome must be the estimate's at every state
// and floor. No bound exceeds the estimate. States from q = 0 to past singular (q2_1 up to 1000 m,
// as above), floors on both sides of the rcond found there (below the rcond at rest, which the
// set-up checks). At the default floor the cheapest bound of each model decides at small
// deflections (where runs are), or the cut would not be one.
TEST(ModalSystem, RcondFloorWithoutTheColumnFailsWhereTheEstimateFails) {
  for (const char* model : {"present_2x3", "classical_2x3", "present_sym_2x3", "nonlinear_2x3",
                            "consistent_3x5", "present_3x5", "present_0x1", "present_1x2"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr) << model;
    auto scene = problem2();
    const int N = 2 * info->n;
    int failed = 0, passed = 0, estimated = 0;
    double rc0 = 0, det0 = 0;  // at rest: every floor stays below it (the model's own check at set-up)
    const double default_floor = ModalSystem(*info, scene).rcond_floor();
    {
      const std::vector<double> rest(N, 0.0);
      ModalSystem(*info, scene).mass_health(rest.data(), &det0, &rc0);
    }
    for (double a = 1e-3; a < 1000; a *= 3) {
      std::vector<double> y(N, 0.0);
      y[info->n_stretch] = a;  // q2_1
      if (a > 1e-3) y = random_state(*info, static_cast<unsigned>(a * 100)), y[info->n_stretch] = a;
      ModalSystem probe(*info, scene);
      double det = 0, rc = 0;
      if (probe.mass_health(y.data(), &det, &rc) != FK_OK || !(rc > 0))
        continue;  // past the domain (nonlinear)
      const ModalSystem::RcondBounds b = probe.rcond_lower_bounds();
      EXPECT_LE(b.structured, rc * (1 + 1e-9)) << model << " a = " << a;
      EXPECT_LE(b.ldlt, rc * (1 + 1e-9)) << model << " a = " << a;
      EXPECT_LE(b.lu_comparison, rc * (1 + 1e-9)) << model << " a = " << a;
      EXPECT_LE(b.lu_inverses, rc * (1 + 1e-9)) << model << " a = " << a;
      EXPECT_EQ(probe.rcond_lower_bound(), std::max({b.structured, b.ldlt, b.lu_comparison, b.lu_inverses}));
      if (a < 0.1) {
        const double cheapest = probe.mass_solve() == flexkane::MassSolve::structured ? b.structured
                                : info->mass_symmetric                                ? b.ldlt
                                                                                      : b.lu_comparison;
        EXPECT_GE(cheapest, 2 * default_floor) << model << " a = " << a;
      }
      for (double factor : {0.1, 0.6, 1.5, 10.0}) {
        scene.integrator.rcond_floor = std::min(0.9 * rc0, rc * factor);
        ModalSystem with(*info, scene), without(*info, scene);
        double d1 = 0, r1 = 0, d2 = 0, r2 = 0;
        const int s1 = with.check_conditioning(0.0, y.data(), &d1, &r1, true);
        const int s2 = without.check_conditioning(0.0, y.data(), &d2, &r2, false);
        EXPECT_EQ(s1, s2) << model << " a = " << a << " floor " << scene.integrator.rcond_floor << " rcond "
                          << r1;
        EXPECT_NEAR(d1, d2, 1e-9 * std::abs(d1)) << model;  // det M/det M0 from either LU
        (s1 == 0 ? passed : failed) += 1;
        if (!std::isnan(r2)) ++estimated;
      }
    }
    // present's and classical's M(q) goes singular along the way; the field models' stays as
    // well conditioned as at rest, so that only floors above the set-up's could fail them.
    if (info->variant == std::string("present") || info->variant == std::string("classical") ||
        info->variant == std::string("present-sym")) {
      EXPECT_GT(failed, 0) << model;
    }
    EXPECT_GT(passed, 0) << model;
    EXPECT_GT(estimated, 0) << model;
  }
}

// mass_health's rcond is Eigen's PartialPivLU::rcond() of M(q) to the bit (mass_rcond, the
// stability maps' criterion, docs/stability.md), although it is formed in work vectors that do
// not allocate at every sample (docs/kernel_bench.md "Whole-run overhead"): states from rest to
// past singular, every kind of model.
TEST(ModalSystem, MassRcondIsEigensEstimateToTheBit) {
  for (const char* model : {"present_0x1", "present_2x3", "classical_2x3", "present_sym_3x5", "nonlinear_2x3",
                            "consistent_3x5"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr) << model;
    const ModalSystem sys(*info, problem2());
    const int n = info->n;
    int compared = 0;
    for (double a = 1e-3; a < 1000; a *= 3) {
      std::vector<double> y = random_state(*info, static_cast<unsigned>(a * 100));
      y[info->n_stretch] = a;  // q2_1
      double det = 0, rc = 0;
      if (sys.mass_health(y.data(), &det, &rc) != FK_OK) continue;  // past the domain (nonlinear)
      // M as the check forms it: by the set's per-sample kernel where it has one (in lanes).
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);  // the kernels write the nonzero entries
      const fk_mass_fn sample_mass = info->mass_sample ? info->mass_sample : info->mass;
      ASSERT_EQ(sample_mass(y.data(), sys.constants().data(), M.data()), FK_OK);
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
      EXPECT_EQ(rc, lu.rcond()) << model << " a = " << a;
      ++compared;
    }
    EXPECT_GT(compared, 3) << model;
  }
}

// Loads: a force along n1 and a scaled copy resolve into the kernel's slots (Eq. 70-71).
TEST(ModalSystem, LoadsResolveIntoKernelSlots) {
  const auto scene = problem2();
  const fk_model_info* info = flexkane::find_shipped_kernel("present_2x3");
  flexkane::KernelLoads loads(*info, scene);
  double l[5];
  loads.evaluate(3.0, l);
  EXPECT_DOUBLE_EQ(l[0], 40.0);  // T
  EXPECT_DOUBLE_EQ(l[1], 0.0);   // Ra1
  EXPECT_DOUBLE_EQ(l[3], 4.0);   // Rn1 = T / 10
  EXPECT_DOUBLE_EQ(l[4], 0.0);
}

// The condensed stretch solve keeps its iteration matrix across evaluations (a chord method).
// At states far apart, evaluated in sequence so that every evaluation starts from the previous
// one's matrix and solution, it must give the accelerations of a fresh solve (a new
// CondensedStretch, whose first evaluation factorizes at that state), and those must be the
// full system's at the expanded state, with q1ddot = 0 (1e-8 of the largest derivative).
TEST(CondensedStretch, KeptMatrixGivesTheFreshSolution) {
  const auto scene = problem2();
  for (const char* model : {"present_2x3", "present_sym_2x3", "present_3x5"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(model);
    ASSERT_NE(info, nullptr);
    ModalSystem sys(*info, scene);
    flexkane::CondensedStretch kept(sys);
    const int Nr = kept.dimension();
    for (unsigned seed = 1; seed <= 6; ++seed) {
      auto full = random_state(*info, seed);
      const std::vector<double> yr = kept.integrated_state(full);
      std::vector<double> dk(Nr), df(Nr);
      const double t = 0.3 * seed;
      ASSERT_EQ(kept.rhs(t, yr.data(), dk.data()), 0)
          << model << " seed " << seed << ": " << kept.failure().reason;
      ModalSystem sys2(*info, scene);
      flexkane::CondensedStretch fresh(sys2);
      ASSERT_EQ(fresh.rhs(t, yr.data(), df.data()), 0) << fresh.failure().reason;
      double scale = 0;
      for (double v : df) scale = std::max(scale, std::abs(v));
      for (int i = 0; i < Nr; ++i)
        EXPECT_NEAR(dk[i], df[i], 1e-8 * scale) << model << " seed " << seed << " i " << i;
      // The full system at the expanded state (q1 solved, q1dot = 0): q1ddot = 0 and the same
      // accelerations of the other coordinates.
      const int n = info->n, m = info->n_stretch, nr = n - m;
      std::vector<double> y(2 * n);
      ASSERT_EQ(fresh.model_state(t, yr.data(), y.data()), 0) << fresh.failure().reason;
      std::vector<double> dy(2 * n);
      ModalSystem sys3(*info, scene, MassSolve::lu);
      ASSERT_EQ(sys3.rhs(t, y.data(), dy.data()), 0) << sys3.failure().reason;
      for (int i = 0; i < m; ++i) EXPECT_NEAR(dy[n + i], 0.0, 1e-8 * scale) << model << " q1ddot " << i;
      for (int k = 0; k < nr; ++k)
        EXPECT_NEAR(dy[n + m + k], df[nr + k], 1e-8 * scale) << model << " accel " << k;
    }
    EXPECT_LT(kept.factorizations(), kept.newton_iterations()) << model << ": the matrix was never kept";
  }
}

}  // namespace
