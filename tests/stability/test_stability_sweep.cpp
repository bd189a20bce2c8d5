// Stability sweeps that integrate (paper Figs. 11-13, Sec. III last part): small loads always
// pass, large loads always fail, the boundary rises with eta; the results do not depend on the
// thread count or on sharding; and the method comparisons docs/stability.md reports.
// Problem 2's beam (alpha^2 = 2000), load at the left end, coarse grids.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <vector>

#include "flexkane/run.hpp"
#include "flexkane/stability.hpp"

namespace fs = std::filesystem;
using namespace flexkane;
using namespace flexkane::stability;

namespace {

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-stability-sweep-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

const std::set<std::string> kModalFailures{"singular_mass", "step_floor", "not_finite", "step_budget"};

StabilitySpec spec_for(LoadKind kind, const std::string& method = "present", int stretch = 2, int bending = 3) {
  StabilitySpec s = default_spec(kind);
  s.method = flexkane::choice_named<flexkane::Method>(method);
  s.stretch = stretch;
  s.bending = bending;
  return s;
}

// Boundaries of evenly spaced eta rows by the library's own grid + bisection.
std::vector<double> boundaries(StabilitySpec s, double eta_min, double eta_max, int rows, double load_max, int grid_load,
                               double tol) {
  s.eta_min = eta_min;
  s.eta_max = eta_max;
  s.grid_eta = rows;
  s.grid_load = grid_load;
  s.load_max = load_max;
  s.tolerance = tol;
  StabilityOptions o;
  o.mechanism = false;
  const StabilityResult r = run_stability(s, o);
  std::vector<double> out;
  for (const BoundaryPoint& b : r.boundary) {
    EXPECT_TRUE(b.found) << to_string(s.load) << ": no failure up to " << load_max << " at eta " << b.eta;
    out.push_back(b.critical);
  }
  return out;
}

}  // namespace

// Paper Sec. III: "successful integrations can be always achieved when external loads are
// smaller than certain values" (Figs. 11-13), present method, 2 stretch + 3 bending modes.
TEST(StabilityFigures, SmallLoadsAlwaysPass) {
  for (LoadKind kind : {LoadKind::torque, LoadKind::axial, LoadKind::lateral}) {
    const StabilitySpec s = spec_for(kind);
    const double small = kind == LoadKind::torque ? 0.02 : 0.1;
    for (double eta : {0.01, 0.3, 0.6}) {
      const Cell c = run_cell(s, eta, small);
      EXPECT_TRUE(c.ok) << to_string(kind) << " " << small << " at eta " << eta << ": " << c.failure << " " << c.error;
    }
  }
}

// Paper Sec. III: "integration failures always occur when external loads are larger than certain
// values" (Figs. 11-13). Each failure is one of docs/spec.md's named criteria; a step collapse comes with
// det M / det M0 near zero (the mass matrix going singular, Sec. III). A failed evaluation only
// rejects the step, so a det-sign failure is found with the accepted state right at the sign
// change (det M / det M0 ~ 1e-12), not at a trial stage that overshot from a healthy state.
TEST(StabilityFigures, LargeLoadsAlwaysFail) {
  for (LoadKind kind : {LoadKind::torque, LoadKind::axial, LoadKind::lateral}) {
    const StabilitySpec s = spec_for(kind);
    const double large = kind == LoadKind::lateral ? 12.0 : 3.0;
    for (double eta : {0.01, 0.3, 0.6}) {
      const Cell c = run_cell(s, eta, large);
      EXPECT_FALSE(c.ok) << to_string(kind) << " " << large << " at eta " << eta;
      EXPECT_TRUE(kModalFailures.count(c.failure)) << c.failure << " " << c.error;
      EXPECT_GT(c.t_fail, 0.0);
      EXPECT_LT(c.t_fail, c.t_end);
      if (c.failure == "step_floor") {
        EXPECT_LT(c.det_ratio_at_failure, 1e-2) << to_string(kind) << " at eta " << eta;
      }
      if (c.failure == "singular_mass") {
        EXPECT_LT(std::abs(c.det_ratio_at_failure), 1e-6) << to_string(kind) << " at eta " << eta;
      }
    }
  }
}

// Fig. 11: "the transition curve that divides the two regions rises monotonically as Tmax
// increases" -- the critical torque rises with eta. Figs. 12-13: "similar phenomena occur with
// R1max and R2max".
TEST(StabilityFigures, BoundaryRisesWithEta) {
  const auto t = boundaries(spec_for(LoadKind::torque), 0.05, 0.45, 3, 1.6, 8, 0.01);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_LT(t[0], t[1]) << "torque, eta 0.05 -> 0.25";
  EXPECT_LT(t[1], t[2]) << "torque, eta 0.25 -> 0.45";
  const auto a = boundaries(spec_for(LoadKind::axial), 0.01, 0.2, 2, 2.0, 8, 0.01);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_LT(a[0], a[1]) << "axial, eta 0.01 -> 0.2";
  const auto l = boundaries(spec_for(LoadKind::lateral), 0.01, 0.3, 3, 8.0, 8, 0.02);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_LT(l[0], l[1]) << "lateral, eta 0.01 -> 0.155";
  EXPECT_LT(l[1], l[2]) << "lateral, eta 0.155 -> 0.3";
}

