// Finding a model's kernels: the shipped ones are linked in; any other model is generated,
// compiled and loaded on first use, and cached by a hash of everything that decides it.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexkane/kernel_abi.h"

namespace flexkane {

struct KernelRequest {
  std::string variant = "present";  // present | present-sym | classical
  int stretch = 2;
  int bending = 3;
  bool torque = true, force_a = true, force_n = true;  // load terms carried

  // The generator's names: "present_sym_2x3" (symbol prefix) and "present-sym_2x3" (directory).
  std::string model_name() const;
  std::string directory_name() const;
  std::string loads_argument() const;  // "all", "T,Rn", "none"
  std::string describe() const;        // "present-sym 2x3 (loads T Ra Rn)"
};

struct KernelOptions {
  // Default: $FLEXKANE_CACHE_DIR, else $XDG_CACHE_HOME/flexkane, else $HOME/.cache/flexkane.
  std::string cache_dir;
  // argv prefix of the generator, e.g. {"/usr/bin/flexkane", "generate"}; the model's
  // arguments are appended. Default: $FLEXKANE_GENERATOR (a flexkane-gen executable).
  std::vector<std::string> generator;
  // Default: $CXX, else the compiler this runtime was built with.
  std::string compiler;
  bool allow_on_demand = true;
  std::function<void(const std::string&)> log;  // progress messages (may be empty)
};

struct KernelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const fk_model_info* find_shipped_kernel(const std::string& model_name);
std::vector<const fk_model_info*> shipped_kernels();

// The kernels for a request; throws KernelError with a message that says what failed and
// points to the generator's or compiler's log.
const fk_model_info& find_kernel(const KernelRequest& request, const KernelOptions& options = {});

// The flags on-demand kernels are compiled with (part of the cache key).
std::vector<std::string> kernel_compile_flags();
// The cache key text for a request (the directory is named by its hash).
std::string kernel_cache_key(const KernelRequest& request, const KernelOptions& options);

}  // namespace flexkane
