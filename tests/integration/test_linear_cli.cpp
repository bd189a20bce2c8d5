// `flexkane linearize` and `flexkane campbell` (issue 26, docs/linear.md): what they write, and
// bad input refused with exit 2, the flag named and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"

namespace {

namespace fs = std::filesystem;
using flexkane::test::read_text;
using flexkane::test::run_process;

const std::string kExe = FLEXKANE_EXE;
const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes";

struct Work {
  fs::path dir;
  Work() {
    dir = fs::temp_directory_path() / ("flexkane-linear-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Work() { fs::remove_all(dir); }
  int run(const std::vector<std::string>& args, std::string* err) {
    return run_process(kExe, args, err, dir / "stderr.txt",
                       {"FLEXKANE_CACHE_DIR=" + std::string(FLEXKANE_BINARY_DIR) + "/kernel-cache"});
  }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

const char* kSpinScene = R"([beam]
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

TEST(LinearCli, LinearizeWritesTheModelAtATime) {
  Work w;
  std::string err;
  const fs::path out = w.dir / "lin";
  ASSERT_EQ(w.run({"linearize", kScenes + "/problem1_case1.toml", "--at", "2", "--out", out.string()}, &err),
            0)
      << err;
  for (const char* f : {"linear_model.json", "A.csv", "B.csv", "C.csv", "D.csv", "linear_model.npz",
                        "modes.csv", "mode_shapes.csv", "mode_shapes.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto j = nlohmann::json::parse(read_text(out / "linear_model.json"));
  EXPECT_EQ(j["operating_point"]["kind"], "at_time");
  EXPECT_EQ(j["operating_point"]["t"], 2.0);
  EXPECT_EQ(j["states"].size(), 16u);  // [q, u] of 2x3
  EXPECT_EQ(j["inputs"][0]["name"], "torque");
  EXPECT_EQ(j["inputs"][0]["unit"], "N m");
  EXPECT_EQ(j["outputs"].size(), 6u);
  // numpy reads the .npz (when numpy is there: Debian's python3-numpy).
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") == 0) {
    const std::string check = "/usr/bin/python3 -c \"import numpy as np; d = np.load('" +
                              (out / "linear_model.npz").string() + "'); a = np.loadtxt('" +
                              (out / "A.csv").string() +
                              "', delimiter=','); assert d['A'].shape == (16, 16) and (d['A'] == a).all(); "
                              "assert d['B'].shape == (16, 1) and list(d['state_names'])[0] == 'q1_1'; "
                              "assert d['eigenvalues'].dtype == np.complex128\"";
    EXPECT_EQ(std::system(check.c_str()), 0) << check;
  }
}

TEST(LinearCli, TheFeLinearModelAtATime) {
  Work w;
  std::string err;
  const fs::path out = w.dir / "fe";
  ASSERT_EQ(w.run({"linearize", kScenes + "/problem1_case1.toml", "--method", "fe", "--elements", "4", "--at", "1",
                   "--out", out.string()},
                  &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(read_text(out / "linear_model.json"));
  EXPECT_EQ(j["method"], "fe");
  EXPECT_EQ(j["elements"], 4);
  EXPECT_EQ(j["states"].size(), 40u);  // [q~, q~'] of 5 nodes, all free in free flight
  EXPECT_EQ(j["states"][0]["name"], "x_0");
  EXPECT_NE(j["frame"].get<std::string>().find("turning at"), std::string::npos);
  EXPECT_EQ(j["operating_point"]["outputs"].size(), 6u);
  EXPECT_EQ(j["modes"][0]["kind"], "rigid");
  EXPECT_NE(read_text(out / "modes.csv").find("\nfe,1,chordwise,1,"), std::string::npos);
}

TEST(LinearCli, SteadySpinWithTheFe) {
  Work w;
  std::string err;
  const fs::path scene = w.write("spin.toml", kSpinScene), out = w.dir / "steady";
  ASSERT_EQ(w.run({"linearize", scene.string(), "--steady", "--elements", "8", "--out", out.string()}, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(read_text(out / "linear_model.json"));
  EXPECT_EQ(j["operating_point"]["kind"], "steady_prescribed");
  EXPECT_LT(j["operating_point"]["residual_N"].get<double>(), 1e-6);
  ASSERT_EQ(j["fe"].size(), 1u);
  const double modal = j["modes"][0]["frequency_rad_s"], fe = j["fe"][0]["modes"][0]["frequency_rad_s"];
  EXPECT_NEAR(fe / modal, 1, 2e-3) << "the FE about the same spinning beam";
}

TEST(LinearCli, CampbellWritesLongFormAndCrossings) {
  Work w;
  std::string err;
  const fs::path scene = w.write("spin.toml", kSpinScene), out = w.dir / "campbell";
  ASSERT_EQ(w.run({"campbell", scene.string(), "--omega", "0:8:9", "--methods", "present,classical,fe",
                   "--elements", "8", "--out", out.string()},
                  &err),
            0)
      << err;
  const std::string csv = read_text(out / "campbell.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "method,omega,mode,frequency,kind,order");
  EXPECT_NE(csv.find("\nclassical,8,1,NaN,chordwise,1\n"), std::string::npos)
      << "classical's lost mode past omega_1";
  EXPECT_NE(csv.find("\nfe,0,1,"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text(out / "campbell.json"));
  EXPECT_TRUE(j["lowest_chordwise_lost_at"]["classical"].is_number());
  EXPECT_TRUE(j["lowest_chordwise_lost_at"]["present"].is_null());
  EXPECT_FALSE(j["crossings"].empty());
  EXPECT_TRUE(fs::exists(out / "campbell.gp"));
}

// The report's Campbell diagram (runtime/paper/sections/linear_models.cpp): Problem 1 on 26
// rates up to 2 omega_1. At some rates the stretched equilibrium's residual stops at its
// rounding floor above 1e-11 of the scale (the axial stiffness's cancelling terms); Newton's
// negligible correction ends it there instead of failing the whole diagram.
TEST(LinearCli, CampbellOfTheReportsGrid) {
  Work w;
  std::string err;
  const fs::path out = w.dir / "campbell_problem1";
  EXPECT_EQ(w.run({"campbell", kScenes + "/problem1_case1.toml", "--omega", "0:7.595462:26", "--methods",
                   "present,classical,nonlinear", "--out", out.string()},
                  &err),
            0)
      << err;
  EXPECT_TRUE(fs::exists(out / "campbell.csv"));
}

// Each bad input: exit 2, the flag (or key) in the message, the output directory not made.
TEST(LinearCli, BadInputIsRefusedAndNothingWritten) {
  Work w;
  const fs::path spin = w.write("spin.toml", kSpinScene);
  std::string torqued = kSpinScene;
  torqued.replace(torqued.find("[motion]"), std::string::npos,
                  "[loads.torque]\ntype = \"torque\"\nat = 0.0\nhistory = \"constant\"\nvalue = "
                  "5.0\n[output]\nt_end = 2.0\n");
  const fs::path free_torqued = w.write("torqued.toml", torqued);
  const std::string p1 = kScenes + "/problem1_case1.toml";
  struct Case {
    std::vector<std::string> args;
    std::string named;
  };
  const std::vector<Case> cases = {
      {{"linearize", p1, "--at", "16"}, "--at"},
      {{"linearize", p1, "--at", "-1"}, "--at"},
      {{"linearize", p1, "--at", "x"}, "--at"},
      {{"linearize", p1, "--at", "2", "--steady"}, "--at"},
      {{"linearize", free_torqued.string(), "--steady"}, "--steady"},
      {{"linearize", p1, "--method", "bogus"}, "--method"},
      {{"campbell", spin.string(), "--omega", "5:1:10"}, "--omega"},
      {{"campbell", spin.string(), "--omega", "0:1:0"}, "--omega"},
      {{"campbell", spin.string(), "--omega", "0:1"}, "--omega"},
      {{"campbell", spin.string(), "--omega", "a:b:c"}, "--omega"},
      {{"campbell", spin.string(), "--omega", "0:1:3", "--methods", "present,bogus"}, "--methods"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    const fs::path out = w.dir / "never";
    args.insert(args.end(), {"--out", out.string()});
    std::string err;
    EXPECT_EQ(w.run(args, &err), 2) << c.args[0] << " " << c.args.back() << ": " << err;
    EXPECT_NE(err.find(c.named), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out)) << "nothing written: " << err;
  }
}

}  // namespace
