// Scenes: bad input names file, key, line and what was expected. (The shipped scenes are read
// by tests/integration/test_shipped_scenes.cpp.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/result.hpp"

#include "flexkane/scene_io.hpp"

namespace {

using flexkane::Scene;
using flexkane::SceneError;

// A minimal valid scene, then one defect at a time.
const std::string kGood = R"(
[beam]
rho = 1.0
EI = 500.0
EA = 1.0e4
L = 10.0
[loads.torque]
type = "torque"
at = 0.0
history = "constant"
value = 1.0
)";

std::string error_of(const std::string& text) {
  try {
    flexkane::parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneIo, GoodSceneParses) { EXPECT_EQ(error_of(kGood), "(no error)"); }

TEST(SceneIo, UnknownTableOrKey) {
  EXPECT_EQ(error_of(kGood + "[nonsense]\nx = 1\n").rfind("bad.toml:12: nonsense: unknown key", 0), 0u) << error_of(kGood + "[nonsense]\nx = 1\n");
  const std::string e = error_of(kGood + "[output]\nt_ende = 3.0\n");
  EXPECT_NE(e.find("bad.toml:13: output.t_ende: unknown key; expected one of: interval, max_samples, t_end"), std::string::npos) << e;
}

TEST(SceneIo, MissingValue) {
  std::string text = kGood;
  text.replace(text.find("rho = 1.0\n"), 10, "");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("bad.toml:2: beam.rho: missing; expected the mass per unit length rho (kg/m)"), std::string::npos) << e;
}

TEST(SceneIo, WrongType) {
  std::string text = kGood;
  text.replace(text.find("L = 10.0"), 8, "L = \"ten\"");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("bad.toml:6: beam.L: expected a number"), std::string::npos) << e;
}

TEST(SceneIo, NonPhysicalValues) {
  std::string text = kGood;
  text.replace(text.find("rho = 1.0"), 9, "rho = -1.0");
  EXPECT_NE(error_of(text).find("bad.toml:3: beam.rho: expected a positive mass per unit length (kg/m); got -1"), std::string::npos)
      << error_of(text);
  text = kGood;
  text.replace(text.find("at = 0.0"), 8, "at = 12.0");
  EXPECT_NE(error_of(text).find("bad.toml:9: loads.torque.at: expected a location on the beam, in [0, L] = [0, 10] m; got 12"),
            std::string::npos)
      << error_of(text);
  EXPECT_NE(error_of(kGood + "[model]\nbending = 0\n").find("bad.toml:13: model.bending: expected 1..40 bending modes; got 0"),
            std::string::npos)
      << error_of(kGood + "[model]\nbending = 0\n");
  EXPECT_NE(error_of(kGood + "[model]\nstretch = -1\n").find("model.stretch: expected 0..40"), std::string::npos);
  EXPECT_NE(error_of(kGood + "[model]\nmethod = \"magic\"\n").find("model.method: 'magic'; expected present"), std::string::npos);
}

// Error control stays on: rtol outside [1e-15, 0.1] is refused (issue 29: removing this check
// passed every test).
TEST(SceneIo, RtolOutsideItsRangeIsRefused) {
  for (const char* v : {"0.5", "1e-16", "0.0"}) {
    const std::string e = error_of(kGood + "[integrator]\nrtol = " + v + "\n");
    EXPECT_NE(e.find("bad.toml:13: integrator.rtol: expected a relative tolerance in [1e-15, 0.1]"), std::string::npos) << e;
  }
  EXPECT_EQ(error_of(kGood + "[integrator]\nrtol = 0.1\n"), "(no error)");
}

TEST(SceneIo, NotToml) {
  const std::string e = error_of("[beam\nrho = 1\n");
  EXPECT_EQ(e.rfind("bad.toml:1: not valid TOML", 0), 0u) << e;
}

TEST(SceneIo, ScaledLoadMustReferToAnotherLoad) {
  const std::string e = error_of(kGood + "[loads.push]\ntype = \"force\"\nat = 0.0\ndirection = \"n1\"\nhistory = \"scaled\"\nof = \"tork\"\nfactor = 0.1\n");
  EXPECT_NE(e.find("loads.push.of: 'tork' is not another load of this scene"), std::string::npos) << e;
}

