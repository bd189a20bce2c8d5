// The paper reproduction (`flexkane paper`): runs the paper's scenes with the present method,
// the classical method and the FE reference, draws Figs. 3-13 (PNG, SVG, the CSV behind each
// and its gnuplot script) and writes a report, report.md and a self-contained report.html,
// whose every number is measured in the run that writes it.
#pragma once

#include <string>

#include "flexkane/kernels.hpp"

namespace flexkane::paper {

struct PaperOptions {
  std::string scenes_dir = "scenes";  // problem1_case{1,2,3}.toml, problem2.toml
  std::string out_dir = "out/paper";
  bool quick = false;  // 6 s of each scene, fewer mode sets, small stability grids (for tests)
  bool quiet = false;  // no progress on stderr
  int threads = 0;     // sections written at once; 0: one per core (the report is the same)
  KernelOptions kernels;
};

// Writes everything into options.out_dir. Throws SceneError for a bad scene and
// EnvironmentError when gnuplot fails or a file cannot be written.
void write_paper(const PaperOptions& options);

}  // namespace flexkane::paper
