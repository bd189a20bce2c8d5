// Files written whole or not at all (developers' guide: "Outputs are written whole or not at
// all (write, fsync, rename)"): flexkane/atomic_file.hpp, the one writer of the generator and
// the runtime, and the runtime's EnvironmentError around it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flexkane/atomic_file.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/result.hpp"

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("flexkane_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Every entry of a directory but `keep`: a temporary left behind would show here.
int others(const fs::path& dir, const std::string& keep) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) ++n;
  return n;
}

}  // namespace

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path d = fresh_dir("replace");
  const fs::path f = d / "summary.json";
  flexkane::files::write_file_atomic(f.string(), "old\n");
  const std::string big(1 << 20, 'x');  // more than one write(2) may take
  flexkane::files::write_file_atomic(f.string(), big);
  EXPECT_EQ(read(f), big);
  EXPECT_EQ(others(d, "summary.json"), 0);
  EXPECT_EQ(fs::status(f).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
  fs::remove_all(d);
}

TEST(AtomicFile, AFailureNamesThePathAndKeepsTheOldFile) {
  const fs::path d = fresh_dir("fail");
  const fs::path f = d / "history.csv";
  flexkane::files::write_file_atomic(f.string(), "t,x\n0,1\n");
  // A directory in the file's place: the rename fails after the temporary is written.
  const fs::path blocked = d / "blocked";
  fs::create_directories(blocked / "inside");
  try {
    flexkane::files::write_file_atomic(blocked.string(), "new");
    FAIL() << "a directory was overwritten";
  } catch (const flexkane::files::WriteError& e) {
    EXPECT_NE(std::string(e.what()).find(blocked.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(blocked / "inside"));
  EXPECT_EQ(read(f), "t,x\n0,1\n");
  EXPECT_EQ(others(d, "history.csv"), 1);  // only `blocked`: no temporary left
  // No directory to write in at all.
  EXPECT_THROW(flexkane::files::write_file_atomic((d / "missing" / "x.csv").string(), "x"),
               flexkane::files::WriteError);
  fs::remove_all(d);
}

TEST(AtomicFile, TheRuntimeReportsItsFailuresAsEnvironmentErrors) {
  const fs::path d = fresh_dir("runtime");
  EXPECT_THROW(flexkane::write_file_atomic((d / "missing" / "x.csv").string(), "x"), flexkane::EnvironmentError);
  EXPECT_THROW(flexkane::write_file_synced((d / "missing" / "x.csv").string(), "x"), flexkane::EnvironmentError);
  flexkane::write_file_synced((d / "x.csv").string(), "synced");
  EXPECT_EQ(read(d / "x.csv"), "synced");
  fs::remove_all(d);
}
