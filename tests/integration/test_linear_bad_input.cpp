// Bad values of every flag of `flexkane linearize` and `flexkane campbell` (issue 26 "Bad input
// gets a clear error with exit 2 and nothing written"; the developers' guide): each refused with
// exit 2 through the one exit-code mapping (runtime/cli/exit_status.hpp), a message that names
// the flag and says what was expected, and the output directory never made.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_process.hpp"

namespace {

namespace fs = std::filesystem;
using flexkane::test::run_process;

const std::string kExe = FLEXKANE_EXE;
const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes";

const char* kSpin = R"([beam]
rho = 1.2
E = 70.0e9
S = 4.0e-4
I = 2.0e-7
L = 10.0
[model]
method = "present"
stretch = 2
bending = 3
[motion]
type = "prescribed"
hub_radius = 1.0
[motion.angular_velocity]
history = "constant"
value = 3.0
[output]
t_end = 2.0
)";

struct Case {
  std::vector<std::string> args;
  std::string named;     // the flag the message names
  std::string expected;  // a piece of what it says was expected
};

class Sweep : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("flexkane-linear-bad-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
  void expect_refused(const Case& c) {
    std::vector<std::string> args = c.args;
    const fs::path out = dir / "never";
    args.insert(args.end(), {"--out", out.string()});
    std::string err;
    std::string line;
    for (const std::string& a : c.args) line += " '" + a + "'";
    const int rc = run_process(kExe, args, &err, dir / "stderr.txt",
                               {"FLEXKANE_CACHE_DIR=" + std::string(FLEXKANE_BINARY_DIR) + "/kernel-cache"});
    EXPECT_EQ(rc, 2) << line << ": " << err;
    EXPECT_NE(err.find(c.named), std::string::npos)
        << line << ": the message names " << c.named << ": " << err;
    EXPECT_NE(err.find(c.expected), std::string::npos) << line << ": says '" << c.expected << "': " << err;
    EXPECT_FALSE(fs::exists(out)) << line << ": nothing written";
  }
};

TEST_F(Sweep, LinearizeFlags) {
  const std::string p1 = kScenes + "/problem1_case1.toml";
  const std::string spin = write("spin.toml", kSpin).string();
  std::string n1 = kSpin;
  n1 +=
      "[loads.push]\ntype = \"force\"\nat = 10.0\ndirection = \"n1\"\nhistory = \"constant\"\nvalue = 5.0\n";
  const std::string pushed = write("pushed.toml", n1).string();
  std::string g = kSpin;
  g += "[gravity]\ng = [0.0, -9.81]\n";
  const std::string heavy = write("heavy.toml", g).string();
  std::string torqued = kSpin;
  torqued.replace(torqued.find("[motion]"), std::string::npos,
                  "[loads.torque]\ntype = \"torque\"\nat = 0.0\nhistory = \"constant\"\nvalue = "
                  "5.0\n[output]\nt_end = 2.0\n");
  const std::string free_torqued = write("torqued.toml", torqued).string();
  const std::vector<Case> cases = {
      // --at: not a number, not finite, outside the run, past the run's failure, with --steady.
      {{"linearize", p1, "--at", "nan"}, "--at", "expected a time of the scene's run"},
      {{"linearize", p1, "--at", "inf"}, "--at", "expected a time of the scene's run"},
      {{"linearize", p1, "--at", "-inf"}, "--at", "expected a time"},
      {{"linearize", p1, "--at", "-1"}, "--at", "in [0, 15] s"},
      {{"linearize", p1, "--at", "16"}, "--at", "in [0, 15] s"},
      {{"linearize", p1, "--at", "15.0000001"}, "--at", "in [0, 15] s"},
      {{"linearize", p1, "--at", "1e308"}, "--at", "in [0, 15] s"},
      {{"linearize", p1, "--at", "1e400"}, "--at", "expected a finite number"},
      {{"linearize", p1, "--at", ""}, "--at", "expected a number"},
      {{"linearize", p1, "--at", "x"}, "--at", "expected a number"},
      {{"linearize", p1, "--at", "2s"}, "--at", "expected a number"},
      {{"linearize", p1, "--at", "1 2"}, "--at", "expected a number"},
      {{"linearize", p1, "--at", "5", "--method", "classical"}, "--at", "the run fails before T = 5 s"},
      {{"linearize", p1, "--at", "16", "--method", "fe", "--elements", "4"}, "--at", "in [0, 15] s"},
      {{"linearize", p1, "--at", "2", "--steady"}, "--at", "cannot go with --steady"},
      // --steady where no steady state exists.
      {{"linearize", free_torqued, "--steady"}, "--steady", "no steady state"},
      {{"linearize", free_torqued, "--steady", "--method", "fe", "--elements", "4"},
       "--steady",
       "no steady state"},
      {{"linearize", pushed, "--steady"}, "--steady", "expected loads along a1, a2 or torques"},
      {{"linearize", pushed, "--steady", "--method", "fe", "--elements", "4"},
       "--steady",
       "expected loads along a1"},
      {{"linearize", heavy, "--steady"}, "--steady", "gravity"},
      // --method, --stretch, --bending, --elements.
      {{"linearize", p1, "--method", "bogus"}, "--method", "expected present"},
      {{"linearize", p1, "--method", ""}, "--method", "expected present"},
      {{"linearize", p1, "--method", "FE"}, "--method", "expected present"},
      {{"linearize", p1, "--method", "fe,present"}, "--method", "expected present"},
      {{"linearize", p1, "--stretch", "-1"}, "--stretch", "expected 0..40"},
      {{"linearize", p1, "--stretch", "100000"}, "--stretch", "expected 0..40"},
      {{"linearize", p1, "--stretch", "1.5"}, "--stretch", "expected a whole number"},
      {{"linearize", p1, "--stretch", "x"}, "--stretch", "expected a whole number"},
      {{"linearize", p1, "--bending", "0"}, "--bending", "expected 1..40"},
      {{"linearize", p1, "--bending", ""}, "--bending", "expected a whole number"},
      {{"linearize", p1, "--method", "fe", "--elements", "0"}, "--elements", "expected 1..10000"},
      {{"linearize", p1, "--method", "fe", "--elements", "-1"}, "--elements", "expected 1..10000"},
      {{"linearize", p1, "--method", "fe", "--elements", "10001"}, "--elements", "expected 1..10000"},
      {{"linearize", p1, "--method", "fe", "--elements", "1e3"}, "--elements", "expected a whole number"},
      {{"linearize", p1, "--method", "fe", "--elements", "2.5"}, "--elements", "expected a whole number"},
      {{"linearize", spin, "--steady", "--elements", "x"}, "--elements", "expected a whole number"},
  };
  for (const Case& c : cases) expect_refused(c);
}

