#include "flexkane/scene_io.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <unordered_map>

#include "flexkane/format.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/motion.hpp"

namespace flexkane {

namespace {
std::string scene_message(const std::string& file, int line, const std::string& key, const std::string& what) {
  std::ostringstream o;
  if (!file.empty()) {
    o << file;
    if (line > 0) o << ":" << line;
    o << ": ";
  }
  if (!key.empty()) o << key << ": ";
  o << what;
  return o.str();
}
}  // namespace

InputError::InputError(const std::string& o, int l, const std::string& k, const std::string& what)
    : std::runtime_error(scene_message(o, l, k, what)), origin(o), key(k), line(l), what_expected(what) {}

SceneError::SceneError(const std::string& f, int l, const std::string& k, const std::string& what)
    : InputError(f, l, k, what), file(f) {}

namespace {

// No value of a scene is larger in magnitude (SI units): beyond it a beam's products lose every
// digit of its deformation, and a time or a count that large is a typo, not a run.
constexpr double kLargest = 1e15;

// A value as it was given: six digits when they read back as it, else as many as do (so that
// rho_infinity = 1.0000001 is not echoed as "got 1", the bound it broke).
std::string num(double v) {
  for (int digits = 6; digits < 17; ++digits)
    if (std::string t = format_g(v, digits); std::strtod(t.c_str(), nullptr) == v) return t;
  return format_g(v, 17);
}
// A count as its digits (100000001, not 1e+08) up to 2^53, beyond as num.
std::string exact(double v) {
  if (!(std::abs(v) < 9007199254740992.0)) return num(v);
  return format_fixed(v, 0);
}

class Reader {
 public:
  Reader(std::string file, const std::map<std::string, std::string>& origins,
         const std::string* text = nullptr)
      : file_(std::move(file)), origins_(origins), text_(text) {}

  // A key set by a flag is blamed on the flag, not on a line of the file.
  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& what) const {
    if (const auto it = origins_.find(key); it != origins_.end()) throw SceneError(it->second, 0, "", what);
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

  // The number as written in the file (the text from the node's position), for a float read as 0.
  std::string token(const toml::node& n) const {
    if (!text_ || n.source().begin.line == 0 || n.source().begin.column == 0) return "";  // a flag's value
    std::size_t at = 0;
    for (auto line = n.source().begin.line; line > 1 && at != std::string::npos; --line) {
      at = text_->find('\n', at);
      if (at != std::string::npos) ++at;
    }
    if (at == std::string::npos) return "";
    at += n.source().begin.column - 1;
    std::size_t end = at;
    while (end < text_->size() && std::strchr("0123456789eE+-._", (*text_)[end]) && (*text_)[end] != '\0')
      ++end;
    return at < text_->size() ? text_->substr(at, end - at) : "";
  }
  // A float whose digits are not all zero, read as 0: below double's range (1e-400).
  bool underflowed(const toml::node& n) const {
    const std::string t = token(n);
    for (char c : t) {
      if (c == 'e' || c == 'E') break;
      if (c >= '1' && c <= '9') return true;
    }
    return false;
  }

  const toml::table* table(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, prefix + name, "expected a table");
    return n->as_table();
  }

