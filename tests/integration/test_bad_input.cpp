// Bad input, table-driven, against the real `flexkane` binary (issue 13; docs/spec.md "Command
// line and files": bad input exits 2 before any work, names the file:line and key or the flag,
// and writes nothing). Every scene key and every flag is tried with NaN, +inf, -inf, 0, a
// negative number, 1e300, 2^32 + 2, the wrong type and an empty string. A case whose value is
// legitimate for its key (an initial position of 0, a load of -1 N) is skipped with its reason,
// and counted. Each case runs in a fresh working directory with a fresh kernel cache: afterwards
// the directory holds only the scene, the --out directory does not exist and the cache is empty.
//
// The counts (tried, refused, skipped, leaks) are printed at the end; the README quotes them:
//   ctest --test-dir build -R test_bad_input --output-on-failure -V | grep 'bad input:'
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

extern char** environ;
namespace fs = std::filesystem;

namespace {

const std::string kExe = FLEXKANE_EXE;
const std::string kScenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/";

// ------------------------------------------------------------------ running flexkane

struct Outcome {
  int status = -1;  // exit status; -1 for a signal
  std::string err;
  std::vector<std::string> leaks;  // files written that should not have been
};

fs::path scratch_root() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("flexkane-test-bad-input-" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return root;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec))
    out.push_back(it->path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Runs flexkane with args (no shell) in a fresh directory `work`, where `files` are written first
// (name -> content); "{work}" in an argument is replaced by that directory. The cache is
// work/../cache; it must stay empty, and `work` must afterwards hold only `files`.
Outcome run_case(const std::vector<std::string>& args, const std::map<std::string, std::string>& files = {}) {
  static int counter = 0;
  const fs::path base = scratch_root() / std::to_string(counter++);
  const fs::path work = base / "work", cache = base / "cache", err = base / "stderr";
  fs::create_directories(work);
  std::set<std::string> expected;
  for (const auto& [name, text] : files) {
    fs::create_directories((work / name).parent_path());
    std::ofstream(work / name, std::ios::binary) << text;
    for (fs::path q = work / name; q != work; q = q.parent_path()) expected.insert(q.string());
  }
  std::vector<std::string> all{kExe};
  for (std::string a : args) {
    for (std::size_t at; (at = a.find("{work}")) != std::string::npos;) a.replace(at, 6, work.string());
    all.push_back(a);
  }
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("FLEXKANE_CACHE_DIR=", 0) != 0) envs.emplace_back(*e);
  envs.push_back("FLEXKANE_CACHE_DIR=" + cache.string());
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addchdir_np(&fa, work.c_str());
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  Outcome o;
  if (posix_spawn(&pid, kExe.c_str(), &fa, nullptr, argv.data(), envp.data()) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    o.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  o.err = slurp(err);
  for (const auto& f : files_under(work))
    if (!expected.count(f)) o.leaks.push_back(f);
  for (const auto& f : files_under(cache)) o.leaks.push_back(f);
  fs::remove_all(base);
  return o;
}

// ------------------------------------------------------------------ the values tried

struct Value {
  const char* name;
  const char* toml;  // as a scene's value
  const char* flag;  // as a flag's text
};
const Value kValues[] = {
    {"nan", "nan", "nan"},           {"+inf", "inf", "inf"},        {"-inf", "-inf", "-inf"},
    {"0", "0", "0"},                 {"negative", "-1", "-1"},      {"1e300", "1e300", "1e300"},
    {"2^32+2", "4294967298", "4294967298"},
    {"wrong type", "\"text\"", "text"},  // a string where a number is due (a number where a string is)
    {"empty string", "\"\"", ""},
};

struct Counts {
  int tried = 0, refused = 0, skipped = 0, leaks = 0;
  std::vector<std::string> skip_reasons;
};
Counts& counts() {
  static Counts c;
  return c;
}

// ------------------------------------------------------------------ scenes

// A scene as tables of (key, TOML value) in order; rendered to text with its line numbers known.
using Table = std::vector<std::pair<std::string, std::string>>;
using SceneText = std::vector<std::pair<std::string, Table>>;

// t_end is short so that a case that wrongly passes validation still ends quickly.
SceneText modal_scene() {
  return {
      {"beam", {{"rho", "1.2"}, {"E", "7.0e10"}, {"S", "4.0e-4"}, {"I", "2.0e-7"}, {"L", "10.0"}}},
      {"model",
       {{"method", "\"present\""},
        {"stretch", "2"},
        {"bending", "3"},
        {"stretch_treatment", "\"dynamic\""},
        {"mode_family", "\"cantilever\""}}},
      {"loads.torque",
       {{"type", "\"torque\""},
        {"at", "0.0"},
        {"history", "\"smooth-trapezoid\""},
        {"max", "40.0"},
        {"rise", "2.0"},
        {"duration", "5.0"}}},
      {"loads.force",
       {{"type", "\"force\""},
        {"at", "0.0"},
        {"direction", "\"n1\""},
        {"history", "\"scaled\""},
        {"of", "\"torque\""},
        {"factor", "0.1"}}},
      {"initial",
       {{"x", "0.0"}, {"y", "0.0"}, {"theta", "0.5"}, {"vx", "0.0"}, {"vy", "0.0"}, {"omega", "0.0"}}},
      {"integrator",
       {{"stepper", "\"rkf45\""},
        {"rtol", "1e-6"},
        {"atol", "1e-8"},
        {"first_step", "1e-4"},
        {"step_floor", "1e-12"},
        {"step_budget", "100000"},
        {"mass_solve", "\"auto\""},
        {"rcond_floor", "1e-13"},
        {"step", "0"},
        {"rho_infinity", "0.8"}}},
      {"output", {{"t_end", "0.05"}, {"interval", "0.01"}, {"max_samples", "1000"}}},
      {"fe",
       {{"scheme", "\"generalized-alpha\""},
        {"elements", "4"},
        {"rho_infinity", "1.0"},
        {"time_step", "1e-3"},
        {"adaptive", "false"},
        {"newton_tol", "1e-10"},
        {"newton_max_iterations", "25"},
        {"shear_factor", "0.8333"},
        {"poisson", "0.3"}}},
  };
}

void set(SceneText& s, const std::string& table, const std::string& key, const std::string& value) {
  for (auto& [name, t] : s)
    if (name == table) {
      for (auto& kv : t)
        if (kv.first == key) {
          kv.second = value;
          return;
        }
      t.emplace_back(key, value);
      return;
    }
  s.push_back({table, {{key, value}}});
}
void erase(SceneText& s, const std::string& table, const std::string& key) {
  for (auto& [name, t] : s)
    if (name == table) t.erase(std::remove_if(t.begin(), t.end(), [&](const auto& kv) { return kv.first == key; }), t.end());
}
void replace_table(SceneText& s, const std::string& table, const Table& with) {
  for (auto& [name, t] : s)
    if (name == table) {
      t = with;
      return;
    }
  s.push_back({table, with});
}

// The text and the line of each key ("beam.rho" -> 3).
std::string render(const SceneText& s, std::map<std::string, int>* lines = nullptr) {
  std::ostringstream o;
  int line = 1;
  for (const auto& [name, t] : s) {
    o << "[" << name << "]\n";
    ++line;
    for (const auto& [k, v] : t) {
      o << k << " = " << v << "\n";
      if (lines) (*lines)[name + "." + k] = line;
      ++line;
    }
  }
  return o.str();
}

// The variants that hold every scene key somewhere.
std::map<std::string, SceneText> base_scenes() {
  std::map<std::string, SceneText> b;
  b["modal"] = modal_scene();
  SceneText ea = modal_scene();
  replace_table(ea, "beam", {{"rho", "1.0"}, {"EA", "1.0e4"}, {"EI", "500.0"}, {"L", "10.0"}});
  b["beam EA, EI"] = ea;
  SceneText alpha = modal_scene();
  replace_table(alpha, "beam", {{"rho", "1.0"}, {"alpha", "44.72"}, {"EI", "500.0"}, {"L", "10.0"}});
  b["beam alpha, EI"] = alpha;
  SceneText pulse = modal_scene();
  replace_table(pulse, "loads.torque",
                {{"type", "\"torque\""}, {"at_ratio", "0.5"}, {"history", "\"cosine-pulse\""}, {"max", "150.0"}, {"duration", "10.0"}});
  erase(pulse, "loads.force", "at");
  set(pulse, "loads.force", "at_ratio", "0.5");
  erase(pulse, "initial", "theta");
  set(pulse, "initial", "theta_deg", "30.0");
  b["cosine pulse, at_ratio, theta_deg"] = pulse;
  SceneText constant = modal_scene();
  replace_table(constant, "loads.torque",
                {{"type", "\"torque\""}, {"at", "0.0"}, {"history", "\"constant\""}, {"value", "1.0"}, {"start", "0.0"}, {"end", "1.0"}});
  b["constant"] = constant;
  SceneText table = modal_scene();
  replace_table(table, "loads.torque",
                {{"type", "\"torque\""}, {"at", "0.0"}, {"history", "\"table\""}, {"times", "[0.0, 1.0]"}, {"values", "[0.0, 1.0]"}});
  b["table"] = table;
  SceneText spin = modal_scene();
  replace_table(spin, "loads.torque", {{"type", "\"torque\""}, {"at", "0.0"}, {"history", "\"spin-up\""}, {"final", "1.0"}, {"duration", "2.0"}});
  b["spin-up"] = spin;
  SceneText motion = modal_scene();
  erase(motion, "initial", "vx");
  erase(motion, "initial", "vy");
  erase(motion, "initial", "omega");
  erase(motion, "loads.torque", "");
  motion.erase(std::remove_if(motion.begin(), motion.end(), [](const auto& t) { return t.first.rfind("loads", 0) == 0; }),
               motion.end());
  set(motion, "motion", "type", "\"prescribed\"");
  set(motion, "motion", "hub_radius", "0.5");
  replace_table(motion, "motion.angular_velocity", {{"history", "\"spin-up\""}, {"final", "6.0"}, {"duration", "15.0"}});
  b["prescribed angular velocity"] = motion;
  SceneText angle = motion;
  angle.erase(std::remove_if(angle.begin(), angle.end(), [](const auto& t) { return t.first == "motion.angular_velocity"; }),
              angle.end());
  replace_table(angle, "motion.angle", {{"history", "\"smooth-trapezoid\""}, {"max", "1.0"}, {"rise", "1.0"}, {"duration", "3.0"}});
  b["prescribed angle"] = angle;
  // Issue 27's keys: a pinned root with its spring and damper, gravity, a tip body; run by the FE
  // (it needs no kernel set made on demand).
  SceneText pendulum = modal_scene();
  set(pendulum, "model", "method", "\"fe\"");
  replace_table(pendulum, "root", {{"type", "\"pinned\""}, {"stiffness", "1.0"}, {"damping", "0.1"}});
  replace_table(pendulum, "gravity", {{"g", "[0.0, -9.81]"}});
  replace_table(pendulum, "tip", {{"mass", "0.5"}, {"inertia", "0.01"}, {"offset", "0.05"}});
  replace_table(pendulum, "hub", {{"mass", "5.0"}, {"inertia", "1.0"}, {"radius", "0.0"}});
  replace_table(pendulum, "loads.motor",
                {{"type", "\"torque\""}, {"on", "\"hub\""}, {"history", "\"constant\""}, {"value", "1.0"}});
  replace_table(pendulum, "loads.wind",
                {{"type", "\"distributed\""}, {"direction", "\"a2\""}, {"from", "2.0"}, {"to", "8.0"},
                 {"history", "\"constant\""}, {"value", "1.0"}});
  // Kelvin-Voigt damping (issue 27, docs/damping.md) in the FE's base scene; the modal ratios in a
  // small modal one (a kernel set made on demand only when the scene is good).
  set(pendulum, "beam", "eta_EI", "0.001");
  b["pinned, gravity, tip (fe)"] = pendulum;
  SceneText ratios = modal_scene();
  set(ratios, "model", "stretch", "1");
  set(ratios, "model", "bending", "1");
  replace_table(ratios, "damping", {{"ratios", "[0.01, 0.02]"}});
  b["damping ratios (modal)"] = ratios;
  // Issue 27's tapered beam: rho and I as tables along s (sub-tables [beam.rho], [beam.I], the
  // same TOML as the inline { s = [...], value = [...] }), so that s and value meet every hostile
  // value; run by the FE (no kernel set made on demand).
  SceneText tapered = modal_scene();
  set(tapered, "model", "method", "\"fe\"");
  erase(tapered, "beam", "rho");
  erase(tapered, "beam", "I");
  replace_table(tapered, "beam.rho", {{"s", "[0.0, 10.0]"}, {"value", "[1.2, 0.6]"}});
  replace_table(tapered, "beam.I", {{"s", "[0.0, 10.0]"}, {"value", "[2.0e-7, 1.0e-7]"}});
  b["tapered (fe)"] = tapered;
  return b;
}

// Values that are legitimate for a key: the case is skipped, with this reason.
std::string legitimate(const std::string& key, const std::string& value) {
  const std::string leaf = key.substr(key.rfind('.') + 1);
  const bool signed_value = key.rfind("initial.", 0) == 0 || leaf == "max" || leaf == "value" || leaf == "final" ||
                            leaf == "factor" || leaf == "start" || leaf == "values";
  if (signed_value && (value == "0" || value == "negative"))
    return "an initial state, a load's size (or a table's value) or a start time may be 0 or negative";
  if (value == "0" && (leaf == "at" || leaf == "at_ratio" || leaf == "atol" || leaf == "rcond_floor" ||
                       leaf == "rho_infinity" || leaf == "hub_radius" || leaf == "stretch"))
    return "0 is in the key's range (the left end, no absolute tolerance, no floor, full dissipation, no hub, no stretch modes)";
  if (value == "0" && key == "loads.wind.from") return "a distributed load may start at the left end";
  if (value == "0" && key == "integrator.step") return "step = 0 is generalized-alpha's error-controlled step";
  if (value == "0" && (leaf == "poisson"))
    return "a Poisson ratio of 0 is physical";
  const bool systems = key == "tip.mass" || key == "tip.inertia" || key == "root.stiffness" || key == "root.damping" ||
                       key == "hub.mass" || key == "hub.inertia" || key == "hub.radius";
  if ((value == "0" || value == "negative" || value == "2^32+2") && key == "tip.offset")
    return "an offset may be 0, negative (inside the beam's end) or large";
  if (value == "0" && systems) return "no tip body, no spring, no damper: 0 is in range";
  if (value == "0" && (key == "beam.eta_EI" || key == "damping.ratios"))
    return "no damping (eta_EI = 0, a ratio of 0) is in range";
  if (key == "gravity.g" && (value == "0" || value == "negative" || value == "2^32+2"))
    return "a gravity component may be 0, negative or large";
  if (value == "2^32+2" && systems) return "a real number in the key's range (2^32 + 2 tests integers that wrap)";
  if (value == "2^32+2" &&
      (key.rfind("beam.", 0) == 0 || signed_value || leaf == "times" || leaf == "values" || leaf == "end" ||
       leaf == "duration" || leaf == "rise" || leaf == "first_step" || leaf == "hub_radius"))
    return "a real number in the key's range (2^32 + 2 tests integers that wrap)";
  if (value == "+inf" && leaf == "end") return "a constant load may last for ever (end = inf)";
  if (value == "2^32+2" && key == "fe.time_step")
    return "a modal run does not use fe.time_step: it is bounded by t_end for method fe only (issue 30)";
  return "";
}

// An array key gets its values as the array's second element (the first is 0; a tapered beam's
// table values start at a good positive value, so that the second is the one tried).
std::string as_value(const std::string& key, const Value& v) {
  const std::string leaf = key.substr(key.rfind('.') + 1);
  const bool profile = key == "beam.rho.s" || key == "beam.I.s" || key == "beam.rho.value" || key == "beam.I.value";
  if (profile && std::string(v.name) != "wrong type" && std::string(v.name) != "empty string")
    return std::string(leaf == "s" ? "[0.0, " : key == "beam.rho.value" ? "[1.2, " : "[2.0e-7, ") + v.toml + "]";
  if ((leaf == "times" || leaf == "values" || key == "gravity.g" || key == "damping.ratios") &&
      std::string(v.name) != "wrong type" &&
      std::string(v.name) != "empty string")
    return std::string("[0.0, ") + v.toml + "]";
  return v.toml;
}

// A string key's "wrong type" is a number.
std::string wrong_type_for(const std::string& key, const Value& v, const SceneText& s) {
  if (std::string(v.name) != "wrong type") return "";
  const std::string table = key.substr(0, key.rfind('.')), leaf = key.substr(key.rfind('.') + 1);
  for (const auto& [name, t] : s)
    if (name == table)
      for (const auto& [k, val] : t)
        if (k == leaf && !val.empty() && val[0] == '"') return "1.5";
  return "";
}

void expect_refused(const std::string& what, const Outcome& o, const std::vector<std::string>& must_name) {
  ++counts().tried;
  bool ok = o.status == 2;
  for (const auto& n : must_name) ok = ok && o.err.find(n) != std::string::npos;
  if (ok) ++counts().refused;
  if (!o.leaks.empty()) ++counts().leaks;
  EXPECT_EQ(o.status, 2) << what << "\n" << o.err;
  for (const auto& n : must_name) EXPECT_NE(o.err.find(n), std::string::npos) << what << ": the message must name " << n << "\n" << o.err;
  EXPECT_TRUE(o.leaks.empty()) << what << ": wrote " << (o.leaks.empty() ? "" : o.leaks.front());
}

void skip(const std::string& what, const std::string& reason) {
  ++counts().skipped;
  counts().skip_reasons.push_back(what + ": " + reason);
}

// ------------------------------------------------------------------ scene keys

TEST(BadInput, EverySceneKeyWithEveryHostileValue) {
  std::set<std::string> keys_done;
  for (const auto& [variant, scene] : base_scenes()) {
    // The base scene itself is good (it would run): check it once, quickly, without writing.
    for (const auto& [table, t] : scene)
      for (const auto& [leaf, value] : t) {
        const std::string key = table + "." + leaf;
        if (keys_done.count(key)) continue;
        keys_done.insert(key);
        for (const Value& v : kValues) {
          const std::string what = key + " = " + v.name + " (" + variant + ")";
          if (const std::string why = legitimate(key, v.name); !why.empty()) {
            skip(what, why);
            continue;
          }
          SceneText s = scene;
          const std::string wrong = wrong_type_for(key, v, scene);
          set(s, table, leaf, wrong.empty() ? as_value(key, v) : wrong);
          std::map<std::string, int> lines;
          const std::string text = render(s, &lines);
          const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
          expect_refused(what, o, {"scene.toml:" + std::to_string(lines[key]) + ": " + key});
        }
      }
  }
  // Every key of the scene format is covered (docs/spec.md, README "Scenes").
  for (const char* k : {"beam.rho", "beam.E", "beam.S", "beam.I", "beam.L", "beam.EA", "beam.EI", "beam.alpha",
                        "model.method", "model.stretch", "model.bending", "model.stretch_treatment", "model.mode_family", "loads.torque.type",
                        "loads.torque.at", "loads.torque.at_ratio", "loads.force.direction", "loads.torque.history",
                        "loads.torque.max", "loads.torque.duration", "loads.torque.rise", "loads.torque.value",
                        "loads.torque.start", "loads.torque.end", "loads.torque.times", "loads.torque.values",
                        "loads.force.of", "loads.force.factor", "loads.torque.final", "initial.x", "initial.y",
                        "initial.theta", "initial.theta_deg", "initial.vx", "initial.vy", "initial.omega", "motion.type",
                        "motion.hub_radius", "motion.angular_velocity.history", "motion.angular_velocity.final",
                        "motion.angle.max", "integrator.stepper", "integrator.rtol", "integrator.atol",
                        "integrator.first_step", "integrator.step_floor", "integrator.step_budget",
                        "integrator.mass_solve", "integrator.rcond_floor", "integrator.step",
                        "integrator.rho_infinity", "output.t_end", "output.interval",
                        "output.max_samples", "fe.scheme", "fe.elements", "fe.rho_infinity", "fe.time_step",
                        "fe.adaptive", "fe.newton_tol", "fe.newton_max_iterations", "fe.shear_factor", "fe.poisson",
                        "root.type", "root.stiffness", "root.damping", "gravity.g", "tip.mass", "tip.inertia", "tip.offset",
                        "hub.mass", "hub.inertia", "hub.radius", "loads.motor.on", "beam.eta_EI", "damping.ratios",
                        "beam.rho.s", "beam.rho.value", "beam.I.s", "beam.I.value"})
    EXPECT_TRUE(keys_done.count(k)) << k << " is not tried";
}

// The base scenes are good: each runs (exit 0) in the same harness, so that refusals above are
// the values' doing. Their runs are 0.05 s long and write only into --out.
TEST(BadInput, TheBaseScenesAreGood) {
  for (const auto& [variant, scene] : base_scenes()) {
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "out", "--quiet"}, {{"scene.toml", render(scene)}});
    EXPECT_EQ(o.status, 0) << variant << "\n" << o.err;
  }
}

