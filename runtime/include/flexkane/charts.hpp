// Charts drawn with gnuplot (PNG and SVG), each with its gnuplot script beside it so anyone
// can redraw or restyle it. Data come from CSV files with a header row.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace flexkane {

struct ChartSeries {
  std::string title;
  std::string csv;       // path of the data file (header row skipped)
  std::string using_;    // gnuplot `using` spec, e.g. "1:5" or "2:3"
  std::string style = "lines lw 2";  // gnuplot `with` spec
  bool tagged = false;   // internal
};

struct Chart {
  std::string title, xlabel, ylabel;
  std::vector<ChartSeries> series;
  std::optional<std::pair<double, double>> xrange, yrange;
  bool logx = false, logy = false;
  bool equal_axes = false;   // same scale on x and y (trajectories, configurations)
  std::string key = "top right";
  std::vector<std::string> extra;  // raw gnuplot commands before the plot (labels, arrows)
  int width = 900, height = 560;
};

// Writes BASE.gp, BASE.png and BASE.svg; throws std::runtime_error if gnuplot is missing or
// fails (the message points to BASE.log).
void render_chart(const Chart& chart, const std::string& base);

// True if a gnuplot executable is on PATH.
bool gnuplot_available();

}  // namespace flexkane
