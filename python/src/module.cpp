// flexkane._flexkane: the C++ side of the Python module (python/flexkane/__init__.py is the
// user-facing side). Runs release the GIL, so that Python threads can run several scenes at
// once. Bad input raises ValueError with the message the command line prints after
// "flexkane: " (or "flexkane <command>: "); a failed integration is a result with ok False.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/run.hpp"
#ifdef FLEXKANE_PYTHON_HAVE_STABILITY
#include "flexkane/stability.hpp"
#endif
#ifdef FLEXKANE_PYTHON_HAVE_GENERATOR
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/generate.hpp"
#endif

namespace py = pybind11;
using namespace flexkane;

void register_linear(py::module_& m);  // linear.cpp: linearize (issue 26)

namespace {

// A keyword argument's value as T, or ValueError naming the keyword and the type expected.
template <class T>
T keyword(const py::dict& kw, const char* name, const char* expected) {
  try {
    return kw[name].cast<T>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": expected " + expected + "; got " +
                          py::repr(kw[name]).cast<std::string>());
  }
}

// A Python value as a scene value of the type the key's reader expects to see: bool stays bool,
// int a 64-bit integer, float a number, str a string; anything else, or an int beyond 64 bits,
// is a ValueError naming `origin`. The scene reader then checks it as it checks the file's.
SceneOverride scene_value(const std::string& key, const std::string& origin, const py::handle& v) {
  SceneOverride o{key, origin, std::string()};
  const std::string got = py::repr(v).cast<std::string>();
  if (py::isinstance<py::bool_>(v)) {
    o.value = v.cast<bool>();
  } else if (py::isinstance<py::int_>(v)) {
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
    if (overflow != 0) throw py::value_error(origin + ": expected a whole number of at most 64 bits; got " + got);
    o.value = static_cast<std::int64_t>(x);
  } else if (py::isinstance<py::float_>(v)) {
    o.value = v.cast<double>();
  } else if (py::isinstance<py::str>(v)) {
    o.value = v.cast<std::string>();
  } else {
    throw py::value_error(origin + ": expected a number, a string or a boolean; got " + got);
  }
  return o;
}

void refuse_unknown(const py::dict& kw, const std::set<std::string>& known, const char* what) {
  for (const auto& item : kw) {
    const std::string name = py::str(item.first);
    if (!known.count(name)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw py::value_error(std::string(what) + ": unknown keyword '" + name + "'; expected one of " + list);
    }
  }
}

// The command line's `simulate` flags that set a scene key, by their Python names (--fe-step is
// fe_step, ...): read and checked as the scene file's values are, and named by the keyword.
struct KeywordKey {
  const char* name;
  const char* key;
  enum Type { integer, real, text } type;
};
constexpr KeywordKey kSceneKeywords[] = {{"method", "model.method", KeywordKey::text},
                                         {"stretch", "model.stretch", KeywordKey::integer},
                                         {"bending", "model.bending", KeywordKey::integer},
                                         {"stretch_treatment", "model.stretch_treatment", KeywordKey::text},
                                         {"mode_family", "model.mode_family", KeywordKey::text},
                                         {"rtol", "integrator.rtol", KeywordKey::real},
                                         {"atol", "integrator.atol", KeywordKey::real},
                                         {"stepper", "integrator.stepper", KeywordKey::text},
                                         {"step", "integrator.step", KeywordKey::real},
                                         {"rho_infinity", "integrator.rho_infinity", KeywordKey::real},
                                         {"mass_solve", "integrator.mass_solve", KeywordKey::text},
                                         {"elements", "fe.elements", KeywordKey::integer},
                                         {"fe_step", "fe.time_step", KeywordKey::real},
                                         {"fe_scheme", "fe.scheme", KeywordKey::text},
                                         {"t_end", "output.t_end", KeywordKey::real}};
// ... and the run's own settings (not scene keys).
const std::set<std::string> kRunKeywords{"kernel", "dense_output", "measure_interpolation", "shape", "set", "modes", "tol"};

std::set<std::string> simulate_keywords() {
  std::set<std::string> known = kRunKeywords;
  for (const KeywordKey& k : kSceneKeywords) known.insert(k.name);
  return known;
}

// method="auto": the cheapest model within tol (as --method auto).
bool method_auto(const py::dict& kw) {
  return kw.contains("method") && py::isinstance<py::str>(kw["method"]) && kw["method"].cast<std::string>() == "auto";
}

