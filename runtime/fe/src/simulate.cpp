// Time integration of the FE model: generalized-alpha (Arnold & Brüls 2007 form, Chung & Hulbert 1993
// parameters), Newton iterations on the consistent tangent, fixed or adaptive step, output sampling.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "flexkane/fe.hpp"

namespace flexkane::fe {
namespace {

using Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

void require(bool ok, const std::string& key, const std::string& expected) {
  if (!ok) throw std::invalid_argument(key + ": expected " + expected);
}

void validate(const Scene& s) {
  const auto finite_pos = [](double x) { return std::isfinite(x) && x > 0; };
  require(s.fe.elements >= 1, "fe.elements", "an element count >= 1, got " + std::to_string(s.fe.elements));
  require(finite_pos(s.fe.time_step), "fe.time_step",
          "a positive, finite step in s, got " + fmt(s.fe.time_step));
  require(s.fe.rho_infinity >= 0 && s.fe.rho_infinity <= 1, "fe.rho_infinity",
          "a spectral radius in [0, 1], got " + fmt(s.fe.rho_infinity));
  require(finite_pos(s.fe.newton_tol), "fe.newton_tol", "a positive tolerance, got " + fmt(s.fe.newton_tol));
  require(s.fe.newton_max_iterations >= 1, "fe.newton_max_iterations",
          "an iteration count >= 1, got " + std::to_string(s.fe.newton_max_iterations));
  require(finite_pos(s.beam.rho), "beam.rho", "a positive mass per unit length in kg/m");
  require(finite_pos(s.beam.EA), "beam.EA", "a positive axial stiffness in N");
  require(finite_pos(s.beam.EI), "beam.EI", "a positive bending stiffness in N m^2");
  require(finite_pos(s.beam.L), "beam.L", "a positive length in m");
  require(finite_pos(s.output.interval), "output.interval", "a positive sampling interval in s");
  require(std::isfinite(s.output.t_end) && s.output.t_end >= 0, "output.t_end", "a finite end time >= 0 s");
  const Initial& i = s.initial;
  require(std::isfinite(i.x) && std::isfinite(i.y) && std::isfinite(i.theta) && std::isfinite(i.vx) &&
              std::isfinite(i.vy) && std::isfinite(i.omega),
          "initial", "finite values");
  if (s.fe.adaptive) {
    require(finite_pos(s.integrator.rtol) || finite_pos(s.integrator.atol), "integrator.rtol",
            "a positive tolerance for the adaptive FE step");
    require(s.integrator.step_floor >= 0, "integrator.step_floor", "a step floor >= 0 s");
  }
  for (const Load& l : s.loads)
    require(l.location >= 0 && l.location <= s.beam.L, "loads." + l.name + ".location",
            "a distance from the left end in [0, L] = [0, " + fmt(s.beam.L) + "] m, got " + fmt(l.location));
}

// Generalized-alpha coefficients (Chung & Hulbert 1993 in terms of rho_infinity).
struct Alpha {
  double am, af, gamma, beta;
  explicit Alpha(double rho) {
    am = (2 * rho - 1) / (rho + 1);
    af = rho / (rho + 1);
    gamma = 0.5 + af - am;
    beta = 0.25 * (gamma + 0.5) * (gamma + 0.5);
  }
};

struct State {
  double t = 0;
  VectorXd q, v, acc, a;  // coordinates, velocities, accelerations, pseudo-accelerations
};

class Integrator {
 public:
  Integrator(const Scene& scene, const Model& model)
      : scene_(scene), model_(model), alpha_(scene.fe.rho_infinity), P_(load_pattern(scene, model)) {
    M_in_P_ = P_;
    M_in_P_.coeffs().setZero();
    const SpMat& M = model.mass();
    for (int k = 0; k < M.outerSize(); ++k)
      for (SpMat::InnerIterator it(M, k); it; ++it) M_in_P_.coeffRef(it.row(), it.col()) = it.value();
    K_ = P_;
    lu_.analyzePattern(P_);
  }

