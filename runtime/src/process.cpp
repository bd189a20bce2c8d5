#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "flexkane/errors.hpp"
#include "flexkane/format.hpp"
#include "flexkane/interrupt.hpp"

extern char** environ;

namespace flexkane::detail {
namespace {

// Terminates the child's process group and reaps the child: SIGTERM, then SIGKILL when the
// group has not ended within 2 s.
void terminate_group(pid_t pid) {
  ::kill(-pid, SIGTERM);
  int status = 0;
  for (int i = 0; i < 200; ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      ::kill(-pid, SIGKILL);  // grandchildren that outlived their parent
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(-pid, SIGKILL);
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

int exit_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Spawns argv with stdout on out_fd and stderr on err_fd, in a process group of its own, with
// SIGINT and SIGTERM at their default actions (even when this process ignores them).
int spawn(const std::vector<std::string>& argv, int out_fd, int err_fd, pid_t* pid) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  const int rc = posix_spawnp(pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  return rc;
}

// Waits for pid, reading from capture_fd (when >= 0) into *output as it goes; polls for a stop
// request every few milliseconds.
// The longest a program may run (s): FLEXKANE_PROCESS_TIMEOUT, else `fallback`. A compiler
// that hangs (a CXX waiting on a terminal, a licence server, a stuck NFS mount) is terminated
// then, and the error says which program and how long it was given.
double time_limit(double fallback) {
  const char* v = std::getenv("FLEXKANE_PROCESS_TIMEOUT");
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  return end && *end == '\0' && s > 0 ? s : fallback;
}

// A child that has run this long (or half its limit, when that is less) gets one line on
// stderr saying what flexkane waits for and when it gives up: a hanging CXX was silent.
constexpr double kWaitNotice = 60;

int wait_for(pid_t pid, const std::vector<std::string>& argv, int capture_fd, std::string* output, double limit_s) {
  const auto started = std::chrono::steady_clock::now();
  bool told = false;
  int status = 0;
  int pause_ms = 1;
  auto drain = [&] {
    char buf[4096];
    ssize_t n;
    while ((n = ::read(capture_fd, buf, sizeof buf)) > 0) output->append(buf, static_cast<std::size_t>(n));
  };
  while (true) {
    if (capture_fd >= 0) {
      pollfd p{capture_fd, POLLIN, 0};
      if (::poll(&p, 1, pause_ms) > 0) drain();
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
    }
    pause_ms = std::min(2 * pause_ms, 20);
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return -1;
    if (const int signal = interrupt_signal()) {
      terminate_group(pid);
      throw Interrupted(signal, "while running " + argv.front());
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!told && waited > std::min(kWaitNotice, limit_s / 2)) {
      told = true;
      std::string what = argv.front();
      for (std::size_t i = 1; i < argv.size() && i < 3; ++i) what += " " + argv[i];
      std::fprintf(stderr, "flexkane: still waiting for '%s%s' after %.3g s; it is stopped after %.3g s (FLEXKANE_PROCESS_TIMEOUT)\n",
                   what.c_str(), argv.size() > 3 ? " ..." : "", waited, limit_s);
    }
    if (waited > limit_s) {
      terminate_group(pid);
      throw KernelError("'" + argv.front() + "' did not finish within " + format_g(limit_s) +
                        " s and was stopped (FLEXKANE_PROCESS_TIMEOUT sets the limit, in s)");
    }
  }
  if (capture_fd >= 0) drain();
  return exit_status(status);
}

}  // namespace

int run_process(const std::vector<std::string>& argv, const std::string& log_path, bool append,
                int* spawn_error) {
  const int fd =
      ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0644);
  if (fd < 0) {
    if (spawn_error) *spawn_error = errno;
    return -1;
  }
  pid_t pid = 0;
  const int rc = spawn(argv, fd, fd, &pid);
  ::close(fd);
  if (rc != 0) {
    if (spawn_error) *spawn_error = rc;
    return -1;
  }
  return wait_for(pid, argv, -1, nullptr, time_limit(3600));  // a generator or a compiler
}

int run_process_captured(const std::vector<std::string>& argv, std::string* output, int* spawn_error) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    if (spawn_error) *spawn_error = errno;
    return -1;
  }
  // stdout only: what a program says on stderr (a warning, a debugging variable's output) is no
  // part of its version.
  const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  pid_t pid = 0;
  const int rc = spawn(argv, fds[1], null_fd >= 0 ? null_fd : fds[1], &pid);
  ::close(fds[1]);
  if (null_fd >= 0) ::close(null_fd);
  if (rc != 0) {
    ::close(fds[0]);
    if (spawn_error) *spawn_error = rc;
    return -1;
  }
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  try {
    const int status = wait_for(pid, argv, fds[0], output, time_limit(60));  // --version
    ::close(fds[0]);
    return status;
  } catch (...) {
    ::close(fds[0]);
    throw;
  }
}

}  // namespace flexkane::detail
