// Running another program without a shell (posix_spawnp with an argv vector), its stdout and
// stderr going to a log file or captured. Internal to the runtime.
//
// The child runs in its own process group, so that a stop request (interrupt.hpp) reaches all of
// it (a compiler driver and its cc1plus and as): the wait polls for one, terminates the group
// (SIGTERM, SIGKILL after 2 s), reaps the child and throws Interrupted. Nothing is left running.
#pragma once

#include <string>
#include <vector>

namespace flexkane::detail {

// Exit status of argv; -1 if it could not be started (the errno in *spawn_error when given);
// 128 + signal if it was killed. The log is truncated first unless append.
int run_process(const std::vector<std::string>& argv, const std::string& log_path, bool append = false,
                int* spawn_error = nullptr);

// The same with stdout captured into *output, stderr discarded (for short outputs such as --version).
int run_process_captured(const std::vector<std::string>& argv, std::string* output,
                         int* spawn_error = nullptr);

}  // namespace flexkane::detail
