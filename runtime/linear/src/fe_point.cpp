// The FE's operating points (linear.hpp: fe_operating_point; docs/linear.md "The FE's linear
// model"): the FE's own state at T of the scene's run, the stretched equilibrium under a prescribed
// constant spin (with the scene's loads at its end), or a steady free spin; each with the frame F
// its linear model is measured in.
#include <cmath>

#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/motion.hpp"
#include "messages.hpp"
#include "newton_test.hpp"
#include "steady.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "fe_equations.hpp"
#endif

namespace flexkane::linear {

#ifdef FLEXKANE_HAVE_FE
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

constexpr int kPointMaxIterations = 50;

// The FE's state [q, v] in N at t (s): its initial state at t = 0, else its run's there.
Vec fe_state_at(const FeEquations& eq, double t, const std::string& origin, const std::string& what) {
  if (t == 0) return fe::initial_state(eq.scene, eq.model);
  Scene s = eq.scene;
  s.output.t_end = t;
  s.output.interval = std::min(eq.scene.output.interval, t);
  fe::Options o{eq.scene.fe.scheme};
  o.keep_states = o.keep_velocities = true;
  const RunResult r = fe::simulate(s, o);
  if (r.states.empty() || !r.ok)
    bad(origin, what + "; the FE's run fails before t = " + num(t) + " s (" + r.reason + ")");
  const std::vector<double>& y = r.states.back();
  return Eigen::Map<const Vec>(y.data(), static_cast<Eigen::Index>(y.size()));
}

// The root cross section's angle and rate of a state [q, v] in N.
double root_angle(const Vec& y) { return std::atan2(y[3], y[2]); }
double root_rate(const Vec& y, int n) {
  const double gx = y[2], gy = y[3], dx = y[n + 2], dy = y[n + 3];
  return (gx * dy - gy * dx) / (gx * gx + gy * gy);
}

// The frame of a driven root: the hub's axis, a1(t) and the drive's rate at t.
FeFrame drive_frame(const Scene& scene, double t) {
  const PrescribedMotion pm(scene);
  const RigidMotion rm = pm.at(t);
  FeFrame f;
  f.t0 = t;
  f.origin = {pm.axis_x(), pm.axis_y()};
  f.theta = rm.theta;
  f.omega = rm.omega;
  f.omega_dot = rm.omega_dot;
  f.fixed = {0, 1, 3};  // node 0's position and lateral slope (the driven root; fe/driven_root.hpp)
  return f;
}

// The frame of a free or pinned beam at its state y: origin at O, turning at the root's rate;
// free, it translates with the centre of mass.
FeFrame body_frame(const Scene& scene, const FeEquations& eq, double t, const Vec& y) {
  FeFrame f;
  f.t0 = t;
  f.origin = y.head<2>();
  f.theta = root_angle(y);
  f.omega = root_rate(y, eq.n);
  if (scene.root.kind == Root::Kind::pinned) {
    f.fixed = {0, 1};
  } else {
    f.origin_velocity = eq.model.linear_momentum(y.tail(eq.n)) / eq.model.total_mass();
  }
  return f;
}

// Newton's method on forces(q~, q~' = 0) = 0 over the coordinates `unknown`; with a gauge row
// (a free spin: rotations about the origin leave it unchanged) Gauss-Newton. Returns false when
// it does not converge; point's residual and iterations say how it went.
bool solve_steady(const FeEquations& eq, const FeFrame& f, Vec& x, const std::vector<int>& unknown,
                  const Vec* gauge, OperatingPoint& p) {
  const int m = static_cast<int>(unknown.size());
  const NewtonTest converged{p.residual_scale, eq.scene.beam.L};
  for (int it = 0;; ++it) {
    const Vec g = eq.forces(f, f.t0, x);
    Vec r(m + (gauge ? 1 : 0));
    for (int a = 0; a < m; ++a) r[a] = g[unknown[a]];
    if (gauge) r[m] = 0;
    p.residual = r.norm();
    p.iterations = it;
    const Vec q = fe_to_newtonian(f, f.t0, x).head(eq.n);
    if (!std::isfinite(p.residual)) return false;
    if (converged.residual_converged(p.residual, it, eq.model.force_roundoff(q))) return true;
    if (it == kPointMaxIterations) return false;
    Mat Gq, Gw;
    eq.tangents(f, f.t0, x, Gq, Gw);
    Mat J(m + (gauge ? 1 : 0), m);
    J.topRows(m) = restrict_to(Gq, unknown, unknown);
    if (gauge)
      for (int a = 0; a < m; ++a) J(m, a) = (*gauge)[unknown[a]];
    const Vec step = J.colPivHouseholderQr().solve(r);
    Vec xu(m);
    for (int a = 0; a < m; ++a) xu[a] = x[unknown[a]];
    if (converged.step_negligible(step, xu)) return true;
    for (int a = 0; a < m; ++a) x[unknown[a]] -= step[a];
  }
}

FePoint steady_point(const Scene& scene, const FeEquations& eq, const LinearizeOptions& options) {
  const SteadyRequest req = steady_request(scene, options.steady_origin);
  const Beam& b = scene.beam;
  FePoint fp;
  OperatingPoint& p = fp.point;
  p.t = req.t;
  Vec x = Vec::Zero(2 * eq.n);
  std::vector<int> unknown;
  Vec gauge;
  if (req.prescribed) {
    p.kind = PointKind::steady_prescribed;
    fp.frame = drive_frame(scene, req.t);
    fp.frame.omega_dot = 0;  // steady_request: the spin is constant there
    x.head(eq.n) = eq.model.straight(scene.motion.hub_radius, 0, 0);
    unknown = free_of(eq.n, fp.frame.fixed);
    p.residual_scale =
        b.rho * b.L * (scene.motion.hub_radius + b.L) * req.omega * req.omega + b.EI / (b.L * b.L);
  } else {
    p.kind = PointKind::steady_free;
    double omega = req.omega, theta = scene.initial.theta;
    if (req.needs_run) {
      const Vec y = fe_state_at(eq, req.t, options.steady_origin,
                                "no steady state: its spin is the run's at its end");
      omega = root_rate(y, eq.n);
      theta = root_angle(y);
    }
    // About the centre of mass of the straight beam, at rest in F.
    const Vec q0 = eq.model.straight(0, 0, 0);
    const Eigen::Vector2d c = eq.model.centre_of_mass(q0);
    x.head(eq.n) = q0;
    for (int i = 0; i < eq.n; i += 4) x.segment<2>(i) -= c;
    fp.frame.t0 = req.t;
    fp.frame.theta = theta;
    fp.frame.omega = omega;
    fp.frame.origin = Eigen::Vector2d(scene.initial.x, scene.initial.y) + rotate(c, theta);
    unknown = free_of(eq.n, {});
    gauge = eq.M * rotate(x.head(eq.n), 0.5 * M_PI);  // M J q~: no turn about the centre
    gauge.conservativeResize(eq.n);
    p.residual_scale = b.rho * b.L * b.L * omega * omega + b.EI / (b.L * b.L);
  }
  if (!solve_steady(eq, fp.frame, x, unknown, req.prescribed ? nullptr : &gauge, p))
    bad(options.steady_origin, "no steady state found for the FE: Newton's method stopped after " +
                                   std::to_string(p.iterations) + " iterations with the residual " +
                                   num(p.residual) + " N (scale " + num(p.residual_scale) + " N)");
  p.omega = fp.frame.omega;
  p.how = req.prescribed
              ? "the FE's stretched equilibrium under the prescribed constant spin " + num(p.omega) +
                    " rad/s (hub radius " + num(scene.motion.hub_radius) +
                    " m) with the loads at t = " + num(p.t) + " s, by Newton's method on the free coordinates"
              : "a steady free spin of the FE at " + num(p.omega) + " rad/s (" +
                    (req.needs_run ? std::string("the spin of the FE's run at its end")
                                   : std::string("the scene's initial spin")) +
                    ") about its centre of mass, by Gauss-Newton";
  fp.x = x;
  return fp;
}

}  // namespace

FePoint fe_operating_point(const Scene& scene, const LinearizeOptions& options) {
  const FeEquations eq(scene);
  if (options.steady) return steady_point(scene, eq, options);
  const double T = options.at.value_or(0.0);
  const Vec y = fe_state_at(eq, T, options.at_origin, "expected a time inside the scene's run");
  FePoint fp;
  fp.frame =
      scene.motion.kind == Motion::Kind::prescribed ? drive_frame(scene, T) : body_frame(scene, eq, T, y);
  fp.x = fe_from_newtonian(fp.frame, T, y);
  OperatingPoint& p = fp.point;
  p.kind = PointKind::at_time;
  p.t = T;
  p.omega = fp.frame.omega;
  p.how = T == 0 ? "the FE's initial state (t = 0)"
                 : "the state of the FE's run of the scene at t = " + num(T) + " s";
  return fp;
}

#else
FePoint fe_operating_point(const Scene&, const LinearizeOptions&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
#endif

}  // namespace flexkane::linear
