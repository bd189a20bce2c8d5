// --modes auto (runtime/src/mode_selection.cpp; docs/stepper_choice.md): a comparison that was
// not made is reported as such (issue 30, item 3: at the mode caps the skipped neighbours used
// to leave the set "converged" with neighbours that "agree within 1e-09 m").
#include <gtest/gtest.h>

#include <string>

#include "flexkane/mode_selection.hpp"
#include "flexkane/scene_io.hpp"

namespace {

using flexkane::ModeChoice;
using flexkane::Scene;

Scene scene(const std::string& name) { return flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name); }

// Problem 1 case 2 at a tolerance no bending set meets: the search walks to the caps (0 stretch,
// 2 bending here), where both larger neighbours lie beyond them.
TEST(ModeSelection, NeighboursBeyondTheCapsAreUncheckedNotAgreeing) {
  Scene s = scene("problem1_case2.toml");
  s.output.t_end = 0.3;
  const ModeChoice c = flexkane::choose_modes(s, 1e-9, {}, 0, 2);
  EXPECT_EQ(c.stretch, 0);
  EXPECT_EQ(c.bending, 2);
  EXPECT_FALSE(c.converged) << c.why;
  EXPECT_NE(c.why.find("not checked"), std::string::npos) << c.why;
  EXPECT_EQ(c.why.find("agree with it"), std::string::npos) << c.why;
  int unchecked = 0;  // of the chosen set (0x1's 1x1 lies beyond the stretch cap too)
  for (const auto& cmp : c.comparisons)
    if (!cmp.checked && cmp.stretch == 0 && cmp.bending == 2) {
      ++unchecked;
      EXPECT_TRUE(cmp.other_stretch > 0 || cmp.other_bending > 2) << cmp.other_stretch << "x" << cmp.other_bending;
    }
  EXPECT_EQ(unchecked, 2);
  flexkane::ModeSelection sel;
  sel.tol = 1e-9;
  sel.modes = c;
  const nlohmann::json record = flexkane::mode_selection_record(sel);
  EXPECT_FALSE(record["converged"].get<bool>());
  int reported = 0;
  for (const auto& cmp : record["comparisons"])
    if (!cmp["checked"].get<bool>() && cmp["set"] == "0x2") {
      ++reported;
      EXPECT_FALSE(cmp.contains("max_tip_difference_m")) << cmp.dump();
    }
  EXPECT_EQ(reported, 2);
}

// One neighbour within the caps agrees, the other lies beyond them: still no claim.
TEST(ModeSelection, OneCheckedNeighbourIsNotConvergence) {
  Scene s = scene("problem1_case2.toml");
  s.output.t_end = 0.3;
  const ModeChoice c = flexkane::choose_modes(s, 1.0, {}, 0, 10);  // 1 m: any two sets agree
  EXPECT_EQ(c.stretch, 0);
  EXPECT_EQ(c.bending, 1);
  EXPECT_FALSE(c.converged) << c.why;
  EXPECT_NE(c.why.find("1x1 unchecked"), std::string::npos) << c.why;
  // Within the caps both neighbours run, and agreement is convergence.
  const ModeChoice free = flexkane::choose_modes(s, 1.0, {});
  EXPECT_TRUE(free.converged) << free.why;
}

}  // namespace
