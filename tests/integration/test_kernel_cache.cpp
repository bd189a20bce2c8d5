// The kernel cache heals itself (issue 13; docs/architecture.md "The kernel cache"): an entry
// whose kernel.so is truncated, garbled, a foreign library, or whose key file's checksum is
// wrong is rebuilt with a one-line notice, and the run's history equals an undamaged run's
// (before, a truncated kernel.so was a bus error in every later run). Its key follows the
// generator's source hash; build directories of dead builds are removed; an unwritable cache
// is a clear error.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "cli_process.hpp"
#include "flexkane/checksum.hpp"
#include "flexkane/kernels.hpp"

namespace fs = std::filesystem;
using namespace flexkane::test;

namespace {

const std::string kExe = FLEXKANE_EXE;
const std::string kScene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
// A set no build ships (stretch 0, bending 2; the scene's torque, built with every end-load term): made on
// demand.
const std::vector<std::string> kRun{"simulate", kScene,    "--stretch", "0",    "--bending",
                                    "2",        "--t-end", "0.5",       "--out"};
constexpr const char* kModel = "present_0x2";

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("flexkane-test-cache-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

struct Outcome {
  int rc;
  std::string err;
};

Outcome simulate(const fs::path& cache, const fs::path& out, const std::vector<std::string>& env = {}) {
  std::vector<std::string> args = kRun;
  args.push_back(out.string());
  std::vector<std::string> e{"FLEXKANE_CACHE_DIR=" + cache.string()};
  e.insert(e.end(), env.begin(), env.end());
  Outcome r;
  r.rc = run_process(kExe, args, &r.err, scratch("stderr-" + out.filename().string()), e);
  return r;
}

fs::path entry_of(const fs::path& cache) {
  for (const auto& e : fs::directory_iterator(cache))
    if (e.path().filename().string().rfind(std::string(kModel) + "-", 0) == 0) return e.path();
  return {};
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// One undamaged cache entry and the history of a run with it, made once per process.
struct Pristine {
  fs::path cache, history;
};
const Pristine& pristine() {
  static const Pristine p = [] {
    Pristine q{scratch("pristine-cache"), scratch("pristine-run") / "history.csv"};
    const Outcome r = simulate(q.cache, q.history.parent_path());
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_FALSE(entry_of(q.cache).empty());
    return q;
  }();
  return p;
}

// A copy of the pristine cache, damaged by `damage(entry)`, then run: the run heals it with one
// notice and gives the undamaged history; a second run finds the entry whole.
void expect_heals(const std::string& name, const std::function<void(const fs::path&)>& damage,
                  const std::string& why) {
  const Pristine& p = pristine();
  ASSERT_FALSE(entry_of(p.cache).empty());
  const fs::path cache = scratch(name + "-cache");
  fs::copy(p.cache, cache, fs::copy_options::recursive);
  const fs::path entry = entry_of(cache);
  damage(entry);
  const fs::path out = scratch(name + "-run");
  const Outcome healed = simulate(cache, out);
  ASSERT_EQ(healed.rc, 0) << healed.err;
  EXPECT_EQ(count(healed.err, "are damaged"), 1) << healed.err;
  EXPECT_NE(healed.err.find(entry.string()), std::string::npos) << healed.err;
  EXPECT_NE(healed.err.find(why), std::string::npos) << healed.err;
  EXPECT_EQ(read_text(out / "history.csv"), read_text(p.history));
  const Outcome again = simulate(cache, scratch(name + "-again"));
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(count(again.err, "are damaged"), 0) << again.err;
  for (const auto& e : fs::directory_iterator(cache))
    EXPECT_NE(e.path().filename().string().rfind(".build-", 0), 0u) << e.path();
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << bytes;
}

std::string libm_path() {
  Dl_info info{};
  double (*cosine)(double) = std::cos;
  dladdr(reinterpret_cast<void*>(cosine), &info);
  return info.dli_fname ? info.dli_fname : "";
}

// The key file with its checksum line replaced by the one of `so` (a forged but consistent entry).
void forge_checksum(const fs::path& entry, const fs::path& so) {
  std::string key = read_text(entry / "key.txt");
  key = key.substr(0, key.rfind("kernel.so sha256 "));
  std::string digest;
  unsigned long long size = 0;
  ASSERT_TRUE(flexkane::file_sha256_hex(so.string(), &digest, &size));
  write_bytes(entry / "key.txt", key + "kernel.so sha256 " + digest + " " + std::to_string(size) + "\n");
}

TEST(KernelCacheDamage, TruncatedSharedObjectIsRebuilt) {
  // The issue's reproduction: kernel.so cut to 1000 bytes was a bus error (exit 135) every time.
  expect_heals(
      "truncated", [](const fs::path& e) { fs::resize_file(e / "kernel.so", 1000); }, "bytes");
}

TEST(KernelCacheDamage, GarbledSharedObjectIsRebuilt) {
  expect_heals(
      "garbled",
      [](const fs::path& e) {
        std::string so = read_text(e / "kernel.so");
        for (std::size_t i = so.size() / 2; i < so.size() / 2 + 4096 && i < so.size(); ++i) so[i] = '\xa5';
        write_bytes(e / "kernel.so", so);
      },
      "does not match its checksum");
}

TEST(KernelCacheDamage, ForeignLibraryIsRebuilt) {
  const std::string libm = libm_path();
  ASSERT_FALSE(libm.empty());
  expect_heals(
      "foreign",
      [&](const fs::path& e) { fs::copy_file(libm, e / "kernel.so", fs::copy_options::overwrite_existing); },
      "kernel.so has");
}

TEST(KernelCacheDamage, ForeignLibraryWithItsOwnChecksumIsRebuilt) {
  // Checksum and library agree, but the library holds no kernels of this model: found after dlopen.
  const std::string libm = libm_path();
  ASSERT_FALSE(libm.empty());
  expect_heals(
      "forged",
      [&](const fs::path& e) {
        fs::copy_file(libm, e / "kernel.so", fs::copy_options::overwrite_existing);
        forge_checksum(e, e / "kernel.so");
      },
      "has no symbol fk_present_0x2_info");
}

TEST(KernelCacheDamage, WrongChecksumIsRebuilt) {
  expect_heals(
      "checksum",
      [](const fs::path& e) {
        std::string key = read_text(e / "key.txt");
        const std::size_t at = key.rfind("sha256 ") + 7;
        key[at] = key[at] == '0' ? '1' : '0';
        write_bytes(e / "key.txt", key);
      },
      "does not match its checksum");
}

TEST(KernelCacheDamage, MissingKeyFileIsRebuilt) {
  expect_heals(
      "nokey", [](const fs::path& e) { fs::remove(e / "key.txt"); }, "key file is missing");
}

// Two runs that find the same damaged entry at once both heal it (one installs, the other takes
// that entry or its own) and both give the undamaged history.
TEST(KernelCacheDamage, TwoRunsHealingAtOnceBothSucceed) {
  const Pristine& p = pristine();
  ASSERT_FALSE(entry_of(p.cache).empty());
  const fs::path cache = scratch("together-cache");
  fs::copy(p.cache, cache, fs::copy_options::recursive);
  fs::resize_file(entry_of(cache) / "kernel.so", 1000);
  const fs::path out_a = scratch("together-a"), out_b = scratch("together-b");
  const fs::path err_a = scratch("together-a.err"), err_b = scratch("together-b.err");
  auto args = [&](const fs::path& out) {
    std::vector<std::string> a = kRun;
    a.push_back(out.string());
    return a;
  };
  const std::vector<std::string> env{"FLEXKANE_CACHE_DIR=" + cache.string()};
  const pid_t a = start_process(kExe, args(out_a), err_a, env), b = start_process(kExe, args(out_b), err_b, env);
  EXPECT_EQ(wait_exit(a), 0) << read_text(err_a);
  EXPECT_EQ(wait_exit(b), 0) << read_text(err_b);
  EXPECT_EQ(read_text(out_a / "history.csv"), read_text(p.history));
  EXPECT_EQ(read_text(out_b / "history.csv"), read_text(p.history));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(cache)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 1u) << testing::PrintToString(names);  // the entry; no build or side directory
}

// Build directories of builds whose process is gone (or, when that cannot be told, that are old)
// are removed by the next build; a live builder's stays.
TEST(KernelCache, LeftoversOfDeadBuildsAreRemovedLiveOnesKept) {
  const fs::path cache = scratch("leftovers-cache");
  fs::create_directories(cache);
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const std::string here = flexkane::fnv1a_hex(host).substr(0, 8);
  const pid_t dead = start_process("/bin/true", {}, "/dev/null");
  wait_exit(dead);
  const std::string me = std::to_string(::getpid()) + "." + proc_stat_field(::getpid(), 22);
  const std::string prefix = std::string(".build-") + kModel + "-0123456789abcdef-";
  const fs::path gone = cache / (prefix + here + "." + std::to_string(dead) + ".12345-AAAAAA");
  const fs::path live = cache / (prefix + here + "." + me + "-BBBBBB");
  const fs::path reused_pid = cache / (prefix + here + "." + std::to_string(::getpid()) + ".1-CCCCCC");
  const fs::path untagged_old = cache / (prefix + "DDDDDD");
  const fs::path other_host = cache / (prefix + "ffffffff.1.1-EEEEEE");
  for (const fs::path& d : {gone, live, reused_pid, untagged_old, other_host}) {
    fs::create_directories(d);
    write_bytes(d / "compile.log", "a leftover\n");
  }
  fs::last_write_time(untagged_old, fs::file_time_type::clock::now() - std::chrono::hours(2));
  const Outcome r = simulate(cache, scratch("leftovers-run"));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_FALSE(fs::exists(reused_pid));  // the pid lives, but with another start time
  EXPECT_FALSE(fs::exists(untagged_old));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other_host));  // another host's, fresh: it may be building
}

