// The spin-up plane over (Omega_s, T_s) (issue 16, docs/prescribed_motion.md, "Where each method
// fails"): Kane, Ryan & Banerjee's spin-up law on the Problem 1 beam (scenes/spinup_kane1987.toml),
// every cell run by the present and classical methods and judged by the nonlinear FE. A coarse
// 2 x 2 corner of the default plane, each run to T_s + 2 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/spinup_plane.hpp"

using namespace flexkane;
using namespace flexkane::stability;

namespace {

const SpinupCell& cell(const std::vector<SpinupCell>& cells, double omega, double duration, const std::string& method) {
  for (const SpinupCell& c : cells)
    if (c.omega_s == omega && c.duration == duration && c.method == method) return c;
  ADD_FAILURE() << "no cell " << omega << " rad/s, " << duration << " s, " << method;
  static const SpinupCell none;
  return none;
}

}  // namespace

// Below the first bending frequency of the beam clamped on the axis (3.8 rad/s, beta_1^2
// sqrt(EI / (rho L^4)) with beta_1 L = 1.875) the classical method integrates; above it, its
// bending stiffness lost to the spin (no geometric stiffening), its tip grows past L and the run
// fails as `diverged`, however slow the spin-up. The present method stays within the tolerance
// (10 % of the FE's peak) of the FE in every cell, and the FE (energy-momentum scheme) runs
// everywhere. The plane's CSV has one row per cell and method.
TEST(SpinupPlane, ClassicalFailsAboveTheFirstBendingFrequencyPresentFollowsTheFe) {
  const Scene kane = load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/spinup_kane1987.toml");
  SpinupPlaneSpec spec = default_spinup_plane(kane);
  spec.omegas = {2, 8};
  spec.durations = {4, 15};
  spec.settle = 2.0;
  spec.threads = 2;
  const double omega1 = 1.875104 * 1.875104 * std::sqrt(kane.beam.EI / (kane.beam.rho * std::pow(kane.beam.L, 4)));
  ASSERT_GT(omega1, 2.0);
  ASSERT_LT(omega1, 8.0);
  const std::vector<SpinupCell> cells = run_spinup_plane(spec);
  ASSERT_EQ(cells.size(), 2u * 2u * 3u);
  for (const SpinupCell& c : cells)
    std::printf("%5.1f rad/s %5.1f s %-9s ok %d %-11s t_fail %6.3f peak tip %.4f m, off the FE %.4f m, peak torque %.1f N m\n",
                c.omega_s, c.duration, c.method.c_str(), c.ok, c.failure.c_str(), c.t_fail, c.peak_tip, c.tip_error,
                c.peak_drive_torque);
  for (double omega : spec.omegas)
    for (double duration : spec.durations) {
      const SpinupCell& fe = cell(cells, omega, duration, "fe");
      const SpinupCell& present = cell(cells, omega, duration, "present");
      const SpinupCell& classical = cell(cells, omega, duration, "classical");
      EXPECT_TRUE(fe.ok) << omega << " rad/s, " << duration << " s: " << fe.failure;
      EXPECT_GT(fe.peak_tip, 0.0);
      EXPECT_TRUE(present.ok) << omega << " rad/s, " << duration << " s: " << present.failure;
      EXPECT_LT(present.tip_error, spec.tolerance * fe.peak_tip);
      if (omega > omega1) {
        EXPECT_FALSE(classical.ok);
        EXPECT_EQ(classical.failure, "diverged") << omega << " rad/s, " << duration << " s";
        EXPECT_GT(classical.t_fail, 0.0);
        EXPECT_LT(classical.t_fail, duration + spec.settle);
      } else {
        EXPECT_NE(classical.failure, "diverged") << omega << " rad/s, " << duration << " s";
      }
    }
  // The faster spin-up to the same speed bends the beam more (the drive's angular acceleration
  // 2 Omega_s / T_s is the lateral load), in the FE and in the present method alike.
  for (const char* method : {"fe", "present"})
    EXPECT_GT(cell(cells, 8, 4, method).peak_tip, cell(cells, 8, 15, method).peak_tip) << method;
  const std::string csv = spinup_cells_csv(cells);
  EXPECT_EQ(csv.rfind("omega_s,T_s,method,ok,failure,t_fail,peak_tip,tip_error,peak_drive_torque\n", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), cells.size() + 1);
}
