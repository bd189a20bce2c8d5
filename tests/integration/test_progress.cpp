// Progress (issue 18; runtime/include/flexkane/progress.hpp): `flexkane simulate` shows one
// progress line on a terminal for a run longer than a second (simulated time, steps, rate,
// time left, rewritten in place), and nothing of it off a terminal or with --quiet.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "flexkane/progress.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kScene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";

// A run of the FE long enough to pass the one-second delay on any machine we run on.
std::vector<std::string> long_run(const fs::path& out, bool quiet) {
  // The progress line appears after 1 s of wall time: the FE at 0.1 ms steps (150 000 steps,
  // ~9 s on the 2-core development machine) stays above that on a machine several times faster.
  std::vector<std::string> a{FLEXKANE_EXE, "simulate", kScene, "--method", "fe", "--fe-step", "1e-4",
                             "--t-end", "15", "--out", out.string()};
  if (quiet) a.push_back("--quiet");
  return a;
}

// Runs argv with stdout and stderr on a pseudo-terminal; returns what it wrote and its status.
std::string run_on_terminal(std::vector<std::string> args, int* status) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child has closed the terminal
    text.append(buf, static_cast<std::size_t>(n));
  }
  waitpid(pid, status, 0);
  close(master);
  return text;
}

std::string run_to_file(std::vector<std::string> args, const fs::path& err, int* status) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  waitpid(pid, status, 0);
  std::ifstream f(err);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

TEST(Progress, FormatsDurationsAndCounts) {
  EXPECT_EQ(flexkane::format_duration(0.25), "250 ms");
  EXPECT_EQ(flexkane::format_duration(12.4), "12 s");
  EXPECT_EQ(flexkane::format_duration(184), "3 min 04 s");
  EXPECT_EQ(flexkane::format_duration(7500), "2 h 05 min");
  EXPECT_EQ(flexkane::format_count(12345), "12 345");
  EXPECT_EQ(flexkane::format_count(999), "999");
  EXPECT_EQ(flexkane::format_count(1000000), "1 000 000");
}

TEST(Progress, SimulateShowsOneLineOnATerminal) {
  const fs::path out = fs::temp_directory_path() / ("flexkane-test-progress-" + std::to_string(getpid()));
  int status = 0;
  const std::string text = run_on_terminal(long_run(out / "tty", false), &status);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  // Rewritten in place ("\r"), with simulated time, steps, their rate and the time left.
  EXPECT_NE(text.find("\rflexkane simulate: t = "), std::string::npos) << text;
  EXPECT_NE(text.find(" / 15.00 s ("), std::string::npos) << text;
  EXPECT_NE(text.find(" steps/s"), std::string::npos) << text;
  EXPECT_NE(text.find(" left"), std::string::npos) << text;

  // --quiet on a terminal, and without --quiet off a terminal: no progress at all.
  const std::string quiet = run_on_terminal(long_run(out / "quiet", true), &status);
  EXPECT_EQ(quiet.find("flexkane simulate:"), std::string::npos) << quiet;
  const std::string file = run_to_file(long_run(out / "file", false), out / "stderr.txt", &status);
  EXPECT_EQ(file.find('\r'), std::string::npos) << file;
  EXPECT_EQ(file.find("flexkane simulate:"), std::string::npos) << file;
  EXPECT_NE(file.find("flexkane: ok"), std::string::npos) << "the summary line is still there: " << file;
  fs::remove_all(out);
}

}  // namespace
