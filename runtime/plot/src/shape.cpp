// The deformed beam of a finished run at its output samples, and shape.csv / loads.csv.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "flexkane/plot.hpp"
#include "flexkane/run.hpp"

namespace flexkane::plot {

ShapeHistory run_shape(const Scene& scene, const RunResult& run, int points, const KernelOptions& kernels) {
  ShapeHistory shape;
  shape.points = deformed_shapes(scene, run, points, kernels);  // checks points and the states
  const double L = scene.beam.L;
  for (int k = 0; k < points; ++k) shape.stations.push_back(L * k / (points - 1));
  const std::size_t t_col = run.history.column("t");
  for (const auto& row : run.history.rows) shape.times.push_back(row[t_col]);
  return shape;
}

std::vector<RunFile> shape_files(const Scene& scene, const RunResult& run, const ShapeHistory& shape) {
  std::string text = "t,s,x,y\n";
  char b[128];
  for (std::size_t i = 0; i < shape.times.size(); ++i)
    for (std::size_t k = 0; k < shape.stations.size(); ++k) {
      std::snprintf(b, sizeof b, "%.10g,%.10g,%.10g,%.10g\n", shape.times[i], shape.stations[k], shape.points[i][k].first,
                    shape.points[i][k].second);
      text += b;
    }

  // Each load's magnitude at the history's times, named with its unit (frame labels).
  std::string loads = "t";
  for (const Load& l : scene.loads) {
    std::string name = l.name;  // a CSV header cell: no commas
    for (char& c : name) c = c == ',' ? ';' : c;
    loads += "," + name +
             (l.kind == Load::Kind::torque ? " (N m)" : l.kind == Load::Kind::distributed ? " (N/m)" : " (N)");
  }
  loads += "\n";
  const std::size_t t_col = run.history.column("t");
  const std::vector<ResolvedHistory> resolved = resolve_loads(scene);  // once, not per row
  for (const auto& row : run.history.rows) {
    std::snprintf(b, sizeof b, "%.10g", row[t_col]);
    loads += b;
    for (const ResolvedHistory& r : resolved) {
      std::snprintf(b, sizeof b, ",%.10g", r.factor * history_value(*r.history, row[t_col]));
      loads += b;
    }
    loads += "\n";
  }
  return {{"shape.csv", std::move(text)}, {"loads.csv", std::move(loads)}};
}

void write_shape_files(const std::string& dir, const Scene& scene, const RunResult& run, const ShapeHistory& shape) {
  for (const RunFile& f : shape_files(scene, run, shape))
    write_file_atomic((std::filesystem::path(dir) / f.name).string(), f.text);
}

}  // namespace flexkane::plot
