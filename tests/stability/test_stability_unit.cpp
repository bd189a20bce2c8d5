// Stability sweeps, the parts that need no integration: the dimensionless mapping of a cell
// (paper Eqs. 46, 55-57, 69, 72), validation messages, files that read back to the same bytes,
// and merge's checks. (Figs. 11-13 define the planes; docs/spec.md "Stability diagrams".)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "flexkane/stability.hpp"

namespace fs = std::filesystem;
using namespace flexkane;
using namespace flexkane::stability;

namespace {

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-stability-unit-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

std::string message_of(const StabilitySpec& s) {
  try {
    validate(s);
  } catch (const flexkane::InputError& e) {
    return e.what();
  }
  return "";
}

// A made-up result (no integration) with awkward numbers: NaNs, negatives, long decimals.
StabilityResult synthetic(int shard, int shards) {
  StabilityResult r;
  r.spec = default_spec(LoadKind::lateral);
  r.spec.grid_eta = 4;
  r.spec.grid_load = 2;
  r.shard = shard;
  r.shards = shards;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int row = 0; row < 4; ++row) {
    if (row % shards != shard - 1) continue;
    const double eta = 0.01 + 0.59 * row / 3;
    for (int k = 1; k <= 2; ++k) {
      Cell c;
      c.row = row;
      c.kind = "grid";
      c.seq = k;
      c.eta = eta;
      c.load = 6.0 * k / 2;
      c.ok = k == 1;
      c.failure = c.ok ? "" : "step_floor";
      c.t_end = 0.1 + 1.0 / 3.0;
      c.t_fail = c.ok ? nan : 0.1 * row + 1e-17;
      c.det_ratio_at_failure = c.ok ? nan : -1.25e-9;
      c.rcond_at_failure = c.ok ? nan : 3.3e-15;
      c.min_det_ratio = 0.7 / 3;
      c.min_rcond = 1e-6 / 7;
      c.max_tip_lateral = 0.123456789012345678;
      c.steps = 1000 + row;
      c.rhs_evals = 7000 + row;
      r.cells.push_back(c);
    }
    Cell b;
    b.row = row;
    b.kind = "bisect";
    b.seq = 1;
    b.eta = eta;
    b.load = 4.5;
    b.ok = true;
    b.t_end = 1;
    b.t_fail = b.det_ratio_at_failure = b.rcond_at_failure = nan;
    b.min_det_ratio = b.min_rcond = nan;  // as for the FE reference
    r.cells.push_back(b);
    BoundaryPoint p;
    p.row = row;
    p.eta = eta;
    p.found = row != 2;
    p.lo = p.found ? 4.5 : 6.0;
    p.hi = p.found ? 6.0 : nan;
    p.critical = p.found ? 5.25 : nan;
    p.first_fail_k = p.found ? 2 : 0;
    r.boundary.push_back(p);
  }
  r.wall_s = 1.5;
  r.cell_wall_s = 2.5;
  r.threads = 2;
  return r;
}

}  // namespace

// Eqs. 46, 55-57, 72 and the Problem-2 history (Eq. 69, t_f = 2.5 t_r): what one cell integrates.
TEST(StabilitySpec, CellSceneIsTheDimensionlessPlanePoint) {
  StabilitySpec s = default_spec(LoadKind::torque);
  EXPECT_DOUBLE_EQ(s.beam.slenderness() * s.beam.slenderness(), 2000.0);  // Problem 2: alpha^2 = S L^2 / I
  const double ts = std::sqrt(1.0 * 1e4 / 500);                            // t* = sqrt(rho L^4 / EI)
  EXPECT_DOUBLE_EQ(s.t_star(), ts);
  Scene c = cell_scene(s, 0.4472135954999579, 0.8);  // Problem 2's own point: t_r = 2 s, Tmax = 40 N m
  ASSERT_EQ(c.loads.size(), 1u);
  EXPECT_EQ(c.loads[0].kind, Load::Kind::torque);
  EXPECT_DOUBLE_EQ(c.loads[0].location, 0.0);
  EXPECT_NEAR(c.loads[0].history.amplitude, 40.0, 1e-12);  // Tbar = T L / EI
  EXPECT_NEAR(c.loads[0].history.t_rise, 2.0, 1e-12);
  EXPECT_NEAR(c.loads[0].history.t_final, 5.0, 1e-12);
  EXPECT_EQ(c.loads[0].history.kind, TimeHistory::Kind::smooth_trapezoid);
  EXPECT_NEAR(c.output.t_end, 15.0, 1e-12);  // t_f + sqrt(5) t* = 5 s + 10 s, as Problem 2
  EXPECT_DOUBLE_EQ(c.output.interval, ts / 200);

  s = default_spec(LoadKind::axial);
  c = cell_scene(s, 0.1, 0.2);
  EXPECT_EQ(c.loads[0].kind, Load::Kind::force);
  EXPECT_EQ(c.loads[0].direction, Direction::a1);
  EXPECT_NEAR(c.loads[0].history.amplitude, 0.2 * 500 / 100, 1e-15);  // Rbar = R L^2 / EI
  s = default_spec(LoadKind::lateral);
  s.location = 0.5;
  c = cell_scene(s, 0.1, 1.0);
  EXPECT_EQ(c.loads[0].direction, Direction::a2);
  EXPECT_DOUBLE_EQ(c.loads[0].location, 5.0);
}

