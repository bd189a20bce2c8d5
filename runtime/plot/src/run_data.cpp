// Reading a run directory back, checking everything before anything is drawn.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "flexkane/plot.hpp"

namespace flexkane::plot {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw PlotInputError(where, what); }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// A number as the writers print it (%.10g: also nan and inf); nothing else in the cell.
bool parse_number(const std::string& cell, double* v) {
  if (cell.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && errno != ERANGE;
}

// A CSV with a header row of unique names and rows of numbers, as many as the header has.
History read_csv(const fs::path& path, const std::vector<std::string>& required) {
  std::ifstream f(path);
  if (!f) bad(path.string(), "cannot be read");
  History h;
  h.columns.clear();
  std::string line;
  if (!std::getline(f, line) || line.empty()) bad(path.string() + ":1", "expected a header row of column names; the file is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  h.columns = split(line);
  std::map<std::string, int> seen;
  for (const auto& c : h.columns) {
    if (c.empty()) bad(path.string() + ":1", "an empty column name in the header");
    if (seen[c]++) bad(path.string() + ":1", "column '" + c + "' appears twice in the header");
  }
  for (const auto& r : required)
    if (!seen.count(r)) bad(path.string() + ":1", "no column '" + r + "' in the header (expected " + [&] {
                             std::string s;
                             for (const auto& q : required) s += (s.empty() ? "" : ",") + q;
                             return s;
                           }() + ")");
  int line_no = 1;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) bad(path.string() + ":" + std::to_string(line_no), "an empty line (expected a row of numbers)");
    const auto cells = split(line);
    if (cells.size() != h.columns.size())
      bad(path.string() + ":" + std::to_string(line_no), "expected " + std::to_string(h.columns.size()) + " values (as the header has), got " +
                                                             std::to_string(cells.size()));
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (!parse_number(cells[i], &row[i]))
        bad(path.string() + ":" + std::to_string(line_no), "column '" + h.columns[i] + "': expected a number, got '" + cells[i] + "'");
    h.rows.push_back(std::move(row));
  }
  if (h.rows.empty()) bad(path.string(), "no rows below the header (expected at least one sample)");
  return h;
}

// Times in column 0 finite and strictly increasing (blocks of equal times allowed when `blocks`).
void check_times(const fs::path& path, const History& h, bool blocks) {
  const std::size_t c = h.column("t");
  for (std::size_t i = 0; i < h.rows.size(); ++i) {
    const double t = h.rows[i][c];
    const std::string where = path.string() + ":" + std::to_string(i + 2);
    if (!std::isfinite(t)) bad(where, "column 't': expected a finite time");
    if (i > 0 && (blocks ? t < h.rows[i - 1][c] : t <= h.rows[i - 1][c]))
      bad(where, "column 't': times must increase (" + std::to_string(t) + " after " + std::to_string(h.rows[i - 1][c]) + ")");
  }
}

ShapeHistory read_shape(const fs::path& path) {
  const History h = read_csv(path, {"t", "s", "x", "y"});
  check_times(path, h, true);
  const std::size_t it = h.column("t"), is = h.column("s"), ix = h.column("x"), iy = h.column("y");
  ShapeHistory shape;
  std::size_t row = 0;
  while (row < h.rows.size()) {
    const double t = h.rows[row][it];
    std::vector<std::pair<double, double>> pts;
    std::vector<double> stations;
    for (; row < h.rows.size() && h.rows[row][it] == t; ++row) {
      stations.push_back(h.rows[row][is]);
      const double x = h.rows[row][ix], y = h.rows[row][iy];
      if (!std::isfinite(x) || !std::isfinite(y)) bad(path.string() + ":" + std::to_string(row + 2), "expected finite x and y");
      pts.emplace_back(x, y);
    }
    if (shape.times.empty()) {
      if (stations.size() < 2) bad(path.string() + ":2", "expected at least two stations along the beam per time");
      shape.stations = stations;
    } else if (stations != shape.stations) {
      bad(path.string() + ":" + std::to_string(row + 1), "the stations at t = " + std::to_string(t) + " differ from those at t = " +
                                                            std::to_string(shape.times.front()) + " (expected the same points at every time)");
    }
    shape.times.push_back(t);
    shape.points.push_back(std::move(pts));
  }
  return shape;
}

std::string label_of(const fs::path& dir, const nlohmann::json& s) {
  const std::string method = s.value("method", std::string());
  if (method.empty()) return dir.filename().string();
  if (method == "fe") return "fe " + std::to_string(s.value("elements", 0)) + " el.";
  if (s.contains("stretch_modes") && s.contains("bending_modes"))
    return method + " " + std::to_string(s.value("stretch_modes", 0)) + "x" + std::to_string(s.value("bending_modes", 0));
  return method;
}

}  // namespace

RunData read_run(const std::string& dir_text) {
  const fs::path dir(dir_text);
  std::error_code ec;
  if (!fs::exists(dir, ec)) bad(dir.string(), "no such run directory");
  if (!fs::is_directory(dir, ec)) bad(dir.string(), "not a directory (expected a run directory with history.csv)");
  const fs::path history = dir / "history.csv";
  if (!fs::exists(history, ec)) bad(dir.string(), "no history.csv here (expected a run directory written by flexkane simulate)");
  RunData r;
  r.dir = dir.string();
  r.history = read_csv(history, contract_columns());
  check_times(history, r.history, false);
  if (fs::exists(dir / "summary.json", ec)) {
    std::ifstream f(dir / "summary.json");
    try {
      r.summary = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
      bad((dir / "summary.json").string(), std::string("not valid JSON: ") + e.what());
    }
    if (!r.summary.is_object()) bad((dir / "summary.json").string(), "expected a JSON object");
  }
  try {
    r.label = label_of(dir, r.summary);
  } catch (const nlohmann::json::exception& e) {
    bad((dir / "summary.json").string(), std::string("unexpected field type: ") + e.what());
  }
  if (fs::exists(dir / "shape.csv", ec)) {
    r.shape = read_shape(dir / "shape.csv");
    // Frames are drawn at history samples: the shapes must be at the same times.
    if (r.shape.times.size() != r.history.rows.size())
      bad((dir / "shape.csv").string(), "shapes at " + std::to_string(r.shape.times.size()) + " times, history.csv has " +
                                            std::to_string(r.history.rows.size()) + " samples (expected one shape per sample)");
    for (std::size_t i = 0; i < r.shape.times.size(); ++i)
      if (const double th = r.history.rows[i][r.history.column("t")];
          std::abs(r.shape.times[i] - th) > 1e-9 * std::max(1.0, std::abs(th)))
        bad((dir / "shape.csv").string(), "shape " + std::to_string(i + 1) + " is at t = " + std::to_string(r.shape.times[i]) +
                                              ", the history's sample at t = " + std::to_string(th));
  }
  r.loads.columns.clear();
  if (fs::exists(dir / "loads.csv", ec)) {
    r.loads = read_csv(dir / "loads.csv", {"t"});
    check_times(dir / "loads.csv", r.loads, false);
    if (r.loads.rows.size() != r.history.rows.size())
      bad((dir / "loads.csv").string(), "expected one row per history sample (" + std::to_string(r.history.rows.size()) + "), got " +
                                            std::to_string(r.loads.rows.size()));
  }
  return r;
}

}  // namespace flexkane::plot
