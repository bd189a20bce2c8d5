// Emitting a field model's kernel set (consistent, nonlinear): the pointwise densities of
// field_model.hpp printed into the quadrature loops of templates/field_kernel.cpp.in.
#pragma once

#include <string>

#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/field_model.hpp"

namespace flexkane::gen {

// The kernel set of a field variant (consistent, nonlinear), named by its model identity; the
// quadrature orders (spec's, or the defaults) are part of its header and hash. The first form
// emits the identity's own field spec.
EmittedKernelSet emit_field_kernel_set(const ModelId& id);
EmittedKernelSet emit_field_kernel_set(const ModelId& id, const FieldSpec& spec);

// The text of templates/field_kernel.cpp.in, embedded at build time.
const std::string& field_kernel_template();

}  // namespace flexkane::gen
