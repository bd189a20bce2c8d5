#include "flexkane/kernels.hpp"

#include <cstring>
#include <string>

#include "flexkane/model_id.hpp"

namespace flexkane {

bool has_parameter(const fk_model_info& info, const char* name) {
  for (int i = 0; i < info.n_params; ++i)
    if (std::strcmp(info.params[i].name, name) == 0) return true;
  return false;
}

std::vector<KernelDescription> kernel_table(const fk_model_info& info) {
  std::vector<KernelDescription> table;
#define FK_DESCRIBE(name, type, params, args, rows, cols, description) \
  table.push_back({FK_KERNEL_##name, #name, description, 0, 0, &info.name##_pattern});
  FK_KERNEL_TABLE(FK_DESCRIBE)
#undef FK_DESCRIBE
  for (auto& k : table) fk_kernel_shape(k.id, info.n, info.n_constants, &k.rows, &k.cols);
  return table;
}

void call_kernel(const fk_model_info& info, fk_kernel id, const KernelArguments& in, double* out) {
  const double t = in.t;
  const double *q = in.q, *u = in.u, *loads = in.loads, *p = in.p, *c = in.c, *a = in.a;
  // The optional rows (kernel_abi.h): a set without mass_sample gives M by mass; one without
  // mass_outputs gives mass_sample's M, then the outputs.
  if (id == FK_KERNEL_mass_sample && !info.mass_sample) id = FK_KERNEL_mass;
  if (id == FK_KERNEL_mass_outputs && !info.mass_outputs) {
    call_kernel(info, FK_KERNEL_mass_sample, in, out);
    call_kernel(info, FK_KERNEL_outputs, in, out + static_cast<std::size_t>(info.n) * info.n);
    return;
  }
  switch (id) {
#define FK_CALL(name, type, params, args, rows, cols, description) \
  case FK_KERNEL_##name:                                             \
    check_kernel_status(info, id, info.name args);                   \
    return;
    FK_KERNEL_TABLE(FK_CALL)
#undef FK_CALL
    case FK_N_KERNELS: break;
  }
  (void)t, (void)q, (void)u, (void)loads, (void)p, (void)c, (void)a;
  throw KernelError("call_kernel: no kernel number " + std::to_string(static_cast<int>(id)));
}

const char* kernel_name(fk_kernel id) {
  switch (id) {
#define FK_NAME(name, type, params, args, rows, cols, description) \
  case FK_KERNEL_##name:                                             \
    return #name;
    FK_KERNEL_TABLE(FK_NAME)
#undef FK_NAME
    case FK_N_KERNELS: break;
  }
  return "?";
}

FailureKind kernel_failure_kind(int status) {
  return status == FK_OUT_OF_DOMAIN ? FailureKind::out_of_domain : FailureKind::kernel_failed;
}

std::string kernel_status_message(const fk_model_info& info, fk_kernel id, int status) {
  const std::string what = status == FK_OUT_OF_DOMAIN
                               ? "FK_OUT_OF_DOMAIN (1): the state or parameters are outside the model's domain"
                               : std::to_string(status) + ", not FK_OK (0)";
  // The nonlinear model's only domain limit (docs/field_models.md, issue 17): its exact
  // foreshortening 1 - sqrt(1 - u2'^2) has no value once a section turns 90 degrees from the root.
  const std::string why = status == FK_OUT_OF_DOMAIN && info.variant && parse_variant(info.variant) == Variant::nonlinear
                              ? " (the bending slope |u2'| reached 1 on the span: a cross section turned past 90 "
                                "degrees relative to the root, where the exact foreshortening has no value)"
                              : "";
  return std::string("kernel ") + kernel_name(id) + " of model " + (info.model ? info.model : "(unnamed)") +
         " returned " + what + why;
}

void check_kernel_set(const fk_model_info& info) {
  const std::string model = info.model ? info.model : "(unnamed)";
  if (info.abi_version != FK_ABI_VERSION)
    throw KernelError("kernel set " + model + " has ABI version " + std::to_string(info.abi_version) +
                      ", expected " + std::to_string(FK_ABI_VERSION));
  bool functions = true;
  // Every row but the optional mass_sample and mass_outputs (kernel_abi.h), which the runtime
  // replaces by mass, and by mass_sample and outputs.
#define FK_HAS(name, type, params, args, rows, cols, description)                                \
  functions = functions && (info.name != nullptr || FK_KERNEL_##name == FK_KERNEL_mass_sample || \
                            FK_KERNEL_##name == FK_KERNEL_mass_outputs);
  FK_KERNEL_TABLE(FK_HAS)
#undef FK_HAS
  if (!functions) throw KernelError("kernel set " + model + " lacks a kernel of the ABI's table");
  for (const KernelDescription& k : kernel_table(info)) {
    const fk_pattern& p = *k.pattern;
    const std::string what = "kernel set " + model + ", kernel " + k.name + ": ";
    if (p.rows != k.rows || p.cols != k.cols)
      throw KernelError(what + "pattern " + std::to_string(p.rows) + " x " + std::to_string(p.cols) +
                        ", expected " + std::to_string(k.rows) + " x " + std::to_string(k.cols));
    if (p.nnz < 0 || p.nnz > p.rows * p.cols || (p.nnz > 0 && !p.index))
      throw KernelError(what + "pattern with " + std::to_string(p.nnz) + " entries");
    for (int i = 0; i < p.nnz; ++i)
      if (p.index[i] < 0 || p.index[i] >= p.rows * p.cols || (i > 0 && p.index[i] <= p.index[i - 1]))
        throw KernelError(what + "pattern index " + std::to_string(i) + " out of range or not ascending");
  }
}

extern const fk_info_fn kShippedKernels[];
extern const std::size_t kShippedKernelCount;

std::vector<const fk_model_info*> shipped_kernels() {
  std::vector<const fk_model_info*> v;
  for (std::size_t i = 0; i < kShippedKernelCount; ++i) v.push_back(kShippedKernels[i]());
  return v;
}

const fk_model_info* find_shipped_kernel(const std::string& symbol_prefix) {
  for (std::size_t i = 0; i < kShippedKernelCount; ++i) {
    const fk_model_info* info = kShippedKernels[i]();
    if (symbol_prefix == info->model) return info;
  }
  return nullptr;
}

}  // namespace flexkane
