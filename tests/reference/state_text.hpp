// The text of a test state (q, u, loads) to 17 digits, so that a failure can be replayed.
#pragma once

#include <sstream>
#include <string>

namespace flexkane::reference {

template <class Q, class U, class L>
std::string state_text(const Q& q, const U& u, const L& loads) {
  std::ostringstream os;
  os.precision(17);
  auto list = [&os](const char* name, const auto& v) {
    os << name << " = [";
    for (double x : v) os << x << " ";
    os << "]";
  };
  list("q", q);
  os << ", ";
  list("u", u);
  os << ", ";
  list("loads", loads);
  return os.str();
}

}  // namespace flexkane::reference
