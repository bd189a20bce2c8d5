// Generation time (derive and emit) as the mode counts grow, and the compile time of the
// emitted code with the flags on-demand kernels use.
//   build/bench/bench_generate [--no-compile]
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "flexkane/generator/emit.hpp"

extern char** environ;

int main(int argc, char** argv) {
  const bool compile = !(argc > 1 && std::strcmp(argv[1], "--no-compile") == 0);
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("flexkane-bench-generate-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::printf("| modes (stretch x bending) | n | derive s | emit s | total s | source KiB | flops f | flops M | compile s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (auto [s, b] : {std::pair{2, 3}, {4, 8}, {6, 10}, {10, 20}}) {
    flexkane::ModelId spec;
    spec.n_stretch = s;
    spec.n_bending = b;
    // Best of three: the machine is shared.
    double best_d = 1e9, best_e = 1e9;
    flexkane::gen::EmittedKernelSet set;
    for (int rep = 0; rep < 3; ++rep) {
      set = flexkane::gen::emit_kernel_set(spec);
      best_d = std::min(best_d, set.derive_seconds);
      best_e = std::min(best_e, set.emit_seconds);
    }
    const std::string path = flexkane::gen::write_kernel_set(set, dir.string());
    double cs = -1;
    if (compile) {
      std::vector<std::string> args{FLEXKANE_CXX_COMPILER, "-std=c++17", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra",
                                    "-I", std::string(FLEXKANE_SOURCE_DIR) + "/runtime/include", "-o",
                                    (dir / "k.so").string(), path};
      std::vector<char*> av;
      for (auto& a : args) av.push_back(a.data());
      av.push_back(nullptr);
      const auto t0 = std::chrono::steady_clock::now();
      pid_t pid;
      if (posix_spawnp(&pid, av[0], nullptr, nullptr, av.data(), environ) == 0) {
        int status;
        waitpid(pid, &status, 0);
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
          cs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    }
    std::printf("| %dx%d | %d | %.3f | %.3f | %.3f | %.0f | %d | %d | %.2f |\n", s, b, s + b + 3, best_d, best_e, best_d + best_e,
                set.text.size() / 1024.0, set.flops["forcing"], set.flops["mass"], cs);
    std::fflush(stdout);
  }
  fs::remove_all(dir);
}
