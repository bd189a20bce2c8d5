// Flag values, read strictly and checked before any work: the whole text must be the value (no
// wrapping, no trailing characters), and a bad one is an InputError naming the flag.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/result.hpp"  // check_output_dir

namespace flexkane::cli {

// "--rtol: expected ...; got 'x'" (exit 2).
[[noreturn]] void bad_flag(const std::string& flag, const std::string& what);

// A whole number; out of the range of a 64-bit integer or not a whole number is refused.
std::int64_t integer_flag(const std::string& flag, const std::string& text);
// A number as strtod reads it (nan and inf included: the checks that follow refuse them by name).
double number_flag(const std::string& flag, const std::string& text);
// A whole number in [lo, hi].
long count_flag(const std::string& flag, const std::string& text, long lo, long hi, const std::string& what);
// A finite number in (lo, hi] (lo_open) or [lo, hi].
double real_flag(const std::string& flag, const std::string& text, double lo, double hi, const std::string& what,
                 bool lo_open = true);

// check_output_dir (the --out flags): flexkane/result.hpp, shared with the Python module.
// A run directory's names (result.hpp kRunFiles, plots/) where dir exists: each is absent or of
// its kind (a file; plots/ a directory), so that writing the run cannot fail on one of them.
void check_run_dir(const std::string& flag, const std::string& dir);

// Flags without values refuse --flag=value (--quiet=2 is not read as true).
CLI::Option* switch_flag(CLI::App* app, const std::string& name, bool& value, const std::string& help);

}  // namespace flexkane::cli
