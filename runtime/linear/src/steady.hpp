// Steady operating points (linear.hpp): the stretched equilibrium under a prescribed constant
// spin, and a steady free spin. Internal to flexkane::linear.
#pragma once

#include <string>

#include "flexkane/linear.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/motion.hpp"

namespace flexkane::linear {

// What the scene asks for, checked before any kernel is made (InputError naming origin).
struct SteadyRequest {
  bool prescribed = false;
  double t = 0;            // s: the loads and the motion are taken at the scene's end time
  RigidMotion motion;      // prescribed: the rigid motion there (a constant spin)
  double omega = 0;        // rad/s
  bool needs_run = false;  // free with loads: the spin is the run's at its end
};
SteadyRequest steady_request(const Scene& scene, const std::string& origin);

// The steady state (Newton's method on the kernels' forcing and Jacobians). Throws InputError
// naming options.steady_origin when there is none.
OperatingPoint find_steady(const fk_model_info& info, ModalSystem& model, const Scene& scene,
                           const SteadyRequest& req, const LinearizeOptions& options);

// The stretched equilibrium of the elastic coordinates under the rigid speeds u_rigid = (v1, v2,
// w3) at rest in A (q_e' = 0, q_e'' = 0, rigid accelerations zero): f_e(q, u) = 0. q holds the
// start (elastic part) and the rigid coordinates; on return the solution. Returns false when
// Newton's method does not converge (residual within scale, or the correction negligible against
// length, m); residual (N) and iterations say how it went.
bool prescribed_equilibrium(const fk_model_info& info, const std::vector<double>& c, double t,
                            const double* loads, std::vector<double>& state, double scale, double length,
                            double* residual, int* iterations);

}  // namespace flexkane::linear