  // Consistent initial acceleration: M acc0 = f_ext(q0, t0) - f_int(q0).
  bool initialize(State& s, std::string& why) {
    VectorXd f_int, f_ext = VectorXd::Zero(model_.dofs());
    model_.internal_force(s.q, f_int, nullptr);
    add_load_forces(scene_, model_, s.q, s.t, f_ext, nullptr);
    ++residuals_;
    Eigen::SimplicialLDLT<SpMat> chol(model_.mass());
    if (chol.info() != Eigen::Success) {
      why = "the mass matrix is not positive definite";
      return false;
    }
    s.acc = chol.solve(f_ext - f_int);
    s.a = s.acc;
    return s.acc.allFinite() || (why = "the initial acceleration is not finite", false);
  }

  // One step of size h from s to out. Returns false (with why) when Newton does not converge.
  bool step(const State& s, double h, State& out, std::string& why) {
    const Alpha& A = alpha_;
    const double bp = (1 - A.am) / (A.beta * h * h * (1 - A.af));
    const double gp = A.gamma / (A.beta * h);
    out.t = s.t + h;
    out.acc = s.acc;  // predictor: constant acceleration
    out.a = ((1 - A.af) * out.acc + A.af * s.acc - A.am * s.a) / (1 - A.am);
    out.q = s.q + h * s.v + (h * h * (0.5 - A.beta)) * s.a + (h * h * A.beta) * out.a;
    out.v = s.v + (h * (1 - A.gamma)) * s.a + (h * A.gamma) * out.a;

    const SpMat& M = model_.mass();
    VectorXd f_int, f_ext(model_.dofs()), r;
    double res = 0, scale = 0;
    for (int it = 0; it <= scene_.fe.newton_max_iterations; ++it) {
      model_.internal_force(out.q, f_int, nullptr);
      f_ext.setZero();
      add_load_forces(scene_, model_, out.q, out.t, f_ext, nullptr);
      ++residuals_;
      const VectorXd inertia = M * out.acc;
      r = inertia + f_int - f_ext;
      res = r.norm();
      scale = std::max({inertia.norm(), f_int.norm(), f_ext.norm()});
      const double floor = model_.force_roundoff(out.q);
      if (!std::isfinite(res)) {
        why = "the residual is not finite after " + std::to_string(it) + " Newton iterations";
        return false;
      }
      if (res <= scene_.fe.newton_tol * scale + floor) break;
      if (it == scene_.fe.newton_max_iterations) {
        why = "no convergence in " + std::to_string(it) + " Newton iterations (residual " + fmt(res) +
              " N, tolerance " + fmt(scene_.fe.newton_tol * scale + floor) + " N)";
        return false;
      }
      // Iteration matrix S = bp M + K_int - d f_ext / dq, on the fixed pattern.
      K_.coeffs().setZero();
      model_.internal_force(out.q, f_int, &K_);
      add_load_forces(scene_, model_, out.q, out.t, f_ext, &K_);  // f_ext is scratch here
      K_.coeffs() += bp * M_in_P_.coeffs();
      lu_.factorize(K_);
      ++factorizations_;
      if (lu_.info() != Eigen::Success) {
        why = "the Newton iteration matrix is singular";
        return false;
      }
      const VectorXd dq = -lu_.solve(r);
      if (!dq.allFinite()) {
        why = "the Newton increment is not finite";
        return false;
      }
      ++newton_iterations_;
      out.q += dq;
      out.v += gp * dq;
      out.acc += bp * dq;
      // Stagnation at round-off: the increment is at the level of the coordinates' last digits.
      if (dq.lpNorm<Eigen::Infinity>() <=
          64 * std::numeric_limits<double>::epsilon() * std::max(1.0, out.q.lpNorm<Eigen::Infinity>()))
        break;
    }
    out.a = ((1 - A.af) * out.acc + A.af * s.acc - A.am * s.a) / (1 - A.am);
    return true;
  }

  // Local error estimate of the step s -> out (h^2 (beta - 1/6) (a_{n+1} - a_n)), normalized by the
  // tolerance: atol + rtol L for positions, atol + rtol for slopes. <= 1 accepts the step.
  double error_norm(const State& s, const State& out, double h) const {
    const double c = h * h * (alpha_.beta - 1.0 / 6.0);
    const double L = scene_.beam.L;
    double e = 0;
    for (int i = 0; i < model_.dofs(); ++i) {
      const double tol = scene_.integrator.atol + scene_.integrator.rtol * ((i % 4) < 2 ? L : 1.0);
      e = std::max(e, std::abs(c * (out.a[i] - s.a[i])) / tol);
    }
    return e;
  }