// ------------------------------------------------------------------ flags of simulate

TEST(BadInput, EverySimulateFlagWithEveryHostileValue) {
  const std::string scene = render(modal_scene());
  struct Flag {
    std::string name;
    std::vector<std::string> with;  // other arguments it needs
    std::set<std::string> legitimate;
    std::string reason;
  };
  const std::vector<Flag> flags = {
      {"--method", {}, {}, ""},
      {"--stretch", {}, {"0"}, "0 stretch modes is a valid model"},
      {"--bending", {}, {}, ""},
      {"--stretch-treatment", {}, {}, ""},
      {"--mode-family", {}, {}, ""},
      {"--rtol", {}, {}, ""},
      {"--atol", {}, {"0"}, "atol = 0 is relative error control only"},
      {"--stepper", {}, {}, ""},
      {"--step", {"--stepper", "generalized-alpha"}, {"0"}, "--step 0 is generalized-alpha's error-controlled step"},
      {"--rho-infinity", {"--stepper", "generalized-alpha"}, {"0"}, "rho_infinity = 0 is full dissipation"},
      {"--mass-solve", {}, {}, ""},
      {"--elements", {"--method", "fe"}, {}, ""},
      {"--fe-step", {"--method", "fe"}, {}, ""},
      {"--fe-scheme", {"--method", "fe"}, {}, ""},
      {"--t-end", {}, {}, ""},
      {"--tol", {"--modes", "auto"}, {}, ""},
      {"--modes", {}, {}, ""},
      {"--kernel", {}, {}, ""},
      {"--dense-output", {}, {}, ""},
  };
  for (const Flag& f : flags)
    for (const Value& v : kValues) {
      const std::string what = f.name + " " + v.name;
      if (f.legitimate.count(v.name)) {
        skip(what, f.reason);
        continue;
      }
      std::vector<std::string> args{"simulate", "scene.toml", "--out", "{work}/out", "--quiet"};
      args.insert(args.end(), f.with.begin(), f.with.end());
      args.push_back(f.name);
      args.push_back(v.flag);
      expect_refused(what, run_case(args, {{"scene.toml", scene}}), {f.name});
    }
  // Switches take no value.
  for (const char* sw : {"--quiet", "--shape", "--plot", "--measure-interpolation"})
    expect_refused(std::string(sw) + "=2", run_case({"simulate", "scene.toml", "--out", "{work}/out", std::string(sw) + "=2"},
                                                    {{"scene.toml", scene}}),
                   {std::string(sw), std::string(sw) + "=2", "takes no value"});  // the flag as written, and what it got
}

