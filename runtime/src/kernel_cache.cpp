// On-demand kernels: generate (a separate process: the runtime never links GiNaC), compile
// with the system compiler, install atomically into a cache keyed by a hash, dlopen.
//
// An entry is a directory <model>-<hash of the key> holding kernel.so and key.txt: the key text
// and the SHA-256 of kernel.so. Before an entry is loaded its key and checksum are verified, and
// after dlopen the model's symbol and fk_model_info; an entry that fails any of these (truncated,
// garbled, a foreign library, a wrong checksum, missing symbols, another model) is rebuilt with
// a one-line notice instead of crashing the run (a truncated .so is a bus error inside dlopen).
// Entries are built in a private directory .build-<model>-<hash>-<owner>-XXXXXX and renamed in
// whole after kernel.so, key.txt and the directory are fsynced; the cache directory is fsynced
// after the rename. Build directories whose owner is gone are removed by the next build.
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "flexkane/atomic_file.hpp"
#include "flexkane/checksum.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/result.hpp"
#include "kernel_cache.hpp"
#include "process.hpp"

extern const char* const flexkane_abi_header_text;  // abi_header_embedded.cpp

namespace flexkane {
namespace fs = std::filesystem;

namespace {

constexpr const char* kKeyFile = "key.txt";
constexpr const char* kSharedObject = "kernel.so";
// A leftover build directory of another host (whose processes we cannot see) is removed after this.
constexpr auto kLeftoverAge = std::chrono::hours(24);

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

std::string default_cache_dir() {
  if (auto d = env("FLEXKANE_CACHE_DIR"); !d.empty()) return d;
  if (auto d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/flexkane";
  if (auto d = env("HOME"); !d.empty()) return d + "/.cache/flexkane";
  return (fs::temp_directory_path() / "flexkane-cache").string();
}

fs::path cache_dir(const KernelOptions& o) { return o.cache_dir.empty() ? default_cache_dir() : o.cache_dir; }

std::string default_compiler() {
  if (auto c = env("CXX"); !c.empty()) return c;
#ifdef FLEXKANE_CXX_COMPILER
  return FLEXKANE_CXX_COMPILER;
#else
  return "c++";
#endif
}

// What to do when the cache cannot be written: the message names the directory and the variable.
std::string unwritable(const fs::path& cache, const std::string& why) {
  return "the kernel cache " + cache.string() + " is not writable (" + why +
         "): on-demand kernels are built there on first use; set FLEXKANE_CACHE_DIR to a writable directory";
}

// Below this much free space a build in the cache cannot be expected to finish (a source and its
// library take a few MB; the compiler's output and the logs more). A child that fails there
// most likely met a full disk, and may not have been able to say so in its log.
constexpr unsigned long long kRoomForABuild = 64ull << 20;

// "" or why the cache's file system is the likely cause of a failure: it is (nearly) full.
std::string full_disk(const fs::path& cache) {
  struct statvfs st {};
  if (::statvfs(cache.c_str(), &st) != 0) return "";
  const unsigned long long room = static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
  if (room >= kRoomForABuild && st.f_favail != 0) return "";
  return "the file system of the kernel cache " + cache.string() + " has " + std::to_string(room >> 10) + " kB" +
         (st.f_favail == 0 ? " and no inodes" : "") +
         " free, too little for a build (No space left on device, most likely); free space there or set "
         "FLEXKANE_CACHE_DIR to a directory on another disk";
}

// Free bytes in dir's file system (max when unknown).
unsigned long long free_bytes(const fs::path& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return ~0ull;
  return static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
}

// First line that `argv --version` prints, cached per argv (captured: the cache need not be writable).
std::string version_of(const std::vector<std::string>& argv) {
  static std::mutex m;
  static std::map<std::vector<std::string>, std::string> cache;
  std::lock_guard<std::mutex> lock(m);
  if (auto it = cache.find(argv); it != cache.end()) return it->second;
  std::vector<std::string> a = argv;
  a.push_back("--version");
  int err = 0;
  std::string text;
  const int rc = detail::run_process_captured(a, &text, &err);
  if (rc != 0) {
    std::string why = rc < 0 ? std::string(std::strerror(err)) : "exit status " + std::to_string(rc);
    throw KernelError("cannot run '" + join(a) + "': " + why);
  }
  text = text.substr(0, text.find('\n'));
  cache.emplace(argv, text);
  return text;
}

// ---- who owns a build directory

// The start time of a process (clock ticks since boot, /proc/PID/stat field 22); empty when unknown.
std::string process_start_time(long pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  std::getline(f, stat);
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return {};
  std::istringstream fields(stat.substr(paren + 2));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i)
    if (i == 22) return field;
  return {};
}

std::string host_tag() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return fnv1a_hex(name).substr(0, 8);
}

// "<host>.<pid>.<start time>": who made a build directory, so that a later build can tell a live
// one (another process building the same key) from the leftover of a killed or failed build.
std::string owner_tag() {
  static const std::string tag =
      host_tag() + "." + std::to_string(::getpid()) + "." + process_start_time(::getpid());
  return tag;
}

enum class Owner { alive, gone, unknown };

// A tag's process: gone when it ran on this host and no process has that pid and start time (a
// reused pid has another start time); unknown for another host's or an untagged directory.
Owner owner_state(const std::string& tag) {
  const std::size_t a = tag.find('.'), b = a == std::string::npos ? a : tag.find('.', a + 1);
  if (b == std::string::npos || tag.substr(0, a) != host_tag()) return Owner::unknown;
  const long pid = std::atol(tag.substr(a + 1, b - a - 1).c_str());
  const std::string start = tag.substr(b + 1);
  if (pid <= 0) return Owner::unknown;
  if (fs::exists("/proc/self/stat"))
    return !start.empty() && process_start_time(pid) == start ? Owner::alive : Owner::gone;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM ? Owner::alive : Owner::gone;
}

// Removes the build and side directories of builds whose process is gone (killed, or failed
// before it could clean up); those whose owner cannot be told (another host's, an older
// flexkane's) once they are older than kLeftoverAge (untagged: an hour). Live ones of concurrent
// builders stay.
void remove_leftovers(const fs::path& cache) {
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& e : fs::directory_iterator(cache, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".build-", 0) != 0 && name.rfind(".stale-", 0) != 0) continue;
    // .build-<model>-<hash>-<owner>-XXXXXX, .stale-<model>-<hash>-<owner>-N
    const std::size_t last = name.rfind('-');
    const std::size_t before = last == 0 ? std::string::npos : name.rfind('-', last - 1);
    const std::string tag = before == std::string::npos ? "" : name.substr(before + 1, last - before - 1);
    const Owner owner = owner_state(tag);
    if (owner == Owner::alive) continue;
    std::error_code e2;
    const auto age = now - fs::last_write_time(e.path(), e2);
    const bool tagged = tag.find('.') != std::string::npos;
    if (owner == Owner::gone || (!e2 && age > (tagged ? kLeftoverAge : std::chrono::hours(1))))
      fs::remove_all(e.path(), e2);
  }
}

