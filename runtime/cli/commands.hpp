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

// The one mapping of exceptions to exit statuses (main.cpp, flexkane/errors.hpp); called inside a
// catch block, it prints the message after prefix. Subcommands that add context to a message
// (the scene's path) catch, and return what this says.
int exit_status_of_current_exception(const std::string& prefix);

using Runner = std::function<int()>;

Runner add_simulate_command(CLI::App& app);
Runner add_generate_command(CLI::App& app);  // a stub saying why when built without GiNaC
Runner add_kernels_command(CLI::App& app);
Runner add_paper_command(CLI::App& app);
Runner add_stability_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);
Runner add_plot_command(CLI::App& app);

// Kernel options for this executable: on-demand kernels come from `flexkane generate` (this
// binary) when it has the generator; progress goes to stderr unless quiet.
KernelOptions kernel_options(bool quiet);
std::string self_executable();

}  // namespace flexkane::cli
