// `flexkane stability` and `flexkane stability merge` (issue 6; paper Figs. 11-13): the files
// and their headers, the same bytes for 1 and 2 threads and for shards merged, exit status 2
// with a message naming the option (and nothing written) for bad arguments.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../integration/cli_process.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kExe = FLEXKANE_EXE;

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-stability-cli-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

std::string read(const fs::path& p) { return flexkane::test::read_text(p); }

// Runs flexkane with argv (no shell); stderr into *err.
int run(const std::vector<std::string>& args, std::string* err = nullptr) {
  static int counter = 0;
  return flexkane::test::run_process(kExe, args, err, scratch("stderr-" + std::to_string(++counter)));
}

// A coarse Fig. 11 sweep: 3 x 3 cells and bisection to 0.05.
std::vector<std::string> small_sweep(const fs::path& out, const std::vector<std::string>& more = {}) {
  std::vector<std::string> a{"stability", "--load", "torque", "--grid", "3", "--tol", "0.05", "--quiet", "--out", out.string()};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

}  // namespace

TEST(StabilityCli, WritesCellsBoundaryAndCharts) {
  const fs::path out = scratch("sweep");
  std::string err;
  ASSERT_EQ(run(small_sweep(out), &err), 0) << err;
  const std::string boundary = read(out / "boundary.csv");
  EXPECT_EQ(boundary.rfind("eta,critical_load\n", 0), 0u) << boundary;
  EXPECT_EQ(std::count(boundary.begin(), boundary.end(), '\n'), 4);  // header + 3 eta rows
  const std::string cells = read(out / "cells.csv");
  EXPECT_EQ(cells.rfind("eta,load,outcome,cause,t_fail,", 0), 0u);
  EXPECT_NE(cells.find(",pass,"), std::string::npos);
  EXPECT_NE(cells.find(",fail,"), std::string::npos);
  const auto j = nlohmann::json::parse(read(out / "stability.json"));
  EXPECT_EQ(j["spec"]["load"], "torque");
  EXPECT_TRUE(j["complete"].get<bool>());
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    for (const char* f : {"stability.png", "stability.svg", "stability.gp", "mechanism.png", "mechanism.svg"})
      EXPECT_TRUE(fs::exists(out / f)) << f;
  }
}

TEST(StabilityCli, OneAndTwoThreadsWriteTheSameBytes) {
  const fs::path a = scratch("t1"), b = scratch("t2");
  ASSERT_EQ(run(small_sweep(a, {"--threads", "1", "--no-charts"})), 0);
  ASSERT_EQ(run(small_sweep(b, {"--threads", "2", "--no-charts"})), 0);
  EXPECT_EQ(read(a / "cells.csv"), read(b / "cells.csv"));
  EXPECT_EQ(read(a / "boundary.csv"), read(b / "boundary.csv"));
}