// A private directory in the cache for one build, removed when it goes out of scope unless it
// was installed (a failed build keeps its logs as .failed-<model>-<hash>, one per key).
class BuildDirectory {
 public:
  BuildDirectory(const fs::path& cache, const std::string& name) : cache_(cache), name_(name) {
    std::error_code ec;
    fs::create_directories(cache, ec);
    if (ec) throw KernelError(unwritable(cache, ec.message()));
    remove_leftovers(cache);
    std::string tmpl = (cache / (".build-" + name + "-" + owner_tag() + "-XXXXXX")).string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) throw KernelError(unwritable(cache, std::strerror(errno)));
    path_ = buf.data();
  }
  ~BuildDirectory() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  BuildDirectory(const BuildDirectory&) = delete;
  BuildDirectory& operator=(const BuildDirectory&) = delete;

  const fs::path& path() const { return path_; }
  void installed() { path_.clear(); }
  // Keeps the failed build's logs and source where the message can point: .failed-<name>.
  fs::path keep_failed(const fs::path& log) {
    const fs::path kept = cache_ / (".failed-" + name_);
    std::error_code ec;
    fs::remove_all(kept, ec);
    fs::rename(path_, kept, ec);
    if (ec) return log;
    path_.clear();
    return kept / log.filename();
  }

 private:
  fs::path cache_;
  std::string name_;
  fs::path path_;
};

