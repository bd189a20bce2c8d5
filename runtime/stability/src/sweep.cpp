// Running a sweep: cells on a pool of std::threads (each cell a pure function of its inputs, so
// the results do not depend on the thread count), bisection per eta row, shards and merging.
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "flexkane/interrupt.hpp"
#include "flexkane/result.hpp"  // thread_cpu_seconds
#include "flexkane/scene_io.hpp"
#include "flexkane/run.hpp"
#include "flexkane/stability.hpp"

namespace flexkane::stability {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs job(i) for i in [0, count) on `threads` workers; the calling thread reports progress.
// No exception leaves a worker: the first one thrown is kept, the other workers stop taking
// jobs, and it is rethrown here after every thread has joined.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& job,
                  const std::function<void()>& poll) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> running{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    try {
      for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) job(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = count;
    }
    running.fetch_sub(1);
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(count, 1))));
  running = n;
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) pool.emplace_back(worker);
  std::exception_ptr poll_error;  // a throwing progress callback must not leave threads unjoined
  while (running.load() > 0) {
    (void)interrupt_signal();  // a host's poll (interrupt.hpp: Python's Ctrl-C) runs on this thread
    if (poll && !poll_error) try {
        poll();
      } catch (...) {
        poll_error = std::current_exception();
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (poll_error) std::rethrow_exception(poll_error);
  if (poll) poll();
}

std::vector<double> etas(const StabilitySpec& s) {
  std::vector<double> e(static_cast<std::size_t>(s.grid_eta));
  for (int j = 0; j < s.grid_eta; ++j) e[static_cast<std::size_t>(j)] = s.eta_min + (s.eta_max - s.eta_min) * j / (s.grid_eta - 1);
  return e;
}

double grid_load(const StabilitySpec& s, int k) { return s.load_max * k / s.grid_load; }

int bisection_steps(double lo, double hi, double tol) {
  int n = 0;
  for (double w = hi - lo; w > tol; w /= 2) ++n;
  return n;
}

}  // namespace

Cell run_cell(const StabilitySpec& spec, double eta, double load_bar, const KernelOptions& kernels) {
  Cell c;
  c.eta = eta;
  c.load = load_bar;
  c.t_fail = kNaN;
  c.det_ratio_at_failure = c.rcond_at_failure = c.min_det_ratio = c.min_rcond = kNaN;
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_seconds();
  try {
    const Scene scene = cell_scene(spec, eta, load_bar);
    c.t_end = scene.output.t_end;
    SimulateOptions o;
    o.kernels = kernels;
    o.kernels.log = nullptr;  // kernels are found before the sweep starts
    o.mass_health = true;
    const RunResult r = run(scene, o);
    c.ok = r.ok;
    c.failure = r.ok ? "" : (r.failure.empty() ? "unknown" : r.failure);
    c.steps = r.steps;
    c.rhs_evals = r.rhs_evals;
    if (!r.ok) {
      c.t_fail = r.extra.contains("t_failed") && r.extra["t_failed"].is_number() ? r.extra["t_failed"].get<double>() : r.t_reached;
      if (r.extra.contains("state_at_failure")) {
        const auto& sf = r.extra["state_at_failure"];
        if (sf.contains("mass_det_ratio") && sf["mass_det_ratio"].is_number()) c.det_ratio_at_failure = sf["mass_det_ratio"].get<double>();
        if (sf.contains("mass_rcond") && sf["mass_rcond"].is_number()) c.rcond_at_failure = sf["mass_rcond"].get<double>();
      }
    }
    const History& h = r.history;
    auto col = [&](const std::string& name) -> long {
      for (std::size_t i = 0; i < h.columns.size(); ++i)
        if (h.columns[i] == name) return static_cast<long>(i);
      return -1;
    };
    const long det = col("mass_det_ratio"), rc = col("mass_rcond"), tip = col("tip_lateral");
    double max_tip = 0;
    for (const auto& row : h.rows) {
      if (det >= 0) c.min_det_ratio = std::isnan(c.min_det_ratio) ? row[static_cast<std::size_t>(det)] : std::min(c.min_det_ratio, row[static_cast<std::size_t>(det)]);
      if (rc >= 0) c.min_rcond = std::isnan(c.min_rcond) ? row[static_cast<std::size_t>(rc)] : std::min(c.min_rcond, row[static_cast<std::size_t>(rc)]);
      if (tip >= 0 && std::isfinite(row[static_cast<std::size_t>(tip)])) max_tip = std::max(max_tip, std::abs(row[static_cast<std::size_t>(tip)]));
    }
    c.max_tip_lateral = max_tip / spec.beam.L;
  } catch (const Interrupted&) {
    throw;  // a stop request ends the sweep (parallel_for rethrows it), it is no cell's error
  } catch (const std::exception& e) {
    c.ok = false;
    c.failure = "error";
    c.error = e.what();
  } catch (...) {
    c.ok = false;
    c.failure = "error";
    c.error = "unknown exception";
  }
  c.wall_s = seconds_since(t0);
  c.cpu_s = thread_cpu_seconds() - cpu0;
  return c;
}

