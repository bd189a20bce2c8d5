// The paper's test problems as Scene structs (Seo & Yoo 2002, Table 1 and Eqs. 68-71; SPEC "The
// paper's test problems"), built in code for the FE tests while the TOML reader is written elsewhere.
#include <cmath>

#include "flexkane/scene.hpp"

namespace flexkane::fe_test {

// Problem 1: rho 1.2 kg/m, E 70 GPa, L 10 m, S 4e-4 m^2, I 2e-7 m^4; torque Eq. 68 (as printed,
// peak 2 Tmax), Tmax 150 N m, t_f 10 s, at dT (case 1: L, case 2: 0, case 3: L/2). 15 s.
Scene problem1(double dT) {
  Scene s;
  s.title = "Problem 1";
  s.beam.rho = 1.2;
  s.beam.EA = 70e9 * 4e-4;
  s.beam.EI = 70e9 * 2e-7;
  s.beam.L = 10;
  s.beam.I_over_S = 2e-7 / 4e-4;
  Load T;
  T.name = "torque";
  T.kind = Load::Kind::torque;
  T.location = dT;
  T.history.kind = TimeHistory::Kind::cosine_pulse;
  T.history.amplitude = 150;
  T.history.t_final = 10;
  s.loads = {T};
  s.output.t_end = 15;
  s.output.interval = 0.01;
  s.method = "fe";
  return s;
}

// Problem 2: rho 1 kg/m, E 1 GPa, L 10 m, S 1e-5 m^2, I 5e-7 m^4; torque Eq. 69 (smooth trapezoid,
// Tmax 40 N m, t_r 2 s, t_f 5 s) and force R = T/10 along n1 (Eqs. 70-71), both at the left end;
// theta0 = atan2(8, 6) (SPEC). 15 s.
Scene problem2() {
  Scene s;
  s.title = "Problem 2";
  s.beam.rho = 1.0;
  s.beam.EA = 1e9 * 1e-5;
  s.beam.EI = 1e9 * 5e-7;
  s.beam.L = 10;
  s.beam.I_over_S = 5e-7 / 1e-5;
  Load T;
  T.name = "torque";
  T.kind = Load::Kind::torque;
  T.location = 0;
  T.history.kind = TimeHistory::Kind::smooth_trapezoid;
  T.history.amplitude = 40;
  T.history.t_rise = 2;
  T.history.t_final = 5;
  Load R;
  R.name = "force";
  R.kind = Load::Kind::force;
  R.location = 0;
  R.direction = Direction::n1;
  R.history.kind = TimeHistory::Kind::scaled;
  R.history.source = "torque";
  R.history.factor = 0.1;
  s.loads = {T, R};
  s.initial.theta = std::atan2(8.0, 6.0);
  s.output.t_end = 15;
  s.output.interval = 0.01;
  s.method = "fe";
  return s;
}

}  // namespace flexkane::fe_test
