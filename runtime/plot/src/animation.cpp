// The flight as an animated GIF (gnuplot's gif animate): the deformed beam in N at each frame,
// the left end's trail so far, the time and the loads written on the frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "flexkane/charts.hpp"
#include "flexkane/format.hpp"
#include "plot_internal.hpp"

namespace flexkane::plot {
namespace {

namespace fs = std::filesystem;

const char* kBeamColors[] = {"#000000", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b"};

std::string num(double v) { return format_g(v, 10); }

// The sample of `times` nearest to t.
std::size_t nearest(const std::vector<double>& times, double t) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  std::size_t j = static_cast<std::size_t>(it - times.begin());
  if (j >= times.size()) return times.size() - 1;
  if (j > 0 && t - times[j - 1] < times[j] - t) --j;
  return j;
}

// The frame's title for sample i of run r: "t = 3.20 s    torque (N m) = 150    force (N) = 10"
// on one line, or the time and the loads on two (narrow strip panels); a gnuplot expression.
std::string frame_title(const RunData& r, std::size_t i, bool two_lines) {
  const std::string time = "t = " + format_fixed(r.history.rows[i][r.history.column("t")], 2) + " s";
  std::string loads;
  for (std::size_t c = 1; c < r.loads.columns.size() && i < r.loads.rows.size(); ++c)
    loads += (loads.empty() ? ""
              : two_lines   ? ", "
                            : "    ") +
             r.loads.columns[c] + " = " + format_g(r.loads.rows[i][c], 4);
  if (loads.empty()) return gnuplot_quote(time);
  return two_lines ? gnuplot_quote(time) + ".\"\\n\"." + gnuplot_quote(loads) : gnuplot_quote(time + "    " + loads);
}

struct Bounds {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  void add(double x, double y) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  // A margin of 5 % of the larger side (and at least 0.1 m) on every side.
  void pad() {
    const double m = std::max({0.05 * std::max(x1 - x0, y1 - y0), 0.1});
    x0 -= m, x1 += m, y0 -= m, y1 += m;
  }
};

}  // namespace

std::vector<std::size_t> frame_samples(std::size_t samples, int max_frames) {
  std::vector<std::size_t> f;
  if (samples == 0 || max_frames < 1) return f;
  const std::size_t k = std::min<std::size_t>(samples, static_cast<std::size_t>(max_frames));
  if (k == 1) return {0};
  for (std::size_t j = 0; j < k; ++j)
    f.push_back(static_cast<std::size_t>(std::llround(static_cast<double>(j) * static_cast<double>(samples - 1) / static_cast<double>(k - 1))));
  return f;
}

namespace {
// animation.csv and animation_trail.csv, and what the frames' scripts need of them.
struct AnimationData {
  struct Range {
    std::size_t first, last;  // data rows (0-based)
  };
  std::vector<std::size_t> with_shape;     // the runs with a shape history
  std::vector<std::vector<Range>> ranges;  // per frame, per run with a shape: its rows
  Bounds bounds;                           // of every beam and the trail, padded
  std::string data, trail;                 // the two files' paths
};

AnimationData write_animation_data(const std::vector<RunData>& runs, const std::vector<std::size_t>& frames,
                                   const fs::path& out, PlotOutcome& outcome) {
  using Range = AnimationData::Range;
  const RunData& main = runs.at(0);
  // animation.csv: frame, t, run, s, x, y; rows by frame, then run, then station, so that every
  // (frame, run) is one contiguous range of rows. animation_trail.csv: the main run's left end.
  AnimationData d;
  std::vector<std::size_t>& with_shape = d.with_shape;
  for (std::size_t r = 0; r < runs.size(); ++r)
    if (!runs[r].shape.empty()) with_shape.push_back(r);
  Bounds& b = d.bounds;
  std::string text = "frame,t,run,s,x,y\n";
  std::vector<std::vector<Range>>& ranges = d.ranges;
  ranges.resize(frames.size());
  std::size_t row = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = main.shape.times[frames[k]];
    for (std::size_t r : with_shape) {
      const ShapeHistory& s = runs[r].shape;
      const std::size_t i = r == 0 ? frames[k] : nearest(s.times, t);
      ranges[k].push_back({row, row + s.stations.size() - 1});
      for (std::size_t p = 0; p < s.stations.size(); ++p, ++row) {
        const auto [x, y] = s.points[i][p];
        b.add(x, y);
        text += std::to_string(k) + "," + num(s.times[i]) + "," + std::to_string(r + 1) + "," + num(s.stations[p]) + "," + num(x) + "," +
                num(y) + "\n";
      }
    }
  }
  d.data = (out / "animation.csv").string();
  d.trail = (out / "animation_trail.csv").string();
  const std::string &data = d.data, &trail = d.trail;
  write_file_atomic(data, text);
  std::string trail_text = "sample,t,x_left,y_left\n";
  const std::size_t tc = main.history.column("t"), xc = main.history.column("x_left"), yc = main.history.column("y_left");
  for (std::size_t i = 0; i < main.history.rows.size(); ++i) {
    const auto& h = main.history.rows[i];
    b.add(h[xc], h[yc]);
    trail_text += std::to_string(i) + "," + num(h[tc]) + "," + num(h[xc]) + "," + num(h[yc]) + "\n";
  }
  write_file_atomic(trail, trail_text);
  outcome.files.push_back(data);
  outcome.files.push_back(trail);
  b.pad();
  return d;
}

}  // namespace

