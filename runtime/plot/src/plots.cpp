// The charts of one run or several overlaid, and their differences.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "flexkane/charts.hpp"
#include "flexkane/format.hpp"
#include "flexkane/plot.hpp"
#include "plot_internal.hpp"

namespace flexkane::plot {
namespace {

namespace fs = std::filesystem;

const char* kColors[] = {"#000000", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
const char* kDashes[] = {"1", "2", "3", "4"};

std::optional<std::vector<double>> column_of(const RunData& r, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    const auto& cols = r.history.columns;
    if (std::find(cols.begin(), cols.end(), n) == cols.end()) continue;
    const std::size_t c = r.history.column(n);
    std::vector<double> v;
    for (const auto& row : r.history.rows) v.push_back(row[c]);
    return v;
  }
  return std::nullopt;
}

// A quantity of a run by what it means, whatever the method calls it (the modal and FE
// histories name energies and momenta differently); nullopt when the run does not have it.
std::optional<std::vector<double>> quantity(const RunData& r, const std::string& what) {
  if (what == "rate") {
    if (auto v = column_of(r, {"omega", "w3", "theta_rate"})) return v;
    // d theta / dt by central differences (one-sided at the ends), rad/s.
    const auto t = *column_of(r, {"t"}), th = *column_of(r, {"theta"});
    std::vector<double> d(t.size(), NAN);
    for (std::size_t i = 0; i < t.size() && t.size() > 1; ++i) {
      const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == t.size() ? i : i + 1;
      d[i] = (th[b] - th[a]) / (t[b] - t[a]);
    }
    return d;
  }
  if (what == "kinetic") return column_of(r, {"kinetic_energy", "kinetic"});
  if (what == "strain") return column_of(r, {"strain_energy", "strain"});
  if (what == "total") {
    if (auto v = column_of(r, {"total_energy", "energy"})) return v;
    auto k = quantity(r, "kinetic"), s = quantity(r, "strain");
    if (!k || !s) return std::nullopt;
    for (std::size_t i = 0; i < k->size(); ++i) (*k)[i] += (*s)[i];
    return k;
  }
  if (what == "p1") return column_of(r, {"momentum_n1", "px"});
  if (what == "p2") return column_of(r, {"momentum_n2", "py"});
  if (what == "angular") return column_of(r, {"angular_momentum"});
  if (what == "det") {
    auto v = column_of(r, {"mass_det_ratio"});
    if (v)
      for (double& x : *v) x = std::abs(x);
    return v;
  }
  if (what == "rcond") return column_of(r, {"mass_rcond"});
  return column_of(r, {what.c_str()});
}

struct Quantity {
  std::string key, title;
  bool right_axis = false;
};

struct Figure {
  std::string base, title, xlabel, ylabel, y2label;
  std::vector<Quantity> quantities;
  bool log = false;
  std::string x = "t";  // or a quantity key: the path plots y against x
};

// Writes BASE.csv: per run, its time and the figure's quantities (NaN-padded to the longest).
// Returns the runs that have every quantity, with their first column index (1-based).
std::vector<std::pair<std::size_t, int>> write_figure_csv(const std::string& path, const std::vector<RunData>& runs,
                                                          const Figure& f) {
  std::vector<std::pair<std::size_t, int>> present;
  std::vector<std::vector<std::vector<double>>> blocks;
  std::string header;
  int col = 1;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    std::vector<std::vector<double>> block{*quantity(runs[r], "t")};
    bool all = true;
    for (const auto& q : f.quantities) {
      auto v = quantity(runs[r], q.key);
      if (!v) {
        all = false;
        break;
      }
      block.push_back(*v);
    }
    if (!all) continue;
    const std::string suffix = runs.size() > 1 ? "_" + std::to_string(r + 1) : "";
    header += (header.empty() ? "" : ",") + std::string("t") + suffix;
    for (const auto& q : f.quantities) header += "," + q.key + suffix;
    present.emplace_back(r, col);
    col += static_cast<int>(block.size());
    blocks.push_back(std::move(block));
  }
  std::size_t rows = 0;
  for (const auto& b : blocks) rows = std::max(rows, b[0].size());
  std::string text = header + "\n";
  for (std::size_t i = 0; i < rows; ++i) {
    bool first = true;
    for (const auto& b : blocks)
      for (const auto& c : b) {
        if (!first) text += ',';
        if (i < c.size())
          append_g(text, c[i], 10);
        else
          text += "NaN";
        first = false;
      }
    text += "\n";
  }
  write_file_atomic(path, text);
  return present;
}

std::string runs_title(const std::vector<RunData>& runs) {
  std::string s;
  for (const auto& r : runs) s += (s.empty() ? "" : " vs ") + r.label;
  return s;
}

// Ranges for a path drawn with equal axes: a path that barely moves across (early in a run, or
// a straight flight) would make a picture a few pixels high (gnuplot: "extreme aspect ratio"),
// so each side spans at least half the other, centred, with a 5 % margin.
void path_ranges(const std::vector<RunData>& runs, const std::vector<std::pair<std::size_t, int>>& present, const Figure& f,
                 Chart& c) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& [r, col] : present) {
    const auto xs = quantity(runs[r], f.quantities[0].key), ys = quantity(runs[r], f.quantities[1].key);
    for (double v : *xs)
      if (std::isfinite(v)) x0 = std::min(x0, v), x1 = std::max(x1, v);
    for (double v : *ys)
      if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
  }
  if (!(x1 >= x0) || !(y1 >= y0)) return;  // no finite point: gnuplot's own ranges
  const double side = std::max({x1 - x0, y1 - y0, 1e-3}), least = 0.5 * side, margin = 0.05 * side;
  auto widen = [&](double& lo, double& hi) {
    if (hi - lo < least) {
      const double mid = 0.5 * (lo + hi);
      lo = mid - 0.5 * least, hi = mid + 0.5 * least;
    }
    lo -= margin, hi += margin;
  };
  widen(x0, x1);
  widen(y0, y1);
  c.xrange = std::make_pair(x0, x1);
  c.yrange = std::make_pair(y0, y1);
  // A tall panel: about three ticks across x, at a step of 1, 2 or 5 times a power of ten
  // (gnuplot's own choice crowds a narrow panel until the labels overlap).
  if (x1 - x0 >= y1 - y0) return;
  const double raw = (x1 - x0) / 2.5, decade = std::pow(10.0, std::floor(std::log10(raw))), m = raw / decade;
  const double step = (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * decade;
  c.extra.push_back("set xtics " + format_g(step));
}

