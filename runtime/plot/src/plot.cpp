#include <cmath>
#include <cstdio>
#include <filesystem>

#include "flexkane/charts.hpp"
#include "flexkane/format.hpp"
#include "plot_internal.hpp"

namespace flexkane::plot {

PlotOutcome plot_runs(const std::vector<RunData>& runs, const PlotOptions& options) {
  PlotOutcome outcome;
  if (runs.empty()) return outcome;
  create_output_dir(options.out_dir);
  const bool draw = gnuplot_available();
  if (!draw)
    outcome.notices.push_back("gnuplot is not on PATH: wrote the data (CSV) and the gnuplot scripts (.gp) into " + options.out_dir +
                              " but no pictures (install gnuplot-nox, then run gnuplot on each .gp)");
  for (const RunData& r : runs) {  // what the pictures do not show by themselves (issue 30)
    auto text = [&](const char* key) {
      const auto it = r.summary.find(key);
      return it != r.summary.end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    const std::string status = text("status");
    if (status == "interrupted" || status == "failed") {
      const std::string why = text("reason");
      std::string t;
      if (r.summary.contains("t_reached") && r.summary["t_reached"].is_number())
        t = " at t = " + format_g(r.summary["t_reached"].get<double>()) + " s";
      outcome.notices.push_back(r.label + " (" + r.dir + ") was " + status + t + (why.empty() ? "" : ": " + why) +
                                "; the charts end there");
    }
    std::size_t bad = 0;
    std::string first;
    for (const auto& row : r.history.rows)
      for (std::size_t c = 0; c < row.size(); ++c)
        if (!std::isfinite(row[c]) && bad++ == 0)
          first = r.history.columns[c] + " at t = " + std::to_string(row[0]);
    if (bad)
      outcome.notices.push_back(r.label + " (" + r.dir + "): history.csv holds values that are not finite numbers (" + std::to_string(bad) +
                                "; the first: " + first + "); they are left out of the charts");
  }
  draw_charts(runs, options.out_dir, draw, outcome);
  if (options.animate) draw_animation(runs, options, draw, outcome);
  return outcome;
}

}  // namespace flexkane::plot
