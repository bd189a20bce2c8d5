#include "flexkane/result.hpp"
#include "flexkane/output_dir.hpp"

#include <charconv>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flexkane/atomic_file.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/ode_system.hpp"

namespace flexkane {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::size_t History::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw PreconditionError("history has no column '" + name + "'");
}

Recorder::Recorder(History& history, SampleColumns columns, long expected_samples)
    : history_(history), columns_(columns) {
  history_.columns = contract_columns();
  for (const char* c : {"omega", "momentum_n1", "momentum_n2", "angular_momentum", "kinetic_energy",
                        "strain_energy", "energy"})
    history_.columns.emplace_back(c);
  if (columns_.centre_of_mass) history_.columns.insert(history_.columns.end(), {"x_cm", "y_cm"});
  if (columns_.mass_health) history_.columns.insert(history_.columns.end(), {"mass_det_ratio", "mass_rcond"});
  if (columns_.mass_singular_value) history_.columns.emplace_back("mass_min_singular_value");
  if (columns_.drive)
    history_.columns.insert(history_.columns.end(),
                            {"drive_torque", "drive_force_a1", "drive_force_a2", "drive_torque_root", "drive_work"});
  // The rows' list at its known length (a failed run's state may add one), so that it does not
  // grow by copies while the run records; bounded, as a scene's sample count is only by memory.
  constexpr long kReserveMax = 1 << 20;
  if (expected_samples > 0)
    history_.rows.reserve(static_cast<std::size_t>(std::min(expected_samples + 1, kReserveMax)));
}

void Recorder::record(const Sample& s) {
  // One allocation a sample: the row at its width.
  std::vector<double> row;
  row.reserve(history_.columns.size());
  row.insert(row.end(), {s.t, s.x_left, s.y_left, s.theta, s.tip_lateral, s.tip_axial, s.omega, s.momentum_n1,
                         s.momentum_n2, s.angular_momentum, s.kinetic_energy, s.strain_energy,
                         s.kinetic_energy + s.strain_energy});
  if (columns_.centre_of_mass) row.insert(row.end(), {s.x_cm, s.y_cm});
  if (columns_.mass_health) row.insert(row.end(), {s.mass_det_ratio, s.mass_rcond});
  if (columns_.mass_singular_value) row.push_back(s.mass_min_singular_value);
  if (columns_.drive)
    row.insert(row.end(), {s.drive_torque, s.drive_force_a1, s.drive_force_a2, s.drive_torque_root, s.drive_work});
  history_.add(std::move(row));
}

double Recorder::last_time() const {
  return history_.rows.empty() ? -std::numeric_limits<double>::infinity() : history_.rows.back()[0];
}

nlohmann::json RunResult::summary() const {
  nlohmann::json j = extra;
  for (const auto& [key, record] : choice.items()) j[key] = record;
  // "interrupted": a stop request (SIGINT, SIGTERM) ended the run; reason and t_reached say when.
  j["status"] = ok ? "ok" : failure == to_string(FailureKind::interrupted) ? "interrupted" : "failed";
  if (!ok) {
    j["reason"] = reason;
    j["failure"] = failure;
  }
  if (signal) j["signal"] = signal_name(signal);
  j["t_reached"] = t_reached;
  j["steps"] = steps;
  j["rhs_evals"] = rhs_evals;
  j["wall_s"] = wall_s;
  j["cpu_s"] = cpu_s;
  j["method"] = method;
  j["samples"] = history.rows.size();
  return j;
}