// The keywords as scene overrides, then set={"loads.torque.max": 30.0} for any scene key.
std::vector<SceneOverride> scene_overrides(const py::dict& kw) {
  refuse_unknown(kw, simulate_keywords(), "simulate");
  std::vector<SceneOverride> out;
  for (const KeywordKey& k : kSceneKeywords) {
    if (!kw.contains(k.name)) continue;
    const py::handle v = kw[k.name];
    if (method_auto(kw) && std::string(k.name) == "method") continue;  // not a scene value: model_choice
    const std::string got = py::repr(v).cast<std::string>();
    const bool is_bool = py::isinstance<py::bool_>(v);
    if (k.type == KeywordKey::integer && (is_bool || !py::isinstance<py::int_>(v)))
      throw py::value_error(std::string(k.name) + ": expected a whole number; got " + got);
    if (k.type == KeywordKey::real && (is_bool || !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))))
      throw py::value_error(std::string(k.name) + ": expected a number; got " + got);
    if (k.type == KeywordKey::text && !py::isinstance<py::str>(v))
      throw py::value_error(std::string(k.name) + ": expected a string; got " + got);
    if (k.type == KeywordKey::real && py::isinstance<py::int_>(v)) {  // a number, whatever its size
      const double x = PyLong_AsDouble(v.ptr());
      if (x == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw py::value_error(std::string(k.name) + ": expected a finite number; got " + got);
      }
      out.push_back(SceneOverride{k.key, k.name, x});
      continue;
    }
    out.push_back(scene_value(k.key, k.name, v));
  }
  if (kw.contains("set")) {
    if (!py::isinstance<py::dict>(kw["set"]))
      throw py::value_error("set: expected a dict of scene keys and values, e.g. {\"loads.torque.max\": 30.0}; got " +
                            py::repr(kw["set"]).cast<std::string>());
    for (const auto& item : kw["set"].cast<py::dict>()) {
      if (!py::isinstance<py::str>(item.first))
        throw py::value_error("set: expected scene keys as strings (\"integrator.rtol\"); got " +
                              py::repr(item.first).cast<std::string>());
      const std::string key = item.first.cast<std::string>();
      if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
        throw py::value_error("set: expected a dotted scene key (\"loads.torque.max\"); got '" + key + "'");
      // One value a key: set= does not quietly replace a keyword's (step=0.01, set={"integrator.step": ...}).
      for (const SceneOverride& given : out)
        if (given.key == key)
          throw py::value_error("set['" + key + "']: is also given as " + given.origin +
                                "=; expected one of them");
      out.push_back(scene_value(key, "set['" + key + "']", item.second));
    }
  }
  return out;
}

KernelOptions kernel_options() {
  KernelOptions o;  // the generator: default_generator(), beside the installed runtime
  return o;
}

py::dict run_result(const RunResult& r) {
  const std::size_t rows = r.history.rows.size(), cols = r.history.columns.size();
  // Column-major, so that every column is a contiguous array of its own.
  py::array_t<double> data({cols, rows});
  auto d = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j) d(j, i) = r.history.rows[i][j];
  py::dict out;
  out["columns"] = r.history.columns;
  out["data"] = data;
  out["ok"] = r.ok;
  out["failure"] = r.failure;
  out["reason"] = r.reason;
  out["summary_json"] = r.summary().dump();
  return out;
}

// Ctrl-C during a run. Python's own SIGINT handler only sets a flag that the interpreter acts on
// when it runs bytecode again, which a run (the GIL released) never does until it returns. So the
// runtime's stop request polls it (interrupt.hpp's set_interrupt_poll): on the main thread, every
// 16th poll (a step: a clock read per step would cost the fastest modal runs a few per cent) and
// at most every 20 ms, PyErr_CheckSignals runs the Python handler; the exception it
// raises (KeyboardInterrupt) is kept, the run stops at its next step with what it computed, and
// simulate() raises the exception with the partial result attached (flexkane/__init__.py).
namespace signals {

std::thread::id g_main_thread;
std::atomic<PyObject*> g_pending{nullptr};  // the exception a handler raised, owned

int poll() noexcept {
  if (std::this_thread::get_id() != g_main_thread) return 0;
  static unsigned calls = 0;
  if (++calls % 16 != 0) return 0;
  using Clock = std::chrono::steady_clock;
  static Clock::time_point next{};
  const Clock::time_point now = Clock::now();
  if (now < next) return 0;
  next = now + std::chrono::milliseconds(20);
  PyGILState_STATE gil = PyGILState_Ensure();
  int signal = 0;
  if (PyErr_CheckSignals() != 0) {
    PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
    PyErr_Fetch(&type, &value, &trace);
    PyErr_NormalizeException(&type, &value, &trace);
    if (value && trace) PyException_SetTraceback(value, trace);
    Py_XDECREF(type);
    Py_XDECREF(trace);
    if (PyObject* old = g_pending.exchange(value)) Py_DECREF(old);
    signal = SIGINT;
  }
  PyGILState_Release(gil);
  return signal;
}

// The exception a handler raised during the run (None if none), and the stop request forgotten,
// so that the next run starts clean. With the GIL held.
py::object take_pending() {
  clear_interrupt();
  if (PyObject* e = g_pending.exchange(nullptr)) return py::reinterpret_steal<py::object>(e);
  return py::none();
}

// A computation that keeps no partial result stopped (Interrupted: a kernel build, a sweep):
// the handler's exception, or KeyboardInterrupt.
[[noreturn]] void raise_interrupted(const Interrupted& e) {
  py::object pending = take_pending();
  if (pending.is_none()) pending = py::module_::import("builtins").attr("KeyboardInterrupt")(e.what());
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(pending.ptr())), pending.ptr());
  throw py::error_already_set();
}

}  // namespace signals

