// flexkane-gen: the generator on its own (the build and the runtime's on-demand kernels
// call it; `flexkane generate` runs the same code: generate.hpp), its errors through the command
// line's one exit-status mapping (runtime/cli/exit_status.hpp).
#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <string>
#include <utility>

#include "exit_status.hpp"
#include "flags.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/generator/generate.hpp"
#include "flexkane/generator/version.hpp"
#include "flexkane/load_slots.hpp"
#include "flexkane/output_dir.hpp"

namespace {

// flexkane-gen's flags as given (parsed and checked by run).
struct Words {
  std::string variant = "present", loads = "all", out, stretch = "2", bending = "3";
  bool quiet = false, tip = false, hub = false, damping = false, taper = false;
  std::vector<std::string> quadrature;
  std::string law, integrals, loop_entries;
};

// flexkane-gen's words as a ModelId and GenerateOptions, each checked and named by its flag as
// `flexkane generate` checks them (flags.hpp: exit 2), then the one generate front.
int run(const CLI::App& app, const Words& w) {
  using flexkane::cli::bad_flag;
  if (w.out.empty()) bad_flag("--out", "required; expected the directory to write the kernel set into");
  flexkane::ModelId id;
  try {
    id.variant = flexkane::parse_variant(w.variant);
  } catch (const flexkane::ModelIdError& e) {
    bad_flag("--variant", e.what());
  }
  try {
    id.loads = flexkane::parse_loads(w.loads);
  } catch (const flexkane::ModelIdError& e) {
    bad_flag("--loads", e.what());
  }
  id.n_stretch = static_cast<int>(flexkane::cli::count_flag("--stretch", w.stretch, 0, flexkane::kMaxModes, "stretch modes mu1"));
  id.n_bending = static_cast<int>(flexkane::cli::count_flag("--bending", w.bending, 1, flexkane::kMaxModes, "bending modes mu2"));
  id.tip = w.tip;
  id.hub = w.hub;
  id.damping = w.damping;
  id.taper = w.taper;
  flexkane::gen::GenerateOptions o;
  // FieldSpec reads an order of 0 as "the default", so 0 and negatives are refused here.
  for (const std::string& t : w.quadrature)
    o.quadrature.push_back(static_cast<int>(flexkane::cli::count_flag("--quadrature", t, 1, 400, "a Gauss order")));
  if (app.count("--loop-entries"))
    o.loop_entries = static_cast<int>(flexkane::cli::count_flag("--loop-entries", w.loop_entries, 0, 1 << 20, "a matrix size in entries"));
  // An empty value would read as the option left out (the default form); refuse it instead.
  for (const auto& [flag, value] : {std::pair<const char*, const std::string*>{"--foreshortening", &w.law}, {"--integrals", &w.integrals}})
    if (app.count(flag) && value->empty()) bad_flag(flag, "expected a value, got an empty string");
  namespace fg = flexkane::gen;
  if (w.law == "series") o.foreshortening = fg::Foreshortening::series;
  else if (w.law == "exact") o.foreshortening = fg::Foreshortening::exact;
  else if (!w.law.empty()) bad_flag("--foreshortening", w.law + ": expected exact or series");
  if (w.integrals == "quadrature") o.integrals = fg::SpanIntegrals::quadrature;
  else if (w.integrals == "modal") o.integrals = fg::SpanIntegrals::modal;
  else if (w.integrals == "modal-table") o.integrals = fg::SpanIntegrals::modal_table;
  else if (w.integrals == "modal-mass") o.integrals = fg::SpanIntegrals::modal_mass;
  else if (!w.integrals.empty()) bad_flag("--integrals", w.integrals + ": expected quadrature, modal, modal-table or modal-mass");
  flexkane::check_output_dir("--out", w.out);
  const std::string report = fg::generate(id, w.out, o);
  if (!w.quiet) std::cout << report << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flexkane-gen: derive the Seo-Yoo beam by Kane's method and emit C++ kernels"};
  Words w;
  bool version = false;
  app.add_option("--variant", w.variant, "present | present-sym | classical | consistent | nonlinear");
  app.add_option("--stretch", w.stretch, "stretch modes mu1 >= 0");
  app.add_option("--bending", w.bending, "bending modes mu2 >= 1");
  app.add_option("--loads", w.loads, "load terms: comma-separated " + flexkane::load_letters_help() + ", or all, none");
  app.add_flag("--tip", w.tip, "a rigid tip body at s = L (mass, inertia, offset as kernel properties)");
  app.add_flag("--hub", w.hub, "a rigid hub at the left end (mass, inertia, radius as kernel properties)");
  app.add_flag("--damping", w.damping, "structural damping: Kelvin-Voigt eta and modal dashpots c2_k (kernel properties)");
  app.add_flag("--taper", w.taper, "a tapered beam: rho(x), EA(x), EI(x) inside the modal integrals (issue 27)");
  app.add_option("--out", w.out, "output directory (the kernel goes directly into it)");
  app.add_flag("--version", version, "print the generator version");
  // Measurement options (docs/field_models.md), not shown in --help.
  app.add_option("--quadrature", w.quadrature, "field models: OUTER [INNER] Gauss orders")->expected(1, 2)->group("");
  app.add_option("--foreshortening", w.law, "field models: exact | series (u2'^2/2 + u2'^4/8)")->group("");
  app.add_option("--integrals", w.integrals, "consistent: quadrature | modal | modal-table | modal-mass (M, f as polynomials in q)")->group("");
  app.add_option("--loop-entries", w.loop_entries,
                 "modal-integral variants: matrices of at least N entries as loops, 0 none (docs/kernel_bench.md)")
      ->group("");
  app.add_flag("--quiet", w.quiet, "print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (version) {
    std::cout << flexkane::gen::version_line() << "\n";
    return 0;
  }
  try {
    return run(app, w);
  } catch (...) {
    return flexkane::cli::exit_status_of_current_exception("flexkane-gen: ", std::cerr);
  }
}
