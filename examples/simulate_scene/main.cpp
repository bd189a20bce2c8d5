// Loads a scene, runs it through flexkane's one run front (flexkane::run: every method, the FE
// reference too) and prints the tip history.
//
//   simulate_scene SCENE.toml [t_end] [stretch bending]
//
// prints t (s), tip_lateral u2(L) and tip_axial u1(L) (m, frame A) every 0.5 s, then the run's
// status. A mode set that is not shipped is generated and compiled on first use (cached), by
// the flexkane-gen installed beside the runtime library. Exit status as the command line's:
// 0 the run reached its end, 1 the integration failed (the history up to there is printed),
// 2 bad input.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include <flexkane/scene_io.hpp>
#include <flexkane/run.hpp>

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3 && argc != 5) {
    std::cerr << "usage: simulate_scene SCENE.toml [t_end] [stretch bending]\n";
    return 2;
  }
  flexkane::Scene scene;
  try {
    scene = flexkane::load_scene(argv[1]);
    if (argc >= 3) scene.output.t_end = std::atof(argv[2]);
    if (argc == 5) {
      scene.stretch = std::atoi(argv[3]);
      scene.bending = std::atoi(argv[4]);
    }
    flexkane::validate_scene(scene);
  } catch (const flexkane::SceneError& e) {
    std::cerr << "simulate_scene: " << e.what() << "\n";
    return 2;
  }

  flexkane::SimulateOptions options;
  options.kernels.log = [](const std::string& message) { std::cerr << "simulate_scene: " << message << "\n"; };
  flexkane::RunResult run;
  try {
    run = flexkane::run(scene, options);
  } catch (const std::exception& e) {  // no kernel for the model, a scene the method cannot run
    std::cerr << "simulate_scene: " << e.what() << "\n";
    return 2;
  }

  const auto& h = run.history;
  const std::size_t t = h.column("t"), lateral = h.column("tip_lateral"), axial = h.column("tip_axial");
  const std::string model = run.extra.value("model", "?"), kernel = run.extra.value("kernel", "?");
  std::printf("# %s: kernels %s (%s)\n# t (s)  tip_lateral (m)  tip_axial (m)\n", scene.title.c_str(), model.c_str(),
              kernel.c_str());
  double next = 0;
  for (const auto& row : h.rows)
    if (row[t] >= next - 1e-9) {
      std::printf("%8.3f %14.9f %14.9f\n", row[t], row[lateral], row[axial]);
      next += 0.5;
    }
  std::printf("# %s; %ld steps, %ld right-hand sides\n", run.ok ? "ok" : ("FAILED: " + run.reason).c_str(), run.steps,
              run.rhs_evals);
  return run.ok ? 0 : 1;
}
