// The one generate front: flexkane-gen, `flexkane generate` and Python's flexkane.generate
// parse their words into a ModelId (model_id.hpp) and call generate(id, out, options).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "flexkane/generator/field_model.hpp"
#include "flexkane/model_id.hpp"

namespace flexkane::gen {

// Variations for measurements only (docs/field_models.md, docs/kernel_bench.md; flexkane-gen's
// hidden flags): the model hash then names the variation, and the runtime loads such a set with
// --kernel DIR, never as the model's on-demand set. None by default.
struct GenerateOptions {
  std::vector<int> quadrature;                   // field models: OUTER [INNER] Gauss orders (>= 1)
  std::optional<Foreshortening> foreshortening;  // field models: exact | series
  std::optional<SpanIntegrals> integrals;        // field models: quadrature | modal | ...
  int loop_entries = -1;  // modal-integral variants: EmitOptions::min_loop_block_entries (-1: default)
  bool field_variation() const { return !quadrature.empty() || foreshortening || integrals; }
};

// Derives the model, emits its kernel set and writes it into out_dir (made if missing). Returns
// the report line ("<path>: derived in .. s, emitted in .. s"). Throws SpecError for a model or a
// combination it does not make (mode counts out of range, a variation of the wrong variant),
// EmitError when the files cannot be written.
std::string generate(const ModelId& id, const std::string& out_dir, const GenerateOptions& options = {});

}  // namespace flexkane::gen
