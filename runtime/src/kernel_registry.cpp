#include <cstring>

#include "flexkane/kernels.hpp"

namespace flexkane {

extern const fk_info_fn kShippedKernels[];
extern const std::size_t kShippedKernelCount;

std::string KernelRequest::model_name() const {
  std::string v = variant;
  for (char& c : v)
    if (c == '-') c = '_';
  std::string name = v + "_" + std::to_string(stretch) + "x" + std::to_string(bending);
  if (!(torque && force_a && force_n)) {
    std::string s;
    if (torque) s += "T";
    if (force_a) s += "Ra";
    if (force_n) s += "Rn";
    name += "_" + (s.empty() ? std::string("free") : s);
  }
  return name;
}

std::string KernelRequest::directory_name() const {
  std::string m = model_name();
  // The directory keeps the variant's dash: present-sym_2x3.
  if (variant == "present-sym") m.replace(0, std::strlen("present_sym"), "present-sym");
  return m;
}

std::string KernelRequest::loads_argument() const {
  if (torque && force_a && force_n) return "all";
  std::string s;
  if (torque) s += ",T";
  if (force_a) s += ",Ra";
  if (force_n) s += ",Rn";
  return s.empty() ? "none" : s.substr(1);
}

std::string KernelRequest::describe() const {
  return variant + " " + std::to_string(stretch) + "x" + std::to_string(bending) + " (loads " + loads_argument() + ")";
}

std::vector<const fk_model_info*> shipped_kernels() {
  std::vector<const fk_model_info*> v;
  for (std::size_t i = 0; i < kShippedKernelCount; ++i) v.push_back(kShippedKernels[i]());
  return v;
}

const fk_model_info* find_shipped_kernel(const std::string& model_name) {
  for (std::size_t i = 0; i < kShippedKernelCount; ++i) {
    const fk_model_info* info = kShippedKernels[i]();
    if (model_name == info->model) return info;
  }
  return nullptr;
}

}  // namespace flexkane
