#include <filesystem>

#include "flexkane/charts.hpp"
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
  draw_charts(runs, options.out_dir, draw, outcome);
  if (options.animate) draw_animation(runs, options, draw, outcome);
  return outcome;
}

}  // namespace flexkane::plot
