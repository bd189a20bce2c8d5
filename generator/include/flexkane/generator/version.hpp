// The generator's identity, as `flexkane-gen --version` and `flexkane generate --version` print
// it: the release version, a hash of the sources that decide what it emits, GiNaC's and CLN's
// versions. The kernel cache key carries this line (runtime/src/kernel_cache.cpp).
#pragma once

#include <string>

namespace flexkane::gen {

// "flexkane generator 0.1.0 (sources 1a2b3c4d5e6f7a8b, GiNaC 1.8.6 CLN 1.3.6)"
std::string version_line();

}  // namespace flexkane::gen
