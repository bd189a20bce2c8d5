// Output directories written whole or not at all (issue 30): a run's (write_run with its extra
// files), the paper's. Beside result.hpp so that its many includers are not rebuilt for it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "flexkane/result.hpp"

namespace flexkane {

// The files a run writes into its directory (and plots/, drawn into it afterwards).
constexpr const char* kRunFiles[] = {"history.csv", "summary.json", "shape.csv", "loads.csv"};
struct RunFile {
  std::string name, text;
};

// write_run with more files (shape.csv, loads.csv) written with the history and the summary:
// all of them or none. An earlier run's directory is replaced whole (a rerun never leaves files
// of two runs side by side); in a directory that also holds other files, only the run's files
// are replaced. EnvironmentError naming the path on an I/O failure, with nothing changed.
void write_run(const std::string& dir, const RunResult& result, const std::vector<RunFile>& more);

// A directory written whole or not at all: its files are written into path(), a private sibling
// of the directory (.NAME.tmp-PID-XXXXXX; the ones of processes that are gone are removed), and
// commit() puts it in place: renamed in when there was none; exchanged atomically with one that
// `replaceable` says holds only earlier output; else its entries moved in one by one (the
// directory also holds the user's files), after removing the entries listed in `remove`, whose
// first is moved in last (a summary: present means the files beside it are whole). Without
// commit, the sibling is removed. EnvironmentError naming the directory when it cannot.
class StagedDirectory {
 public:
  explicit StagedDirectory(const std::string& dir);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  const std::string& path() const { return path_; }
  void commit(const std::function<bool(const std::string&)>& replaceable, const std::vector<std::string>& remove = {});
  // A message with the sibling's path replaced by the directory's.
  std::string named_by_target(const std::string& what) const;

 private:
  std::string dir_, path_;
};

// A directory of these files (the first goes in last, a summary), written whole or not at all
// through StagedDirectory: an earlier directory of the same files is replaced whole, one that
// holds other files keeps them. EnvironmentError naming dir.
void write_files_whole(const std::string& dir, const std::vector<RunFile>& files);

// True when dir holds entries named in `names` (no symbolic links) and nothing else (an earlier output of the
// same kind: StagedDirectory::commit may replace it whole).
bool holds_only(const std::string& dir, const std::vector<std::string>& names);

// JSON text with any string that is not UTF-8 (a path's bytes) written with U+FFFD in its place.
std::string json_text(const nlohmann::json& j, int indent = 2);

}  // namespace flexkane