TEST(StabilityCli, ShardsMergedEqualTheSingleRun) {
  const fs::path whole = scratch("whole"), p1 = scratch("p1"), p2 = scratch("p2"), merged = scratch("merged");
  ASSERT_EQ(run(small_sweep(whole, {"--no-charts"})), 0);
  ASSERT_EQ(run(small_sweep(p1, {"--shard", "1/2"})), 0);
  ASSERT_EQ(run(small_sweep(p2, {"--shard", "2/2"})), 0);
  EXPECT_FALSE(fs::exists(p1 / "stability.png"));  // a part draws no charts
  std::string err;
  ASSERT_EQ(run({"stability", "merge", p2.string(), p1.string(), "--out", merged.string(), "--quiet", "--no-charts"}, &err), 0)
      << err;
  EXPECT_EQ(read(merged / "cells.csv"), read(whole / "cells.csv"));
  EXPECT_EQ(read(merged / "boundary.csv"), read(whole / "boundary.csv"));
  // A part missing, or parts of different sweeps: bad input, nothing written.
  const fs::path bad = scratch("bad-merge");
  EXPECT_EQ(run({"stability", "merge", p1.string(), "--out", bad.string()}, &err), 2);
  EXPECT_NE(err.find("shards 2 of 2 are missing"), std::string::npos) << err;
  const fs::path other = scratch("other");
  ASSERT_EQ(run({"stability", "--load", "torque", "--grid", "4", "--tol", "0.05", "--quiet", "--shard", "2/2", "--out", other.string()}), 0);
  EXPECT_EQ(run({"stability", "merge", p1.string(), other.string(), "--out", bad.string()}, &err), 2);
  EXPECT_NE(err.find("specs differ"), std::string::npos) << err;
  EXPECT_EQ(run({"stability", "merge", scratch("nothing-here").string(), "--out", bad.string()}, &err), 2);
  EXPECT_NE(err.find("stability.json"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(bad));
  // Issue 30: a NaN load in a part is refused naming the file and line; --out naming one of the
  // parts is refused before anything is read or written (it overwrote the part).
  const fs::path nan_part = scratch("p1-nan");
  fs::copy(p1, nan_part, fs::copy_options::recursive);
  std::string cells = read(nan_part / "cells.csv");
  const std::size_t row = cells.find('\n') + 1, comma = cells.find(',', row), next = cells.find(',', comma + 1);
  cells.replace(comma + 1, next - comma - 1, "nan");
  std::ofstream(nan_part / "cells.csv", std::ios::binary) << cells;
  EXPECT_EQ(run({"stability", "merge", nan_part.string(), p2.string(), "--out", bad.string()}, &err), 2);
  EXPECT_NE(err.find("cells.csv:2: a cell at eta = "), std::string::npos) << err;
  EXPECT_NE(err.find("load = nan; expected a positive eta and a finite load"), std::string::npos) << err;
  const std::string p1_before = read(p1 / "stability.json");
  EXPECT_EQ(run({"stability", "merge", p1.string(), p2.string(), "--out", p1.string()}, &err), 2);
  EXPECT_NE(err.find("--out: " + p1.string() + " is one of the parts it merges"), std::string::npos) << err;
  EXPECT_EQ(read(p1 / "stability.json"), p1_before);
  EXPECT_FALSE(fs::exists(bad));
}

TEST(StabilityCli, BadArgumentsExitWithTwoAndWriteNothing) {
  const fs::path out = scratch("never");
  const std::string o = out.string();
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases{
      {{"stability", "--out", o}, "--load: required"},
      {{"stability", "--load", "twist", "--out", o}, "--load: 'twist'; expected torque, axial or lateral"},
      {{"stability", "--load", "torque", "--method", "rk4", "--out", o}, "--method: 'rk4'"},
      {{"stability", "--load", "torque", "--grid", "1", "--out", o}, "--grid-load (or --grid): expected 2..10000"},
      {{"stability", "--load", "torque", "--grid", "many", "--out", o}, "--grid"},
      {{"stability", "--load", "torque", "--grid", "10000", "--out", o}, "--grid (--grid-load x --grid-eta): expected at most 1000000 cells"},
      {{"stability", "--load", "torque", "--threads", "0", "--out", o}, "--threads: expected N >= 1"},
      {{"stability", "--load", "torque", "--shard", "3/2", "--out", o}, "--shard: expected K/N"},
      {{"stability", "--load", "torque", "--shard", "1-2", "--out", o}, "--shard: expected K/N"},
      {{"stability", "--load", "axial", "--at", "1.5", "--out", o}, "--at: expected a load location ratio d/L in [0, 1]"},
      {{"stability", "--load", "axial", "--direction", "up", "--out", o}, "--direction: expected a1, a2, n1 or n2"},
      {{"stability", "--load", "torque", "--direction", "a1", "--out", o}, "--direction"},
      {{"stability", "--load", "torque", "--eta-min", "0.5", "--eta-max", "0.2", "--out", o}, "--eta-max: expected eta_max > eta_min"},
      {{"stability", "--load", "torque", "--bending", "0", "--out", o}, "--bending"},
      {{"stability", "--load", "torque", "--tol", "5", "--out", o}, "--tol"},
      {{"stability", "--load", "torque", "--method", "fe", "--fe-scheme", "leapfrog", "--out", o}, "--fe-scheme (fe.scheme)"},
      {{"stability", "--load", "torque", "--rtol", "-1", "--out", o}, "--rtol (integrator.rtol)"},
      {{"stability", "merge", "--out", o}, "parts"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(run(c.args, &err), 2) << c.args[2];
    EXPECT_NE(err.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << err;
    EXPECT_FALSE(fs::exists(out)) << c.expect;
  }
}

// Issue 30: stability wrote its files one by one into --out, so a rerun with other settings left
// an earlier run's files beside the new ones (charts of one plane beside cells of another). The
// directory is staged beside itself and put in place whole: an earlier plane's directory is
// replaced (its charts go with it), one that holds the user's files keeps them, the chart
// scripts name the directory, not the staging sibling, and no staging directory stays.
TEST(StabilityCli, ARerunReplacesTheDirectoryWhole) {
  const fs::path out = scratch("rerun");
  std::string err;
  ASSERT_EQ(run(small_sweep(out), &err), 0) << err;
  const bool charts = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
  if (charts) {
    const std::string script = read(out / "stability.gp");
    EXPECT_NE(script.find((out / "cells.csv").string()), std::string::npos) << script;
    EXPECT_EQ(script.find(".tmp-"), std::string::npos) << script;
  }
  ASSERT_EQ(run(small_sweep(out, {"--no-charts"}), &err), 0) << err;
  for (const char* f : {"stability.png", "stability.svg", "stability.gp", "mechanism.png"})
    EXPECT_FALSE(fs::exists(out / f)) << f << " of the earlier run is left beside the new one";
  EXPECT_TRUE(fs::exists(out / "stability.json"));
  EXPECT_TRUE(flexkane::test::temporary_files(out.parent_path()).empty())
      << testing::PrintToString(flexkane::test::temporary_files(out.parent_path()));

  std::ofstream(out / "notes.txt") << "mine\n";
  ASSERT_EQ(run(small_sweep(out, {"--no-charts"}), &err), 0) << err;
  EXPECT_EQ(read(out / "notes.txt"), "mine\n");
  EXPECT_TRUE(fs::exists(out / "cells.csv"));
}
