// A fuzz target for the scene reader (issue 13): a seeded random mutator over the corpus in
// tests/fuzz/corpus/ (the shipped scenes and hostile ones). For every mutant the reader either
// returns a scene that passes validate_scene and evaluates to finite loads, or throws the typed
// InputError; it never crashes, never throws anything else. Bounded: FLEXKANE_FUZZ_ITERATIONS
// mutants (default 10000, a second; under ASan+UBSan in .ci/run too), seed
// FLEXKANE_FUZZ_SEED (default 1; printed, so a failure can be replayed). A failing mutant is
// written beside the test's working directory as scene-fuzz-failure-SEED-N.toml.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flexkane/scene_io.hpp"

namespace fs = std::filesystem;
using flexkane::InputError;
using flexkane::Scene;

namespace {

std::vector<std::string> corpus() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(FLEXKANE_SOURCE_DIR) / "tests/fuzz/corpus"))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());  // the order, and so the run, does not depend on the file system
  std::vector<std::string> texts;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream o;
    o << in.rdbuf();
    texts.push_back(o.str());
  }
  return texts;
}

long env_number(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

// Tokens a hostile user types where a value goes.
const char* const kTokens[] = {"nan", "inf", "-inf", "0", "-1", "1e300", "4294967298", "-9223372036854775808",
                               "\"\"", "\"x\"", "true", "[]", "{}", "1e-320", "0.0", "2.5", "[nan]", "\"scaled\"",
                               "\"torque\"", "\"force\"", "\"prescribed\"", "\"table\"", "\"quasi-static\"", "\"fe\"",
                               // a tapered beam's tables (issue 27): out of order, out of the beam, short, uneven
                               "{ s = [0.0, 1.0], value = [1.0, 2.0] }", "{ s = [1.0, 0.0], value = [1.0, 1.0] }",
                               "{ s = [0.0, 1e300], value = [1.0, 1.0] }", "{ s = [0.0], value = [1.0] }",
                               "{ s = [0.0, 1.0], value = [1.0] }", "{ s = [0.0, 1.0], value = [0.0, -1.0] }",
                               "[0.0, 5.0, 5.0]", "[1.0, nan]"};
const char* const kLines[] = {"[beam]",    "[model]", "[loads.x]", "[initial]", "[motion]", "[integrator]",
                              "[output]",  "[fe]",    "[[beam]]",  "of = \"x\"", "history = \"scaled\"",
                              "type = \"prescribed\"", "[motion.angle]", "x = 1", "\xff\xfe", "#", "="};

class Mutator {
 public:
  explicit Mutator(unsigned seed) : rng_(seed) {}

  std::string mutate(std::string s) {
    const int rounds = 1 + pick(4);
    for (int r = 0; r < rounds; ++r) {
      switch (pick(8)) {
        case 0:  // a value replaced by a hostile token
        case 1: {
          const std::size_t eq = find_near(s, '=');
          if (eq == std::string::npos) break;
          const std::size_t end = std::min(s.find('\n', eq), s.size());
          s.replace(eq + 1, end - eq - 1, std::string(" ") + kTokens[pick(std::size(kTokens))]);
          break;
        }
        case 2:  // a byte changed
          if (!s.empty()) s[pick(s.size())] = static_cast<char>(pick(256));
          break;
        case 3: {  // a range deleted
          if (s.empty()) break;
          const std::size_t at = pick(s.size());
          s.erase(at, pick(std::min<std::size_t>(64, s.size() - at) + 1));
          break;
        }
        case 4: {  // a range duplicated (repeated keys and tables)
          if (s.empty()) break;
          const std::size_t at = pick(s.size());
          const std::string part = s.substr(at, pick(200) + 1);
          s.insert(pick(s.size() + 1), part);
          break;
        }
        case 5:  // a line inserted
          s.insert(line_start(s), std::string(kLines[pick(std::size(kLines))]) + "\n");
          break;
        case 6:  // truncated
          if (!s.empty()) s.resize(pick(s.size()));
          break;
        case 7: {  // a digit changed (numbers near their bounds)
          const std::size_t at = find_near(s, '0', '9');
          if (at != std::string::npos) s[at] = static_cast<char>('0' + pick(10));
          break;
        }
      }
    }
    return s;
  }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  std::size_t find_near(const std::string& s, char lo, char hi = 0) {
    if (s.empty()) return std::string::npos;
    if (!hi) hi = lo;
    const std::size_t start = pick(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::size_t k = (start + i) % s.size();
      if (s[k] >= lo && s[k] <= hi) return k;
    }
    return std::string::npos;
  }
  std::size_t line_start(const std::string& s) {
    if (s.empty()) return 0;
    const std::size_t at = pick(s.size());
    const std::size_t nl = s.rfind('\n', at);
    return nl == std::string::npos ? 0 : nl + 1;
  }
  std::mt19937 rng_;
};

// Every accepted value within the documented ranges (README "Scenes", scene.hpp), checked here
// on their own rather than by validate_scene again (issue 29): removing a range check from the
// reader makes an accepted mutant fail these.
void expect_in_documented_ranges(const Scene& s) {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  const auto& b = s.beam;
  ASSERT_TRUE(b.rho > 0 && b.L > 0 && b.EA > 0 && b.EI > 0 && std::isfinite(b.rho * b.L * b.EA * b.EI)) << "beam";
  ASSERT_TRUE(s.stretch >= 0 && s.stretch <= 40 && s.bending >= 1 && s.bending <= 40) << "mode counts";
  const auto& i = s.integrator;
  ASSERT_TRUE(in(i.rtol, 1e-15, 0.1)) << "integrator.rtol = " << i.rtol;
  ASSERT_TRUE(in(i.atol, 0, 1)) << "integrator.atol = " << i.atol;
  ASSERT_TRUE(i.first_step > 0 && in(i.step_floor, 1e-300, i.first_step)) << "steps";
  ASSERT_TRUE(i.step_budget >= 1 && i.step_budget <= flexkane::kMaxStepBudget) << "integrator.step_budget";
  ASSERT_TRUE(i.rcond_floor >= 0 && i.rcond_floor < 1) << "integrator.rcond_floor";
  const auto& o = s.output;
  ASSERT_TRUE(in(o.t_end, 1e-300, 1e15) && in(o.interval, 1e-300, o.t_end)) << "output";
  ASSERT_TRUE(o.max_samples >= 1 && o.max_samples <= flexkane::kMaxSamplesLimit) << "output.max_samples";
  ASSERT_LE(std::floor(o.t_end / o.interval) + 1, static_cast<double>(o.max_samples)) << "samples";
  const auto& f = s.fe;
  ASSERT_TRUE(f.elements >= 1 && f.elements <= flexkane::kMaxElements) << "fe.elements";
  ASSERT_TRUE(in(f.rho_infinity, 0, 1) && f.time_step > 0 && f.newton_tol > 0 && f.newton_tol <= 0.1) << "fe";
  ASSERT_TRUE(f.newton_max_iterations >= 1 && f.newton_max_iterations <= flexkane::kMaxNewtonIterations) << "fe";
  ASSERT_TRUE(f.shear_factor > 0 && f.shear_factor <= 10 && f.poisson > -1 && f.poisson <= 0.5) << "fe";
  ASSERT_LE(s.loads.size(), flexkane::kMaxLoads);
  for (const auto& l : s.loads) ASSERT_TRUE(in(l.location, 0, b.L)) << "loads." << l.name << ".at";
  for (double v : {s.initial.x, s.initial.y, s.initial.theta, s.initial.vx, s.initial.vy, s.initial.omega})
    ASSERT_TRUE(std::isfinite(v)) << "initial";
}

// What a scene the reader accepted must satisfy: the documented ranges, and its loads and
// breakpoints are finite numbers over the run.
void expect_usable(const Scene& s) {
  expect_in_documented_ranges(s);
  if (::testing::Test::HasFatalFailure()) return;
  for (const double t : flexkane::load_breakpoints(s, s.output.t_end)) ASSERT_TRUE(std::isfinite(t));
  for (const auto& l : s.loads)
    for (double t : {0.0, 0.5 * s.output.t_end, s.output.t_end}) {
      const double v = flexkane::load_value(s, l, t);
      ASSERT_TRUE(std::isfinite(v)) << "load " << l.name << " at t = " << t << " is " << v;
    }
}

TEST(SceneFuzz, ReaderReturnsAValidSceneOrThrowsInputError) {
  const std::vector<std::string> texts = corpus();
  ASSERT_GE(texts.size(), 10u) << "the corpus is tests/fuzz/corpus/*.toml";
  const long iterations = env_number("FLEXKANE_FUZZ_ITERATIONS", 10000);
  const unsigned seed = static_cast<unsigned>(env_number("FLEXKANE_FUZZ_SEED", 1));
  std::printf("scene fuzz: seed %u, %ld mutants of %zu corpus files\n", seed, iterations, texts.size());
  Mutator mutator(seed);
  long accepted = 0, refused = 0;
  // The unmutated corpus first: the shipped scenes are good.
  for (std::size_t i = 0; i < texts.size(); ++i) {
    try {
      expect_usable(flexkane::parse_scene(texts[i], "corpus.toml"));
    } catch (const InputError&) {
    }
  }
  for (long n = 0; n < iterations; ++n) {
    const std::string& base = texts[static_cast<std::size_t>(n) % texts.size()];
    const std::string text = mutator.mutate(base);
    std::string failure;
    try {
      expect_usable(flexkane::parse_scene(text, "mutant.toml"));
      ++accepted;
    } catch (const InputError& e) {
      ++refused;
      if (std::string(e.what()).empty()) failure = "an InputError without a message";
    } catch (const std::exception& e) {
      failure = std::string("threw ") + typeid(e).name() + ": " + e.what();
    } catch (...) {
      failure = "threw something that is not a std::exception";
    }
    if (::testing::Test::HasFatalFailure() && failure.empty()) failure = "an accepted scene that is not usable";
    if (!failure.empty()) {
      const std::string name = "scene-fuzz-failure-" + std::to_string(seed) + "-" + std::to_string(n) + ".toml";
      std::ofstream(name, std::ios::binary) << text;
      FAIL() << "mutant " << n << " (seed " << seed << "): " << failure << "; written to " << name;
    }
  }
  std::printf("scene fuzz: %ld accepted, %ld refused with InputError\n", accepted, refused);
  EXPECT_GT(refused, 0);
  EXPECT_GT(accepted, 0) << "the mutator should leave some scenes valid";
}

// The corpus's hostile files are all refused; its shipped scenes all read.
TEST(SceneFuzz, CorpusHostileFilesAreRefused) {
  for (const auto& e : fs::directory_iterator(fs::path(FLEXKANE_SOURCE_DIR) / "tests/fuzz/corpus")) {
    const std::string name = e.path().filename().string();
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream o;
    o << in.rdbuf();
    const bool hostile = name.rfind("hostile_", 0) == 0 && name != "hostile_long_chain.toml";
    try {
      flexkane::parse_scene(o.str(), name);
      EXPECT_FALSE(hostile) << name << " was accepted";
    } catch (const InputError& err) {
      EXPECT_TRUE(hostile) << name << ": " << err.what();
    }
  }
}

}  // namespace
