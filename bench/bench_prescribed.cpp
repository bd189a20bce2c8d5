// Prescribed motion (issue 16, docs/prescribed_motion.md): derive the reduced equations in the
// generator, or partition the free model's equations in the runtime? ns per right-hand side on
// Kane's spin-up (scenes/spinup_kane1987.toml, a mid-spin-up state), present 2x3, 3x5 and 6x10:
//
//   partition/full        PrescribedSystem::rhs as the runtime runs it: the free model's forcing
//                         (n rows) and rigid mass columns (n x 3), qddot = M_ee^-1 (f_e - M_er a_r),
//                         the drive's rows and power (integrated for drive_work)
//   partition/elastic     the same kernels, the elastic rows only (no drive)
//   reduced/full          kernels derived with the motion substituted (bench/prescribed_reduced_gen:
//                         v1 = 0, v2 = r w3 before the code is generated), f_e - M_er a_r and the
//                         drive's M_rr a_r - f_r in one kernel, then the same products
//   reduced/elastic       the reduced elastic rows alone: the lower bound of either way
//
// Before timing, every reduced evaluation is checked against PrescribedSystem at the state (the
// program exits 1 if they differ by more than 1e-10 relative).
//   build/bench/bench_prescribed [--benchmark_repetitions=3 --benchmark_report_aggregates_only=true]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "flexkane/kernel_abi.h"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/scene_io.hpp"
#include "reduced_present_2x3.cpp"
#include "reduced_present_3x5.cpp"
#include "reduced_present_6x10_free.cpp"

extern "C" const fk_model_info* fk_present_6x10_free_info(void);

namespace {

const flexkane::Scene& kane() {
  static const flexkane::Scene s =
      flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/spinup_kane1987.toml");
  return s;
}

using ReducedFn = void (*)(const double*, const double*, const double*, double, double, double, const double*,
                           double*);

// One model set up both ways, on Kane's scene at t = 9 s (Omega 3.9 rad/s, Omega_dot 0.6 rad/s^2).
struct Case {
  const fk_model_info* info;
  flexkane::ModalSystem full;
  flexkane::PrescribedSystem prescribed;
  flexkane::PrescribedMotion motion;
  int n, m;
  std::vector<double> c_reduced;
  ReducedFn elastic, elastic_drive;
  // M_ee^-1 and M_re (constant for present), row-major, from M at q = 0.
  std::vector<double> Mi, Mre;
  std::vector<double> y, dy, q, u, f, C, b, loads;
  double t = 9.0;

  Case(const fk_model_info* info_, int n_params, const char* const* names, int n_constants,
       void (*constants)(const double*, double*), ReducedFn elastic_, ReducedFn elastic_drive_,
       int flops_partition, int flops_elastic, int flops_drive)
      : info(info_),
        full(*info_, kane()),
        prescribed(full, kane()),
        motion(kane()),
        n(info_->n),
        m(info_->n - 3),
        elastic(elastic_),
        elastic_drive(elastic_drive_) {
    if (n_params != info->n_params)
      throw std::runtime_error(std::string(info->model) + ": parameter counts differ");
    for (int i = 0; i < n_params; ++i)
      if (std::string(names[i]) != info->params[i].name)
        throw std::runtime_error(std::string(info->model) + ": parameter " + std::to_string(i) + " differs");
    const flexkane::Scene& s = kane();
    const flexkane::ParameterInputs in{s.beam.rho, s.beam.EA, s.beam.EI, s.beam.L, s.beam.L, s.beam.L};
    const std::vector<double> p = flexkane::parameter_values(*info, flexkane::CantileverModes(), in);
    c_reduced.assign(static_cast<std::size_t>(std::max(1, n_constants)), 0.0);
    constants(p.data(), c_reduced.data());
    std::vector<double> M(static_cast<std::size_t>(n * n)), q0(n, 0.0);
    info->mass(q0.data(), full.constants().data(), M.data());
    Eigen::Map<Eigen::MatrixXd> Mm(M.data(), n, n);
    const Eigen::MatrixXd inv = Mm.topLeftCorner(m, m).llt().solve(Eigen::MatrixXd::Identity(m, m));
    for (int r = 0; r < m; ++r)
      for (int k = 0; k < m; ++k) Mi.push_back(inv(r, k));
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < m; ++k) Mre.push_back(Mm(m + r, k));
    // A plausible state of the spin-up: small elastic coordinates and speeds.
    std::mt19937 rng(16);
    std::uniform_real_distribution<double> U(-1, 1);
    y.assign(static_cast<std::size_t>(prescribed.dimension()), 0.0);
    for (int i = 0; i < m; ++i) {
      y[i] = (i < info->n_stretch ? 1e-5 : 1e-2) * U(rng);
      y[m + i] = (i < info->n_stretch ? 1e-4 : 1e-1) * U(rng);
    }
    dy.assign(y.size(), 0.0);
    q.assign(n, 0.0);
    u.assign(n, 0.0);
    f.assign(n, 0.0);
    C.assign(static_cast<std::size_t>(3 * n), 0.0);
    b.assign(n, 0.0);
    loads.assign(std::max(1, info->n_loads), 0.0);
    std::fprintf(
        stderr,
        "%s: flops, partition (forcing + rigid mass columns) %d, reduced elastic %d, with the drive %d\n",
        info->model, flops_partition, flops_elastic, flops_drive);
  }

