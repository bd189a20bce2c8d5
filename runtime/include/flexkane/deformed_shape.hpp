// The deformed beam's neutral axis from a modal state: the model's own kinematics (Eq. 10).
#pragma once

#include <utility>
#include <vector>

#include "flexkane/kernel_abi.h"
#include "flexkane/modes.hpp"

namespace flexkane {

// The deformed beam in N at the model state y = [q, u] of kernel set `info` (ABI order), with
// the mode functions of `family` (the run's: make_mode_family(scene, info.n_bending)): points (x, y) in m
// of the neutral axis at `points` equally spaced stations, r = r_O + (xi + u1) a1 + u2 a2, with
// u1 = s - 1/2 int (u2')^2 for the present variants and u1 = s for classical (the model's own
// kinematics, Eq. 10).
std::vector<std::pair<double, double>> deformed_shape(const ModeFamily& family, const fk_model_info& info,
                                                      const std::vector<double>& y, double L, int points);

}  // namespace flexkane