// ------------------------------------------------------------------ flags of the other subcommands

struct SubcommandFlag {
  std::vector<std::string> base;  // the subcommand and what it needs besides the flag
  std::string flag;
  std::map<std::string, std::string> legitimate;  // value name -> why it is not bad input
};

// A run directory for `plot` (history.csv and summary.json of a 0.05 s run), made once.
const std::map<std::string, std::string>& run_files() {
  static const std::map<std::string, std::string> files = [] {
    const fs::path dir = scratch_root() / "a-run";
    const std::string scene = (scratch_root() / "a-run.toml").string();
    std::ofstream(scene) << render(modal_scene());
    const std::string cmd = kExe + " simulate " + scene + " --quiet --out " + dir.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return std::map<std::string, std::string>{{"run/history.csv", slurp(dir / "history.csv")},
                                              {"run/summary.json", slurp(dir / "summary.json")}};
  }();
  return files;
}

TEST(BadInput, EveryFlagOfEverySubcommandWithEveryHostileValue) {
  const std::string scenes = std::string(FLEXKANE_SOURCE_DIR) + "/scenes";
  const std::vector<std::string> sweep{"stability", "--grid", "2", "--no-bisect", "--no-charts", "--threads", "1", "--quiet",
                                       "--out",     "{work}/out"};
  auto with = [](std::vector<std::string> base, std::vector<std::string> more) {
    base.insert(base.end(), more.begin(), more.end());
    return base;
  };
  const std::vector<std::string> stability = with(sweep, {"--load", "torque"});
  const std::vector<std::string> generate{"generate", "--quiet", "--out", "{work}/out"};
  const std::vector<std::string> bench_runs{"bench", "runs", "--scenes", scenes, "--out", "{work}/out"};
  const std::vector<std::string> accuracy{"bench", "accuracy", "--scene", "scene.toml", "--quick", "--quiet", "--out", "{work}/out"};
  const std::vector<std::string> plot{"plot", "run", "--out", "{work}/out", "--no-animation", "--quiet"};
  const std::vector<std::string> paper{"paper", "--quick", "--quiet", "--out", "{work}/out"};  // --scenes is the flag
  const std::string zero_modes = "0 stretch modes is a valid model";
  const std::vector<SubcommandFlag> flags = {
      {generate, "--variant", {}},
      {generate, "--stretch", {{"0", zero_modes}}},
      {generate, "--bending", {}},
      {generate, "--loads", {}},
      {stability, "--method", {}},
      {stability, "--stretch", {{"0", zero_modes}}},
      {stability, "--bending", {}},
      {stability, "--grid", {}},
      {stability, "--grid-load", {}},
      {stability, "--grid-eta", {}},
      {stability, "--load-max", {}},
      {stability, "--eta-min", {}},
      {stability, "--eta-max", {}},
      {stability, "--tol", {}},
      {stability, "--settle", {{"0", "no settling time after the load is a valid sweep"}}},
      {stability, "--at", {{"0", "the left end"}}},
      {with(sweep, {"--load", "axial"}), "--direction", {}},
      {sweep, "--load", {}},
      {stability,
       "--theta0",
       {{"0", "an attitude may be 0 or negative"}, {"negative", "an attitude may be 0 or negative"}}},
      {stability, "--rtol", {}},
      {with(stability, {"--method", "fe"}), "--elements", {}},
      {with(stability, {"--method", "fe"}), "--fe-step", {}},
      {with(stability, {"--method", "fe"}), "--fe-scheme", {}},
      {stability, "--threads", {}},
      {stability, "--shard", {}},
      {bench_runs, "--repeat", {}},
      {bench_runs, "--method", {}},
      {bench_runs, "--scenes", {}},
      {accuracy, "--ref-elements", {}},
      {accuracy, "--ref-step", {}},
      {accuracy, "--max-bending", {}},
      {accuracy, "--threads", {}},
      {accuracy, "--scene", {}},
      {plot, "--frames", {}},
      {plot, "--fps", {}},
      {plot, "--compare", {}},
      {paper, "--scenes", {}},
  };
  const std::string scene = render(modal_scene());
  for (const SubcommandFlag& f : flags)
    for (const Value& v : kValues) {
      std::string what = f.base[0] + (f.base[1][0] != '-' ? " " + f.base[1] : "") + " " + f.flag + " " + v.name;
      if (const auto it = f.legitimate.find(v.name); it != f.legitimate.end()) {
        skip(what, it->second);
        continue;
      }
      std::map<std::string, std::string> files = run_files();
      files["scene.toml"] = scene;
      expect_refused(what, run_case(with(f.base, {f.flag, v.flag}), files), {f.flag});
    }
  // --out where nothing can be written, for each subcommand that writes.
  const std::vector<std::vector<std::string>> writers = {
      {"generate", "--quiet"},
      {"stability", "--load", "torque", "--grid", "2", "--no-bisect", "--no-charts", "--threads", "1", "--quiet"},
      {"bench", "runs", "--scenes", scenes},
      {"bench", "accuracy", "--scene", "scene.toml", "--quick", "--quiet"},
      {"plot", "run", "--no-animation", "--quiet"},
      {"paper", "--quick", "--quiet", "--scenes", scenes}};
  for (const auto& w : writers)
    for (const std::string out : {"{work}/scene.toml/out", "{work}/scene.toml", "", "/proc/flexkane-out"}) {
      std::map<std::string, std::string> files = run_files();
      files["scene.toml"] = scene;
      expect_refused(w[0] + " --out " + out, run_case(with(w, {"--out", out}), files), {"--out"});
    }
}

