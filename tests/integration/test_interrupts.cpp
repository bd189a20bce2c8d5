// SIGINT and SIGTERM (issue 13; docs/spec.md "Command line and files"): a run stops at its next
// step, writes the history computed so far with status "interrupted" and exits 130 or 143; no
// empty directory or temporary file stays. A signal during a first-use kernel build kills the
// generator or compiler (its process group) and removes the private build directory. The batch
// subcommands stop too, without partial files.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"

namespace fs = std::filesystem;
using namespace flexkane::test;
using namespace std::chrono_literals;

namespace {

const std::string kExe = FLEXKANE_EXE;
const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-interrupts-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

// Every entry of dir by name.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Starts `flexkane simulate` on a run far longer than the test, signals it once it has run for
// a while, and checks what it left: exit 128 + signal, history.csv with rows, the summary
// (returned).
nlohmann::json expect_interrupted_run(const std::vector<std::string>& run, int signal, const std::string& name,
                            double interval = 0.01) {
  const fs::path out = scratch(name);
  std::vector<std::string> args = run;
  args.insert(args.end(), {"--quiet", "--out", out.string()});
  const fs::path err = scratch(name + ".err");
  const pid_t pid = start_process(kExe, args, err);
  std::this_thread::sleep_for(1500ms);
  ::kill(pid, signal);
  EXPECT_EQ(wait_exit(pid), 128 + signal) << read_text(err);
  EXPECT_TRUE(fs::exists(out / "summary.json")) << read_text(err);
  if (!fs::exists(out / "summary.json")) return {};
  EXPECT_EQ(names_in(out), (std::vector<std::string>{"history.csv", "summary.json"}));
  EXPECT_TRUE(temporary_files(out.parent_path()).empty());
  const std::string csv = read_text(out / "history.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 2) << "a header and at least two samples";
  const auto j = nlohmann::json::parse(read_text(out / "summary.json"));
  const std::string sig = signal == SIGINT ? "SIGINT" : "SIGTERM";
  EXPECT_EQ(j["status"], "interrupted") << j.dump(1);
  EXPECT_EQ(j["failure"], "interrupted");
  EXPECT_EQ(j["signal"], sig);
  EXPECT_NE(j["reason"].get<std::string>().find("interrupted by " + sig + " at t = "), std::string::npos)
      << j["reason"];
  EXPECT_GT(j["t_reached"].get<double>(), 0.0);
  // The last row is within one output interval of where it stopped (the modal path records that
  // state too, the FE its samples); history.csv has 10 digits.
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  const double t_last = std::stod(last.substr(0, last.find(','))), t_reached = j["t_reached"].get<double>();
  EXPECT_LE(t_last, t_reached * (1 + 1e-9));
  EXPECT_GT(t_last, t_reached - 1.01 * interval);
  return j;
}

TEST(Interrupts, FeRunStopsOnSigtermAndKeepsItsHistory) {
  expect_interrupted_run({"simulate", kScenes + "problem2.toml", "--method", "fe", "--t-end", "600"}, SIGTERM,
                         "fe-term");
}

// Problem 2 for a day, sampled every second: far beyond 1.5 s of any machine (it reached 234 s
// with the 0.01 s interval under load; the history stays small).
fs::path problem2_for_a_day() {
  std::string scene = read_text(kScenes + "problem2.toml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    ASSERT_NE(scene.find(from), std::string::npos) << from;
    scene.replace(scene.find(from), from.size(), to);
  };
  replace("t_end = 15.0", "t_end = 86400.0");
  replace("interval = 0.01", "interval = 1.0");
  const fs::path file = scratch("problem2_day.toml");
  std::ofstream(file) << scene;
  return file;
}

TEST(Interrupts, ModalRunStopsOnSigintAndKeepsItsHistory) {
  expect_interrupted_run({"simulate", problem2_for_a_day().string()}, SIGINT, "modal-int", 1.0);
}

// Problem 2 for `seconds` s, sampled every second (problem2_for_a_day's, shorter).
fs::path problem2_for(const std::string& seconds) {
  std::string scene = read_text(problem2_for_a_day());
  const std::string from = "t_end = 86400.0";
  scene.replace(scene.find(from), from.size(), "t_end = " + seconds);
  const fs::path file = scratch("problem2_" + seconds + ".toml");
  std::ofstream(file) << scene;
  return file;
}

// Issue 30: `--modes auto` interrupted in its search wrote nothing; then (issue 25) it kept the
// reference's run, so that `--method present --modes auto` wrote a summary whose method was
// nonlinear. The result is now a run of the method asked for: the search runs that method's first
// set (0x1 at 40 ms, about 0.1 s over 10 000 s of Problem 2) before the reference (nonlinear 3x5 at
// 5 ms, several seconds), and a signal in the reference keeps that trial, whole; the summary names
// present, and mode_selection says which run was stopped (the reference's) and which is kept.
TEST(Interrupts, ModesAutoStoppedInItsSearchKeepsATrialOfTheMethodAsked) {
  const nlohmann::json j = expect_interrupted_run({"simulate", problem2_for("10000.0").string(), "--method",
                                                   "present", "--modes", "auto", "--tol", "1e-9"},
                                                  SIGINT, "auto-int", 1.0);
  ASSERT_TRUE(j.contains("mode_selection")) << j.dump(1);
  const nlohmann::json& sel = j["mode_selection"];
  EXPECT_EQ(j["method"], "present");
  EXPECT_EQ(j["stretch_modes"], 0);
  EXPECT_EQ(j["bending_modes"], 1);
  EXPECT_EQ(sel.value("interrupted", false), true) << sel.dump(1);
  EXPECT_EQ(sel["converged"], false);
  ASSERT_TRUE(sel.contains("stopped_run") && sel.contains("kept_run")) << sel.dump(1);
  const nlohmann::json &stopped = sel["stopped_run"], &kept = sel["kept_run"];
  EXPECT_EQ(kept["method"], "present");
  EXPECT_EQ(kept["set"], "0x1");
  EXPECT_EQ(kept["role"], "candidate");
  EXPECT_EQ(sel["stretch"], 0);
  EXPECT_EQ(sel["bending"], 1);
  ASSERT_EQ(sel["trials"].size(), 1u) << sel.dump(1);
  EXPECT_EQ(sel["trials"][0]["set"], "0x1");
  const std::string why = sel["why"], reason = j["reason"];
  if (kept["stopped"].get<bool>()) {
    // A machine too slow for the first trial to end within 1.5 s: that trial is the stopped run.
    nlohmann::json k = stopped;
    k["stopped"] = true;
    EXPECT_EQ(kept, k);
    EXPECT_EQ(sel["trials"][0]["failure"], "interrupted");
    return;
  }
  // The signal came in the reference: its run is named, the kept trial had run to its end.
  EXPECT_EQ(stopped["method"], "nonlinear");
  EXPECT_EQ(stopped["set"], "3x5");
  EXPECT_EQ(stopped["role"], "reference");
  EXPECT_EQ(stopped["ran_to_end"], false);
  EXPECT_EQ(kept["ran_to_end"], true);
  EXPECT_EQ(kept["step_s"], 0.04);
  EXPECT_EQ(sel["trials"][0]["ok"], true);
  EXPECT_EQ(j["t_reached"], 10000.0);
  EXPECT_NE(
      why.find("the selection stopped: the generalized-alpha run of nonlinear 3x5 at a fixed step of 0.005 s "
               "(the reference's) was interrupted by SIGINT at t = "),
      std::string::npos)
      << why;
  EXPECT_NE(
      why.find("the history kept is present's last trial, the generalized-alpha run of present 0x1 at a "
               "fixed step of 0.04 s, which had run to its end"),
      std::string::npos)
      << why;
  EXPECT_NE(reason.find("in the generalized-alpha run of nonlinear 3x5"), std::string::npos) << reason;
  EXPECT_NE(reason.find("the history is the generalized-alpha run of present 0x1"), std::string::npos)
      << reason;
}

// The scene's method nonlinear: the reference is a run of that method, and the stopped run is kept
// with its history so far, named as the reference's.
TEST(Interrupts, ModesAutoOfTheReferencesMethodKeepsTheStoppedRun) {
  const nlohmann::json j = expect_interrupted_run({"simulate", problem2_for("10000.0").string(), "--method",
                                                   "nonlinear", "--modes", "auto", "--tol", "1e-9"},
                                                  SIGINT, "auto-nonlinear-int", 1.0);
  ASSERT_TRUE(j.contains("mode_selection")) << j.dump(1);
  const nlohmann::json& sel = j["mode_selection"];
  EXPECT_EQ(j["method"], "nonlinear");
  ASSERT_TRUE(sel.contains("kept_run")) << sel.dump(1);
  EXPECT_EQ(sel["kept_run"]["stopped"], true);
  EXPECT_EQ(sel["kept_run"], [&] {
    nlohmann::json k = sel["stopped_run"];
    k["stopped"] = true;
    return k;
  }());
  EXPECT_EQ(j["stretch_modes"], sel["kept_run"]["stretch"]);
  EXPECT_EQ(j["bending_modes"], sel["kept_run"]["bending"]);
  EXPECT_LT(j["t_reached"].get<double>(), 10000.0);
  ASSERT_EQ(sel["trials"].size(), 1u) << sel.dump(1);
  EXPECT_EQ(sel["trials"][0]["failure"], "interrupted");
}

// A signal while the kernels of a set no build ships are made on first use: the child (the
// generator, then the compiler) and its process group end, the build directory goes, nothing is
// installed or written.
void expect_build_interrupted(const std::string& child, int signal, const std::string& bending) {
  const fs::path cache = scratch("cache-" + child), out = scratch("build-" + child),
                 err = scratch(child + ".err");
  const pid_t pid = start_process(kExe,
                                  {"simulate", kScenes + "problem1_case2.toml", "--stretch", "1", "--bending",
                                   bending, "--t-end", "0.5", "--out", out.string()},
                                  err, {"FLEXKANE_CACHE_DIR=" + cache.string()});
  // The generator writes the source (`flexkane generate ... --out BUILD`), the compiler
  // kernel.so (the --version calls before them do not count).
  const std::string mark = child == "generator" ? " --out " : "/kernel.so ";
  long group = 0;
  const bool seen = wait_until(
      [&] {
        for (const auto& [kid, command] : children_of(pid))
          if (command.find(mark) != std::string::npos) group = kid;
        return group != 0;
      },
      120s);
  ASSERT_TRUE(seen) << "no " << child << " started: " << read_text(err);
  ::kill(pid, signal);
  EXPECT_EQ(wait_exit(pid), 128 + signal) << read_text(err);
  EXPECT_TRUE(wait_until([&] { return ::kill(static_cast<pid_t>(-group), 0) != 0 && errno == ESRCH; }, 3s))
      << "the " << child << "'s process group outlived flexkane";
  EXPECT_NE(read_text(err).find("interrupted by"), std::string::npos) << read_text(err);
  EXPECT_TRUE(names_in(cache).empty()) << "left in the cache: " << testing::PrintToString(names_in(cache));
  EXPECT_FALSE(fs::exists(out));
}

TEST(Interrupts, SigtermDuringFirstUseCompileLeavesNoCompilerAndNoBuildDirectory) {
  expect_build_interrupted("compiler", SIGTERM, "7");
}

TEST(Interrupts, SigintDuringGenerationLeavesNoGeneratorAndNoBuildDirectory) {
  expect_build_interrupted("generator", SIGINT, "8");
}

// The batch subcommands: exit 143 without their output (stability, bench, paper: issue 30 item 8,
// an interrupted paper left about 100 partial files; it is written whole or not at all).
void expect_batch_interrupted(std::vector<std::string> args, const std::string& name, bool output_may_exist) {
  const fs::path out = scratch(name), err = scratch(name + ".err");
  args.insert(args.end(), {"--out", out.string()});
  const pid_t pid = start_process(kExe, args, err);
  std::this_thread::sleep_for(1500ms);
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 143) << read_text(err);
  if (!output_may_exist) {
    EXPECT_FALSE(fs::exists(out)) << testing::PrintToString(names_in(out));
  }
  EXPECT_TRUE(temporary_files(out.parent_path()).empty())
      << testing::PrintToString(temporary_files(out.parent_path()));
}

TEST(Interrupts, StabilityStopsOnSigterm) {
  // FE cells (64 of 10 s each): minutes, where the modal default grid ends within the delay.
  expect_batch_interrupted(
      {"stability", "--load", "torque", "--method", "fe", "--grid", "8", "--threads", "2", "--quiet"},
      "stability", false);
}

TEST(Interrupts, BenchStopsOnSigterm) {
  expect_batch_interrupted({"bench", "runs", "--scenes", kScenes, "--repeat", "5"}, "bench", false);
}

TEST(Interrupts, PaperStopsOnSigterm) {
  expect_batch_interrupted({"paper", "--scenes", kScenes, "--quick", "--quiet"}, "paper", false);
}

}  // namespace
