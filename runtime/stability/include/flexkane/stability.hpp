// Stability diagrams (Seo & Yoo 2002, Figs. 11-13; docs/spec.md "Stability diagrams"; docs/stability.md).
//
// A sweep integrates one beam under one load of the Problem-2 shape (Eq. 69, a smooth trapezoid)
// over the dimensionless plane (load maximum, eta):
//   torque  T(t)  = Tbar  EI / L   * h(t)     (Eq. 57), about a3 = n3
//   axial   R1(t) = R1bar EI / L^2 * h(t)     (Eq. 55), along a1 (follower: frame A)
//   lateral R2(t) = R2bar EI / L^2 * h(t)     (Eq. 56), along a2 (follower: frame A)
// with h the unit smooth trapezoid of rise t_r = eta t*, fall t_r, end t_f = 2.5 t_r, and
// t* = sqrt(rho L^4 / EI) (Eq. 46). Each run goes to t_f + settle t* and passes when it gets
// there; it fails with RunResult.failure's kind (singular_mass, step_floor, not_finite,
// step_budget, gsl for the modal methods; newton, not_finite for the FE reference).
//
// A sweep is a grid (grid_load x grid_eta cells, loads load_max * k / grid_load, k = 1..grid_load,
// etas evenly from eta_min to eta_max) and, per eta row, a bisection of the first pass -> fail
// transition along the load to a bracket no wider than `tolerance`. Every cell is a pure function
// of (spec, eta, load): results do not depend on the thread count or on sharding.
//
// Library use (what `flexkane stability` does):
//   StabilitySpec spec = default_spec(LoadKind::torque);   // the paper's axes, Problem 2's beam
//   spec.grid_load = spec.grid_eta = 8;                    // a reduced grid
//   StabilityResult r = run_stability(spec, {});            // all cores, bisection, mechanism runs
//   write_stability("out/fig11", r);                        // cells.csv, boundary.csv, charts
// Units: loads and eta dimensionless (paper Eqs. 55-57, 72); times in s unless named tau.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flexkane/kernels.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::stability {

// A figure that was not measured (written as null in JSON, empty in CSV).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class LoadKind { torque, axial, lateral };
std::string to_string(LoadKind kind);
LoadKind parse_load_kind(const std::string& name);  // "torque" | "axial" | "lateral"; throws InputError

struct StabilitySpec {
  LoadKind load = LoadKind::torque;
  Method method = Method::present;
  int stretch = 2, bending = 3;     // modal methods
  Beam beam;                        // default_spec: Problem 2 (rho 1, EA 1e4, EI 500, L 10; alpha^2 = 2000)
  double location = 0;              // delta = d / L of the load point (0 = left end, paper Fig. 2b)
  Direction direction = Direction::a1;  // forces: a1 (axial) or a2 (lateral) by default; n1/n2 allowed
  double theta0 = 0;                // initial attitude, rad (matters only for n1/n2 forces)
  double load_max = 0.8;            // load axis 0..load_max (dimensionless)
  double eta_min = 0.01, eta_max = 0.6;
  int grid_load = 16, grid_eta = 16;
  double tolerance = 1e-3;          // bisection: final bracket width (dimensionless load)
  bool bisect = true;
  double settle = 2.2360679774997898;  // run to t_f + settle t* (default sqrt(5): Problem 2's 10 s)
  double samples_per_tstar = 200;   // output samples (and rcond-floor checks) per t*
  Integrator integrator;            // default_spec: rkf45, rtol 1e-8, atol 1e-10, floors below
  FeSettings fe;                    // default_spec: 40 elements, time step 1e-3 s, rho_inf 1

  double t_star() const { return beam.reference_time(); }
  // Dimensional load maximum (N m or N) for a dimensionless one.
  double dimensional(double load_bar) const;
};

// The defaults documented in docs/stability.md: Problem 2's beam, left end, follower force,
// load axes torque 0..0.8 (Fig. 11's), axial 0..2 (ten times Fig. 12's 0..0.2: nothing fails below),
// lateral 0..6 (our copy of Fig. 13 prints none); eta 0.01..0.6; settle sqrt(5) t*.
StabilitySpec default_spec(LoadKind kind);
// The paper's load axis maximum for a kind (0.8, 0.2; lateral: none printed -> nullopt).
std::optional<double> paper_load_axis(LoadKind kind);
// At most this many grid cells (a million runs: hours to days on one machine), so that a grid
// within both axes' bounds cannot start a sweep that never finishes.
inline constexpr long long kMaxStabilityCells = 1'000'000;
// Throws InputError naming the field (the option that sets it) and what was expected.
void validate(const StabilitySpec& spec);
nlohmann::json to_json(const StabilitySpec& spec);
StabilitySpec spec_from_json(const nlohmann::json& j);  // throws InputError

// The scene one cell integrates (one load named "load"; end time t_f + settle t*).
Scene cell_scene(const StabilitySpec& spec, double eta, double load_bar);

