#include "flexkane/generator/generate.hpp"

#include <sstream>

#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_emit.hpp"

namespace flexkane::gen {

namespace {

// A field model with other quadrature orders, the series law or the modal form.
std::string generate_field_variation(const ModelId& id, const std::string& out, const GenerateOptions& o) {
  if (!is_field_variant(id.variant))
    throw SpecError("--quadrature, --foreshortening and --integrals apply to the field variants (consistent, nonlinear)");
  FieldSpec spec = field_spec(id);
  if (!o.quadrature.empty()) {
    spec.outer_order = spec.force_order = o.quadrature[0];
    if (o.quadrature.size() > 1) spec.inner_order = o.quadrature[1];
  }
  if (o.foreshortening) spec.foreshortening = *o.foreshortening;
  if (o.integrals) spec.integrals = *o.integrals;
  const EmittedKernelSet set = emit_field_kernel_set(id, spec);
  std::string report = write_kernel_set(set, out) + ": derived in " + std::to_string(set.derive_seconds) +
                       " s, emitted in " + std::to_string(set.emit_seconds) + " s";
  if (!set.modal_summary.empty()) report += "; " + set.modal_summary;
  return report;
}

// A modal-integral set with another loop threshold.
std::string generate_loop_variation(const ModelId& id, const std::string& out, int loop_entries) {
  if (is_field_variant(id.variant))
    throw SpecError("--loop-entries applies to the modal-integral variants (present, present-sym, classical)");
  const EmittedKernelSet set = emit_kernel_set(id, EmitOptions{.min_loop_block_entries = loop_entries});
  return write_kernel_set(set, out) + ": derived in " + std::to_string(set.derive_seconds) + " s, emitted in " +
         std::to_string(set.emit_seconds) + " s";
}

}  // namespace

std::string generate(const ModelId& id, const std::string& out_dir, const GenerateOptions& options) {
  try {
    validate(id);
  } catch (const ModelIdError& e) {
    throw SpecError(e.what());
  }
  const bool loops = options.loop_entries >= 0;
  if ((id.tip || id.hub || id.taper) && (options.field_variation() || loops))
    throw SpecError("--tip, --hub and --taper do not combine with the measurement variations");
  if (id.damping && (options.field_variation() || loops))
    throw SpecError("--damping does not combine with the measurement variations");
  if (options.field_variation() && loops) throw SpecError("--loop-entries does not combine with the field models' options");
  if (options.field_variation()) return generate_field_variation(id, out_dir, options);
  if (loops) return generate_loop_variation(id, out_dir, options.loop_entries);
  const EmittedKernelSet set = emit_kernel_set(id);
  std::ostringstream report;
  report << write_kernel_set(set, out_dir) << ": derived in " << set.derive_seconds << " s, emitted in "
         << set.emit_seconds << " s";
  return report.str();
}

}  // namespace flexkane::gen