  // A finite number of magnitude <= kLargest (an integer is a number too); infinity only where
  // allowed (an open end).
  double checked_number(const toml::node& n, const std::string& key, bool allow_infinity = false) const {
    double v = 0;
    if (n.is_integer()) v = static_cast<double>(n.as_integer()->get());
    else if (n.is_floating_point()) v = n.as_floating_point()->get();
    else fail(&n, key, "expected a number");
    if (std::isnan(v)) fail(&n, key, "expected a number; got nan");
    if (v == 0 && n.is_floating_point() && underflowed(n))
      fail(&n, key,
           "expected a number of magnitude at least " + format_g(DBL_MIN) + " (or 0); got " + token(n) +
               ", read as 0");
    if (std::isinf(v) && !(allow_infinity && v > 0)) fail(&n, key, "expected a finite number; got " + num(v));
    if (std::isfinite(v) && std::abs(v) > kLargest)
      fail(&n, key, "expected a number of magnitude at most " + num(kLargest) + " (SI units); got " + num(v));
    return v;
  }
  std::optional<double> number(const toml::table& t, const std::string& name, const std::string& prefix,
                               bool allow_infinity = false) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    return checked_number(*n, prefix + name, allow_infinity);
  }
  double number_or(const toml::table& t, const std::string& name, const std::string& prefix, double dflt,
                   bool allow_infinity = false) const {
    return number(t, name, prefix, allow_infinity).value_or(dflt);
  }
  double required_number(const toml::table& t, const std::string& name, const std::string& prefix,
                         const std::string& what) const {
    auto v = number(t, name, prefix);
    if (!v) fail(&t, prefix + name, "missing; expected " + what);
    return *v;
  }
  // An integer in [lo, hi], checked before it is narrowed (4294967298 is refused, not read as 2).
  std::optional<long> integer(const toml::table& t, const std::string& name, const std::string& prefix, long lo,
                              long hi, const std::string& what) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(n, prefix + name, "expected an integer (" + what + ")");
    const std::int64_t v = n->as_integer()->get();
    if (v < lo || v > hi)
      fail(n, prefix + name,
           "expected " + std::to_string(lo) + ".." + std::to_string(hi) + " " + what + "; got " + std::to_string(v));
    return static_cast<long>(v);
  }
  std::optional<std::string> string(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const toml::node* n = t.get(name);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(n, prefix + name, "expected a string");
    return n->as_string()->get();
  }
  // One of an enum's names (choices.hpp), parsed here once.
  template <class E>
  std::optional<E> choice(const toml::table& t, const std::string& name, const std::string& prefix) const {
    const auto text = string(t, name, prefix);
    if (!text) return std::nullopt;
    if (const auto v = parse_choice<E>(*text)) return v;
    fail(t.get(name), prefix + name, "'" + *text + "'; expected " + choice_list<E>());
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
      if (!e.is_integer() && !e.is_floating_point()) fail(&e, prefix + name, "expected an array of numbers");
      out.push_back(checked_number(e, prefix + name));
    }
    return out;
  }
  int line(const toml::node* n) const { return n ? static_cast<int>(n->source().begin.line) : 0; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  const std::map<std::string, std::string>& origins_;
  const std::string* text_;  // the file's text (null: a scene with no text of its own)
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

// A history's durations: positive and not shorter than a step can resolve (the default step
// floor), so that t / duration stays a number.
constexpr double kShortestDuration = 1e-12;  // s
void duration(const Reader& r, const toml::table& t, const std::string& name, const std::string& prefix, double v,
              const std::string& what) {
  positive(r, t, name, prefix, v, what);
  if (v < kShortestDuration)
    r.fail(t.get(name), prefix + name, "expected a " + what + " of at least " + num(kShortestDuration) + " s; got " + num(v));
}

constexpr const char* kHistoryKinds = "cosine-pulse, smooth-trapezoid, spin-up, constant, table or scaled";
constexpr long kMaxTablePoints = 100'000;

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
    duration(r, t, "duration", p, h.t_final, "duration (s)");
  } else if (history == "smooth-trapezoid") {
    keys.insert({"max", "rise", "duration"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::smooth_trapezoid;
    h.amplitude = r.required_number(t, "max", p, "the maximum (" + unit + ")");
    h.t_rise = r.required_number(t, "rise", p, "the rise time t_r (s)");
    h.t_final = r.required_number(t, "duration", p, "the duration t_f (s)");
    duration(r, t, "rise", p, h.t_rise, "rise time (s)");
    if (!(h.t_final >= 2 * h.t_rise))
      r.fail(t.get("duration"), p + "duration", "expected a duration of at least twice the rise time");
  } else if (history == "constant") {
    keys.insert({"value", "start", "end"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::constant;
    h.amplitude = r.required_number(t, "value", p, "the value (" + unit + ")");
    h.t_start = r.number_or(t, "start", p, 0.0);
    h.t_end = r.number_or(t, "end", p, std::numeric_limits<double>::infinity(), /*allow_infinity=*/true);
    if (!(h.t_end > h.t_start)) r.fail(t.get("end"), p + "end", "expected end > start");
  } else if (history == "table") {
    keys.insert({"times", "values"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::tabulated;
    h.times = r.numbers(t, "times", p);
    h.values = r.numbers(t, "values", p);
    if (h.times.size() != h.values.size() || h.times.size() < 2)
      r.fail(t.get("values"), p + "values", "expected as many values as times, at least two");
    if (static_cast<long>(h.times.size()) > kMaxTablePoints)
      r.fail(t.get("times"), p + "times", "expected at most " + std::to_string(kMaxTablePoints) + " points");
    for (std::size_t i = 1; i < h.times.size(); ++i)
      if (!(h.times[i] > h.times[i - 1])) r.fail(t.get("times"), p + "times", "expected strictly increasing times");
  } else if (history == "spin-up") {
    keys.insert({"final", "duration"});
    r.only(t, p, keys);
    h.kind = TimeHistory::Kind::spin_up;
    h.amplitude = r.required_number(t, "final", p, "the final value (" + unit + ", reached at the end of the spin-up)");
    h.t_rise = r.required_number(t, "duration", p, "the spin-up time T_s (s)");
    duration(r, t, "duration", p, h.t_rise, "spin-up time (s)");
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

// Scaled loads must end at a load that is not scaled: follow each chain, refuse a loop at the
// load where the walk starts, naming the chain. Linear in the loads: a walk stops at a load
// already known to end well.
void check_scaled_chains(const Reader& r, const toml::table& loads, const Scene& s) {
  const std::size_t n = s.loads.size();
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < n; ++i) index.emplace(s.loads[i].name, i);
  auto of_node = [&](std::size_t i) { return loads.get(s.loads[i].name)->as_table()->get("of"); };
  std::vector<char> state(n, 0);  // 0 not seen, 1 on the current walk, 2 ends well
  std::vector<std::size_t> path;
  for (std::size_t start = 0; start < n; ++start) {
    path.clear();
    std::size_t i = start;
    while (state[i] == 0 && s.loads[i].history.kind == TimeHistory::Kind::scaled) {
      state[i] = 1;
      path.push_back(i);
      const Load& l = s.loads[i];
      const auto it = index.find(l.history.source);
      if (it == index.end() || it->second == i)
        r.fail(of_node(i), "loads." + l.name + ".of", "'" + l.history.source + "' is not another load of this scene");
      i = it->second;
    }
    if (state[i] == 1) {
      path.push_back(i);
      std::string chain;  // a long loop by its ends
      for (std::size_t k = 0; k < path.size(); ++k) {
        if (path.size() > 8 && k == 4) {
          chain += " -> ... " + std::to_string(path.size() - 7) + " more ...";
          k = path.size() - 4;
          continue;
        }
        chain += (k ? " -> " : "") + s.loads[path[k]].name;
      }
      r.fail(of_node(start), "loads." + s.loads[start].name + ".of",
             "the scaled loads form a loop (" + chain +
                 "); expected a chain that ends at a load that is not scaled");
    }
    state[i] = 2;
    for (const std::size_t k : path) state[k] = 2;
  }
}

// A beam property that may vary along the beam (issue 27, tapered beams): a number, or a table
// { s = [...], value = [...] } (linear between the points; s strictly increasing in [0, L], at least
// two points, as many values, every value positive and finite). Returns the value at s = 0 and
// fills `profile`; a table of one value throughout is that number (the uniform case, to the bit).
std::optional<double> beam_property(const Reader& r, const toml::table& beam, const std::string& name, double L,
                                    const std::string& what, Profile& profile) {
  const std::string key = "beam." + name;
  const toml::node* n = beam.get(name);
  if (!n) return std::nullopt;
  if (!n->is_table()) {
    if (!n->is_integer() && !n->is_floating_point())
      r.fail(n, key, "expected a number or a table { s = [...], value = [...] } (the " + what + " along the beam)");
    return r.checked_number(*n, key);
  }
  const toml::table& t = *n->as_table();
  const std::string p = key + ".";
  r.only(t, p, {"s", "value"});
  Profile f;
  f.s = r.numbers(t, "s", p);
  f.value = r.numbers(t, "value", p);
  const toml::node* at_s = t.get("s");
  const toml::node* at_value = t.get("value");
  if (f.s.size() < 2)
    r.fail(at_s, p + "s", "expected at least two points along the beam; got " + std::to_string(f.s.size()));
  if (static_cast<long>(f.s.size()) > kMaxTablePoints)
    r.fail(at_s, p + "s", "expected at most " + std::to_string(kMaxTablePoints) + " points");
  if (f.value.size() != f.s.size())
    r.fail(at_value, p + "value", "expected as many values as points s (" + std::to_string(f.s.size()) + "); got " +
                                      std::to_string(f.value.size()));
  for (std::size_t i = 0; i < f.s.size(); ++i) {
    const toml::node* e = at_s->as_array()->get(i);
    if (!(f.s[i] >= 0 && f.s[i] <= L))
      r.fail(e, p + "s", "expected points on the beam, in [0, L] = [0, " + num(L) + "] m; got " + num(f.s[i]));
    if (i > 0 && !(f.s[i] > f.s[i - 1]))
      r.fail(e, p + "s", "expected strictly increasing points; got " + num(f.s[i]) + " after " + num(f.s[i - 1]));
  }
  for (std::size_t i = 0; i < f.value.size(); ++i)
    if (!(f.value[i] > 0))
      r.fail(at_value->as_array()->get(i), p + "value",
             "expected a positive " + what + " at every point; got " + num(f.value[i]) + " at s = " + num(f.s[i]) + " m");
  const bool uniform = std::all_of(f.value.begin(), f.value.end(), [&](double v) { return v == f.value.front(); });
  if (!uniform) profile = f;
  return f.at(0.0, f.value.front());
}

// [beam]: the density, length and stiffnesses (E, S, I; or EA, EI; or alpha with EI); rho, E, S
// and I may be tables along the beam (beam_property).
void read_beam(const Reader& r, const toml::table& beam, Scene& s) {
  const std::string p = "beam.";
  r.only(beam, p, {"rho", "E", "S", "I", "L", "EA", "EI", "alpha", "eta_EI"});
  remember(r, beam, p, s);
  for (const char* name : {"rho", "E", "S", "I"})  // a table's s and value (issue 27)
    if (const toml::node* n = beam.get(name); n && n->is_table()) remember(r, *n->as_table(), p + name + ".", s);
  if (!beam.get("rho")) r.fail(&beam, p + "rho", "missing; expected the mass per unit length rho (kg/m)");
  s.beam.L = r.required_number(beam, "L", p, "the length L (m)");
  positive(r, beam, "L", p, s.beam.L, "length (m)");
  s.beam.rho = *beam_property(r, beam, "rho", s.beam.L, "mass per unit length (kg/m)", s.beam.rho_s);
  positive(r, beam, "rho", p, s.beam.rho, "mass per unit length (kg/m)");
  const auto E = beam_property(r, beam, "E", s.beam.L, "Young's modulus (Pa)", s.beam.E_s);
  const auto S = beam_property(r, beam, "S", s.beam.L, "cross-sectional area (m^2)", s.beam.S_s);
  const auto I = beam_property(r, beam, "I", s.beam.L, "area moment of inertia (m^4)", s.beam.I_s);
  const auto EA = r.number(beam, "EA", p), EI = r.number(beam, "EI", p), alpha = r.number(beam, "alpha", p);
  if (E || S || I) {
    if (!E || !S || !I) r.fail(&beam, p + (!E ? "E" : !S ? "S" : "I"), "missing; E, S and I go together (Pa, m^2, m^4)");
    if (EA || EI || alpha) r.fail(&beam, p + "EA", "give E, S, I or EA, EI (or alpha with EI), not both");
    positive(r, beam, "E", p, *E, "Young's modulus (Pa)");
    positive(r, beam, "S", p, *S, "cross-sectional area (m^2)");
    positive(r, beam, "I", p, *I, "area moment of inertia (m^4)");
    s.beam.EA = *E * *S;
    s.beam.EI = *E * *I;
    s.beam.I_over_S = *I / *S;
    s.beam.E = *E, s.beam.S = *S, s.beam.I = *I;
    // A tapered beam's products at every point of its tables (the ends of its linear pieces
    // bound them) must be in range too.
    for (double x : {0.0, s.beam.L}) {
      if (!(std::isfinite(s.beam.EA_at(x)) && s.beam.EA_at(x) >= DBL_MIN)) s.beam.EA = s.beam.EA_at(x);
      if (!(std::isfinite(s.beam.EI_at(x)) && s.beam.EI_at(x) >= DBL_MIN)) s.beam.EI = s.beam.EI_at(x);
    }
    for (const Profile* f : {&s.beam.E_s, &s.beam.S_s, &s.beam.I_s})
      for (double x : f->s) {
        if (!(std::isfinite(s.beam.EA_at(x)) && s.beam.EA_at(x) >= DBL_MIN)) s.beam.EA = s.beam.EA_at(x);
        if (!(std::isfinite(s.beam.EI_at(x)) && s.beam.EI_at(x) >= DBL_MIN)) s.beam.EI = s.beam.EI_at(x);
      }
    // The products must be numbers a run can use (E*I neither overflows nor underflows).
    if (!(std::isfinite(s.beam.EA) && s.beam.EA >= DBL_MIN))
      r.fail(beam.get("S"), p + "S",
             "E*S = " + format_g(s.beam.EA) + " N is out of range; expected E and S in SI units");
    if (!(std::isfinite(s.beam.EI) && s.beam.EI >= DBL_MIN))
      r.fail(beam.get("I"), p + "I",
             "E*I = " + format_g(s.beam.EI) + " N m^2 is out of range; expected E and I in SI units");
  } else {
    if (!EI) r.fail(&beam, p + "EI", "missing; expected E, S, I, or EI (N m^2) with EA (N) or alpha");
    positive(r, beam, "EI", p, *EI, "bending stiffness (N m^2)");
    s.beam.EI = *EI;
    if (EA && alpha) r.fail(&beam, p + "alpha", "give EA or alpha, not both");
    if (EA) {
      positive(r, beam, "EA", p, *EA, "axial stiffness (N)");
      s.beam.EA = *EA;
    } else if (alpha) {
      positive(r, beam, "alpha", p, *alpha, "slenderness alpha = sqrt(S L^2 / I)");
      s.beam.EA = *alpha * *alpha * *EI / (s.beam.L * s.beam.L);  // Eq. 54
      if (!(std::isfinite(s.beam.EA) && s.beam.EA >= DBL_MIN))
        r.fail(beam.get("alpha"), p + "alpha",
               "alpha^2 EI / L^2 = " + format_g(s.beam.EA) + " N is out of range");
    } else {
      r.fail(&beam, p + "EA", "missing; expected EA (N) or alpha");
    }
    s.beam.I_over_S = s.beam.EI / s.beam.EA;
  }
}

// [model]: the method, the mode counts, the stretch treatment, the mode family and a kernel set of its own.
void read_model(const Reader& r, const toml::table& m, Scene& s) {
  const std::string p = "model.";
  r.only(m, p, {"method", "stretch", "bending", "stretch_treatment", "mode_family", "kernel"});
  remember(r, m, p, s);
  s.method = r.choice<Method>(m, "method", p).value_or(s.method);
  s.stretch = static_cast<int>(r.integer(m, "stretch", p, 0, kMaxModes, "stretch modes").value_or(s.stretch));
  s.bending = static_cast<int>(r.integer(m, "bending", p, 1, kMaxModes, "bending modes").value_or(s.bending));
  s.stretch_treatment = r.choice<StretchTreatment>(m, "stretch_treatment", p).value_or(s.stretch_treatment);
  s.mode_family = r.choice<ModeFamilyKind>(m, "mode_family", p).value_or(s.mode_family);
  if (const auto kernel = r.string(m, "kernel", p)) {
    if (kernel->empty()) r.fail(m.get("kernel"), p + "kernel", "expected a directory written by `flexkane generate --out DIR`");
    // Relative to the scene file, so that a scene and its kernel set move together.
    const std::filesystem::path dir(*kernel);
    s.kernel_directory = dir.is_relative() && !s.file.empty()
                             ? (std::filesystem::path(s.file).parent_path() / dir).lexically_normal().string()
                             : dir.string();
    std::error_code ec;
    if (!std::filesystem::is_directory(s.kernel_directory, ec))
      r.fail(m.get("kernel"), p + "kernel",
             "expected a kernel set's directory (written by `flexkane generate --out DIR`); no directory '" +
                 s.kernel_directory + "'");
  }
}

// A distributed load's keys (issue 27): direction, the span [from, to] (default the whole beam)
// and its history in N/m; validate_systems checks the span against the beam.
void read_distributed(const Reader& r, const toml::table& t, const std::string& p, const std::string& history,
                      const Scene& s, Load& l) {
  read_history(r, t, p, history, {"type", "direction", "from", "to", "history"}, "N/m", l.history);
  const auto dir = r.string(t, "direction", p);
  if (!dir) r.fail(&t, p + "direction", "missing; expected n1, n2, a1 or a2");
  l.direction = parse_direction(r, t, p + "direction", *dir);
  l.from = r.number_or(t, "from", p, 0.0);
  l.to = r.number_or(t, "to", p, s.beam.L);
}

// [loads.NAME]: each load's type, location and time history; scaled chains checked at the end.
void read_loads(const Reader& r, const toml::table& loads, Scene& s) {
  if (loads.size() > kMaxLoads)
    r.fail(&loads, "loads", "a scene of " + std::to_string(loads.size()) + " loads; expected at most " +
                                std::to_string(kMaxLoads));
  for (const auto& [k, v] : loads) {
    const std::string name(k.str());
    const std::string p = "loads." + name + ".";
    if (!v.is_table()) r.fail(&v, "loads." + name, "expected a table [loads." + name + "]");
    const toml::table& t = *v.as_table();
    remember(r, t, p, s);
    Load l;
    l.name = name;
    const auto type = r.string(t, "type", p);
    if (!type) r.fail(&t, p + "type", "missing; expected \"torque\", \"force\" or \"distributed\"");
    if (*type == "torque") l.kind = Load::Kind::torque;
    else if (*type == "force") l.kind = Load::Kind::force;
    else if (*type == "distributed") l.kind = Load::Kind::distributed;
    else r.fail(t.get("type"), p + "type", "'" + *type + "'; expected \"torque\", \"force\" or \"distributed\"");
    const auto history = r.string(t, "history", p);
    if (!history) r.fail(&t, p + "history", std::string("missing; expected ") + kHistoryKinds);
    if (l.kind == Load::Kind::distributed) {
      read_distributed(r, t, p, *history, s, l);
      s.loads.push_back(l);
      continue;
    }
    std::set<std::string> keys{"type", "at", "at_ratio", "history", "on"};
    if (l.kind == Load::Kind::force) keys.insert("direction");
    read_history(r, t, p, *history, keys, "N m or N", l.history);
    const auto at = r.number(t, "at", p), ratio = r.number(t, "at_ratio", p);
    // on = "hub" (issue 27): the load acts on the hub, not at a point of the beam.
    if (const auto on = r.string(t, "on", p)) {
      if (*on != "hub" && *on != "beam") r.fail(t.get("on"), p + "on", "'" + *on + "'; expected \"hub\" or \"beam\"");
      l.on_hub = *on == "hub";
    }
    if (l.on_hub && (at || ratio))
      r.fail(t.get(at ? "at" : "at_ratio"), p + (at ? "at" : "at_ratio"),
             "a load on the hub acts at the hub's centre (a force) or on the hub (a torque); expected no location");
    if (at && ratio) r.fail(t.get("at_ratio"), p + "at_ratio", "give at (m) or at_ratio (d/L), not both");
    if (!at && !ratio && !l.on_hub)
      r.fail(&t, p + "at", "missing; expected the location (m from the left end) or at_ratio (or on = \"hub\")");
    if (ratio && !(*ratio >= 0 && *ratio <= 1))
      r.fail(t.get("at_ratio"), p + "at_ratio", "expected a location ratio d/L in [0, 1]; got " + num(*ratio));
    l.location = at ? *at : ratio ? *ratio * s.beam.L : 0.0;
    if (l.kind == Load::Kind::force) {
      const auto dir = r.string(t, "direction", p);
      if (!dir) r.fail(&t, p + "direction", "missing; expected n1, n2, a1 or a2");
      l.direction = parse_direction(r, t, p + "direction", *dir);
    }
    s.loads.push_back(l);
  }
  check_scaled_chains(r, loads, s);
}

// [initial]: the rigid-body state at t = 0.
void read_initial(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "initial.";
  r.only(t, p, {"x", "y", "theta", "theta_deg", "vx", "vy", "omega"});
  remember(r, t, p, s);
  s.initial.x = r.number_or(t, "x", p, 0);
  s.initial.y = r.number_or(t, "y", p, 0);
  const auto th = r.number(t, "theta", p), thd = r.number(t, "theta_deg", p);
  if (th && thd) r.fail(t.get("theta_deg"), p + "theta_deg", "give theta (rad) or theta_deg, not both");
  s.initial.theta = th ? *th : thd ? *thd * M_PI / 180 : 0.0;
  s.initial.vx = r.number_or(t, "vx", p, 0);
  s.initial.vy = r.number_or(t, "vy", p, 0);
  s.initial.omega = r.number_or(t, "omega", p, 0);
}

// [motion]: free (default) or prescribed, with an angular-velocity or angle history.
void read_motion(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "motion.";
  remember(r, t, p, s);
  const auto type = r.string(t, "type", p);
  if (!type) r.fail(&t, p + "type", "missing; expected \"free\" or \"prescribed\"");
  if (*type == "free") {
    r.only(t, p, {"type"});
  } else if (*type == "prescribed") {
    r.only(t, p, {"type", "hub_radius", "angular_velocity", "angle"});
    Motion& m = s.motion;
    m.kind = Motion::Kind::prescribed;
    m.hub_radius = r.number_or(t, "hub_radius", p, 0.0);
    const toml::table* w = r.table(t, "angular_velocity", p);
    const toml::table* a = r.table(t, "angle", p);
    if (w && a) r.fail(t.get("angle"), p + "angle", "give angular_velocity or angle, not both");
    if (!w && !a)
      r.fail(&t, p + "angular_velocity",
             "missing; a prescribed motion needs [motion.angular_velocity] (rad/s) or [motion.angle] (rad)");
    m.given = w ? Motion::Given::angular_velocity : Motion::Given::angle;
    const toml::table& h = w ? *w : *a;
    const std::string hp = p + (w ? "angular_velocity." : "angle.");
    remember(r, h, hp, s);
    const auto history = r.string(h, "history", hp);
    if (!history) r.fail(&h, hp + "history", std::string("missing; expected ") + kHistoryKinds);
    read_history(r, h, hp, *history, {"history"}, w ? "rad/s" : "rad", m.history);
  } else {
    r.fail(t.get("type"), p + "type", "'" + *type + "'; expected \"free\" or \"prescribed\"");
  }
}

// [integrator]: the stepper, its tolerances and budget, and the mass solve.
void read_integrator(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "integrator.";
  r.only(t, p, {"stepper", "rtol", "atol", "first_step", "step_floor", "step_budget", "mass_solve", "rcond_floor",
                 "step", "rho_infinity"});
  remember(r, t, p, s);
  Integrator& i = s.integrator;
  i.stepper = r.choice<Stepper>(t, "stepper", p).value_or(i.stepper);
  i.rtol = r.number_or(t, "rtol", p, i.rtol);
  i.atol = r.number_or(t, "atol", p, i.atol);
  i.first_step = r.number_or(t, "first_step", p, i.first_step);
  i.step_floor = r.number_or(t, "step_floor", p, i.step_floor);
  i.step_budget = r.integer(t, "step_budget", p, 1, kMaxStepBudget, "steps").value_or(i.step_budget);
  i.mass_solve = r.choice<MassSolve>(t, "mass_solve", p).value_or(i.mass_solve);
  i.rcond_floor = r.number_or(t, "rcond_floor", p, i.rcond_floor);
  i.step = r.number_or(t, "step", p, i.step);
  i.rho_infinity = r.number_or(t, "rho_infinity", p, i.rho_infinity) + 0.0;  // -0 is 0 (summary.json)
}

// [output]: the end time, the sampling interval and the sample bound.
void read_output(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "output.";
  r.only(t, p, {"t_end", "interval", "max_samples"});
  remember(r, t, p, s);
  s.output.t_end = r.number_or(t, "t_end", p, s.output.t_end);
  s.output.interval = r.number_or(t, "interval", p, s.output.interval);
  s.output.max_samples =
      r.integer(t, "max_samples", p, 1, kMaxSamplesLimit, "samples").value_or(s.output.max_samples);
}

// [fe]: the finite-element reference's scheme, mesh, step and Newton settings.
void read_fe(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "fe.";
  r.only(t, p, {"scheme", "elements", "rho_infinity", "time_step", "adaptive", "newton_tol", "newton_max_iterations",
                 "shear_factor", "poisson"});
  remember(r, t, p, s);
  FeSettings& f = s.fe;
  f.scheme = r.choice<FeScheme>(t, "scheme", p).value_or(f.scheme);
  f.elements = static_cast<int>(r.integer(t, "elements", p, 1, kMaxElements, "elements").value_or(f.elements));
  f.rho_infinity = r.number_or(t, "rho_infinity", p, f.rho_infinity);
  f.time_step = r.number_or(t, "time_step", p, f.time_step);
  f.adaptive = r.boolean(t, "adaptive", p).value_or(f.adaptive);
  f.newton_tol = r.number_or(t, "newton_tol", p, f.newton_tol);
  f.newton_max_iterations = static_cast<int>(
      r.integer(t, "newton_max_iterations", p, 1, kMaxNewtonIterations, "iterations").value_or(f.newton_max_iterations));
  f.shear_factor = r.number_or(t, "shear_factor", p, f.shear_factor);
  f.poisson = r.number_or(t, "poisson", p, f.poisson);
}

// A value that must not be negative (a mass, an inertia, a spring).
void non_negative(const Reader& r, const toml::table& t, const std::string& name, const std::string& prefix, double v,
                  const std::string& what) {
  if (!(v >= 0)) r.fail(t.get(name) ? t.get(name) : &t, prefix + name, "expected a non-negative " + what + "; got " + num(v));
}

// [tip]: a rigid body at s = L (issue 27).
void read_tip(const Reader& r, const toml::table& table, Scene& s) {
  const toml::table* t = &table;
  const std::string p = "tip.";
  r.only(*t, p, {"mass", "inertia", "offset"});
  remember(r, *t, p, s);
  TipBody& b = s.tip;
  b.mass = r.required_number(*t, "mass", p, "the tip body's mass (kg)");
  b.inertia = r.number_or(*t, "inertia", p, 0.0);
  b.offset = r.number_or(*t, "offset", p, 0.0);
  non_negative(r, *t, "mass", p, b.mass, "mass (kg)");
  non_negative(r, *t, "inertia", p, b.inertia, "moment of inertia about its centre (kg m^2)");
  b.present = true;
}

// [hub]: a rigid body at the left end (issue 27).
void read_hub(const Reader& r, const toml::table& table, Scene& s) {
  const toml::table* t = &table;
  const std::string p = "hub.";
  r.only(*t, p, {"mass", "inertia", "radius"});
  remember(r, *t, p, s);
  Hub& h = s.hub;
  h.mass = r.required_number(*t, "mass", p, "the hub's mass (kg)");
  h.inertia = r.required_number(*t, "inertia", p, "the hub's moment of inertia about its centre (kg m^2)");
  h.radius = r.number_or(*t, "radius", p, 0.0);
  non_negative(r, *t, "mass", p, h.mass, "mass (kg)");
  non_negative(r, *t, "inertia", p, h.inertia, "moment of inertia about its centre (kg m^2)");
  non_negative(r, *t, "radius", p, h.radius, "radius (m): the beam's root from the hub's centre");
  h.present = true;
}

// [root]: free (default) or pinned, with a torsional spring and damper (issue 27).
void read_root(const Reader& r, const toml::table& table, Scene& s) {
  const toml::table* t = &table;
  const std::string p = "root.";
  remember(r, *t, p, s);
  const std::string type = r.string(*t, "type", p).value_or("free");
  if (type == "free") {
    r.only(*t, p, {"type"});
    s.root.kind = Root::Kind::free;
    return;
  }
  if (type != "pinned") r.fail(t->get("type"), p + "type", "'" + type + "'; expected \"free\" or \"pinned\"");
  r.only(*t, p, {"type", "stiffness", "damping"});
  s.root.kind = Root::Kind::pinned;
  s.root.stiffness = r.number_or(*t, "stiffness", p, 0.0);
  s.root.damping = r.number_or(*t, "damping", p, 0.0);
  non_negative(r, *t, "stiffness", p, s.root.stiffness, "torsional stiffness (N m/rad)");
  non_negative(r, *t, "damping", p, s.root.damping, "torsional damping (N m s/rad)");
}

// Damping (issue 27, docs/damping.md): [beam] eta_EI, the Kelvin-Voigt time (s), and [damping]
// ratios, one modal damping ratio per bending mode; validate_damping checks them against the model.
void read_beam_damping(const Reader& r, const toml::table& beam, Scene& s) {
  s.damping.eta_EI = r.number_or(beam, "eta_EI", "beam.", 0.0);
  non_negative(r, beam, "eta_EI", "beam.", s.damping.eta_EI, "Kelvin-Voigt time eta_EI (s)");
}

void read_damping(const Reader& r, const toml::table& t, Scene& s) {
  const std::string p = "damping.";
  r.only(t, p, {"ratios"});
  remember(r, t, p, s);
  s.damping.ratios = r.numbers(t, "ratios", p);
  if (s.damping.ratios.empty())
    r.fail(t.get("ratios"), p + "ratios", "expected at least one damping ratio (one per bending mode, e.g. [0.01, 0.02])");
  // Their range is checked with the model in validate_damping.
}

// [gravity]: g = [gx, gy] in N (issue 27).
void read_gravity(const Reader& r, const toml::table& table, Scene& s) {
  const toml::table* t = &table;
  const std::string p = "gravity.";
  r.only(*t, p, {"g"});
  remember(r, *t, p, s);
  const std::vector<double> g = r.numbers(*t, "g", p);
  if (g.size() != 2)
    r.fail(t->get("g"), p + "g",
           "expected two components [gx, gy] (m/s^2, in the plane's frame N); got " + std::to_string(g.size()));
  s.gravity = {true, g[0], g[1]};
}

Scene read(const toml::table& root, const std::string& file,
           const std::map<std::string, std::string>& origins, const std::string* text = nullptr) {
  Reader r(file, origins, text);
  Scene s;
  s.file = file;
  s.key_origins = origins;
  r.only(root, "", {"title", "beam", "model", "loads", "initial", "motion", "integrator", "output", "fe", "tip", "root",
                    "gravity", "hub", "damping"});
  s.title = r.string(root, "title", "").value_or("");
  const toml::table* beam = r.table(root, "beam", "");
  if (!beam) r.fail(&root, "beam", "missing table; expected [beam] with rho, L and E, S, I (or EA, EI, or alpha)");
  read_beam(r, *beam, s);  // first: the loads' at_ratio needs L
  read_beam_damping(r, *beam, s);
  if (const toml::table* t = r.table(root, "model", "")) read_model(r, *t, s);
  if (const toml::table* t = r.table(root, "loads", "")) read_loads(r, *t, s);
  if (const toml::table* t = r.table(root, "initial", "")) read_initial(r, *t, s);
  if (const toml::table* t = r.table(root, "motion", "")) read_motion(r, *t, s);
  if (const toml::table* t = r.table(root, "integrator", "")) read_integrator(r, *t, s);
  if (const toml::table* t = r.table(root, "output", "")) read_output(r, *t, s);
  if (const toml::table* t = r.table(root, "fe", "")) read_fe(r, *t, s);
  if (const toml::table* t = r.table(root, "tip", "")) read_tip(r, *t, s);
  if (const toml::table* t = r.table(root, "hub", "")) read_hub(r, *t, s);
  if (const toml::table* t = r.table(root, "root", "")) read_root(r, *t, s);
  if (const toml::table* t = r.table(root, "gravity", "")) read_gravity(r, *t, s);
  if (const toml::table* t = r.table(root, "damping", "")) read_damping(r, *t, s);
  return s;
}

// Puts the overrides into the parsed file's tables (creating the tables they need), so that they
// are read by the same code as the file's own values.
void insert_overrides(toml::table& root, const std::vector<SceneOverride>& overrides,
                      std::map<std::string, std::string>& origins) {
  for (const SceneOverride& o : overrides) {
    origins[o.key] = o.origin;
    toml::table* t = &root;
    std::string rest = o.key;
    for (std::size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
      const std::string part = rest.substr(0, dot);
      toml::node* n = t->get(part);
      if (!n) n = &t->insert_or_assign(part, toml::table{}).first->second;
      if (!n->is_table()) throw SceneError(o.origin, 0, "", "the scene's " + part + " is not a table");
      t = n->as_table();
    }
    std::visit([&](const auto& v) { t->insert_or_assign(rest, v); }, o.value);
  }
}

// toml++ recurses once per level of table nesting while it parses (and caps only the nesting of
// values, at 256), so `x.x.x…x = 1` 50 000 levels deep overflows the stack inside toml::parse.
// Scanned first, without recursion: the depth of every key (the header's parts, the enclosing
// inline tables and arrays, the key's own dotted parts), overestimated where in doubt. A
// scene's keys are at most four levels deep (motion.angular_velocity.history).
constexpr int kMaxKeyDepth = 32;

struct DepthScan {
  int depth = 0, line = 0;
};

DepthScan deepest_key(const std::string& text) {
  DepthScan worst;
  std::vector<int> open;    // the depth at each open '{' or '['
  std::vector<bool> table;  // whether that bracket is an inline table (keys follow '{' and ',')
  bool key = true, header = false;
  int line = 1, header_depth = 0, parts = 1;
  auto base = [&] { return !open.empty() ? open.back() : header ? 0 : header_depth; };
  auto note = [&](int d) {
    if (d > worst.depth) worst = {d, line};
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"' || c == '\'') {  // a string (a quoted key part or a value): skipped whole
      const std::string close(text.compare(i, 3, std::string(3, c)) == 0 ? 3 : 1, c);
      std::size_t j = i + close.size();
      for (; j < text.size() && text.compare(j, close.size(), close) != 0; ++j) {
        if (text[j] == '\n') ++line;
        if (c == '"' && text[j] == '\\') ++j;  // an escape; a literal string has none
      }
      i = std::min(text.size(), j + close.size()) - 1;
      continue;
    }
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c == '\n') {
      ++line;
      if (open.empty()) key = true, header = false, parts = 1;
    } else if (key && c == '.') {
      note(base() + ++parts);
    } else if (key && c == '[' && open.empty() && !header) {
      header = true;
    } else if (key && c == ']' && header) {
      note(parts);
      header_depth = parts;
      key = false;
    } else if (key && c == '=') {
      note(base() + parts);
      key = false;
    } else if (!key && (c == '{' || c == '[')) {
      open.push_back(base() + parts);
      table.push_back(c == '{');
      note(open.back());
      if (c == '{') key = true, parts = 1;
    } else if ((c == '}' || (!key && c == ']')) && !open.empty()) {
      open.pop_back();
      table.pop_back();
      key = false;
    } else if (!key && c == ',' && !table.empty() && table.back()) {
      key = true, parts = 1;
    }
  }
  return worst;
}

// Distributed loads (issue 27): a span [from, to] on the beam, from < to; the modal methods carry
// one span (its ends are kernel properties), the field models too.
template <class Bad, class Finite>
void validate_distributed(const Scene& s, Bad&& bad, Finite&& finite) {
  const Load* first = nullptr;
  for (const Load& l : s.loads) {
    if (l.kind != Load::Kind::distributed) continue;
    const std::string p = "loads." + l.name + ".";
    finite(p + "from", l.from);
    finite(p + "to", l.to);
    if (!(l.from >= 0 && l.from <= s.beam.L))
      bad(p + "from", "expected the span's start on the beam, in [0, L] = [0, " + num(s.beam.L) + "] m; got " + num(l.from));
    if (!(l.to >= 0 && l.to <= s.beam.L))
      bad(p + "to", "expected the span's end on the beam, in [0, L] = [0, " + num(s.beam.L) + "] m; got " + num(l.to));
    if (!(l.from < l.to)) bad(p + "to", "expected from < to; got from = " + num(l.from) + " m, to = " + num(l.to) + " m");
    if (!first) first = &l;
    if (is_modal(s.method) && (l.from != first->from || l.to != first->to))
      bad(p + (l.from != first->from ? "from" : "to"),
          "distributed loads on two spans ([" + num(first->from) + ", " + num(first->to) + "] m, loads." + first->name +
              ", and [" + num(l.from) + ", " + num(l.to) + "] m): the modal methods carry one span; expected the same "
              "from and to (or method fe)");
  }
}

// Damping (issue 27, docs/damping.md): Kelvin-Voigt for every method; modal ratios for the modal
// methods only (the field models' too), at least one per bending mode (more are
// allowed: a scene keeps its ratios when --bending lowers the count).
template <class Bad, class Finite>
void validate_damping(const Scene& s, Bad&& bad, Finite&& finite) {
  const Damping& d = s.damping;
  finite("beam.eta_EI", d.eta_EI);
  if (!(d.eta_EI >= 0)) bad("beam.eta_EI", "expected a non-negative Kelvin-Voigt time eta_EI (s); got " + num(d.eta_EI));
  // Kelvin-Voigt damps mode k with zeta_k = eta omega_k / 2: refused when it overdamps even the
  // first cantilever mode (zeta_1 >= 1), as ratios of 1 or more are -- most likely a unit slip.
  const double omega1 = 1.8751040687 * 1.8751040687 / s.beam.reference_time();
  if (d.eta_EI * omega1 / 2 >= 1)
    bad("beam.eta_EI", "eta_EI = " + num(d.eta_EI) +
                           " s overdamps even the first bending mode (zeta_1 = eta_EI omega_1 / 2 = " +
                           format_g(d.eta_EI * omega1 / 2) + ", omega_1 = " + format_g(omega1) +
                           " rad/s); expected eta_EI < " + format_g(2 / omega1) + " s");
  for (std::size_t k = 0; k < d.ratios.size(); ++k)
    if (!(std::isfinite(d.ratios[k]) && d.ratios[k] >= 0 && d.ratios[k] < 1))
      bad("damping.ratios", "ratio " + std::to_string(k + 1) + " = " + num(d.ratios[k]) +
                                ": expected a damping ratio zeta in [0, 1) (a fraction of critical: 0.02 is 2 %)");
  if (d.ratios.empty()) return;
  if (s.method == Method::fe)
    bad("damping.ratios", "modal damping ratios are not defined for the FE (its modes are not the model's "
                          "coordinates); expected [beam] eta_EI (Kelvin-Voigt) with method fe, or a modal method "
                          "(docs/damping.md)");
  if (static_cast<int>(d.ratios.size()) < s.bending)
    bad("damping.ratios", "expected a ratio for each of the model's " + std::to_string(s.bending) +
                              " bending modes (model.bending or --bending); got " + std::to_string(d.ratios.size()));
}

// The keys of issue 27 (tip body, root, gravity), in their own and in each other's terms.
template <class Bad>
void validate_systems(const Scene& s, Bad&& bad) {
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v) || std::abs(v) > kLargest)
      bad(key, "expected a finite number of magnitude at most " + num(kLargest) + "; got " + num(v));
  };
  const TipBody& tip = s.tip;
  if (tip.present) {
    finite("tip.mass", tip.mass);
    finite("tip.inertia", tip.inertia);
    finite("tip.offset", tip.offset);
    if (!(tip.mass >= 0)) bad("tip.mass", "expected a non-negative mass (kg); got " + num(tip.mass));
    if (!(tip.inertia >= 0)) bad("tip.inertia", "expected a non-negative moment of inertia (kg m^2); got " + num(tip.inertia));
  }
  const Hub& hub = s.hub;
  if (hub.present) {
    finite("hub.mass", hub.mass);
    finite("hub.inertia", hub.inertia);
    finite("hub.radius", hub.radius);
    if (!(hub.mass >= 0)) bad("hub.mass", "expected a non-negative mass (kg); got " + num(hub.mass));
    if (!(hub.inertia >= 0)) bad("hub.inertia", "expected a non-negative moment of inertia (kg m^2); got " + num(hub.inertia));
    if (!(hub.radius >= 0)) bad("hub.radius", "expected a non-negative radius (m); got " + num(hub.radius));
    if (s.motion.kind == Motion::Kind::prescribed)
      bad("hub.mass", "a hub with a prescribed [motion]: the motion drives the root (its hub_radius places it); "
                      "expected no [hub] or [motion] type = \"free\"");
  }
  for (const Load& l : s.loads)
    if (l.on_hub && !hub.present)
      bad("loads." + l.name + ".on", "on = \"hub\" without a hub; expected a [hub] table (mass, inertia, radius)");
  const Root& root = s.root;
  finite("root.stiffness", root.stiffness);
  finite("root.damping", root.damping);
  if (!(root.stiffness >= 0)) bad("root.stiffness", "expected a non-negative stiffness (N m/rad); got " + num(root.stiffness));
  if (!(root.damping >= 0)) bad("root.damping", "expected a non-negative damping (N m s/rad); got " + num(root.damping));
  if (root.kind == Root::Kind::pinned) {
    if (s.motion.kind == Motion::Kind::prescribed)
      bad("root.type", "a pinned root with a prescribed [motion]: the motion already holds the root; expected "
                       "type = \"free\" or [motion] type = \"free\"");
    if (s.initial.vx != 0 || s.initial.vy != 0)
      bad(s.initial.vx != 0 ? "initial.vx" : "initial.vy",
          "a pinned root holds O at rest; expected vx = vy = 0 (omega may be given)");
    if (s.stretch_treatment == StretchTreatment::quasi_static)
      bad("model.stretch_treatment", "quasi-static stretch with a pinned root is not supported; expected dynamic");
  } else if (root.stiffness != 0 || root.damping != 0) {
    bad(root.stiffness != 0 ? "root.stiffness" : "root.damping",
        "a torsional spring or damper needs a pinned root; expected [root] type = \"pinned\"");
  }
  if (s.gravity.present) {
    finite("gravity.g", s.gravity.gx);
    finite("gravity.g", s.gravity.gy);
  }
  validate_distributed(s, bad, finite);
  validate_damping(s, bad, finite);
}

// A tapered beam's tables (issue 27), as the reader checks them (a scene set in code too); every
// method carries them (the field models at their quadrature nodes).
template <class Bad>
void validate_profiles(const Scene& s, Bad&& bad) {
  const Beam& b = s.beam;
  const std::pair<const char*, const Profile*> tables[] = {
      {"beam.rho", &b.rho_s}, {"beam.E", &b.E_s}, {"beam.S", &b.S_s}, {"beam.I", &b.I_s}};
  for (const auto& [key, f] : tables) {
    if (!f->tabulated()) continue;
    const std::string k = key;
    if (f->s.size() < 2) bad(k + ".s", "expected at least two points along the beam; got " + std::to_string(f->s.size()));
    if (f->value.size() != f->s.size())
      bad(k + ".value", "expected as many values as points s (" + std::to_string(f->s.size()) + "); got " +
                            std::to_string(f->value.size()));
    for (std::size_t i = 0; i < f->s.size(); ++i) {
      if (!(f->s[i] >= 0 && f->s[i] <= b.L))
        bad(k + ".s", "expected points on the beam, in [0, L] = [0, " + num(b.L) + "] m; got " + num(f->s[i]));
      if (i > 0 && !(f->s[i] > f->s[i - 1]))
        bad(k + ".s", "expected strictly increasing points; got " + num(f->s[i]) + " after " + num(f->s[i - 1]));
      if (!(f->value[i] > 0 && std::isfinite(f->value[i])))
        bad(k + ".value", "expected a positive finite value at every point; got " + num(f->value[i]));
    }
    if (k != "beam.rho" && !std::isfinite(b.E))
      bad(k, "a table of E, S or I needs the beam given by E, S and I (not EA, EI or alpha)");
  }
}

// Where the stepper came from when not the scene file: " (from --stepper)".
std::string stepper_origin(const Scene& s) {
  const auto it = s.key_origins.find("integrator.stepper");
  return it == s.key_origins.end() ? "" : " (from " + it->second + ")";
}

// stepper = "generalized-alpha": its fixed step (0: adaptive) within the end time, the floor and the
// budget; rho_infinity a spectral radius.
template <class Bad>
void validate_generalized_alpha(const Scene& s, Bad&& bad) {
  const Integrator& i = s.integrator;
  const bool alpha = i.stepper == Stepper::generalized_alpha;
  if (!(i.rho_infinity >= 0 && i.rho_infinity <= 1))
    bad("integrator.rho_infinity", "expected a spectral radius in [0, 1]; got " + num(i.rho_infinity));
  // Given by a flag or a keyword to another stepper it would be ignored. (A scene file may keep it
  // for the runs that choose generalized-alpha by --stepper, as it keeps [fe] for method fe.)
  if (!alpha && s.key_origins.count("integrator.rho_infinity"))
    bad("integrator.rho_infinity",
        "a spectral radius is for stepper = \"generalized-alpha\"; got stepper = \"" + to_string(i.stepper) +
            "\"" + stepper_origin(s) + (s.method == Method::fe ? "; the FE's own is fe.rho_infinity" : ""));
  if (!(i.step >= 0 && i.step <= kLargest))
    bad("integrator.step", "expected a fixed step (s), 0 for an adaptive one; got " + num(i.step));
  else if (i.step > 0 && !alpha)
    bad("integrator.step", "a fixed step is for stepper = \"generalized-alpha\"; got stepper = \"" +
                               to_string(i.stepper) + "\"" + stepper_origin(s) +
                               (s.method == Method::fe ? "; the FE's own is fe.time_step (--fe-step)" : ""));
  else if (i.step > 0 && i.step > s.output.t_end && s.output.t_end > 0)
    bad("integrator.step", "expected a fixed step (s) at most t_end = " + num(s.output.t_end) + "; got " + num(i.step));
  else if (i.step > 0 && i.step < i.step_floor)
    bad("integrator.step", "expected a fixed step at least the step floor (integrator.step_floor) " +
                               num(i.step_floor) + " s; got " + num(i.step));
  else if (i.step > 0 && s.output.t_end / i.step > static_cast<double>(i.step_budget))
    bad("integrator.step",
        "t_end / step = " + format_g(s.output.t_end / i.step) + " exceeds the step budget of " +
            std::to_string(i.step_budget) +
            " steps (integrator.step_budget); expected a larger step or budget, or a shorter t_end");
}

// The integrator's, the output's and the FE's settings: error control on, sampling and FE steps
// within the budgets.
template <class Bad, class Line>
void validate_integration(const Scene& s, Bad&& bad, Line&& line) {
  const Integrator& i = s.integrator;
  // Error control must stay on: rtol in [1e-15, 0.1] (below, the steps drown in round-off;
  // above, nothing is controlled), atol finite.
  if (!(i.rtol >= 1e-15 && i.rtol <= 0.1))
    bad("integrator.rtol", "expected a relative tolerance in [1e-15, 0.1]; got " + num(i.rtol));
  if (!(i.atol >= 0 && i.atol <= 1))
    bad("integrator.atol", "expected an absolute tolerance in [0, 1]; got " + num(i.atol));
  if (!(i.first_step > 0 && i.first_step <= kLargest))
    bad("integrator.first_step", "expected a positive first step (s); got " + num(i.first_step));
  if (!(i.step_floor > 0 && i.step_floor <= i.first_step))
    bad("integrator.step_floor",
        "expected a positive step floor (s), at most the first step; got " + num(i.step_floor));
  if (i.step_budget < 1 || i.step_budget > kMaxStepBudget)
    bad("integrator.step_budget",
        "expected 1.." + std::to_string(kMaxStepBudget) + " steps; got " + std::to_string(i.step_budget));
  if (!(i.rcond_floor >= 0 && i.rcond_floor < 1))
    bad("integrator.rcond_floor", "expected a number in [0, 1); got " + num(i.rcond_floor));
  validate_generalized_alpha(s, bad);
  const Output& o = s.output;
  if (!(o.t_end > 0 && o.t_end <= kLargest))
    bad("output.t_end", "expected a positive end time (s); got " + num(o.t_end));
  if (!(o.interval > 0 && o.interval <= o.t_end))
    bad("output.interval", "expected a positive sampling interval (s), at most t_end = " + num(o.t_end) +
                               "; got " + num(o.interval));
  if (o.max_samples < 1 || o.max_samples > kMaxSamplesLimit)
    bad("output.max_samples",
        "expected 1.." + std::to_string(kMaxSamplesLimit) + " samples; got " + std::to_string(o.max_samples));
  if (const double samples = std::floor(o.t_end / o.interval) + 1;
      !(samples <= static_cast<double>(o.max_samples)))
    bad(s.key_origins.count("output.t_end") || line("output.t_end") ? "output.t_end" : "output.interval",
        "t_end / interval gives " + exact(samples) + " samples, more than output.max_samples = " +
            std::to_string(o.max_samples) + "; raise [output] max_samples (up to " +
            std::to_string(kMaxSamplesLimit) + "), or sample less often");
  const FeSettings& f = s.fe;
  if (f.elements < 1 || f.elements > kMaxElements)
    bad("fe.elements",
        "expected 1.." + std::to_string(kMaxElements) + " elements; got " + std::to_string(f.elements));
  if (!(f.time_step > 0 &&
        (f.time_step <= o.t_end || s.method != Method::fe)))  // a modal run does not use it
    bad("fe.time_step",
        "expected a positive time step (s), at most t_end = " + num(o.t_end) + "; got " + num(f.time_step));
  if (s.method == Method::fe && !f.adaptive && o.t_end / f.time_step > static_cast<double>(i.step_budget))
    bad("fe.time_step", "t_end / time_step = " + format_g(o.t_end / f.time_step) +
                            " steps, more than integrator.step_budget = " + std::to_string(i.step_budget) +
                            "; expected a larger step or budget");
  if (!(f.rho_infinity >= 0 && f.rho_infinity <= 1))
    bad("fe.rho_infinity", "expected a spectral radius in [0, 1]; got " + num(f.rho_infinity));
  if (!(f.newton_tol > 0 && f.newton_tol <= 0.1))
    bad("fe.newton_tol", "expected a relative tolerance in (0, 0.1]; got " + num(f.newton_tol));
  if (f.newton_max_iterations < 1 || f.newton_max_iterations > kMaxNewtonIterations)
    bad("fe.newton_max_iterations", "expected 1.." + std::to_string(kMaxNewtonIterations) +
                                        " iterations; got " + std::to_string(f.newton_max_iterations));
  if (!(f.shear_factor > 0 && f.shear_factor <= 10))
    bad("fe.shear_factor", "expected a shear factor in (0, 10]; got " + num(f.shear_factor));
  if (!(f.poisson > -1 && f.poisson <= 0.5))
    bad("fe.poisson", "expected a Poisson ratio in (-1, 0.5]; got " + num(f.poisson));
}

// [model] mode_family = "static-correction" (issue 25, modes.hpp): enough bending modes for its
// shapes, and for the field models only shapes at the free end: their outer rule is the kernel's,
// fixed at generation, so a shape whose curvature jumps inside the span (a load at 0 < d < L)
// would be integrated across its kink (the truncated variants' modal integrals split there).
template <class Bad>
void validate_mode_family(const Scene& s, Bad&& bad) {
  if (s.mode_family != ModeFamilyKind::static_correction || !is_modal(s.method)) return;
  const std::vector<StaticShape> shapes = static_shapes(s);
  if (s.bending < static_cast<int>(shapes.size()))
    bad("model.mode_family",
        "static-correction appends " + std::to_string(shapes.size()) +
            " static shapes (the loads away from the root) in place of the last bending modes; "
            "expected at least " +
            std::to_string(shapes.size()) + " bending modes (model.bending = " + std::to_string(s.bending) +
            (s.key_origins.count("model.bending") ? ", from " + s.key_origins.at("model.bending")
                                                  : std::string()) +
            ")");
  if (s.method != Method::consistent && s.method != Method::nonlinear) return;
  for (const StaticShape& sh : shapes)
    if (sh.at < s.beam.L)
      bad("model.mode_family",
          "static-correction with method " + to_string(s.method) + ": loads." + sh.load +
              " acts inside the span (at " + num(sh.at) + " m of L = " + num(s.beam.L) +
              " m), where its static shape's curvature jumps and the field kernels' fixed "
              "quadrature cannot split; expected a load at the free end, method present, "
              "present-sym or classical, or mode_family = \"cantilever\"");
}

bool has_load(const Scene& s, const std::string& name) {
  return std::any_of(s.loads.begin(), s.loads.end(), [&](const Load& l) { return l.name == name; });
}

}  // namespace

