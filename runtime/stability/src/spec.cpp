// The sweep's specification: defaults (docs/stability.md "Choices"), validation, JSON, and the
// scene of one cell (paper Eqs. 46, 55-57, 69, 72).
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "flexkane/scene_io.hpp"
#include "flexkane/stability.hpp"
#include "flexkane/format.hpp"

namespace flexkane::stability {
namespace {


std::string num(double v) { return format_g(v); }

// The field is the option that sets it (--at), or the spec's own key when none does.
[[noreturn]] void bad(const std::string& field, const std::string& what) { throw InputError(field, 0, "", what); }

// A name read back from a spec (stability.json), checked as the options' are.
template <class E>
E named(const std::string& field, const std::string& name) {
  if (const auto v = parse_choice<E>(name)) return *v;
  bad(field, "'" + name + "'; expected " + choice_list<E>());
}

Direction direction_from_json(const std::string& s) {
  if (const auto d = parse_direction(s)) return *d;
  bad("direction", "'" + s + "'; expected a1, a2, n1 or n2");
}

double json_number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) bad(key, "missing");
  const auto& v = j.at(key);
  if (v.is_null()) return kNaN;  // NaN is written as null
  if (!v.is_number()) bad(key, "expected a number");
  return v.get<double>();
}

}  // namespace

std::string to_string(LoadKind kind) {
  switch (kind) {
    case LoadKind::torque: return "torque";
    case LoadKind::axial: return "axial";
    case LoadKind::lateral: return "lateral";
  }
  return "?";
}

LoadKind parse_load_kind(const std::string& name) {
  if (name == "torque") return LoadKind::torque;
  if (name == "axial") return LoadKind::axial;
  if (name == "lateral") return LoadKind::lateral;
  bad("--load", "'" + name + "'; expected torque, axial or lateral");
}

double StabilitySpec::dimensional(double load_bar) const {
  // Eq. 57: Tbar = T L / EI; Eqs. 55-56: Rbar = R L^2 / EI.
  return load == LoadKind::torque ? load_bar * beam.EI / beam.L : load_bar * beam.EI / (beam.L * beam.L);
}

std::optional<double> paper_load_axis(LoadKind kind) {
  switch (kind) {
    case LoadKind::torque: return 0.8;  // Fig. 11
    case LoadKind::axial: return 0.2;   // Fig. 12
    case LoadKind::lateral: return std::nullopt;  // Fig. 13: the OCR copy keeps no axis labels
  }
  return std::nullopt;
}

StabilitySpec default_spec(LoadKind kind) {
  StabilitySpec s;
  s.load = kind;
  // Problem 2 (Table 1): rho 1 kg/m, E 1 GPa, S 1e-5 m^2, I 5e-7 m^4, L 10 m:
  // EA = 1e4 N, EI = 500 N m^2, alpha^2 = EA L^2 / EI = 2000 (docs/spec.md "Stability diagrams").
  s.beam.rho = 1.0;
  s.beam.EA = 1e4;
  s.beam.EI = 500;
  s.beam.L = 10;
  s.beam.I_over_S = 5e-7 / 1e-5;
  s.location = 0;
  s.direction = kind == LoadKind::lateral ? Direction::a2 : Direction::a1;
  // Axis ranges (docs/stability.md "Axes"): torque the paper's 0..0.8; axial 0..2, ten times the
  // paper's 0..0.2, because the present method fails nowhere on the paper's axis (the lowest
  // failing load is in docs/stability.md "Axes");
  // lateral 0..6 (the OCR copy prints no axis). eta 0.01 (t_r = 0.045 s) .. 0.6.
  switch (kind) {
    case LoadKind::torque:
      s.load_max = 0.8;
      s.eta_max = 0.6;
      break;
    case LoadKind::axial:
      s.load_max = 2.0;
      s.eta_max = 0.6;
      break;
    case LoadKind::lateral:
      s.load_max = 6.0;
      s.eta_max = 0.6;
      break;
  }
  s.eta_min = 0.01;
  s.grid_load = 16;
  s.grid_eta = 16;
  s.tolerance = s.load_max / 800;  // 1e-3 for the torque axis
  // Problem 2 integrates 15 s with t_f = 5 s: 10 s = sqrt(5) t* of free motion after the load.
  s.settle = std::sqrt(5.0);
  s.samples_per_tstar = 200;
  s.integrator = Integrator{};  // rkf45, rtol 1e-8, atol 1e-10, first step 1e-4 s, floor 1e-12 s
  s.integrator.step_budget = 1'000'000;
  s.fe = FeSettings{};          // 40 elements, 1e-3 s, rho_inf 1
  return s;
}