// The flags a subcommand cannot do without, and what `stability merge` reads: exit 2 through
// the one mapping (runtime/cli/exit_status.hpp), the subcommand's prefix and the flag or the
// file named, nothing written.
TEST(BadInput, RequiredFlagsAndMergeParts) {
  const std::string scene = render(modal_scene());
  SceneText alpha = modal_scene();
  set(alpha, "integrator", "stepper", "\"generalized-alpha\"");
  const std::string alpha_scene = render(alpha);
  struct Case {
    std::string what;
    std::vector<std::string> args;
    std::map<std::string, std::string> files;
    std::vector<std::string> names;
  };
  const std::string part_json = "{\"spec\": {}}";
  const std::vector<Case> cases = {
      {"generate without --out", {"generate", "--quiet"}, {}, {"flexkane generate: --out: required"}},
      {"generate --out ''", {"generate", "--quiet", "--out", ""}, {}, {"flexkane generate: --out: required"}},
      {"stability without --load", {"stability", "--quiet", "--out", "{work}/out"}, {}, {"flexkane stability: --load: required"}},
      {"stability --load ''", {"stability", "--load", "", "--out", "{work}/out"}, {}, {"flexkane stability: --load: ''"}},
      {"merge of a missing part", {"stability", "merge", "{work}/nowhere", "--out", "{work}/out"}, {},
       {"flexkane stability merge: ", "nowhere/stability.json: cannot read it"}},
      {"merge of a part that is not JSON", {"stability", "merge", "{work}/part", "--out", "{work}/out"},
       {{"part/stability.json", "{"}}, {"flexkane stability merge: ", "part/stability.json: not valid JSON"}},
      {"merge of a part without a spec", {"stability", "merge", "{work}/part", "--out", "{work}/out"},
       {{"part/stability.json", part_json}}, {"flexkane stability merge: ", "part/stability.json: "}},
      {"merge --out ''", {"stability", "merge", "{work}/part", "--out", ""}, {{"part/stability.json", "{"}},
       {"flexkane stability merge: --out"}},
      {"merge --out a file", {"stability", "merge", "{work}/part", "--out", "{work}/part/stability.json"},
       {{"part/stability.json", "{"}}, {"--out", "exists and is not a directory"}},
      {"bench accuracy of a missing scene", {"bench", "accuracy", "--scene", "missing.toml", "--quick", "--out", "{work}/out"}, {},
       {"flexkane bench accuracy: ", "missing.toml"}},
      {"bench runs --scenes ''", {"bench", "runs", "--scenes", "", "--out", "{work}/out"}, {},
       {"flexkane bench runs: --scenes: expected the directory with the paper's scenes, got an empty path"}},
      {"paper --scenes '' (not read as ./scenes)", {"paper", "--quick", "--scenes", "", "--out", "{work}/out"}, {{"scenes/x", ""}},
       {"flexkane paper: --scenes: expected the directory with the paper's scenes, got an empty path"}},
      {"bench accuracy --ref-step 1e-300 (1e298 reference steps)",
       {"bench", "accuracy", "--scene", "scene.toml", "--quick", "--ref-step", "1e-300", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"flexkane bench accuracy: --ref-step", "step_budget"}},
      {"plot ''", {"plot", "", "--out", "{work}/out"}, {}, {"flexkane plot: RUN_DIR: expected a run directory"}},
      {"plot --compare ''", {"plot", "run", "--compare", "", "--out", "{work}/out"}, run_files(), {"--compare"}},
      {"paper --scenes a file", {"paper", "--quick", "--scenes", "{work}/scene.toml", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"flexkane paper: ", "missing (give --scenes DIR)"}},
      // Issue 30: flags that do nothing with the FE are refused, not ignored.
      {"--method fe --stepper", {"simulate", "scene.toml", "--method", "fe", "--stepper", "rkf45", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--stepper: does nothing with method fe"}},
      {"--method fe --mass-solve", {"simulate", "scene.toml", "--method", "fe", "--mass-solve", "lu", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--mass-solve: does nothing with method fe"}},
      {"--method fe --stretch-treatment",
       {"simulate", "scene.toml", "--method", "fe", "--stretch-treatment", "dynamic", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--stretch-treatment: does nothing with method fe"}},
      {"--method fe --dense-output", {"simulate", "scene.toml", "--method", "fe", "--dense-output", "cubic", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--dense-output: does nothing with method fe"}},
      // Issue 25's generalized-alpha and mode-family flags, likewise (the FE's scheme is its own).
      {"--method fe --mode-family", {"simulate", "scene.toml", "--method", "fe", "--mode-family", "cantilever", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--mode-family: does nothing with method fe"}},
      {"--method fe --step (scene's stepper generalized-alpha)",
       {"simulate", "scene.toml", "--method", "fe", "--step", "0.01", "--out", "{work}/out"},
       {{"scene.toml", alpha_scene}}, {"--step: does nothing with method fe"}},
      {"--method fe --rho-infinity (scene's stepper generalized-alpha)",
       {"simulate", "scene.toml", "--method", "fe", "--rho-infinity", "0.5", "--out", "{work}/out"},
       {{"scene.toml", alpha_scene}}, {"--rho-infinity: does nothing with method fe"}},
      {"--method fe --rho-infinity (scene's stepper rkf45)",
       {"simulate", "scene.toml", "--method", "fe", "--rho-infinity", "0.5", "--out", "{work}/out"},
       {{"scene.toml", scene}}, {"--rho-infinity: a spectral radius is for stepper = \"generalized-alpha\"", "fe.rho_infinity"}},
      // A run directory whose summary.json is a directory: refused before any work (it replaced
      // history.csv, then failed on the summary).
      {"--out whose summary.json is a directory", {"simulate", "scene.toml", "--out", "{work}/run"},
       {{"scene.toml", scene}, {"run/summary.json/x", ""}}, {"--out: ", "summary.json exists and is not a file"}},
      {"merge --out naming a part", {"stability", "merge", "{work}/part", "--out", "{work}/part"},
       {{"part/stability.json", "{"}}, {"flexkane stability merge: --out: ", "is one of the parts it merges"}},
  };
  for (const Case& c : cases) expect_refused(c.what, run_case(c.args, c.files), c.names);
}

// --out where nothing can be written: found before the run, exit 2, nothing written.
TEST(BadInput, OutputDirectoryCheckedUpFront) {
  const std::string scene = render(modal_scene());
  const std::map<std::string, std::string> files{{"scene.toml", scene}, {"a-file", "x"}};
  for (const std::string out : {"{work}/a-file/out", "{work}/scene.toml", "{work}/a-file", "/proc/flexkane-out", ""}) {
    const Outcome o = run_case({"simulate", "scene.toml", "--out", out, "--quiet"}, files);
    expect_refused("--out " + out, o, {"--out"});
  }
}

// Issue 30: an output directory is written as a sibling first and then put in place, so its
// parent must take the sibling. An existing --out that is writable under a parent that is not
// (a read-only tmpfs with a writable one mounted on the directory: root ignores permissions) was
// found only after the work; it is refused before any. Skipped where tmpfs cannot be mounted.
TEST(BadInput, OutputDirectoryWhoseParentCannotTakeTheStaging) {
  const fs::path parent = scratch_root() / "read-only-parent", out = parent / "out";
  fs::create_directories(parent);
  const auto sh = [](const std::string& c) { return std::system((c + " 2>/dev/null").c_str()) == 0; };
  if (!sh("mount -t tmpfs -o size=64k tmpfs '" + parent.string() + "'")) GTEST_SKIP() << "cannot mount a tmpfs here";
  fs::create_directories(out);
  const bool mounted = sh("mount -t tmpfs -o size=64k tmpfs '" + out.string() + "'") &&
                       sh("mount -o remount,ro '" + parent.string() + "'");
  if (mounted) {
    const std::string scene = render(modal_scene());
    const std::vector<std::vector<std::string>> commands{
        {"simulate", "scene.toml", "--quiet", "--out", out.string()},
        {"stability", "--load", "torque", "--grid", "2", "--quiet", "--out", out.string()},
        {"bench", "runs", "--scenes", std::string(FLEXKANE_SOURCE_DIR) + "/scenes", "--out", out.string()}};
    for (const auto& args : commands) {
      const Outcome o = run_case(args, {{"scene.toml", scene}});
      expect_refused(args[0] + " --out under a read-only parent", o, {"--out", "its parent " + parent.string() + " is not writable"});
      EXPECT_TRUE(fs::is_empty(out)) << args[0];
    }
  }
  sh("umount '" + out.string() + "'");
  sh("umount '" + parent.string() + "'");
  ASSERT_TRUE(mounted) << "could not set up the read-only parent";
}

// Files that are not scenes.
TEST(BadInput, HostileSceneFiles) {
  const std::string big(2u << 20, '#');
  std::string deep;  // issue 30 item 1: toml++ overflowed the stack on it (exit 139)
  for (int i = 0; i < 50000; ++i) deep += i ? ".x" : "x";
  std::string many = render(modal_scene());  // issue 30 item 2: 1001 loads
  for (int i = 0; i < 999; ++i)
    many += "[loads.f" + std::to_string(i) + "]\ntype = \"force\"\nat = 0.0\ndirection = \"n1\"\nhistory = \"scaled\"\nof = \"torque\"\nfactor = 0.5\n";
  struct File {
    std::string what, arg;
    std::map<std::string, std::string> files;
    std::string names;
  };
  const std::vector<File> cases = {
      {"/dev/zero", "/dev/zero", {}, "/dev/zero"},
      {"a directory", "{work}", {}, "is a directory"},
      {"a 2 MiB file", "big.toml", {{"big.toml", big}}, "big.toml"},
      {"binary", "bin.toml", {{"bin.toml", std::string("\0\x01\xff\xfe[beam]\n", 10)}}, "bin.toml"},
      {"missing", "missing.toml", {}, "missing.toml"},
      {"empty", "empty.toml", {{"empty.toml", ""}}, "empty.toml"},
      {"a key 50 000 levels deep", "deep.toml", {{"deep.toml", deep + " = 1\n"}}, "deep.toml:1: keys nested 50000 levels deep"},
      {"1001 loads", "many.toml", {{"many.toml", many}}, "loads: a scene of 1001 loads; expected at most 1000"},
  };
  for (const File& c : cases) expect_refused(c.what, run_case({"simulate", c.arg, "--out", "{work}/out", "--quiet"}, c.files), {c.names});
}

// The words of particular refusals (issue 13).
TEST(BadInput, MessagesSayWhatWasWrong) {
  SceneText s = modal_scene();
  replace_table(s, "loads.torque",
                {{"type", "\"torque\""}, {"at_ratio", "1.5"}, {"history", "\"cosine-pulse\""}, {"max", "1.0"}, {"duration", "1.0"}});
  Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out"}, {{"scene.toml", render(s)}});
  expect_refused("at_ratio = 1.5", o, {"loads.torque.at_ratio", "d/L in [0, 1]; got 1.5"});
  EXPECT_EQ(o.err.find("got 15"), std::string::npos) << o.err;

  o = run_case({"frobnicate"});
  expect_refused("unknown subcommand", o, {"unknown subcommand 'frobnicate'"});

  // generalized-alpha's settings (docs/stepper_choice.md): a fixed step is for that stepper only,
  // at least the floor, at most t_end; refused before any work.
  s = modal_scene();
  set(s, "integrator", "step", "1e-3");
  std::map<std::string, int> alpha_lines;
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out"}, {{"scene.toml", render(s, &alpha_lines)}});
  expect_refused("step with rkf45", o,
                 {"scene.toml:" + std::to_string(alpha_lines["integrator.step"]) + ": integrator.step",
                  "for stepper = \"generalized-alpha\""});
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "generalized-alpha", "--step", "1e-13"},
               {{"scene.toml", render(modal_scene())}});
  expect_refused("--step below the floor", o, {"--step", "at least the step floor"});
  o = run_case(
      {"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "generalized-alpha", "--step", "1e-9"},
      {{"scene.toml", render(modal_scene())}});
  expect_refused("--step beyond the budget", o,
                 {"--step", "exceeds the step budget", "expected a larger step or budget"});
  // A number a flag cannot hold: --step 1e-400 was read as 0 and ran with the adaptive step; a
  // hexadecimal float (strtod's 0x1p-1) is no number of a scene file or a whole-number flag.
  o = run_case(
      {"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "generalized-alpha", "--step", "1e-400"},
      {{"scene.toml", render(modal_scene())}});
  expect_refused("--step 1e-400", o,
                 {"--step: expected a number of magnitude at least", "(or 0); got '1e-400'"});
  s = modal_scene();
  set(s, "integrator", "stepper", "\"generalized-alpha\"");
  set(s, "integrator", "step", "1e-400");
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out"}, {{"scene.toml", render(s, &alpha_lines)}});
  expect_refused("step = 1e-400 in the file", o,
                 {"scene.toml:" + std::to_string(alpha_lines["integrator.step"]) + ": integrator.step",
                  "magnitude at least", "got 1e-400, read as 0"});
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--t-end", "0x1p-1"},
               {{"scene.toml", render(modal_scene())}});
  expect_refused("--t-end 0x1p-1", o, {"--t-end: expected a decimal number; got '0x1p-1'"});
  // static-correction (docs/scenes.md "mode_family"): a static shape per load away from the root in
  // place of the last bending modes, so at least as many bending modes as shapes.
  s = modal_scene();
  set(s, "loads.torque", "at", "10.0");
  set(s, "loads.force", "at", "5.0");
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--mode-family", "static-correction",
                "--bending", "1"},
               {{"scene.toml", render(s)}});
  expect_refused("static-correction, two shapes, one bending mode", o,
                 {"--mode-family: static-correction appends 2 static shapes",
                  "expected at least 2 bending modes", "model.bending = 1, from --bending"});
  // The value that broke the bound, as given (not rounded to it), and a spectral radius given to
  // a stepper that would ignore it.
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "generalized-alpha", "--rho-infinity", "1.0000001"},
               {{"scene.toml", render(modal_scene())}});
  expect_refused("--rho-infinity 1.0000001", o, {"--rho-infinity: expected a spectral radius in [0, 1]; got 1.0000001"});
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--rho-infinity", "0.5"}, {{"scene.toml", render(modal_scene())}});
  expect_refused("--rho-infinity with rkf45", o, {"--rho-infinity: a spectral radius is for stepper = \"generalized-alpha\""});
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "auto", "--rho-infinity", "0.5"},
               {{"scene.toml", render(modal_scene())}});
  expect_refused("--rho-infinity with --stepper auto", o, {"--rho-infinity", "got stepper = \"auto\" (from --stepper)"});
  // The scene's fixed step, its stepper replaced by a flag: the message says where each came from.
  s = modal_scene();
  set(s, "integrator", "stepper", "\"generalized-alpha\"");
  set(s, "integrator", "step", "1e-3");
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "rkf45"}, {{"scene.toml", render(s, &alpha_lines)}});
  expect_refused("the scene's step with --stepper rkf45", o,
                 {"scene.toml:" + std::to_string(alpha_lines["integrator.step"]) + ": integrator.step",
                  "got stepper = \"rkf45\" (from --stepper)"});
  // --modes auto and --method auto choose the stepper unless --stepper is given: the scene's fixed
  // step is refused before any work (it reached the driver as an internal error, exit 1).
  for (const char* flag : {"--modes", "--method"}) {
    o = run_case({"simulate", "scene.toml", "--out", "{work}/out", flag, "auto"},
                 {{"scene.toml", render(s)}});
    expect_refused(std::string("the scene's step with ") + flag + " auto", o,
                   {std::string(flag) + ": auto chooses the stepper too", "--stepper generalized-alpha"});
  }
  // bench accuracy sweeps its own steppers: the scene's fixed step is not kept (it was an
  // internal error, exit 1, before any output).
  o = run_case({"bench", "accuracy", "--scene", "scene.toml", "--quick", "--quiet", "--threads", "1", "--out",
                "{work}/out"},
               {{"scene.toml", render(s)}});
  EXPECT_EQ(o.status, 0) << "bench accuracy of a scene with a fixed step\n" << o.err;
  EXPECT_EQ(o.err.find("internal error"), std::string::npos) << o.err;
  s = modal_scene();
  set(s, "motion", "type", "\"prescribed\"");
  replace_table(s, "motion.angular_velocity", {{"history", "\"spin-up\""}, {"final", "1.0"}, {"duration", "2.0"}});
  s.erase(std::remove_if(s.begin(), s.end(),
                         [](const auto& t) { return t.first.rfind("loads", 0) == 0 || t.first == "initial"; }),
          s.end());
  // Under a prescribed motion it integrates the elastic rows with the drive's work as a quadrature
  // (docs/stepper_choice.md "generalized-alpha"): the combination runs, and its step is still
  // checked.
  o = run_case({"simulate", "scene.toml", "--out", "out", "--quiet", "--stepper", "generalized-alpha", "--step", "0.01"},
               {{"scene.toml", render(s)}});
  EXPECT_EQ(o.status, 0) << "generalized-alpha under a prescribed motion\n" << o.err;
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stepper", "generalized-alpha", "--step", "10"},
               {{"scene.toml", render(s)}});
  expect_refused("--step above t_end under a prescribed motion", o, {"--step", "at most t_end"});

  // A loop of scaled loads is found when the scene is read, at the load and line that start it.
  s = modal_scene();
  set(s, "loads.torque", "history", "\"scaled\"");
  erase(s, "loads.torque", "max");
  erase(s, "loads.torque", "rise");
  erase(s, "loads.torque", "duration");
  set(s, "loads.torque", "of", "\"force\"");
  set(s, "loads.torque", "factor", "2.0");
  std::map<std::string, int> lines;
  const std::string text = render(s, &lines);
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--stretch", "1", "--bending", "4"}, {{"scene.toml", text}});
  expect_refused("a scaled loop", o, {"scene.toml:" + std::to_string(lines["loads.force.of"]) + ": loads.force.of", "loop"});

  // --bending 0 names the flag, not the scene's model.bending line.
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--bending", "0"}, {{"scene.toml", render(modal_scene())}});
  expect_refused("--bending 0", o, {"--bending: expected 1..40"});
  EXPECT_EQ(o.err.find("model.bending"), std::string::npos) << o.err;

  // A history too long for the sample bound says how to raise it.
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--t-end", "1e6"}, {{"scene.toml", render(modal_scene())}});
  expect_refused("--t-end 1e6", o, {"--t-end", "max_samples"});
  EXPECT_NE(o.err.find("gives 100000001 samples"), std::string::npos) << o.err;  // not "1e+08"

  // Contradictory settings between tables name both keys.
  s = modal_scene();
  set(s, "motion", "type", "\"prescribed\"");
  replace_table(s, "motion.angular_velocity", {{"history", "\"spin-up\""}, {"final", "1.0"}, {"duration", "2.0"}});
  s.erase(std::remove_if(s.begin(), s.end(), [](const auto& t) { return t.first.rfind("loads", 0) == 0; }), s.end());
  lines.clear();
  const std::string both = render(s, &lines);
  o = run_case({"simulate", "scene.toml", "--out", "{work}/out"}, {{"scene.toml", both}});
  expect_refused("[initial] vx with a prescribed motion", o,
                 {"scene.toml:" + std::to_string(lines["initial.vx"]) + ": initial.vx: contradicts motion.type = \"prescribed\" (line " +
                  std::to_string(lines["motion.type"]) + ")"});
}