void draw_animation(const std::vector<RunData>& runs, const PlotOptions& options, bool draw,
                    PlotOutcome& outcome) {
  const RunData& main = runs.at(0);
  if (main.shape.empty()) {
    outcome.notices.push_back("no shape.csv in " + main.dir +
                              ": no animation (write one with `flexkane simulate --shape` or --plot)");
    return;
  }
  const std::vector<std::size_t> frames = frame_samples(main.shape.times.size(), options.max_frames);
  const fs::path out(options.out_dir);
  const std::size_t P = main.shape.stations.size();

  const AnimationData d = write_animation_data(runs, frames, out, outcome);
  const std::vector<std::size_t>& with_shape = d.with_shape;
  const std::vector<std::vector<AnimationData::Range>>& ranges = d.ranges;
  const Bounds& b = d.bounds;
  const std::string &data = d.data, &trail = d.trail;

  // One frame: the trail up to its sample, each run's beam, the left end marked.
  auto frame = [&](std::size_t k, bool key) {
    std::string g = "set title " + frame_title(main, frames[k], !key) + " noenhanced\n";
    g += std::string("set key ") + (key ? "top left noenhanced" : "off") + "\n";
    g += "plot " + gnuplot_quote(trail) + " every ::1::" + std::to_string(frames[k] + 1) +
         " using 3:4 with lines lw 1 lc rgb '#999999' title 'left end, so far'";
    for (std::size_t j = 0; j < with_shape.size(); ++j) {
      const AnimationData::Range& rg = ranges[k][j];
      const std::string every = " every ::" + std::to_string(rg.first + 1) + "::" + std::to_string(rg.last + 1);
      g += ", \\\n     " + gnuplot_quote(data) + every + " using 5:6 with lines lw 3 lc rgb '" + kBeamColors[j % 6] + "' title " +
           gnuplot_quote(runs[with_shape[j]].label);
    }
    g += ", \\\n     " + gnuplot_quote(data) + " every ::" + std::to_string(ranges[k][0].first + 1) + "::" +
         std::to_string(ranges[k][0].first + 1) + " using 5:6 with points pt 7 ps 1.2 lc rgb '#ff7f0e' title 'left end O'\n";
    return g;
  };
  const std::string axes = "set datafile separator ','\nset size ratio -1\nset grid lc rgb '#e0e0e0'\n"
                           "set xrange [" + num(b.x0) + ":" + num(b.x1) + "]\nset yrange [" + num(b.y0) + ":" + num(b.y1) + "]\n"
                           "set xlabel 'x (m), in N'\nset ylabel 'y (m), in N'\n";
  const int delay = std::max(1, static_cast<int>(std::lround(100 / options.fps)));  // 1/100 s
  const GnuplotScript gif = [&](const std::vector<std::string>& o) {
    std::string g = "# " + std::to_string(frames.size()) + " frames at " + format_g(options.fps) +
                    " frames/s of " + std::to_string(P) + " points along the beam (" + main.label + ")\n";
    g += "set terminal gif animate delay " + std::to_string(delay) + " loop 0 size 800,620 font 'sans,10'\n";
    g += "set output " + gnuplot_quote(o.at(0)) + "\n" + axes;
    for (std::size_t k = 0; k < frames.size(); ++k) g += frame(k, true);
    return g;
  };
  // A strip of a few frames side by side (for reports and the README).
  const std::vector<std::size_t> strip = frame_samples(frames.size(), 6);
  std::string legend = "grey: the left end's path so far; orange dot: the left end O";
  for (std::size_t j = 0; j < with_shape.size(); ++j)
    legend += std::string("; ") + (j == 0 ? "black" : j == 1 ? "red" : j == 2 ? "blue" : j == 3 ? "green" : "purple") + ": " +
              runs[with_shape[j]].label;
  // Panels as tall as the picture's aspect needs (equal axes), within bounds.
  const int panel_w = 330;
  const int panel_h = static_cast<int>(std::clamp(panel_w * (b.y1 - b.y0) / (b.x1 - b.x0) + 130, 220.0, 560.0));
  const GnuplotScript strip_script = [&](const std::vector<std::string>& o) {
    std::string g = "set terminal pngcairo size " + std::to_string(panel_w * strip.size()) + "," + std::to_string(panel_h + 30) +
                    " font 'sans,9'\n";
    g += "set output " + gnuplot_quote(o.at(0)) + "\n" + axes + "set multiplot layout 1," + std::to_string(strip.size()) +
         " title " + gnuplot_quote(legend) + " noenhanced\n";
    for (std::size_t j : strip) g += frame(j, false);
    return g + "unset multiplot\n";
  };
  const std::string gif_base = (out / "animation").string(), strip_base = (out / "animation_strip").string();
  if (draw) {
    warn_if_any(outcome, gif_base, render_gnuplot(gif_base, {gif_base + ".gif"}, gif));
    warn_if_any(outcome, strip_base, render_gnuplot(strip_base, {strip_base + ".png"}, strip_script));
    outcome.files.push_back(gif_base + ".gif");
    outcome.files.push_back(strip_base + ".png");
  } else {
    write_file_atomic(gif_base + ".gp", gif({gif_base + ".gif"}));
    write_file_atomic(strip_base + ".gp", strip_script({strip_base + ".png"}));
  }
  outcome.files.push_back(gif_base + ".gp");
  outcome.files.push_back(strip_base + ".gp");
}

}  // namespace flexkane::plot
