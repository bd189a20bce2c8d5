// The subcommands of `flexkane`, one file each. Each add_*_command registers its options on
// the app and returns the function to run when it was chosen, which returns the exit status of
// its own logic: 0 = done, 1 = an integration (or a part of a batch) failed, what was computed
// kept. Bad input and environment are thrown, typed (flexkane/errors.hpp, flags.hpp), and main
// maps them (exit_status.hpp); a subcommand that catches one to add context throws it again.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "exit_status.hpp"
#include "flexkane/kernels.hpp"

namespace flexkane::cli {

using Runner = std::function<int()>;

Runner add_simulate_command(CLI::App& app);
Runner add_generate_command(CLI::App& app);  // a stub saying why when built without GiNaC
Runner add_kernels_command(CLI::App& app);
Runner add_paper_command(CLI::App& app);
Runner add_stability_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);
Runner add_plot_command(CLI::App& app);
Runner add_linearize_command(CLI::App& app);  // cmd_linearize.cpp (issue 26)
Runner add_campbell_command(CLI::App& app);   // cmd_campbell.cpp (issue 26)

// Kernel options for this executable: on-demand kernels come from `flexkane generate` (this
// binary) when it has the generator; progress goes to stderr unless quiet.
KernelOptions kernel_options(bool quiet);
std::string self_executable();

}  // namespace flexkane::cli
