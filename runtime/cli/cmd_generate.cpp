// flexkane generate --variant V --stretch N --bending N [--loads L] [--tip] [--hub] [--taper] --out DIR
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/load_slots.hpp"
#include "flexkane/model_id.hpp"
#ifdef FLEXKANE_HAVE_GENERATOR
#include "flexkane/generator/generate.hpp"
#include "flexkane/generator/version.hpp"
#endif

namespace flexkane::cli {

Runner add_generate_command(CLI::App& app) {
  struct Args {
    std::string variant = "present", loads = "all", out;
    std::string stretch = "2", bending = "3";
    bool quiet = false, version = false, tip = false, hub = false, damping = false, taper = false;
  };
  auto a = std::make_shared<Args>();
  auto* gen = app.add_subcommand("generate", "derive a model by Kane's method and emit its kernels into DIR");
  gen->add_option("--variant", a->variant, "present | present-sym | classical | consistent | nonlinear");
  gen->add_option("--stretch", a->stretch, "stretch modes mu1 >= 0");
  gen->add_option("--bending", a->bending, "bending modes mu2 >= 1");
  gen->add_option("--loads", a->loads, "load terms: comma-separated " + load_letters_help() + ", or all, none");
  switch_flag(gen, "--tip", a->tip, "a rigid tip body at s = L (issue 27)");
  switch_flag(gen, "--hub", a->hub, "a rigid hub at the left end (issue 27)");
  switch_flag(gen, "--damping", a->damping, "structural damping: Kelvin-Voigt eta and modal dashpots (issue 27)");
  switch_flag(gen, "--taper", a->taper, "a tapered beam: rho(x), EA(x), EI(x) inside the modal integrals (issue 27)");
  gen->add_option("--out", a->out, "output directory");
  switch_flag(gen, "--quiet", a->quiet, "print nothing on success");
  switch_flag(gen, "--version", a->version, "print the generator version");
  return [a]() -> int {
#ifdef FLEXKANE_HAVE_GENERATOR
    if (a->version) {
      std::cout << gen::version_line() << "\n";
      return kOk;
    }
    if (a->out.empty()) bad_flag("--out", "required; expected the directory to write the kernel set into");
    // The model identity from the flags, each checked and named by its flag (model_id.hpp).
    ModelId id;
    try {
      id.variant = parse_variant(a->variant);
    } catch (const ModelIdError& e) {
      bad_flag("--variant", e.what());
    }
    try {
      id.loads = parse_loads(a->loads);
    } catch (const ModelIdError& e) {
      bad_flag("--loads", e.what());
    }
    id.n_stretch = static_cast<int>(count_flag("--stretch", a->stretch, 0, kMaxModes, "stretch modes mu1"));
    id.n_bending = static_cast<int>(count_flag("--bending", a->bending, 1, kMaxModes, "bending modes mu2"));
    id.tip = a->tip;
    id.hub = a->hub;
    id.damping = a->damping;
    id.taper = a->taper;
    check_output_dir("--out", a->out, false);  // written in place, file by file
    // The one generate front; its errors go through the one exit-status mapping.
    const std::string report = gen::generate(id, a->out);
    if (!a->quiet) std::cout << report << "\n";
    return kOk;
#else
    throw EnvironmentError("this build has no generator (configure with GiNaC: libginac-dev)");
#endif
  };
}

}  // namespace flexkane::cli
