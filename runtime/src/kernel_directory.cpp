// Kernel sets by directory (kernel_directory.hpp): the one fk_<model>.cpp that `flexkane generate
// --out DIR` wrote, checked to be the model its name says, compiled into the kernel cache under a
// hash of its source (kernel_cache.cpp) and loaded; and whether a set fits the model a scene needs.
#include "flexkane/kernel_directory.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/load_slots.hpp"
#include "flexkane/modal_integrals.hpp"
#include "kernel_cache.hpp"

namespace flexkane {
namespace fs = std::filesystem;

namespace {

// The model whose fk_<model>_info a kernel source defines ("" when none), read in pieces.
std::string defined_model(const fs::path& source) {
  static const std::string mark = "const fk_model_info* fk_";
  std::ifstream in(source, std::ios::binary);
  std::string window;
  std::vector<char> chunk(1 << 20);
  while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0) {
    window.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    for (std::size_t at = window.find(mark); at != std::string::npos; at = window.find(mark, at + 1)) {
      const std::size_t name = at + mark.size(), end = window.find("_info(void)", name);
      if (end == std::string::npos) break;  // maybe in the next piece
      const std::string model = window.substr(name, end - name);
      if (!model.empty() && model.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") == std::string::npos)
        return model;
    }
    window.erase(0, window.size() > 256 ? window.size() - 256 : 0);  // a mark cut by the piece's end
  }
  return "";
}


// "T", "Ra1", ... among a set's load names.
bool carries(const fk_model_info& info, const char* name) {
  for (int i = 0; i < info.n_loads; ++i)
    if (std::strcmp(info.load_names[i], name) == 0) return true;
  return false;
}

std::string holds(const fk_model_info& info) {
  std::string loads;
  for (int i = 0; i < info.n_loads; ++i) loads += std::string(loads.empty() ? "" : " ") + info.load_names[i];
  return std::string(info.variant) + " " + std::to_string(info.n_stretch) + "x" + std::to_string(info.n_bending) +
         " (loads " + (loads.empty() ? "none" : loads) + ")";
}

}  // namespace

const fk_model_info& load_kernel_directory(const std::string& directory, const KernelOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw KernelError("kernel set " + directory + ": not a directory (expected what `flexkane generate --out DIR` wrote)");
  std::vector<fs::path> sources;
  for (const auto& e : fs::directory_iterator(directory, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("fk_", 0) == 0 && e.path().extension() == ".cpp") sources.push_back(e.path());
  }
  if (sources.size() != 1)
    throw KernelError("kernel set " + directory + ": expected one fk_<model>.cpp (what `flexkane generate --out DIR` writes); found " +
                      std::to_string(sources.size()));
  const fs::path source = sources.front();
  const std::string model = source.stem().string().substr(3);  // fk_<model>.cpp
  // The model is the one the source defines; a file under another model's name would be built
  // into an entry that never loads, and rebuilt on every use.
  const std::string defined = defined_model(source);
  if (defined != model)
    throw KernelError("kernel set " + directory + ": " + source.filename().string() +
                      (defined.empty() ? " defines no fk_<model>_info (it is not a source `flexkane generate` wrote)"
                                       : " holds the kernels of " + defined + " (its fk_" + defined +
                                             "_info); name it fk_" + defined + ".cpp, as flexkane generate does"));
  return detail::cached_source_kernels(source, model, "kernel set " + directory, o);
}

const fk_model_info& load_kernel_directory(const std::string& directory, const ModelId& expected,
                                           const KernelOptions& o) {
  const fk_model_info& info = load_kernel_directory(directory, o);
  require_kernel_fits(info, expected, "kernel set " + directory);
  return info;
}

void require_kernel_fits(const fk_model_info& info, const ModelId& expected, const std::string& what) {
  const bool same_model = expected.variant_name() == info.variant && expected.n_stretch == info.n_stretch &&
                          expected.n_bending == info.n_bending;
  std::string missing;
  for (const SlotTerm& row : slot_terms())
    if (expected.loads.*row.term && !(row.parameter ? has_parameter(info, row.name) : carries(info, row.name)))
      missing += std::string(" ") + row.name;
  const bool has_tip = has_parameter(info, "m_tip");
  if (expected.tip != has_tip) missing += expected.tip ? " (a tip body)" : "";
  if (expected.damping && !has_parameter(info, "eta_KV")) missing += " (damping)";
  if (expected.taper && !carries_taper(info)) missing += " (a tapered beam)";
  if (!same_model || !missing.empty())
    throw KernelError(what + " holds " + holds(info) + "; the scene needs " + expected.describe() +
                      (missing.empty() ? "" : ": it lacks the load terms" + missing) +
                      (same_model ? "" : ": set the scene's method and modes to the set's (or --method, --stretch, --bending)"));
}

}  // namespace flexkane
