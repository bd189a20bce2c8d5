// Internal to the plot module: the parts plot_runs composes.
#pragma once

#include <string>
#include <vector>

#include "flexkane/plot.hpp"

namespace flexkane::plot {

// tip, path, rotation, energy, momentum, mass (+ compare_tip, compare_path for several runs).
// draw = false: data and scripts only.
void draw_charts(const std::vector<RunData>& runs, const std::string& out, bool draw, PlotOutcome& outcome);
// animation.gif and animation_strip.png of runs[0] (other runs with shapes drawn beside it).
void draw_animation(const std::vector<RunData>& runs, const PlotOptions& options, bool draw, PlotOutcome& outcome);

// gnuplot's warnings while drawing BASE (render_gnuplot's answer) as a notice, when there are any.
inline void warn_if_any(PlotOutcome& outcome, const std::string& base, const std::string& warnings) {
  if (!warnings.empty()) outcome.notices.push_back("gnuplot warned while drawing " + base + ": " + warnings);
}

}  // namespace flexkane::plot
