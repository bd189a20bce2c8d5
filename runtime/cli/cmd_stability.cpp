// flexkane stability --load torque|axial|lateral [--method M] [--stretch N --bending N] [--grid N]
//                    [--threads N] [--shard K/N] [--out DIR] ...
// flexkane stability merge PART_DIR... --out DIR
// Stability diagrams of the time integration (paper Figs. 11-13); see docs/stability.md.
#include <filesystem>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/progress.hpp"
#ifdef FLEXKANE_HAVE_STABILITY
#include "flexkane/charts.hpp"
#include "flexkane/stability.hpp"
#endif

namespace flexkane::cli {

#ifdef FLEXKANE_HAVE_STABILITY
namespace {

using namespace flexkane::stability;

struct StabilityArgs {
  // Every option's text, read strictly in run_sweep (flags.hpp): --grid 4294967298 or
  // --load-max nan is refused naming the flag, not run.
  std::map<std::string, std::string> text;
  bool quiet = false, no_charts = false, no_bisect = false;
  // Which options were given (CLI11 option pointers).
  std::map<std::string, CLI::Option*> given;
  bool has(const std::string& name) const {
    auto it = given.find(name);
    return it != given.end() && it->second->count() > 0;
  }
  const std::string& operator[](const std::string& name) const { return text.at(name); }
  // merge
  std::vector<std::string> parts;
  std::string merge_out;
  bool merge_quiet = false, merge_no_charts = false;
};

// Progress on stderr in the commands' one style (flexkane/progress.hpp): a line rewritten in
// place on a terminal, a line per tenth otherwise (batch logs).
std::function<void(const Progress&)> progress_printer(bool quiet, const std::string& what) {
  if (quiet) return {};
  auto line = std::make_shared<ProgressLine>("flexkane stability", ProgressLine::Mode::terminal_or_tenths);
  return [line, what](const Progress& p) {
    const double f = p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
    line->update(f, what + ": " + std::to_string(p.done) + "/" + std::to_string(p.total) + " cells", p.done, "cells");
  };
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&] { bad_flag("--shard", "expected K/N with integers 1 <= K <= N (e.g. 2/8); got '" + text + "'"); };
  // Digits only on both sides (std::stoi would take " 2", "+2" and "2 "), at most 5 of them.
  auto whole = [&](const std::string& part) {
    if (part.empty() || part.size() > 5 || part.find_first_not_of("0123456789") != std::string::npos) bad();
    return std::stoi(part);
  };
  if (slash == std::string::npos) bad();
  const int k = whole(text.substr(0, slash)), n = whole(text.substr(slash + 1));
  if (n < 1 || k < 1 || k > n) bad();
  return {k, n};
}

Direction parse_direction_option(const std::string& s) {
  if (const auto d = parse_direction(s)) return *d;
  bad_flag("--direction", "expected a1, a2, n1 or n2; got '" + s + "'");
}

std::string summary_line(const StabilityResult& r) {
  std::map<std::string, long> counts;
  for (const Cell& c : r.cells) ++counts[c.ok ? "pass" : c.failure];
  long found = 0;
  for (const BoundaryPoint& b : r.boundary) found += b.found;
  std::ostringstream o;
  o << r.cells.size() << " cells (";
  bool first = true;
  for (const auto& [k, v] : counts) {
    o << (first ? "" : ", ") << k << " " << v;
    first = false;
  }
  o << "); boundary below the load axis maximum on " << found << " of " << r.boundary.size() << " eta rows; " << r.wall_s
    << " s on " << r.threads << " thread" << (r.threads == 1 ? "" : "s");
  return o.str();
}

// Charts need gnuplot; without it the data files are still written, with a warning.
bool charts_wanted(bool no_charts, bool quiet) {
  if (no_charts) return false;
  if (gnuplot_available()) return true;
  if (!quiet) std::cerr << "flexkane stability: gnuplot is not on PATH: writing the data without charts\n";
  return false;
}

int errors_in(const StabilityResult& r) {
  int n = 0;
  for (const Cell& c : r.cells)
    if (c.failure == "error") {
      if (n == 0) std::cerr << "flexkane stability: a cell could not run (eta " << c.eta << ", load " << c.load << "): " << c.error << "\n";
      ++n;
    }
  return n;
}

// An int option: a whole number that fits (4294967298 is refused, not wrapped); its range is the
// spec's check (validate), shared with the Python module.
int int_flag(const std::string& flag, const std::string& text) {
  return static_cast<int>(count_flag(flag, text, INT_MIN, INT_MAX, "a whole number"));
}

// Every option read and the spec checked (InputError naming the option, exit 2) before the
// output directory is probed and a kernel is made.
int run_sweep(const StabilityArgs& a) {
  StabilitySpec spec;
  StabilityOptions opt;
  if (!a.has("--load")) bad_flag("--load", "required; expected torque, axial or lateral");
  spec = default_spec(parse_load_kind(a["--load"]));
  if (a.has("--method")) {
    const auto m = parse_choice<Method>(a["--method"]);
    if (!m) bad_flag("--method", "'" + a["--method"] + "'; expected " + choice_list<Method>());
    spec.method = *m;
  }
  if (a.has("--stretch")) spec.stretch = int_flag("--stretch", a["--stretch"]);
  if (a.has("--bending")) spec.bending = int_flag("--bending", a["--bending"]);
  if (a.has("--grid")) spec.grid_load = spec.grid_eta = int_flag("--grid", a["--grid"]);
  if (a.has("--grid-load"))
    spec.grid_load = int_flag("--grid-load", a["--grid-load"]);
  if (a.has("--grid-eta")) spec.grid_eta = int_flag("--grid-eta", a["--grid-eta"]);
  if (a.has("--load-max")) {
    spec.load_max = number_flag("--load-max", a["--load-max"]);
    if (!a.has("--tol")) spec.tolerance = spec.load_max / 800;
  }
  if (a.has("--eta-min")) spec.eta_min = number_flag("--eta-min", a["--eta-min"]);
  if (a.has("--eta-max")) spec.eta_max = number_flag("--eta-max", a["--eta-max"]);
  if (a.has("--tol")) spec.tolerance = number_flag("--tol", a["--tol"]);
  if (a.has("--settle"))
    spec.settle = number_flag("--settle", a["--settle"]);
  if (a.has("--at")) spec.location = number_flag("--at", a["--at"]);
  if (a.has("--direction")) {
    if (spec.load == LoadKind::torque) bad_flag("--direction", "a torque acts about a3 = n3; --direction is for forces");
    spec.direction = parse_direction_option(a["--direction"]);
  }
  if (a.has("--theta0"))
    spec.theta0 = number_flag("--theta0", a["--theta0"]);
  if (a.has("--rtol")) spec.integrator.rtol = number_flag("--rtol", a["--rtol"]);  // the scene's range, below
  if (a.has("--elements")) spec.fe.elements = int_flag("--elements", a["--elements"]);
  if (a.has("--fe-step")) spec.fe.time_step = number_flag("--fe-step", a["--fe-step"]);  // the scene's range, below
  if (a.has("--fe-scheme")) {
    const auto scheme = parse_choice<FeScheme>(a["--fe-scheme"]);
    if (!scheme) bad_flag("--fe-scheme (fe.scheme)", "'" + a["--fe-scheme"] + "'; expected " + choice_list<FeScheme>());
    spec.fe.scheme = *scheme;
  }
  spec.bisect = !a.no_bisect;
  if (a.has("--threads")) {
    opt.threads = int_flag("--threads", a["--threads"]);
    if (opt.threads < 1 || opt.threads > 1024) bad_flag("--threads", "expected N >= 1 (and at most 1024); got " + a["--threads"]);
  }
  if (a.has("--shard")) std::tie(opt.shard, opt.shards) = parse_shard(a["--shard"]);
  // run_stability validates the spec again; its scene-level checks here, so that nothing is
  // written for a bad one.
  validate(spec);
  std::string out = a.has("--out") ? a["--out"] : "";
  if (!a.has("--out")) {
    out = "out/stability_" + a["--load"] + "_" + to_string(spec.method);
    if (spec.method != Method::fe) out += "_" + std::to_string(spec.stretch) + "x" + std::to_string(spec.bending);
    if (opt.shards > 1) out += "_part" + std::to_string(opt.shard) + "of" + std::to_string(opt.shards);
  }
  check_output_dir("--out", out);
  opt.kernels = kernel_options(a.quiet);
  opt.progress = progress_printer(a.quiet, a["--load"] + ", " + to_string(spec.method));
  const StabilityResult r = run_stability(spec, opt);
  opt.progress = {};  // ends the progress line before the summary
  const int errors = errors_in(r);
  write_stability(out, r, charts_wanted(a.no_charts, a.quiet));
  if (!a.quiet) std::cerr << "flexkane stability: " << summary_line(r) << "; wrote " << out << "\n";
  return errors ? kFailed : kOk;
}

int run_merge(const StabilityArgs& a) {
  if (a.merge_out.empty()) bad_flag("--out", "required; expected the directory to write the whole sweep into");
  check_output_dir("--out", a.merge_out);
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path out = fs::weakly_canonical(a.merge_out, ec);
    for (const std::string& d : a.parts)
      if (!ec && fs::weakly_canonical(d, ec) == out)
        bad_flag("--out", a.merge_out + " is one of the parts it merges; expected a directory of its own");
  }
  std::vector<StabilityResult> parts;
  for (const std::string& d : a.parts) parts.push_back(read_stability(d));
  StabilityResult whole = merge(std::move(parts));  // InputError: parts that do not fit together
  add_mechanism(whole, kernel_options(a.merge_quiet));
  write_stability(a.merge_out, whole, charts_wanted(a.merge_no_charts, a.merge_quiet));
  if (!a.merge_quiet)
    std::cerr << "flexkane stability merge: " << a.parts.size() << " parts -> " << summary_line(whole) << " (summed); wrote "
              << a.merge_out << "\n";
  return errors_in(whole) ? kFailed : kOk;
}

}  // namespace

