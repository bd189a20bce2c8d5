// The subcommands of `flexkane`, one file each. Each add_*_command registers its options on
// the app and returns the function to run when it was chosen, which returns the exit status:
// 0 = done, 1 = an integration (or a part of a batch) failed, 2 = bad input.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"

namespace flexkane::cli {

constexpr int kOk = 0, kFailed = 1, kBadInput = 2;

using Runner = std::function<int()>;

Runner add_simulate_command(CLI::App& app);
Runner add_generate_command(CLI::App& app);  // a stub saying why when built without GiNaC
Runner add_kernels_command(CLI::App& app);
Runner add_paper_command(CLI::App& app);
Runner add_stability_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);

// The work-against-precision sweep of `flexkane bench accuracy` (for the paper's report):
// writes OUT/work_precision.{csv,png,svg} and OUT/fastest.md, and the table into *table.
// Runs the work-precision sweep into out; the "fastest run per accuracy" table's rows (header
// first) into *table.
int bench_accuracy(const std::string& scene, const std::string& out, bool quick, bool quiet,
                   std::vector<std::vector<std::string>>* table);

// Kernel options for this executable: on-demand kernels come from `flexkane generate` (this
// binary) when it has the generator; progress goes to stderr unless quiet.
KernelOptions kernel_options(bool quiet);
std::string self_executable();

}  // namespace flexkane::cli
