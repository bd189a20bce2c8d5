// Starting flexkane as a child process for the command-line tests: no shell, stderr to a file,
// extra environment variables; signals sent to it; the /proc view of its children.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace flexkane::test {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

// Starts program with args (stdout to out, stderr to err); the extra variables replace any of
// the same name. Returns the pid, or -1 when it could not be started.
inline pid_t start_process(const std::string& program, const std::vector<std::string>& args,
                           const std::filesystem::path& err, const std::vector<std::string>& extra_env = {},
                           const std::filesystem::path& out = "/dev/null") {
  std::vector<std::string> all{program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) {
    const std::string kv(*e);
    const std::string name = kv.substr(0, kv.find('='));
    bool replaced = false;
    for (const auto& x : extra_env) replaced = replaced || x.substr(0, x.find('=')) == name;
    if (!replaced) envs.push_back(kv);
  }
  envs.insert(envs.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// The exit status; 1000 + signal when a signal ended it; -1 when it did not start (pid -1).
inline int wait_exit(pid_t pid) {
  if (pid < 0) return -1;  // waitpid(-1) would wait for any child
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 1000 + WTERMSIG(status) : -1;  // 1000+: killed, not an exit status
}

inline int run_process(const std::string& program, const std::vector<std::string>& args,
                       std::string* err_text, const std::filesystem::path& err_file,
                       const std::vector<std::string>& env = {}) {
  const int rc = wait_exit(start_process(program, args, err_file, env));
  if (err_text) *err_text = read_text(err_file);
  return rc;
}

// Field `index` (1-based, as proc(5) counts) of /proc/PID/stat; empty when there is no such process.
inline std::string proc_stat_field(long pid, int index) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  std::getline(f, stat);
  if (index == 2) {
    const auto a = stat.find('('), b = stat.rfind(')');
    return a == std::string::npos ? "" : stat.substr(a + 1, b - a - 1);
  }
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return {};
  std::istringstream fields(stat.substr(paren + 2));
  std::string field;
  for (int i = 3; i <= index && fields >> field; ++i)
    if (i == index) return field;
  return {};
}

// The command line of a process, its arguments joined by spaces.
inline std::string command_line(long pid) {
  std::string text = read_text("/proc/" + std::to_string(pid) + "/cmdline");
  for (char& c : text)
    if (c == '\0') c = ' ';
  return text;
}

// The live (not zombie) children of pid, with their command lines.
inline std::vector<std::pair<long, std::string>> children_of(long pid) {
  std::vector<std::pair<long, std::string>> kids;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const long child = std::stol(name);
    if (proc_stat_field(child, 4) == std::to_string(pid) && proc_stat_field(child, 3) != "Z")
      kids.emplace_back(child, command_line(child));
  }
  return kids;
}

// Polls until done() or the timeout; returns done().
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// Every file or directory under dir (recursively) whose name marks it temporary: a leading dot
// (write_file_atomic's .NAME.XXXXXX, write_run's .DIR.tmp-XXXXXX) or ".tmp" (charts).
inline std::vector<std::string> temporary_files(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return found;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind('.', 0) == 0 || name.find(".tmp") != std::string::npos)
      found.push_back(it->path().string());
  }
  return found;
}

}  // namespace flexkane::test
