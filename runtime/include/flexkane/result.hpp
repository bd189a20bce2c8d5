// What a run produces, for every method (modal or FE): the sampled history and a summary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace flexkane {

// The contract columns of history.csv (SPEC "Command line and files"):
//   t (s), x_left, y_left (m, left end O in N), theta (rad, continuous),
//   tip_lateral (m, u2(L) in frame A), tip_axial (m, u1(L) in frame A); then extras.
inline const std::vector<std::string>& contract_columns() {
  static const std::vector<std::string> c{"t", "x_left", "y_left", "theta", "tip_lateral", "tip_axial"};
  return c;
}

struct History {
  std::vector<std::string> columns = contract_columns();
  std::vector<std::vector<double>> rows;  // one per sample, columns.size() values each
  void add(std::vector<double> row) { rows.push_back(std::move(row)); }
  // Index of a column by name; throws std::out_of_range when absent.
  std::size_t column(const std::string& name) const;
};

struct RunResult {
  History history;
  bool ok = false;
  std::string failure;   // short failure kind: "singular_mass", "step_floor", "not_finite",
                         // "step_budget", "newton" ... empty when ok
  std::string reason;    // a sentence saying why and when
  double t_reached = 0;  // s
  long steps = 0;
  long rhs_evals = 0;
  double wall_s = 0;
  double cpu_s = 0;
  std::string method;
  nlohmann::json extra = nlohmann::json::object();  // method specifics (modes, elements, ...)
  // Full states per history row, when asked for (modal: y = [q, u] in the ABI's order).
  std::vector<std::vector<double>> states;

  nlohmann::json summary() const;
};

// How far two runs sampled on the same grid (the same interval from t = 0) are apart, over their
// common samples: the tip deflection (max and RMS of the difference, m) and the left ends (max
// distance, m).
struct RunDifference {
  double tip_max = 0, tip_rms = 0, trajectory_max = 0;
  std::size_t samples = 0;
};
RunDifference compare_runs(const RunResult& a, const RunResult& b);

// Writes DIR/history.csv and DIR/summary.json, each whole or not at all (write, then rename).
// Throws std::runtime_error naming the path on an I/O failure.
void write_run(const std::string& dir, const RunResult& result);

// Writes text to path atomically (temporary file in the same directory, then rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace flexkane
