// Running a kernel set you generated: `flexkane generate --out DIR` writes one fk_<model>.cpp
// into DIR; `flexkane simulate SCENE --kernel DIR` (SimulateOptions::kernel_directory) runs it.
#pragma once

#include <string>

#include "flexkane/kernels.hpp"

namespace flexkane {

// The kernel set in `directory`: compiled into the cache like an on-demand set (keyed by a hash
// of the source, the ABI, the compiler and its flags; a changed source is compiled again) and
// loaded. With `expected`, the set must be that model: the same variant and mode counts, and at
// least its load terms; else a KernelError says what the set holds and what was asked for.
// Throws KernelError when the directory holds no kernel set or it does not compile.
const fk_model_info& load_kernel_directory(const std::string& directory, const KernelOptions& options = {});
const fk_model_info& load_kernel_directory(const std::string& directory, const ModelId& expected,
                                           const KernelOptions& options = {});

// Throws KernelError unless the set is the model `expected` asks for (the same variant and mode
// counts, and at least its load terms); the message names the set as `what`.
void require_kernel_fits(const fk_model_info& info, const ModelId& expected, const std::string& what);

}  // namespace flexkane
