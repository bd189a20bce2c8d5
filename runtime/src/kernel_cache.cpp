// On-demand kernels: generate (a separate process: the runtime never links GiNaC), compile
// with the system compiler, install atomically into a cache keyed by a hash, dlopen.
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "flexkane/kernel_directory.hpp"
#include "flexkane/kernels.hpp"
#include "process.hpp"

extern const char* const flexkane_abi_header_text;  // abi_header_embedded.cpp

namespace flexkane {
namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

int run(const std::vector<std::string>& argv, const std::string& log_path, int* spawn_error) {
  return detail::run_process(argv, log_path, true, spawn_error);
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw KernelError("cannot write " + p.string());
}

std::string default_cache_dir() {
  if (auto d = env("FLEXKANE_CACHE_DIR"); !d.empty()) return d;
  if (auto d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/flexkane";
  if (auto d = env("HOME"); !d.empty()) return d + "/.cache/flexkane";
  return (fs::temp_directory_path() / "flexkane-cache").string();
}

std::string default_compiler() {
  if (auto c = env("CXX"); !c.empty()) return c;
#ifdef FLEXKANE_CXX_COMPILER
  return FLEXKANE_CXX_COMPILER;
#else
  return "c++";
#endif
}

// First line that `argv --version` prints, cached per argv.
std::string version_of(const std::vector<std::string>& argv, const fs::path& scratch) {
  static std::mutex m;
  static std::map<std::vector<std::string>, std::string> cache;
  std::lock_guard<std::mutex> lock(m);
  if (auto it = cache.find(argv); it != cache.end()) return it->second;
  const fs::path log = scratch / (".version." + std::to_string(::getpid()) + "." + fnv1a_hex(join(argv)));
  std::vector<std::string> a = argv;
  a.push_back("--version");
  int err = 0;
  const int rc = run(a, log.string(), &err);
  std::string text = read_file(log);
  std::error_code ec;
  fs::remove(log, ec);
  if (rc != 0) {
    std::string why = rc < 0 ? std::string(std::strerror(err)) : "exit status " + std::to_string(rc);
    throw KernelError("cannot run '" + join(a) + "': " + why);
  }
  text = text.substr(0, text.find('\n'));
  cache.emplace(argv, text);
  return text;
}

struct Loaded {
  void* handle = nullptr;
  const fk_model_info* info = nullptr;
};

// dlopen a cached kernel and check that it is the model asked for.
Loaded load(const fs::path& so, const std::string& model) {
  Loaded l;
  l.handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!l.handle) throw KernelError("cannot load " + so.string() + ": " + dlerror());
  const std::string sym = "fk_" + model + "_info";
  auto fn = reinterpret_cast<fk_info_fn>(dlsym(l.handle, sym.c_str()));
  if (!fn) throw KernelError(so.string() + " has no symbol " + sym);
  l.info = fn();
  if (!l.info || l.info->abi_version != FK_ABI_VERSION || model != l.info->model)
    throw KernelError(so.string() + " does not hold the kernels of " + model + " for ABI version " +
                      std::to_string(FK_ABI_VERSION));
  check_kernel_set(*l.info);
  return l;
}

// Compiles `source` (in the private directory `build`) against the ABI header into
// build/kernel.so, writes the key file last, and renames `build` to `entry` (atomic install).
void compile_and_install(const fs::path& build, const fs::path& source, const fs::path& entry, const std::string& key,
                         const std::string& what, const KernelOptions& o) {
  const std::string name = entry.filename().string();  // <model>-<hash>
  const fs::path cache = entry.parent_path();
  int err = 0;
  int rc = 0;
  fs::create_directories(build / "include" / "flexkane");
  write_file(build / "include" / "flexkane" / "kernel_abi.h", flexkane_abi_header_text);
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;
  std::vector<std::string> cc{compiler};
  for (const auto& f : kernel_compile_flags()) cc.push_back(f);
  cc.insert(cc.end(), {"-I", (build / "include").string(), "-o", (build / "kernel.so").string(), source.string()});
  const fs::path cc_log = build / "compile.log";
  rc = run(cc, cc_log.string(), &err);
  if (rc != 0)
    throw KernelError("the compiler '" + compiler + "' failed on " + what + " (" +
                      (rc < 0 ? std::string(std::strerror(err)) : "exit status " + std::to_string(rc)) +
                      "); see " + cc_log.string());
  write_file(build / "key.txt", key);

  // Atomic install: the directory appears whole under its final name, or not at all. If
  // another process installed the same key first, its entry is as good as ours.
  std::error_code ec;
  fs::rename(build, entry, ec);
  if (ec) {
    if (fs::exists(entry / "key.txt") && read_file(entry / "key.txt") == key) {
      fs::remove_all(build, ec);
    } else {
      // A stale or broken entry under our name: replace it through a side name.
      const fs::path stale = cache / (".stale-" + name + "-" + std::to_string(::getpid()));
      std::error_code e2;
      fs::rename(entry, stale, e2);
      fs::rename(build, entry, e2);
      if (e2) throw KernelError("cannot install the kernels into " + entry.string() + ": " + e2.message());
      fs::remove_all(stale, e2);
    }
  }
}

std::mutex g_mutex;
std::map<std::string, const fk_model_info*> g_loaded;  // by cache key hash

}  // namespace