void validate_scene(const Scene& s) {
  auto line = [&](const std::string& key) {
    auto it = s.key_lines.find(key);
    return it == s.key_lines.end() ? 0 : it->second;
  };
  auto bad = [&](const std::string& key, const std::string& what) {
    if (const auto it = s.key_origins.find(key); it != s.key_origins.end()) throw SceneError(it->second, 0, "", what);
    throw SceneError(s.file, line(key), key, what);
  };
  // Values set in code (the Python keywords, the sweeps) meet the file's checks here.
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v) || std::abs(v) > kLargest)
      bad(key, "expected a finite number of magnitude at most " + num(kLargest) + "; got " + num(v));
  };
  // The method, stretch treatment, stepper and mass solve are enums: read by name, in range.
  if (!s.kernel_directory.empty() && s.method == Method::fe)
    bad("model.kernel", "a kernel set is a modal model; it cannot go with method fe");
  const std::string most = std::to_string(kMaxModes);
  if (s.stretch < 0 || s.stretch > kMaxModes) bad("model.stretch", "expected 0.." + most + " stretch modes; got " + std::to_string(s.stretch));
  if (s.bending < 1 || s.bending > kMaxModes) bad("model.bending", "expected 1.." + most + " bending modes; got " + std::to_string(s.bending));
  if (s.stretch_treatment == StretchTreatment::quasi_static && s.stretch == 0)
    bad("model.stretch_treatment", "quasi-static needs at least one stretch mode (model.stretch = 0)");
  const Beam& b = s.beam;
  for (const auto& [key, v] : {std::pair<const char*, double>{"beam.rho", b.rho}, {"beam.L", b.L}, {"beam.EA", b.EA},
                               {"beam.EI", b.EI}})
    if (!(std::isfinite(v) && v >= DBL_MIN)) bad(key, "expected a positive finite value; got " + num(v));
  if (!(std::isfinite(b.reference_time()) && b.reference_time() > 0))
    bad("beam.rho",
        "the reference time sqrt(rho L^4 / EI) = " + format_g(b.reference_time()) + " s is out of range");
  for (const Load& l : s.loads) {
    const std::string p = "loads." + l.name + ".";
    const TimeHistory& h = l.history;
    const bool ratio = !line(p + "at") && line(p + "at_ratio");
    if (!l.on_hub && !(l.location >= 0 && l.location <= b.L)) {
      if (ratio)
        bad(p + "at_ratio", "expected a location ratio d/L in [0, 1]; got " + format_g(l.location / b.L));
      bad(p + "at", "expected a location on the beam, in [0, L] = [0, " + num(b.L) + "] m; got " + num(l.location));
    }
    const char* amplitude_key = h.kind == TimeHistory::Kind::constant ? "value"
                                : h.kind == TimeHistory::Kind::spin_up ? "final"
                                                                       : "max";
    if (h.kind != TimeHistory::Kind::tabulated && h.kind != TimeHistory::Kind::scaled) finite(p + amplitude_key, h.amplitude);
    if (h.kind == TimeHistory::Kind::scaled) finite(p + "factor", h.factor);
    if (h.kind == TimeHistory::Kind::scaled && (h.source == l.name || !has_load(s, h.source)))
      bad(p + "of", "'" + h.source + "' is not another load of this scene");  // a scene set in code
    for (double v : h.values) finite(p + "values", v);
    for (double v : h.times) finite(p + "times", v);
  }
  // A modal kernel set carries one torque point and one force point (the FE takes any).
  if (is_modal(s.method)) {
    const Load* first[2] = {nullptr, nullptr};
    for (const Load& l : s.loads) {
      if (l.on_hub || l.kind == Load::Kind::distributed) continue;  // the hub's own slots; the span's
      const Load*& f = first[l.kind == Load::Kind::torque ? 0 : 1];
      if (!f) f = &l;
      if (f->location != l.location) {
        const std::string p = "loads." + l.name + (line("loads." + l.name + ".at") ? ".at" : ".at_ratio");
        bad(p, std::string(l.kind == Load::Kind::torque ? "torques" : "forces") + " at two points (" + num(f->location) +
                   " m, loads." + f->name + ", and " + num(l.location) + " m): the modal methods carry one " +
                   (l.kind == Load::Kind::torque ? "torque" : "force") + " point; expected the same location (or method fe)");
      }
    }
  }
  validate_mode_family(s, bad);
  const Initial& in = s.initial;
  for (const auto& [key, v] : {std::pair<const char*, double>{"initial.x", in.x}, {"initial.y", in.y},
                               {"initial.vx", in.vx}, {"initial.vy", in.vy}, {"initial.omega", in.omega}})
    finite(key, v);
  finite(line("initial.theta_deg") ? "initial.theta_deg" : "initial.theta", in.theta);
  validate_integration(s, bad, line);
  if (const MotionProblem p = check_motion(s); !p.key.empty()) bad(p.key, p.what);
  validate_systems(s, bad);
  validate_profiles(s, bad);
}

