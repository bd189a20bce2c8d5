// Variations of a model's standard kernel set (the field models' other quadrature orders,
// foreshortening law or strain measure, the modal form): their hash and name are the identity's.
#pragma once

#include <string>

#include "flexkane/model_id.hpp"

namespace flexkane {

// `variation` is the variation's canonical text (" quadrature=16x12+4 foreshortening=series");
// empty for the standard set, whose hash and prefix are id.hash() and id.symbol_prefix(). The
// hash covers the variation; the prefix carries its first 8 digits ("nonlinear_2x3_v1a2b3c4d"):
// a variation under the standard name, loaded with --kernel DIR, would bind to the shipped set's
// functions.
std::string variation_hash(const ModelId& id, const std::string& variation);
std::string variation_symbol_prefix(const ModelId& id, const std::string& variation);

}  // namespace flexkane
