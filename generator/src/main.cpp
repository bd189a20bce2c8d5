// flexkane-gen: the generator on its own (the build and the runtime's on-demand kernels
// call it; `flexkane generate` runs the same code).
#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <string>
#include <utility>

#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_emit.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/generator/version.hpp"

namespace {

// The whole of text as a decimal integer in [lo, hi], or nothing (CLI11's range check does not
// name the flag; std::stol alone would take "8x" as 8).
std::optional<int> integer_in(const std::string& text, long lo, long hi) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (text.empty() || used != text.size() || v < lo || v > hi) return std::nullopt;
  return static_cast<int>(v);
}

// The model a measurement variation starts from, parsed from flexkane-gen's flags (throws
// SpecError naming a bad variant or load list).
flexkane::gen::ModelSpec model_spec_of(const std::string& variant, int stretch, int bending, const std::string& loads,
                                       bool tip = false, bool hub = false) {
  namespace fg = flexkane::gen;
  fg::ModelSpec id;
  id.variant = fg::parse_variant(variant);
  id.n_stretch = stretch;
  id.n_bending = bending;
  id.loads = fg::parse_loads(loads);
  id.tip = tip;
  id.hub = hub;
  return id;
}

// A field model with other quadrature orders, the series law or the modal form: for the measurements of
// docs/field_models.md only (the hash then names the variation; the runtime loads such a set
// with --kernel DIR). Throws SpecError.
std::string generate_field_variation(const std::string& variant, int stretch, int bending, const std::string& loads,
                                     const std::string& out, const std::vector<int>& quadrature,
                                     const std::string& law, const std::string& integrals) {
  namespace fg = flexkane::gen;
  const fg::ModelSpec id = model_spec_of(variant, stretch, bending, loads);
  if (!fg::is_field_variant(id.variant))
    throw fg::SpecError("--quadrature, --foreshortening and --integrals apply to the field variants (consistent, nonlinear)");
  fg::FieldSpec spec = fg::field_spec(id);
  if (!quadrature.empty()) {
    spec.outer_order = spec.force_order = quadrature[0];
    if (quadrature.size() > 1) spec.inner_order = quadrature[1];
  }
  if (law == "series") spec.foreshortening = fg::Foreshortening::series;
  else if (law == "exact") spec.foreshortening = fg::Foreshortening::exact;
  else if (!law.empty()) throw fg::SpecError("--foreshortening " + law + ": expected exact or series");
  if (integrals == "modal") spec.integrals = fg::SpanIntegrals::modal;
  else if (integrals == "modal-table") spec.integrals = fg::SpanIntegrals::modal_table;
  else if (integrals == "modal-mass") spec.integrals = fg::SpanIntegrals::modal_mass;
  else if (!integrals.empty() && integrals != "quadrature")
    throw fg::SpecError("--integrals " + integrals + ": expected quadrature, modal, modal-table or modal-mass");
  const fg::EmittedKernelSet set = fg::emit_field_kernel_set(id, spec);
  std::string report = fg::write_kernel_set(set, out) + ": derived in " + std::to_string(set.derive_seconds) +
                       " s, emitted in " + std::to_string(set.emit_seconds) + " s";
  if (!set.modal_summary.empty()) report += "; " + set.modal_summary;
  return report;
}