namespace {
// Brackets from the grid, row by row: the first failing load and the load before it (lo, hi).
std::vector<BoundaryPoint> grid_brackets(const StabilitySpec& spec, const std::vector<int>& rows,
                                         const std::vector<double>& eta, const std::vector<Cell>& grid) {
  std::vector<BoundaryPoint> bounds(rows.size());
  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    BoundaryPoint& b = bounds[ri];
    b.row = rows[ri];
    b.eta = eta[static_cast<std::size_t>(rows[ri])];
    for (int k = 1; k <= spec.grid_load; ++k) {
      const Cell& c = grid[ri * static_cast<std::size_t>(spec.grid_load) + static_cast<std::size_t>(k - 1)];
      if (!c.ok && b.first_fail_k == 0)
        b.first_fail_k = k;
      else if (c.ok && b.first_fail_k != 0)
        b.passes_above = true;
    }
    if (b.first_fail_k > 0) {
      b.found = true;
      b.lo = b.first_fail_k > 1 ? grid_load(spec, b.first_fail_k - 1)
                                : 0.0;  // zero load: the beam stays at rest
      b.hi = grid_load(spec, b.first_fail_k);
    } else {
      b.lo = spec.load_max;
      b.hi = kNaN;
    }
  }
  return bounds;
}
}  // namespace

StabilityResult run_stability(const StabilitySpec& spec, const StabilityOptions& options) {
  validate(spec);
  if (options.shards < 1) throw InputError("--shard", 0, "", "expected K/N with N >= 1");
  if (options.shard < 1 || options.shard > options.shards)
    throw InputError("--shard", 0, "", "expected K/N with 1 <= K <= N; got " + std::to_string(options.shard) + "/" +
                                           std::to_string(options.shards));
  if (options.threads < 0) throw InputError("--threads", 0, "", "expected N >= 1");
  if (spec.method == Method::fe && !has_fe()) throw EnvironmentError("--method fe: this build has no FE reference");
  // Find (or generate and compile) the kernels once, here, before any thread needs them.
  if (spec.method != Method::fe) {
    gsl_errors_off();
    find_kernel(kernel_request(cell_scene(spec, spec.eta_min, spec.load_max)), options.kernels);
  }
  const int threads =
      options.threads > 0 ? options.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  StabilityResult result;
  result.spec = spec;
  result.shard = options.shard;
  result.shards = options.shards;
  result.threads = threads;
  const auto t0 = Clock::now();

  const std::vector<double> eta = etas(spec);
  std::vector<int> rows;
  for (int j = 0; j < spec.grid_eta; ++j)
    if (j % options.shards == options.shard - 1) rows.push_back(j);

  std::atomic<long> done{0};
  long total = static_cast<long>(rows.size()) * spec.grid_load;
  auto poll = [&] {
    if (options.progress) options.progress(Progress{done.load(), total, seconds_since(t0)});
  };

  // 1. The grid.
  std::vector<Cell> grid(rows.size() * static_cast<std::size_t>(spec.grid_load));
  parallel_for(
      grid.size(), threads,
      [&](std::size_t i) {
        const int r = rows[i / static_cast<std::size_t>(spec.grid_load)];
        const int k = static_cast<int>(i % static_cast<std::size_t>(spec.grid_load)) + 1;
        Cell c = run_cell(spec, eta[static_cast<std::size_t>(r)], grid_load(spec, k), options.kernels);
        c.row = r;
        c.kind = "grid";
        c.seq = k;
        grid[i] = std::move(c);
        done.fetch_add(1);
      },
      poll);

  // 2. Brackets from the grid: the first failing load of each row and the load before it.
  std::vector<BoundaryPoint> bounds = grid_brackets(spec, rows, eta, grid);
  if (spec.bisect)
    for (const BoundaryPoint& b : bounds)
      if (b.found) total += bisection_steps(b.lo, b.hi, spec.tolerance);

  // 3. Bisection, one row per task (a row's steps are sequential; rows run in parallel).
  std::vector<std::vector<Cell>> bis(rows.size());
  if (spec.bisect)
    parallel_for(
        rows.size(), threads,
        [&](std::size_t ri) {
          BoundaryPoint& b = bounds[ri];
          if (!b.found) return;
          int step = 0;
          while (b.hi - b.lo > spec.tolerance) {
            const double mid = 0.5 * (b.lo + b.hi);
            Cell c = run_cell(spec, b.eta, mid, options.kernels);
            c.row = b.row;
            c.kind = "bisect";
            c.seq = ++step;
            (c.ok ? b.lo : b.hi) = mid;
            bis[ri].push_back(std::move(c));
            done.fetch_add(1);
          }
        },
        poll);
  for (BoundaryPoint& b : bounds) b.critical = b.found ? 0.5 * (b.lo + b.hi) : kNaN;

  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    for (int k = 0; k < spec.grid_load; ++k)
      result.cells.push_back(std::move(grid[ri * static_cast<std::size_t>(spec.grid_load) + static_cast<std::size_t>(k)]));
    for (Cell& c : bis[ri]) result.cells.push_back(std::move(c));
  }
  result.boundary = std::move(bounds);
  for (const Cell& c : result.cells) {
    result.cell_wall_s += c.wall_s;
    result.cell_cpu_s += c.cpu_s;
  }
  if (options.mechanism && result.complete()) add_mechanism(result, options.kernels);
  result.wall_s = seconds_since(t0);
  return result;
}

