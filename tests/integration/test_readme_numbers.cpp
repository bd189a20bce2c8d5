// The numbers README.md and docs/results.md print come from runs (issue 30, "Messages": the README
// said classical fails on Problem 1 case 1 at 3.21 s with a 0.43 m tip; it failed at 3.147 s
// with 0.515 m). Each row of their results tables is run again here, present and FE over the
// scene's 15 s, and every printed figure must be the run's to the digits printed (half a unit of
// the last digit). The classical run of Problem 1 case 1 is checked against the sentence that
// gives its failure time and tip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli_process.hpp"

namespace fs = std::filesystem;
using namespace flexkane::test;

namespace {

const std::string kExe = FLEXKANE_EXE;
const std::string kSource = FLEXKANE_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-readme-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
  return cells;
}

// A column of a history.csv.
std::vector<double> column(const fs::path& csv, const std::string& name) {
  std::istringstream in(read_text(csv));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  const std::size_t index = std::find(header.begin(), header.end(), name) - header.begin();
  std::vector<double> out;
  while (std::getline(in, line))
    if (const auto cells = split(line); index < cells.size()) out.push_back(std::stod(cells[index]));
  return out;
}

struct RunOutput {
  std::vector<double> tip;
  nlohmann::json summary;
};

RunOutput simulate(const std::string& scene, const std::string& method) {
  const fs::path out = scratch(scene + "_" + method);
  std::string err;
  const int rc = run_process(kExe, {"simulate", kSource + "/scenes/" + scene + ".toml", "--method", method, "--quiet", "--out", out.string()},
                             &err, scratch(scene + "_" + method + ".err"));
  EXPECT_TRUE(rc == 0 || rc == 1) << err;
  return {column(out / "history.csv", "tip_lateral"), nlohmann::json::parse(read_text(out / "summary.json"))};
}

double peak(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The printed figure `text` (e.g. "0.00090") and the measured value agree to its last digit.
void expect_printed(const std::string& what, const std::string& text, double measured) {
  const std::size_t dot = text.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
  EXPECT_LE(std::abs(std::stod(text) - measured), 0.5 * std::pow(10.0, -decimals) * (1 + 1e-9))
      << what << ": printed " << text << ", the run gives " << measured;
}

const std::map<std::string, std::string> kScenes{{"Problem 1 case 2", "problem1_case2"},
                                                 {"Problem 1 case 3", "problem1_case3"},
                                                 {"Problem 2", "problem2"}};

// Every row "| Problem ... | peak present | peak FE | max difference [| RMS] |" of a document.
void check_results_table(const std::string& doc) {
  const std::string text = read_text(kSource + "/" + doc);
  const std::regex row(R"(\| (Problem [^(|]*?) \([^|]*\) \| ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) \|(?: ([0-9.]+) \|)?)");
  int rows = 0;
  for (std::sregex_iterator it(text.begin(), text.end(), row), end; it != end; ++it) {
    const std::smatch& m = *it;
    const auto scene = kScenes.find(m[1].str());
    ASSERT_NE(scene, kScenes.end()) << doc << ": " << m[1];
    ++rows;
    const RunOutput present = simulate(scene->second, "present"), fe = simulate(scene->second, "fe");
    ASSERT_EQ(present.tip.size(), fe.tip.size()) << scene->second;
    double max_diff = 0, ss = 0;
    for (std::size_t i = 0; i < present.tip.size(); ++i) {
      const double d = std::abs(present.tip[i] - fe.tip[i]);
      max_diff = std::max(max_diff, d);
      ss += d * d;
    }
    const std::string what = doc + ", " + m[1].str();
    expect_printed(what + ", peak tip present", m[2], peak(present.tip));
    expect_printed(what + ", peak tip FE", m[3], peak(fe.tip));
    expect_printed(what + ", max difference", m[4], max_diff);
    if (m[5].matched) expect_printed(what + ", RMS difference", m[5], std::sqrt(ss / static_cast<double>(present.tip.size())));
  }
  EXPECT_EQ(rows, 3) << doc << ": the results table has changed shape";
}

TEST(ReadmeNumbers, TheResultsTablesAreTheRuns) {
  check_results_table("README.md");
  check_results_table("docs/results.md");
}

// docs/results.md: "the classical method diverges (the run fails at T s, tip X m and growing);
// the present method stays bounded (peak P m)".
TEST(ReadmeNumbers, ClassicalOnProblem1Case1FailsWhereTheResultsSay) {
  const std::string text = read_text(kSource + "/docs/results.md");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m,
                                std::regex(R"(run fails at ([0-9.]+) s, tip ([0-9.]+) m[^)]*\);\s+the present method stays bounded\s+\(peak ([0-9.]+) m\))")))
      << "docs/results.md no longer states the classical failure of Problem 1 case 1";
  const RunOutput classical = simulate("problem1_case1", "classical");
  EXPECT_EQ(classical.summary["status"], "failed") << classical.summary.dump(1);
  expect_printed("classical failure time", m[1], classical.summary["t_reached"].get<double>());
  ASSERT_FALSE(classical.tip.empty());
  expect_printed("classical tip at the failure", m[2], std::abs(classical.tip.back()));
  expect_printed("present peak tip", m[3], peak(simulate("problem1_case1", "present").tip));
}

}  // namespace