namespace {
void check_history_memory(const Scene& s) {
  // A run holds its samples until it writes them (rows of doubles, then their text): about
  // kBytesPerSample each (measured for issue 30; docs/cli.md, "Bad input"). Refused up front when
  // that is more than the process may have (the machine's memory, or its address-space limit),
  // rather than ending in "out of memory" after the work.
  constexpr double kBytesPerSample = 520;
  const double samples = std::floor(s.output.t_end / s.output.interval) + 1;
  const double need = samples * kBytesPerSample;
  double have = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  rlimit lim{};
  if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) have = std::min(have, static_cast<double>(lim.rlim_cur));
  if (!(have > 0) || need <= 0.8 * have) return;
  const std::string key = s.key_origins.count("output.t_end") || s.key_lines.count("output.t_end") ? "output.t_end" : "output.interval";
  char what[320];
  std::snprintf(what, sizeof what,
                "t_end / interval gives %s samples, which a run holds in memory until it writes them: about %.1f GB, "
                "more than the %.1f GB this process can have; expected a larger output.interval or a shorter t_end",
                exact(samples).c_str(), need / 1e9, have / 1e9);
  if (const auto it = s.key_origins.find(key); it != s.key_origins.end()) throw SceneError(it->second, 0, "", what);
  const auto line = s.key_lines.find(key);
  throw SceneError(s.file, line == s.key_lines.end() ? 0 : line->second, key, what);
}
}  // namespace