std::vector<std::string> kernel_compile_flags() {
  // -O2, not -Ofast: NaN and IEEE semantics stay intact (a failed run must see its NaN).
  // -Bsymbolic: the library's own references (its fk_model_info's function pointers) bind to its
  // own definitions. Without it a set under a shipped set's name (`--kernel DIR`) ran the shipped
  // functions that the program already holds in its global scope.
  return {"-std=c++17", "-O2", "-fPIC", "-shared", "-Wl,-Bsymbolic", "-Wall", "-Wextra"};
}

std::string kernel_cache_key(const KernelRequest& r, const KernelOptions& o) {
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;
  std::vector<std::string> gen = o.generator;
  if (gen.empty()) gen = default_generator();
  if (gen.empty())
    throw KernelError("no kernel is shipped for " + r.describe() +
                      " and no generator is available to make one: build flexkane with the generator "
                      "(libginac-dev installed) or set FLEXKANE_GENERATOR to a flexkane-gen executable");
  const std::string cache = o.cache_dir.empty() ? default_cache_dir() : o.cache_dir;
  std::error_code ec;
  fs::create_directories(cache, ec);
  if (ec) throw KernelError("cannot create the kernel cache " + cache + ": " + ec.message());
  std::ostringstream k;
  k << "flexkane kernel cache key\n"
    << "abi " << FK_ABI_VERSION << "\n"
    << "generator " << version_of(gen, cache) << "\n"
    << "variant " << r.variant_name() << "\nstretch " << r.n_stretch << "\nbending " << r.n_bending << "\n"
    << "loads " << r.loads_argument() << "\n"
    << "compiler " << compiler << " | " << version_of({compiler}, cache) << "\n"
    << "flags " << join(kernel_compile_flags()) << "\n";
  return k.str();
}

