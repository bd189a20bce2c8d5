// The kernel cache's entry for kernel sets by directory (kernel_directory.cpp). Internal to the
// runtime.
#pragma once

#include <filesystem>
#include <string>

#include "flexkane/kernels.hpp"

namespace flexkane::detail {

// The kernels compiled from the kernel source `source` (a set of `model`) into the cache
// (kernel_cache.cpp): keyed by the source's SHA-256 and size, the ABI, the compiler and its
// flags; built on first use and loaded. Throws KernelError, its message starting with `what`
// ("kernel set DIR"), for a source larger than the room in the cache, one that cannot be read or
// that changed while it was read, and a build that fails.
const fk_model_info& cached_source_kernels(const std::filesystem::path& source, const std::string& model,
                                           const std::string& what, const KernelOptions& options);

}  // namespace flexkane::detail
