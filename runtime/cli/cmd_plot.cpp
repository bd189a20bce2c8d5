// flexkane plot RUN_DIR [--out DIR] [--compare RUN_DIR...] [--frames N] [--fps F] [--no-animation]:
// pictures of any run directory (issue 18; runtime/plot/).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/plot.hpp"

namespace flexkane::cli {
namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string run_dir, frames = "120", fps = "15";
  std::optional<std::string> out;  // unset: RUN_DIR/plots
  std::vector<std::string> compare;
  bool no_animation = false, quiet = false;
};

long parse_count(const std::string& flag, const std::string& text, long lo, long hi, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < lo || v > hi)
    bad_flag(flag, "expected " + what + ", a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                       "; got '" + text + "'");
  return static_cast<long>(v);
}

double parse_positive(const std::string& flag, const std::string& text, double hi, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v) || !(v > 0) || v > hi)
    bad_flag(flag, "expected " + what + ", a number > 0 and <= " + std::to_string(static_cast<long>(hi)) + "; got '" + text + "'");
  return v;
}

// The output directory must be one we can write; checked (created, a file written and removed)
// after every input has been read, before anything else is written into it. Returns whether it
// was created here, so that a drawing that fails can take back the empty directory.
bool prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  const fs::path p(dir);
  const bool existed = fs::exists(p, ec);
  if (existed && !fs::is_directory(p, ec)) bad_flag("--out " + dir, "exists and is not a directory");
  fs::create_directories(p, ec);
  if (ec) bad_flag("--out " + dir, "cannot be created (" + ec.message() + ")");
  const std::string probe = (p / ".flexkane-write-probe").string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) bad_flag("--out " + dir, std::string("not writable (") + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
  return !existed;
}

int run_plot(const PlotArgs& a) {
  plot::PlotOptions options;
  std::vector<plot::RunData> runs;
  options.max_frames = static_cast<int>(parse_count("--frames", a.frames, 1, 5000, "the animation's largest frame count"));
  options.fps = parse_positive("--fps", a.fps, 100, "the animation's frames per second");
  options.animate = !a.no_animation;
  if (a.out && a.out->empty()) bad_flag("--out", "expected an output directory, got an empty path");
  options.out_dir = a.out ? *a.out : (fs::path(a.run_dir) / "plots").string();
  if (a.run_dir.empty()) bad_flag("RUN_DIR", "expected a run directory, got an empty path");
  runs.push_back(plot::read_run(a.run_dir));  // PlotInputError naming the file
  for (const auto& c : a.compare) {
    if (c.empty()) bad_flag("--compare", "expected a run directory, got an empty path");
    try {
      runs.push_back(plot::read_run(c));
    } catch (const plot::PlotInputError& e) {
      bad_flag("--compare", e.what());
    }
  }
  // Two runs with one label are told apart by their directories.
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (i != j && runs[i].label == runs[j].label) runs[i].label += " (" + fs::path(runs[i].dir).filename().string() + ")";
  const bool created_out_dir = prepare_output_dir(options.out_dir);
  plot::PlotOutcome outcome;
  try {
    outcome = plot::plot_runs(runs, options);
  } catch (...) {
    // Every file is written whole or not at all; a directory we made and left empty goes too.
    // Then main's mapping says what failed (gnuplot: EnvironmentError, exit 2).
    std::error_code ec;
    if (created_out_dir && fs::is_empty(options.out_dir, ec) && !ec) fs::remove(options.out_dir, ec);
    throw;
  }
  for (const auto& n : outcome.notices) std::cerr << "flexkane plot: note: " << n << "\n";
  if (!a.quiet) std::cerr << "flexkane plot: wrote " << outcome.files.size() << " files into " << options.out_dir << "\n";
  return kOk;
}

}  // namespace

Runner add_plot_command(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand("plot", "draw a run directory: tip deflection, left-end path, rotation, energies, momenta, "
                                         "mass health, and an animation of the flight (PNG, SVG, GIF; CSV and gnuplot script beside each)");
  cmd->add_option("run_dir", a->run_dir, "run directory (history.csv, summary.json; shape.csv for the animation)")->required();
  cmd->add_option("--out", a->out, "output directory (default RUN_DIR/plots)");
  cmd->add_option("--compare", a->compare, "other run directories to overlay (methods, mode sets, the FE), with their differences")
      ->expected(1, -1);
  cmd->add_option("--frames", a->frames, "largest frame count of the animation (default 120)");
  cmd->add_option("--fps", a->fps, "frames per second of the animation (default 15)");
  // Flags take no value (--quiet=2 is refused, not read as true).
  cmd->add_flag("--no-animation", a->no_animation, "no animation.gif")->disable_flag_override();
  cmd->add_flag("--quiet", a->quiet, "no summary line (notices still go to stderr)")->disable_flag_override();
  return [a] { return run_plot(*a); };
}

}  // namespace flexkane::cli
