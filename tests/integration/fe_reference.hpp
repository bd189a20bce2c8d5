// The FE reference the field-model tests compare against (test_field_vs_fe,
// test_nonlinear_vs_fe): a shipped scene, and its converged FE run.
#pragma once

#include <string>

#include "flexkane/fe.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::test {

inline Scene shipped_scene(const std::string& name) {
  return load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/" + name + ".toml");
}

// 16 elements and a 0.25 ms step. Measured against 80 elements at the same step (flexkane
// simulate --method fe --elements 80 --fe-step 2.5e-4): 1e-6 m on Problem 1 case 2's tip and
// path, 9e-5 m (tip) and 2e-5 m (path) on Problem 2 -- far below the differences the tests
// assert; the FE's default (40 elements, 1 ms) is itself 0.04 m off on Problem 1 case 2.
inline RunResult converged_fe(Scene s) {
  s.method = Method::fe;
  s.fe.elements = 16;
  s.fe.time_step = 2.5e-4;
  return fe::simulate(s);
}

}  // namespace flexkane::test
