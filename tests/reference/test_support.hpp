// What the reference tests share: the seed, the paper's two beams, and the text of a state.
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>

namespace flexkane::reference {

// FLEXKANE_TEST_SEED if set, else 20020427; tests print it.
inline unsigned test_seed() {
  if (const char* s = std::getenv("FLEXKANE_TEST_SEED"))
    return static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  return 20020427u;
}

// Table 1 of the paper (SI units).
struct Beam {
  const char* name;
  double rho, E, S, I, L;
};
inline constexpr Beam kBeams[] = {{"Problem 1", 1.2, 70e9, 4e-4, 2e-7, 10.0},
                                  {"Problem 2", 1.0, 1e9, 1e-5, 5e-7, 10.0}};

// The text of a test state (q, u, loads) to 17 digits, so that a failure can be replayed.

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
