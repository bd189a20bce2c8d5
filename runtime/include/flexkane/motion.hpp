// Prescribed overall motion (issue 16): the left-end cross section A driven about a fixed axis
// (along n3, through the point C of N) by a given angular velocity or angle history, the way
// rotating blades, robot links and the spin-up benchmark of Kane, Ryan & Banerjee (J. Guidance
// 10(2), 1987) move. The left end O sits at the hub radius r from the axis along a1:
//
//   theta(t) = theta0 + phi(t),   r_O = C + r a1(theta),   v_O = r Omega a2,
//   a_O = -r Omega^2 a1 + r Omega_dot a2,
//
// so in the model's generalized speeds (docs/spec.md: v_O = v1 a1 + v2 a2, w_A = w3 a3) the rigid speeds
// are v1 = 0, v2 = r Omega, w3 = Omega, with derivatives v1dot = 0, v2dot = r Omega_dot,
// w3dot = Omega_dot (Eq. 5's a_O = (v1dot - w3 v2) a1 + (v2dot + w3 v1) a2 gives a_O above).
// Plain data and closed forms; the modal and FE runtimes integrate the elastic motion under it,
// stopping at the history's breakpoints (load_breakpoints includes them).
#pragma once

#include <vector>

#include "flexkane/scene.hpp"

namespace flexkane {

// A history and its time derivatives at t, with its integral from 0 to t.
struct HistoryJet {
  double integral = 0;  // int_0^t h
  double value = 0;     // h(t)
  double rate = 0;      // dh/dt
  double second = 0;    // d2h/dt2
};
// The jet of a history of kind cosine_pulse, smooth_trapezoid, spin_up, constant or tabulated,
// in closed form; where a derivative jumps (at breakpoints) it is the one from the right.
// Throws InputError for `scaled`, which has no closed form without its scene.
HistoryJet history_jet(const TimeHistory& h, double t);
// A table's integral from 0 to each of its times (empty for other kinds), and its jet from them
// in O(log n) (history_jet costs O(n) on a table: a run computes the integrals once).
std::vector<double> table_integrals(const TimeHistory& h);
HistoryJet table_jet(const TimeHistory& h, double t, const std::vector<double>& integrals);

// The rigid motion at one instant.
struct RigidMotion {
  double theta = 0;      // angle from n1 to a1, rad
  double omega = 0;      // angular velocity of A, rad/s (w3)
  double omega_dot = 0;  // rad/s^2 (w3dot)
  double x = 0, y = 0;   // position of O in N, m (x*, y*)
  // Speeds of O in frame A and their derivatives (m/s, m/s^2): v1 = 0, v2 = r Omega.
  double v1 = 0, v2 = 0, v1_dot = 0, v2_dot = 0;
};

class PrescribedMotion {
 public:
  // From a scene with motion.kind == prescribed: the axis C = (x, y) - r a1(theta0) from the
  // scene's [initial] x, y, theta (O's initial position and attitude). Throws InputError (key
  // "motion...") when the motion is not prescribed or cannot be evaluated.
  explicit PrescribedMotion(const Scene& scene);

  RigidMotion at(double t) const;
  double hub_radius() const { return r_; }  // m
  double axis_x() const { return cx_; }     // m, in N
  double axis_y() const { return cy_; }

 private:
  Motion motion_;
  std::vector<double> integrals_;  // a table's running integrals (table_integrals)
  double r_ = 0, theta0_ = 0, cx_ = 0, cy_ = 0;
};

// The checks a prescribed motion must pass beyond its syntax (exit 2 when they fail; the
// scene reader calls it): the histories' continuity (an angular velocity that jumps, or an angle
// whose rate jumps, would need an impulsive drive torque), a finite hub radius >= 0, no rigid
// initial velocities (the motion sets them), and only the methods and treatments that support
// it. Returns the offending key and what was expected; an empty key when all is well.
struct MotionProblem {
  std::string key, what;
};
MotionProblem check_motion(const Scene& scene);

}  // namespace flexkane
