// Numbers as text, written once (issue 29 item 7): the messages, labels, titles and files that
// print a number go through these, so that one format reads the same everywhere.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>

namespace flexkane {

// printf's %.*g: `digits` significant digits; 6 is what an ostream prints by default (the same
// bytes as `std::ostringstream() << v`).
inline std::string format_g(double v, int digits = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// printf's %.*f: `decimals` digits after the point (labels such as "t = 3.20 s").
inline std::string format_fixed(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// format_g(v, digits) appended to `out`, without a string of its own: for the rows of a CSV file.
inline void append_g(std::string& out, double v, int digits) {
  char b[64];
  const int n = std::snprintf(b, sizeof b, "%.*g", digits, v);
  out.append(b, static_cast<std::size_t>(n));
}

// The shortest text that reads back as the same double (std::to_chars), for files read again.
inline std::string format_shortest(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace flexkane