std::string json_text(const nlohmann::json& j, int indent) {
  // Strings that are not UTF-8 (a path's bytes) are written with U+FFFD in their place: a
  // summary that cannot name a path exactly still records the run (nlohmann throws otherwise).
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

RunDifference compare_runs(const RunResult& a, const RunResult& b) {
  RunDifference d;
  const std::size_t ta = a.history.column("tip_lateral"), tb = b.history.column("tip_lateral");
  const std::size_t xa = a.history.column("x_left"), xb = b.history.column("x_left");
  const std::size_t ya = a.history.column("y_left"), yb = b.history.column("y_left");
  d.samples = std::min(a.history.rows.size(), b.history.rows.size());
  double ss = 0;
  for (std::size_t i = 0; i < d.samples; ++i) {
    const auto& ra = a.history.rows[i];
    const auto& rb = b.history.rows[i];
    const double dt = ra[ta] - rb[tb];
    d.tip_max = std::max(d.tip_max, std::abs(dt));
    ss += dt * dt;
    d.trajectory_max = std::max(d.trajectory_max, std::hypot(ra[xa] - rb[xb], ra[ya] - rb[yb]));
  }
  d.tip_rms = d.samples ? std::sqrt(ss / static_cast<double>(d.samples)) : 0.0;
  return d;
}

double largest_difference(const RunResult& a, const RunResult& b) {
  const RunDifference d = compare_runs(a, b);
  return std::max(d.tip_max, d.trajectory_max);
}

bool was_interrupted(const RunResult& r) { return r.failure == to_string(FailureKind::interrupted); }

double max_tip_distance(const RunResult& a, const RunResult& b, double L) {
  auto tip = [L](const RunResult& r, std::size_t i) {
    const auto& row = r.history.rows[i];
    const double x = row[r.history.column("x_left")], y = row[r.history.column("y_left")];
    const double th = row[r.history.column("theta")], u1 = row[r.history.column("tip_axial")],
                 u2 = row[r.history.column("tip_lateral")];
    return std::pair{x + (L + u1) * std::cos(th) - u2 * std::sin(th), y + (L + u1) * std::sin(th) + u2 * std::cos(th)};
  };
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.history.rows.size(), b.history.rows.size()); ++i) {
    const auto [xa, ya] = tip(a, i);
    const auto [xb, yb] = tip(b, i);
    d = std::max(d, std::hypot(xa - xb, ya - yb));
  }
  return d;
}

// The one implementation is flexkane/atomic_file.hpp (shared with the generator); the runtime's
// failures are EnvironmentError, mapped to its exit status.
void write_file_synced(const std::string& path, const std::string& text) {
  try {
    files::write_file_synced(path, text);
  } catch (const files::WriteError& e) {
    throw EnvironmentError(e.what());
  }
}

void write_file_atomic(const std::string& path, const std::string& text) {
  try {
    files::write_file_atomic(path, text);
  } catch (const files::WriteError& e) {
    throw EnvironmentError(e.what());
  }
}

namespace {
std::string csv_text(const History& h) {
  std::string out;
  for (std::size_t i = 0; i < h.columns.size(); ++i) out += (i ? "," : "") + h.columns[i];
  out += '\n';
  // std::to_chars in the general format with a precision is printf's %.10g, byte for byte, for
  // far fewer instructions than snprintf; formatting was a large share of a short run's
  // (docs/kernel_bench.md, "Whole-run overhead", has the counts).
  char buf[40];
  out.reserve(out.size() + h.rows.size() * h.columns.size() * 17);
  for (const auto& row : h.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      const auto r = std::to_chars(buf, buf + sizeof buf, row[i], std::chars_format::general, 10);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
  return out;
}
}  // namespace

namespace {

void write_run_files(const std::filesystem::path& dir, const RunResult& result) {
  // History first, summary last: a summary present means the history beside it is whole.
  write_file_atomic((dir / "history.csv").string(), csv_text(result.history));
  write_file_atomic((dir / "summary.json").string(), json_text(result.summary()) + "\n");
}

}  // namespace

void create_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw EnvironmentError("cannot create output directory " + dir + ": " + ec.message());
}

namespace {

namespace fs = std::filesystem;

// What a run writes into its directory. A directory that holds only these (files, and plots/ a
// directory) is an earlier run's: it is replaced whole. Anything else is the user's, kept.
bool only_run_files(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (it->is_symlink(ec)) return false;
    if (name == "plots" && it->is_directory(ec)) continue;
    if (std::find(std::begin(kRunFiles), std::end(kRunFiles), name) == std::end(kRunFiles) || !it->is_regular_file(ec))
      return false;
  }
  return !ec;
}

}  // namespace

