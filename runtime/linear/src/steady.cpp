#include "steady.hpp"

#include <cmath>
#include <sstream>

#include "flexkane/errors.hpp"
#include "flexkane/load_unit.hpp"
#include "flexkane/run.hpp"
#include "flexkane/simulate.hpp"
#include "messages.hpp"
#include "newton_test.hpp"

namespace flexkane::linear {
namespace {

std::string unit_suffix(const Load& l) { return std::string(" ") + load_unit(l.kind); }

constexpr int kMaxIterations = 60;

}  // namespace

SteadyRequest steady_request(const Scene& scene, const std::string& origin) {
  SteadyRequest r;
  r.t = scene.output.t_end;
  r.prescribed = scene.motion.kind == Motion::Kind::prescribed;
  if (scene.root.kind == Root::Kind::pinned)
    bad(origin,
        "expected a prescribed motion or a free beam; the steady state of a pinned root ([root] type = "
        "\"pinned\") is not solved for: linearize it --at T");
  const auto fixed_in_n = [&](double omega) {
    // A load fixed in N, or gravity, turns in the spinning frame: the state cannot be steady.
    if (omega == 0) return;
    if (scene.gravity.present)
      bad(origin, "no steady state exists: gravity ([gravity]) turns in the frame spinning at " + num(omega) +
                      " rad/s");
    for (const Load& l : scene.loads)
      if (l.kind != Load::Kind::torque && (l.direction == Direction::n1 || l.direction == Direction::n2) &&
          load_value(scene, l, r.t) != 0)
        bad(origin, "no steady state exists: load '" + l.name +
                        "' acts along a direction fixed in N, which turns in the frame spinning at " +
                        num(omega) + " rad/s; expected loads along a1, a2 or torques");
  };
  if (r.prescribed) {
    const PrescribedMotion pm(scene);
    r.motion = pm.at(r.t);
    r.omega = r.motion.omega;
    if (std::abs(r.motion.omega_dot) > 1e-12 * (1 + std::abs(r.omega)))
      bad(origin, "expected a constant prescribed spin at the scene's end (t = " + num(r.t) +
                      " s); its angular acceleration there is " + num(r.motion.omega_dot) + " rad/s^2");
    fixed_in_n(r.omega);
    for (const Load& l : scene.loads) {
      const double dt = 1e-6 * std::max(1.0, r.t);
      const double w1 = load_value(scene, l, r.t), w0 = load_value(scene, l, r.t - dt);
      if (std::abs(w1 - w0) > 1e-9 * (1 + std::abs(w1)))
        bad(origin, "expected loads constant at the scene's end (t = " + num(r.t) + " s); load '" + l.name +
                        "' changes there");
    }
    return r;
  }
  for (const Load& l : scene.loads) {
    const double w = load_value(scene, l, r.t);
    if (w != 0)
      bad(origin, "no steady state exists: the free beam carries load '" + l.name + "' = " + num(w) +
                      unit_suffix(l) + " at the scene's end (t = " + num(r.t) +
                      " s), and a free beam under a load that does not vanish has no steady spin");
  }
  if (scene.gravity.present)
    bad(origin, "no steady state exists: the free beam falls under gravity ([gravity])");
  r.needs_run = !scene.loads.empty();
  r.omega = scene.initial.omega;
  return r;
}

bool prescribed_equilibrium(const fk_model_info& info, const std::vector<double>& c, double t,
                            const double* loads, std::vector<double>& state, double scale, double length,
                            double* residual, int* iterations) {
  const int n = info.n, m = n - 3;
  double* q = state.data();
  const double* u = q + n;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd JDM = Eigen::MatrixXd::Zero(n, 4 * n);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  // |f_e| at q, or infinity where the model has no value (the field models' foreshortening needs
  // |u2'| < 1).
  const auto norm_at = [&] {
    if (info.forcing(t, q, u, loads, c.data(), f.data()) != FK_OK) return HUGE_VAL;
    const double r = f.head(m).norm();
    return std::isfinite(r) ? r : HUGE_VAL;
  };
  const NewtonTest converged{scale, length};
  *residual = norm_at();
  for (int it = 0;; ++it) {
    *iterations = it;
    if (!std::isfinite(*residual)) return false;
    if (converged.residual_converged(*residual, it)) return true;
    if (it == kMaxIterations) return false;
    check_kernel_status(info, FK_KERNEL_jacobians,
                        info.jacobians(t, q, u, loads, c.data(), a.data(), JDM.data()));
    const Eigen::VectorXd step = JDM.topLeftCorner(m, m).fullPivLu().solve(f.head(m));
    if (converged.step_negligible(step, Eigen::Map<const Eigen::VectorXd>(q, m))) return true;
    // Newton's step, halved while it does not reduce |f_e| (a large load: the full step from the
    // straight beam overshoots).
    const Eigen::VectorXd q0 = Eigen::Map<const Eigen::VectorXd>(q, m);
    double r = HUGE_VAL;
    for (double lambda = 1; lambda > 1e-6; lambda /= 2) {
      for (int i = 0; i < m; ++i) q[i] = q0[i] - lambda * step[i];
      r = norm_at();
      if (r < *residual) break;
    }
    if (!(r < *residual)) return false;
    *residual = r;
  }
}

namespace {

// A steady free spin at w3 = Omega: q_e, v1, v2 with f(q, u) = 0 (all n rows: udot = 0), by
// Gauss-Newton (n equations, m + 2 unknowns; the rotation row is satisfied with the others).
bool free_equilibrium(const fk_model_info& info, const std::vector<double>& c, double t, const double* loads,
                      std::vector<double>& state, double scale, double length, double* residual,
                      int* iterations) {
  const int n = info.n, m = n - 3;
  double* q = state.data();
  double* u = q + n;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd JDM = Eigen::MatrixXd::Zero(n, 4 * n), J(n, m + 2);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < m; ++i) u[i] = 0;
  const NewtonTest converged{scale, length};
  for (int it = 0;; ++it) {
    if (info.forcing(t, q, u, loads, c.data(), f.data()) != FK_OK) return false;
    *residual = f.norm();
    *iterations = it;
    if (!std::isfinite(*residual)) return false;
    if (converged.residual_converged(*residual, it)) return true;
    if (it == kMaxIterations) return false;
    if (info.jacobians(t, q, u, loads, c.data(), a.data(), JDM.data()) != FK_OK) return false;
    J.leftCols(m) = JDM.leftCols(m);
    J.rightCols(2) = JDM.middleCols(n + n - 3, 2);
    const Eigen::VectorXd step = J.colPivHouseholderQr().solve(f);
    if (converged.step_negligible(step.head(m), Eigen::Map<const Eigen::VectorXd>(q, m))) return true;
    for (int i = 0; i < m; ++i) q[i] -= step[i];
    u[n - 3] -= step[m];
    u[n - 2] -= step[m + 1];
  }
}

}  // namespace

