// Where each method fails on a spin-up (issue 16, docs/prescribed_motion.md): the plane of Kane's
// spin-up law over (Omega_s, T_s) for one beam clamped on the axis, Omega(t) = Omega_s / T_s (t -
// T_s / (2 pi) sin(2 pi t / T_s)) for t < T_s, then Omega_s, each run to T_s + settle.
//
// Every cell runs the present and the classical method and the nonlinear FE reference (the
// judge). A modal run fails when its integration fails (for a prescribed motion: it diverged, its
// tip deflection passing the beam's length, or the step collapsed) or when its tip deflection is
// off the FE's by more than `tolerance` of the FE's peak (it integrates, but wrongly); the FE
// fails when its Newton iteration does.
#pragma once

#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::stability {

struct SpinupPlaneSpec {
  Scene base;                   // beam, modes, integrator, FE settings; its motion is replaced
  std::vector<double> omegas;   // Omega_s, rad/s
  std::vector<double> durations;  // T_s, s
  double settle = 5.0;          // s after T_s
  double tolerance = 0.1;       // of the FE's peak tip deflection
  int threads = 0;              // 0: all cores
};

// Kane's scene (the paper's Problem 1 beam), Omega_s 1 ... 12 rad/s, T_s 2 ... 30 s, FE 10 elements and a
// 5 ms energy-momentum step (converged on Kane's case: docs/prescribed_motion.md).
SpinupPlaneSpec default_spinup_plane(const Scene& kane);

struct SpinupCell {
  double omega_s = 0, duration = 0;  // rad/s, s
  std::string method;                // present | classical | fe
  bool ok = false;                   // the run reached its end (and, modal: within the tolerance)
  std::string failure;               // run failure kind, "inaccurate", or "" when ok
  double t_fail = 0;                 // s (run failures)
  double peak_tip = 0;               // max |u2(L)|, m
  double tip_error = 0;              // max |u2(L) - u2_FE(L)| over the common samples, m (modal)
  double peak_drive_torque = 0;      // N m
};

// Cells in the order (omega, duration, method present/classical/fe). Never throws for a
// numerical failure; KernelError when the kernels cannot be had.
std::vector<SpinupCell> run_spinup_plane(const SpinupPlaneSpec& spec, const KernelOptions& kernels = {});

// CSV: omega_s,T_s,method,ok,failure,t_fail,peak_tip,tip_error,peak_drive_torque
std::string spinup_cells_csv(const std::vector<SpinupCell>& cells);

}  // namespace flexkane::stability