// The line of a child's log that says it ran out of memory ("" when none): GCC's "out of memory
// allocating N bytes" and "virtual memory exhausted", Clang's and the C++ library's words for it.
std::string out_of_memory_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  for (int n = 0; n < 10000 && std::getline(in, line); ++n)
    for (const char* mark : {"out of memory", "memory exhausted", "Cannot allocate memory", "std::bad_alloc"})
      if (line.find(mark) != std::string::npos) return line.size() > 200 ? line.substr(0, 200) + "..." : line;
  return "";
}

// The message for a generator or compiler that failed: its exit status and log, or (a full
// disk) the disk, without a log that it could not write. Out of memory is said as such: killed
// by SIGKILL (the kernel's OOM killer), or a log that says so (an allocation refused under a
// memory limit).
std::string child_failed(const std::string& who, int rc, int err, const fs::path& log, BuildDirectory& build) {
  const std::string oom = rc > 0 && rc != 128 + SIGKILL ? out_of_memory_line(log) : "";
  const std::string status = rc < 0                ? std::string(std::strerror(err))
                             : rc == 128 + SIGKILL ? "killed by SIGKILL: out of memory, most likely"
                             : !oom.empty()        ? "exit status " + std::to_string(rc) + ", out of memory: " + oom
                                                   : "exit status " + std::to_string(rc);
  if (std::string full = full_disk(log.parent_path().parent_path()); !full.empty())
    return who + " failed (" + status + "): " + full;  // the build directory goes (~BuildDirectory)
  std::error_code ec;
  const bool empty_log = fs::file_size(log, ec) == 0 || ec;
  return who + " failed (" + status + ")" + (empty_log ? " and wrote nothing to its log " : "; see ") +
         build.keep_failed(log).string();
}

// source copied to copy, synced; KernelError naming them (a full disk) when it cannot.
void copy_synced(const fs::path& source, const fs::path& copy) {
  std::error_code ec;
  fs::copy_file(source, copy, fs::copy_options::overwrite_existing, ec);
  if (ec || !files::sync_path(copy)) {
    const std::string full = full_disk(copy.parent_path().parent_path());
    throw KernelError("cannot copy " + source.string() + " into the kernel cache: " +
                      (full.empty() ? (ec ? ec.message() : std::string("fsync failed")) : full));
  }
}

// ---- entries

std::string key_file_text(const std::string& key, const std::string& digest, unsigned long long size) {
  return key + kSharedObject + " sha256 " + digest + " " + std::to_string(size) + "\n";
}

// Why an installed entry cannot be used ("" when its key and checksum hold).
std::string entry_damage(const fs::path& entry, const std::string& key) {
  std::error_code ec;
  // Regular files only, and a key file of a sane size: a key.txt or kernel.so that is a device
  // (/dev/zero), a FIFO or a directory must not hang or exhaust the reading.
  if (!fs::is_regular_file(entry / kKeyFile, ec)) return "its key file is missing";
  if (fs::file_size(entry / kKeyFile, ec) > 64 * 1024 || ec) return "its key file is not a key";
  if (!fs::is_regular_file(entry / kSharedObject, ec)) return "kernel.so is missing";
  const std::string text = read_file(entry / kKeyFile);
  if (text.compare(0, key.size(), key) != 0) return "its key file holds another key";
  std::istringstream trailer(text.substr(key.size()));
  std::string file, algorithm, digest, rest;
  unsigned long long size = 0;
  if (!(trailer >> file >> algorithm >> digest >> size) || file != kSharedObject || algorithm != "sha256" ||
      digest.size() != 64 || (trailer >> rest))
    return "its key file has no checksum of kernel.so";
  std::string actual;
  unsigned long long actual_size = 0;
  if (!file_sha256_hex((entry / kSharedObject).string(), &actual, &actual_size))
    return std::string("kernel.so cannot be read (") + std::strerror(errno) + ")";  // there, but unreadable
  if (actual_size != size)
    return "kernel.so has " + std::to_string(actual_size) + " bytes, its key file says " +
           std::to_string(size);
  if (actual != digest) return "kernel.so does not match its checksum";
  return {};
}

