// Pictures of any run directory (`flexkane plot`, `flexkane simulate --plot`; issue 18).
//
// A run directory holds what `flexkane simulate` writes: history.csv, summary.json and, when
// asked (--shape, --plot), shape.csv (t,s,x,y: the deformed beam in N at stations s along the
// undeformed axis, m, at every output sample, from the model's own kinematics or the FE's
// nodes) and loads.csv (t and each load's magnitude, N m or N).
//
// plot_runs draws, as PNG and SVG with the gnuplot script and the CSV beside each:
//   tip        tip deflection u2(L) (lateral) and u1(L) (axial) in frame A against time
//   path       the left end O in N
//   rotation   theta and its rate
//   energy     kinetic, strain and total energy
//   momentum   linear momentum (n1, n2) and angular momentum
//   mass       det M/det M0 and rcond(M) (modal methods: the mass matrix's health)
// with other runs overlaid and compare_tip / compare_path (their differences from the first
// run), and animation.gif (gnuplot's gif animate) with animation_strip.png (a few of its frames
// side by side) from shape.csv.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/output_dir.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::plot {

// Bad input: a missing or damaged run directory (where: the file, with its line; and what was
// expected). An InputError (exit 2).
struct PlotInputError : InputError {
  PlotInputError(const std::string& where, const std::string& what) : InputError(where, 0, "", what) {}
};

// The deformed beam at output samples (shape.csv).
struct ShapeHistory {
  std::vector<double> times;                                    // s
  std::vector<double> stations;                                 // s along the undeformed axis, m
  std::vector<std::vector<std::pair<double, double>>> points;   // [sample][station] (x, y), m, in N
  bool empty() const { return times.empty(); }
};

// A run directory as read back.
struct RunData {
  std::string dir;
  std::string label;           // "present 2x3", "fe 40 el." (from summary.json) or the directory name
  History history;
  nlohmann::json summary = nlohmann::json::object();
  ShapeHistory shape;          // empty without shape.csv
  History loads;               // t and one column per load; no rows without loads.csv
};

// Reads and checks RUN_DIR/history.csv (required: the contract columns, numbers, t increasing),
// summary.json, shape.csv and loads.csv (optional, checked when present). Throws
// PlotInputError.
RunData read_run(const std::string& dir);

struct PlotOptions {
  std::string out_dir;      // where the pictures go
  bool animate = true;      // animation.gif when the run has shape.csv
  int max_frames = 120;     // the animation's frame count is at most this (and the sample count)
  double fps = 15;          // frames per second of the animation
};

struct PlotOutcome {
  std::vector<std::string> files;    // what was written (paths)
  std::vector<std::string> notices;  // one line each: what could not be drawn, and why
};

// Draws the pictures of `runs` (the first is the reference of the differences) into
// options.out_dir. Without gnuplot on PATH it writes the data and the scripts and says so in a
// notice. Throws EnvironmentError on an I/O failure or when gnuplot fails.
PlotOutcome plot_runs(const std::vector<RunData>& runs, const PlotOptions& options);

// The animation's frames: at most max_frames sample indices, evenly spread over [0, samples),
// always the first and the last.
std::vector<std::size_t> frame_samples(std::size_t samples, int max_frames);

// The deformed beam of a finished run at each of its output samples, at `points` stations
// evenly spaced along the undeformed axis: modal runs from their states (run.states, kept with
// SimulateOptions::keep_states) and the model's kinematics, FE runs from their nodal coordinates
// (fe::Options::keep_states). Throws PreconditionError when the run kept no states (the caller's bug).
ShapeHistory run_shape(const Scene& scene, const RunResult& run, int points, const KernelOptions& kernels);

// shape.csv and loads.csv (t and each load's magnitude at the history's times), for write_run;
// or written into DIR, each atomically.
std::vector<RunFile> shape_files(const Scene& scene, const RunResult& run, const ShapeHistory& shape);
void write_shape_files(const std::string& dir, const Scene& scene, const RunResult& run, const ShapeHistory& shape);

}  // namespace flexkane::plot