TEST(SceneIo, DimensionlessBeamWithAlpha) {
  std::string text = kGood;
  text.replace(text.find("EA = 1.0e4"), 10, "alpha = 44.721359549995796");  // sqrt(2000), Problem 2
  const Scene s = flexkane::parse_scene(text, "alpha.toml");
  EXPECT_NEAR(s.beam.EA, 1e4, 1e-8);
  EXPECT_NEAR(s.beam.slenderness(), std::sqrt(2000.0), 1e-12);
}

// Issue 30 item 1: toml++ recurses once per table level while it parses, so a key 50 000 levels
// deep (a 100 kB scene) overflowed the stack (exit 139). The depth is bounded before parsing,
// wherever the levels come from: dotted keys, table headers, inline tables, arrays.
TEST(SceneIo, DeepKeysAreRefusedBeforeParsing) {
  std::string deep;
  for (int i = 0; i < 50000; ++i) deep += i ? ".x" : "x";
  std::string e = error_of(deep + " = 1\n");
  EXPECT_NE(e.find("bad.toml:1: keys nested "), std::string::npos) << e.substr(0, 300);
  EXPECT_NE(e.find("expected at most 32"), std::string::npos) << e.substr(0, 300);
  e = error_of(kGood + "[" + deep + "]\n");
  EXPECT_NE(e.find("bad.toml:12: keys nested"), std::string::npos) << e.substr(0, 300);
  std::string inline_deep = "a = ";
  for (int i = 0; i < 40; ++i) inline_deep += "{b.c = ";
  e = error_of(inline_deep + "1" + std::string(40, '}') + "\n");
  EXPECT_NE(e.find("keys nested"), std::string::npos) << e.substr(0, 300);
  // 33 levels from a header and a dotted key together; 32 are read (and refused as unknown keys).
  std::string header = "[a", key = "b";
  for (int i = 0; i < 15; ++i) header += ".h", key += ".k";
  EXPECT_NE(error_of(header + "]\n" + key + ".z = 1\n").find("keys nested 33 levels"), std::string::npos)
      << error_of(header + "]\n" + key + ".z = 1\n");
  EXPECT_NE(error_of(header + "]\n" + key + " = 1\n").find("a: unknown key"), std::string::npos)
      << error_of(header + "]\n" + key + " = 1\n");
  // Dots in strings, comments and numbers are not levels: a long table of floats reads.
  std::string times = "[0.0", values = "[0.5";
  for (int i = 1; i < 5000; ++i) times += ", " + std::to_string(i) + ".5", values += ", 1.25";
  const std::string table = kGood + "[loads.t2]\ntype = \"torque\"\nat = 0.0 # a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r.s.t.u.v.w.x.y.z.a.b.c.d.e.f.g\n" +
                            "history = \"table\"\ntimes = " + times + "]\nvalues = " + values + "]\n" +
                            "[\"a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r.s.t.u.v.w.x.y.z.a.b.c.d.e.f.g.h\"]\n";
  EXPECT_NE(error_of(table).find("a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r.s.t.u.v.w.x.y.z.a.b.c.d.e.f.g.h: unknown key"),
            std::string::npos)
      << error_of(table).substr(0, 300);
}

// A scene of n loads, each force scaled from the one before, the first from the torque.
std::string chain_scene(int n, bool loop = false) {
  std::string s = kGood;
  for (int i = 1; i <= n; ++i)
    s += "[loads.f" + std::to_string(i) + "]\ntype = \"force\"\nat = 0.0\ndirection = \"n1\"\nhistory = \"scaled\"\nof = \"" +
         (i == 1 ? (loop ? "f" + std::to_string(n) : std::string("torque")) : "f" + std::to_string(i - 1)) + "\"\nfactor = 0.5\n";
  return s;
}

