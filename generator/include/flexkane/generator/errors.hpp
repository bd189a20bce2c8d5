// Typed errors of the generator layer. Each names what it is about: a coordinate, a term,
// a file.
#pragma once

#include <stdexcept>
#include <string>

namespace flexkane::gen {

struct GeneratorError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The model specification is out of range (mode counts, variant, loads).
struct SpecError : GeneratorError {
  using GeneratorError::GeneratorError;
};

// A spatial integral the generator cannot reduce to a named modal integral.
struct UnsupportedIntegral : GeneratorError {
  UnsupportedIntegral(const std::string& term, const std::string& why)
      : GeneratorError("cannot reduce the spatial integral of " + term + ": " + why), term(term) {}
  std::string term;
};

// A derived quantity does not have the structure the kernels rely on (e.g. an equation
// that is not linear in the accelerations); names the equation and the coordinate.
struct StructureError : GeneratorError {
  StructureError(const std::string& where, const std::string& what)
      : GeneratorError(where + ": " + what), where(where) {}
  std::string where;
};

// Writing the emitted files failed.
struct EmitError : GeneratorError {
  using GeneratorError::GeneratorError;
};

}  // namespace flexkane::gen