bool holds_only(const std::string& dir, const std::vector<std::string>& names) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_symlink(ec) ||
        std::find(names.begin(), names.end(), it->path().filename().string()) == names.end())
      return false;
  return !ec;
}

namespace {

// Staging directories are named .NAME.tmp-PID-XXXXXX: one whose process is gone (killed by a
// second signal, or by SIGKILL, in the middle of writing) is removed by the next writer.
std::string staging_prefix(const fs::path& target) { return "." + target.filename().string() + ".tmp-"; }

void remove_stale_staging(const fs::path& parent, const fs::path& target) {
  const std::string prefix = staging_prefix(target);
  std::error_code ec;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(it->path());
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
}

std::string file_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

// The gnuplot scripts (.gp) below dir that name `path`, relative to dir.
std::vector<fs::path> scripts_naming(const fs::path& dir, const std::string& path) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && it->path().extension() == ".gp" &&
        file_text(it->path()).find(path) != std::string::npos)
      out.push_back(fs::relative(it->path(), dir, ec));
  return out;
}

fs::path normal_target(const std::string& dir) {
  fs::path target = fs::path(dir).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();
  return target;
}

}  // namespace

StagedDirectory::StagedDirectory(const std::string& dir) : dir_(dir) {
  const fs::path target = normal_target(dir);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(target, ec)) && !fs::is_directory(target, ec))
    throw EnvironmentError("cannot write into " + dir + ": not a directory");
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw EnvironmentError("cannot create output directory " + dir + ": " + ec.message());
  remove_stale_staging(parent, target);
  std::string tmpl = (parent / (staging_prefix(target) + std::to_string(::getpid()) + "-XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data())) throw EnvironmentError("cannot create output directory " + dir + ": " + std::strerror(errno));
  path_ = buf.data();
  fs::permissions(path_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                             fs::perms::others_exec,
                  ec);
}

void check_output_dir(const std::string& flag, const std::string& dir, bool staged) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw InputError(flag, 0, "", "expected an output directory; got an empty path");
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) throw InputError(flag, 0, "", dir + ": not a usable path (" + ec.message() + ")");
  // The nearest existing ancestor (or the directory itself) must be a directory we can write.
  fs::path probe_in = p;
  while (!fs::exists(fs::symlink_status(probe_in, ec)) && probe_in.has_parent_path() && probe_in != probe_in.parent_path())
    probe_in = probe_in.parent_path();
  if (!fs::is_directory(probe_in, ec))
    throw InputError(flag, 0, "", dir + ": " + (probe_in == p ? std::string("exists and is not a directory")
                                               : probe_in.string() + " is not a directory"));
  std::string probe = (probe_in / ".flexkane-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0)
    throw InputError(flag, 0, "", dir + ": " + (probe_in == p ? std::string("not writable") : "cannot be created in " + probe_in.string()) +
                       " (" + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
  // A directory that exists is written as a sibling beside it (StagedDirectory): its parent must
  // take that sibling too.
  const fs::path target = normal_target(p.string());
  if (staged && probe_in == p && target.has_parent_path()) {
    std::string sibling = (target.parent_path() / (staging_prefix(target) + "probe-XXXXXX")).string();
    if (!::mkdtemp(sibling.data()))
      throw InputError(flag, 0, "", dir + ": its parent " + target.parent_path().string() +
                                        " is not writable (" + std::strerror(errno) +
                                        "); the output is written beside the directory first, then put in place");
    ::rmdir(sibling.c_str());
  }
}

StagedDirectory::~StagedDirectory() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

std::string StagedDirectory::named_by_target(const std::string& what) const {
  std::string out = what;
  const std::string target = normal_target(dir_).string();
  for (std::size_t at; (at = out.find(path_)) != std::string::npos;) out.replace(at, path_.size(), target);
  return out;
}

void StagedDirectory::commit(const std::function<bool(const std::string&)>& replaceable, const std::vector<std::string>& remove) {
  // Renamed in when there was no directory; exchanged with an earlier one (renameat2
  // RENAME_EXCHANGE: one atomic step) when `replaceable` says it holds only earlier output;
  // else the staged entries are moved in one by one, after `remove` (an earlier output's entries
  // that this one does not replace), the summary-like entries listed first in `remove` going last.
  const fs::path target = normal_target(dir_), staging(path_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::vector<fs::path> scripts = scripts_naming(staging, path_);
  // Chart scripts drawn in the staging directory name their data there: once in place, they
  // name the directory.
  const auto retarget = [&] {
    for (const fs::path& rel : scripts) {
      std::string text = file_text(target / rel);
      for (std::size_t at; (at = text.find(path_)) != std::string::npos;) text.replace(at, path_.size(), target.string());
      write_file_atomic((target / rel).string(), text);
    }
  };
  files::sync_directory(staging);
  std::error_code ec;
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) {
    files::sync_directory(parent);
    retarget();
    path_.clear();
    return;
  }
  if (!fs::is_directory(target, ec)) throw EnvironmentError("cannot write into " + dir_ + ": not a directory");
  if (!fs::is_symlink(target, ec) && replaceable(target.string()) &&
      ::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staging, ec);  // the earlier output, now at the staging name
    files::sync_directory(parent);
    retarget();
    path_.clear();
    return;
  }
  std::vector<std::string> staged;
  for (fs::directory_iterator it(staging, ec), end; !ec && it != end; it.increment(ec))
    staged.push_back(it->path().filename().string());
  std::sort(staged.begin(), staged.end());
  for (const std::string& name : staged) {  // what cannot be replaced is found before anything is
    const fs::file_status st = fs::symlink_status(target / name, ec);
    if (fs::exists(st) && fs::is_directory(st) != fs::is_directory(staging / name))
      throw EnvironmentError("cannot write into " + dir_ + ": " + (target / name).string() + " is in the way");
  }
  for (const std::string& name : remove) fs::remove_all(target / name, ec);
  auto last = [&](const std::string& n) { return !remove.empty() && n == remove.front(); };
  std::stable_partition(staged.begin(), staged.end(), [&](const std::string& n) { return !last(n); });
  for (const std::string& name : staged) {
    fs::remove_all(target / name, ec);
    if (std::rename((staging / name).c_str(), (target / name).c_str()) != 0)
      throw EnvironmentError("cannot move " + name + " into " + dir_ + ": " + std::strerror(errno));
  }
  files::sync_directory(target);
  retarget();
}

void write_files_whole(const std::string& dir, const std::vector<RunFile>& files) {
  StagedDirectory staged(dir);
  std::vector<std::string> names;
  try {
    for (const RunFile& f : files) {
      write_file_atomic((fs::path(staged.path()) / f.name).string(), f.text);
      names.push_back(f.name);
    }
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));
  }
  staged.commit([&](const std::string& d) { return holds_only(d, names); }, names);
}

void write_run(const std::string& dir, const RunResult& result, const std::vector<RunFile>& more) {
  // Written into a private sibling first: nothing the user sees changes when a write fails (a
  // full disk, a signal); then the sibling becomes the directory, so that a rerun never leaves
  // files of two runs side by side.
  StagedDirectory staged(dir);
  try {
    for (const RunFile& f : more) write_file_atomic((fs::path(staged.path()) / f.name).string(), f.text);
    write_run_files(staged.path(), result);
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));  // the directory asked for, not the sibling
  }
  std::vector<std::string> remove{"summary.json", "plots"};
  for (const char* f : kRunFiles) remove.emplace_back(f);
  staged.commit([](const std::string& d) { return only_run_files(d); }, remove);
}

void write_run(const std::string& dir, const RunResult& result) { write_run(dir, result, {}); }

}  // namespace flexkane
