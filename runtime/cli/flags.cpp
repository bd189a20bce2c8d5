#include "flags.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "flexkane/format.hpp"
#include "flexkane/output_dir.hpp"

namespace flexkane::cli {
namespace {

std::string num(double v) { return format_g(v); }

}  // namespace

void bad_flag(const std::string& flag, const std::string& what) { throw InputError(flag, 0, "", what); }

std::int64_t integer_flag(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || std::isspace(static_cast<unsigned char>(text[0])))
    bad_flag(flag, "expected a whole number; got '" + text + "'");
  return v;
}

double number_flag(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || std::isspace(static_cast<unsigned char>(text[0])))
    bad_flag(flag, "expected a number; got '" + text + "'");
  // strtod's hexadecimal floats (0x1p-7) are not numbers of a scene file (TOML) or a whole-number flag.
  if (text.find_first_of("xX") != std::string::npos)
    bad_flag(flag, "expected a decimal number; got '" + text + "'");
  if (errno == ERANGE && std::isinf(v)) bad_flag(flag, "expected a finite number; got '" + text + "'");
  if (errno == ERANGE && v == 0)  // 1e-400 would be read as 0, and refused or used as 0
    bad_flag(flag,
             "expected a number of magnitude at least " + format_g(DBL_MIN) + " (or 0); got '" + text + "'");
  return v;
}

long count_flag(const std::string& flag, const std::string& text, long lo, long hi, const std::string& what) {
  const std::int64_t v = integer_flag(flag, text);
  if (v < lo || v > hi)
    bad_flag(flag, "expected " + what + ", " + std::to_string(lo) + ".." + std::to_string(hi) + "; got " + text);
  return static_cast<long>(v);
}

double real_flag(const std::string& flag, const std::string& text, double lo, double hi, const std::string& what,
                 bool lo_open) {
  const double v = number_flag(flag, text);
  const bool above = lo_open ? v > lo : v >= lo;
  if (!(std::isfinite(v) && above && v <= hi))
    bad_flag(flag, "expected " + what + ", a number in " + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "]; got " + text);
  return v;
}

void check_run_dir(const std::string& flag, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;  // made whole by write_run
  for (const char* f : kRunFiles) {
    const fs::file_status st = fs::symlink_status(fs::path(dir) / f, ec);
    if (fs::exists(st) && !fs::is_regular_file(st))
      bad_flag(flag, (fs::path(dir) / f).string() + " exists and is not a file; expected a run directory (or a new one)");
  }
  const fs::file_status plots = fs::symlink_status(fs::path(dir) / "plots", ec);
  if (fs::exists(plots) && !fs::is_directory(plots))
    bad_flag(flag, (fs::path(dir) / "plots").string() + " exists and is not a directory; expected a run directory (or a new one)");
}

CLI::Option* switch_flag(CLI::App* app, const std::string& name, bool& value, const std::string& help) {
  return app->add_flag(name, value, help)->disable_flag_override();
}

}  // namespace flexkane::cli
