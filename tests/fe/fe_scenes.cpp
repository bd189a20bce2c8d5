#include "fe_scenes.hpp"

#include <string>

#include "flexkane/scene_io.hpp"

namespace flexkane::fe_test {

namespace {
Scene shipped(const std::string& file) {
  Scene s = load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + file);
  s.method = flexkane::Method::fe;
  return s;
}
}  // namespace

Scene problem1(double dT) {
  Scene s = shipped("problem1_case2.toml");
  s.loads[0].location = dT;
  return s;
}

Scene problem2() { return shipped("problem2.toml"); }

}  // namespace flexkane::fe_test
