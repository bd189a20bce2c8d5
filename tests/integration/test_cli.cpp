// The command-line contract (docs/spec.md "Command line and files"): outputs, exit statuses,
// messages for bad input, on-demand kernels (also two first uses at once).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_process.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kExe = FLEXKANE_EXE;
const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-cli-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

// Starts flexkane with argv (no shell), stderr to a file; returns the pid.
pid_t start(const std::vector<std::string>& args, const fs::path& err, const std::vector<std::string>& extra_env = {}) {
  return flexkane::test::start_process(kExe, args, err, extra_env);
}

int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run(const std::vector<std::string>& args, std::string* err_text = nullptr, const std::vector<std::string>& env = {}) {
  const fs::path err = scratch("stderr-" + std::to_string(std::hash<std::string>{}(args.empty() ? "" : args.back())));
  const int rc = wait_for(start(args, err, env));
  if (err_text) {
    std::ifstream f(err);
    std::ostringstream o;
    o << f.rdbuf();
    *err_text = o.str();
  }
  return rc;
}

std::string read(const fs::path& p) { return flexkane::test::read_text(p); }

TEST(Cli, SimulateWritesHistoryAndSummary) {
  const fs::path out = scratch("p2");
  ASSERT_EQ(run({"simulate", kScenes + "problem2.toml", "--t-end", "1", "--out", out.string(), "--quiet"}), 0);
  const std::string csv = read(out / "history.csv");
  EXPECT_EQ(csv.rfind("t,x_left,y_left,theta,tip_lateral,tip_axial", 0), 0u);
  const auto j = nlohmann::json::parse(read(out / "summary.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_DOUBLE_EQ(j["t_reached"].get<double>(), 1.0);
  for (const char* k : {"steps", "rhs_evals", "wall_s", "method", "stretch_modes", "bending_modes"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["method"], "present");
  EXPECT_EQ(j["kernel"], "shipped");
  // 1 s sampled every 0.01 s: 101 rows and the header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 102);
}

// --modes auto --tol X also chooses the stretch treatment and the stepper and says why
// (issue 12; docs/stepper_choice.md); --stepper and --stretch-treatment override the choice. Its
// estimate is --method auto's (docs/stepper_choice.md "--modes auto against the estimated-error
// reference"): every set of the scene's method measured against the nonlinear reference, whose own
// estimated error is added.
TEST(Cli, ModesAutoChoosesTheStretchTreatmentAndTheStepper) {
  const fs::path out = scratch("auto");
  // nonlinear: present's own floor on Problem 2 is above a metre (docs/stepper_choice.md).
  ASSERT_EQ(run({"simulate", kScenes + "problem2.toml", "--t-end", "3", "--method", "nonlinear", "--modes",
                 "auto", "--tol", "1e-2", "--out", out.string(), "--quiet"}),
            0);
  const auto j = nlohmann::json::parse(read(out / "summary.json"));
  const auto& m = j["mode_selection"];
  for (const char* key : {"stretch_treatment", "stepper", "reference", "candidates", "chosen", "within_tol",
                          "comparisons", "trials", "why", "cpu_s", "converged"})
    ASSERT_TRUE(m.contains(key)) << key << ": " << m.dump();
  EXPECT_EQ(j["stretch_treatment"], m["stretch_treatment"]["chosen"]);
  EXPECT_EQ(j["stepper"], m["stepper"]["chosen"]);
  EXPECT_EQ(j["method"], "nonlinear");
  EXPECT_EQ(j["stretch_modes"], m["chosen"]["stretch"]);
  EXPECT_EQ(j["bending_modes"], m["chosen"]["bending"]);
  EXPECT_EQ(m["stretch"], m["chosen"]["stretch"]);
  EXPECT_FALSE(m["stepper"]["why"].get<std::string>().empty());
  EXPECT_FALSE(m["stretch_treatment"]["why"].get<std::string>().empty());
  // The reference is estimated, and every candidate is the scene's method with the reference's
  // error added to its difference from it.
  const double reference_error = m["reference"]["error_estimate_m"].get<double>();
  EXPECT_TRUE(m["reference"]["checked"].get<bool>()) << m["reference"].dump();
  EXPECT_EQ(m["reference"]["method"], "nonlinear");
  EXPECT_GT(reference_error, 0);
  double cheapest = INFINITY;
  for (const auto& c : m["candidates"]) {
    EXPECT_EQ(c["method"], "nonlinear") << c.dump();
    if (!c.contains("error_estimate_m")) continue;
    EXPECT_NEAR(c["error_estimate_m"].get<double>(),
                c["reference_difference_m"].get<double>() + reference_error, 1e-12);
    if (c["within_tol"].get<bool>()) cheapest = std::min(cheapest, c["cpu_s"].get<double>());
  }
  ASSERT_EQ(m["within_tol"], m["chosen"]["within_tol"]);
  ASSERT_TRUE(m["within_tol"].get<bool>()) << m.dump();
  EXPECT_EQ(m["converged"], m["within_tol"]);
  EXPECT_LE(m["chosen"]["error_estimate_m"].get<double>(), 1e-2);
  // The cheapest within the tolerance, and the command's run is its run (not made twice).
  EXPECT_EQ(m["chosen"]["cpu_s"].get<double>(), cheapest);
  EXPECT_EQ(j["cpu_s"], m["chosen"]["cpu_s"]);
  EXPECT_GE(m["cpu_s"].get<double>(), m["reference"]["cpu_s"].get<double>());
  // generalized-alpha at a fixed step runs the dynamic set (docs/stepper_choice.md "generalized-alpha
  // under auto").
  if (m["stepper"]["chosen"] == "generalized-alpha") {
    EXPECT_EQ(m["stretch_treatment"]["chosen"], "dynamic");
    const auto& f = m["fixed_step"];
    EXPECT_EQ(j["generalized_alpha"]["step"], f["step_s"]);
    EXPECT_EQ(m["stepper"]["step_s"], f["step_s"]);
    EXPECT_EQ(m["chosen"]["step_s"], f["step_s"]);
    EXPECT_EQ(f["error_estimate_m"], m["chosen"]["error_estimate_m"]);
  }
  // A given stepper: no generalized-alpha, and the condensed run of the chosen set is compared with
  // its dynamic one, within what the set's estimate leaves of the tolerance.
  const fs::path condensed = scratch("auto-condensed");
  ASSERT_EQ(
      run({"simulate", kScenes + "problem1_case2.toml", "--t-end", "3", "--method", "nonlinear", "--modes",
           "auto", "--tol", "3e-3", "--stepper", "rkck", "--out", condensed.string(), "--quiet"}),
      0);
  const auto q = nlohmann::json::parse(read(condensed / "summary.json"));
  const auto& qm = q["mode_selection"];
  EXPECT_EQ(q["stepper"], "rkck");
  EXPECT_EQ(qm["stepper"]["why"], "given by --stepper");
  for (const auto& c : qm["candidates"]) EXPECT_EQ(c["stepper"], "rkck") << c.dump();
  ASSERT_TRUE(qm["within_tol"].get<bool>()) << qm.dump();
  if (q["stretch_modes"].get<int>() == 0) {
    EXPECT_EQ(qm["stretch_treatment"]["why"], "the set has no stretch modes");  // measured: 0x2
  } else {
    ASSERT_TRUE(qm["stretch_treatment"].contains("max_difference_m")) << qm.dump();
    // The candidate's estimate (condensed_from's where the condensed run replaced it).
    const auto& candidate =
        qm["chosen"].contains("condensed_from") ? qm["chosen"]["condensed_from"] : qm["chosen"];
    const double budget = 3e-3 - candidate["error_estimate_m"].get<double>();
    EXPECT_EQ(qm["stretch_treatment"]["chosen"],
              qm["stretch_treatment"]["max_difference_m"].get<double>() <= budget &&
                      qm["stretch_treatment"]["cpu_s_quasi_static"].get<double>() <
                          qm["stretch_treatment"]["cpu_s_dynamic"].get<double>()
                  ? "quasi-static"
                  : "dynamic");
    EXPECT_EQ(q["stretch_treatment"], qm["stretch_treatment"]["chosen"]);
  }
  const fs::path given = scratch("auto-given");
  ASSERT_EQ(run({"simulate", kScenes + "problem1_case2.toml", "--t-end", "1", "--modes", "auto", "--tol", "1e-3",
                 "--stepper", "rkf45", "--stretch-treatment", "dynamic", "--out", given.string(), "--quiet"}),
            0);
  const auto g = nlohmann::json::parse(read(given / "summary.json"));
  EXPECT_EQ(g["stepper"], "rkf45");
  EXPECT_EQ(g["stretch_treatment"], "dynamic");
  EXPECT_EQ(g["mode_selection"]["stepper"]["why"], "given by --stepper");
}

// --method auto --tol X (issue 25 part 5; docs/stepper_choice.md "--method auto"): the cheapest
// candidate within X of the richer nonlinear reference, and summary.json says what and why.
TEST(Cli, MethodAutoChoosesTheCheapestModelWithinTheTolerance) {
  const fs::path out = scratch("method-auto");
  ASSERT_EQ(run({"simulate", kScenes + "problem2.toml", "--t-end", "1", "--method", "auto", "--tol", "0.01", "--out",
                 out.string(), "--quiet"}),
            0);
  const auto j = nlohmann::json::parse(read(out / "summary.json"));
  const auto& m = j["method_selection"];
  ASSERT_TRUE(m.contains("chosen") && m.contains("candidates") && m.contains("reference")) << m.dump();
  EXPECT_EQ(j["method"], m["chosen"]["method"]);
  EXPECT_EQ(j["stretch_modes"], m["chosen"]["stretch"]);
  EXPECT_EQ(j["bending_modes"], m["chosen"]["bending"]);
  EXPECT_EQ(j["stretch_treatment"], m["chosen"]["stretch_treatment"]);
  EXPECT_FALSE(m["why"].get<std::string>().empty());
  // Every method was a candidate, and the chosen one is the cheapest of those within the tolerance.
  std::set<std::string> methods;
  double cheapest = INFINITY;
  for (const auto& c : m["candidates"]) {
    methods.insert(c["method"].get<std::string>());
    if (c.value("within_tol", false)) cheapest = std::min(cheapest, c["cpu_s"].get<double>());
  }
  EXPECT_EQ(methods, (std::set<std::string>{"present", "present-sym", "consistent", "nonlinear"}));
  // Every candidate ran at generalized-alpha's fixed step (the scene takes it, nothing is given), and
  // its estimate is its difference from the reference plus the reference's own error
  // (docs/stepper_choice.md "--method auto").
  const double reference_error = m["reference"]["error_estimate_m"].get<double>();
  EXPECT_TRUE(m["reference"]["checked"].get<bool>()) << m["reference"].dump();
  EXPECT_GT(reference_error, 0);
  double candidates_cpu = 0;
  for (const auto& c : m["candidates"]) {
    candidates_cpu += c["cpu_s"].get<double>();
    EXPECT_EQ(c["stepper"], "generalized-alpha") << c.dump();
    EXPECT_GT(c["step_s"].get<double>(), 0) << c.dump();
    if (c.contains("error_estimate_m"))
      EXPECT_NEAR(c["error_estimate_m"].get<double>(),
                  c["reference_difference_m"].get<double>() + reference_error, 1e-12);
    else
      EXPECT_TRUE(c.contains("note")) << c.dump();
  }
  // The choice's own cost is every run it made: at least its candidates' runs and the reference's;
  // the command's run is the chosen candidate's, not made again.
  EXPECT_GE(m["cpu_s"].get<double>(), candidates_cpu + m["reference"]["cpu_s"].get<double>() - 1e-3);
  EXPECT_EQ(j["cpu_s"], m["chosen"]["cpu_s"]);
  if (m["chosen"]["stepper"] == "generalized-alpha") {
    EXPECT_EQ(j["generalized_alpha"]["step"], m["chosen"]["step_s"]);
    EXPECT_EQ(m["stepper"]["step_s"], m["chosen"]["step_s"]);
  }
  EXPECT_EQ(j["stepper"], m["chosen"]["stepper"]);
  EXPECT_EQ(m["stepper"]["chosen"], m["chosen"]["stepper"]);
  ASSERT_TRUE(m["chosen"]["within_tol"].get<bool>()) << m.dump();
  EXPECT_LE(m["chosen"]["error_estimate_m"].get<double>(), 0.01);
  bool found = false;
  for (const auto& c : m["candidates"])
    if (c["method"] == m["chosen"]["method"] && c["set"] == std::to_string(m["chosen"]["stretch"].get<int>()) + "x" +
                                                                std::to_string(m["chosen"]["bending"].get<int>()) &&
        c["stretch_treatment"] == m["chosen"]["stretch_treatment"] && c["stepper"] == m["chosen"]["stepper"])
      found = found || c["cpu_s"].get<double>() == cheapest;
  EXPECT_TRUE(found) << m.dump();
  // What --method auto chooses itself cannot also be given.
  EXPECT_EQ(run({"simulate", kScenes + "problem2.toml", "--method", "auto", "--modes", "auto", "--out",
                 scratch("method-auto-bad").string(), "--quiet"}),
            2);
  EXPECT_EQ(run({"simulate", kScenes + "problem2.toml", "--method", "auto", "--bending", "3", "--out",
                 scratch("method-auto-bad2").string(), "--quiet"}),
            2);
}

TEST(Cli, BadSceneExitsWithTwoAndWritesNothing) {
  const fs::path dir = scratch("bad");
  fs::create_directories(dir);
  const fs::path scene = dir / "bad.toml";
  std::string text = read(kScenes + "problem2.toml");
  text.replace(text.find("interval = 0.01"), 15, "intervall = 0.01");
  std::ofstream(scene) << text;
  const fs::path out = dir / "out";
  std::string err;
  EXPECT_EQ(run({"simulate", scene.string(), "--out", out.string()}, &err), 2);
  EXPECT_NE(err.find(scene.string()), std::string::npos) << err;
  EXPECT_NE(err.find("output.intervall: unknown key"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  // A non-physical override is bad input too.
  EXPECT_EQ(run({"simulate", kScenes + "problem2.toml", "--bending", "0", "--out", out.string()}, &err), 2);
  EXPECT_NE(err.find("--bending: expected 1..40"), std::string::npos) << err;  // the flag, not the scene line
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run({"simulate", (dir / "missing.toml").string(), "--out", out.string()}, &err), 2);
  EXPECT_NE(err.find("missing.toml"), std::string::npos) << err;
  EXPECT_EQ(run({"simulate"}, &err), 2);
}

// Paper Fig. 3: the classical method diverges in Problem 1 case 1. The run fails (exit 1),
// keeps the history up to the failure and says why and when.
TEST(Cli, FailedIntegrationExitsWithOneAndKeepsTheHistory) {
  const fs::path out = scratch("classical");
  std::string err;
  EXPECT_EQ(run({"simulate", kScenes + "problem1_case1.toml", "--method", "classical", "--out", out.string()}, &err), 1) << err;
  const auto j = nlohmann::json::parse(read(out / "summary.json"));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_TRUE(j.contains("reason"));
  EXPECT_NE(j["reason"].get<std::string>().find(" at t = "), std::string::npos);
  const double t = j["t_reached"];
  EXPECT_GT(t, 1.0);
  EXPECT_LT(t, 15.0);
  const std::string csv = read(out / "history.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 100);
}

// A mode set that is not shipped is generated, compiled and cached on first use; two
// processes needing it at once both succeed with the same results.
TEST(Cli, OnDemandKernelTwoConcurrentFirstUses) {
  const fs::path cache = scratch("cache");
  const fs::path a = scratch("ondemand-a"), b = scratch("ondemand-b");
  const std::vector<std::string> env{"FLEXKANE_CACHE_DIR=" + cache.string()};
  const std::vector<std::string> common{"simulate", kScenes + "problem2.toml", "--stretch", "1", "--bending", "3",
                                        "--t-end", "2", "--quiet", "--out"};
  auto args = [&](const fs::path& out) {
    auto v = common;
    v.push_back(out.string());
    return v;
  };
  const fs::path err_a = scratch("err-a"), err_b = scratch("err-b");
  const pid_t pa = start(args(a), err_a, env), pb = start(args(b), err_b, env);
  EXPECT_EQ(wait_for(pa), 0) << read(err_a);
  EXPECT_EQ(wait_for(pb), 0) << read(err_b);
  EXPECT_EQ(read(a / "history.csv"), read(b / "history.csv"));
  const auto ja = nlohmann::json::parse(read(a / "summary.json"));
  EXPECT_EQ(ja["kernel"], "on-demand");
  // An on-demand set with end loads only carries all three end-load terms (kernel_cache.cpp's
  // on_demand_model), so that one compile serves every combination of them.
  EXPECT_EQ(ja["model"], "present_1x3");
  // One complete cache entry, no build directories left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("present_1x3-", 0) == 0) {
      ++entries;
      EXPECT_TRUE(fs::exists(e.path() / "kernel.so"));
      EXPECT_TRUE(fs::exists(e.path() / "key.txt"));
    }
    EXPECT_NE(name.rfind(".build-", 0), 0u) << name;
  }
  EXPECT_EQ(entries, 1);
  // A third run loads from the cache.
  const fs::path c = scratch("ondemand-c");
  EXPECT_EQ(run(args(c), nullptr, env), 0);
  EXPECT_EQ(read(a / "history.csv"), read(c / "history.csv"));
  // Problem 1 (the torque alone) runs on the same set: no second entry, no second compile.
  const fs::path d = scratch("ondemand-d");
  std::string err_d;
  EXPECT_EQ(run({"simulate", kScenes + "problem1_case2.toml", "--stretch", "1", "--bending", "3", "--t-end",
                 "0.5", "--out", d.string()},
                &err_d, env),
            0)
      << err_d;
  EXPECT_EQ(err_d.find("generating and compiling"), std::string::npos) << err_d;
  EXPECT_EQ(nlohmann::json::parse(read(d / "summary.json"))["model"], "present_1x3");
  int entries_after = 0;
  for (const auto& e : fs::directory_iterator(cache))
    entries_after += e.path().filename().string().rfind("present_1x3", 0) == 0;
  EXPECT_EQ(entries_after, 1);
}

// A missing compiler gives a clear error that names it (and no output).
TEST(Cli, MissingCompilerIsAClearError) {
  const fs::path cache = scratch("cache-nocc"), out = scratch("nocc");
  std::string err;
  const int rc = run({"simulate", kScenes + "problem2.toml", "--stretch", "1", "--bending", "6", "--out", out.string()}, &err,
                     {"FLEXKANE_CACHE_DIR=" + cache.string(), "CXX=/nonexistent/c++"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("/nonexistent/c++"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

// `flexkane bench accuracy --quick` (issue 25 Targets; docs/fastest.md): fastest.md with the tip
// and the left-end path tables at 10 % .. 0.1 % of the reference's peak tip deflection (modal
// against FE, ratio, target), and the charts with the modal front beside the FE's.
TEST(Cli, BenchAccuracyQuickWritesBothTablesAndTheFronts) {
  const fs::path out = scratch("bench-accuracy");
  ASSERT_EQ(run({"bench", "accuracy", "--scene", kScenes + "problem2.toml", "--quick", "--quiet", "--out", out.string()}), 0);
  const std::string md = read(out / "fastest.md");
  EXPECT_NE(md.find("Tip deflection"), std::string::npos) << md;
  EXPECT_NE(md.find("Left-end path"), std::string::npos) << md;
  const auto occurrences = [&md](const std::string& s) {
    int n = 0;
    for (std::size_t at = md.find(s); at != std::string::npos; at = md.find(s, at + 1)) ++n;
    return n;
  };
  for (const char* level : {"| 10 % (", "| 3 % (", "| 1 % (", "| 0.3 % (", "| 0.1 % ("})
    EXPECT_EQ(occurrences(level), 2) << level << "\n" << md;  // a row in each table
  EXPECT_NE(md.find("modal <= FE/3"), std::string::npos) << md;
  for (const char* f : {"work_precision.png", "work_precision_path.png", "front_modal.csv", "front_modal_path.csv",
                        "front_fe.csv", "front_fe_path.csv", "work_precision.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The modal front is the Pareto front of every modal run: its first point is the cheapest
  // modal run that reached the end.
  const std::string front = read(out / "front_modal.csv");
  EXPECT_EQ(front.rfind("cpu_s,error_tip,setting\n", 0), 0u) << front;
  EXPECT_GT(std::count(front.begin(), front.end(), '\n'), 1);
}
