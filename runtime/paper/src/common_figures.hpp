// Figures of the same kind drawn for several problems (internal to the paper module).
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "paper_context.hpp"

namespace flexkane::paper {

// The tip deflection u2(L) against time, present against another run (Figs. 3, 4, 5, 7):
// BASE.csv has columns t, present, OTHER_COLUMN.
void tip_chart(PaperContext& ctx, const std::string& base, const std::string& title, const RunResult& present,
               const RunResult& other, const std::string& other_column, const std::string& other_title, double t_end,
               const std::string& key, std::optional<std::pair<double, double>> yrange = std::nullopt);

// The left end's path in N, present against the FE (Figs. 6, 8), the initial point marked.
void trajectory_chart(PaperContext& ctx, const std::string& base, const std::string& title, const RunResult& present,
                      const RunResult& fe);

// The largest difference of a column over the samples both runs have.
double max_difference(const RunResult& a, const RunResult& b, const std::string& name);

inline const std::string kFeTitle = "Nonlinear F.E. modeling (flexkane)";

}  // namespace flexkane::paper