struct Cell {
  int row = 0;              // eta row (0 .. grid_eta-1)
  std::string kind;         // "grid" | "bisect"
  int seq = 0;              // grid: load index k (1..grid_load); bisect: step 1, 2, ...
  double eta = 0, load = 0; // dimensionless
  bool ok = false;
  std::string failure;      // RunResult.failure ("" when ok); "error" if the cell could not run
  std::string error;        // message when failure == "error" (not written to cells.csv)
  double t_end = 0;         // s, the end time asked for
  double t_fail = 0;        // s, when the run failed (0 when ok)
  double det_ratio_at_failure = 0, rcond_at_failure = 0;  // modal methods, NaN otherwise
  double min_det_ratio = 0, min_rcond = 0;  // over the samples (modal methods; NaN otherwise)
  double max_tip_lateral = 0;  // max |u2(L)| / L over the samples
  long steps = 0, rhs_evals = 0;
  double wall_s = 0;        // not deterministic: kept out of cells.csv
  double cpu_s = 0;         // CPU time of the cell's thread (not deterministic either)
};

// Per eta row: the first pass -> fail transition in load. critical = (lo + hi) / 2 with
// hi - lo <= tolerance; NaN when no grid cell of the row failed (no boundary below load_max).
struct BoundaryPoint {
  int row = 0;
  double eta = 0;
  double critical = 0, lo = 0, hi = 0;
  bool found = false;
  int first_fail_k = 0;       // grid load index of the first failing cell (0 when none)
  bool passes_above = false;  // a grid cell above first_fail_k passes (the row is not monotone)
};

// Runs that show the mechanism: det M / det M0 and the smallest singular value of M over time,
// just below (pass) and just above (fail) the boundary at the row nearest mid-eta, and at half
// the critical load (half) for contrast.
struct Mechanism {
  double eta = 0, load_pass = 0, load_fail = 0, load_half = 0;
  RunResult pass, fail, half;  // histories carry mass_det_ratio, mass_rcond, mass_min_singular_value
};

struct StabilityResult {
  StabilitySpec spec;
  int shard = 1, shards = 1;   // which part of the sweep this is (1/1: whole)
  std::vector<Cell> cells;     // ordered by (row, grid before bisect, seq)
  std::vector<BoundaryPoint> boundary;  // ordered by row
  std::optional<Mechanism> mechanism;   // whole sweeps of modal methods
  double wall_s = 0;           // elapsed (parts: summed)
  double cell_wall_s = 0;      // sum over cells
  double cell_cpu_s = 0;       // sum over cells of their threads' CPU time
  int threads = 1;
  bool complete() const { return shard == 1 && shards == 1; }
};

struct Progress {
  long done = 0, total = 0;  // cells finished / planned (total grows when bisection starts)
  double elapsed_s = 0;
};

struct StabilityOptions {
  int threads = 0;             // 0: std::thread::hardware_concurrency()
  int shard = 1, shards = 1;   // rows j with j % shards == shard - 1
  bool mechanism = true;       // run the two mechanism cases (whole sweeps of modal methods)
  KernelOptions kernels;
  std::function<void(const Progress&)> progress;  // called from the calling thread only
};

// Runs one cell (never throws: a cell that cannot run has failure "error").
Cell run_cell(const StabilitySpec& spec, double eta, double load_bar, const KernelOptions& kernels = {});

// Runs a sweep (or one shard of it). Throws InputError for a bad spec or options,
// KernelError when the model's kernels cannot be had; numerical failures are results.
StabilityResult run_stability(const StabilitySpec& spec, const StabilityOptions& options = {});

// Computes the mechanism runs for a whole result (run_stability does it when asked; merge too).
void add_mechanism(StabilityResult& result, const KernelOptions& kernels = {});

// Joins the parts of one sweep (same spec, shards 1..N each once) into the whole result.
// Throws InputError saying what does not match.
StabilityResult merge(std::vector<StabilityResult> parts);

// Writes DIR/cells.csv, DIR/boundary.csv (header exactly "eta,critical_load"), DIR/stability.json
// (spec, part, boundary details, timings) and, for whole results with charts = true,
// DIR/stability.{png,svg,gp} (cells by outcome, boundary, the paper's axis range) and, with a
// mechanism, DIR/mechanism_{pass,fail,half}.csv and DIR/mechanism.{png,svg,gp}. Every file is written
// whole or not at all. Throws EnvironmentError on I/O or gnuplot failure.
void write_stability(const std::string& dir, const StabilityResult& result, bool charts = true);

// Reads what write_stability wrote (a part or a whole; the mechanism is not read back).
// Throws InputError naming the file and what is wrong.
StabilityResult read_stability(const std::string& dir);

// The CSV text of cells.csv and boundary.csv (what write_stability writes).
std::string cells_csv(const StabilityResult& result);
std::string boundary_csv(const StabilityResult& result);

}  // namespace flexkane::stability