// dlopens a verified kernel.so and checks that it holds the model's kernels; "" when it does
// (*info set; the library stays loaded), else why not (the library is closed again).
std::string try_load(const fs::path& so, const std::string& model, const fk_model_info** info) {
  // The loader hands back an object already loaded under the same path name without looking at
  // the file again, and a rejected library may stay loaded after dlclose (libm, for one: static
  // TLS). A path that was rejected before is therefore spelled anew (dir/./kernel.so, ...), so
  // the rebuilt file is opened and compared by its inode.
  static std::map<std::string, int> rejected;
  fs::path spelled = so.parent_path();
  for (int i = 0, n = rejected[so.string()]; i < n; ++i) spelled /= ".";
  spelled /= so.filename();
  void* handle = dlopen(spelled.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    return std::string("it does not load: ") + (e ? e : "?");
  }
  auto fail = [&](const std::string& why) {
    dlclose(handle);
    ++rejected[so.string()];
    return why;
  };
  const std::string sym = "fk_" + model + "_info";
  auto fn = reinterpret_cast<fk_info_fn>(dlsym(handle, sym.c_str()));
  if (!fn) return fail("it has no symbol " + sym);
  const fk_model_info* i = fn();
  if (!i || i->abi_version != FK_ABI_VERSION || !i->model || model != i->model)
    return fail("it does not hold the kernels of " + model + " for ABI version " +
                std::to_string(FK_ABI_VERSION));
  try {
    check_kernel_set(*i);
  } catch (const KernelError& e) {
    return fail(e.what());
  }
  *info = i;
  return {};
}

// The entry's kernels, or null with *why saying what is wrong with it (empty: there is no entry).
const fk_model_info* open_entry(const fs::path& entry, const std::string& key, const std::string& model,
                                std::string* why) {
  why->clear();
  std::error_code ec;
  if (!fs::exists(entry, ec)) return nullptr;
  *why = entry_damage(entry, key);
  if (!why->empty()) return nullptr;
  const fk_model_info* info = nullptr;
  *why = try_load(entry / kSharedObject, model, &info);
  return info;
}

// Renames a damaged entry out of the way and removes it (a process that loaded its library keeps
// its mapping). Someone else may have moved it first: then there is nothing to do.
void move_aside(const fs::path& entry) {
  static std::atomic<int> side_names{0};
  const fs::path stale = entry.parent_path() / (".stale-" + entry.filename().string() + "-" + owner_tag() +
                                                "-" + std::to_string(side_names++));
  std::error_code ec;
  fs::rename(entry, stale, ec);
  if (!ec) fs::remove_all(stale, ec);
}

// Moves the finished build in under the entry's name. If another process installed a whole entry
// first, that one is as good as ours; anything else there is moved aside once.
void install(BuildDirectory& build, const fs::path& entry, const std::string& key) {
  const fs::path cache = entry.parent_path();
  std::error_code ec;
  for (int attempt = 0; attempt < 2; ++attempt) {
    fs::rename(build.path(), entry, ec);
    if (!ec) {
      build.installed();
      files::sync_path(cache);
      std::error_code e2;
      fs::remove_all(cache / (".failed-" + entry.filename().string()), e2);  // an earlier failure's logs
      return;
    }
    if (entry_damage(entry, key).empty()) return;  // another process's entry (~BuildDirectory removes ours)
    move_aside(entry);
  }
  throw KernelError("cannot install the kernels into " + entry.string() + ": " + ec.message());
}

