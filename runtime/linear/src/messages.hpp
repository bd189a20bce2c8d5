// What the linear-model checks say: numbers in messages, and the InputError naming a flag or
// keyword. Internal to flexkane::linear.
#pragma once

#include <sstream>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/format.hpp"

namespace flexkane::linear {

inline std::string num(double v) { return format_g(v, 10); }

[[noreturn]] inline void bad(const std::string& origin, const std::string& what) {
  throw InputError(origin, 0, "", what);
}

}  // namespace flexkane::linear
