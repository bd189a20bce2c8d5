// flexkane: the command line. Exit status, the same for every subcommand: 0 = done (a run
// reached its end), 1 = the computation failed (what was computed is kept, summary.json says
// why and when), 2 = bad input or environment (checked before any work, nothing written; the
// message names the file:line and key, or the flag, and what was expected).
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flexkane/interrupt.hpp"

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

// "flexkane frobnicate" names the word it did not know (CLI11 would say a subcommand is required).
bool unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string word = argv[1];
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(word)) return false;
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  std::cerr << "flexkane: unknown subcommand '" << word << "'; expected one of " << names << " (flexkane --help)\n";
  return true;
}

// "flexkane stability merge: " for the subcommands chosen; simulate keeps the short prefix,
// which the Python module's messages match.
std::string message_prefix(CLI::App& sub) {
  if (sub.get_name() == "simulate") return "flexkane: ";
  std::string prefix = "flexkane " + sub.get_name();
  for (CLI::App* s = &sub; !s->get_subcommands().empty();) {
    s = s->get_subcommands().front();
    prefix += " " + s->get_name();
  }
  return prefix + ": ";
}

}  // namespace flexkane::cli

namespace {

// Signals: SIGINT or SIGTERM asks a run to stop at its next step (flexkane/interrupt.hpp); what
// was computed is written (status "interrupted") and the exit status is the shell's 128 + signal
// (130, 143), whatever the subcommand returned.
int exit_status_after_signal(int status) {
  const int signal = flexkane::interrupt_signal();
  return signal ? 128 + signal : status;
}

}  // namespace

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
  add(add_linearize_command);
  add(add_campbell_command);
  if (unknown_subcommand(app, argc, argv)) return kBadInput;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 names a switch given a value without its dashes and without the value; say both.
    static const std::string override_tail = " was given a disallowed flag override";
    const std::string what = e.what();
    if (what.size() > override_tail.size() && what.compare(what.size() - override_tail.size(), std::string::npos, override_tail) == 0) {
      const std::string flag = "--" + what.substr(0, what.size() - override_tail.size());
      std::string given = flag + "=...";
      for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]).rfind(flag + "=", 0) == 0) given = argv[i];
      std::cerr << "flexkane: " << flag << " is a switch and takes no value; got '" << given << "' (write " << flag << " alone)\n";
      return kBadInput;
    }
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadInput;
  }
  for (auto& [sub, run] : commands)
    if (sub->parsed()) {
      // `generate` has no step to stop at (a derivation runs whole) and writes its one file
      // atomically: the signals keep their default action there, so an on-demand build that
      // terminates its generator does so at once.
      if (sub->get_name() != "generate") flexkane::install_interrupt_handlers();
      try {
        return exit_status_after_signal(run());
      } catch (...) {
        // The one mapping of exceptions to exit statuses (exit_status.hpp).
        return exit_status_after_signal(exit_status_of_current_exception(message_prefix(*sub), std::cerr));
      }
    }
  return kBadInput;
}
