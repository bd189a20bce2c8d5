// Shared by the writers of flexkane::linear (linear_output.cpp, campbell.cpp).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace flexkane::linear {

// %.17g, NaN as "NaN" (numpy and gnuplot read it).
std::string csv_number(double v);
// Writes dir whole: a new directory in a private sibling renamed in (then fix(final) rewrites what
// names its own directory, the charts' scripts); an existing one file by file, each atomically.
void write_directory(const std::string& dir, const std::function<void(const std::filesystem::path&)>& write,
                     const std::function<void(const std::filesystem::path&)>& fix);

}  // namespace flexkane::linear