Scene parse_scene(const std::string& text, const std::string& name, const std::vector<SceneOverride>& overrides) {
  if (const DepthScan d = deepest_key(text); d.depth > kMaxKeyDepth)
    throw SceneError(name, d.line, "", "keys nested " + std::to_string(d.depth) + " levels deep; expected at most " +
                                           std::to_string(kMaxKeyDepth) + " (a scene's keys are a few levels deep)");
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw SceneError(name, static_cast<int>(e.source().begin.line), "", std::string("not valid TOML: ") + std::string(e.description()));
  }
  std::map<std::string, std::string> origins;
  insert_overrides(root, overrides, origins);
  Scene s = read(root, name, origins, &text);
  validate_scene(s);
  check_history_memory(s);
  return s;
}

Scene load_scene(const std::string& path, const std::vector<SceneOverride>& overrides) {
  // Read at most kMaxSceneBytes + 1 bytes: /dev/zero or a huge file is refused, not slurped.
  // O_NONBLOCK: a FIFO without a writer does not block open(); a pipe's reads poll, so that
  // SIGINT stops them (exit 130).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw SceneError(path, 0, "", std::string("cannot read the scene file (") + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw SceneError(path, 0, "", "is a directory; expected a scene file (TOML)");
  }
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd, POLLIN, 0};
      ::poll(&p, 1, 50);
      if (interrupt_signal()) {
        ::close(fd);
        throw_if_interrupted("while reading the scene " + path);
      }
      continue;
    }
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw SceneError(path, 0, "", std::string("cannot read the scene file (") + std::strerror(e) + ")");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (static_cast<long>(text.size()) > kMaxSceneBytes) {
      ::close(fd);
      throw SceneError(path, 0, "", "larger than " + std::to_string(kMaxSceneBytes) +
                                        " bytes; expected a scene file (a few kB of TOML)");
    }
  }
  ::close(fd);
  if (text.empty() && S_ISFIFO(st.st_mode))
    throw SceneError(path, 0, "", "is a FIFO that nothing wrote into; expected a scene file (TOML)");
  return parse_scene(text, path, overrides);
}

}  // namespace flexkane
