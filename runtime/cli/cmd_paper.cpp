// flexkane paper: placeholder until the paper reproduction lands (issue 5).
#include <iostream>

#include "commands.hpp"

namespace flexkane::cli {

Runner add_paper_command(CLI::App& app) {
  app.add_subcommand("paper", "reproduce the paper's figures and a report")->allow_extras();
  return [] {
    std::cerr << "flexkane paper: not built yet\n";
    return kBadInput;
  };
}

}  // namespace flexkane::cli