// Cells are pure functions of (spec, eta, load): 1 and 2 threads give the same bytes (Fig. 11 plane).
TEST(StabilitySweep, ThreadCountDoesNotChangeResults) {
  StabilitySpec s = spec_for(LoadKind::torque);
  s.grid_load = 4;
  s.grid_eta = 4;
  s.tolerance = 0.02;
  StabilityOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.mechanism = two.mechanism = false;
  const StabilityResult a = run_stability(s, one), b = run_stability(s, two);
  EXPECT_EQ(cells_csv(a), cells_csv(b));
  EXPECT_EQ(boundary_csv(a), boundary_csv(b));
  EXPECT_GT(a.cells.size(), 16u);  // the grid and some bisection
}

// --shard K/N parts, written, read back and merged, equal the single run (Fig. 13 plane).
TEST(StabilitySweep, ShardsMergeToTheSingleRun) {
  StabilitySpec s = spec_for(LoadKind::lateral);
  s.grid_load = 3;
  s.grid_eta = 5;
  s.tolerance = 0.05;
  StabilityOptions o;
  o.mechanism = false;
  const StabilityResult whole = run_stability(s, o);
  std::vector<StabilityResult> parts;
  for (int k = 1; k <= 3; ++k) {
    StabilityOptions p = o;
    p.shard = k;
    p.shards = 3;
    const fs::path dir = scratch("part" + std::to_string(k));
    write_stability(dir.string(), run_stability(s, p), false);
    parts.push_back(read_stability(dir.string()));
  }
  const StabilityResult merged = merge(parts);
  EXPECT_EQ(cells_csv(merged), cells_csv(whole));
  EXPECT_EQ(boundary_csv(merged), boundary_csv(whole));
}

// The mechanism (Sec. III: "the system mass matrix ... becomes singular"): along the failing run
// the smallest singular value of M falls by orders of magnitude; the passing run recovers.
TEST(StabilitySweep, MechanismRunsShowTheMassMatrixGoingSingular) {
  StabilitySpec s = spec_for(LoadKind::torque);
  s.grid_load = 4;
  s.grid_eta = 3;
  s.eta_max = 0.2;
  s.tolerance = 0.01;
  StabilityResult r = run_stability(s, {});
  ASSERT_TRUE(r.mechanism.has_value());
  const Mechanism& m = *r.mechanism;
  EXPECT_TRUE(m.pass.ok) << m.pass.reason;
  EXPECT_TRUE(m.half.ok) << m.half.reason;
  ASSERT_FALSE(m.fail.ok);
  const std::size_t sv = m.fail.history.column("mass_min_singular_value");
  const double first = m.fail.history.rows.front()[sv], last = m.fail.history.rows.back()[sv];
  EXPECT_LT(last / first, 1e-3);
  const fs::path dir = scratch("mechanism");
  write_stability(dir.string(), r, false);
  EXPECT_TRUE(fs::exists(dir / "mechanism_fail.csv"));
  EXPECT_TRUE(fs::exists(dir / "mechanism_pass.csv"));
  EXPECT_TRUE(fs::exists(dir / "mechanism_half.csv"));
}

// Measured comparisons on the Fig. 11 plane (docs/stability.md): the symmetric mass matrix keeps
// the present method usable where the paper's non-symmetric one goes singular; the larger mode set
// (3x5, cond(M0) 4e5) fails sooner than 2x3; the classical method diverges (cf. paper Fig. 3)
// well inside the present method's range.
TEST(StabilityMethods, WhereEachMethodStops) {
  EXPECT_FALSE(run_cell(spec_for(LoadKind::torque), 0.2, 0.8).ok);
  EXPECT_TRUE(run_cell(spec_for(LoadKind::torque, "present-sym"), 0.2, 0.8).ok);
  EXPECT_TRUE(run_cell(spec_for(LoadKind::torque), 0.3, 0.5).ok);
  EXPECT_FALSE(run_cell(spec_for(LoadKind::torque, "present", 3, 5), 0.3, 0.5).ok);
  EXPECT_TRUE(run_cell(spec_for(LoadKind::torque), 0.3, 0.2).ok);
  EXPECT_FALSE(run_cell(spec_for(LoadKind::torque, "classical"), 0.3, 0.2).ok);
  // Fig. 12 plane: the axial force fails through det M changing sign; the symmetric form does not.
  const Cell axial = run_cell(spec_for(LoadKind::axial), 0.3, 1.6);
  EXPECT_EQ(axial.failure, "singular_mass");
  EXPECT_LT(std::abs(axial.det_ratio_at_failure), 1e-6) << "the accepted state is at the sign change";
  EXPECT_TRUE(run_cell(spec_for(LoadKind::axial, "present-sym"), 0.3, 1.6).ok);
}

// The FE reference has no mass matrix to lose: at a torque four times the paper's axis maximum,
// where the present method fails (as every modal method does, docs/stability.md), it integrates
// (Fig. 11 plane).
TEST(StabilityMethods, FeReferencePassesWhereTheModalMethodsFail) {
  if (!flexkane::has_fe()) GTEST_SKIP() << "this build has no FE reference";
  const Cell present = run_cell(spec_for(LoadKind::torque), 0.3, 3.2);
  EXPECT_FALSE(present.ok);
  const Cell fe = run_cell(spec_for(LoadKind::torque, "fe"), 0.3, 3.2);
  EXPECT_TRUE(fe.ok) << fe.failure << " " << fe.error;
  EXPECT_GT(fe.max_tip_lateral, 0.1);  // and the beam does deform a lot
}