  void fill(const flexkane::RigidMotion& rm) {
    for (int i = 0; i < m; ++i) {
      q[i] = y[i];
      u[i] = y[m + i];
    }
    q[n - 3] = rm.x;
    q[n - 2] = rm.y;
    q[n - 1] = rm.theta;
    u[n - 3] = rm.v1;
    u[n - 2] = rm.v2;
    u[n - 1] = rm.omega;
  }

  // dydt from the partitioned kernels, elastic rows only.
  void partition_elastic(double* out) {
    const flexkane::RigidMotion rm = motion.at(t);
    fill(rm);
    const double* c = full.constants().data();
    flexkane::check_kernel_status(*info, FK_KERNEL_forcing, info->forcing(t, q.data(), u.data(), loads.data(), c, f.data()));
    flexkane::check_kernel_status(*info, FK_KERNEL_mass_rigid_columns, info->mass_rigid_columns(q.data(), c, C.data()));
    for (int r = 0; r < m; ++r)
      b[r] = f[r] - C[r] * rm.v1_dot - C[n + r] * rm.v2_dot - C[2 * n + r] * rm.omega_dot;
    finish(out, nullptr, rm);
  }

  // dydt from the reduced kernel; with the drive, its power in out[2m].
  void reduced(double* out, bool with_drive) {
    const flexkane::RigidMotion rm = motion.at(t);
    for (int i = 0; i < m; ++i) {
      q[i] = y[i];
      u[i] = y[m + i];
    }
    q[n - 1] = rm.theta;
    (with_drive ? elastic_drive : elastic)(q.data(), u.data(), loads.data(), rm.omega, rm.omega_dot,
                                           motion.hub_radius(), c_reduced.data(), b.data());
    finish(out, with_drive ? b.data() + m : nullptr, rm);
  }

  // qddot = M_ee^-1 b; the drive (F1, F2, T_A) = M_re qddot + h and its power.
  void finish(double* out, const double* h, const flexkane::RigidMotion& rm) {
    for (int i = 0; i < m; ++i) out[i] = y[m + i];
    for (int r = 0; r < m; ++r) {
      double sum = 0;
      for (int k = 0; k < m; ++k) sum += Mi[r * m + k] * b[k];
      out[m + r] = sum;
    }
    if (!h) return;
    double g[3];
    for (int k = 0; k < 3; ++k) {
      double sum = h[k];
      for (int j = 0; j < m; ++j) sum += Mre[k * m + j] * out[m + j];
      g[k] = sum;
    }
    out[2 * m] = (g[2] + motion.hub_radius() * g[1]) * rm.omega;
  }

  // The reduced and the bench's partition against PrescribedSystem::rhs.
  bool agrees() {
    std::vector<double> ref(y.size()), a(y.size()), e(y.size()), r(y.size());
    if (prescribed.rhs(t, y.data(), ref.data()) != 0) return false;
    reduced(a.data(), true);
    reduced(e.data(), false);
    partition_elastic(r.data());
    double scale = 0, worst = 0;
    for (double v : ref) scale = std::max(scale, std::abs(v));
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(a[i] - ref[i]));
    for (int i = 0; i < 2 * m; ++i)
      worst = std::max({worst, std::abs(e[i] - ref[i]), std::abs(r[i] - ref[i])});
    std::fprintf(stderr, "%s: reduced vs partitioned, largest difference %.3g of %.3g\n", info->model, worst,
                 scale);
    return worst <= 1e-10 * scale;
  }
};

void BM_PartitionFull(benchmark::State& st, Case* c) {
  for (auto _ : st) {
    c->prescribed.rhs(c->t, c->y.data(), c->dy.data());
    benchmark::DoNotOptimize(c->dy.data());
    c->t += 1e-9;
  }
}
void BM_PartitionElastic(benchmark::State& st, Case* c) {
  for (auto _ : st) {
    c->partition_elastic(c->dy.data());
    benchmark::DoNotOptimize(c->dy.data());
    c->t += 1e-9;
  }
}
void BM_Reduced(benchmark::State& st, Case* c, bool with_drive) {
  for (auto _ : st) {
    c->reduced(c->dy.data(), with_drive);
    benchmark::DoNotOptimize(c->dy.data());
    c->t += 1e-9;
  }
}

#define FK_REDUCED_CASE(ns, info)                                                            \
  new Case(info, ns::n_params, ns::param_names, ns::n_constants, ns::constants, ns::elastic, \
           ns::elastic_drive, ns::partition_flops, ns::elastic_flops, ns::drive_flops)

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<Case*> cases{
      FK_REDUCED_CASE(reduced_present_2x3, flexkane::find_shipped_kernel("present_2x3")),
      FK_REDUCED_CASE(reduced_present_3x5, flexkane::find_shipped_kernel("present_3x5")),
      FK_REDUCED_CASE(reduced_present_6x10_free, fk_present_6x10_free_info()),
  };
  for (Case* c : cases) {
    if (!c->agrees()) return 1;
    const std::string set = std::string(c->info->model) + "/n=" + std::to_string(c->n);
    benchmark::RegisterBenchmark(("prescribed/" + set + "/partition/full").c_str(), BM_PartitionFull, c);
    benchmark::RegisterBenchmark(("prescribed/" + set + "/partition/elastic").c_str(), BM_PartitionElastic,
                                 c);
    benchmark::RegisterBenchmark(("prescribed/" + set + "/reduced/full").c_str(), BM_Reduced, c, true);
    benchmark::RegisterBenchmark(("prescribed/" + set + "/reduced/elastic").c_str(), BM_Reduced, c, false);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
