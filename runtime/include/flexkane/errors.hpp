// Typed errors of the runtime. An InputError is bad input, found before any work: a value from
// a scene file (origin = the file, with its line and key) or from outside it (origin = the
// command-line flag or the API keyword that gave it), and what was expected. The command line
// maps it to exit status 2, the Python module to ValueError.
#pragma once

#include <stdexcept>
#include <string>

namespace flexkane {

struct InputError : std::runtime_error {
  // origin: "scenes/p.toml" or "--rtol"; line 0 when there is none; key "" when the origin is
  // the key itself (a flag) or the whole file.
  InputError(const std::string& origin, int line, const std::string& key, const std::string& what);
  std::string origin, key;
  int line;
  std::string what_expected;  // the message without its origin
};

}  // namespace flexkane
