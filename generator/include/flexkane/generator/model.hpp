// What the generator is asked for: a model identity (variant, mode counts, load terms; see
// flexkane/model_id.hpp, shared with the runtime and the build).
#pragma once

#include "flexkane/model_id.hpp"

namespace flexkane::gen {

using flexkane::kGeneratorVersion;
using flexkane::LoadSet;
using flexkane::Variant;
using ModelSpec = flexkane::ModelId;

using flexkane::parse_loads;
using flexkane::parse_variant;

}  // namespace flexkane::gen
