// flexkane paper [--scenes DIR] [--out DIR] [--quick]: the paper reproduction (runtime/paper/):
// Figs. 3-13 and a report whose every number is measured in the run that writes it.
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/charts.hpp"
#include "flexkane/paper/paper.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::cli {
namespace {
namespace fs = std::filesystem;
}  // namespace

Runner add_paper_command(CLI::App& app) {
  auto a = std::make_shared<paper::PaperOptions>();
  a->scenes_dir = "scenes";
  auto* cmd = app.add_subcommand("paper", "reproduce the paper's figures and write a report (Markdown + HTML)");
  cmd->add_option("--scenes", a->scenes_dir, "directory with the paper's scenes (default: ./scenes)");
  cmd->add_option("--out", a->out_dir, "output directory (default out/paper)");
  switch_flag(cmd, "--quick", a->quick, "a reduced run (6 s, fewer mode sets) for tests");
  switch_flag(cmd, "--quiet", a->quiet, "no progress");
  auto threads = std::make_shared<std::string>();
  auto* threads_option = cmd->add_option("--threads", *threads, "sections written at once (default: one per core; the report is the same)");
  return [a, threads, threads_option]() -> int {
    paper::PaperOptions options = *a;
    if (threads_option->count() > 0) options.threads = static_cast<int>(count_flag("--threads", *threads, 1, 256, "a thread count"));
    // --scenes '' is not the default ./scenes: a variable that expanded to nothing, refused.
    if (options.scenes_dir.empty()) bad_flag("--scenes", "expected the directory with the paper's scenes, got an empty path");
    for (const char* f : {"problem1_case1.toml", "problem1_case2.toml", "problem1_case3.toml", "problem2.toml",
                          "spinup_kane1987.toml", "spinup_fast.toml", "spin_hub_steady.toml"})
      if (!fs::exists(fs::path(options.scenes_dir) / f))
        throw InputError((fs::path(options.scenes_dir) / f).string(), 0, "", "missing (give --scenes DIR)");
    // Every scene read (and checked) and the output directory probed before the first run.
    for (const char* f : {"problem1_case1.toml", "problem1_case2.toml", "problem1_case3.toml", "problem2.toml",
                          "spinup_kane1987.toml", "spinup_fast.toml", "spin_hub_steady.toml"})
      (void)load_scene((fs::path(options.scenes_dir) / f).string());
    check_output_dir("--out", options.out_dir);
    if (!gnuplot_available()) throw EnvironmentError("gnuplot is not on PATH (install gnuplot-nox)");
    options.kernels = kernel_options(true);
    paper::write_paper(options);
    return kOk;
  };
}

}  // namespace flexkane::cli