void draw_figure(const std::vector<RunData>& runs, const Figure& f, const std::string& out, bool draw, PlotOutcome& outcome) {
  const std::string base = (fs::path(out) / f.base).string();
  const auto present = write_figure_csv(base + ".csv", runs, f);
  outcome.files.push_back(base + ".csv");
  if (present.empty()) return;
  Chart c;
  // Named by the runs it draws: a run without the figure's quantities (the FE has no mass matrix)
  // is not in it (a notice says so).
  std::vector<RunData> drawn;
  for (const auto& [r, col] : present) drawn.push_back(runs[r]);
  c.title = f.title + ": " + runs_title(drawn);
  c.xlabel = f.xlabel;
  c.ylabel = f.ylabel;
  c.y2label = f.y2label;
  c.logy = c.logy2 = f.log;
  c.key = "outside bottom center horizontal";
  c.height = 600;
  const bool several = runs.size() > 1;
  for (const auto& [r, col] : present) {
    int qi = 0;
    if (f.x != "t") {  // a path: y against x
      c.equal_axes = true;
      c.series.push_back({several ? runs[r].label : f.quantities[1].title, base + ".csv",
                          std::to_string(col + 1) + ":" + std::to_string(col + 2),
                          std::string("lines lw 2 lc rgb '") + kColors[r % 8] + "'" + (r ? " dt 2" : "")});
      c.series.push_back({several ? runs[r].label + ": start" : "start", base + ".csv", std::to_string(col + 1) + ":" + std::to_string(col + 2),
                          std::string("points pt 7 ps 1.3 lc rgb '") + kColors[r % 8] + "'", "", "::1::1"});
      continue;
    }
    for (const auto& q : f.quantities) {
      const std::string color = several ? kColors[r % 8] : kColors[qi % 8];
      const std::string dash = several ? kDashes[qi % 4] : "1";
      // With a second y-axis, each series says which axis it is read on.
      const std::string axis = f.y2label.empty() ? "" : q.right_axis ? " (right axis)" : " (left axis)";
      c.series.push_back({(several ? runs[r].label + ": " + q.title : q.title) + axis, base + ".csv",
                          std::to_string(col) + ":" + std::to_string(col + 1 + qi), "lines lw 2 lc rgb '" + color + "' dt " + dash,
                          q.right_axis ? "x1y2" : ""});
      ++qi;
    }
  }
  if (f.x != "t") path_ranges(runs, present, f, c);
  if (draw) {
    warn_if_any(outcome, base, render_chart(c, base));
    outcome.files.push_back(base + ".png");
    outcome.files.push_back(base + ".svg");
  } else {
    write_chart_script(c, base);
  }
  outcome.files.push_back(base + ".gp");
}

// Linear interpolation of (t, v) at time x; NaN outside [t.front(), t.back()].
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty() || x < t.front() || x > t.back()) return NAN;
  const auto it = std::lower_bound(t.begin(), t.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  if (j == 0) return v[0];
  const double w = (x - t[j - 1]) / (t[j] - t[j - 1]);
  return v[j - 1] + w * (v[j] - v[j - 1]);
}

