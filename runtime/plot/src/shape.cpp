// The deformed beam of a finished run at its output samples, and shape.csv / loads.csv.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "flexkane/format.hpp"
#include "flexkane/load_unit.hpp"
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
  for (std::size_t i = 0; i < shape.times.size(); ++i)
    for (std::size_t k = 0; k < shape.stations.size(); ++k) {
      for (const double v : {shape.times[i], shape.stations[k], shape.points[i][k].first}) {
        append_g(text, v, 10);
        text += ',';
      }
      append_g(text, shape.points[i][k].second, 10);
      text += '\n';
    }

  // Each load's magnitude at the history's times, named with its unit (frame labels).
  std::string loads = "t";
  for (const Load& l : scene.loads) {
    std::string name = l.name;  // a CSV header cell: no commas
    for (char& c : name) c = c == ',' ? ';' : c;
    loads += "," + name + " (" + load_unit(l.kind) + ")";
  }
  loads += "\n";
  const std::size_t t_col = run.history.column("t");
  const std::vector<ResolvedHistory> resolved = resolve_loads(scene);  // once, not per row
  for (const auto& row : run.history.rows) {
    append_g(loads, row[t_col], 10);
    for (const ResolvedHistory& r : resolved) {
      loads += ',';
      append_g(loads, r.factor * history_value(*r.history, row[t_col]), 10);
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