// Compiles `source` (in the build directory) against the ABI header into kernel.so, writes the
// key file with its checksum, fsyncs both and the directory, and installs it as `entry`.
void compile_and_install(BuildDirectory& build, const fs::path& source, const fs::path& entry,
                         const std::string& key, const std::string& what, const KernelOptions& o) {
  const fs::path dir = build.path();
  std::error_code ec;
  fs::create_directories(dir / "include" / "flexkane", ec);
  if (ec) throw KernelError(unwritable(build.path().parent_path(), ec.message()));
  write_file_synced((dir / "include" / "flexkane" / "kernel_abi.h").string(), flexkane_abi_header_text);
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;
  std::vector<std::string> cc{compiler};
  for (const auto& f : kernel_compile_flags()) cc.push_back(f);
  cc.insert(cc.end(),
            {"-I", (dir / "include").string(), "-o", (dir / kSharedObject).string(), source.string()});
  const fs::path cc_log = dir / "compile.log";
  int err = 0;
  const int rc = detail::run_process(cc, cc_log.string(), true, &err);
  if (rc != 0) throw KernelError(child_failed("the compiler '" + compiler + "' on " + what, rc, err, cc_log, build));
  std::string digest;
  unsigned long long size = 0;
  if (!files::sync_path(dir / kSharedObject) || !file_sha256_hex((dir / kSharedObject).string(), &digest, &size))
    throw KernelError("the compiler '" + compiler + "' wrote no readable " + (dir / kSharedObject).string());
  write_file_synced((dir / kKeyFile).string(), key_file_text(key, digest, size));
  files::sync_path(dir);
  throw_if_interrupted("while installing " + what);
  install(build, entry, key);
}

void notice(const KernelOptions& o, const std::string& message) {
  if (o.notice)
    o.notice(message);
  else
    std::cerr << "flexkane: " << message << "\n";
}

// The kernels of `model` under `key`: loaded from the cache when its entry is whole, else built
// by make_source (which writes the source into the build directory and returns its path),
// compiled and installed (a damaged entry is replaced, with a notice).
template <class MakeSource>
const fk_model_info& cached_kernels(const std::string& model, const std::string& key, const std::string& what,
                                    const KernelOptions& o, const std::string& first_use,
                                    MakeSource make_source) {
  const fs::path cache = cache_dir(o);
  const fs::path entry = cache / (model + "-" + fnv1a_hex(key));
  std::string damage;
  if (const fk_model_info* info = open_entry(entry, key, model, &damage)) return *info;
  if (!damage.empty())
    notice(o, "the cached kernels in " + entry.string() + " are damaged (" + damage + "); rebuilding them");
  else if (o.log)
    o.log(first_use + " (first use; cached in " + entry.string() + ")");
  // Twice at most: a concurrent healer may move aside the entry we just installed (it found the
  // damaged one before we replaced it), and then builds its own; we build again or take its.
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!damage.empty()) {
      // Out of the way first: a damaged entry may pass its checksum (a foreign library with its
      // own), so install could not tell it from one another process installed meanwhile. Unless
      // another process healed it since we looked.
      if (const fk_model_info* info = open_entry(entry, key, model, &damage)) return *info;
      move_aside(entry);
    }
    {
      BuildDirectory build(cache, entry.filename().string());
      const fs::path source = make_source(build);
      compile_and_install(build, source, entry, key, what, o);
    }
    if (const fk_model_info* info = open_entry(entry, key, model, &damage)) return *info;
  }
  throw KernelError("the kernels just built for " + what + " in " + entry.string() + " do not load" +
                    (damage.empty() ? ": the entry is gone" : ": " + damage));
}

// The sets this process has loaded, by cache key hash. One lock per key, so that two threads
// that want the same kernels build them once while different kernels build side by side (the
// paper's sections and a sweep's prefetch compile concurrently; the cache itself is safe for
// concurrent builders, each in its own build directory).
std::mutex g_loaded_mutex;
std::map<std::string, const fk_model_info*> g_loaded;

std::mutex& key_mutex(const std::string& hash) {
  static std::mutex table_mutex;
  static std::map<std::string, std::mutex> table;
  std::lock_guard<std::mutex> lock(table_mutex);
  return table[hash];
}

