#include "flexkane/spinup_plane.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <thread>

#include "flexkane/interrupt.hpp"
#include "flexkane/run.hpp"

namespace flexkane::stability {
namespace {

std::vector<double> column(const RunResult& r, const std::string& name) {
  std::vector<double> v;
  const std::size_t c = r.history.column(name);
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

double peak(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

SpinupCell summarize(const RunResult& r, double omega, double duration) {
  SpinupCell c;
  c.omega_s = omega;
  c.duration = duration;
  c.method = r.method;
  c.ok = r.ok;
  c.failure = r.failure;
  c.t_fail = r.ok ? 0.0 : r.t_reached;
  if (!r.history.rows.empty()) {
    c.peak_tip = peak(column(r, "tip_lateral"));
    c.peak_drive_torque = peak(column(r, "drive_torque"));
  }
  return c;
}

// The three runs of one (Omega_s, T_s).
std::vector<SpinupCell> run_point(const SpinupPlaneSpec& spec, double omega, double duration,
                                  const KernelOptions& kernels) {
  Scene s = spec.base;
  s.loads.clear();
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.given = Motion::Given::angular_velocity;
  s.motion.history = {};
  s.motion.history.kind = TimeHistory::Kind::spin_up;
  s.motion.history.amplitude = omega;
  s.motion.history.t_rise = duration;
  s.output.t_end = duration + spec.settle;
  std::vector<SpinupCell> out;
  // The FE reference, where this build has it, judges the modal runs' accuracy.
  RunResult fe;
  if (has_fe()) {
    Scene f = s;
    f.method = Method::fe;
    fe = run(f);
  }
  const std::vector<double> fe_tip = fe.history.rows.empty() ? std::vector<double>{} : column(fe, "tip_lateral");
  SimulateOptions options;
  options.kernels = kernels;
  options.mass_health = false;
  for (const char* method : {"present", "classical"}) {
    s.method = choice_named<Method>(method);
    const RunResult r = run(s, options);
    SpinupCell c = summarize(r, omega, duration);
    if (fe.ok) {
      const std::vector<double> tip = column(r, "tip_lateral");
      for (std::size_t i = 0; i < std::min(tip.size(), fe_tip.size()); ++i)
        c.tip_error = std::max(c.tip_error, std::abs(tip[i] - fe_tip[i]));
      if (c.ok && c.tip_error > spec.tolerance * peak(fe_tip)) {
        c.ok = false;
        c.failure = "inaccurate";
      }
    }
    out.push_back(c);
  }
  if (has_fe()) out.push_back(summarize(fe, omega, duration));
  return out;
}

}  // namespace

SpinupPlaneSpec default_spinup_plane(const Scene& kane) {
  SpinupPlaneSpec spec;
  spec.base = kane;
  spec.base.fe.scheme = FeScheme::energy_momentum;
  spec.base.fe.elements = 10;
  spec.base.fe.time_step = 5e-3;
  spec.base.output.interval = 0.02;
  spec.omegas = {1, 2, 3, 4, 6, 8, 10, 12};
  spec.durations = {2, 4, 8, 15, 30};
  return spec;
}

std::vector<SpinupCell> run_spinup_plane(const SpinupPlaneSpec& spec, const KernelOptions& kernels) {
  // Find the kernels once, before the threads (an on-demand build must not race).
  for (const char* method : {"present", "classical"}) {
    Scene s = spec.base;
    s.method = choice_named<Method>(method);
    s.loads.clear();
    (void)find_kernel(kernel_request(s, true), kernels);
  }
  std::vector<std::pair<double, double>> points;
  for (double w : spec.omegas)
    for (double d : spec.durations) points.emplace_back(w, d);
  std::vector<std::vector<SpinupCell>> results(points.size());
  std::atomic<std::size_t> next{0};
  const int threads = spec.threads > 0 ? spec.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < points.size(); i = next++) {
        try {
          results[i] = run_point(spec, points[i].first, points[i].second, kernels);
        } catch (const Interrupted&) {
          next = points.size();  // a stop request: no more points; rethrown after the join
        } catch (const std::exception& e) {
          SpinupCell c;
          c.omega_s = points[i].first;
          c.duration = points[i].second;
          c.method = "error";
          c.failure = e.what();
          results[i] = {c};
        }
      }
    });
  for (auto& t : pool) t.join();
  throw_if_interrupted("during the spin-up plane");
  std::vector<SpinupCell> cells;
  for (auto& r : results) cells.insert(cells.end(), r.begin(), r.end());
  return cells;
}

std::string spinup_cells_csv(const std::vector<SpinupCell>& cells) {
  std::ostringstream o;
  o << "omega_s,T_s,method,ok,failure,t_fail,peak_tip,tip_error,peak_drive_torque\n";
  char buf[256];
  for (const SpinupCell& c : cells) {
    std::snprintf(buf, sizeof buf, "%.6g,%.6g,%s,%d,%s,%.6g,%.6g,%.6g,%.6g\n", c.omega_s, c.duration, c.method.c_str(),
                  c.ok ? 1 : 0, c.failure.c_str(), c.t_fail, c.peak_tip, c.tip_error, c.peak_drive_torque);
    o << buf;
  }
  return o.str();
}

}  // namespace flexkane::stability