// The other runs against the first, at the first's sample times: the tip deflection's difference
// and the distance between the left ends.
void draw_differences(const std::vector<RunData>& runs, const std::string& out, bool draw, PlotOutcome& outcome) {
  const auto t0 = *quantity(runs[0], "t"), tip0 = *quantity(runs[0], "tip_lateral"), x0 = *quantity(runs[0], "x_left"),
             y0 = *quantity(runs[0], "y_left");
  for (const bool tip : {true, false}) {
    const std::string base = (fs::path(out) / (tip ? "compare_tip" : "compare_path")).string();
    std::string text = "t";
    for (std::size_t r = 1; r < runs.size(); ++r) text += ",run_" + std::to_string(r + 1);
    text += "\n";
    for (std::size_t i = 0; i < t0.size(); ++i) {
      append_g(text, t0[i], 10);
      for (std::size_t r = 1; r < runs.size(); ++r) {
        const auto t = *quantity(runs[r], "t");
        double d;
        if (tip) {
          d = interpolate(t, *quantity(runs[r], "tip_lateral"), t0[i]) - tip0[i];
        } else {
          d = std::hypot(interpolate(t, *quantity(runs[r], "x_left"), t0[i]) - x0[i],
                         interpolate(t, *quantity(runs[r], "y_left"), t0[i]) - y0[i]);
        }
        text += ',';
        if (std::isfinite(d))
          append_g(text, d, 10);
        else
          text += "NaN";
      }
      text += "\n";
    }
    write_file_atomic(base + ".csv", text);
    outcome.files.push_back(base + ".csv");
    Chart c;
    c.title = (tip ? "Tip deflection u2(L), difference from " : "Distance of the left end O from ") + runs[0].label;
    c.xlabel = "t (s)";
    c.ylabel = tip ? "u2(L) - u2(L) of " + runs[0].label + " (m)" : "|O - O of " + runs[0].label + "| (m)";
    c.key = "outside bottom center horizontal";
    for (std::size_t r = 1; r < runs.size(); ++r)
      c.series.push_back({runs[r].label, base + ".csv", "1:" + std::to_string(r + 1),
                          std::string("lines lw 2 lc rgb '") + kColors[r % 8] + "'"});
    if (draw) {
      warn_if_any(outcome, base, render_chart(c, base));
      outcome.files.push_back(base + ".png");
      outcome.files.push_back(base + ".svg");
    } else {
      write_chart_script(c, base);
    }
    outcome.files.push_back(base + ".gp");
  }
}

}  // namespace

void draw_charts(const std::vector<RunData>& runs, const std::string& out, bool draw, PlotOutcome& outcome) {
  const std::vector<Figure> figures{
      {"tip", "Tip deflection in frame A", "t (s)", "lateral u2(L) (m)", "axial u1(L) (m)",
       {{"tip_lateral", "lateral u2(L)"}, {"tip_axial", "axial u1(L)", true}}},
      {"path", "Path of the left end O in N", "x (m)", "y (m)", "", {{"x_left", "x"}, {"y_left", "left end O"}}, false, "x_left"},
      {"rotation", "Rotation of frame A", "t (s)", "theta (rad)", "rate (rad/s)",
       {{"theta", "theta"}, {"rate", "d theta / dt", true}}},
      {"energy", "Energies", "t (s)", "energy (J)", "", {{"kinetic", "kinetic"}, {"strain", "strain"}, {"total", "total"}}},
      {"momentum", "Momenta (in N)", "t (s)", "linear momentum (N s)", "angular momentum (kg m^2/s)",
       {{"p1", "p . n1"}, {"p2", "p . n2"}, {"angular", "angular", true}}},
      {"mass", "Health of the mass matrix M(q)", "t (s)", "|det M / det M0|, rcond(M)", "",
       {{"det", "|det M / det M0|"}, {"rcond", "rcond(M)"}}, true}};
  for (const auto& f : figures) {
    if (f.base == "mass") {
      bool any = false;
      for (const auto& r : runs) {
        if (quantity(r, "det") && quantity(r, "rcond")) any = true;
        else outcome.notices.push_back(r.label + " (" + r.dir + ") has no mass-matrix health columns (mass_det_ratio, mass_rcond): "
                                       "not in mass.png" + (r.label.rfind("fe", 0) == 0 ? " (the FE's mass matrix is constant)" : ""));
      }
      if (!any) continue;
    }
    draw_figure(runs, f, out, draw, outcome);
  }
  if (runs.size() > 1) draw_differences(runs, out, draw, outcome);
}

}  // namespace flexkane::plot