TEST_F(Sweep, CampbellFlags) {
  const std::string spin = write("spin.toml", kSpin).string();
  const auto omega = [&](const std::string& o, const std::string& expected) {
    return Case{{"campbell", spin, "--omega", o, "--methods", "present"}, "--omega", expected};
  };
  const auto methods = [&](const std::string& m, const std::string& expected) {
    return Case{{"campbell", spin, "--omega", "0:1:2", "--methods", m}, "--methods", expected};
  };
  const std::vector<Case> cases = {
      omega("8:0:33", "expected A <= B"),
      omega("0:8:0", "expected N >= 1"),
      omega("0:8:-3", "expected A:B:N"),
      omega("0:8:1", "needs A = B"),
      omega("nan:1:3", "finite rates"),
      omega("0:inf:3", "finite rates"),
      omega("0:1e400:3", "expected A:B:N"),
      omega("-1:2:3", "expected rates >= 0"),
      omega("0:8:3.5", "expected A:B:N"),
      omega("0:8:100000", "at most 10000"),
      omega("0:8:", "expected A:B:N"),
      omega("::", "expected A:B:N"),
      omega("", "expected A:B:N"),
      omega("0:8:33:4", "expected A:B:N"),
      omega("0 :8:3", "expected A:B:N"),
      methods("", "expected at least one method"),
      methods(",", "expected a comma-separated list"),
      methods("present,,", "expected a comma-separated list"),
      methods("present,present", "twice"),
      methods("fe,bogus", "got 'bogus'"),
      methods("FE", "got 'FE'"),
      {{"campbell", spin, "--omega", "0:1:2", "--harmonics", "-1"}, "--harmonics", "0..50"},
      {{"campbell", spin, "--omega", "0:1:2", "--harmonics", "51"}, "--harmonics", "0..50"},
      {{"campbell", spin, "--omega", "0:1:2", "--harmonics", "2.5"},
       "--harmonics",
       "expected a whole number"},
      {{"campbell", spin, "--omega", "0:1:2", "--harmonics", ""}, "--harmonics", "expected a whole number"},
      {{"campbell", spin, "--omega", "0:1:2", "--methods", "fe", "--elements", "0"},
       "--elements",
       "expected 1..10000"},
      {{"campbell", spin, "--omega", "0:1:2", "--methods", "fe", "--elements", "x"},
       "--elements",
       "whole number"},
      {{"campbell", spin, "--omega", "0:1:2", "--stretch", "-1"}, "--stretch", "expected 0..40"},
      {{"campbell", spin, "--omega", "0:1:2", "--bending", "0"}, "--bending", "expected 1..40"},
      {{"campbell", spin, "--methods", "present"}, "--omega", "required"},
  };
  for (const Case& c : cases) expect_refused(c);
}

// --out that cannot be a directory: exit 2 naming --out, the file left as it was.
TEST_F(Sweep, OutThatCannotBeWritten) {
  const std::string spin = write("spin.toml", kSpin).string();
  const fs::path file = write("a_file", "keep me");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"linearize", kScenes + "/problem1_case1.toml"},
        std::vector<std::string>{"campbell", spin, "--omega", "0:1:2", "--methods", "present"}}) {
    for (const std::string& out : {file.string(), std::string("/proc/nope/x"), (file / "sub").string()}) {
      std::vector<std::string> a = args;
      a.insert(a.end(), {"--out", out});
      std::string err;
      EXPECT_EQ(run_process(kExe, a, &err, dir / "stderr.txt",
                            {"FLEXKANE_CACHE_DIR=" + std::string(FLEXKANE_BINARY_DIR) + "/kernel-cache"}),
                2)
          << args[0] << " --out " << out << ": " << err;
      EXPECT_NE(err.find("--out"), std::string::npos) << err;
    }
  }
  std::ifstream in(file);
  std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "keep me");
}

}  // namespace