// The settings of one simulate() that are not scene keys, checked before any work.
struct RunSettings {
  std::string kernel;  // a kernel set written by generate(), as --kernel DIR
  Interpolation interpolation = Interpolation::automatic;
  bool measure_interpolation = false, shape = false;
};

RunSettings run_settings(const py::dict& kw, const Scene& scene) {
  RunSettings r;
  if (kw.contains("kernel")) {
    r.kernel = keyword<std::string>(kw, "kernel", "a kernel set's directory (written by flexkane.generate(out=DIR))");
    std::error_code ec;
    if (!std::filesystem::is_directory(r.kernel, ec))
      throw py::value_error("kernel: expected a kernel set's directory (written by flexkane.generate(out=DIR)); got '" +
                            r.kernel + "'");
    if (scene.method == Method::fe && kw.contains("method")) throw py::value_error("kernel: a kernel set is one model; it cannot go with method fe");
  }
  if (kw.contains("dense_output")) {
    const std::string d = keyword<std::string>(kw, "dense_output", "auto, cubic, quintic, extended or off");
    if (d == "cubic") r.interpolation = Interpolation::cubic;
    else if (d == "quintic") r.interpolation = Interpolation::quintic;
    else if (d == "extended") r.interpolation = Interpolation::extended;
    else if (d == "off") r.interpolation = Interpolation::none;
    else if (d != "auto") throw py::value_error("dense_output: expected auto, cubic, quintic, extended or off; got '" + d + "'");
  }
  auto boolean = [&](const char* name, bool& to) {
    if (!kw.contains(name)) return;
    if (!py::isinstance<py::bool_>(kw[name]))
      throw py::value_error(std::string(name) + ": expected True or False; got " + py::repr(kw[name]).cast<std::string>());
    to = kw[name].cast<bool>();
  };
  boolean("measure_interpolation", r.measure_interpolation);
  boolean("shape", r.shape);
  return r;
}

// modes="auto", method="auto" and tol=, checked as `flexkane simulate` checks --modes, --method
// auto and --tol (model_choice runs before the run: run.hpp's choose_model).
ModelChoice model_choice(const py::dict& kw, Scene& scene, const RunSettings& settings) {
  ModelChoice c;
  c.method = method_auto(kw);
  if (kw.contains("modes")) {
    if (!py::isinstance<py::str>(kw["modes"]) || kw["modes"].cast<std::string>() != "auto")
      throw py::value_error("modes: expected \"auto\" (the smallest mode set within tol; give counts as stretch=, bending=); got " +
                            py::repr(kw["modes"]).cast<std::string>());
    c.modes = true;
  }
  if (c.method) {
    for (const char* k : {"modes", "stretch", "bending", "kernel"})
      if (kw.contains(k)) throw py::value_error(std::string("method: auto chooses the model and its mode set; it cannot go with ") + k);
    if (!scene.kernel_directory.empty())
      throw py::value_error("method: auto chooses the model; the scene's model.kernel names one set (" + scene.kernel_directory + ")");
    scene.method = Method::nonlinear;  // until the choice replaces it
  }
  // The choice replaces the scene's stepper unless stepper= is given (as --modes auto's).
  if ((c.modes || c.method) && !kw.contains("stepper") &&
      (scene.integrator.step > 0 || kw.contains("rho_infinity")))
    throw py::value_error(
        std::string(c.modes ? "modes" : "method") +
        ": auto chooses the stepper too; the fixed step (integrator.step) and rho_infinity are "
        "generalized-alpha's: give stepper=\"generalized-alpha\" to keep them, or step=0");
  if (kw.contains("tol")) {
    if (!c.modes && !c.method) throw py::value_error("tol: is the tolerance of modes=\"auto\" or method=\"auto\"; give it with one of them");
    const py::handle v = kw["tol"];
    const std::string got = py::repr(v).cast<std::string>();
    if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)))
      throw py::value_error("tol: expected a number; got " + got);
    c.tol = v.cast<double>();
    std::ostringstream range;
    range << "(0, " << scene.beam.L << "]";
    if (!(std::isfinite(c.tol) && c.tol > 0 && c.tol <= scene.beam.L))
      throw py::value_error("tol: expected a tolerance in m, at most the beam's length, a number in " + range.str() + "; got " + got);
  }
  if (scene.method == Method::fe)  // the FE has its own scheme, step and solver (as --method fe)
    for (const char* k : {"stretch_treatment", "mode_family", "mass_solve", "stepper", "step", "rho_infinity", "dense_output"})
      if (kw.contains(k))
        throw py::value_error(std::string(k) + ": does nothing with method fe (its settings are fe_scheme, fe_step and elements)");
  if (c.modes && scene.method == Method::fe)
    throw py::value_error("modes: auto chooses the mode set of a modal method; it cannot go with method fe");
  if (c.modes && !settings.kernel.empty()) throw py::value_error("kernel: a kernel set is one model; it cannot go with modes=\"auto\"");
  if (c.modes && settings.kernel.empty() && !scene.kernel_directory.empty())
    throw py::value_error("modes: auto chooses the mode set; the scene's model.kernel names one set (" + scene.kernel_directory + ")");
  c.choose_treatment = !kw.contains("stretch_treatment");
  c.choose_stepper = !kw.contains("stepper");
  return c;
}

