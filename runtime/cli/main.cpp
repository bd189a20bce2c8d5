// flexkane: the command line. Exit status 0 = the run reached its end, 1 = the integration
// failed (what was computed is kept, summary.json says why and when), 2 = bad input
// (nothing written; the message names the file, the key and what was expected).
#include <filesystem>
#include <iostream>
#include <vector>

#include "commands.hpp"

namespace flexkane::cli {

std::string self_executable() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("flexkane") : p.string();
}

KernelOptions kernel_options(bool quiet) {
  KernelOptions o;
#ifdef FLEXKANE_HAVE_GENERATOR
  o.generator = {self_executable(), "generate"};
#endif
  if (!quiet) o.log = [](const std::string& m) { std::cerr << "flexkane: " << m << "\n"; };
  return o;
}

}  // namespace flexkane::cli

int main(int argc, char** argv) {
  using namespace flexkane::cli;
  CLI::App app{"flexkane: flexible beams in large overall motion (Seo & Yoo 2002) with generated kernels"};
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, Runner>> commands;
  auto add = [&](Runner (*f)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    Runner r = f(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(r));
  };
  add(add_simulate_command);
  add(add_generate_command);
  add(add_kernels_command);
  add(add_paper_command);
  add(add_stability_command);
  add(add_bench_command);
  add(add_plot_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadInput;
  }
  for (auto& [sub, run] : commands)
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "flexkane " << sub->get_name() << ": " << e.what() << "\n";
        return kFailed;
      }
    }
  return kBadInput;
}