// Distributed loads' refusals (issue 27): each names its file:line and key, exits 2, writes nothing.
TEST(BadInput, DistributedLoadKeysAreRefusedByName) {
  struct Case {
    std::string what;
    std::vector<std::pair<std::string, std::string>> keys;  // of [loads.wind], besides type and history
    std::string method, key, words;
  };
  const std::vector<Case> cases = {
      {"a span beyond the beam", {{"direction", "\"n2\""}, {"from", "2.0"}, {"to", "12.0"}}, "present", "loads.wind.to",
       "on the beam"},
      {"a span before the beam", {{"direction", "\"n2\""}, {"from", "-1.0"}}, "fe", "loads.wind.from", "on the beam"},
      {"from = to", {{"direction", "\"n2\""}, {"from", "3.0"}, {"to", "3.0"}}, "present", "loads.wind.to", "from < to"},
      {"from > to", {{"direction", "\"n2\""}, {"from", "5.0"}, {"to", "3.0"}}, "fe", "loads.wind.to", "from < to"},
      {"a bad direction", {{"direction", "\"up\""}}, "present", "loads.wind.direction", "not a direction"},
      {"no direction", {}, "present", "loads.wind.direction", "missing"},
      {"a location", {{"direction", "\"n2\""}, {"at", "3.0"}}, "present", "loads.wind.at", "unknown key"},
      {"on the hub", {{"direction", "\"n2\""}, {"on", "\"hub\""}}, "present", "loads.wind.on", "unknown key"},
      {"a span that is no number", {{"direction", "\"n2\""}, {"to", "\"end\""}}, "present", "loads.wind.to",
       "expected a number"},
  };
  for (const Case& c : cases) {
    SceneText s = modal_scene();
    set(s, "model", "method", "\"" + c.method + "\"");
    std::vector<std::pair<std::string, std::string>> keys{{"type", "\"distributed\""}};
    keys.insert(keys.end(), c.keys.begin(), c.keys.end());
    keys.insert(keys.end(), {{"history", "\"constant\""}, {"value", "1.0"}});
    replace_table(s, "loads.wind", keys);
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    // A missing key is blamed on its table's header, the line before its first key.
    const int line = lines.count(c.key) ? lines[c.key] : lines["loads.wind.type"] - 1;
    expect_refused(c.what, o, {"scene.toml:" + std::to_string(line) + ": " + c.key, c.words});
  }
  // Two spans: one kernel set carries one (the modal methods, the field models too), the FE takes any.
  for (const std::string method : {"present", "nonlinear"}) {
    SceneText s = modal_scene();
    set(s, "model", "method", "\"" + method + "\"");
    replace_table(s, "loads.wind",
                  {{"type", "\"distributed\""}, {"direction", "\"n2\""}, {"from", "4.0"}, {"history", "\"constant\""}, {"value", "1.0"}});
    replace_table(s, "loads.gust",  // read first: the scene's tables come in the order of their names
                  {{"type", "\"distributed\""}, {"direction", "\"n1\""}, {"from", "2.0"}, {"history", "\"constant\""}, {"value", "1.0"}});
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    expect_refused("two spans, " + method, o,
                   {"scene.toml:" + std::to_string(lines["loads.wind.from"]) + ": loads.wind.from", "one span"});
  }
}

