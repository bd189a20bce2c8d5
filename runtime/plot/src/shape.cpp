// The deformed beam of a finished run at its output samples, and shape.csv / loads.csv.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "flexkane/kernel_directory.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/plot.hpp"
#include "flexkane/simulate.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "flexkane/fe.hpp"
#endif

namespace flexkane::plot {

ShapeHistory run_shape(const Scene& scene, const RunResult& run, int points, const KernelOptions& kernels) {
  if (points < 2) throw PreconditionError("a shape needs at least two points along the beam");
  if (run.states.size() != run.history.rows.size())
    throw PreconditionError("the run kept no states (simulate with keep_states) to draw its shape from");
  ShapeHistory shape;
  const double L = scene.beam.L;
  for (int k = 0; k < points; ++k) shape.stations.push_back(L * k / (points - 1));
  const std::size_t t_col = run.history.column("t");
  for (const auto& row : run.history.rows) shape.times.push_back(row[t_col]);
  if (scene.method == Method::fe) {
#ifdef FLEXKANE_HAVE_FE
    // The FE's own interpolation between its nodes (cubic Hermite in position and slope).
    const fe::Model model = fe::scene_model(scene);
    for (const auto& q : run.states) {
      const Eigen::Map<const Eigen::VectorXd> qv(q.data(), static_cast<Eigen::Index>(q.size()));
      std::vector<std::pair<double, double>> pts;
      for (double s : shape.stations) {
        const Eigen::Vector2d r = model.position(qv, s);
        pts.emplace_back(r[0], r[1]);
      }
      shape.points.push_back(std::move(pts));
    }
#else
    throw EnvironmentError("this build has no FE reference");
#endif
  } else {
    // The model's own kinematics (u1 = s - 1/2 int (u2')^2 for the present variants).
    // The kernel set the run used: the shipped or on-demand one, or `simulate --kernel DIR`'s.
    const std::string kernel_dir = run.extra.value("kernel_directory", std::string());
    const fk_model_info& info = kernel_dir.empty() ? find_kernel(kernel_request(scene), kernels)
                                                   : load_kernel_directory(kernel_dir, kernel_request(scene), kernels);
    const auto family = make_mode_family(run.extra.value("mode_family", "cantilever"));  // the run's
    for (const auto& y : run.states) shape.points.push_back(deformed_shape(*family, info, y, L, points));
  }
  return shape;
}

void write_shape_files(const std::string& dir, const Scene& scene, const RunResult& run, const ShapeHistory& shape) {
  std::string text = "t,s,x,y\n";
  char b[128];
  for (std::size_t i = 0; i < shape.times.size(); ++i)
    for (std::size_t k = 0; k < shape.stations.size(); ++k) {
      std::snprintf(b, sizeof b, "%.10g,%.10g,%.10g,%.10g\n", shape.times[i], shape.stations[k], shape.points[i][k].first,
                    shape.points[i][k].second);
      text += b;
    }
  write_file_atomic((std::filesystem::path(dir) / "shape.csv").string(), text);

  // Each load's magnitude at the history's times, named with its unit (frame labels).
  std::string loads = "t";
  for (const Load& l : scene.loads) {
    std::string name = l.name;  // a CSV header cell: no commas
    for (char& c : name) c = c == ',' ? ';' : c;
    loads += "," + name + (l.kind == Load::Kind::torque ? " (N m)" : " (N)");
  }
  loads += "\n";
  const std::size_t t_col = run.history.column("t");
  for (const auto& row : run.history.rows) {
    std::snprintf(b, sizeof b, "%.10g", row[t_col]);
    loads += b;
    for (const Load& l : scene.loads) {
      std::snprintf(b, sizeof b, ",%.10g", load_value(scene, l, row[t_col]));
      loads += b;
    }
    loads += "\n";
  }
  write_file_atomic((std::filesystem::path(dir) / "loads.csv").string(), loads);
}

}  // namespace flexkane::plot
