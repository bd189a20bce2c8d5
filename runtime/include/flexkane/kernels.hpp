// Finding a model's kernels: the shipped ones are linked in; any other model is generated,
// compiled and loaded on first use, and cached by a hash of everything that decides it.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/kernel_abi.h"
#include "flexkane/model_id.hpp"
#include "flexkane/ode_system.hpp"

namespace flexkane {

// What find_kernel is asked for: a model identity (variant, mode counts, load terms), whose
// symbol_prefix() names the kernels (fk_model_info::model) and whose hash names the model.

struct KernelOptions {
  // Default: $FLEXKANE_CACHE_DIR, else $XDG_CACHE_HOME/flexkane, else $HOME/.cache/flexkane.
  std::string cache_dir;
  // argv prefix of the generator, e.g. {"/usr/bin/flexkane", "generate"}; the model's
  // arguments are appended. Default: default_generator().
  std::vector<std::string> generator;
  // Default: $CXX, else the compiler this runtime was built with.
  std::string compiler;
  bool allow_on_demand = true;
  std::function<void(const std::string&)> log;  // progress messages (may be empty)
  // One-line notices the user should see even when quiet (a damaged cache entry rebuilt).
  // Empty: "flexkane: <message>" on stderr.
  std::function<void(const std::string&)> notice;
};

// The generator on-demand kernels use when KernelOptions::generator is empty: $FLEXKANE_GENERATOR
// (a flexkane-gen executable), else the flexkane-gen installed beside this runtime library
// (<prefix>/bin for <prefix>/lib, found from the library's own path, so a moved prefix still
// works), else the one of the build tree; empty when there is none.
std::vector<std::string> default_generator();

// A kernel set's kernels, by the ABI's table (FK_KERNEL_TABLE): one row per kernel.
struct KernelDescription {
  fk_kernel id;
  const char* name;         // "mass"
  const char* description;  // "M(q)"
  int rows, cols;           // of the output, by the table
  const fk_pattern* pattern;
};
std::vector<KernelDescription> kernel_table(const fk_model_info& info);

// Whether the set has a parameter of that name: the terms a scene's bodies and fields need
// (gravity's gx, the tip body's m_tip, the hub's m_hub) are emitted only when a scene has them.
bool has_parameter(const fk_model_info& info, const char* name);

// What any kernel may read; each kernel reads the inputs its parameter list names.
struct KernelArguments {
  double t = 0;
  const double* q = nullptr;      // coordinates (n)
  const double* u = nullptr;      // speeds (n)
  const double* loads = nullptr;  // n_loads
  const double* p = nullptr;      // parameters (n_params), for constants
  const double* c = nullptr;      // constants (n_constants)
  const double* a = nullptr;      // the mass Jacobian's contraction vector (n)
};
// Calls kernel `id` of the set with the arguments it takes, writing its output into out
// (rows x cols of the table, only the pattern's entries); throws KernelError (see
// check_kernel_status) when the kernel does not return FK_OK.
void call_kernel(const fk_model_info& info, fk_kernel id, const KernelArguments& in, double* out);

// A kernel's name by the table ("mass"), or "?" for a number outside it.
const char* kernel_name(fk_kernel id);
// A kernel's non-FK_OK status as a run's failure kind: out_of_domain for FK_OUT_OF_DOMAIN,
// kernel_failed for any other.
FailureKind kernel_failure_kind(int status);
// "kernel forcing of model present_2x3 returned FK_OUT_OF_DOMAIN (1): ..." for a status.
std::string kernel_status_message(const fk_model_info& info, fk_kernel id, int status);
// Throws KernelError(kernel_status_message) when status is not FK_OK: for the calls outside a
// run's integration (set-up, queries), where a failed kernel is an error, not a failure kind.
inline void check_kernel_status(const fk_model_info& info, fk_kernel id, int status) {
  if (status != FK_OK) throw KernelError(kernel_status_message(info, id, status));
}

// Throws KernelError when a set's metadata contradicts the ABI: its version, a kernel
// missing, a pattern of another shape than the table's or with indices out of range or not
// ascending. find_kernel checks every set it loads.
void check_kernel_set(const fk_model_info& info);

// The shipped set whose symbol prefix (fk_model_info::model) is symbol_prefix, or null.
const fk_model_info* find_shipped_kernel(const std::string& symbol_prefix);
std::vector<const fk_model_info*> shipped_kernels();

// The kernels for a request; throws KernelError with a message that says what failed and
// points to the generator's or compiler's log.
const fk_model_info& find_kernel(const ModelId& request, const KernelOptions& options = {});

// The flags on-demand kernels are compiled with (part of the cache key).
std::vector<std::string> kernel_compile_flags();
// The cache key text for a request (the directory is named by its hash).
std::string kernel_cache_key(const ModelId& request, const KernelOptions& options);

}  // namespace flexkane