  long residuals() const { return residuals_; }
  long newton_iterations() const { return newton_iterations_; }
  long factorizations() const { return factorizations_; }

 private:
  const Scene& scene_;
  const Model& model_;
  Alpha alpha_;
  SpMat P_, M_in_P_, K_;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu_;
  long residuals_ = 0, newton_iterations_ = 0, factorizations_ = 0;
};

double unwrap(double raw, double previous) {
  const double two_pi = 2 * std::numbers::pi;
  return raw + two_pi * std::round((previous - raw) / two_pi);
}

class Recorder {
 public:
  Recorder(const Model& model, History& history) : model_(model), history_(history) {
    for (const char* c :
         {"omega", "x_cm", "y_cm", "kinetic", "strain", "energy", "px", "py", "angular_momentum"})
      history_.columns.emplace_back(c);
  }
  void record(double t, const VectorXd& q, const VectorXd& v, double& theta_prev) {
    const TipOutputs o = tip_outputs(model_, q);
    const double theta = unwrap(o.theta, theta_prev);
    theta_prev = theta;
    const Eigen::Vector2d g0 = q.segment<2>(2), gd0 = v.segment<2>(2);
    const double omega = (g0[0] * gd0[1] - g0[1] * gd0[0]) / g0.squaredNorm();
    const Eigen::Vector2d cm = model_.centre_of_mass(q);
    const double T = model_.kinetic_energy(v), U = model_.strain_energy(q);
    const Eigen::Vector2d p = model_.linear_momentum(v);
    history_.add({t, o.x_left, o.y_left, theta, o.tip_lateral, o.tip_axial, omega, cm[0], cm[1], T, U, T + U,
                  p[0], p[1], model_.angular_momentum(q, v)});
  }

