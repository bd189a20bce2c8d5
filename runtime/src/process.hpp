// Running another program without a shell (posix_spawnp with an argv vector), its stdout and
// stderr going to a log file. Internal to the runtime.
#pragma once

#include <string>
#include <vector>

namespace flexkane::detail {

// Exit status of argv; -1 if it could not be started (the errno in *spawn_error when given);
// 128 + signal if it was killed. The log is truncated first unless append.
int run_process(const std::vector<std::string>& argv, const std::string& log_path, bool append = false,
                int* spawn_error = nullptr);

}  // namespace flexkane::detail
