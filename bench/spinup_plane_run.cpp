// The whole spin-up plane of the paper command's report (issue 16, "Beyond the paper: prescribed
// spin-up"), alone: default_spinup_plane over Kane's scene (Omega_s 1 ... 12 rad/s, T_s 2 ... 30
// s, present, classical and the FE in every cell), its wall and CPU time, and the outcome grid of
// each method (. within the tolerance of the FE, o off the FE, x the run fails).
//   build/bench/spinup_plane_run [SCENES_DIR] [OUT.csv]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <string>

#include "flexkane/scene_io.hpp"
#include "flexkane/spinup_plane.hpp"

int main(int argc, char** argv) {
  const std::string scenes = argc > 1 ? argv[1] : std::string(FLEXKANE_SOURCE_DIR) + "/scenes";
  const flexkane::Scene kane = flexkane::load_scene(scenes + "/spinup_kane1987.toml");
  const flexkane::stability::SpinupPlaneSpec spec = flexkane::stability::default_spinup_plane(kane);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const std::vector<flexkane::stability::SpinupCell> cells = flexkane::stability::run_spinup_plane(spec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  if (argc > 2) std::ofstream(argv[2]) << flexkane::stability::spinup_cells_csv(cells);
  std::printf("%zu x %zu points, 3 methods each: %.1f s wall, %.1f s CPU\n", spec.omegas.size(),
              spec.durations.size(), wall, cpu);
  std::map<std::pair<std::string, std::pair<double, double>>, const flexkane::stability::SpinupCell*> at;
  for (const auto& c : cells) at[{c.method, {c.omega_s, c.duration}}] = &c;
  for (const char* method : {"present", "classical", "fe"}) {
    int ok = 0, off = 0, failed = 0;
    std::printf("\n%s (rows T_s, columns Omega_s):\n%8s", method, "");
    for (double w : spec.omegas) std::printf("%6g", w);
    std::printf("\n");
    for (double d : spec.durations) {
      std::printf("%8g", d);
      for (double w : spec.omegas) {
        const auto it = at.find({method, {w, d}});
        const char* mark = "?";
        if (it != at.end()) {
          const auto& c = *it->second;
          mark = c.ok ? "." : c.failure == "inaccurate" ? "o" : "x";
          ok += c.ok;
          off += !c.ok && c.failure == "inaccurate";
          failed += !c.ok && c.failure != "inaccurate";
        }
        std::printf("%6s", mark);
      }
      std::printf("\n");
    }
    std::printf("  within %g %% of the FE: %d, off: %d, fails: %d\n", 100 * spec.tolerance, ok, off, failed);
  }
  // The largest tip error of a present cell against its FE peak: how far inside the tolerance.
  double worst = 0;
  for (const auto& c : cells) {
    if (c.method != "present") continue;
    const auto fe = at.find({"fe", {c.omega_s, c.duration}});
    if (fe != at.end() && fe->second->peak_tip > 0)
      worst = std::max(worst, c.tip_error / fe->second->peak_tip);
  }
  std::printf("\npresent: largest tip error %.3g of the FE's peak\n", worst);
  return 0;
}
