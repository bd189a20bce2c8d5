#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "flexkane/errors.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {
namespace {

const Load* find_load(const Scene& scene, const std::string& name) {
  for (const auto& l : scene.loads)
    if (l.name == name) return &l;
  return nullptr;
}

// scene may be null for every kind but `scaled` (the hot path evaluates resolved histories).
double history_value(const Scene* scene, const TimeHistory& h, double t) {
  using std::numbers::pi;
  switch (h.kind) {
    case TimeHistory::Kind::cosine_pulse:  // paper Eq. 68, as printed
      return (t > 0 && t < h.t_final) ? h.amplitude * (1 - std::cos(2 * pi * t / h.t_final)) : 0.0;
    case TimeHistory::Kind::smooth_trapezoid: {  // paper Eq. 69
      const double tr = h.t_rise, tf = h.t_final;
      if (t <= 0 || t >= tf) return 0.0;
      if (t < tr) return h.amplitude * (t / tr - std::sin(2 * pi * t / tr) / (2 * pi));
      if (t < tf - tr) return h.amplitude;
      const double s = tf - t;
      return h.amplitude * (s / tr - std::sin(2 * pi * s / tr) / (2 * pi));
    }
    case TimeHistory::Kind::spin_up:  // Kane, Ryan & Banerjee 1987: the smooth rise, then held
      if (t <= 0) return 0.0;
      if (t < h.t_rise) return h.amplitude * (t / h.t_rise - std::sin(2 * pi * t / h.t_rise) / (2 * pi));
      return h.amplitude;
    case TimeHistory::Kind::constant:
      return (t >= h.t_start && t < h.t_end) ? h.amplitude : 0.0;
    case TimeHistory::Kind::tabulated: {
      if (h.times.empty() || t < h.times.front() || t > h.times.back()) return 0.0;
      auto it = std::upper_bound(h.times.begin(), h.times.end(), t);
      if (it == h.times.end()) return h.values.back();
      const std::size_t k = static_cast<std::size_t>(it - h.times.begin());
      const double t0 = h.times[k - 1], t1 = h.times[k];
      const double w = (t - t0) / (t1 - t0);
      return (1 - w) * h.values[k - 1] + w * h.values[k];
    }
    case TimeHistory::Kind::scaled: {
      if (!scene) throw PreconditionError("a scaled history needs its scene to be evaluated");
      const ResolvedHistory r = resolve_history(*scene, h);
      return r.factor * history_value(nullptr, *r.history, t);
    }
  }
  return 0.0;
}

void add_breakpoints(const TimeHistory& h, std::vector<double>& out) {
  switch (h.kind) {
    case TimeHistory::Kind::cosine_pulse: out.push_back(h.t_final); break;
    case TimeHistory::Kind::smooth_trapezoid:
      out.insert(out.end(), {h.t_rise, h.t_final - h.t_rise, h.t_final});
      break;
    case TimeHistory::Kind::spin_up: out.push_back(h.t_rise); break;
    case TimeHistory::Kind::constant: out.insert(out.end(), {h.t_start, h.t_end}); break;
    case TimeHistory::Kind::tabulated: out.insert(out.end(), h.times.begin(), h.times.end()); break;
    case TimeHistory::Kind::scaled: break;  // its source's breakpoints are the source load's own
  }
}

}  // namespace

std::vector<ResolvedHistory> resolve_loads(const Scene& scene) {
  // Linear in the loads: each load's chain is followed until a load already resolved, then the
  // loads on the way are resolved back from there (a chain of n loads costs n, not n^2).
  const std::size_t n = scene.loads.size();
  std::unordered_map<std::string, std::size_t> index;
  index.reserve(n);
  for (std::size_t i = 0; i < n; ++i) index.emplace(scene.loads[i].name, i);
  std::vector<ResolvedHistory> out(n, ResolvedHistory{nullptr, 1.0});
  std::vector<char> state(n, 0);  // 0 not seen, 1 on the current path, 2 resolved
  std::vector<std::size_t> path;
  for (std::size_t start = 0; start < n; ++start) {
    path.clear();
    std::size_t i = start;
    while (state[i] == 0) {
      const TimeHistory& h = scene.loads[i].history;
      if (h.kind != TimeHistory::Kind::scaled) {
        out[i] = {&h, 1.0};
        state[i] = 2;
        break;
      }
      state[i] = 1;
      path.push_back(i);
      const auto it = index.find(h.source);
      if (it == index.end())
        throw ModelError("load '" + scene.loads[i].name + "': its history refers to unknown load '" + h.source + "'");
      i = it->second;
    }
    if (state[i] == 1)
      throw ModelError("load '" + scene.loads[start].name + "': its scaled history is part of a loop (through load '" +
                       scene.loads[i].name + "')");
    for (auto k = path.rbegin(); k != path.rend(); ++k) {
      const std::size_t next = index.at(scene.loads[*k].history.source);
      out[*k] = {out[next].history, scene.loads[*k].history.factor * out[next].factor};
      state[*k] = 2;
    }
  }
  return out;
}

ResolvedHistory resolve_history(const Scene& scene, const TimeHistory& history) {
  if (history.kind != TimeHistory::Kind::scaled) return {&history, 1.0};
  const std::vector<ResolvedHistory> all = resolve_loads(scene);
  const Load* src = find_load(scene, history.source);
  if (!src) throw ModelError("load history refers to unknown load '" + history.source + "'");
  const ResolvedHistory& r = all[static_cast<std::size_t>(src - scene.loads.data())];
  return {r.history, history.factor * r.factor};
}

std::string direction_name(Direction d) {
  switch (d) {
    case Direction::n1: return "n1";
    case Direction::n2: return "n2";
    case Direction::a1: return "a1";
    case Direction::a2: return "a2";
  }
  return "?";
}

std::optional<Direction> parse_direction(const std::string& name) {
  for (Direction d : {Direction::n1, Direction::n2, Direction::a1, Direction::a2})
    if (name == direction_name(d)) return d;
  return std::nullopt;
}

double history_value(const TimeHistory& history, double t) { return history_value(nullptr, history, t); }

double load_value(const Scene& scene, const Load& load, double t) {
  return history_value(&scene, load.history, t);
}

std::vector<double> load_breakpoints(const Scene& scene, double t_end) {
  std::vector<double> all;
  // A scaled load's source is a load of the scene too: its breakpoints are added as its own.
  for (const auto& l : scene.loads) add_breakpoints(l.history, all);
  // A prescribed motion's drive is smooth only between its history's breakpoints too.
  if (scene.motion.kind == Motion::Kind::prescribed) add_breakpoints(scene.motion.history, all);
  std::vector<double> out;
  for (double b : all)
    if (std::isfinite(b) && b > 0 && b < t_end) out.push_back(b);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

const char* to_string(StaticShape::Kind kind) {
  return kind == StaticShape::Kind::moment ? "moment" : "force";
}

std::vector<StaticShape> static_shapes(const Scene& scene) {
  std::vector<StaticShape> out;
  for (const StaticShape::Kind kind : {StaticShape::Kind::moment, StaticShape::Kind::force})
    for (const Load& l : scene.loads) {
      const bool wanted = kind == StaticShape::Kind::moment
                              ? l.kind == Load::Kind::torque
                              : l.kind == Load::Kind::force && l.direction != Direction::a1;
      if (!wanted || l.on_hub || !(l.location > 0)) continue;
      // One point of each kind in a modal set (validate_scene): the first load names it.
      out.push_back({kind, l.location, l.name});
      break;
    }
  return out;
}

}  // namespace flexkane