// A modal-integral set with another loop threshold (EmitOptions::min_loop_block_entries): for
// the measurements of docs/kernel_bench.md only; the runtime loads such a set with --kernel DIR
// (keyed by its source), never as the model's on-demand set. Throws SpecError.
std::string generate_loop_variation(const std::string& variant, int stretch, int bending, const std::string& loads,
                                    const std::string& out, int loop_entries) {
  namespace fg = flexkane::gen;
  const fg::ModelSpec id = model_spec_of(variant, stretch, bending, loads);
  if (fg::is_field_variant(id.variant))
    throw fg::SpecError("--loop-entries applies to the modal-integral variants (present, present-sym, classical)");
  const fg::EmittedKernelSet set = fg::emit_kernel_set(id, fg::EmitOptions{.min_loop_block_entries = loop_entries});
  return fg::write_kernel_set(set, out) + ": derived in " + std::to_string(set.derive_seconds) + " s, emitted in " +
         std::to_string(set.emit_seconds) + " s";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flexkane-gen: derive the Seo-Yoo beam by Kane's method and emit C++ kernels"};
  std::string variant = "present", loads = "all", out;
  int stretch = 2, bending = 3;
  bool quiet = false, version = false, tip = false, hub = false;
  std::vector<std::string> quadrature_text;  // parsed below, so that a bad value names the flag
  std::string law, integrals;
  std::string loop_entries_text;  // parsed below, as --quadrature, so that a bad value names the flag
  app.add_option("--variant", variant, "present | present-sym | classical");
  app.add_option("--stretch", stretch, "stretch modes mu1 >= 0");
  app.add_option("--bending", bending, "bending modes mu2 >= 1");
  app.add_option("--loads", loads, "load terms: comma-separated T, Ra, Rn, G (gravity), H (on the hub), D (distributed), or all, none");
  app.add_flag("--tip", tip, "a rigid tip body at s = L (mass, inertia, offset as kernel properties)");
  app.add_flag("--hub", hub, "a rigid hub at the left end (mass, inertia, radius as kernel properties)");
  app.add_option("--out", out, "output directory (the kernel goes directly into it)");
  app.add_flag("--version", version, "print the generator version");
  // Measurement options (docs/field_models.md), not shown in --help.
  app.add_option("--quadrature", quadrature_text, "field models: OUTER [INNER] Gauss orders")->expected(1, 2)->group("");
  app.add_option("--foreshortening", law, "field models: exact | series (u2'^2/2 + u2'^4/8)")->group("");
  app.add_option("--integrals", integrals, "consistent: quadrature | modal | modal-table | modal-mass (M, f as polynomials in q)")->group("");
  app.add_option("--loop-entries", loop_entries_text,
                 "modal-integral variants: matrices of at least N entries as loops, 0 none (docs/kernel_bench.md)")
      ->group("");
  app.add_flag("--quiet", quiet, "print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (version) {
    std::cout << flexkane::gen::version_line() << "\n";
    return 0;
  }
  if (out.empty()) {
    std::cerr << "flexkane-gen: --out DIR is required\n";
    return 2;
  }
  // FieldSpec reads an order of 0 as "the default", so 0 and negatives are refused here.
  std::vector<int> quadrature;
  for (const std::string& t : quadrature_text) {
    const std::optional<int> order = integer_in(t, 1, 400);
    if (!order) {
      std::cerr << "flexkane-gen: --quadrature " << t << ": expected a Gauss order of 1..400\n";
      return 2;
    }
    quadrature.push_back(*order);
  }
  int loop_entries = -1;  // -1: the generator's policy
  if (app.count("--loop-entries")) {
    const std::optional<int> entries = integer_in(loop_entries_text, 0, 1 << 20);
    if (!entries) {
      std::cerr << "flexkane-gen: --loop-entries " << loop_entries_text << ": expected a matrix size of 0..1048576 entries\n";
      return 2;
    }
    loop_entries = *entries;
  }
  // An empty value would read as the option left out (the default form); refuse it instead.
  for (const auto& [flag, value] : {std::pair<const char*, const std::string*>{"--foreshortening", &law}, {"--integrals", &integrals}})
    if (app.count(flag) && value->empty()) {
      std::cerr << "flexkane-gen: " << flag << ": expected a value, got an empty string\n";
      return 2;
    }
  try {
    const bool field_variation = !quadrature.empty() || !law.empty() || !integrals.empty();
    if ((tip || hub) && (field_variation || loop_entries >= 0))
      throw flexkane::gen::SpecError("--tip and --hub do not combine with the measurement variations");
    if (field_variation && loop_entries >= 0)
      throw flexkane::gen::SpecError("--loop-entries does not combine with the field models' options");
    const std::string report =
        field_variation     ? generate_field_variation(variant, stretch, bending, loads, out, quadrature, law, integrals)
        : loop_entries >= 0 ? generate_loop_variation(variant, stretch, bending, loads, out, loop_entries)
                            : flexkane::gen::generate(variant, stretch, bending, loads, out, tip, hub);
    if (!quiet) std::cout << report << "\n";
  } catch (const flexkane::gen::SpecError& e) {
    std::cerr << "flexkane-gen: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flexkane-gen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