void validate(const StabilitySpec& s) {
  if (s.method != Method::fe) {
    const std::string most = std::to_string(kMaxModes);
    if (s.stretch < 0 || s.stretch > kMaxModes) bad("--stretch", "expected 0.." + most + " stretch modes; got " + std::to_string(s.stretch));
    if (s.bending < 1 || s.bending > kMaxModes) bad("--bending", "expected 1.." + most + " bending modes; got " + std::to_string(s.bending));
  }
  if (!(s.beam.rho > 0 && s.beam.EA > 0 && s.beam.EI > 0 && s.beam.L > 0))
    bad("beam", "expected positive rho, EA, EI and L");
  if (!(s.location >= 0 && s.location <= 1)) bad("--at", "expected a load location ratio d/L in [0, 1]; got " + num(s.location));
  // Upper bounds: past them a value is a typo (a dimensionless load of 1e300), not a sweep.
  if (!(std::isfinite(s.theta0) && std::abs(s.theta0) <= 1e6)) bad("--theta0", "expected a finite angle (rad), |theta0| <= 1e6; got " + num(s.theta0));
  if (!(s.load_max > 0 && s.load_max <= 1e6)) bad("--load-max", "expected a positive load axis maximum, at most 1e6; got " + num(s.load_max));
  if (!(s.eta_min > 0 && s.eta_min <= 1e3)) bad("--eta-min", "expected eta > 0 (t_r = eta t*), at most 1e3; got " + num(s.eta_min));
  if (!(s.eta_max > s.eta_min && s.eta_max <= 1e3))
    bad("--eta-max", "expected eta_max > eta_min = " + num(s.eta_min) + ", at most 1e3; got " + num(s.eta_max));
  if (s.grid_load < 2 || s.grid_load > 10000) bad("--grid-load (or --grid)", "expected 2..10000 load values; got " + std::to_string(s.grid_load));
  if (s.grid_eta < 2 || s.grid_eta > 10000) bad("--grid-eta (or --grid)", "expected 2..10000 eta values; got " + std::to_string(s.grid_eta));
  // Each cell is a whole run: 10000 x 10000 is within both axes' bounds but would never finish.
  if (long long cells = static_cast<long long>(s.grid_load) * s.grid_eta; cells > kMaxStabilityCells)
    bad("--grid (--grid-load x --grid-eta)", "expected at most " + std::to_string(kMaxStabilityCells) +
                                                 " cells, each one run; got " + std::to_string(s.grid_load) + " x " +
                                                 std::to_string(s.grid_eta) + " = " + std::to_string(cells));
  if (!(s.tolerance > 0 && s.tolerance < s.load_max))
    bad("--tol", "expected a bisection tolerance in (0, load_max = " + num(s.load_max) + "); got " + num(s.tolerance));
  if (!(s.settle >= 0 && s.settle <= 1e3)) bad("--settle", "expected a settling time in [0, 1e3] (in t*); got " + num(s.settle));
  if (!(s.samples_per_tstar >= 1 && std::isfinite(s.samples_per_tstar)))
    bad("samples_per_tstar", "expected >= 1; got " + num(s.samples_per_tstar));
  // The integrator and FE settings through the scene checks (same rules as a scene file).
  try {
    validate_scene(cell_scene(s, s.eta_min, s.load_max));
  } catch (const SceneError& e) {
    // The scene key as the option that sets it, where there is one.
    static const std::map<std::string, std::string> option{
        {"integrator.rtol", "--rtol"},   {"fe.elements", "--elements"}, {"fe.time_step", "--fe-step"},
        {"fe.scheme", "--fe-scheme"},    {"model.stretch", "--stretch"}, {"model.bending", "--bending"}};
    std::string what = e.what();
    const std::string prefix = e.file + ": " + (e.key.empty() ? "" : e.key + ": ");
    if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
    const auto it = option.find(e.key);
    bad(it != option.end() ? it->second + " (" + e.key + ")" : e.key, what);
  }
}

Scene cell_scene(const StabilitySpec& spec, double eta, double load_bar) {
  Scene s;
  s.title = "stability cell: " + to_string(spec.load) + " " + num(load_bar) + ", eta " + num(eta);
  s.beam = spec.beam;
  s.method = spec.method;
  s.stretch = spec.stretch;
  s.bending = spec.bending;
  const double ts = spec.t_star();
  Load l;
  l.name = "load";
  l.kind = spec.load == LoadKind::torque ? Load::Kind::torque : Load::Kind::force;
  l.location = spec.location * spec.beam.L;
  l.direction = spec.direction;
  l.history.kind = TimeHistory::Kind::smooth_trapezoid;  // Eq. 69, the Problem-2 shape
  l.history.amplitude = spec.dimensional(load_bar);
  l.history.t_rise = eta * ts;                 // Eq. 72: eta = t_r / t*
  l.history.t_final = 2.5 * l.history.t_rise;  // Problem 2: t_f / t_r = 5 s / 2 s
  s.loads = {l};
  s.initial.theta = spec.theta0;
  s.integrator = spec.integrator;
  s.fe = spec.fe;
  s.output.t_end = l.history.t_final + spec.settle * ts;
  s.output.interval = ts / spec.samples_per_tstar;
  return s;
}

