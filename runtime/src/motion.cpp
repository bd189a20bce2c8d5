#include "flexkane/motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "flexkane/errors.hpp"
#include "flexkane/format.hpp"

namespace flexkane {
namespace {

using std::numbers::pi;

// The smooth rise of Eq. 69 and of the spin-up, A (t/tr - sin(w t)/(2 pi)), w = 2 pi/tr, on
// [0, tr]: its integral from 0, value and two derivatives.
HistoryJet rise(double A, double tr, double t) {
  const double w = 2 * pi / tr, s = std::sin(w * t), c = std::cos(w * t);
  return {A * (t * t / (2 * tr) + (c - 1) / (2 * pi * w)), A * (t / tr - s / (2 * pi)), A / tr * (1 - c),
          A / tr * w * s};
}

// The trapezoid of a table's piece k (between times[k-1] and times[k]) from max(0, times[k-1]) to
// min(t, times[k]); 0 when that is empty.
double table_piece(const TimeHistory& h, std::size_t k, double t) {
  const auto& T = h.times;
  const auto& V = h.values;
  const double a = std::max(0.0, T[k - 1]), b = std::min(t, T[k]);
  if (b <= a) return 0.0;
  const double slope = (V[k] - V[k - 1]) / (T[k] - T[k - 1]);
  const double va = V[k - 1] + slope * (a - T[k - 1]), vb = V[k - 1] + slope * (b - T[k - 1]);
  return 0.5 * (va + vb) * (b - a);
}

}  // namespace

std::vector<double> table_integrals(const TimeHistory& h) {
  if (h.kind != TimeHistory::Kind::tabulated) return {};
  std::vector<double> c(h.times.size(), 0.0);
  for (std::size_t k = 1; k < h.times.size(); ++k) c[k] = c[k - 1] + table_piece(h, k, h.times[k]);
  return c;
}

HistoryJet table_jet(const TimeHistory& h, double t, const std::vector<double>& integrals) {
  // The piece that holds t by bisection, and the pieces left of it from the running sums: the
  // same sums, in the same order, as adding the pieces one by one.
  HistoryJet j;
  const auto& T = h.times;
  const auto& V = h.values;
  if (T.size() < 2 || integrals.size() != T.size()) throw PreconditionError("table_jet: a table and its integrals");
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
  if (k == 0) j.integral = 0;
  else if (k == T.size()) j.integral = integrals.back();
  else j.integral = integrals[k - 1] + table_piece(h, k, t);
  j.value = history_value(h, t);
  if (t >= T.front() && t < T.back()) j.rate = (V[k] - V[k - 1]) / (T[k] - T[k - 1]);
  return j;
}

namespace {

HistoryJet closed_form_jet(const TimeHistory& h, double t) {
  const double A = h.amplitude;
  switch (h.kind) {
    case TimeHistory::Kind::cosine_pulse: {  // A (1 - cos(w t)) on (0, tf)
      const double tf = h.t_final, w = 2 * pi / tf;
      if (t <= 0) return {};
      if (t >= tf) return {A * tf, 0, 0, 0};
      return {A * (t - std::sin(w * t) / w), A * (1 - std::cos(w * t)), A * w * std::sin(w * t),
              A * w * w * std::cos(w * t)};
    }
    case TimeHistory::Kind::smooth_trapezoid: {
      const double tr = h.t_rise, tf = h.t_final;
      if (t <= 0) return {};
      if (t < tr) return rise(A, tr, t);
      if (t < tf - tr) return {A * tr / 2 + A * (t - tr), A, 0, 0};
      if (t < tf) {  // the mirror image of the rise about tf
        const HistoryJet r = rise(A, tr, tf - t);
        return {A * (tf - tr) - r.integral, r.value, -r.rate, r.second};
      }
      return {A * (tf - tr), 0, 0, 0};
    }
    case TimeHistory::Kind::spin_up: {
      const double tr = h.t_rise;
      if (t <= 0) return {};
      if (t < tr) return rise(A, tr, t);
      return {A * tr / 2 + A * (t - tr), A, 0, 0};
    }
    case TimeHistory::Kind::constant: {
      if (t < h.t_start) return {};
      const double on = std::min(t, h.t_end) - std::max(0.0, h.t_start);
      return {A * std::max(0.0, on), t < h.t_end ? A : 0.0, 0, 0};
    }
    case TimeHistory::Kind::tabulated:
      return table_jet(h, t, table_integrals(h));
    case TimeHistory::Kind::scaled:
      break;
  }
  throw ModelError("a scaled history cannot drive a motion (it scales a load)");
}

}  // namespace

HistoryJet history_jet(const TimeHistory& h, double t) { return closed_form_jet(h, t); }

PrescribedMotion::PrescribedMotion(const Scene& scene) : motion_(scene.motion) {
  if (motion_.kind != Motion::Kind::prescribed)
    throw PreconditionError("motion.type: the scene's motion is not prescribed");
  (void)history_jet(motion_.history, 0.0);  // throws for a history without a closed form
  integrals_ = table_integrals(motion_.history);
  r_ = motion_.hub_radius;
  theta0_ = scene.initial.theta;
  cx_ = scene.initial.x - r_ * std::cos(theta0_);
  cy_ = scene.initial.y - r_ * std::sin(theta0_);
}

RigidMotion PrescribedMotion::at(double t) const {
  const HistoryJet j = motion_.history.kind == TimeHistory::Kind::tabulated ? table_jet(motion_.history, t, integrals_)
                                                                            : history_jet(motion_.history, t);
  RigidMotion m;
  if (motion_.given == Motion::Given::angular_velocity) {
    m.theta = theta0_ + j.integral;
    m.omega = j.value;
    m.omega_dot = j.rate;
  } else {
    m.theta = theta0_ + j.value;
    m.omega = j.rate;
    m.omega_dot = j.second;
  }
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  m.x = cx_ + r_ * c;
  m.y = cy_ + r_ * s;
  m.v1 = 0;
  m.v2 = r_ * m.omega;
  m.v1_dot = 0;
  m.v2_dot = r_ * m.omega_dot;
  return m;
}

namespace {
// " (line N)" of a key of the scene file; empty when it has none (set in code).
std::string at_line(const Scene& s, const std::string& key) {
  const auto it = s.key_lines.find(key);
  return it == s.key_lines.end() || it->second <= 0 ? "" : " (line " + std::to_string(it->second) + ")";
}
}  // namespace

MotionProblem check_motion(const Scene& s) {
  const Motion& m = s.motion;
  if (m.kind != Motion::Kind::prescribed) return {};
  const std::string hkey = m.given == Motion::Given::angle ? "motion.angle" : "motion.angular_velocity";
  if (!(std::isfinite(m.hub_radius) && m.hub_radius >= 0))
    return {"motion.hub_radius", "expected a hub radius >= 0 m; got " + format_g(m.hub_radius)};
  if (m.history.kind == TimeHistory::Kind::scaled)
    return {hkey + ".history", "'scaled' scales a load; a motion needs its own history (cosine-pulse, "
                               "smooth-trapezoid, spin-up, constant or table)"};
  for (const char* k : {"vx", "vy", "omega"})
    if (s.key_lines.count(std::string("initial.") + k))
      return {std::string("initial.") + k, "contradicts motion.type = \"prescribed\"" + at_line(s, "motion.type") +
                                               ", which sets the rigid velocities; give initial x, y and theta only"};
  // Continuity on [0, t_end]: a jump in the angular velocity (or a kink in the angle) is an
  // impulsive drive torque, which neither the modal nor the FE integration represents.
  const double t_end = s.output.t_end;
  Scene probe;  // the motion's breakpoints alone
  probe.motion = m;
  const std::vector<double> times = load_breakpoints(probe, t_end);
  const bool angle = m.given == Motion::Given::angle;
  const std::vector<double> integrals = table_integrals(m.history);
  auto jet = [&](double t) { return integrals.empty() ? history_jet(m.history, t) : table_jet(m.history, t, integrals); };
  for (double b : times) {
    const double e = 1e-9 * std::max(1.0, b);
    const HistoryJet lo = jet(b - e), hi = jet(b + e);
    const double scale = std::max({1.0, std::abs(lo.value), std::abs(hi.value)});
    const double scale_rate = std::max({1.0, std::abs(lo.rate), std::abs(hi.rate)});
    if (std::abs(hi.value - lo.value) > 1e-6 * scale)
      return {hkey, std::string("the ") + (angle ? "angle" : "angular velocity") + " jumps at t = " + format_g(b) +
                        " s (an impulsive drive); expected a continuous history"};
    if (angle && std::abs(hi.rate - lo.rate) > 1e-6 * scale_rate)
      return {hkey, "the angle's rate jumps at t = " + format_g(b) +
                        " s (an impulsive drive); expected an angle with a continuous first derivative"};
  }
  return {};
}

}  // namespace flexkane