void add_mechanism(StabilityResult& result, const KernelOptions& kernels) {
  const StabilitySpec& spec = result.spec;
  if (spec.method == Method::fe) return;  // constant mass matrix: nothing to show
  // The row with a boundary nearest mid-eta (ties: the lower row).
  const double mid = 0.5 * (spec.eta_min + spec.eta_max);
  const BoundaryPoint* best = nullptr;
  for (const BoundaryPoint& b : result.boundary)
    if (b.found && (!best || std::abs(b.eta - mid) < std::abs(best->eta - mid))) best = &b;
  if (!best) return;
  Mechanism m;
  m.eta = best->eta;
  m.load_fail = best->hi;
  m.load_pass = best->lo > 0 ? best->lo : 0.5 * best->hi;
  SimulateOptions o;
  o.kernels = kernels;
  o.kernels.log = nullptr;
  o.mass_health = true;
  o.mass_singular_value = true;
  m.load_half = 0.5 * best->critical;
  m.pass = simulate_modal(cell_scene(spec, m.eta, m.load_pass), o);
  m.fail = simulate_modal(cell_scene(spec, m.eta, m.load_fail), o);
  m.half = simulate_modal(cell_scene(spec, m.eta, m.load_half), o);
  result.mechanism = std::move(m);
}

StabilityResult merge(std::vector<StabilityResult> parts) {
  if (parts.empty()) throw InputError("", 0, "", "expected at least one part");
  const nlohmann::json spec0 = to_json(parts[0].spec);
  const int shards = parts[0].shards;
  std::set<int> seen;
  for (const StabilityResult& p : parts) {
    if (to_json(p.spec) != spec0)
      throw InputError("", 0, "", "the parts are of different sweeps (their specs differ: " + spec0.dump() + " vs " + to_json(p.spec).dump() + ")");
    if (p.shards != shards)
      throw InputError("", 0, "", "the parts were cut into different numbers of shards (" + std::to_string(shards) +
                                  " and " + std::to_string(p.shards) + ")");
    if (!seen.insert(p.shard).second) throw InputError("", 0, "", "shard " + std::to_string(p.shard) + " given twice");
  }
  std::string missing;
  for (int k = 1; k <= shards; ++k)
    if (!seen.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw InputError("", 0, "", "shards " + missing + " of " + std::to_string(shards) + " are missing");

  std::set<int> rows;
  for (const StabilityResult& p : parts)
    for (const BoundaryPoint& b : p.boundary)
      if (!rows.insert(b.row).second) throw InputError("", 0, "", "eta row " + std::to_string(b.row) + " is in two parts");
  if (static_cast<int>(rows.size()) != parts[0].spec.grid_eta)
    throw InputError("", 0, "", "the parts hold " + std::to_string(rows.size()) + " of the sweep's " +
                                std::to_string(parts[0].spec.grid_eta) + " eta rows");

  StabilityResult out;
  out.spec = parts[0].spec;
  out.shard = out.shards = 1;
  for (StabilityResult& p : parts) {
    out.cells.insert(out.cells.end(), std::make_move_iterator(p.cells.begin()), std::make_move_iterator(p.cells.end()));
    out.boundary.insert(out.boundary.end(), p.boundary.begin(), p.boundary.end());
    out.wall_s += p.wall_s;
    out.cell_wall_s += p.cell_wall_s;
    out.cell_cpu_s += p.cell_cpu_s;
    out.threads = std::max(out.threads, p.threads);
  }
  auto kind_order = [](const std::string& k) { return k == "grid" ? 0 : 1; };
  std::stable_sort(out.cells.begin(), out.cells.end(), [&](const Cell& a, const Cell& b) {
    if (a.row != b.row) return a.row < b.row;
    if (kind_order(a.kind) != kind_order(b.kind)) return kind_order(a.kind) < kind_order(b.kind);
    return a.seq < b.seq;
  });
  std::sort(out.boundary.begin(), out.boundary.end(), [](const BoundaryPoint& a, const BoundaryPoint& b) { return a.row < b.row; });
  return out;
}

}  // namespace flexkane::stability