TEST(StabilitySpec, ValidationNamesTheOption) {
  StabilitySpec s = default_spec(LoadKind::torque);
  EXPECT_EQ(message_of(s), "");
  auto with = [&](auto change) {
    StabilitySpec t = s;
    change(t);
    return message_of(t);
  };
  EXPECT_EQ(with([](StabilitySpec& t) { t.bending = 0; }).rfind("--bending:", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.grid_load = 1; }).rfind("--grid-load (or --grid):", 0), 0u);  // names the flag that sets it
  // Both axes within 2..10000, the plane too large to finish: refused by its cell count.
  EXPECT_EQ(with([](StabilitySpec& t) { t.grid_load = t.grid_eta = 10000; }).rfind("--grid (--grid-load x --grid-eta):", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.grid_load = t.grid_eta = 1000; }), "");
  EXPECT_EQ(with([](StabilitySpec& t) {
              t.grid_load = 1000;
              t.grid_eta = 1001;
            }).rfind("--grid (--grid-load x --grid-eta):", 0),
            0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.eta_min = 0; }).rfind("--eta-min:", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.eta_max = 0.005; }).rfind("--eta-max:", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.location = -0.1; }).rfind("--at:", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.tolerance = 0; }).rfind("--tol:", 0), 0u);
  EXPECT_EQ(with([](StabilitySpec& t) { t.load_max = -1; }).rfind("--load-max:", 0), 0u);
  EXPECT_NE(with([](StabilitySpec& t) { t.integrator.rtol = -1; }).find("integrator.rtol"), std::string::npos);
  EXPECT_THROW(parse_load_kind("twist"), flexkane::InputError);
}

TEST(StabilitySpec, JsonRoundTrip) {
  StabilitySpec s = default_spec(LoadKind::axial);
  s.method = flexkane::Method::present_sym;
  s.stretch = 3;
  s.bending = 5;
  s.theta0 = 0.1 + 0.2;
  s.direction = Direction::n2;
  s.fe.elements = 12;
  EXPECT_EQ(to_json(spec_from_json(to_json(s))), to_json(s));
}

// What merge relies on: a written part reads back to a result that writes the same bytes.
TEST(StabilityFiles, WriteReadWriteGivesTheSameBytes) {
  const StabilityResult r = synthetic(1, 1);
  const fs::path dir = scratch("roundtrip");
  write_stability(dir.string(), r, false);
  const StabilityResult back = read_stability(dir.string());
  EXPECT_EQ(cells_csv(back), cells_csv(r));
  EXPECT_EQ(boundary_csv(back), boundary_csv(r));
  EXPECT_EQ(boundary_csv(r).rfind("eta,critical_load\n", 0), 0u);
  EXPECT_NE(boundary_csv(r).find(",nan\n"), std::string::npos);  // the row without a boundary
  EXPECT_EQ(to_json(back.spec), to_json(r.spec));
}

TEST(StabilityFiles, MergeChecksTheParts) {
  const StabilityResult whole = synthetic(1, 1);
  StabilityResult a = synthetic(1, 2), b = synthetic(2, 2);
  const StabilityResult m = merge({b, a});
  EXPECT_EQ(cells_csv(m), cells_csv(whole));
  EXPECT_EQ(boundary_csv(m), boundary_csv(whole));
  EXPECT_TRUE(m.complete());
  auto message = [](std::vector<StabilityResult> parts) {
    try {
      merge(std::move(parts));
    } catch (const flexkane::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({a}).find("shards 2 of 2 are missing"), std::string::npos);
  EXPECT_NE(message({a, a}).find("shard 1 given twice"), std::string::npos);
  StabilityResult other = b;
  other.spec.tolerance *= 2;
  EXPECT_NE(message({a, other}).find("specs differ"), std::string::npos);
  EXPECT_NE(message({}).find("at least one part"), std::string::npos);
}

TEST(StabilityFiles, ReadingSomethingElseSaysWhat) {
  const fs::path dir = scratch("not-a-sweep");
  fs::create_directories(dir);
  try {
    read_stability(dir.string());
    FAIL() << "expected an InputError";
  } catch (const flexkane::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stability.json"), std::string::npos) << e.what();
  }
}
