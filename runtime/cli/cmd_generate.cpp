// flexkane generate --variant V --stretch N --bending N [--loads L] [--tip] --out DIR
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/model_id.hpp"
#ifdef FLEXKANE_HAVE_GENERATOR
#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/version.hpp"
#endif

namespace flexkane::cli {

Runner add_generate_command(CLI::App& app) {
  struct Args {
    std::string variant = "present", loads = "all", out;
    std::string stretch = "2", bending = "3";
    bool quiet = false, version = false, tip = false, hub = false;
  };
  auto a = std::make_shared<Args>();
  auto* gen = app.add_subcommand("generate", "derive a model by Kane's method and emit its kernels into DIR");
  gen->add_option("--variant", a->variant, "present | present-sym | classical | consistent | nonlinear");
  gen->add_option("--stretch", a->stretch, "stretch modes mu1 >= 0");
  gen->add_option("--bending", a->bending, "bending modes mu2 >= 1");
  gen->add_option("--loads", a->loads, "load terms: comma-separated T, Ra, Rn, G (gravity), or all, none");
  switch_flag(gen, "--tip", a->tip, "a rigid tip body at s = L (issue 27)");
  switch_flag(gen, "--hub", a->hub, "a rigid hub at the left end (issue 27)");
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
    // The variant and the load terms by the model identity's own names (model_id.hpp).
    try {
      (void)parse_variant(a->variant);
    } catch (const ModelIdError& e) {
      bad_flag("--variant", e.what());
    }
    try {
      (void)parse_loads(a->loads);
    } catch (const ModelIdError& e) {
      bad_flag("--loads", e.what());
    }
    const int stretch = static_cast<int>(count_flag("--stretch", a->stretch, 0, 40, "stretch modes mu1"));
    const int bending = static_cast<int>(count_flag("--bending", a->bending, 1, 40, "bending modes mu2"));
    check_output_dir("--out", a->out, false);  // written in place, file by file
    std::string report;
    try {
      report = gen::generate(a->variant, stretch, bending, a->loads, a->out, a->tip, a->hub);
    } catch (const gen::SpecError& e) {  // a model the flags' checks let through: still bad input
      throw ModelError(e.what());
    } catch (const gen::EmitError& e) {  // the files could not be written
      throw EnvironmentError(e.what());
    }  // the generator's other errors (a structure it cannot reduce) are its bugs: internal error
    if (!a->quiet) std::cout << report << "\n";
    return kOk;
#else
    throw EnvironmentError("this build has no generator (configure with GiNaC: libginac-dev)");
#endif
  };
}

}  // namespace flexkane::cli