// Issue 30 item 2: a chain of scaled loads is resolved once, in time linear in the loads (2 000
// loads took 15 s to read, then re-resolved on every right-hand side), and the count is bounded.
TEST(SceneIo, ScaledChainsResolveOnceAndTheCountIsBounded) {
  const Scene s = flexkane::parse_scene(chain_scene(999), "chain.toml");
  ASSERT_EQ(s.loads.size(), 1000u);
  const std::vector<flexkane::ResolvedHistory> r = flexkane::resolve_loads(s);
  ASSERT_EQ(r.size(), 1000u);
  for (std::size_t i = 0; i < s.loads.size(); ++i) {
    const int depth = s.loads[i].name == "torque" ? 0 : std::stoi(s.loads[i].name.substr(1));
    EXPECT_EQ(r[i].history, &s.loads.back().history) << s.loads[i].name;  // "torque", last in key order
    EXPECT_EQ(r[i].history->kind, flexkane::TimeHistory::Kind::constant) << s.loads[i].name;
    EXPECT_EQ(r[i].factor, std::ldexp(1.0, -depth)) << s.loads[i].name;
    EXPECT_EQ(flexkane::load_value(s, s.loads[i], 1.0), std::ldexp(1.0, -depth)) << s.loads[i].name;
  }
  std::string e = error_of(chain_scene(1000));
  EXPECT_NE(e.find("bad.toml:7: loads: a scene of 1001 loads; expected at most 1000"), std::string::npos) << e;
  e = error_of(chain_scene(999, /*loop=*/true));
  EXPECT_NE(e.find("loads.f1.of: the scaled loads form a loop (f1 -> f999 -> f998 -> f997 -> ... 993 more ... -> f3 -> f2 -> f1)"), std::string::npos) << e.substr(0, 300);
  // Built in code (the sweeps, Python): resolve_loads refuses the same loop and unknown sources.
  Scene code = flexkane::parse_scene(chain_scene(3), "chain.toml");
  code.loads[1].history.source = "f3";
  EXPECT_THROW(flexkane::resolve_loads(code), flexkane::ModelError);
  code.loads[1].history.source = "nowhere";
  EXPECT_THROW(flexkane::resolve_loads(code), flexkane::ModelError);
}

// Issue 30 item 6: a path that is not UTF-8 in a summary (a kernel set's directory) made
// writing it throw json type_error.316 after the run, losing it; written with U+FFFD instead.
TEST(SceneIo, SummaryWithANonUtf8PathIsWritten) {
  flexkane::RunResult r;
  r.ok = true;
  r.method = "present";
  r.extra["kernel"] = std::string("k\xff");
  r.history.columns = {"t"};
  r.history.rows = {{0.0}};
  const std::string dir = ::testing::TempDir() + "flexkane-non-utf8-summary";
  std::filesystem::remove_all(dir);
  flexkane::write_run(dir, r);
  std::ifstream in(dir + "/summary.json");
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"kernel\": \"k\xef\xbf\xbd\""), std::string::npos) << text.str();
  std::filesystem::remove_all(dir);
}

// Issue 30 item 9: 1e8 samples needed about 50 GB, and the run ended in "out of memory" after
// its work. The memory is bounded before the run starts, saying how much and why.
TEST(SceneIo, HistoryTooLargeForMemoryIsRefusedUpFront) {
  const double machine = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (machine > 40e9) GTEST_SKIP() << "this machine has " << machine / 1e9 << " GB: 1e8 samples (52 GB) would fit";
  const std::string e = error_of(kGood + "[output]\nt_end = 999999.98\ninterval = 0.01\nmax_samples = 100000000\n");
  EXPECT_NE(e.find("bad.toml:13: output.t_end: t_end / interval gives 9999999"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find(" samples, which a run holds in memory until it writes them: about 5"), std::string::npos) << e;
  EXPECT_NE(e.find("GB, more than the "), std::string::npos) << e;
  EXPECT_EQ(error_of(kGood + "[output]\nt_end = 9999.98\ninterval = 0.01\nmax_samples = 1000000\n"), "(no error)");
}

}  // namespace
