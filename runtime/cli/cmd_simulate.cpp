// flexkane simulate SCENE [--method M] [--stretch N] [--bending N] [--rtol X] [--out DIR] ...
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/format.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/output_dir.hpp"
#include "flexkane/plot.hpp"
#include "flexkane/progress.hpp"
#include "flexkane/result.hpp"
#include "flexkane/run.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::cli {
namespace {

constexpr int kShapePoints = 21;  // stations along the beam in shape.csv

// Flags that set a scene key: read and checked as the scene file's own values are
// (scene_io.hpp's SceneOverride), and named in their messages.
struct SceneFlag {
  const char* flag;
  const char* key;
  enum Type { integer, real, text } type;
  const char* help;
};
constexpr SceneFlag kSceneFlags[] = {
    {"--method", "model.method", SceneFlag::text,
     "present | present-sym | classical | consistent | nonlinear | fe | auto (auto: the cheapest model within --tol)"},
    {"--stretch", "model.stretch", SceneFlag::integer, "stretch modes (overrides the scene)"},
    {"--bending", "model.bending", SceneFlag::integer, "bending modes (overrides the scene)"},
    {"--stretch-treatment", "model.stretch_treatment", SceneFlag::text, "dynamic | quasi-static (condensed stretch modes)"},
    {"--mode-family", "model.mode_family", SceneFlag::text,
     "cantilever | static-correction (the last bending modes replaced by the static shapes of the loads away from the "
     "root, docs/scenes.md)"},
    {"--rtol", "integrator.rtol", SceneFlag::real, "relative tolerance (overrides the scene)"},
    {"--atol", "integrator.atol", SceneFlag::real, "absolute tolerance (overrides the scene)"},
    {"--stepper", "integrator.stepper", SceneFlag::text,
     "auto | rkf45 | rkck | rk8pd | rk4imp | msbdf | bsimp | sdirk4 | generalized-alpha (overrides the scene; auto: the "
     "measured fastest for rtol and the stretch treatment, docs/stepper_choice.md)"},
    {"--step", "integrator.step", SceneFlag::real,
     "generalized-alpha's fixed step in s (overrides the scene; 0: the step follows the error estimate)"},
    {"--rho-infinity", "integrator.rho_infinity", SceneFlag::real,
     "generalized-alpha's spectral radius at infinity in [0, 1] (overrides the scene)"},
    {"--mass-solve", "integrator.mass_solve", SceneFlag::text, "auto | structured | lu | cholesky"},
    {"--elements", "fe.elements", SceneFlag::integer, "FE elements (overrides the scene)"},
    {"--fe-step", "fe.time_step", SceneFlag::real, "FE time step in s (overrides the scene)"},
    {"--fe-scheme", "fe.scheme", SceneFlag::text, "generalized-alpha | energy-momentum (overrides the scene)"},
    {"--t-end", "output.t_end", SceneFlag::real, "end time in s (overrides the scene)"},
};

struct SimulateArgs {
  std::string scene, out, modes, kernel, tol;
  std::map<std::string, std::string> values;     // scene flags by name
  std::map<std::string, CLI::Option*> options;  // ... and whether they were given
  std::string dense_output = "auto";
  bool quiet = false, measure_interpolation = false;
  bool shape = false, plot = false;  // shape.csv and loads.csv; --plot also draws (implies shape)
  bool given(const std::string& flag) const {
    const auto it = options.find(flag);
    return it != options.end() && it->second->count() > 0;
  }
};

std::vector<SceneOverride> scene_overrides(const SimulateArgs& a) {
  std::vector<SceneOverride> out;
  for (const SceneFlag& f : kSceneFlags) {
    if (!a.given(f.flag)) continue;
    const std::string& text = a.values.at(f.flag);
    if (std::string(f.flag) == "--method" && text == "auto") continue;  // not a scene value: run_simulate
    SceneOverride o{f.key, f.flag, text};
    if (f.type == SceneFlag::integer) o.value = integer_flag(f.flag, text);
    if (f.type == SceneFlag::real) o.value = number_flag(f.flag, text);
    out.push_back(std::move(o));
  }
  return out;
}

// The scene with the flags that override it and the flags that go with the run, each checked
// (InputError naming the flag, exit 2), before a kernel is made, a run starts or a file is written.
struct CheckedInput {
  Scene scene;
  bool method_auto = false;
  double tol = 1e-3;  // m: --modes auto / --method auto
};
CheckedInput checked_input(const SimulateArgs& a) {
  namespace fs = std::filesystem;
  CheckedInput in{load_scene(a.scene, scene_overrides(a))};
  Scene& scene = in.scene;
  in.method_auto = a.given("--method") && a.values.at("--method") == "auto";
  const bool method_auto = in.method_auto;
  if (method_auto) {
    // --method auto chooses the model, its modes, treatment and stepper (mode_selection.hpp).
    // (--modes and --kernel are plain options: given when not empty.)
    for (const auto& [f, given] : {std::pair<const char*, bool>{"--modes", !a.modes.empty()},
                                   {"--stretch", a.given("--stretch")},
                                   {"--bending", a.given("--bending")},
                                   {"--kernel", !a.kernel.empty()}})
      if (given) bad_flag(f, "--method auto chooses the model and its mode set; it cannot go with " + std::string(f));
    if (!scene.kernel_directory.empty())
      bad_flag("--method", "auto chooses the model; the scene's model.kernel names one set (" + scene.kernel_directory + ")");
    scene.method = Method::nonlinear;  // until the choice replaces it
  }
  // The choice replaces the scene's stepper unless --stepper is given: generalized-alpha's fixed
  // step or spectral radius would be left to another stepper (or ignored).
  if ((a.modes == "auto" || method_auto) && !a.given("--stepper") &&
      (scene.integrator.step > 0 || a.given("--rho-infinity")))
    bad_flag(
        a.modes == "auto" ? "--modes" : "--method",
        "auto chooses the stepper too; the fixed step (integrator.step = " + format_g(scene.integrator.step) +
            ") and --rho-infinity are generalized-alpha's: give --stepper generalized-alpha to keep them, or "
            "--step 0");
  if (a.given("--tol")) {
    if (a.modes != "auto" && !method_auto)
      bad_flag("--tol", "is the tolerance of --modes auto or --method auto; give it with one of them");
    in.tol = real_flag("--tol", a.tol, 0, scene.beam.L, "a tolerance in m, at most the beam's length");
  }
  if (scene.method == Method::fe)  // the FE has its own scheme, step and solver
    for (const char* flag : {"--stretch-treatment", "--mode-family", "--mass-solve", "--stepper", "--step",
                             "--rho-infinity", "--dense-output"})
      if (a.given(flag)) bad_flag(flag, "does nothing with method fe (its settings are --fe-scheme, --fe-step and --elements)");
  if (scene.method == Method::fe && a.modes == "auto")
    bad_flag("--modes", "auto chooses the mode set of a modal method; it cannot go with method fe");
  if (a.given("--kernel")) {
    std::error_code ec;
    if (!fs::is_directory(a.kernel, ec))
      bad_flag("--kernel", "expected a kernel set's directory (written by flexkane generate --out DIR); got '" + a.kernel + "'");
  }
  // (The scene file's method fe gives way to --kernel's set, as its other model values do.)
  if (!a.kernel.empty() && (a.modes == "auto" || (scene.method == Method::fe && a.given("--method"))))
    bad_flag("--kernel", std::string("a kernel set is one model; it cannot go with ") +
                             (a.modes == "auto" ? "--modes auto" : "method fe"));
  if (a.kernel.empty() && !scene.kernel_directory.empty() && a.modes == "auto")
    bad_flag("--modes", "auto chooses the mode set; the scene's model.kernel names one set (" + scene.kernel_directory + ")");
  if (a.given("--out")) {
    check_output_dir("--out", a.out);
    check_run_dir("--out", a.out);
  }
  return in;
}

int run_simulate(const SimulateArgs& a) {
  namespace fs = std::filesystem;
  CheckedInput in = checked_input(a);
  Scene& scene = in.scene;
  const bool method_auto = in.method_auto;
  const double tol = in.tol;
  KernelOptions kernels = kernel_options(a.quiet);
  // --kernel DIR (or the scene's model.kernel) decides the method and the mode counts.
  SimulateOptions set;
  set.kernels = kernels;
  set.kernel_directory = a.kernel;
  take_model_from_kernel_set(scene, set);
  const std::string out =
      a.given("--out") ? a.out
                       : "out/" + fs::path(a.scene).stem().string() + "_" + (method_auto ? "auto" : to_string(scene.method));
  if (!a.given("--out")) {
    check_output_dir("--out", out);
    check_run_dir("--out", out);
  }
  RunResult result;
  const bool want_shape = a.shape || a.plot;
  // On a terminal, for runs longer than a second: simulated time, steps, rate, time left.
  ProgressLine progress_line("flexkane simulate", a.quiet ? ProgressLine::Mode::off : ProgressLine::Mode::terminal);
  const auto progress = [&progress_line](const RunProgress& p) {
    if (!progress_line.due(p.t_end > 0 ? p.t / p.t_end : 1.0)) return;  // called at every sample
    const std::string where = "t = " + format_fixed(p.t, 2) + " / " + format_fixed(p.t_end, 2) + " s";
    progress_line.update(p.t_end > 0 ? p.t / p.t_end : 1.0, where, p.steps, "steps");
  };
  try {
    SimulateOptions opt;
    opt.kernels = kernels;
    opt.interpolation = a.dense_output == "cubic"      ? Interpolation::cubic
                        : a.dense_output == "quintic"  ? Interpolation::quintic
                        : a.dense_output == "extended" ? Interpolation::extended
                        : a.dense_output == "off"      ? Interpolation::none
                                                       : Interpolation::automatic;
    opt.measure_interpolation = a.measure_interpolation;
    opt.kernel_directory = a.kernel;
    opt.keep_states = want_shape;
    ChosenModel chosen = choose_model(scene,
                                            {.method = method_auto,
                                             .modes = a.modes == "auto",
                                             .tol = tol,
                                             .choose_treatment = !a.given("--stretch-treatment"),
                                             .choose_stepper = !a.given("--stepper")},
                                            opt);
    if (!a.quiet)
      for (const std::string& line : chosen.lines) std::cerr << "flexkane: " << line << "\n";
    opt.progress = progress;
    opt.keep_interrupted = true;  // SIGINT, SIGTERM: write what was computed
    // Interrupted during a selection, the run it stopped is the result: its history so far.
    result = run_chosen(scene, std::move(chosen), opt);  // every method, the FE too
    progress_line.finish();
  } catch (const ModelError& e) {  // bad input found building the model: named by its scene
    throw ModelError(a.scene + ": " + e.what());
  }
  std::vector<RunFile> shapes;
  if (want_shape) shapes = plot::shape_files(scene, result, plot::run_shape(scene, result, kShapePoints, kernels));
  write_run(out, result, shapes);  // all of them or none; EnvironmentError naming the path (exit 2)
  if (const int signal = interrupt_signal(); signal && result.ok) {
    // The run had reached its end: it is written whole and says ok, and so does the exit status.
    std::cerr << "flexkane: " << signal_name(signal) << " while writing; the run had reached its end and is written whole in "
              << out << (a.plot ? " (not drawn)" : "") << "\n";
    clear_interrupt();
    return kOk;
  }
  if (a.plot) {
    // The run is written: pictures that cannot be drawn (gnuplot failing) are a part of the
    // work that failed with its results kept, exit 1, whatever the exception (Interrupted too:
    // main makes it 128 + signal). The one catch outside main's mapping that decides a status.
    try {
      plot::PlotOptions po;
      po.out_dir = (std::filesystem::path(out) / "plots").string();
      const plot::PlotOutcome o = plot::plot_runs({plot::read_run(out)}, po);
      for (const auto& n : o.notices) std::cerr << "flexkane: note: " << n << "\n";
      if (!a.quiet) std::cerr << "flexkane: drew " << o.files.size() << " files into " << po.out_dir << "\n";
    } catch (const std::exception& e) {
      std::cerr << "flexkane: plotting " << out << ": " << e.what() << "\n";
      return kFailed;
    }
  }
  if (!a.quiet)
    std::cerr << "flexkane: " << (result.ok ? "ok" : "FAILED: " + result.reason) << "; " << result.steps << " steps, "
              << result.rhs_evals << " evaluations, " << result.wall_s << " s; wrote " << out << "\n";
  if (!a.quiet && !want_shape)
    std::cerr << "flexkane: `flexkane plot " << out << "` draws it; rerun with --shape (or --plot) for the animation\n";
  return result.ok ? kOk : kFailed;
}

}  // namespace

