// A fuzz target for the scene reader (issue 13): a seeded random mutator over the corpus in
// tests/fuzz/corpus/ (the shipped scenes and hostile ones), which also sets and adds the keys of
// distributed loads (type = "distributed", direction, from, to; issue 30). For every mutant the reader either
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
const char* const kTokens[] = {"nan",
                               "inf",
                               "-inf",
                               "0",
                               "-1",
                               "1e300",
                               "4294967298",
                               "-9223372036854775808",
                               "\"\"",
                               "\"x\"",
                               "true",
                               "[]",
                               "{}",
                               "1e-320",
                               "0.0",
                               "2.5",
                               "[nan]",
                               "\"scaled\"",
                               "\"torque\"",
                               "\"force\"",
                               "\"prescribed\"",
                               "\"table\"",
                               "\"quasi-static\"",
                               "\"fe\"",
                               "\"distributed\"",
                               "\"a1\"",
                               "\"n2\"",
                               "\"a3\"",
                               "1.2",
                               "0.4",
                               "12",
                               "-0.0",
                               // a tapered beam's tables (issue 27): out of order, out of the beam, short, uneven
                               "{ s = [0.0, 1.0], value = [1.0, 2.0] }",
                               "{ s = [1.0, 0.0], value = [1.0, 1.0] }",
                               "{ s = [0.0, 1e300], value = [1.0, 1.0] }",
                               "{ s = [0.0], value = [1.0] }",
                               "{ s = [0.0, 1.0], value = [1.0] }",
                               "{ s = [0.0, 1.0], value = [0.0, -1.0] }",
                               "[0.0, 5.0, 5.0]",
                               "[1.0, nan]"};
const char* const kLines[] = {"[beam]",    "[model]", "[loads.x]", "[initial]", "[motion]", "[integrator]",
                              "[output]",  "[fe]",    "[[beam]]",  "of = \"x\"", "history = \"scaled\"",
                              "type = \"prescribed\"", "[motion.angle]", "x = 1", "\xff\xfe", "#", "="};
// A distributed load's keys (issue 27: type = "distributed", direction, from, to), each value
// drawn from kSpanValues or kDirections: spans inside, across, outside and reversed on the beam.
const char* const kSpanKeys[] = {"from", "to", "direction", "type", "at", "on"};
const char* const kSpanValues[] = {"0", "0.4",    "1.2", "10",  "11",    "-1", "0.0",
                                   "5", "1e-300", "nan", "inf", "\"x\"", "[1]"};
const char* const kDirections[] = {"\"a1\"", "\"a2\"",          "\"n1\"",  "\"n2\"",
                                   "\"a3\"", "\"distributed\"", "\"hub\"", "1"};

class Mutator {
 public:
  explicit Mutator(unsigned seed) : rng_(seed) {}

  std::string mutate(std::string s) {
    const int rounds = 1 + pick(4);
    for (int r = 0; r < rounds; ++r) {
      switch (pick(10)) {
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
        case 8:  // a distributed load's key set (or added) in a load table
          s = set_span_key(s);
          break;
        case 9: {  // a distributed load added, its span and direction drawn
          s += "\n[loads.span" + std::to_string(pick(3)) +
               "]\ntype = \"distributed\"\ndirection = " + kDirections[pick(std::size(kDirections))] +
               "\nfrom = " + kSpanValues[pick(std::size(kSpanValues))] +
               "\nto = " + kSpanValues[pick(std::size(kSpanValues))] +
               "\nhistory = \"constant\"\nvalue = 1.5\n";
          break;
        }
      }
    }
    return s;
  }

 private:
  // One of kSpanKeys set to a drawn value right after a [loads.*] header (a repeated key when the
  // table has it already: refused as TOML).
  std::string set_span_key(std::string s) {
    std::vector<std::size_t> tables;
    for (std::size_t at = s.find("[loads."); at != std::string::npos; at = s.find("[loads.", at + 1))
      tables.push_back(at);
    if (tables.empty()) return s;
    const std::size_t header = tables[pick(tables.size())];
    const std::size_t eol = s.find('\n', header);
    if (eol == std::string::npos) return s;
    const std::string key = kSpanKeys[pick(std::size(kSpanKeys))];
    const bool word = key == "direction" || key == "type" || key == "on";
    const std::string value =
        word ? kDirections[pick(std::size(kDirections))] : kSpanValues[pick(std::size(kSpanValues))];
    // The key's own line when the table has one (its value replaced), else a new line.
    const std::size_t next = s.find("\n[", eol);
    const std::size_t own = s.find("\n" + key + " =", eol);
    if (own != std::string::npos && (next == std::string::npos || own < next)) {
      const std::size_t end = std::min(s.find('\n', own + 1), s.size());
      s.replace(own + 1, end - own - 1, key + " = " + value);
    } else {
      s.insert(eol + 1, key + " = " + value + "\n");
    }
    return s;
  }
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
  // Distributed loads (docs/scenes.md, docs/systems.md): a span on the beam, 0 <= from < to <= L,
  // along a1, a2, n1 or n2, never on the hub; not with the field models; one span for a modal method.
  const flexkane::Load* first_span = nullptr;
  for (const auto& l : s.loads) {
    if (l.kind != flexkane::Load::Kind::distributed) continue;
    ASSERT_TRUE(in(l.from, 0, b.L) && in(l.to, 0, b.L) && l.from < l.to)
        << "loads." << l.name << ": span [" << l.from << ", " << l.to << "] on a beam of " << b.L << " m";
    const int d = static_cast<int>(l.direction);
    ASSERT_TRUE(d >= static_cast<int>(flexkane::Direction::n1) &&
                d <= static_cast<int>(flexkane::Direction::a2))
        << "loads." << l.name << ".direction";
    ASSERT_FALSE(l.on_hub) << "loads." << l.name << ": a distributed load on the hub";
    ASSERT_FALSE(s.method == flexkane::Method::consistent || s.method == flexkane::Method::nonlinear)
        << "loads." << l.name << " with method " << flexkane::to_string(s.method);
    if (!first_span) first_span = &l;
    if (flexkane::is_modal(s.method)) {
      ASSERT_TRUE(l.from == first_span->from && l.to == first_span->to) << "two spans with a modal method";
    }
  }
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
  long accepted = 0, refused = 0, accepted_spans = 0;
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
      const Scene scene = flexkane::parse_scene(text, "mutant.toml");
      expect_usable(scene);
      ++accepted;
      accepted_spans += std::any_of(scene.loads.begin(), scene.loads.end(), [](const flexkane::Load& l) {
        return l.kind == flexkane::Load::Kind::distributed;
      });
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
  std::printf("scene fuzz: %ld accepted (%ld with a distributed load), %ld refused with InputError\n",
              accepted, accepted_spans, refused);
  EXPECT_GT(accepted_spans, 0) << "the mutator should leave some distributed loads valid";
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