constexpr int kShapePoints = 21;  // stations along the beam, as the command line's shape.csv

// simulate(source, is_path, name, overrides, out): a scene from a file or from TOML text (name:
// what messages call it). Every input is checked before any work: out first, then the keywords
// and the scene, then the run's settings.
py::dict simulate(const std::string& source, bool is_path, const std::string& name, const py::dict& overrides,
                  const std::string& out) {
  Scene scene;
  RunSettings settings;
  ModelChoice choice;
  try {
    if (!out.empty()) check_output_dir("out", out);
    const std::vector<SceneOverride> given = scene_overrides(overrides);
    scene = is_path ? load_scene(source, given) : parse_scene(source, name, given);
    settings = run_settings(overrides, scene);
    choice = model_choice(overrides, scene, settings);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  RunResult result;
  std::vector<BeamPoints> shapes;
  try {
    py::gil_scoped_release release;  // held again when an exception reaches the handlers below
    SimulateOptions opt;
    opt.kernels = kernel_options();
    opt.kernel_directory = settings.kernel;
    opt.interpolation = settings.interpolation;
    opt.measure_interpolation = settings.measure_interpolation;
    opt.keep_states = settings.shape;
    opt.keep_interrupted = true;  // Ctrl-C: the partial result, reachable from the exception
    take_model_from_kernel_set(scene, opt);  // kernel= (or model.kernel) decides method and modes
    ChosenModel chosen = choose_model(scene, choice, opt);
    // Interrupted during the trials, the run it stopped is the result: its history so far.
    result = run_chosen(scene, std::move(chosen), opt);
    if (settings.shape && !result.history.rows.empty()) shapes = deformed_shapes(scene, result, kShapePoints, opt.kernels);
  } catch (const Interrupted& e) {
    signals::raise_interrupted(e);
  } catch (const KernelError& e) {
    signals::take_pending();
    throw py::value_error(e.what());
  } catch (const InputError& e) {  // a keyword or the scene contradicting kernel=
    signals::take_pending();
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    signals::take_pending();
    throw py::value_error(name + ": " + e.what());
  }
  py::object pending = signals::take_pending();
  if (!out.empty()) {
    py::gil_scoped_release release;
    write_run(out, result);  // EnvironmentError naming the path -> RuntimeError
  }
  py::dict d = run_result(result);
  d["interruption"] = pending;
  if (settings.shape) {
    const std::size_t samples = shapes.size();
    py::array_t<double> points({samples, static_cast<std::size_t>(kShapePoints), std::size_t{2}});
    auto a = points.mutable_unchecked<3>();
    for (std::size_t i = 0; i < samples; ++i)
      for (std::size_t k = 0; k < static_cast<std::size_t>(kShapePoints); ++k) {
        a(i, k, 0) = shapes[i][k].first;
        a(i, k, 1) = shapes[i][k].second;
      }
    d["shape"] = points;
  }
  return d;
}

py::list kernels() {
  py::list list;
  for (const fk_model_info* k : shipped_kernels()) {
    py::dict d;
    d["model"] = k->model;
    d["variant"] = k->variant;
    d["stretch"] = k->n_stretch;
    d["bending"] = k->n_bending;
    d["n"] = k->n;
    std::vector<std::string> coordinates(k->coordinate_names, k->coordinate_names + k->n);
    std::vector<std::string> speeds(k->speed_names, k->speed_names + k->n);
    std::vector<std::string> loads(k->load_names, k->load_names + k->n_loads);
    d["coordinates"] = coordinates;
    d["speeds"] = speeds;
    d["loads"] = loads;
    d["parameters"] = k->n_params;
    d["constants"] = k->n_constants;
    d["generator_version"] = k->generator_version;
    d["model_hash"] = k->model_hash;
    list.append(d);
  }
  return list;
}

#ifdef FLEXKANE_PYTHON_HAVE_GENERATOR
// generate(variant, stretch, bending, loads, out): the one generate front (generate.hpp) with
// the model identity parsed here, each value named by its keyword.
std::string generate(const std::string& variant, int stretch, int bending, const std::string& loads,
                     const std::string& out) {
  ModelId id;
  try {
    id.variant = parse_variant(variant);
  } catch (const ModelIdError& e) {
    throw py::value_error(std::string("variant: ") + e.what());
  }
  try {
    id.loads = parse_loads(loads);
  } catch (const ModelIdError& e) {
    throw py::value_error(std::string("loads: ") + e.what());
  }
  // The command line's checks of --stretch and --bending, word for word (runtime/cli/flags.cpp).
  const std::string most = std::to_string(kMaxModes);
  if (stretch < 0 || stretch > kMaxModes)
    throw py::value_error("stretch: expected stretch modes mu1, 0.." + most + "; got " + std::to_string(stretch));
  if (bending < 1 || bending > kMaxModes)
    throw py::value_error("bending: expected bending modes mu2, 1.." + most + "; got " + std::to_string(bending));
  id.n_stretch = stretch;
  id.n_bending = bending;
  try {
    check_output_dir("out", out);
    py::gil_scoped_release release;
    return gen::generate(id, out);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  } catch (const gen::SpecError& e) {
    throw py::value_error(e.what());
  }
}
#endif

#ifdef FLEXKANE_PYTHON_HAVE_STABILITY
// The command line's `stability` options, by their Python names (--load-max is load_max, ...).
const std::set<std::string> kStabilityOptions{"method", "stretch", "bending", "grid", "grid_load", "grid_eta",
                                              "load_max", "eta_min", "eta_max", "tol", "settle", "at",
                                              "direction", "theta0", "rtol", "elements", "fe_step", "fe_scheme",
                                              "bisect", "threads", "mechanism", "out", "charts"};

// The sweep that stability_sweep's keywords ask for, each checked as the command line checks its
// flag (ValueError naming it).
struct StabilityRequest {
  stability::StabilitySpec spec;
  stability::StabilityOptions opt;
  std::string out;
  bool charts = false;
};

StabilityRequest stability_request(const std::string& load, const py::dict& kw) {
  using namespace flexkane::stability;
  refuse_unknown(kw, kStabilityOptions, "stability");
  StabilityRequest q;
  StabilitySpec& spec = q.spec;
  StabilityOptions& opt = q.opt;
  try {
    spec = default_spec(parse_load_kind(load));
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  if (kw.contains("method")) {
    const std::string name = keyword<std::string>(kw, "method", "a method name");
    const auto m = parse_choice<Method>(name);
    if (!m) throw py::value_error("--method: '" + name + "'; expected " + choice_list<Method>());  // as the command line says
    spec.method = *m;
  }
  if (kw.contains("stretch")) spec.stretch = keyword<int>(kw, "stretch", "an integer");
  if (kw.contains("bending")) spec.bending = keyword<int>(kw, "bending", "an integer");
  if (kw.contains("grid")) spec.grid_load = spec.grid_eta = keyword<int>(kw, "grid", "an integer");
  if (kw.contains("grid_load")) spec.grid_load = keyword<int>(kw, "grid_load", "an integer");
  if (kw.contains("grid_eta")) spec.grid_eta = keyword<int>(kw, "grid_eta", "an integer");
  if (kw.contains("load_max")) {
    spec.load_max = keyword<double>(kw, "load_max", "a number");
    if (!kw.contains("tol")) spec.tolerance = spec.load_max / 800;  // as the command line does
  }
  if (kw.contains("eta_min")) spec.eta_min = keyword<double>(kw, "eta_min", "a number");
  if (kw.contains("eta_max")) spec.eta_max = keyword<double>(kw, "eta_max", "a number");
  if (kw.contains("tol")) spec.tolerance = keyword<double>(kw, "tol", "a number");
  if (kw.contains("settle")) spec.settle = keyword<double>(kw, "settle", "a number");
  if (kw.contains("at")) spec.location = keyword<double>(kw, "at", "a number");
  if (kw.contains("direction")) {
    if (spec.load == LoadKind::torque)
      throw py::value_error("--direction: a torque acts about a3 = n3; --direction is for forces");
    const std::string name = keyword<std::string>(kw, "direction", "a1, a2, n1 or n2");
    const auto d = parse_direction(name);
    if (!d) throw py::value_error("--direction: expected a1, a2, n1 or n2; got '" + name + "'");
    spec.direction = *d;
  }
  if (kw.contains("theta0")) spec.theta0 = keyword<double>(kw, "theta0", "a number");
  if (kw.contains("rtol")) spec.integrator.rtol = keyword<double>(kw, "rtol", "a number");
  if (kw.contains("elements")) spec.fe.elements = keyword<int>(kw, "elements", "an integer");
  if (kw.contains("fe_step")) spec.fe.time_step = keyword<double>(kw, "fe_step", "a number");
  if (kw.contains("fe_scheme")) {
    const std::string name = keyword<std::string>(kw, "fe_scheme", "a scheme name");
    const auto scheme = parse_choice<FeScheme>(name);
    if (!scheme) throw py::value_error("fe_scheme: expected " + choice_list<FeScheme>() + "; got '" + name + "'");
    spec.fe.scheme = *scheme;
  }
  if (kw.contains("bisect")) spec.bisect = keyword<bool>(kw, "bisect", "True or False");
  if (kw.contains("threads")) {
    opt.threads = keyword<int>(kw, "threads", "an integer");
    if (opt.threads < 1) throw py::value_error("--threads: expected N >= 1; got " + std::to_string(opt.threads));
  }
  // The mechanism runs are the charts' business; off unless asked for.
  opt.mechanism = kw.contains("mechanism") ? keyword<bool>(kw, "mechanism", "True or False") : false;
  q.out = kw.contains("out") ? keyword<std::string>(kw, "out", "a directory") : std::string();
  q.charts = kw.contains("charts") ? keyword<bool>(kw, "charts", "True or False") : false;
  opt.kernels = kernel_options();
  return q;
}

// A column of doubles for the result's arrays.
py::array_t<double> double_column(std::size_t size) {
  return py::array_t<double>(static_cast<py::ssize_t>(size));
}

// The sweep's cells as numpy columns, by the names of cells.csv.
py::dict cells_dict(const stability::StabilityResult& r) {
  using namespace flexkane::stability;
  const std::size_t n = r.cells.size();
  py::array_t<double> eta = double_column(n), load_value = double_column(n), t_end = double_column(n),
                      t_fail = double_column(n), det = double_column(n), rcond = double_column(n),
                      tip = double_column(n);
  py::array_t<int> row(static_cast<py::ssize_t>(n)), seq(static_cast<py::ssize_t>(n));
  py::array_t<bool> ok(static_cast<py::ssize_t>(n));
  std::vector<std::string> kind, failure;
  for (std::size_t i = 0; i < n; ++i) {
    const Cell& c = r.cells[i];
    row.mutable_at(i) = c.row;
    seq.mutable_at(i) = c.seq;
    eta.mutable_at(i) = c.eta;
    load_value.mutable_at(i) = c.load;
    ok.mutable_at(i) = c.ok;
    t_end.mutable_at(i) = c.t_end;
    t_fail.mutable_at(i) = c.t_fail;
    det.mutable_at(i) = c.det_ratio_at_failure;
    rcond.mutable_at(i) = c.rcond_at_failure;
    tip.mutable_at(i) = c.max_tip_lateral;
    kind.push_back(c.kind);
    failure.push_back(c.failure);
  }
  py::dict cells;
  cells["row"] = row;
  cells["kind"] = kind;
  cells["seq"] = seq;
  cells["eta"] = eta;
  cells["load"] = load_value;
  cells["ok"] = ok;
  cells["failure"] = failure;
  cells["t_end"] = t_end;
  cells["t_fail"] = t_fail;
  cells["det_ratio_at_failure"] = det;
  cells["rcond_at_failure"] = rcond;
  cells["max_tip_lateral"] = tip;
  return cells;
}

// The stability boundary as numpy columns.
py::dict boundary_dict(const stability::StabilityResult& r) {
  using namespace flexkane::stability;
  const std::size_t m = r.boundary.size();
  py::array_t<double> b_eta = double_column(m), critical = double_column(m), lo = double_column(m),
                      hi = double_column(m);
  py::array_t<bool> found(static_cast<py::ssize_t>(m));
  for (std::size_t i = 0; i < m; ++i) {
    const BoundaryPoint& b = r.boundary[i];
    b_eta.mutable_at(i) = b.eta;
    critical.mutable_at(i) = b.found ? b.critical : std::nan("");
    lo.mutable_at(i) = b.lo;
    hi.mutable_at(i) = b.hi;
    found.mutable_at(i) = b.found;
  }
  py::dict boundary;
  boundary["eta"] = b_eta;
  boundary["critical_load"] = critical;
  boundary["lo"] = lo;
  boundary["hi"] = hi;
  boundary["found"] = found;
  return boundary;
}

py::dict stability_sweep(const std::string& load, const py::dict& kw) {
  using namespace flexkane::stability;
  const StabilityRequest q = stability_request(load, kw);
  const StabilitySpec& spec = q.spec;
  const StabilityOptions& opt = q.opt;
  StabilityResult r;
  try {
    py::gil_scoped_release release;
    r = run_stability(spec, opt);
  } catch (const Interrupted& e) {
    signals::raise_interrupted(e);
  } catch (const InputError& e) {  // the spec's checks, as the command line's
    throw py::value_error(e.what());
  } catch (const ModelError& e) {
    throw py::value_error(e.what());
  } catch (const KernelError& e) {
    throw py::value_error(e.what());
  }
  if (!q.out.empty()) {
    py::gil_scoped_release release;
    write_stability(q.out, r, q.charts);
  }

  py::dict result;
  result["cells"] = cells_dict(r);
  result["boundary"] = boundary_dict(r);
  result["spec_json"] = to_json(r.spec).dump();
  result["wall_s"] = r.wall_s;
  result["threads"] = r.threads;
  return result;
}
#endif

// flexkane.model(scene): the equations of motion of a scene's kernel set, PyDy-style, for a
// Python integrator (scipy.integrate.solve_ivp): M(q) udot = f(t, q, u), qdot = kinematics(q, u),
// x = [q, u] in the ABI's order (the set's coordinates and speeds). The scene (and the loads'
// histories the system points into) lives as long as the model.
class PyModel {
 public:
  PyModel(Scene scene, const fk_model_info& info)
      : scene_(std::move(scene)), system_(info, scene_, scene_.integrator.mass_solve), n_(system_.n()) {}

  int n() const { return n_; }
  const fk_model_info& info() const { return system_.info(); }
  const Scene& scene() const { return scene_; }

  py::array_t<double> mass(const py::array_t<double, py::array::c_style | py::array::forcecast>& q) const {
    check(q, n_, "q");
    py::array_t<double, py::array::f_style> M({n_, n_});
    raise_on(system_.mass(q.data(), M.mutable_data()), FK_KERNEL_mass);
    return M;
  }
  py::array_t<double> forcing(double t, const py::array_t<double, py::array::c_style | py::array::forcecast>& q,
                              const py::array_t<double, py::array::c_style | py::array::forcecast>& u) const {
    check(q, n_, "q");
    check(u, n_, "u");
    py::array_t<double> f(n_);
    raise_on(system_.forcing(t, q.data(), u.data(), f.mutable_data()), FK_KERNEL_forcing);
    return f;
  }
  py::array_t<double> kinematics(const py::array_t<double, py::array::c_style | py::array::forcecast>& q,
                                 const py::array_t<double, py::array::c_style | py::array::forcecast>& u) const {
    check(q, n_, "q");
    check(u, n_, "u");
    py::array_t<double> qdot(n_);
    raise_on(system_.kinematics(q.data(), u.data(), qdot.mutable_data()), FK_KERNEL_kinematics);
    return qdot;
  }
  // dx/dt = [kinematics(q, u), M(q)^-1 f(t, q, u)], solved as the runs solve it (the scene's
  // mass solve), with the same checks of M: a singular one raises FloatingPointError.
  py::array_t<double> rhs(double t, const py::array_t<double, py::array::c_style | py::array::forcecast>& x) {
    check(x, 2 * n_, "x");
    py::array_t<double> dx(2 * n_);
    if (system_.rhs(t, x.data(), dx.mutable_data()) != 0) {
      const Failure f = system_.failure();
      system_.clear_failure();
      PyErr_SetString(PyExc_FloatingPointError, (to_string(f.kind) + ": " + f.reason + " at t = " + std::to_string(t) + " s").c_str());
      throw py::error_already_set();
    }
    return dx;
  }
  py::array_t<double> initial_state() const {
    const std::vector<double> y = system_.initial_state(scene_);
    py::array_t<double> a(static_cast<py::ssize_t>(y.size()));
    std::copy(y.begin(), y.end(), a.mutable_data());
    return a;
  }
  // The history's columns at the states: x one state (2n values: scalars) or the columns of a
  // (2n, m) array (solve_ivp's sol.y: arrays of m values).
  py::dict outputs(const py::object& /*t*/, const py::array_t<double, py::array::c_style | py::array::forcecast>& x) const {
    const bool many = x.ndim() == 2;
    if (!(x.ndim() == 1 || many) || x.shape(0) != 2 * n_)
      throw py::value_error("x: expected 2n = " + std::to_string(2 * n_) + " values, or a (" + std::to_string(2 * n_) +
                            ", m) array of states; got shape " + py::repr(py::tuple(py::cast(std::vector<py::ssize_t>(
                                                                             x.shape(), x.shape() + x.ndim())))).cast<std::string>());
    const py::ssize_t m = many ? x.shape(1) : 1;
    static const char* const names[] = {"x_left", "y_left", "theta", "tip_lateral", "tip_axial", "omega",
                                        "momentum_n1", "momentum_n2", "angular_momentum", "kinetic_energy",
                                        "strain_energy", "energy"};
    constexpr int k = sizeof names / sizeof *names;
    std::vector<py::array_t<double>> columns;
    for (int j = 0; j < k; ++j) columns.emplace_back(m);
    std::vector<double> y(2 * n_);
    double out[FK_N_OUTPUTS];
    for (py::ssize_t c = 0; c < m; ++c) {
      for (int i = 0; i < 2 * n_; ++i) y[i] = many ? x.at(i, c) : x.at(i);
      raise_on(system_.outputs(y.data(), out), FK_KERNEL_outputs);
      const double v[k] = {y[n_ - 3], y[n_ - 2], y[n_ - 1], out[FK_OUTPUT_TIP_LATERAL], out[FK_OUTPUT_TIP_AXIAL],
                           y[2 * n_ - 1], out[FK_OUTPUT_MOMENTUM_N1], out[FK_OUTPUT_MOMENTUM_N2],
                           out[FK_OUTPUT_ANGULAR_MOMENTUM], out[FK_OUTPUT_KINETIC_ENERGY], out[FK_OUTPUT_STRAIN_ENERGY],
                           out[FK_OUTPUT_KINETIC_ENERGY] + out[FK_OUTPUT_STRAIN_ENERGY]};
      for (int j = 0; j < k; ++j) columns[j].mutable_at(c) = v[j];
    }
    py::dict d;
    for (int j = 0; j < k; ++j) d[names[j]] = many ? py::object(columns[j]) : py::object(py::float_(columns[j].at(0)));
    return d;
  }

 private:
  static void check(const py::array& a, int size, const char* name) {
    if (a.ndim() != 1 || a.shape(0) != size)
      throw py::value_error(std::string(name) + ": expected " + std::to_string(size) + " values; got an array of shape " +
                            py::repr(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))
                                .cast<std::string>());
  }
  void raise_on(int status, fk_kernel id) const {
    if (status != FK_OK) {
      PyErr_SetString(PyExc_FloatingPointError, kernel_status_message(system_.info(), id, status).c_str());
      throw py::error_already_set();
    }
  }

  Scene scene_;
  ModalSystem system_;
  int n_;
};

std::unique_ptr<PyModel> make_model(const std::string& source, bool is_path, const std::string& name,
                                    const py::dict& overrides) {
  Scene scene;
  RunSettings settings;
  try {
    // The integrator's settings too: the model is integrated by the caller's own integrator.
    for (const char* k : {"dense_output", "measure_interpolation", "shape", "modes", "tol", "stepper", "step",
                          "rho_infinity", "rtol", "atol", "mass_solve"})
      if (overrides.contains(k)) throw py::value_error(std::string("model: '") + k + "' is a setting of a run (simulate), not of the model");
    const std::vector<SceneOverride> given = scene_overrides(overrides);
    scene = is_path ? load_scene(source, given) : parse_scene(source, name, given);
    settings = run_settings(overrides, scene);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  if (!is_modal(scene.method))
    throw py::value_error("model: method " + to_string(scene.method) + " has no kernel set; the model functions are a modal method's");
  if (scene.motion.kind == Motion::Kind::prescribed)
    throw py::value_error("model: the model functions are those of free flight; a prescribed motion ([motion]) is simulate()'s");
  if (scene.stretch_treatment == StretchTreatment::quasi_static)
    throw py::value_error("model: the model functions are those of every coordinate (stretch_treatment dynamic); quasi-static is simulate()'s");
  try {
    const fk_model_info* info = nullptr;
    {
      py::gil_scoped_release release;  // an on-demand set is generated and compiled
      SimulateOptions o;
      o.kernels = kernel_options();
      o.kernel_directory = settings.kernel;
      take_model_from_kernel_set(scene, o);  // kernel= (or model.kernel) decides method and modes
      const ModelId request = kernel_request(scene, true);
      info = settings.kernel.empty() ? &find_kernel(request, kernel_options())
                                     : &load_kernel_directory(settings.kernel, request, kernel_options());
    }
    return std::make_unique<PyModel>(std::move(scene), *info);
  } catch (const Interrupted& e) {
    signals::raise_interrupted(e);
  } catch (const KernelError& e) {
    throw py::value_error(e.what());
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(name + ": " + e.what());
  }
}

}  // namespace

PYBIND11_MODULE(_flexkane, m) {
  m.doc() = "flexkane's C++ runtime (use the flexkane package, not this module)";
  gsl_errors_off();
  signals::g_main_thread = std::this_thread::get_id();
  set_interrupt_poll(&signals::poll);
  m.def("simulate", &simulate, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("overrides"), py::arg("out"));
  py::class_<PyModel>(m, "Model")
      .def_property_readonly("n", &PyModel::n)
      .def_property_readonly("model", [](const PyModel& p) { return std::string(p.info().model); })
      .def_property_readonly("method", [](const PyModel& p) { return to_string(p.scene().method); })
      .def_property_readonly("coordinates", [](const PyModel& p) {
        return std::vector<std::string>(p.info().coordinate_names, p.info().coordinate_names + p.n());
      })
      .def_property_readonly("speeds", [](const PyModel& p) {
        return std::vector<std::string>(p.info().speed_names, p.info().speed_names + p.n());
      })
      .def_property_readonly("loads", [](const PyModel& p) {
        return std::vector<std::string>(p.info().load_names, p.info().load_names + p.info().n_loads);
      })
      .def_property_readonly("t_end", [](const PyModel& p) { return p.scene().output.t_end; })
      .def_property_readonly("interval", [](const PyModel& p) { return p.scene().output.interval; })
      .def_property_readonly("rtol", [](const PyModel& p) { return p.scene().integrator.rtol; })
      .def_property_readonly("atol", [](const PyModel& p) { return p.scene().integrator.atol; })
      .def("mass", &PyModel::mass, py::arg("q"))
      .def("forcing", &PyModel::forcing, py::arg("t"), py::arg("q"), py::arg("u"))
      .def("kinematics", &PyModel::kinematics, py::arg("q"), py::arg("u"))
      .def("rhs", &PyModel::rhs, py::arg("t"), py::arg("x"))
      .def("initial_state", &PyModel::initial_state)
      .def("outputs", &PyModel::outputs, py::arg("t"), py::arg("x"));
  m.def("model", &make_model, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("overrides"));
  m.def("kernels", &kernels);
  register_linear(m);
#ifdef FLEXKANE_PYTHON_HAVE_GENERATOR
  m.def("generate", &generate, py::arg("variant"), py::arg("stretch"), py::arg("bending"), py::arg("loads"),
        py::arg("out"));
  m.attr("has_generator") = true;
#else
  m.attr("has_generator") = false;
#endif
#ifdef FLEXKANE_PYTHON_HAVE_STABILITY
  m.def("stability", &stability_sweep, py::arg("load"), py::arg("options"));
#endif
  m.attr("has_fe") = has_fe();
  m.attr("max_modes") = kMaxModes;
  m.attr("version") = FLEXKANE_VERSION;
}
