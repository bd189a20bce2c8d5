#include "flexkane/result.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flexkane/errors.hpp"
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

Recorder::Recorder(History& history, SampleColumns columns) : history_(history), columns_(columns) {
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
}

void Recorder::record(const Sample& s) {
  std::vector<double> row{s.t,
                          s.x_left,
                          s.y_left,
                          s.theta,
                          s.tip_lateral,
                          s.tip_axial,
                          s.omega,
                          s.momentum_n1,
                          s.momentum_n2,
                          s.angular_momentum,
                          s.kinetic_energy,
                          s.strain_energy,
                          s.kinetic_energy + s.strain_energy};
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
  // "interrupted": a stop request (SIGINT, SIGTERM) ended the run; reason and t_reached say when.
  j["status"] = ok ? "ok" : failure == to_string(FailureKind::interrupted) ? "interrupted" : "failed";
  if (!ok) {
    j["reason"] = reason;
    j["failure"] = failure;
  }
  j["t_reached"] = t_reached;
  j["steps"] = steps;
  j["rhs_evals"] = rhs_evals;
  j["wall_s"] = wall_s;
  j["cpu_s"] = cpu_s;
  j["method"] = method;
  j["samples"] = history.rows.size();
  return j;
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

namespace {
// fsync of a directory: a rename in it is durable once it is.
void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0)
    throw EnvironmentError("cannot create a temporary file beside " + path + ": " + std::strerror(errno));
  const std::string tmp(buf.data());
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(fd, text.data() + off, text.size() - off);
    if (w < 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw EnvironmentError("cannot write " + path + ": " + std::strerror(e));
    }
    off += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw EnvironmentError("cannot write " + path + ": " + std::strerror(errno));
  }
  ::chmod(tmp.c_str(), 0644);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw EnvironmentError("cannot move the finished file into " + path + ": " + std::strerror(e));
  }
  sync_directory(dir);
}

namespace {
std::string csv_text(const History& h) {
  std::string out;
  for (std::size_t i = 0; i < h.columns.size(); ++i) out += (i ? "," : "") + h.columns[i];
  out += '\n';
  char buf[40];
  for (const auto& row : h.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s%.10g", i ? "," : "", row[i]);
      out += buf;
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
  write_file_atomic((dir / "summary.json").string(), result.summary().dump(2) + "\n");
}

}  // namespace

void create_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw EnvironmentError("cannot create output directory " + dir + ": " + ec.message());
}

void write_run(const std::string& dir, const RunResult& result) {
  namespace fs = std::filesystem;
  fs::path target = fs::path(dir).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();
  std::error_code ec;
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec))
      throw EnvironmentError("cannot write into " + dir + ": not a directory");
    write_run_files(target, result);
    return;
  }
  // A new output directory appears whole: written in a private sibling and renamed in, so that
  // nothing (a signal, a full disk, a crash) leaves it empty or with a history but no summary.
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw EnvironmentError("cannot create output directory " + dir + ": " + ec.message());
  std::string tmpl = (parent / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    throw EnvironmentError("cannot create output directory " + dir + ": " + std::strerror(errno));
  const fs::path staging(buf.data());
  try {
    fs::permissions(staging, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                 fs::perms::others_read | fs::perms::others_exec);
    write_run_files(staging, result);
    sync_directory(staging);
  } catch (const EnvironmentError& e) {
    fs::remove_all(staging, ec);
    // Named by the directory asked for, not by the private sibling that is gone again.
    std::string what = e.what();
    for (std::size_t at; (at = what.find(staging.string())) != std::string::npos;)
      what.replace(at, staging.string().size(), target.string());
    throw EnvironmentError(what);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::rename(staging, target, ec);
  if (ec) {
    fs::remove_all(staging);
    // Someone made the directory meanwhile: write into it as into any existing one.
    std::error_code e2;
    if (!fs::is_directory(target, e2))
      throw EnvironmentError("cannot create output directory " + dir + ": " + ec.message());
    write_run_files(target, result);
    return;
  }
  sync_directory(parent);
}

void check_output_dir(const std::string& flag, const std::string& dir) {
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
}

}  // namespace flexkane
