// When Newton's method on a steady state has converged: the one rule of the modal steady states
// (steady.cpp) and the FE's (fe_point.cpp, fe_modes.cpp). Internal to flexkane::linear.
#pragma once

#include <Eigen/Dense>

namespace flexkane::linear {

// Converged when the residual is within kTolerance of its scale, or at its rounding floor (after
// a step: the start is never taken on its floor), or when Newton's correction is below what the
// state resolves (GSL's gsl_multiroot_test_delta). Near the rounding floor of f, which large
// cancelling terms (the axial stiffness) put above the tolerance at some rates, the residual
// cannot fall further, and the correction is then rounding too. The FE knows its floor
// (fe::Model::force_roundoff); the kernels do not, so the modal states rely on the step.
struct NewtonTest {
  static constexpr double kTolerance = 1e-11;     // |residual| / scale
  static constexpr double kFloorFactor = 10;      // residual <= this times the rounding floor
  static constexpr double kStepAbsolute = 1e-12;  // of the beam's length
  static constexpr double kStepRelative = 1e-10;  // of |x|

  double scale;   // N: the residual's scale
  double length;  // m: the beam's length

  // iteration: Newton's steps taken so far; floor (N): the residual's rounding floor, 0 unknown.
  bool residual_converged(double residual, int iteration, double floor = 0) const {
    return residual <= kTolerance * scale || (iteration > 0 && floor > 0 && residual <= kFloorFactor * floor);
  }
  // step: Newton's correction of the unknowns x (their current values).
  template <class Step, class X>
  bool step_negligible(const Eigen::MatrixBase<Step>& step, const Eigen::MatrixBase<X>& x) const {
    return step.norm() <= kStepAbsolute * length + kStepRelative * x.norm();
  }
};

}  // namespace flexkane::linear