Runner add_stability_command(CLI::App& app) {
  auto a = std::make_shared<StabilityArgs>();
  auto* st = app.add_subcommand("stability",
                                "stability diagrams (paper Figs. 11-13): sweep (load maximum, eta), write DIR/cells.csv, "
                                "DIR/boundary.csv and charts");
  auto opt = [&](const std::string& name, const std::string& help) { a->given[name] = st->add_option(name, a->text[name], help); };
  opt("--load", "torque | axial | lateral (Figs. 11, 12, 13)");
  opt("--method", "present | present-sym | classical | consistent | nonlinear | fe (default present)");
  opt("--stretch", "stretch modes (default 2)");
  opt("--bending", "bending modes (default 3)");
  opt("--grid", "grid points on each axis (default 16)");
  opt("--grid-load", "grid points on the load axis");
  opt("--grid-eta", "grid points on the eta axis");
  opt("--load-max", "load axis maximum (defaults: torque 0.8, axial 2, lateral 6)");
  opt("--eta-min", "smallest eta (default 0.01)");
  opt("--eta-max", "largest eta (default 0.6)");
  opt("--tol", "bisection tolerance in load (default load axis maximum / 800)");
  opt("--settle", "time after t_f to keep integrating, in t* (default sqrt(5) = 2.236: Problem 2's 10 s)");
  opt("--at", "load location d/L (default 0: the left end)");
  opt("--direction", "force direction a1 | a2 (follower, frame A) | n1 | n2 (fixed)");
  opt("--theta0", "initial attitude in rad (default 0)");
  opt("--rtol", "relative tolerance of the modal integration (default 1e-8)");
  opt("--elements", "FE elements (default 40)");
  opt("--fe-step", "FE time step in s (default 1e-3)");
  opt("--fe-scheme", "FE time integration: generalized-alpha (default) | energy-momentum");
  opt("--threads", "worker threads (default: all cores)");
  opt("--shard", "K/N: run eta rows j with j % N == K - 1 (1 <= K <= N); join with `stability merge`");
  opt("--out", "output directory");
  switch_flag(st, "--no-bisect", a->no_bisect, "grid only (boundary.csv then holds the grid brackets' midpoints)");
  switch_flag(st, "--no-charts", a->no_charts, "no PNG/SVG charts");
  switch_flag(st, "--quiet", a->quiet, "no progress or summary");
  auto* mg = st->add_subcommand("merge", "join the parts of a sharded sweep into the files a single run writes");
  mg->add_option("parts", a->parts, "part directories (written by --shard K/N)")->required();
  mg->add_option("--out", a->merge_out, "output directory")->required();
  switch_flag(mg, "--no-charts", a->merge_no_charts, "no PNG/SVG charts");
  switch_flag(mg, "--quiet", a->merge_quiet, "no summary");
  return [a, mg] { return mg->parsed() ? run_merge(*a) : run_sweep(*a); };
}

#else  // built without the stability library

Runner add_stability_command(CLI::App& app) {
  app.add_subcommand("stability", "stability diagrams (paper Figs. 11-13)")->allow_extras();
  return []() -> int { throw EnvironmentError("this build has no stability library"); };
}

#endif

}  // namespace flexkane::cli
