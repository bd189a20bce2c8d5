// The paper reproduction, reduced (`flexkane paper --quick`: 6 s of each scene): every figure
// and the report are written, and the numbers are sane: present and FE agree in Problem 1
// cases 2 and 3 (paper Figs. 4, 5: "in good agreement"), the classical method diverges in
// case 1 (Fig. 3).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;
namespace fs = std::filesystem;

namespace {

std::vector<std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell == "NaN" ? NAN : std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(Paper, QuickReproductionWritesEveryFigureAndSaneNumbers) {
  const fs::path out = fs::temp_directory_path() / ("flexkane-test-paper-" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::vector<std::string> args{FLEXKANE_EXE, "paper", "--quick", "--quiet", "--scenes",
                                std::string(FLEXKANE_SOURCE_DIR) + "/scenes", "--out", out.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_file = out.string() + "-stderr.txt";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream err_stream(err_file);
  const std::string err((std::istreambuf_iterator<char>(err_stream)), std::istreambuf_iterator<char>());
  fs::remove(err_file);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << err;
  // Every figure drawn without a gnuplot warning (they are reported even with --quiet).
  EXPECT_EQ(err.find("gnuplot warned"), std::string::npos) << err;

  for (const char* fig : {"fig03_problem1_case1", "fig04_problem1_case2", "fig05_problem1_case3", "fig06_problem1_case2_trajectory",
                          "fig07_problem2", "fig08_problem2_trajectory", "fig09_problem2_configurations", "fig10_problem2_EI"})
    for (const char* ext : {".png", ".svg", ".csv", ".gp"}) {
      const fs::path f = out / (std::string(fig) + ext);
      EXPECT_TRUE(fs::exists(f) && fs::file_size(f) > 100) << f;
    }
  // Speed against accuracy (issue 7) for Problems 1 and 2, with the contract header.
  for (const char* d : {"work_precision_problem1_case2", "work_precision_problem2"}) {
    EXPECT_TRUE(fs::exists(out / d / "work_precision.png")) << d;
    std::ifstream f(out / d / "work_precision.csv");
    std::string header;
    std::getline(f, header);
    EXPECT_EQ(header, "method,setting,cpu_s,rhs_evals,error_tip,error_trajectory") << d;
  }
  // Linear models (issue 26, docs/linear.md): Problem 1's Campbell diagram, eigenvalues along case 1.
  for (const char* f : {"campbell_problem1/campbell.csv", "campbell_problem1/campbell.png", "linear_problem1_case1.csv",
                        "linear_problem1_case1.png"})
    EXPECT_TRUE(fs::exists(out / f) && fs::file_size(out / f) > 100) << f;
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  // Beyond the paper: prescribed spin-up (issue 16, docs/prescribed_motion.md): the tip
  // deflections, the drive torque and the (Omega_s, T_s) plane per method, drawn and tabulated.
  for (const char* fig : {"spinup_tip", "spinup_torque", "spinup_plane_present", "spinup_plane_classical", "spinup_plane_fe"})
    EXPECT_TRUE(fs::exists(out / (std::string(fig) + ".png")) && fs::file_size(out / (std::string(fig) + ".png")) > 100) << fig;
  {
    std::ifstream plane(out / "spinup_plane.csv");
    std::string line;
    std::getline(plane, line);
    EXPECT_EQ(line, "omega_s,T_s,method,ok,failure,t_fail,peak_tip,tip_error,peak_drive_torque");
    int cells = 0, classical_diverged = 0;
    const auto split = [](const std::string& text) {
      std::vector<std::string> out;
      std::stringstream ss(text);
      for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
      return out;
    };
    const std::vector<std::string> names = split(line);
    const auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    };
    while (std::getline(plane, line)) {
      ++cells;
      const std::vector<std::string> c = split(line);
      ASSERT_EQ(c.size(), names.size()) << line;
      // The quick plane's 8 rad/s is past the first bending frequency (3.8 rad/s).
      if (std::stod(c[col("omega_s")]) == 8 && c[col("method")] == "classical" && c[col("ok")] == "0" &&
          c[col("failure")] == "diverged")
        ++classical_diverged;
    }
    EXPECT_EQ(cells, 2 * 2 * 3);
    EXPECT_EQ(classical_diverged, 2);
  }

  // The prose takes its numbers from the runs (issue 15): cond(M0) of Problem 2's 2x3 run, as
  // 1/rcond at t = 0 from its own history, appears in the mode-convergence paragraph.
  std::ifstream report_file(out / "report.md");
  const std::string report((std::istreambuf_iterator<char>(report_file)), std::istreambuf_iterator<char>());
  // The field models' spin-up rows (issue 16): each ran the scene to its end (a number, not "fails
  // at"), its peak tip within 1 % of present's.
  {
    const std::size_t section = report.find("Beyond the paper: prescribed spin-up");
    ASSERT_NE(section, std::string::npos);
    const auto peak_of = [&](const std::string& method) {
      const std::size_t at = report.find("\n| " + method + " | ", section);
      if (at == std::string::npos) return -1.0;
      try {
        return std::stod(report.substr(at + method.size() + 5, 12));
      } catch (const std::exception&) {
        return -1.0;
      }
    };
    const double present = peak_of("present");
    ASSERT_GT(present, 0.1) << "the spin-up table's present row";
    for (const char* method : {"consistent", "nonlinear"})
      EXPECT_NEAR(peak_of(method), present, 0.01 * present) << method;
  }
  {
    std::ifstream h(out / "runs" / "p2_present" / "history.csv");
    std::string header, first;
    std::getline(h, header);
    std::getline(h, first);
    std::vector<std::string> names, cells;
    std::stringstream hs(header), fs_(first);
    std::string cell;
    while (std::getline(hs, cell, ',')) names.push_back(cell);
    while (std::getline(fs_, cell, ',')) cells.push_back(cell);
    const auto it = std::find(names.begin(), names.end(), "mass_rcond");
    ASSERT_NE(it, names.end());
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.2g (2x3)", 1 / std::stod(cells.at(it - names.begin())));
    EXPECT_NE(report.find(expected), std::string::npos) << expected;
  }
  EXPECT_EQ(report.find("SPEC"), std::string::npos) << "the report cites what a reader cannot open";

  // Present against FE, Problem 1 cases 2 and 3: measured 0.9 mm and 1.3 mm over the full 15 s
  // (tips of 0.69 m and 0.05 m; this --quick run stops at 6 s); 5 mm is the stated tolerance,
  // 0.7 % of case 2's peak and 10 % of case 3's.
  for (const char* fig : {"fig04_problem1_case2.csv", "fig05_problem1_case3.csv"}) {
    const auto rows = read_csv(out / fig);
    ASSERT_GT(rows.size(), 500u);
    double d = 0, peak = 0;
    for (const auto& r : rows) {
      d = std::max(d, std::abs(r[1] - r[2]));
      peak = std::max(peak, std::abs(r[2]));
    }
    EXPECT_LT(d, 5e-3) << fig;
    EXPECT_GT(peak, 0.01) << fig;  // something happened
  }
  // Case 1: the classical run stops (diverges) while the present one goes on and stays bounded.
  const auto rows = read_csv(out / "fig03_problem1_case1.csv");
  double present_peak = 0, classical_peak = 0;
  bool classical_stopped = false;
  for (const auto& r : rows) {
    present_peak = std::max(present_peak, std::abs(r[1]));
    if (std::isnan(r[2])) classical_stopped = true;
    else classical_peak = std::max(classical_peak, std::abs(r[2]));
  }
  EXPECT_TRUE(classical_stopped);
  EXPECT_GT(classical_peak, present_peak);
  EXPECT_LT(present_peak, 0.5);
  fs::remove_all(out);
}

}  // namespace