const fk_model_info& find_kernel(const KernelRequest& r, const KernelOptions& o) {
  const std::string model = r.symbol_prefix();
  if (const fk_model_info* s = find_shipped_kernel(model)) return *s;
  // A shipped set that carries more load terms does the job without a compile.
  if (!r.loads.all()) {
    KernelRequest full = r;
    full.loads = LoadSet{};
    if (const fk_model_info* s = find_shipped_kernel(full.symbol_prefix())) return *s;
  }
  if (!o.allow_on_demand) throw KernelError("no kernel is shipped for " + r.describe() + " (on-demand kernels are off)");
  try {
    validate(r);
  } catch (const ModelIdError& e) {
    throw KernelError("no kernels for " + r.describe() + ": " + e.what());
  }

  std::lock_guard<std::mutex> lock(g_mutex);
  const std::string key = kernel_cache_key(r, o);
  const std::string hash = fnv1a_hex(key);
  if (auto it = g_loaded.find(hash); it != g_loaded.end()) return *it->second;

  const fs::path cache = o.cache_dir.empty() ? default_cache_dir() : o.cache_dir;
  const fs::path entry = cache / (model + "-" + hash);
  auto log = [&](const std::string& m) {
    if (o.log) o.log(m);
  };
  // A complete entry has its key file written last, before the directory was renamed in.
  if (fs::exists(entry / "key.txt") && read_file(entry / "key.txt") == key) {
    Loaded l = load(entry / "kernel.so", model);
    g_loaded.emplace(hash, l.info);
    return *l.info;
  }

  log("generating and compiling kernels for " + r.describe() + " (first use; cached in " + entry.string() + ")");
  std::string tmpl = (cache / (".build-" + model + "-" + hash + "-XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data())) throw KernelError("cannot create a build directory in " + cache.string() + ": " + std::strerror(errno));
  const fs::path build(buf.data());

  std::vector<std::string> gen = o.generator;
  if (gen.empty()) gen = default_generator();
  const std::vector<std::string> model_arguments = r.generator_arguments();
  gen.insert(gen.end(), model_arguments.begin(), model_arguments.end());
  gen.insert(gen.end(), {"--out", build.string(), "--quiet"});
  const fs::path gen_log = build / "generate.log";
  int err = 0;
  int rc = run(gen, gen_log.string(), &err);
  if (rc != 0)
    throw KernelError("the generator failed for " + r.describe() + " (" +
                      (rc < 0 ? std::string(std::strerror(err)) : "exit status " + std::to_string(rc)) +
                      "); see " + gen_log.string());
  const fs::path source = build / r.source_file_name();
  if (!fs::exists(source)) throw KernelError("the generator wrote no " + source.string() + "; see " + gen_log.string());

  compile_and_install(build, source, entry, key, "the kernels of " + r.describe(), o);
  Loaded l = load(entry / "kernel.so", model);
  g_loaded.emplace(hash, l.info);
  return *l.info;
}

namespace {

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
  const std::string text = read_file(source);
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;

  std::lock_guard<std::mutex> lock(g_mutex);
  const std::string cache = o.cache_dir.empty() ? default_cache_dir() : o.cache_dir;
  fs::create_directories(cache, ec);
  if (ec) throw KernelError("cannot create the kernel cache " + cache + ": " + ec.message());
  std::ostringstream k;
  k << "flexkane kernel cache key (a generated kernel directory)\n"
    << "abi " << FK_ABI_VERSION << "\n"
    << "model " << model << "\n"
    << "source " << fnv1a_hex(text) << " " << text.size() << "\n"
    << "compiler " << compiler << " | " << version_of({compiler}, cache) << "\n"
    << "flags " << join(kernel_compile_flags()) << "\n";
  const std::string key = k.str();
  const std::string hash = fnv1a_hex(key);
  if (auto it = g_loaded.find(hash); it != g_loaded.end()) return *it->second;
  const fs::path entry = fs::path(cache) / (model + "-" + hash);
  if (!(fs::exists(entry / "key.txt") && read_file(entry / "key.txt") == key)) {
    if (o.log) o.log("compiling the kernel set " + source.string() + " (first use; cached in " + entry.string() + ")");
    std::string tmpl = (fs::path(cache) / (".build-" + model + "-" + hash + "-XXXXXX")).string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) throw KernelError("cannot create a build directory in " + cache + ": " + std::strerror(errno));
    const fs::path build(buf.data());
    write_file(build / source.filename(), text);  // the source compiled is the one hashed
    compile_and_install(build, build / source.filename(), entry, key, "the kernel set " + source.string(), o);
  }
  Loaded l = load(entry / "kernel.so", model);
  g_loaded.emplace(hash, l.info);
  return *l.info;
}

const fk_model_info& load_kernel_directory(const std::string& directory, const KernelRequest& expected,
                                           const KernelOptions& o) {
  const fk_model_info& info = load_kernel_directory(directory, o);
  const bool same_model = expected.variant_name() == info.variant && expected.n_stretch == info.n_stretch &&
                          expected.n_bending == info.n_bending;
  std::string missing;
  if (expected.loads.torque && !carries(info, "T")) missing += " T";
  if (expected.loads.force_a && !carries(info, "Ra1")) missing += " Ra";
  if (expected.loads.force_n && !carries(info, "Rn1")) missing += " Rn";
  if (!same_model || !missing.empty())
    throw KernelError("kernel set " + directory + " holds " + holds(info) + "; the scene needs " + expected.describe() +
                      (missing.empty() ? "" : ": it lacks the load terms" + missing) +
                      (same_model ? "" : ": set the scene's method and modes to the set's (or --method, --stretch, --bending)"));
  return info;
}

}  // namespace flexkane
