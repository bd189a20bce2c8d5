// Convergence and cost of the FE reference on the paper's problems (issue 4, docs/fe.md).
//
//   fe_convergence [--quick] [--problem2-only | --problem1-only]
//
// Problem 2 (Seo & Yoo 2002, Table 1, Eqs. 69-71): the error of a run is the maximum over the
// sampled times (every 0.01 s, 0..15 s) of |tip_lateral - tip_lateral of the finest run|. Sweeps:
// elements at the finest step, steps at a fixed mesh, wall time over an (elements, step) grid, and
// the coarsest (elements, step) pair whose error against the finest run is <= 1 mm.
// Problem 1 cases 2 and 3 (Eq. 68): tip-deflection peaks, and the step needed for the bending
// response with rho_inf = 1 and 0.8 and with the energy-momentum scheme. Wall and CPU times are of
// one run each (CPU time is the better measure on a loaded machine), not averages.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using namespace flexkane;

// The paper's problems from the shipped scenes, run with the FE reference.
Scene shipped(const std::string& file) {
  Scene s = load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + file);
  s.method = flexkane::Method::fe;
  return s;
}

// Problem 1 with the torque at dT (case 2: 0, case 3: L/2).
Scene problem1(double dT) {
  Scene s = shipped("problem1_case2.toml");
  s.loads[0].location = dT;
  return s;
}

Scene problem2() { return shipped("problem2.toml"); }

struct Run {
  int elements;
  double h, rho;
  fe::Scheme scheme;
  RunResult r;
  std::vector<double> tip;
};

Run run(Scene s, int elements, double h, double rho = 1.0,
        fe::Scheme scheme = fe::Scheme::generalized_alpha) {
  s.fe.elements = elements;
  s.fe.time_step = h;
  s.fe.rho_infinity = rho;
  fe::Options o;
  o.scheme = scheme;
  Run out{elements, h, rho, scheme, fe::simulate(s, o), {}};
  const std::size_t c = out.r.history.column("tip_lateral");
  for (const auto& row : out.r.history.rows) out.tip.push_back(row[c]);
  return out;
}

// max_t |tip - tip_ref| over the common samples; infinity if the run failed.
double error(const Run& a, const Run& ref) {
  if (!a.r.ok) return INFINITY;
  double e = 0;
  for (std::size_t k = 0; k < std::min(a.tip.size(), ref.tip.size()); ++k)
    e = std::max(e, std::abs(a.tip[k] - ref.tip[k]));
  return e;
}

void header(const char* title) { std::printf("\n## %s\n\n", title); }

void row(const Run& a, double err) {
  char scheme[16];
  if (a.scheme == fe::Scheme::energy_momentum)
    std::snprintf(scheme, sizeof scheme, "EM");
  else
    std::snprintf(scheme, sizeof scheme, "GA %.1f", a.rho);
  std::printf("| %4d | %8.2e | %-6s | %-6s | %7ld | %8s | %8.3f | %8.3f | %10.3e |\n", a.elements, a.h,
              scheme, a.r.ok ? "ok" : "FAILED", a.r.steps, a.r.extra["newton_iterations"].dump().c_str(),
              a.r.wall_s, a.r.cpu_s, err);
  std::fflush(stdout);
}