Runner add_simulate_command(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* sim = app.add_subcommand("simulate", "integrate a scene; writes DIR/history.csv and DIR/summary.json");
  sim->add_option("scene", a->scene, "scene file (TOML)")->required();
  for (const SceneFlag& f : kSceneFlags) a->options[f.flag] = sim->add_option(f.flag, a->values[f.flag], f.help);
  sim->add_option("--modes", a->modes,
                  "auto: the smallest mode set within --tol of the next larger sets; then the stretch treatment "
                  "(condensed when within --tol of dynamic and cheaper) and the stepper, unless given")
      ->check(CLI::IsMember({"auto"}));
  a->options["--tol"] = sim->add_option("--tol", a->tol, "tolerance of --modes auto and --method auto, m (tip deflection and left-end trajectory; default 1e-3)");
  a->options["--kernel"] = sim->add_option("--kernel", a->kernel, "a kernel set written by `flexkane generate --out DIR` (must fit the scene)");
  a->options["--out"] = sim->add_option("--out", a->out, "output directory");
  a->options["--dense-output"] = sim->add_option("--dense-output", a->dense_output,
                  "auto | cubic | quintic | extended: how samples are interpolated inside the steps; off: every "
                  "step stops at the samples (modal methods; for comparisons)")
      ->check(CLI::IsMember({"auto", "cubic", "quintic", "extended", "off"}));
  switch_flag(sim, "--measure-interpolation", a->measure_interpolation,
                "measure the interpolation error at every sample (summary: interpolation_error; slow; the FE: "
                "adaptive mode)");
  switch_flag(sim, "--quiet", a->quiet, "no progress or summary line");
  sim->add_flag("--shape", a->shape, "also write shape.csv (the deformed beam at every sample) and loads.csv")
      ->disable_flag_override();  // --shape=2 is refused, not read as true
  sim->add_flag("--plot", a->plot, "also draw the run into DIR/plots (as flexkane plot DIR does; implies --shape)")
      ->disable_flag_override();
  return [a] { return run_simulate(*a); };
}

Runner add_kernels_command(CLI::App& app) {
  app.add_subcommand("kernels", "list the shipped kernel sets");
  return [] {
    for (const fk_model_info* k : shipped_kernels())
      std::cout << k->model << "  variant " << k->variant << ", " << k->n_stretch << " stretch + " << k->n_bending
                << " bending modes, " << k->n_params << " parameters, " << k->n_constants << " constants\n";
    return kOk;
  };
}

}  // namespace flexkane::cli
