#include "flexkane/scene_io.hpp"

#include "flexkane/motion.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace flexkane {

namespace {
std::string scene_message(const std::string& file, int line, const std::string& key, const std::string& what) {
  std::ostringstream o;
  o << file;
  if (line > 0) o << ":" << line;
  o << ": ";
  if (!key.empty()) o << key << ": ";
  o << what;
  return o.str();
}
}  // namespace

SceneError::SceneError(const std::string& f, int l, const std::string& k, const std::string& what)
    : std::runtime_error(scene_message(f, l, k, what)), file(f), key(k), line(l) {}

namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& what) const {
    const int line = n ? static_cast<int>(n->source().begin.line) : 0;
    throw SceneError(file_, line, key, what);
  }

  // Rejects keys outside `allowed` (names the first unknown one).
  void only(const toml::table& t, const std::string& prefix, const std::set<std::string>& allowed) const {
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(&v, prefix + key, "unknown key; expected one of: " + list);
      }
    }
  }

  const toml::table* table(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, prefix + name, "expected a table");
    return n->as_table();
  }

  std::optional<double> number(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (n->is_integer()) return static_cast<double>(n->as_integer()->get());
    if (n->is_floating_point()) return n->as_floating_point()->get();
    fail(n, prefix + name, "expected a number");
  }
  double number_or(const toml::table& t, const std::string& name, const std::string& prefix, double dflt) const {
    return number(t, name, prefix).value_or(dflt);
  }
  double required_number(const toml::table& t, const std::string& name, const std::string& prefix,
                         const std::string& what) const {
    auto v = number(t, name, prefix);
    if (!v) fail(&t, prefix + name, "missing; expected " + what);
    return *v;
  }
  std::optional<long> integer(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(n, prefix + name, "expected an integer");
    return static_cast<long>(n->as_integer()->get());
  }
  std::optional<std::string> string(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(n, prefix + name, "expected a string");
    return n->as_string()->get();
  }
  std::optional<bool> boolean(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(n, prefix + name, "expected true or false");
    return n->as_boolean()->get();
  }
  std::vector<double> numbers(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) fail(&t, prefix + name, "missing; expected an array of numbers");
    if (!n->is_array()) fail(n, prefix + name, "expected an array of numbers");
    std::vector<double> out;
    for (const auto& e : *n->as_array()) {
      if (e.is_integer()) out.push_back(static_cast<double>(e.as_integer()->get()));
      else if (e.is_floating_point()) out.push_back(e.as_floating_point()->get());
      else fail(&e, prefix + name, "expected an array of numbers");
    }
    return out;
  }
  int line(const toml::node* n) const { return n ? static_cast<int>(n->source().begin.line) : 0; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

Direction parse_direction(const Reader& r, const toml::table& t, const std::string& key, const std::string& v) {
  if (const auto d = flexkane::parse_direction(v)) return *d;
  r.fail(t.get("direction"), key, "'" + v + "' is not a direction; expected n1, n2, a1 or a2");
}

void positive(const Reader& r, const toml::table& t, const std::string& name, const std::string& prefix, double v,
              const std::string& what) {
  if (!(v > 0) || !std::isfinite(v)) {
    std::ostringstream o;
    o << "expected a positive " << what << "; got " << v;
    r.fail(t.get(name) ? t.get(name) : &t, prefix + name, o.str());
  }
}

constexpr const char* kHistoryKinds = "cosine-pulse, smooth-trapezoid, spin-up, constant, table or scaled";

// A time history's keys in table t (prefix p names it in messages): `history` selects the kind,
// whose own keys join `keys`, the ones the table may hold besides; unit names the values' unit.
void read_history(const Reader& r, const toml::table& t, const std::string& p, const std::string& history,
                  std::set<std::string> keys, const std::string& unit, TimeHistory& h) {
  if (history == "cosine-pulse") {
    keys.insert({"max", "duration"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::cosine_pulse;
    h.amplitude = r.required_number(t, "max", p, "the maximum (" + unit + ")");
    h.t_final = r.required_number(t, "duration", p, "the duration t_f (s)");
    positive(r, t, "duration", p, h.t_final, "duration (s)");
  } else if (history == "smooth-trapezoid") {
    keys.insert({"max", "rise", "duration"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::smooth_trapezoid;
    h.amplitude = r.required_number(t, "max", p, "the maximum (" + unit + ")");
    h.t_rise = r.required_number(t, "rise", p, "the rise time t_r (s)");
    h.t_final = r.required_number(t, "duration", p, "the duration t_f (s)");
    positive(r, t, "rise", p, h.t_rise, "rise time (s)");
    if (!(h.t_final >= 2 * h.t_rise))
      r.fail(t.get("duration"), p + "duration", "expected a duration of at least twice the rise time");
  } else if (history == "constant") {
    keys.insert({"value", "start", "end"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::constant;
    h.amplitude = r.required_number(t, "value", p, "the value (" + unit + ")");
    h.t_start = r.number_or(t, "start", p, 0.0);
    h.t_end = r.number_or(t, "end", p, std::numeric_limits<double>::infinity());
    if (!(h.t_end > h.t_start)) r.fail(t.get("end"), p + "end", "expected end > start");
  } else if (history == "table") {
    keys.insert({"times", "values"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::tabulated;
    h.times = r.numbers(t, "times", p);
    h.values = r.numbers(t, "values", p);
    if (h.times.size() != h.values.size() || h.times.size() < 2)
      r.fail(t.get("values"), p + "values", "expected as many values as times, at least two");
    for (std::size_t i = 1; i < h.times.size(); ++i)
      if (!(h.times[i] > h.times[i - 1])) r.fail(t.get("times"), p + "times", "expected strictly increasing times");
  } else if (history == "spin-up") {
    keys.insert({"final", "duration"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::spin_up;
    h.amplitude = r.required_number(t, "final", p, "the final value (" + unit + ", reached at the end of the spin-up)");
    h.t_rise = r.required_number(t, "duration", p, "the spin-up time T_s (s)");
    positive(r, t, "duration", p, h.t_rise, "spin-up time (s)");
  } else if (history == "scaled") {
    keys.insert({"of", "factor"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::scaled;
    const auto of = r.string(t, "of", p);
    if (!of) r.fail(&t, p + "of", "missing; expected the name of the load this one scales");
    h.source = *of;
    h.factor = r.required_number(t, "factor", p, "the scale factor");
  } else {
    r.fail(t.get("history"), p + "history", "'" + history + "'; expected " + kHistoryKinds);
  }
}

// Source lines of keys, kept so validate_scene can point at them.
void remember(const Reader& r, const toml::table& t, const std::string& prefix, Scene& s) {
  for (const auto& [k, v] : t) s.key_lines[prefix + std::string(k.str())] = r.line(&v);
}

Scene read(const toml::table& root, const std::string& file) {
  Reader r(file);
  Scene s;
  s.file = file;
  r.only(root, "", {"title", "beam", "model", "loads", "initial", "motion", "integrator", "output", "fe"});
  s.title = r.string(root, "title", "").value_or("");

  // [beam]
  const toml::table* beam = r.table(root, "beam", "");
  if (!beam) r.fail(&root, "beam", "missing table; expected [beam] with rho, L and E, S, I (or EA, EI, or alpha)");
  {
    const std::string p = "beam.";
    r.only(*beam, p, {"rho", "E", "S", "I", "L", "EA", "EI", "alpha"});
    remember(r, *beam, p, s);
    s.beam.rho = r.required_number(*beam, "rho", p, "the mass per unit length rho (kg/m)");
    s.beam.L = r.required_number(*beam, "L", p, "the length L (m)");
    positive(r, *beam, "rho", p, s.beam.rho, "mass per unit length (kg/m)");
    positive(r, *beam, "L", p, s.beam.L, "length (m)");
    const auto E = r.number(*beam, "E", p), S = r.number(*beam, "S", p), I = r.number(*beam, "I", p);
    const auto EA = r.number(*beam, "EA", p), EI = r.number(*beam, "EI", p), alpha = r.number(*beam, "alpha", p);
    if (E || S || I) {
      if (!E || !S || !I) r.fail(beam, p + (!E ? "E" : !S ? "S" : "I"), "missing; E, S and I go together (Pa, m^2, m^4)");
      if (EA || EI || alpha) r.fail(beam, p + "EA", "give E, S, I or EA, EI (or alpha with EI), not both");
      positive(r, *beam, "E", p, *E, "Young's modulus (Pa)");
      positive(r, *beam, "S", p, *S, "cross-sectional area (m^2)");
      positive(r, *beam, "I", p, *I, "area moment of inertia (m^4)");
      s.beam.EA = *E * *S;
      s.beam.EI = *E * *I;
      s.beam.I_over_S = *I / *S;
    } else {
      if (!EI) r.fail(beam, p + "EI", "missing; expected E, S, I, or EI (N m^2) with EA (N) or alpha");
      positive(r, *beam, "EI", p, *EI, "bending stiffness (N m^2)");
      s.beam.EI = *EI;
      if (EA && alpha) r.fail(beam, p + "alpha", "give EA or alpha, not both");
      if (EA) {
        positive(r, *beam, "EA", p, *EA, "axial stiffness (N)");
        s.beam.EA = *EA;
      } else if (alpha) {
        positive(r, *beam, "alpha", p, *alpha, "slenderness alpha = sqrt(S L^2 / I)");
        s.beam.EA = *alpha * *alpha * *EI / (s.beam.L * s.beam.L);  // Eq. 54
      } else {
        r.fail(beam, p + "EA", "missing; expected EA (N) or alpha");
      }
      s.beam.I_over_S = s.beam.EI / s.beam.EA;
    }
  }

  // [model]
  if (const toml::table* m = r.table(root, "model", "")) {
    const std::string p = "model.";
    r.only(*m, p, {"method", "stretch", "bending", "stretch_treatment"});
    remember(r, *m, p, s);
    s.method = r.string(*m, "method", p).value_or(s.method);
    s.stretch = static_cast<int>(r.integer(*m, "stretch", p).value_or(s.stretch));
    s.bending = static_cast<int>(r.integer(*m, "bending", p).value_or(s.bending));
    s.stretch_treatment = r.string(*m, "stretch_treatment", p).value_or(s.stretch_treatment);
  }

  // [loads.NAME]
  if (const toml::table* loads = r.table(root, "loads", "")) {
    for (const auto& [k, v] : *loads) {
      const std::string name(k.str());
      const std::string p = "loads." + name + ".";
      if (!v.is_table()) r.fail(&v, "loads." + name, "expected a table [loads." + name + "]");
      const toml::table& t = *v.as_table();
      remember(r, t, p, s);
      Load l;
      l.name = name;
      const auto type = r.string(t, "type", p);
      if (!type) r.fail(&t, p + "type", "missing; expected \"torque\" or \"force\"");
      if (*type == "torque") l.kind = Load::Kind::torque;
      else if (*type == "force") l.kind = Load::Kind::force;
      else r.fail(t.get("type"), p + "type", "'" + *type + "'; expected \"torque\" or \"force\"");
      const auto history = r.string(t, "history", p);
      if (!history) r.fail(&t, p + "history", std::string("missing; expected ") + kHistoryKinds);
      std::set<std::string> keys{"type", "at", "at_ratio", "history"};
      if (l.kind == Load::Kind::force) keys.insert("direction");
      read_history(r, t, p, *history, keys, "N m or N", l.history);
      const auto at = r.number(t, "at", p), ratio = r.number(t, "at_ratio", p);
      if (at && ratio) r.fail(t.get("at_ratio"), p + "at_ratio", "give at (m) or at_ratio (d/L), not both");
      if (!at && !ratio) r.fail(&t, p + "at", "missing; expected the location (m from the left end) or at_ratio");
      l.location = at ? *at : *ratio * s.beam.L;
      if (l.kind == Load::Kind::force) {
        const auto dir = r.string(t, "direction", p);
        if (!dir) r.fail(&t, p + "direction", "missing; expected n1, n2, a1 or a2");
        l.direction = parse_direction(r, t, p + "direction", *dir);
      }
      s.loads.push_back(l);
    }
    for (const Load& l : s.loads)
      if (l.history.kind == TimeHistory::Kind::scaled) {
        bool found = false;
        for (const Load& o : s.loads) found = found || (o.name == l.history.source && o.name != l.name);
        if (!found) {
          const toml::node* n = loads->get(l.name)->as_table()->get("of");
          r.fail(n, "loads." + l.name + ".of", "'" + l.history.source + "' is not another load of this scene");
        }
      }
  }

  // [initial]
  if (const toml::table* t = r.table(root, "initial", "")) {
    const std::string p = "initial.";
    r.only(*t, p, {"x", "y", "theta", "theta_deg", "vx", "vy", "omega"});
    remember(r, *t, p, s);
    s.initial.x = r.number_or(*t, "x", p, 0);
    s.initial.y = r.number_or(*t, "y", p, 0);
    const auto th = r.number(*t, "theta", p), thd = r.number(*t, "theta_deg", p);
    if (th && thd) r.fail(t->get("theta_deg"), p + "theta_deg", "give theta (rad) or theta_deg, not both");
    s.initial.theta = th ? *th : thd ? *thd * M_PI / 180 : 0.0;
    s.initial.vx = r.number_or(*t, "vx", p, 0);
    s.initial.vy = r.number_or(*t, "vy", p, 0);
    s.initial.omega = r.number_or(*t, "omega", p, 0);
  }

  // [motion]: free (default) or prescribed, with an angular-velocity or angle history
  if (const toml::table* t = r.table(root, "motion", "")) {
    const std::string p = "motion.";
    remember(r, *t, p, s);
    const auto type = r.string(*t, "type", p);
    if (!type) r.fail(t, p + "type", "missing; expected \"free\" or \"prescribed\"");
    if (*type == "free") {
      r.only(*t, p, {"type"});
    } else if (*type == "prescribed") {
      r.only(*t, p, {"type", "hub_radius", "angular_velocity", "angle"});
      Motion& m = s.motion;
      m.kind = Motion::Kind::prescribed;
      m.hub_radius = r.number_or(*t, "hub_radius", p, 0.0);
      const toml::table* w = r.table(*t, "angular_velocity", p);
      const toml::table* a = r.table(*t, "angle", p);
      if (w && a) r.fail(t->get("angle"), p + "angle", "give angular_velocity or angle, not both");
      if (!w && !a)
        r.fail(t, p + "angular_velocity",
               "missing; a prescribed motion needs [motion.angular_velocity] (rad/s) or [motion.angle] (rad)");
      m.given = w ? Motion::Given::angular_velocity : Motion::Given::angle;
      const toml::table& h = w ? *w : *a;
      const std::string hp = p + (w ? "angular_velocity." : "angle.");
      remember(r, h, hp, s);
      const auto history = r.string(h, "history", hp);
      if (!history) r.fail(&h, hp + "history", std::string("missing; expected ") + kHistoryKinds);
      read_history(r, h, hp, *history, {"history"}, w ? "rad/s" : "rad", m.history);
    } else {
      r.fail(t->get("type"), p + "type", "'" + *type + "'; expected \"free\" or \"prescribed\"");
    }
  }

  // [integrator]
  if (const toml::table* t = r.table(root, "integrator", "")) {
    const std::string p = "integrator.";
    r.only(*t, p, {"stepper", "rtol", "atol", "first_step", "step_floor", "step_budget", "mass_solve", "rcond_floor"});
    remember(r, *t, p, s);
    Integrator& i = s.integrator;
    i.stepper = r.string(*t, "stepper", p).value_or(i.stepper);
    i.rtol = r.number_or(*t, "rtol", p, i.rtol);
    i.atol = r.number_or(*t, "atol", p, i.atol);
    i.first_step = r.number_or(*t, "first_step", p, i.first_step);
    i.step_floor = r.number_or(*t, "step_floor", p, i.step_floor);
    i.step_budget = r.integer(*t, "step_budget", p).value_or(i.step_budget);
    i.mass_solve = r.string(*t, "mass_solve", p).value_or(i.mass_solve);
    i.rcond_floor = r.number_or(*t, "rcond_floor", p, i.rcond_floor);
  }

  // [output]
  if (const toml::table* t = r.table(root, "output", "")) {
    const std::string p = "output.";
    r.only(*t, p, {"t_end", "interval"});
    remember(r, *t, p, s);
    s.output.t_end = r.number_or(*t, "t_end", p, s.output.t_end);
    s.output.interval = r.number_or(*t, "interval", p, s.output.interval);
  }

  // [fe]
  if (const toml::table* t = r.table(root, "fe", "")) {
    const std::string p = "fe.";
    r.only(*t, p, {"scheme", "elements", "rho_infinity", "time_step", "adaptive", "newton_tol", "newton_max_iterations",
                   "shear_factor", "poisson"});
    remember(r, *t, p, s);
    FeSettings& f = s.fe;
    f.scheme = r.string(*t, "scheme", p).value_or(f.scheme);
    f.elements = static_cast<int>(r.integer(*t, "elements", p).value_or(f.elements));
    f.rho_infinity = r.number_or(*t, "rho_infinity", p, f.rho_infinity);
    f.time_step = r.number_or(*t, "time_step", p, f.time_step);
    f.adaptive = r.boolean(*t, "adaptive", p).value_or(f.adaptive);
    f.newton_tol = r.number_or(*t, "newton_tol", p, f.newton_tol);
    f.newton_max_iterations = static_cast<int>(r.integer(*t, "newton_max_iterations", p).value_or(f.newton_max_iterations));
    f.shear_factor = r.number_or(*t, "shear_factor", p, f.shear_factor);
    f.poisson = r.number_or(*t, "poisson", p, f.poisson);
  }
  return s;
}

}  // namespace

void validate_scene(const Scene& s) {
  auto line = [&](const std::string& key) {
    auto it = s.key_lines.find(key);
    return it == s.key_lines.end() ? 0 : it->second;
  };
  auto bad = [&](const std::string& key, const std::string& what) { throw SceneError(s.file, line(key), key, what); };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (s.method != "present" && s.method != "present-sym" && s.method != "classical" && s.method != "consistent" &&
      s.method != "nonlinear" && s.method != "fe")
    bad("model.method", "'" + s.method + "'; expected present, present-sym, classical, consistent, nonlinear or fe");
  if (s.stretch_treatment != "dynamic" && s.stretch_treatment != "quasi-static")
    bad("model.stretch_treatment", "'" + s.stretch_treatment + "'; expected dynamic or quasi-static");
  if (s.stretch_treatment == "quasi-static" && s.stretch == 0)
    bad("model.stretch_treatment", "quasi-static needs at least one stretch mode (model.stretch = 0)");
  if (s.stretch < 0 || s.stretch > 40) bad("model.stretch", "expected 0..40 stretch modes; got " + std::to_string(s.stretch));
  if (s.bending < 1 || s.bending > 40) bad("model.bending", "expected 1..40 bending modes; got " + std::to_string(s.bending));
  for (const Load& l : s.loads) {
    const std::string key = "loads." + l.name + (line("loads." + l.name + ".at") ? ".at" : ".at_ratio");
    if (!(l.location >= 0 && l.location <= s.beam.L))
      bad(key, "expected a location on the beam, in [0, L] = [0, " + num(s.beam.L) + "] m; got " + num(l.location));
  }
  const Integrator& i = s.integrator;
  if (!(i.rtol > 0)) bad("integrator.rtol", "expected a positive relative tolerance; got " + num(i.rtol));
  if (!(i.atol >= 0)) bad("integrator.atol", "expected a non-negative absolute tolerance; got " + num(i.atol));
  if (!(i.first_step > 0)) bad("integrator.first_step", "expected a positive first step (s); got " + num(i.first_step));
  if (!(i.step_floor > 0)) bad("integrator.step_floor", "expected a positive step floor (s); got " + num(i.step_floor));
  if (i.step_budget < 1) bad("integrator.step_budget", "expected a positive number of steps");
  const std::set<std::string> steppers{"auto", "rkf45", "rkck", "rk8pd", "rk4imp", "msbdf", "bsimp"};
  if (!steppers.count(i.stepper))
    bad("integrator.stepper", "'" + i.stepper + "'; expected auto, rkf45, rkck, rk8pd, rk4imp, msbdf or bsimp");
  const std::set<std::string> solves{"auto", "structured", "lu", "cholesky"};
  if (!solves.count(i.mass_solve)) bad("integrator.mass_solve", "'" + i.mass_solve + "'; expected auto, structured, lu or cholesky");
  if (!(i.rcond_floor >= 0 && i.rcond_floor < 1)) bad("integrator.rcond_floor", "expected a number in [0, 1)");
  if (!(s.output.t_end > 0)) bad("output.t_end", "expected a positive end time (s); got " + num(s.output.t_end));
  if (!(s.output.interval > 0)) bad("output.interval", "expected a positive sampling interval (s); got " + num(s.output.interval));
  if (s.fe.scheme != "generalized-alpha" && s.fe.scheme != "energy-momentum")
    bad("fe.scheme", "'" + s.fe.scheme + "'; expected generalized-alpha or energy-momentum");
  if (s.fe.elements < 1) bad("fe.elements", "expected at least one element; got " + std::to_string(s.fe.elements));
  if (!(s.fe.time_step > 0)) bad("fe.time_step", "expected a positive time step (s)");
  if (!(s.fe.rho_infinity >= 0 && s.fe.rho_infinity <= 1)) bad("fe.rho_infinity", "expected a spectral radius in [0, 1]");
  if (const MotionProblem p = check_motion(s); !p.key.empty()) bad(p.key, p.what);
}

Scene parse_scene(const std::string& text, const std::string& name) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw SceneError(name, static_cast<int>(e.source().begin.line), "", std::string("not valid TOML: ") + std::string(e.description()));
  }
  Scene s = read(root, name);
  validate_scene(s);
  return s;
}

Scene load_scene(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(path, 0, "", "cannot read the scene file");
  std::ostringstream o;
  o << f.rdbuf();
  return parse_scene(o.str(), path);
}

}  // namespace flexkane
