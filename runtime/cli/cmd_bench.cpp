// flexkane bench: placeholder until the run benchmarks land.
#include <iostream>

#include "commands.hpp"

namespace flexkane::cli {

Runner add_bench_command(CLI::App& app) {
  app.add_subcommand("bench", "whole-run benchmarks")->allow_extras();
  return [] {
    std::cerr << "flexkane bench: not built yet\n";
    return kBadInput;
  };
}

}  // namespace flexkane::cli
