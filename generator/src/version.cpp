#include "flexkane/generator/version.hpp"

#include "flexkane/model_id.hpp"

namespace flexkane::gen {

extern const char* const kGeneratorSourceHash;  // source_hash.cpp, made by cmake/GeneratorSourceHash.cmake

std::string version_line() {
  return std::string("flexkane generator ") + kGeneratorVersion + " (sources " + kGeneratorSourceHash + ", " +
         FLEXKANE_GENERATOR_TOOLS + ")";
}

}  // namespace flexkane::gen
