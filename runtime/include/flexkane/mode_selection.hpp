// Models no bigger than a scene needs: the smallest mode set whose outputs agree with the next
// larger sets within a tolerance.
#pragma once

#include <string>
#include <vector>

#include "flexkane/simulate.hpp"

namespace flexkane {

struct ModeTrial {
  int stretch = 0, bending = 0;
  bool ok = false;
  std::string failure;          // when !ok
  double t_reached = 0;
  double wall_s = 0;
};

struct ModeComparison {
  int stretch = 0, bending = 0;            // the set
  int other_stretch = 0, other_bending = 0;  // the larger neighbour
  double tip = 0;          // max over time |tip_lateral - other's|, m
  double trajectory = 0;   // max over time |left end - other's|, m
  bool other_ok = false;
};

struct ModeChoice {
  int stretch = 0, bending = 0;
  bool converged = false;  // both larger neighbours ran and agree within tol
  std::string why;         // one sentence
  std::vector<ModeTrial> trials;
  std::vector<ModeComparison> comparisons;
};

// Starting from (0 stretch, 1 bending), compares each set with (stretch + 1, bending) and
// (stretch, bending + 1); stops at the first set that both agree with within tol (m, on the
// tip deflection and the left-end trajectory), else moves to the neighbour that differs more.
// A neighbour that fails to integrate cannot confirm convergence: the choice stops at the
// last set that ran, and says so. Mode counts are capped at max_stretch, max_bending.
ModeChoice choose_modes(const Scene& scene, double tol, const SimulateOptions& options, int max_stretch = 6,
                        int max_bending = 10);

}  // namespace flexkane
