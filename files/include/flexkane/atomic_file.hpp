// Writing a file whole or not at all: the text goes to a temporary file beside the target, is
// fsynced, and is renamed over the target; the directory is fsynced so that the rename is
// durable. A reader sees the old file or the new one, never a part. Header-only (inline), so the
// generator and the runtime share it without linking each other.
#ifndef FLEXKANE_ATOMIC_FILE_HPP
#define FLEXKANE_ATOMIC_FILE_HPP

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexkane::files {

// A file could not be written; what() names the path and the system's reason.
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes text to fd and fsyncs it: 0, or the errno of the first failure.
inline int write_whole(int fd, const std::string& text) {
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(fd, text.data() + off, text.size() - off);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return errno;
    off += static_cast<std::size_t>(w);
  }
  return ::fsync(fd) != 0 ? errno : 0;
}

// fsync of a file or a directory (a rename is durable once its directory is): false when it
// could not be opened or synced.
inline bool sync_path(const std::filesystem::path& p) {
  const int fd = ::open(p.empty() ? "." : p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// fsync of a directory, best effort (the data are already synced when it is called).
inline void sync_directory(const std::filesystem::path& dir) { sync_path(dir); }

// Writes path in place and fsyncs it (for a file inside a directory that is itself staged and
// renamed whole).
inline void write_file_synced(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError("cannot write " + path + ": " + std::strerror(errno));
  int e = write_whole(fd, text);
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) throw WriteError("cannot write " + path + ": " + std::strerror(e));
}

// Writes path whole or not at all (above); a failure leaves the old file and no temporary.
inline void write_file_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string tmpl = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) throw WriteError("cannot create a temporary file beside " + path + ": " + std::strerror(errno));
  const std::string tmp(buf.data());
  int e = write_whole(fd, text);
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) {
    ::unlink(tmp.c_str());
    throw WriteError("cannot write " + path + ": " + std::strerror(e));
  }
  ::chmod(tmp.c_str(), 0644);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    e = errno;
    ::unlink(tmp.c_str());
    throw WriteError("cannot move the finished file into " + path + ": " + std::strerror(e));
  }
  sync_directory(dir);
}

}  // namespace flexkane::files

#endif
