// The paper's test problems for the FE tests (Seo & Yoo 2002, Table 1 and Eqs. 68-71): the
// shipped scenes/ files, with method = "fe".
#pragma once

#include "flexkane/scene.hpp"

namespace flexkane::fe_test {

// Problem 1 (torque Eq. 68 as printed, Tmax 150 N m, t_f 10 s) with the torque at dT (case 1: L,
// case 2: 0, case 3: L/2). 15 s.
Scene problem1(double dT);
// Problem 2 (torque Eq. 69, force R = T/10 along n1, both at the left end, theta0 = atan2(8, 6)).
// 15 s.
Scene problem2();

}  // namespace flexkane::fe_test