nlohmann::json to_json(const StabilitySpec& s) {
  nlohmann::json j;
  j["load"] = to_string(s.load);
  j["method"] = to_string(s.method);
  j["stretch"] = s.stretch;
  j["bending"] = s.bending;
  j["beam"] = {{"rho", s.beam.rho}, {"EA", s.beam.EA}, {"EI", s.beam.EI}, {"L", s.beam.L}};
  j["beam"]["I_over_S"] = std::isfinite(s.beam.I_over_S) ? nlohmann::json(s.beam.I_over_S) : nlohmann::json(nullptr);
  j["location"] = s.location;
  j["direction"] = direction_name(s.direction);
  j["theta0"] = s.theta0;
  j["load_max"] = s.load_max;
  j["eta_min"] = s.eta_min;
  j["eta_max"] = s.eta_max;
  j["grid_load"] = s.grid_load;
  j["grid_eta"] = s.grid_eta;
  j["tolerance"] = s.tolerance;
  j["bisect"] = s.bisect;
  j["settle"] = s.settle;
  j["samples_per_tstar"] = s.samples_per_tstar;
  const Integrator& i = s.integrator;
  j["integrator"] = {{"stepper", to_string(i.stepper)},         {"rtol", i.rtol},
                     {"atol", i.atol},               {"first_step", i.first_step},
                     {"step_floor", i.step_floor},   {"step_budget", i.step_budget},
                     {"mass_solve", to_string(i.mass_solve)},   {"rcond_floor", i.rcond_floor}};
  const FeSettings& f = s.fe;
  j["fe"] = {{"scheme", to_string(f.scheme)},
             {"elements", f.elements},
             {"rho_infinity", f.rho_infinity},
             {"time_step", f.time_step},
             {"adaptive", f.adaptive},
             {"newton_tol", f.newton_tol},
             {"newton_max_iterations", f.newton_max_iterations},
             {"shear_factor", f.shear_factor},
             {"poisson", f.poisson}};
  // Derived, for readers (not read back).
  j["t_star_s"] = s.t_star();
  j["alpha"] = s.beam.slenderness();
  return j;
}

StabilitySpec spec_from_json(const nlohmann::json& j) {
  try {
    StabilitySpec s;
    s.load = parse_load_kind(j.at("load").get<std::string>());
    s.method = named<Method>("method", j.at("method").get<std::string>());
    s.stretch = j.at("stretch").get<int>();
    s.bending = j.at("bending").get<int>();
    const auto& b = j.at("beam");
    s.beam.rho = json_number(b, "rho");
    s.beam.EA = json_number(b, "EA");
    s.beam.EI = json_number(b, "EI");
    s.beam.L = json_number(b, "L");
    s.beam.I_over_S = json_number(b, "I_over_S");
    s.location = json_number(j, "location");
    s.direction = direction_from_json(j.at("direction").get<std::string>());
    s.theta0 = json_number(j, "theta0");
    s.load_max = json_number(j, "load_max");
    s.eta_min = json_number(j, "eta_min");
    s.eta_max = json_number(j, "eta_max");
    s.grid_load = j.at("grid_load").get<int>();
    s.grid_eta = j.at("grid_eta").get<int>();
    s.tolerance = json_number(j, "tolerance");
    s.bisect = j.at("bisect").get<bool>();
    s.settle = json_number(j, "settle");
    s.samples_per_tstar = json_number(j, "samples_per_tstar");
    const auto& i = j.at("integrator");
    s.integrator.stepper = named<Stepper>("integrator.stepper", i.at("stepper").get<std::string>());
    s.integrator.rtol = json_number(i, "rtol");
    s.integrator.atol = json_number(i, "atol");
    s.integrator.first_step = json_number(i, "first_step");
    s.integrator.step_floor = json_number(i, "step_floor");
    s.integrator.step_budget = i.at("step_budget").get<long>();
    s.integrator.mass_solve = named<MassSolve>("integrator.mass_solve", i.at("mass_solve").get<std::string>());
    s.integrator.rcond_floor = json_number(i, "rcond_floor");
    const auto& f = j.at("fe");
    s.fe.scheme = named<FeScheme>("fe.scheme", f.value("scheme", std::string("generalized-alpha")));
    s.fe.elements = f.at("elements").get<int>();
    s.fe.rho_infinity = json_number(f, "rho_infinity");
    s.fe.time_step = json_number(f, "time_step");
    s.fe.adaptive = f.at("adaptive").get<bool>();
    s.fe.newton_tol = json_number(f, "newton_tol");
    s.fe.newton_max_iterations = f.at("newton_max_iterations").get<int>();
    s.fe.shear_factor = json_number(f, "shear_factor");
    s.fe.poisson = json_number(f, "poisson");
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("spec", 0, "", e.what());
  }
}

}  // namespace flexkane::stability
