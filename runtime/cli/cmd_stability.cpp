// flexkane stability: placeholder until the stability sweeps land (issue 6).
#include <iostream>

#include "commands.hpp"

namespace flexkane::cli {

Runner add_stability_command(CLI::App& app) {
  app.add_subcommand("stability", "stability diagrams (paper Figs. 11-13)")->allow_extras();
  return [] {
    std::cerr << "flexkane stability: not built yet\n";
    return kBadInput;
  };
}

}  // namespace flexkane::cli
