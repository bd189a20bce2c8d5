// flexkane linearize SCENE [--method M --stretch N --bending N] [--at T | --steady] [--out DIR]
// (issue 26, docs/linear.md): the linear model x' = A x + B w, y = C x + D w about an operating
// point, its eigen-analysis (method fe: the FE's, in a frame turning with the beam), and for a
// prescribed steady spin the FE's beside a modal method's.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::cli {
namespace {

struct LinearizeArgs {
  std::string scene, out, at, method, stretch, bending, elements;
  bool steady = false, quiet = false;
  CLI::Option *at_opt = nullptr, *out_opt = nullptr, *method_opt = nullptr, *stretch_opt = nullptr,
              *bending_opt = nullptr, *elements_opt = nullptr;
};

std::vector<SceneOverride> overrides(const LinearizeArgs& a) {
  std::vector<SceneOverride> o;
  if (a.method_opt->count()) o.push_back({"model.method", "--method", a.method});
  if (a.stretch_opt->count())
    o.push_back({"model.stretch", "--stretch", integer_flag("--stretch", a.stretch)});
  if (a.bending_opt->count())
    o.push_back({"model.bending", "--bending", integer_flag("--bending", a.bending)});
  if (a.elements_opt->count())
    o.push_back({"fe.elements", "--elements", integer_flag("--elements", a.elements)});
  return o;
}

void print_modes(const linear::LinearModel& lm, const std::vector<linear::FeSpin>& fe) {
  std::cerr << "flexkane linearize: " << lm.model << " about " << linear::point_kind_name(lm.point.kind)
            << " (" << lm.point.how << "); A is " << lm.A.rows() << " x " << lm.A.cols() << "\n";
  int shown = 0;
  for (const linear::Mode& m : lm.modes) {
    if (m.kind == "rigid" || ++shown > 6) continue;
    std::fprintf(stderr, "  mode %d %s %d: %s %.6g rad/s (%.6g Hz), damping ratio %.3g\n", m.number,
                 m.kind.c_str(), m.order, m.oscillating ? "frequency" : "NOT OSCILLATING, |lambda|",
                 m.oscillating ? m.frequency : m.natural,
                 (m.oscillating ? m.frequency : m.natural) / (2 * M_PI), m.damping_ratio);
  }
  for (const linear::FeSpin& f : fe)
    for (const linear::Mode& m : f.modes)
      if (m.number <= 3)
        std::fprintf(stderr, "  fe (%d elements) mode %d %s %d: %.6g rad/s\n", f.elements, m.number,
                     m.kind.c_str(), m.order, m.frequency);
}

int run_linearize(const LinearizeArgs& a) {
  namespace fs = std::filesystem;
  const Scene scene = load_scene(a.scene, overrides(a));
  linear::LinearizeOptions opt;
  if (a.at_opt->count()) {
    const double T = number_flag("--at", a.at);
    opt.at = T;
  }
  opt.steady = a.steady;
  opt.kernels = kernel_options(a.quiet);
  const std::string out = a.out_opt->count() ? a.out : "out/" + fs::path(a.scene).stem().string() + "_linear";
  check_output_dir("--out", out);
  linear::LinearModel lm;
  std::vector<linear::FeSpin> fe;
  try {
    lm = linear::linearize(scene, opt);
    // The FE about the same steady spin (with the scene's loads), from its tangent stiffness and
    // mass: its modes beside the modal method's.
    if (lm.point.kind == linear::PointKind::steady_prescribed && lm.method != "fe" && linear::have_fe()) {
      Scene s = scene;
      s.method = Method::fe;
      fe.push_back(linear::as_fe_spin(linear::linearize(s, opt)));
    }
  } catch (const ModelError& e) {
    throw ModelError(a.scene + ": " + e.what());
  }
  for (const std::string& n : linear::write_linear_model(out, lm, fe))
    if (!a.quiet) std::cerr << "flexkane linearize: note: " << n << "\n";
  if (!a.quiet) {
    print_modes(lm, fe);
    std::cerr << "flexkane linearize: wrote " << out << "\n";
  }
  return kOk;
}

}  // namespace

Runner add_linearize_command(CLI::App& app) {
  auto a = std::make_shared<LinearizeArgs>();
  auto* c = app.add_subcommand(
      "linearize",
      "the linear model x' = A x + B w, y = C x + D w of a scene about an operating point, with its "
      "eigen-analysis; writes DIR/linear_model.json, A.csv .. D.csv, linear_model.npz, modes.csv, "
      "mode_shapes.csv and a picture");
  c->add_option("scene", a->scene, "scene file (TOML)")->required();
  a->method_opt =
      c->add_option("--method", a->method, "present | present-sym | classical | consistent | nonlinear | fe");
  a->stretch_opt = c->add_option("--stretch", a->stretch, "stretch modes (overrides the scene)");
  a->bending_opt = c->add_option("--bending", a->bending, "bending modes (overrides the scene)");
  a->elements_opt =
      c->add_option("--elements", a->elements, "FE elements (overrides the scene's fe.elements): of --method fe, and of the FE's modes beside a modal method's at a prescribed steady spin");
  a->at_opt = c->add_option("--at", a->at,
                            "the operating point: the state of the scene's run at T s (default: T = 0)");
  switch_flag(c, "--steady", a->steady,
              "the operating point: the stretched equilibrium under the scene's prescribed constant spin, or "
              "a steady "
              "free spin (the run's final spin when the scene has loads)");
  a->out_opt = c->add_option("--out", a->out, "output directory (default out/<scene>_linear)");
  switch_flag(c, "--quiet", a->quiet, "no summary");
  return [a] { return run_linearize(*a); };
}

}  // namespace flexkane::cli