OperatingPoint find_steady(const fk_model_info& info, ModalSystem& model, const Scene& scene,
                           const SteadyRequest& req, const LinearizeOptions& options) {
  const int n = info.n;
  const Beam& b = scene.beam;
  OperatingPoint p;
  p.t = req.t;
  p.state.assign(2 * n, 0.0);
  std::vector<double> loads(std::max(1, info.n_loads), 0.0);
  model.loads_at(p.t, loads.data());
  double omega = req.omega;
  bool ok = false;
  if (req.prescribed) {
    p.kind = PointKind::steady_prescribed;
    const RigidMotion& rm = req.motion;
    p.state[n - 3] = rm.x, p.state[n - 2] = rm.y, p.state[n - 1] = rm.theta;
    p.state[2 * n - 3] = rm.v1, p.state[2 * n - 2] = rm.v2, p.state[2 * n - 1] = rm.omega;
    p.residual_scale = b.rho * b.L * (scene.motion.hub_radius + b.L) * omega * omega + b.EI / (b.L * b.L);
    ok = prescribed_equilibrium(info, model.constants(), p.t, loads.data(), p.state, p.residual_scale, b.L,
                                &p.residual, &p.iterations);
    p.how = "the stretched equilibrium under the prescribed constant spin " + num(omega) +
            " rad/s (hub radius " + num(scene.motion.hub_radius) + " m) at t = " + num(p.t) +
            " s, by Newton's method on the elastic rows of f(q, u) = 0";
  } else {
    p.kind = PointKind::steady_free;
    if (req.needs_run) {
      SimulateOptions o;
      o.kernels = options.kernels;
      o.keep_states = true;
      o.mass_health = false;
      const RunResult r = flexkane::run(scene, o);
      if (!r.ok || r.states.empty())
        bad(options.steady_origin,
            "no steady state: the scene's run, whose final spin it would be, fails (" + r.reason + ")");
      p.state = r.states.back();
      omega = p.state[2 * n - 1];
    } else {
      p.state[n - 3] = scene.initial.x, p.state[n - 2] = scene.initial.y,
                  p.state[n - 1] = scene.initial.theta;
      p.state[2 * n - 2] = -omega * b.L / 2;  // O about the centre of mass of the straight beam
    }
    p.state[2 * n - 1] = omega;
    p.residual_scale = b.rho * b.L * b.L * omega * omega + b.EI / (b.L * b.L);
    ok = free_equilibrium(info, model.constants(), p.t, loads.data(), p.state, p.residual_scale, b.L,
                          &p.residual, &p.iterations);
    p.how = "a steady free spin at " + num(omega) + " rad/s (" +
            (req.needs_run ? "the spin of the scene's run at its end, t = " + num(p.t) + " s"
                           : "the scene's initial spin") +
            "): elastic coordinates and speeds in frame A constant, by Gauss-Newton on f(q, u) = 0";
  }
  p.omega = omega;
  if (!ok)
    bad(options.steady_origin, "no steady state found: Newton's method stopped after " +
                                   std::to_string(p.iterations) + " iterations with the residual " +
                                   num(p.residual) + " N (scale " + num(p.residual_scale) + " N)");
  return p;
}

}  // namespace flexkane::linear