// Issue 27's tapered beams: a table along s that is not one, each refused naming its file:line
// and key (the value's own line), exit 2, nothing written.
TEST(BadInput, TaperedBeamTablesAreRefusedByName) {
  struct Case {
    std::string what, method, key, value, words;
  };
  const std::vector<Case> cases = {
      {"s beyond the beam", "present", "beam.I", "{ s = [0.0, 12.0], value = [2.0e-7, 1.0e-7] }", "beam.I.s"},
      {"s before the beam", "fe", "beam.I", "{ s = [-1.0, 10.0], value = [2.0e-7, 1.0e-7] }", "beam.I.s"},
      {"s out of order", "present", "beam.rho", "{ s = [0.0, 6.0, 4.0], value = [1.2, 1.0, 0.8] }", "beam.rho.s"},
      {"s repeated", "fe", "beam.S", "{ s = [0.0, 5.0, 5.0], value = [4.0e-4, 3.0e-4, 2.0e-4] }", "beam.S.s"},
      {"mismatched lengths", "present", "beam.E", "{ s = [0.0, 5.0, 10.0], value = [7.0e10, 6.0e10] }", "beam.E.value"},
      {"one point", "present", "beam.I", "{ s = [0.0], value = [2.0e-7] }", "beam.I.s"},
      {"no points", "present", "beam.I", "{ s = [], value = [] }", "beam.I.s"},
      {"a zero value", "fe", "beam.I", "{ s = [0.0, 10.0], value = [2.0e-7, 0.0] }", "beam.I.value"},
      {"a negative value", "present", "beam.rho", "{ s = [0.0, 10.0], value = [1.2, -0.6] }", "beam.rho.value"},
      {"a NaN value", "present", "beam.S", "{ s = [0.0, 10.0], value = [4.0e-4, nan] }", "beam.S.value"},
      {"a NaN point", "present", "beam.S", "{ s = [0.0, nan], value = [4.0e-4, 3.0e-4] }", "beam.S.s"},
      {"s not an array", "present", "beam.I", "{ s = \"root\", value = [2.0e-7, 1.0e-7] }", "beam.I.s"},
      {"a text value", "present", "beam.I", "{ s = [0.0, 10.0], value = [2.0e-7, \"thin\"] }", "beam.I.value"},
      {"no value", "present", "beam.I", "{ s = [0.0, 10.0] }", "beam.I.value"},
      {"an unknown key", "present", "beam.I", "{ s = [0.0, 10.0], values = [2.0e-7, 1.0e-7] }", "beam.I.values"},
      {"a text property", "present", "beam.I", "\"tapered\"", "beam.I"},
      // The field models carry tables (at their quadrature nodes) and get the same checks.
      {"s out of order", "nonlinear", "beam.I", "{ s = [0.0, 6.0, 4.0], value = [3.0e-7, 2.0e-7, 1.0e-7] }",
       "beam.I.s"},
      {"a negative value", "consistent", "beam.rho", "{ s = [0.0, 10.0], value = [1.2, -0.6] }", "beam.rho.value"},
  };
  const std::map<std::string, std::string> words = {
      {"s beyond the beam", "in [0, L]"}, {"s before the beam", "in [0, L]"}, {"s out of order", "strictly increasing"},
      {"s repeated", "strictly increasing"}, {"mismatched lengths", "as many values"}, {"one point", "at least two"},
      {"no points", "at least two"}, {"a zero value", "positive"}, {"a negative value", "positive"},
      {"a NaN value", "nan"}, {"a NaN point", "nan"}, {"s not an array", "array of numbers"},
      {"a text value", "array of numbers"}, {"no value", "missing"}, {"an unknown key", "unknown key"},
      {"a text property", "a number or a table"}};
  for (const Case& c : cases) {
    SceneText s = modal_scene();
    set(s, "model", "method", "\"" + c.method + "\"");
    set(s, "beam", c.key.substr(5), c.value);
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    expect_refused(c.what + " (" + c.method + ")", o,
                   {"scene.toml:" + std::to_string(lines[c.key]) + ": " + c.words, words.at(c.what)});
  }
}

