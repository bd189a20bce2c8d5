#include "flags.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace flexkane::cli {
namespace {

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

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
  if (errno == ERANGE && std::isinf(v)) bad_flag(flag, "expected a finite number; got '" + text + "'");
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

void check_output_dir(const std::string& flag, const std::string& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) bad_flag(flag, "expected an output directory; got an empty path");
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) bad_flag(flag, dir + ": not a usable path (" + ec.message() + ")");
  // The nearest existing ancestor (or the directory itself) must be a directory we can write.
  fs::path probe_in = p;
  while (!fs::exists(fs::symlink_status(probe_in, ec)) && probe_in.has_parent_path() && probe_in != probe_in.parent_path())
    probe_in = probe_in.parent_path();
  if (!fs::is_directory(probe_in, ec))
    bad_flag(flag, dir + ": " + (probe_in == p ? std::string("exists and is not a directory")
                                               : probe_in.string() + " is not a directory"));
  std::string probe = (probe_in / ".flexkane-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0)
    bad_flag(flag, dir + ": " + (probe_in == p ? std::string("not writable") : "cannot be created in " + probe_in.string()) +
                       " (" + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
}

CLI::Option* switch_flag(CLI::App* app, const std::string& name, bool& value, const std::string& help) {
  return app->add_flag(name, value, help)->disable_flag_override();
}

}  // namespace flexkane::cli
