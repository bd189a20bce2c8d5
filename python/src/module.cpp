// flexkane._flexkane: the C++ side of the Python module (python/flexkane/__init__.py is the
// user-facing side). Runs release the GIL, so that Python threads can run several scenes at
// once. Bad input raises ValueError with the message the command line prints after
// "flexkane: " (or "flexkane <command>: "); a failed integration is a result with ok False.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/run.hpp"
#ifdef FLEXKANE_PYTHON_HAVE_STABILITY
#include "flexkane/stability.hpp"
#endif
#ifdef FLEXKANE_PYTHON_HAVE_GENERATOR
#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#endif

namespace py = pybind11;
using namespace flexkane;

namespace {

// A keyword argument's value as T, or ValueError naming the keyword and the type expected.
template <class T>
T keyword(const py::dict& kw, const char* name, const char* expected) {
  try {
    return kw[name].cast<T>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": expected " + expected + "; got " +
                          py::str(kw[name]).cast<std::string>());
  }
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

// The command line's `simulate` flags, by their Python names (--fe-step is fe_step, ...).
const std::set<std::string> kSimulateOverrides{"method", "stretch", "bending", "stretch_treatment", "rtol",
                                               "stepper", "mass_solve", "elements", "fe_step", "fe_scheme", "t_end",
                                               "kernel"};

// The overrides as the command line gives them: read and checked with the scene file's values,
// and named by their flags in messages (the command line's message, word for word).
std::vector<SceneOverride> scene_overrides(const py::dict& kw) {
  refuse_unknown(kw, kSimulateOverrides, "simulate");
  struct Key {
    const char* name;
    const char* key;
    const char* flag;
    enum { integer, real, text } type;
  };
  static const Key keys[] = {{"method", "model.method", "--method", Key::text},
                             {"stretch", "model.stretch", "--stretch", Key::integer},
                             {"bending", "model.bending", "--bending", Key::integer},
                             {"stretch_treatment", "model.stretch_treatment", "--stretch-treatment", Key::text},
                             {"rtol", "integrator.rtol", "--rtol", Key::real},
                             {"stepper", "integrator.stepper", "--stepper", Key::text},
                             {"mass_solve", "integrator.mass_solve", "--mass-solve", Key::text},
                             {"elements", "fe.elements", "--elements", Key::integer},
                             {"fe_step", "fe.time_step", "--fe-step", Key::real},
                             {"fe_scheme", "fe.scheme", "--fe-scheme", Key::text},
                             {"t_end", "output.t_end", "--t-end", Key::real}};
  std::vector<SceneOverride> out;
  for (const Key& k : keys) {
    if (!kw.contains(k.name)) continue;
    SceneOverride o{k.key, k.flag, std::string()};
    if (k.type == Key::integer) o.value = static_cast<std::int64_t>(keyword<long long>(kw, k.name, "an integer"));
    if (k.type == Key::real) o.value = keyword<double>(kw, k.name, "a number");
    if (k.type == Key::text) o.value = keyword<std::string>(kw, k.name, "a string");
    out.push_back(std::move(o));
  }
  return out;  // kernel is not the scene's: simulate() reads it.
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

// simulate(source, is_path, name, overrides, out): a scene from a file or from TOML text (name:
// what messages call it).
py::dict simulate(const std::string& source, bool is_path, const std::string& name, const py::dict& overrides,
                  const std::string& out) {
  Scene scene;
  std::string kernel;  // a kernel set written by generate(), as --kernel DIR
  try {
    const std::vector<SceneOverride> given = scene_overrides(overrides);
    scene = is_path ? load_scene(source, given) : parse_scene(source, name, given);
    if (overrides.contains("kernel")) {
      kernel = keyword<std::string>(overrides, "kernel", "a directory");
      if (scene.method == Method::fe) throw py::value_error("--kernel: a kernel set is one model; it cannot go with method fe");
    }
  } catch (const SceneError& e) {
    throw py::value_error(e.what());
  }
  RunResult result;
  try {
    py::gil_scoped_release release;  // held again when an exception reaches the handlers below
    SimulateOptions opt;
    opt.kernels = kernel_options();
    opt.kernel_directory = kernel;
    result = run(scene, opt);
  } catch (const KernelError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(name + ": " + e.what());
  }
  if (!out.empty()) {
    py::gil_scoped_release release;
    write_run(out, result);  // EnvironmentError naming the path -> RuntimeError
  }
  return run_result(result);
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
std::string generate(const std::string& variant, int stretch, int bending, const std::string& loads,
                     const std::string& out) {
  // The command line's checks of --stretch and --bending, word for word (runtime/cli/flags.cpp).
  if (stretch < 0 || stretch > 40)
    throw py::value_error("--stretch: expected stretch modes mu1, 0..40; got " + std::to_string(stretch));
  if (bending < 1 || bending > 40)
    throw py::value_error("--bending: expected bending modes mu2, 1..40; got " + std::to_string(bending));
  try {
    py::gil_scoped_release release;
    return gen::generate(variant, stretch, bending, loads, out);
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

py::dict stability_sweep(const std::string& load, const py::dict& kw) {
  using namespace flexkane::stability;
  refuse_unknown(kw, kStabilityOptions, "stability");
  StabilitySpec spec;
  StabilityOptions opt;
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
  if (kw.contains("fe_scheme")) spec.fe.scheme = keyword<std::string>(kw, "fe_scheme", "a scheme name");
  if (kw.contains("bisect")) spec.bisect = keyword<bool>(kw, "bisect", "True or False");
  if (kw.contains("threads")) {
    opt.threads = keyword<int>(kw, "threads", "an integer");
    if (opt.threads < 1) throw py::value_error("--threads: expected N >= 1; got " + std::to_string(opt.threads));
  }
  // The mechanism runs are the charts' business; off unless asked for.
  opt.mechanism = kw.contains("mechanism") ? keyword<bool>(kw, "mechanism", "True or False") : false;
  const std::string out = kw.contains("out") ? keyword<std::string>(kw, "out", "a directory") : std::string();
  const bool charts = kw.contains("charts") ? keyword<bool>(kw, "charts", "True or False") : false;
  opt.kernels = kernel_options();

  StabilityResult r;
  try {
    py::gil_scoped_release release;
    r = run_stability(spec, opt);
  } catch (const InputError& e) {  // the spec's checks, as the command line's
    throw py::value_error(e.what());
  } catch (const ModelError& e) {
    throw py::value_error(e.what());
  } catch (const KernelError& e) {
    throw py::value_error(e.what());
  }
  if (!out.empty()) {
    py::gil_scoped_release release;
    write_stability(out, r, charts);
  }

  const std::size_t n = r.cells.size(), m = r.boundary.size();
  auto column = [](std::size_t size) { return py::array_t<double>(static_cast<py::ssize_t>(size)); };
  py::array_t<double> eta = column(n), load_value = column(n), t_end = column(n), t_fail = column(n),
                      det = column(n), rcond = column(n), tip = column(n);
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

  py::array_t<double> b_eta = column(m), critical = column(m), lo = column(m), hi = column(m);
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

  py::dict result;
  result["cells"] = cells;
  result["boundary"] = boundary;
  result["spec_json"] = to_json(r.spec).dump();
  result["wall_s"] = r.wall_s;
  result["threads"] = r.threads;
  return result;
}
#endif

}  // namespace

PYBIND11_MODULE(_flexkane, m) {
  m.doc() = "flexkane's C++ runtime (use the flexkane package, not this module)";
  gsl_errors_off();
  m.def("simulate", &simulate, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("overrides"), py::arg("out"));
  m.def("kernels", &kernels);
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
  m.attr("version") = FLEXKANE_VERSION;
}