// Issue 27's refusals by name: each names its file:line and key, exits 2 and writes nothing.
TEST(BadInput, SystemsKeysAreRefusedByName) {
  struct Case {
    std::string what;
    std::vector<std::tuple<std::string, std::string, std::string>> set;  // table, key, value
    std::string key, words;
  };
  const std::vector<Case> cases = {
      {"a negative tip mass", {{"tip", "mass", "-0.5"}}, "tip.mass", "non-negative mass"},
      {"a negative tip inertia", {{"tip", "mass", "0.5"}, {"tip", "inertia", "-1.0"}}, "tip.inertia", "non-negative"},
      {"a negative spring", {{"root", "type", "\"pinned\""}, {"root", "stiffness", "-2.0"}}, "root.stiffness", "non-negative"},
      {"a spring on a free root", {{"root", "type", "\"free\""}, {"root", "stiffness", "2.0"}}, "root.stiffness", "unknown key"},
      {"gravity with three components", {{"gravity", "g", "[0.0, -9.81, 0.0]"}}, "gravity.g", "two components"},
      {"gravity with one component", {{"gravity", "g", "[9.81]"}}, "gravity.g", "two components"},
      {"a root type that is not one", {{"root", "type", "\"clamped\""}}, "root.type", "expected \"free\" or \"pinned\""},
      {"a pinned root with a velocity", {{"root", "type", "\"pinned\""}, {"initial", "vx", "1.0"}}, "initial.vx", "pinned root"},
      {"a negative hub mass", {{"hub", "mass", "-1.0"}, {"hub", "inertia", "1.0"}}, "hub.mass", "non-negative mass"},
      {"a negative hub radius", {{"hub", "mass", "1.0"}, {"hub", "inertia", "1.0"}, {"hub", "radius", "-0.1"}},
       "hub.radius", "non-negative radius"},
      {"on = \"hub\" without a hub", {{"loads.torque", "on", "\"hub\""}, {"loads.torque", "at", "0.0"}}, "loads.torque.at",
       "no location"},
      {"on = \"hub\" on a beam load", {{"loads.torque", "on", "\"wheel\""}}, "loads.torque.on", "expected \"hub\""},
  };
  for (const Case& c : cases) {
    SceneText s = modal_scene();
    for (const auto& [table, key, value] : c.set) set(s, table, key, value);
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    expect_refused(c.what, o, {"scene.toml:" + std::to_string(lines[c.key]) + ": " + c.key, c.words});
  }
  // on = "hub" without a hub.
  {
    SceneText h = modal_scene();
    replace_table(h, "loads.torque", {{"type", "\"torque\""}, {"on", "\"hub\""}, {"history", "\"constant\""}, {"value", "1.0"}});
    std::map<std::string, int> hl;
    const std::string ht = render(h, &hl);
    const Outcome ho = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", ht}});
    expect_refused("on = \"hub\" without a hub", ho,
                   {"scene.toml:" + std::to_string(hl["loads.torque.on"]) + ": loads.torque.on", "without a hub"});
  }
  // A hub with a prescribed motion.
  {
    SceneText h = base_scenes().at("prescribed angular velocity");
    replace_table(h, "hub", {{"mass", "1.0"}, {"inertia", "1.0"}});
    std::map<std::string, int> hl;
    const std::string ht = render(h, &hl);
    const Outcome ho = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", ht}});
    expect_refused("a hub with a prescribed motion", ho, {"scene.toml:" + std::to_string(hl["hub.mass"]) + ": hub.mass", "prescribed"});
  }
  // A pinned root with a prescribed motion: both hold the root.
  SceneText m = base_scenes().at("prescribed angular velocity");
  set(m, "root", "type", "\"pinned\"");
  std::map<std::string, int> lines;
  const std::string text = render(m, &lines);
  const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
  expect_refused("a pinned root with a prescribed motion", o,
                 {"scene.toml:" + std::to_string(lines["root.type"]) + ": root.type", "prescribed"});
}