 private:
  const Model& model_;
  History& history_;
};

}  // namespace

RunResult simulate(const Scene& scene) {
  validate(scene);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();

  std::vector<double> load_points;
  for (const Load& l : scene.loads) load_points.push_back(l.location);
  const Model model(scene.beam, make_mesh(scene.beam.L, scene.fe.elements, load_points));

  RunResult result;
  result.method = "fe";
  Recorder recorder(model, result.history);
  Integrator integ(scene, model);

  State s;
  s.t = 0;
  s.q = model.straight(scene.initial.x, scene.initial.y, scene.initial.theta);
  s.v = model.rigid_velocity(s.q, scene.initial.vx, scene.initial.vy, scene.initial.omega);

  const double t_end = scene.output.t_end, interval = scene.output.interval;
  const long n_samples = static_cast<long>(std::floor(t_end / interval + 1e-9)) + 1;
  long next_sample = 0;
  double theta = scene.initial.theta;
  double theta_prev_step = theta;
  long steps = 0, rejected = 0;
  int max_iter_in_step = 0;
  double h_min_used = std::numeric_limits<double>::infinity(), h_max_used = 0;
  std::string why;
  bool ok = integ.initialize(s, why);
  std::string failure = ok ? "" : "not_finite";
  if (ok) {
    recorder.record(0.0, s.q, s.v, theta);
    next_sample = 1;
  }

  const std::vector<double> breaks = load_breakpoints(scene, t_end);
  const bool adaptive = scene.fe.adaptive;
  const double h_fixed = scene.fe.time_step;
  const double h_cap = adaptive ? std::max(interval, 0.0) : h_fixed;
  double h = h_fixed;
  State next;
  const double t_tol = 1e-12 * std::max(1.0, t_end);

  while (ok && s.t < t_end - t_tol) {
    if (steps >= scene.integrator.step_budget) {
      ok = false;
      failure = "step_budget";
      why = "the step budget of " + std::to_string(scene.integrator.step_budget) +
            " steps ran out at t = " + fmt(s.t) + " s";
      break;
    }
    double h_try;
    if (adaptive) {
      h_try = std::min(h, h_cap);
      for (double b : breaks)
        if (b > s.t + t_tol && s.t + h_try > b - t_tol) {
          h_try = b - s.t;
          break;
        }
    } else {
      // Fixed step: t_n = n h exactly (no drift), the last step clipped to t_end.
      const double t_next = std::min(static_cast<double>(steps + 1) * h_fixed, t_end);
      h_try = t_next - s.t;
    }
    if (s.t + h_try > t_end - t_tol) h_try = t_end - s.t;

    const long it0 = integ.newton_iterations();
    std::string step_why;
    const bool conv = integ.step(s, h_try, next, step_why);
    double err = 0;
    if (conv && adaptive) err = integ.error_norm(s, next, h_try);
    if (!conv || (adaptive && err > 1)) {
      if (!adaptive) {
        ok = false;
        failure = "newton";
        why = "Newton failed in the step from t = " + fmt(s.t) + " s (h = " + fmt(h_try) + " s): " + step_why;
        break;
      }
      ++rejected;
      h = conv ? h_try * std::clamp(0.9 * std::cbrt(1 / err), 0.2, 0.9) : 0.25 * h_try;
      if (h < scene.integrator.step_floor || h < 1e-14 * std::max(1.0, s.t)) {
        ok = false;
        failure = conv ? "step_floor" : "newton";
        why = "the step fell below the floor of " + fmt(scene.integrator.step_floor) +
              " s at t = " + fmt(s.t) + " s" + (conv ? "" : " (Newton: " + step_why + ")");
        break;
      }
      continue;
    }
    ++steps;
    max_iter_in_step = std::max(max_iter_in_step, static_cast<int>(integ.newton_iterations() - it0));
    h_min_used = std::min(h_min_used, h_try);
    h_max_used = std::max(h_max_used, h_try);
    if (adaptive) h = h_try * std::clamp(0.9 * std::cbrt(1 / std::max(err, 1e-12)), 0.2, 2.0);
    if (next.t > t_end - t_tol) next.t = t_end;

    // Samples in (s.t, next.t]: the step's end state, or cubic Hermite interpolation in time.
    while (next_sample < n_samples) {
      const double ts = next_sample * interval;
      if (ts > next.t + t_tol) break;
      const double hh = next.t - s.t;
      double th = theta_prev_step;
      if (std::abs(ts - next.t) <= t_tol + 1e-9 * hh) {
        recorder.record(ts, next.q, next.v, th);
      } else {
        const double x = (ts - s.t) / hh, x2 = x * x, x3 = x2 * x;
        const VectorXd q = (2 * x3 - 3 * x2 + 1) * s.q + (x3 - 2 * x2 + x) * hh * s.v +
                           (-2 * x3 + 3 * x2) * next.q + (x3 - x2) * hh * next.v;
        const VectorXd v =
            ((6 * x2 - 6 * x) / hh) * (s.q - next.q) + (3 * x2 - 4 * x + 1) * s.v + (3 * x2 - 2 * x) * next.v;
        recorder.record(ts, q, v, th);
      }
      ++next_sample;
    }
    theta_prev_step = unwrap(tip_outputs(model, next.q).theta, theta_prev_step);
    std::swap(s, next);
  }

  result.ok = ok;
  result.failure = ok ? "" : failure;
  result.reason = ok ? "" : why;
  result.t_reached = s.t;
  result.steps = steps;
  result.rhs_evals = integ.residuals();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  result.extra = {{"elements", model.elements()},
                  {"nodes", model.nodes().size()},
                  {"dofs", model.dofs()},
                  {"formulation", "planar ANCF cable (cubic Hermite, Euler-Bernoulli, no rotary inertia)"},
                  {"integrator", "generalized-alpha (Arnold-Bruls form), Newton on the consistent tangent"},
                  {"rho_infinity", scene.fe.rho_infinity},
                  {"time_step", scene.fe.time_step},
                  {"adaptive", adaptive},
                  {"newton_tol", scene.fe.newton_tol},
                  {"newton_iterations", integ.newton_iterations()},
                  {"max_newton_iterations_in_a_step", max_iter_in_step},
                  {"factorizations", integ.factorizations()},
                  {"rejected_steps", rejected},
                  {"min_step", steps ? h_min_used : 0.0},
                  {"max_step", h_max_used}};
  return result;
}

}  // namespace flexkane::fe