// Scheme: GA rho = generalized-alpha with that rho_infinity; EM = energy-momentum midpoint rule.
void table_head() {
  std::printf(
      "| elements | h (s) | scheme | status | steps | Newton | wall (s) | CPU (s) | max abs(tip - finest) "
      "(m) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
}

void peaks(const char* what, const Run& a) {
  double lo = 0, hi = 0, tlo = 0, thi = 0;
  for (std::size_t k = 0; k < a.tip.size(); ++k) {
    if (a.tip[k] < lo) lo = a.tip[k], tlo = 0.01 * k;
    if (a.tip[k] > hi) hi = a.tip[k], thi = 0.01 * k;
  }
  std::printf(
      "- %s (%d elements, h = %g s, rho_inf %.1f): %s; tip_lateral min %.5f m at %.2f s, max %.5f m at %.2f "
      "s\n",
      what, a.elements, a.h, a.rho, a.r.ok ? "ok" : a.r.reason.c_str(), lo, tlo, hi, thi);
}

void problem2_study(bool quick) {
  const Scene s = problem2();
  const int n_ref = quick ? 40 : 160;
  const double h_ref = quick ? 1e-3 : 2.5e-4;
  header("Problem 2: the finest run");
  const Run ref = run(s, n_ref, h_ref);
  table_head();
  row(ref, 0.0);
  std::printf("\n");
  peaks("Problem 2", ref);

  header("Problem 2: elements at the finest step");
  table_head();
  std::vector<std::pair<int, double>> by_elements;
  for (int n : quick ? std::vector<int>{5, 10, 20} : std::vector<int>{5, 10, 20, 40, 80}) {
    const Run a = run(s, n, h_ref);
    row(a, error(a, ref));
    by_elements.emplace_back(n, error(a, ref));
  }

  const int n_time = quick ? 20 : 40;
  header("Problem 2: steps at a fixed mesh (error against the same mesh at the finest step)");
  const Run ref_n = n_time == n_ref ? ref : run(s, n_time, h_ref);
  table_head();
  std::vector<std::pair<double, double>> by_step;
  const std::vector<double> steps = quick ? std::vector<double>{8e-3, 4e-3, 2e-3}
                                          : std::vector<double>{1.6e-2, 8e-3, 4e-3, 2e-3, 1e-3, 5e-4};
  for (double h : steps) {
    const Run a = run(s, n_time, h);
    row(a, error(a, ref_n));
    by_step.emplace_back(h, error(a, ref_n));
  }
  for (double h : steps) {
    const Run a = run(s, n_time, h, 1.0, fe::Scheme::energy_momentum);
    row(a, error(a, ref_n));
  }

  header("Problem 2: wall time over (elements, step), error against the finest run");
  table_head();
  struct Cell {
    int n;
    double h, err, wall, cpu;
  };
  std::vector<Cell> cells;
  for (int n : quick ? std::vector<int>{10, 20} : std::vector<int>{10, 20, 40, 80})
    for (double h : quick ? std::vector<double>{4e-3, 2e-3} : std::vector<double>{8e-3, 4e-3, 2e-3, 1e-3}) {
      const Run a = run(s, n, h);
      row(a, error(a, ref));
      cells.push_back({n, h, error(a, ref), a.r.wall_s, a.r.cpu_s});
    }

  header("Problem 2: converged to 1 mm");
  const Cell* best = nullptr;
  for (const Cell& c : cells)
    if (c.err <= 1e-3 && (!best || c.cpu < best->cpu)) best = &c;
  if (best)
    std::printf(
        "cheapest grid cell with max |tip - finest| <= 1 mm: %d elements, h = %g s (error %.3e m, %.3f s "
        "CPU)\n",
        best->n, best->h, best->err, best->cpu);
  else
    std::printf("no cell of the grid reaches 1 mm\n");
  // A pair whose separately measured element error (at the finest step) and time error (at n_time
  // elements) add up to <= 1 mm: converged without relying on the two errors cancelling.
  int bn = 0;
  double bh = 0, be = 0;
  for (const auto& [n, en] : by_elements)
    for (const auto& [h, eh] : by_step)
      if (en + eh <= 1e-3 && (bn == 0 || n / h < bn / bh)) bn = n, bh = h, be = en + eh;
  if (bn) {
    const Run a = run(s, bn, bh);
    std::printf(
        "cheapest pair with element error + time error <= 1 mm: %d elements, h = %g s (sum %.3e m); "
        "measured against the finest run: %.3e m, %.3f s wall, %.3f s CPU\n",
        bn, bh, be, error(a, ref), a.r.wall_s, a.r.cpu_s);
  }
}

void problem1_study(bool quick) {
  for (double dT : {0.0, 5.0}) {
    const char* name =
        dT == 0 ? "Problem 1 case 2 (torque at the left end)" : "Problem 1 case 3 (torque at L/2)";
    const Scene s = problem1(dT);
    header(name);
    const Run ref = run(s, quick ? 40 : 80, quick ? 1e-3 : 2.5e-4);
    const Run r40 = run(s, 40, 1e-3);
    peaks(name, ref);
    peaks(name, r40);
    std::printf("\n");
    table_head();
    row(ref, 0.0);
    row(r40, error(r40, ref));
    const std::vector<double> steps =
        quick ? std::vector<double>{2e-3} : std::vector<double>{1e-2, 5e-3, 2e-3, 1e-3, 5e-4};
    for (double rho : {1.0, 0.8})
      for (double h : steps) {
        const Run a = run(s, 40, h, rho);
        row(a, error(a, ref));
      }
    for (double h : quick ? std::vector<double>{1e-2} : std::vector<double>{5e-2, 2e-2, 1e-2, 5e-3, 2e-3}) {
      const Run a = run(s, 40, h, 1.0, fe::Scheme::energy_momentum);
      row(a, error(a, ref));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, p1 = true, p2 = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--problem2-only")) {
      p1 = false;
    } else if (!std::strcmp(argv[i], "--problem1-only")) {
      p2 = false;
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--problem2-only | --problem1-only]\n", argv[0]);
      return 2;
    }
  }
  std::printf("# FE reference: convergence and cost%s\n", quick ? " (quick)" : "");
  if (p2) problem2_study(quick);
  if (p1) problem1_study(quick);
  return 0;
}
