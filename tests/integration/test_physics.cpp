// Whole runs against physics: the rigid limit, conservation after the loads end, the
// classical method's divergence (paper Fig. 3), mode convergence.
#include <gtest/gtest.h>

#include <cmath>

#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::RunResult;
using flexkane::Scene;

Scene scene(const std::string& name) { return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name); }

std::vector<double> column(const RunResult& r, const std::string& name) {
  const std::size_t c = r.history.column(name);
  std::vector<double> v;
  for (const auto& row : r.history.rows) v.push_back(row[c]);
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace
