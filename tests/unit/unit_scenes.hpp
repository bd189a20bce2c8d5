// Scenes written inside the unit tests, so that a unit test does not depend on the shipped
// scenes/ files (those are read by tests/integration/test_shipped_scenes.cpp).
#pragma once

#include "flexkane/scene_io.hpp"

namespace flexkane::test {

// Problem 2's beam and loads (paper Table 1, Eqs. 69-71), as scenes/problem2.toml gives them.
inline Scene problem2() {
  return parse_scene(R"(
[beam]
rho = 1.0
E = 1.0e9
S = 1.0e-5
I = 5.0e-7
L = 10.0
[model]
method = "present"
stretch = 2
bending = 3
[loads.torque]
type = "torque"
at = 0.0
history = "smooth-trapezoid"
max = 40.0
rise = 2.0
duration = 5.0
[loads.force]
type = "force"
at = 0.0
direction = "n1"
history = "scaled"
of = "torque"
factor = 0.1
[initial]
theta = 0.9272952180016122
[integrator]
stepper = "rkf45"
rtol = 1.0e-8
atol = 1.0e-10
[output]
t_end = 15.0
interval = 0.01
)",
                     "problem2 (unit test scene)");
}

}  // namespace flexkane::test
