// Scenes: bad input names file, key, line and what was expected. (The shipped scenes are read
// by tests/integration/test_shipped_scenes.cpp.)
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