const fk_model_info* loaded(const std::string& hash) {
  std::lock_guard<std::mutex> lock(g_loaded_mutex);
  const auto it = g_loaded.find(hash);
  return it == g_loaded.end() ? nullptr : it->second;
}

void remember(const std::string& hash, const fk_model_info& info) {
  std::lock_guard<std::mutex> lock(g_loaded_mutex);
  g_loaded.emplace(hash, &info);
}

std::string abi_header_digest() {
  static const std::string digest = sha256_hex(flexkane_abi_header_text);
  return digest;
}

}  // namespace

std::vector<std::string> kernel_compile_flags() {
  // -O2, not -Ofast: NaN and IEEE semantics stay intact (a failed run must see its NaN).
  // -Bsymbolic: the library's own references (its fk_model_info's function pointers) bind to its
  // own definitions. Without it a set under a shipped set's name (`--kernel DIR`) ran the shipped
  // functions that the program already holds in its global scope.
  return {"-std=c++17", "-O2", "-fPIC", "-shared", "-Wl,-Bsymbolic", "-Wall", "-Wextra"};
}

std::string kernel_cache_key(const ModelId& r, const KernelOptions& o) {
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;
  std::vector<std::string> gen = o.generator;
  if (gen.empty()) gen = default_generator();
  if (gen.empty())
    throw KernelError("no kernel is shipped for " + r.describe() +
                      " and no generator is available to make one: build flexkane with the generator "
                      "(libginac-dev installed) or set FLEXKANE_GENERATOR to a flexkane-gen executable");
  // The generator's --version line carries a hash of its own sources (generator/, templates/,
  // model_id/, the ABI header and GiNaC's version; generator/CMakeLists.txt): a generator
  // whose emitted code may differ gets a new key, without running it for every lookup.
  std::ostringstream k;
  k << "flexkane kernel cache key\n"
    << "abi " << FK_ABI_VERSION << " " << abi_header_digest() << "\n"
    << "generator " << version_of(gen) << "\n"
    << "variant " << r.variant_name() << "\nstretch " << r.n_stretch << "\nbending " << r.n_bending << "\n"
    << "loads " << r.loads_argument() << "\n"
    << (r.tip ? "bodies tip\n" : "") << (r.hub ? "bodies hub\n" : "") << (r.damping ? "damping\n" : "")
    << (r.taper ? "beam tapered\n" : "")
    << "compiler " << compiler << " | " << version_of({compiler}) << "\n"
    << "flags " << join(kernel_compile_flags()) << "\n";
  return k.str();
}

namespace {

// r with every end-load term (T, Ra, Rn); its other terms and bodies as asked.
ModelId with_all_end_loads(const ModelId& r) {
  ModelId full = r;
  full.loads.torque = full.loads.force_a = full.loads.force_n = true;
  return full;
}

// What an on-demand build makes for r: a plain beam with end loads only gets all three end-load
// terms, as the shipped sets without a load suffix, so that one compile serves every combination
// (Problem 1's torque and Problem 2's torque and force; the paper's speed sweep compiled each of
// its sets twice). The terms a scene lacks have zero slots; they cost a run 0 to 4 % more
// instructions (docs/results.md, "The main job's build"). Sets with gravity, hub loads,
// distributed loads, bodies, damping or a taper are built as asked: they have no such siblings.
ModelId on_demand_model(const ModelId& r) {
  const LoadSet& l = r.loads;
  const bool plain = !l.gravity && !l.hub && !l.distributed && !r.tip && !r.hub && !r.damping && !r.taper;
  return plain ? with_all_end_loads(r) : r;
}

}  // namespace

