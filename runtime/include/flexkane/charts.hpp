// Charts drawn with gnuplot (PNG and SVG), each with its gnuplot script beside it so anyone
// can redraw or restyle it. Data come from CSV files with a header row.
#pragma once

#include <functional>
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
  std::string axes = "";  // "" (x1y1) or "x1y2": drawn against the right-hand axis
  std::string every = "::1";  // gnuplot `every` spec (default: skip the header row)
};

struct Chart {
  std::string title, xlabel, ylabel;
  std::string y2label;  // set: a right-hand axis for the series with axes = "x1y2"
  std::vector<ChartSeries> series;
  std::optional<std::pair<double, double>> xrange, yrange;
  bool logx = false, logy = false, logy2 = false;
  bool equal_axes = false;   // same scale on x and y (trajectories, configurations)
  std::string key = "top right";
  std::vector<std::string> extra;  // raw gnuplot commands before the plot (labels, arrows)
  int width = 900, height = 560;
};

// Writes BASE.gp, BASE.png and BASE.svg; throws EnvironmentError if gnuplot is missing or
// fails (the message points to BASE.log). Returns gnuplot's warnings (its lines that say
// "warning", joined by "; "), empty when it drew without any.
std::string render_chart(const Chart& chart, const std::string& base);
// Writes only BASE.gp (drawing BASE.png and BASE.svg when run), for when gnuplot is missing.
void write_chart_script(const Chart& chart, const std::string& base);

// The general form: make_script(outputs) is a gnuplot script drawing the files `outputs`. It
// is run with temporary output names, which are renamed to `outputs` once all exist, and kept
// as BASE.gp naming the final files. Throws EnvironmentError when gnuplot fails (the message
// points to BASE.log, which is removed on success). Returns gnuplot's warnings, as render_chart.
using GnuplotScript = std::function<std::string(const std::vector<std::string>& outputs)>;
std::string render_gnuplot(const std::string& base, const std::vector<std::string>& outputs, const GnuplotScript& make_script);

// A gnuplot string literal: "text" with " and \ escaped.
std::string gnuplot_quote(const std::string& text);

// True if a gnuplot executable is on PATH.
bool gnuplot_available();

}  // namespace flexkane