// A failed compile leaves no build directory, only its logs under one name per key.
TEST(KernelCache, FailedCompileKeepsOneLogDirectoryAndNoBuildDirectory) {
  const fs::path cache = scratch("failing-cache");
  const fs::path compiler = scratch("failing-c++");
  write_bytes(compiler,
              "#!/bin/sh\n[ \"$1\" = --version ] && { echo 'failing c++ 1.0'; exit 0; }\necho 'no, never' "
              ">&2\nexit 1\n");
  fs::permissions(compiler, fs::perms::owner_all);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const Outcome r = simulate(cache, scratch("failing-run"), {"CXX=" + compiler.string()});
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(scratch("failing-run")));
  }
  int failed = 0;
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(name.rfind(".build-", 0), 0u) << name;
    if (name.rfind(".failed-", 0) == 0) {
      ++failed;
      EXPECT_NE(read_text(e.path() / "compile.log").find("no, never"), std::string::npos);
    }
  }
  EXPECT_EQ(failed, 1);
}

// Issue 30: a compiler that runs out of memory says so, naming its log. Under a memory limit
// (ulimit -v, as a batch system or a container sets one) GCC's allocation fails and it writes
// "out of memory allocating N bytes" to its log; the kernel's OOM killer instead ends it with
// SIGKILL. Either way: exit 2, "out of memory" in the message, nothing installed in the cache,
// the log kept. The compiler is the real one under a limit, and a wrapper that dies by SIGKILL.
TEST(KernelCache, CompilerOutOfMemoryIsNamed) {
  struct Case {
    const char* name;
    const char* script;  // the compiler: `--version` as c++'s, then the compile
    const char* says;    // in the message
  };
  const Case cases[] = {
      {"limited", "ulimit -v 45000\nexec c++ \"$@\"\n", "out of memory: cc1plus: out of memory allocating"},
      {"oom-killed", "kill -KILL $$\n", "killed by SIGKILL: out of memory, most likely"},
  };
  for (const Case& c : cases) {
    const fs::path cache = scratch(std::string(c.name) + "-cache");
    const fs::path compiler = scratch(std::string(c.name) + "-c++");
    write_bytes(compiler, std::string("#!/bin/sh\n[ \"$1\" = --version ] && exec c++ --version\n") + c.script);
    fs::permissions(compiler, fs::perms::owner_all);
    const Outcome r = simulate(cache, scratch(std::string(c.name) + "-run"), {"CXX=" + compiler.string()});
    EXPECT_EQ(r.rc, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("the compiler '" + compiler.string() + "'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(scratch(std::string(c.name) + "-run")));
    EXPECT_TRUE(entry_of(cache).empty()) << c.name << ": an entry was installed";
    int failed = 0;
    for (const auto& e : fs::directory_iterator(cache)) {
      const std::string name = e.path().filename().string();
      EXPECT_NE(name.rfind(".build-", 0), 0u) << name;
      if (name.rfind(".failed-", 0) == 0 && fs::exists(e.path() / "compile.log")) ++failed;
    }
    if (std::string(c.name) == "limited") {
      EXPECT_EQ(failed, 1) << "the compile log is kept";
      EXPECT_NE(r.err.find("compile.log"), std::string::npos) << r.err;
    }
  }
}

// The message names the cache and the variable that moves it; exit 2; nothing written.
TEST(KernelCache, UnwritableCacheIsAClearError) {
  const fs::path file = scratch("a-regular-file");
  write_bytes(file, "not a directory\n");
  const fs::path cache = file / "cache", out = scratch("unwritable-run");
  const Outcome r = simulate(cache, out);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find(cache.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FLEXKANE_CACHE_DIR"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--version"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A small file system for the cache (a tmpfs of `size`), or "" where none can be mounted (not
// root, no privilege): the full-disk tests then skip.
struct SmallDisk {
  fs::path dir;
  explicit SmallDisk(const std::string& name, const std::string& size) {
    const fs::path d = scratch(name);
    fs::create_directories(d);
    if (std::system(("mount -t tmpfs -o size=" + size + " tmpfs '" + d.string() + "' 2>/dev/null").c_str()) == 0)
      dir = d;
  }
  ~SmallDisk() {
    if (!dir.empty()) (void)std::system(("umount '" + dir.string() + "'").c_str());
  }
};

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  return names;
}

// Issue 30: on a full cache disk the message was "the generator failed (exit status 2); see
// generate.log", a log that was empty (the disk was full). It now names the disk and the room
// left, and nothing is left in the cache (no entry, no build or failure directory).
TEST(KernelCache, FullCacheDiskIsNamedAndPoisonsNothing) {
  const SmallDisk disk("full-disk", "16k");
  if (disk.dir.empty()) GTEST_SKIP() << "cannot mount a tmpfs here";
  const fs::path cache = disk.dir / "cache", out = scratch("full-disk-run");
  const Outcome r = simulate(cache, out);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("the file system of the kernel cache " + cache.string() + " has "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FLEXKANE_CACHE_DIR"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("generate.log"), std::string::npos) << r.err;
  EXPECT_TRUE(names_in(cache).empty()) << testing::PrintToString(names_in(cache));
  EXPECT_FALSE(fs::exists(out));
}

// A shipped set's source copied into a directory under a file name.
fs::path kernel_set_named(const std::string& name, const std::string& file, const std::string& text) {
  const fs::path dir = scratch(name);
  fs::create_directories(dir);
  write_bytes(dir / file, text);
  return dir;
}

const std::string kShippedSource = std::string(FLEXKANE_SOURCE_DIR) + "/generated/present_2x3/fk_present_2x3.cpp";

Outcome simulate_with_set(const fs::path& cache, const fs::path& set, const fs::path& out) {
  Outcome r;
  r.rc = run_process(kExe, {"simulate", kScene, "--kernel", set.string(), "--t-end", "0.01", "--out", out.string()},
                     &r.err, scratch("stderr-" + out.filename().string()), {"FLEXKANE_CACHE_DIR=" + cache.string()});
  return r;
}

// Issue 30: a kernel set whose file name is not its model was installed into the cache and
// rebuilt on every use. It is refused, naming the model the source holds, before any build.
TEST(KernelCache, MisnamedKernelSetIsRefusedBeforeAnyBuild) {
  const fs::path cache = scratch("misnamed-cache"), out = scratch("misnamed-run");
  const fs::path set = kernel_set_named("misnamed-set", "fk_present_1x3.cpp", read_text(kShippedSource));
  Outcome r = simulate_with_set(cache, set, out);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fk_present_1x3.cpp holds the kernels of present_2x3 (its fk_present_2x3_info); name it "
                       "fk_present_2x3.cpp"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(names_in(cache).empty()) << testing::PrintToString(names_in(cache));
  EXPECT_FALSE(fs::exists(out));

  const fs::path junk = kernel_set_named("junk-set", "fk_present_2x3.cpp", "int not_a_kernel_set = 1;\n");
  r = simulate_with_set(cache, junk, out);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("fk_present_2x3.cpp defines no fk_<model>_info"), std::string::npos) << r.err;
  EXPECT_TRUE(names_in(cache).empty()) << testing::PrintToString(names_in(cache));
}

// Issue 30 item 6: a kernel set under a path that is not UTF-8 (`generate --out $'k\xff'`) ran,
// and then writing the summary failed with "json type_error.316": exit 1, nothing written. The
// run is written, the path's byte shown as U+FFFD.
TEST(KernelCache, AKernelSetUnderANonUtf8PathIsRunAndWritten) {
  const fs::path set = kernel_set_named(std::string("k\xff"), "fk_present_2x3.cpp", read_text(kShippedSource));
  const fs::path cache = scratch("non-utf8-cache"), out = scratch("non-utf8-run");
  const Outcome r = simulate_with_set(cache, set, out);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["kernel"], "directory");
  EXPECT_NE(j["kernel_directory"].get<std::string>().find("k\xef\xbf\xbd"), std::string::npos) << j.dump(1);
  EXPECT_TRUE(fs::exists(out / "history.csv"));
}

// Issue 30: a huge kernel source failed with "out of memory", naming no file (it was read
// whole into memory). It is hashed and copied as a file; one larger than the room in the cache
// is refused naming it, before anything is written.
TEST(KernelCache, KernelSourceLargerThanTheCacheIsRefusedNamingIt) {
  const SmallDisk disk("small-disk", "1m");
  if (disk.dir.empty()) GTEST_SKIP() << "cannot mount a tmpfs here";
  std::string text = read_text(kShippedSource);
  text += std::string(4u << 20, '\n');  // 4 MiB of blank lines: still the same model
  const fs::path set = kernel_set_named("huge-set", "fk_present_2x3.cpp", text);
  const fs::path cache = disk.dir / "cache", out = scratch("huge-run");
  const Outcome r = simulate_with_set(cache, set, out);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find((set / "fk_present_2x3.cpp").string() + " is " + std::to_string(text.size() >> 10) +
                           " kB, more than the "),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("out of memory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(cache)) << testing::PrintToString(names_in(cache));
  EXPECT_FALSE(fs::exists(out));
}

// flexkane-gen and flexkane generate report the same identity, with the source hash the build
// computed (cmake/GeneratorSourceHash.cmake); the cache key carries it.
TEST(KernelCacheKey, GeneratorVersionCarriesTheSourceHash) {
  const fs::path out_a = scratch("version-a"), out_b = scratch("version-b");
  ASSERT_EQ(wait_exit(start_process(kExe, {"generate", "--version"}, scratch("v1"), {}, out_a)), 0);
  ASSERT_EQ(wait_exit(start_process(FLEXKANE_GEN_EXE, {"--version"}, scratch("v2"), {}, out_b)), 0);
  const std::string a = read_text(out_a), b = read_text(out_b);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(std::regex_search(
      a, std::regex(R"(^flexkane generator \S+ \(sources [0-9a-f]{16}, GiNaC \S+ CLN \S+\)\n$)")))
      << a;
  flexkane::ModelId r;
  r.n_stretch = 0;
  r.n_bending = 2;
  flexkane::KernelOptions o;
  o.generator = {FLEXKANE_GEN_EXE};
  const std::string key = flexkane::kernel_cache_key(r, o);
  EXPECT_NE(key.find("generator " + a.substr(0, a.size() - 1) + "\n"), std::string::npos) << key;
}

// One generate front (issue 29 item 4): flexkane-gen and flexkane generate call the same
// generate(ModelId, ...) and map its errors through the one exit-status mapping, so the same bad
// input exits the same way in both: an --out that cannot be a directory (a regular file's
// child), a mode count out of range, an unknown variant: 2, nothing written.
TEST(GenerateFront, TheSameBadInputExitsTheSameInBoth) {
  const fs::path file = scratch("gen-front") / "a-file";
  fs::create_directories(file.parent_path());
  write_bytes(file, "not a directory\n");
  const std::vector<std::vector<std::string>> cases = {
      {"--variant", "present", "--stretch", "1", "--bending", "2", "--out", (file / "k").string()},
      {"--variant", "present", "--stretch", "1", "--bending", "41", "--out", scratch("gen-front-41").string()},
      {"--variant", "pressent", "--stretch", "1", "--bending", "2", "--out", scratch("gen-front-v").string()}};
  for (const auto& c : cases) {
    std::vector<std::string> via_cli{"generate"};
    via_cli.insert(via_cli.end(), c.begin(), c.end());
    const fs::path err_gen = scratch("gen-front-err-a"), err_cli = scratch("gen-front-err-b");
    const int gen = wait_exit(start_process(FLEXKANE_GEN_EXE, c, err_gen));
    const int cli = wait_exit(start_process(kExe, via_cli, err_cli));
    EXPECT_EQ(gen, 2) << read_text(err_gen);
    EXPECT_EQ(cli, 2) << read_text(err_cli);
    // The same message, after each program's own prefix.
    const std::string a = read_text(err_gen), b = read_text(err_cli);
    EXPECT_EQ(a.substr(a.find(": ") + 2), b.substr(b.find(": ") + 2)) << a << b;
  }
  EXPECT_FALSE(fs::exists(scratch("gen-front-41")));
}

// A generator whose identity differs (another source hash) gets another key, so another entry.
TEST(KernelCacheKey, ChangedGeneratorHashGivesANewKey) {
  flexkane::ModelId r;
  r.n_stretch = 0;
  r.n_bending = 2;
  flexkane::KernelOptions one, two;
  // echo prints its arguments (and the --version it is given): two generators that differ
  // only in their source hash.
  one.generator = {"/bin/echo", "flexkane generator 0.1.0 (sources 00000000000000aa, GiNaC 1 CLN 1)"};
  two.generator = {"/bin/echo", "flexkane generator 0.1.0 (sources 00000000000000ab, GiNaC 1 CLN 1)"};
  const std::string k1 = flexkane::kernel_cache_key(r, one), k2 = flexkane::kernel_cache_key(r, two);
  EXPECT_NE(k1, k2);
  EXPECT_NE(flexkane::fnv1a_hex(k1), flexkane::fnv1a_hex(k2));
  EXPECT_EQ(k1, flexkane::kernel_cache_key(r, one));  // and it is a function of them
}

// The build step behind the hash: the same files give the same hash, a changed byte another.
TEST(KernelCacheKey, SourceHashStepFollowsTheContent) {
  const fs::path dir = scratch("hash-step");
  fs::create_directories(dir);
  write_bytes(dir / "derivation.cpp", "int kane = 1;\n");
  write_bytes(dir / "list.txt", (dir / "derivation.cpp").string() + "\n");
  auto hash = [&] {
    const int rc = run_process(FLEXKANE_CMAKE_COMMAND,
                               {"-DLIST=" + (dir / "list.txt").string(), "-DROOT=" + dir.string(),
                                "-DTOOLS=GiNaC x", "-DOUT=" + (dir / "hash.cpp").string(), "-P",
                                std::string(FLEXKANE_SOURCE_DIR) + "/cmake/GeneratorSourceHash.cmake"},
                               nullptr, dir / "cmake.log");
    EXPECT_EQ(rc, 0) << read_text(dir / "cmake.log");
    return read_text(dir / "hash.cpp");
  };
  const std::string h1 = hash(), h1_again = hash();
  write_bytes(dir / "derivation.cpp", "int kane = 2;\n");
  const std::string h2 = hash();
  EXPECT_EQ(h1, h1_again);
  EXPECT_NE(h1, h2);
  EXPECT_NE(h1.find("kGeneratorSourceHash = \""), std::string::npos) << h1;
}

}  // namespace

// Two different on-demand sets wanted at once build side by side (issue 28: the paper's sections
// and a work-precision sweep compile concurrently; one process-wide lock made every compile wait
// for the one before). The compiler here waits until both compiles have started, so it finishes
// only if they overlap: serialized, the first gives up after a minute and fails the build. The
// same set wanted twice at once is built once.
TEST(KernelCache, DifferentSetsCompileConcurrentlyTheSameSetOnce) {
  const fs::path cache = scratch("concurrent-cache");
  const fs::path marks = scratch("concurrent-marks");
  fs::create_directories(marks);
  const fs::path compiler = scratch("rendezvous-c++");
  const char* real = std::getenv("CXX");
  write_bytes(compiler, "#!/bin/sh\n[ \"$1\" = --version ] && exec " + std::string(real && *real ? real : "c++") +
                            " --version\nmark=$(mktemp " + marks.string() +
                            "/started-XXXXXX)\nfor i in $(seq 600); do\n  [ $(ls " + marks.string() +
                            " | wc -l) -ge 2 ] && exec " + std::string(real && *real ? real : "c++") +
                            " \"$@\"\n  sleep 0.1\ndone\necho 'the other compile never started' >&2\nexit 1\n");
  fs::permissions(compiler, fs::perms::owner_all);
  flexkane::KernelOptions o;
  o.cache_dir = cache.string();
  o.generator = {FLEXKANE_GEN_EXE};
  o.compiler = compiler.string();
  auto request = [](int bending) {
    flexkane::ModelId r;
    r.n_stretch = 0;
    r.n_bending = bending;
    r.loads.force_a = r.loads.force_n = false;
    return r;
  };
  std::string errors[3];
  const fk_model_info* got[3] = {};
  auto want = [&](int i, int bending) {
    try {
      got[i] = &flexkane::find_kernel(request(bending), o);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  };
  std::thread a(want, 0, 2), b(want, 1, 3), c(want, 2, 2);
  a.join();
  b.join();
  c.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  ASSERT_TRUE(got[0] && got[1] && got[2]);
  EXPECT_EQ(got[0], got[2]);
  EXPECT_EQ(got[0]->n_bending, 2);
  EXPECT_EQ(got[1]->n_bending, 3);
  int started = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(marks)) ++started;
  EXPECT_EQ(started, 2);  // one compile per set
}