const fk_model_info& find_kernel(const ModelId& asked, const KernelOptions& o) {
  if (const fk_model_info* s = find_shipped_kernel(asked.symbol_prefix())) return *s;
  // A shipped set that carries more load terms does the job without a compile.
  if (!asked.loads.all())
    if (const fk_model_info* s = find_shipped_kernel(with_all_end_loads(asked).symbol_prefix())) return *s;
  if (!o.allow_on_demand)
    throw KernelError("no kernel is shipped for " + asked.describe() + " (on-demand kernels are off)");
  try {
    validate(asked);
  } catch (const ModelIdError& e) {
    throw KernelError("no kernels for " + asked.describe() + ": " + e.what());
  }
  const ModelId r = on_demand_model(asked);
  const std::string model = r.symbol_prefix();

  const std::string key = kernel_cache_key(r, o);
  const std::string hash = fnv1a_hex(key);
  std::lock_guard<std::mutex> lock(key_mutex(hash));
  if (const fk_model_info* info = loaded(hash)) return *info;
  const fk_model_info& info = cached_kernels(
      model, key, "the kernels of " + r.describe(), o, "generating and compiling kernels for " + r.describe(),
      [&](BuildDirectory& build) {
        std::vector<std::string> gen = o.generator;
        if (gen.empty()) gen = default_generator();
        const std::vector<std::string> model_arguments = r.generator_arguments();
        gen.insert(gen.end(), model_arguments.begin(), model_arguments.end());
        gen.insert(gen.end(), {"--out", build.path().string(), "--quiet"});
        const fs::path gen_log = build.path() / "generate.log";
        int err = 0;
        const int rc = detail::run_process(gen, gen_log.string(), true, &err);
        if (rc != 0) throw KernelError(child_failed("the generator for " + r.describe(), rc, err, gen_log, build));
        const fs::path source = build.path() / r.source_file_name();
        if (!fs::exists(source))
          throw KernelError("the generator wrote no " + source.filename().string() + "; see " +
                            build.keep_failed(gen_log).string());
        return source;
      });
  remember(hash, info);
  return info;
}

namespace detail {

const fk_model_info& cached_source_kernels(const fs::path& source, const std::string& model, const std::string& what,
                                           const KernelOptions& o) {
  // It is copied into the cache to be built there: a source larger than the room there is
  // refused before anything is read or written.
  const fs::path cache = cache_dir(o);
  std::error_code size_ec;
  const unsigned long long source_size = fs::file_size(source, size_ec);
  fs::path existing = cache;
  while (!fs::exists(existing, size_ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!size_ec && source_size > free_bytes(existing))
    throw KernelError(what + ": " + source.string() + " is " + std::to_string(source_size >> 10) +
                      " kB, more than the " + std::to_string(free_bytes(existing) >> 10) + " kB free for the kernel cache " +
                      cache.string() + " where it is built; free space there or set FLEXKANE_CACHE_DIR");
  // Hashed as a file, never held in memory whole (a huge source is the compiler's to refuse).
  std::string digest;
  unsigned long long size = 0;
  if (!file_sha256_hex(source.string(), &digest, &size))
    throw KernelError(what + ": cannot read " + source.string() + ": " + std::strerror(errno));
  const std::string compiler = o.compiler.empty() ? default_compiler() : o.compiler;

  std::ostringstream k;
  k << "flexkane kernel cache key (a generated kernel directory)\n"
    << "abi " << FK_ABI_VERSION << " " << abi_header_digest() << "\n"
    << "model " << model << "\n"
    << "source sha256 " << digest << " " << size << "\n"
    << "compiler " << compiler << " | " << version_of({compiler}) << "\n"
    << "flags " << join(kernel_compile_flags()) << "\n";
  const std::string key = k.str();
  const std::string hash = fnv1a_hex(key);
  std::lock_guard<std::mutex> lock(key_mutex(hash));
  if (const fk_model_info* info = loaded(hash)) return *info;
  const fk_model_info& info =
      cached_kernels(model, key, "the kernel set " + source.string(), o,
                     "compiling the kernel set " + source.string(), [&](BuildDirectory& build) {
                       const fs::path copy = build.path() / source.filename();
                       copy_synced(source, copy);
                       std::string copied;  // the source compiled is the one hashed
                       unsigned long long copied_size = 0;
                       if (!file_sha256_hex(copy.string(), &copied, &copied_size) || copied != digest)
                         throw KernelError(what + ": " + source.string() +
                                           " changed while it was read; run again");
                       return copy;
                     });
  remember(hash, info);
  return info;
}

}  // namespace detail

}  // namespace flexkane
