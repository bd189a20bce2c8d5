// flexkane: the command line. Exit status 0 = the run reached its end, 1 = the integration
// failed (what was computed is kept, summary.json says why and when), 2 = bad input
// (nothing written; the message names the file, the key and what was expected).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "flexkane/kernels.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"
#ifdef FLEXKANE_HAVE_GENERATOR
#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#endif
#ifdef FLEXKANE_HAVE_FE
#include "flexkane/fe.hpp"
#endif

namespace fs = std::filesystem;

namespace {

constexpr int kOk = 0, kFailed = 1, kBadInput = 2;

std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("flexkane") : p.string();
}

flexkane::KernelOptions kernel_options(bool quiet) {
  flexkane::KernelOptions o;
#ifdef FLEXKANE_HAVE_GENERATOR
  o.generator = {self_exe(), "generate"};
#endif
  if (!quiet) o.log = [](const std::string& m) { std::cerr << "flexkane: " << m << "\n"; };
  return o;
}

struct SimulateArgs {
  std::string scene, method, out, stepper, mass_solve;
  int stretch = -1, bending = -1, elements = -1;
  double rtol = -1, t_end = -1;
  bool quiet = false;
};

int run_simulate(const SimulateArgs& a) {
  flexkane::Scene scene;
  try {
    scene = flexkane::load_scene(a.scene);
    if (!a.method.empty()) scene.method = a.method;
    if (a.stretch >= 0) scene.stretch = a.stretch;
    if (a.bending >= 0) scene.bending = a.bending;
    if (a.rtol > 0) scene.integrator.rtol = a.rtol;
    if (!a.stepper.empty()) scene.integrator.stepper = a.stepper;
    if (!a.mass_solve.empty()) scene.integrator.mass_solve = a.mass_solve;
    if (a.elements > 0) scene.fe.elements = a.elements;
    if (a.t_end > 0) scene.output.t_end = a.t_end;
    flexkane::validate_scene(scene);
  } catch (const flexkane::SceneError& e) {
    std::cerr << "flexkane: " << e.what() << "\n";
    return kBadInput;
  }
  const std::string out = a.out.empty() ? "out/" + fs::path(a.scene).stem().string() + "_" + scene.method : a.out;
  flexkane::RunResult result;
  try {
    if (scene.method == "fe") {
#ifdef FLEXKANE_HAVE_FE
      result = flexkane::fe::simulate(scene);
#else
      std::cerr << "flexkane: method fe: this build has no FE reference\n";
      return kBadInput;
#endif
    } else {
      flexkane::SimulateOptions opt;
      opt.kernels = kernel_options(a.quiet);
      double next = 0;
      if (!a.quiet && isatty(2))
        opt.progress = [&](double t) {
          if (t >= next) {
            std::fprintf(stderr, "\rflexkane: t = %.2f / %.2f s", t, scene.output.t_end);
            next = t + scene.output.t_end / 50;
          }
        };
      result = flexkane::simulate_modal(scene, opt);
      if (opt.progress) std::fprintf(stderr, "\n");
    }
  } catch (const flexkane::KernelError& e) {
    std::cerr << "flexkane: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "flexkane: " << a.scene << ": " << e.what() << "\n";
    return kBadInput;
  }
  try {
    flexkane::write_run(out, result);
  } catch (const std::exception& e) {
    std::cerr << "flexkane: " << e.what() << "\n";
    return kFailed;
  }
  if (!a.quiet) {
    std::cerr << "flexkane: " << (result.ok ? "ok" : "FAILED: " + result.reason) << "; " << result.steps << " steps, "
              << result.rhs_evals << " evaluations, " << result.wall_s << " s; wrote " << out << "\n";
  }
  return result.ok ? kOk : kFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flexkane: flexible beams in large overall motion (Seo & Yoo 2002) with generated kernels"};
  app.require_subcommand(1);

  SimulateArgs sa;
  auto* sim = app.add_subcommand("simulate", "integrate a scene; writes DIR/history.csv and DIR/summary.json");
  sim->add_option("scene", sa.scene, "scene file (TOML)")->required();
  sim->add_option("--method", sa.method, "present | present-sym | classical | fe");
  sim->add_option("--stretch", sa.stretch, "stretch modes (overrides the scene)");
  sim->add_option("--bending", sa.bending, "bending modes (overrides the scene)");
  sim->add_option("--rtol", sa.rtol, "relative tolerance (overrides the scene)");
  sim->add_option("--stepper", sa.stepper, "rkf45 | rkck | rk8pd | rk4imp | msbdf | bsimp");
  sim->add_option("--mass-solve", sa.mass_solve, "auto | structured | lu | cholesky");
  sim->add_option("--elements", sa.elements, "FE elements (overrides the scene)");
  sim->add_option("--t-end", sa.t_end, "end time in s (overrides the scene)");
  sim->add_option("--out", sa.out, "output directory");
  sim->add_flag("--quiet", sa.quiet, "no progress or summary line");

#ifdef FLEXKANE_HAVE_GENERATOR
  std::string gvariant = "present", gloads = "all", gout;
  int gstretch = 2, gbending = 3;
  bool gquiet = false, gversion = false;
  auto* gen = app.add_subcommand("generate", "derive a model by Kane's method and emit its kernels into DIR");
  gen->add_option("--variant", gvariant, "present | present-sym | classical");
  gen->add_option("--stretch", gstretch, "stretch modes mu1 >= 0");
  gen->add_option("--bending", gbending, "bending modes mu2 >= 1");
  gen->add_option("--loads", gloads, "load terms: comma-separated T, Ra, Rn, or all, none");
  gen->add_option("--out", gout, "output directory");
  gen->add_flag("--quiet", gquiet, "print nothing on success");
  gen->add_flag("--version", gversion, "print the generator version");
#endif

  auto* list = app.add_subcommand("kernels", "list the shipped kernel sets");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kBadInput;
  }

  if (sim->parsed()) return run_simulate(sa);
  if (list->parsed()) {
    for (const fk_model_info* k : flexkane::shipped_kernels())
      std::cout << k->model << "  variant " << k->variant << ", " << k->n_stretch << " stretch + " << k->n_bending
                << " bending modes, " << k->n_params << " parameters\n";
    return kOk;
  }
#ifdef FLEXKANE_HAVE_GENERATOR
  if (gen->parsed()) {
    if (gversion) {
      std::cout << "flexkane generator " << flexkane::gen::kGeneratorVersion << "\n";
      return kOk;
    }
    if (gout.empty()) {
      std::cerr << "flexkane generate: --out DIR is required\n";
      return kBadInput;
    }
    try {
      flexkane::gen::ModelSpec spec;
      spec.variant = flexkane::gen::parse_variant(gvariant);
      spec.n_stretch = gstretch;
      spec.n_bending = gbending;
      spec.loads = flexkane::gen::parse_loads(gloads);
      const auto set = flexkane::gen::emit_kernel_set(spec);
      const auto path = flexkane::gen::write_kernel_set(set, gout);
      if (!gquiet) std::cout << path << ": derived in " << set.derive_seconds << " s, emitted in " << set.emit_seconds << " s\n";
    } catch (const flexkane::gen::SpecError& e) {
      std::cerr << "flexkane generate: " << e.what() << "\n";
      return kBadInput;
    } catch (const std::exception& e) {
      std::cerr << "flexkane generate: " << e.what() << "\n";
      return kFailed;
    }
    return kOk;
  }
#endif
  return kBadInput;
}