// Damping's refusals (issue 27, docs/damping.md): each names its file:line and key, exits 2 and
// writes nothing.
TEST(BadInput, DampingKeysAreRefusedByName) {
  struct Case {
    std::string what;
    std::vector<std::tuple<std::string, std::string, std::string>> set;  // table, key, value
    std::string key, words;
  };
  const std::vector<Case> cases = {
      {"a negative eta_EI", {{"beam", "eta_EI", "-0.01"}}, "beam.eta_EI", "non-negative"},
      {"a NaN eta_EI", {{"beam", "eta_EI", "nan"}}, "beam.eta_EI", "got nan"},
      {"an eta_EI that is text", {{"beam", "eta_EI", "\"small\""}}, "beam.eta_EI", "expected a number"},
      {"an eta_EI that overdamps the first mode", {{"beam", "eta_EI", "10.0"}}, "beam.eta_EI", "overdamps"},
      {"fewer ratios than bending modes", {{"damping", "ratios", "[0.01]"}}, "damping.ratios", "3 bending modes"},
      {"a negative ratio", {{"damping", "ratios", "[0.01, -0.02, 0.0]"}}, "damping.ratios", "ratio 2 = -0.02"},
      {"a ratio of 1", {{"damping", "ratios", "[0.01, 0.02, 1.0]"}}, "damping.ratios", "[0, 1)"},
      {"a ratio in percent", {{"damping", "ratios", "[2.0, 2.0, 2.0]"}}, "damping.ratios", "0.02 is 2 %"},
      {"a NaN ratio", {{"damping", "ratios", "[0.01, nan, 0.0]"}}, "damping.ratios", "got nan"},
      {"no ratios", {{"damping", "ratios", "[]"}}, "damping.ratios", "at least one"},
      {"ratios that are no array", {{"damping", "ratios", "0.02"}}, "damping.ratios", "array of numbers"},
      {"an unknown damping key", {{"damping", "ratio", "[0.01, 0.02, 0.03]"}}, "damping.ratio", "unknown key"},
      {"modal ratios with the FE", {{"model", "method", "\"fe\""}, {"damping", "ratios", "[0.01, 0.02, 0.03]"}},
       "damping.ratios", "not defined for the FE"},
      // The field models carry both keys (docs/damping.md) and get the same checks.
      {"an overdamping eta_EI in a field model", {{"model", "method", "\"nonlinear\""}, {"beam", "eta_EI", "10.0"}},
       "beam.eta_EI", "overdamps"},
      {"fewer ratios than bending modes in a field model",
       {{"model", "method", "\"consistent\""}, {"damping", "ratios", "[0.01, 0.02]"}}, "damping.ratios",
       "3 bending modes"},
  };
  for (const Case& c : cases) {
    SceneText s = modal_scene();
    for (const auto& [table, key, value] : c.set) set(s, table, key, value);
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o = run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    expect_refused(c.what, o, {"scene.toml:" + std::to_string(lines[c.key]) + ": " + c.key, c.words});
  }
  // A flag that raises the bending modes past the ratios given: blamed on the ratios, naming the flag.
  SceneText s = modal_scene();
  set(s, "damping", "ratios", "[0.01, 0.02, 0.03]");
  std::map<std::string, int> lines;
  const std::string text = render(s, &lines);
  const Outcome o =
      run_case({"simulate", "scene.toml", "--bending", "5", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
  expect_refused("--bending above the ratios", o,
                 {"scene.toml:" + std::to_string(lines["damping.ratios"]) + ": damping.ratios", "--bending"});
}

// The static-correction family's refusals (issue 25, docs/scenes.md "mode_family"): each names
// its file:line and key, exits 2 and writes nothing.
TEST(BadInput, ModeFamilyIsRefusedByName) {
  struct Case {
    std::string what;
    std::vector<std::tuple<std::string, std::string, std::string>> set;  // table, key, value
    std::string words;
  };
  const std::vector<Case> cases = {
      {"an unknown family",
       {{"model", "mode_family", "\"free-free\""}},
       "expected cantilever or static-correction"},
      {"two shapes and one bending mode",
       {{"model", "mode_family", "\"static-correction\""},
        {"model", "bending", "1"},
        {"loads.torque", "at", "10.0"},
        {"loads.force", "at", "10.0"}},
       "at least 2 bending modes"},
      {"a field model with a torque inside the span",
       {{"model", "mode_family", "\"static-correction\""},
        {"model", "method", "\"nonlinear\""},
        {"loads.torque", "at", "5.0"}},
       "inside the span"},
  };
  for (const Case& c : cases) {
    SceneText s = modal_scene();
    for (const auto& [table, key, value] : c.set) set(s, table, key, value);
    std::map<std::string, int> lines;
    const std::string text = render(s, &lines);
    const Outcome o =
        run_case({"simulate", "scene.toml", "--out", "{work}/out", "--quiet"}, {{"scene.toml", text}});
    expect_refused(
        c.what, o,
        {"scene.toml:" + std::to_string(lines["model.mode_family"]) + ": model.mode_family", c.words});
  }
  // The flag: named in the message.
  SceneText s = modal_scene();
  set(s, "loads.torque", "at", "5.0");
  const Outcome o = run_case({"simulate", "scene.toml", "--method", "consistent", "--mode-family",
                              "static-correction", "--out", "{work}/out", "--quiet"},
                             {{"scene.toml", render(s)}});
  expect_refused("--mode-family with a field model and a torque inside the span", o,
                 {"--mode-family", "inside the span"});
}

// An acyclic chain of 18 scaled loads is not a loop: it runs.
TEST(BadInput, ALongChainOfScaledLoadsIsNotALoop) {
  SceneText s = modal_scene();
  s.erase(std::remove_if(s.begin(), s.end(), [](const auto& t) { return t.first == "loads.force"; }), s.end());
  std::string prev = "torque";
  for (int i = 1; i <= 18; ++i) {
    const std::string name = "f" + std::to_string(i);
    replace_table(s, "loads." + name,
                  {{"type", "\"force\""}, {"at", "0.0"}, {"direction", "\"n1\""}, {"history", "\"scaled\""},
                   {"of", "\"" + prev + "\""}, {"factor", "0.5"}});
    prev = name;
  }
  const Outcome o = run_case({"simulate", "scene.toml", "--out", "out", "--quiet"}, {{"scene.toml", render(s)}});
  EXPECT_EQ(o.status, 0) << o.err;
}

// A shell command's exit status.
int shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Issue 30, "Wrong behaviour": a FIFO as the scene blocked in open() and ignored SIGINT; a present
// run with t_end below fe.time_step was refused on a key it does not use; a hanging CXX left
// flexkane waiting for ever.
TEST(BadInput, FifoSceneTimeStepAndHangingCompiler) {
  const fs::path dir = scratch_root() / "fifo";
  fs::create_directories(dir);
  const std::string fifo = (dir / "scene.toml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::string cmd = "cd " + dir.string() + " && timeout 20 " + kExe + " simulate scene.toml --out out 2>err.txt";
  ++counts().tried;
  const int fifo_rc = shell(cmd);
  const std::string err = slurp(dir / "err.txt");
  if (fifo_rc == 2 && err.find("is a FIFO that nothing wrote into") != std::string::npos) ++counts().refused;
  EXPECT_EQ(fifo_rc, 2) << err;
  EXPECT_NE(err.find("scene.toml: is a FIFO that nothing wrote into"), std::string::npos) << err;
  // A FIFO a writer holds open but does not write: SIGINT stops the read (exit 130).
  cmd = "cd " + dir.string() + " && (exec 3<>scene.toml; " + kExe +
        " simulate scene.toml --out out 2>err2.txt & p=$!; sleep 1; kill -INT $p; wait $p)";
  EXPECT_EQ(shell(cmd), 130) << slurp(dir / "err2.txt");
  EXPECT_FALSE(fs::exists(dir / "out"));

  SceneText short_run = modal_scene();  // its fe.time_step is 1e-3 s
  set(short_run, "output", "t_end", "5e-4");
  set(short_run, "output", "interval", "1e-4");
  const Outcome o = run_case({"simulate", "scene.toml", "--out", "out", "--quiet"}, {{"scene.toml", render(short_run)}});
  EXPECT_EQ(o.status, 0) << o.err;

  // CXX that hangs: stopped after FLEXKANE_PROCESS_TIMEOUT, and the message says what.
  const fs::path cxx = dir / "hanging-cxx";
  std::ofstream(cxx) << "#!/bin/sh\nsleep 60\n";
  fs::permissions(cxx, fs::perms::owner_all);
  std::ofstream(dir / "modal.toml") << render(modal_scene());
  cmd = "cd " + dir.string() + " && FLEXKANE_CACHE_DIR=" + (dir / "cache").string() + " CXX=" + cxx.string() +
        " FLEXKANE_PROCESS_TIMEOUT=1 timeout 50 " + kExe + " simulate modal.toml --stretch 1 --bending 6 --out out2 --quiet 2>err3.txt";
  ++counts().tried;
  const int cxx_rc = shell(cmd);
  const std::string cxx_err = slurp(dir / "err3.txt");
  if (cxx_rc == 2 && cxx_err.find("did not finish within 1 s") != std::string::npos) ++counts().refused;
  EXPECT_EQ(cxx_rc, 2) << cxx_err;
  EXPECT_NE(cxx_err.find("flexkane: still waiting for '" + cxx.string()), std::string::npos) << cxx_err;  // what it waits for
  EXPECT_NE(cxx_err.find("hanging-cxx' did not finish within 1 s and was stopped (FLEXKANE_PROCESS_TIMEOUT"), std::string::npos)
      << cxx_err;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

// Issue 30 item 5 and "Also meant": a rerun into a run directory replaces it whole (no file of
// the earlier run stays beside the new ones); in a directory that holds the user's files too,
// only the run's files are replaced; a staging directory left by a killed run is removed by the
// next one.
TEST(BadInput, RunDirectoriesAreReplacedWhole) {
  const fs::path dir = scratch_root() / "rerun";
  fs::create_directories(dir);
  std::ofstream(dir / "scene.toml") << render(modal_scene());
  const std::string run = "cd " + dir.string() + " && " + kExe + " simulate scene.toml --quiet ";
  ASSERT_EQ(shell(run + "--out out --shape"), 0);
  ASSERT_TRUE(fs::exists(dir / "out/shape.csv"));
  const std::string first = slurp(dir / "out/history.csv");
  fs::create_directories(dir / ".out.tmp-999999999-left");  // a staging directory of a process that is gone
  std::ofstream(dir / ".out.tmp-999999999-left/history.csv") << "partial";
  ASSERT_EQ(shell(run + "--out out --t-end 0.02"), 0);
  EXPECT_FALSE(fs::exists(dir / "out/shape.csv")) << "a file of the earlier run beside the new ones";
  EXPECT_FALSE(fs::exists(dir / "out/loads.csv"));
  EXPECT_NE(slurp(dir / "out/history.csv"), first);
  EXPECT_NE(slurp(dir / "out/summary.json").find("\"samples\": 3"), std::string::npos) << slurp(dir / "out/summary.json");
  EXPECT_FALSE(fs::exists(dir / ".out.tmp-999999999-left"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".out.tmp-"), std::string::npos) << e.path();
  // The user's own files in --out are kept; the run's are replaced.
  std::ofstream(dir / "out/notes.txt") << "mine";
  ASSERT_EQ(shell(run + "--out out --shape"), 0);
  EXPECT_EQ(slurp(dir / "out/notes.txt"), "mine");
  EXPECT_EQ(slurp(dir / "out/history.csv"), first);
  EXPECT_TRUE(fs::exists(dir / "out/shape.csv"));
  ASSERT_EQ(shell(run + "--out out --t-end 0.02"), 0);
  EXPECT_FALSE(fs::exists(dir / "out/shape.csv"));
  EXPECT_EQ(slurp(dir / "out/notes.txt"), "mine");
}

// Issue 30, "Messages": plot said nothing of a run that was interrupted, or of a NaN it drew.
TEST(BadInput, PlotSaysARunWasInterruptedAndHeldNaN) {
  std::map<std::string, std::string> files = run_files();
  std::string& summary = files["run/summary.json"];
  const std::size_t at = summary.find("\"status\": \"ok\"");
  ASSERT_NE(at, std::string::npos) << summary;
  summary.replace(at, 14, "\"status\": \"interrupted\"");
  std::string& h = files["run/history.csv"];
  const std::size_t row = h.find('\n', h.find('\n') + 1) + 1;  // the second sample
  std::size_t field = row;
  for (int k = 0; k < 4; ++k) field = h.find(',', field) + 1;  // tip_lateral, the fifth column
  h.replace(field, h.find(',', field) - field, "nan");
  const Outcome o = run_case({"plot", "run", "--out", "{work}/out", "--no-animation"}, files);
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.err.find("was interrupted at t = "), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("history.csv holds values that are not finite numbers (1; the first: tip_lateral at t = 0.01"),
            std::string::npos)
      << o.err;
}

// Last (the suite's tests run in order): the counts the README quotes.
TEST(BadInput, ZCounts) {
  const Counts& c = counts();
  std::printf("bad input: %d tried, %d refused (exit 2, the key or flag named), %d with a file written; %d skipped as "
              "legitimate values\n",
              c.tried, c.refused, c.leaks, c.skipped);
  for (const auto& r : c.skip_reasons) std::printf("  skipped: %s\n", r.c_str());
  EXPECT_EQ(c.refused, c.tried);
  EXPECT_EQ(c.leaks, 0);
}

}  // namespace
