// Running a scene with a modal method: kernel lookup, GSL odeiv2 integration with the error
// handler off, output sampling, failure policy.
#pragma once

#include <functional>
#include <string>

#include "flexkane/kernels.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

struct SimulateOptions {
  KernelOptions kernels;
  // Called now and then with the time reached (s); may be empty.
  std::function<void(double t)> progress;
  // Extra history columns: mass health (det ratio, rcond) at every sample.
  bool mass_health = true;
  // Also the smallest singular value of M at every sample (an SVD each: for charts).
  bool mass_singular_value = false;
  // Keep the full state y = [q, u] of every sample in RunResult::states (for shapes).
  bool keep_states = false;
};

// Turns GSL's abort-on-error handler off, once per process (every status is mapped instead).
void gsl_errors_off();

// The kernel request a scene implies (method, modes, and with minimal_loads only the load
// terms its loads need; simulate_modal asks for that).
KernelRequest kernel_request(const Scene& scene, bool minimal_loads = true);

// Integrates scene with scene.method in {present, present-sym, classical}. Never throws for a
// numerical failure: the result says what failed, when, and keeps the history up to there.
// Throws std::invalid_argument / KernelError for a scene or model that cannot be set up.
RunResult simulate_modal(const Scene& scene, const SimulateOptions& options = {});

// Names of the steppers simulate_modal accepts.
bool is_modal_stepper(const std::string& name);

// The deformed beam in N at state y: points (x, y) in m of the neutral axis at `points`
// equally spaced stations, r = r_O + (xi + u1) a1 + u2 a2, with u1 = s - 1/2 int (u2')^2 for
// the present variants and u1 = s for classical (the model's own kinematics, Eq. 10).
std::vector<std::pair<double, double>> deformed_shape(const fk_model_info& info, const std::vector<double>& y,
                                                      double L, int points);

}  // namespace flexkane
