// flexkane._flexkane.linearize: the Python side of `flexkane linearize` (issue 26,
// docs/linear.md), registered from module.cpp. The run and the Newton iterations release the
// GIL; bad input raises ValueError with the message the command line gives, naming the keyword.
#include "flexkane/linear.hpp"

#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/scene_io.hpp"

namespace py = pybind11;
using namespace flexkane;

namespace {

const std::set<std::string> kLinearizeOverrides{"method", "stretch", "bending", "rtol", "t_end", "elements"};

std::vector<SceneOverride> linearize_overrides(const py::dict& kw) {
  struct Key {
    const char* name;
    const char* key;
    enum { integer, real, text } type;
  };
  static const Key keys[] = {
      {"method", "model.method", Key::text},      {"stretch", "model.stretch", Key::integer},
      {"bending", "model.bending", Key::integer}, {"rtol", "integrator.rtol", Key::real},
      {"t_end", "output.t_end", Key::real},       {"elements", "fe.elements", Key::integer}};
  for (const auto& item : kw) {
    const std::string name = py::str(item.first);
    if (!kLinearizeOverrides.count(name)) {
      std::string list;
      for (const auto& k : kLinearizeOverrides) list += (list.empty() ? "" : ", ") + k;
      throw py::value_error("linearize: unknown keyword '" + name + "'; expected at, steady, out or one of " +
                            list);
    }
  }
  std::vector<SceneOverride> out;
  for (const Key& k : keys) {
    if (!kw.contains(k.name)) continue;
    SceneOverride o{k.key, k.name, std::string()};
    const py::handle v = kw[k.name];
    try {
      if (k.type == Key::integer) {
        if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) throw py::cast_error();
        o.value = static_cast<std::int64_t>(v.cast<long long>());
      }
      if (k.type == Key::real) o.value = v.cast<double>();
      if (k.type == Key::text) o.value = v.cast<std::string>();
    } catch (const py::cast_error&) {
      throw py::value_error(std::string(k.name) + ": expected " +
                            (k.type == Key::integer ? "an integer"
                             : k.type == Key::real  ? "a number"
                                                    : "a string") +
                            "; got " + py::str(v).cast<std::string>());
    }
    out.push_back(std::move(o));
  }
  return out;
}

py::array_t<double> matrix(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto d = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) d(r, c) = m(r, c);
  return a;
}

py::list modes(const std::vector<linear::Mode>& list, const std::vector<double>& stations) {
  py::list out;
  for (const linear::Mode& m : list) {
    py::dict d;
    d["number"] = m.number;
    d["kind"] = m.kind;
    d["order"] = m.order;
    d["eigenvalue"] = m.eigenvalue;
    d["oscillating"] = m.oscillating;
    d["frequency"] = m.frequency;
    d["frequency_hz"] = m.frequency / (2 * M_PI);
    d["natural"] = m.natural;
    d["damping_ratio"] = m.damping_ratio;
    d["x"] = stations;
    d["lateral"] = m.lateral;
    d["axial"] = m.axial;
    out.append(d);
  }
  return out;
}

// linearize(source, is_path, name, at (None or a number), steady, overrides, out)
py::dict linearize(const std::string& source, bool is_path, const std::string& name, const py::object& at,
                   bool steady, const py::dict& overrides, const std::string& out) {
  Scene scene;
  linear::LinearizeOptions opt;
  opt.at_origin = "at";
  opt.steady_origin = "steady";
  opt.method_origin = "method";
  try {
    const std::vector<SceneOverride> given = linearize_overrides(overrides);
    scene = is_path ? load_scene(source, given) : parse_scene(source, name, given);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  if (!at.is_none()) {
    if (py::isinstance<py::bool_>(at))
      throw py::value_error("at: expected a time in s; got " + py::str(at).cast<std::string>());
    try {
      opt.at = at.cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error("at: expected a time in s; got " + py::str(at).cast<std::string>());
    }
  }
  opt.steady = steady;
  linear::LinearModel lm;
  std::vector<linear::FeSpin> fe;
  try {
    py::gil_scoped_release release;
    lm = linear::linearize(scene, opt);
    // The FE about the same steady spin (with the scene's loads) beside a modal method's.
    if (lm.point.kind == linear::PointKind::steady_prescribed && lm.method != "fe" && linear::have_fe()) {
      Scene s = scene;
      s.method = Method::fe;
      fe.push_back(linear::as_fe_spin(linear::linearize(s, opt)));
    }
    if (!out.empty()) linear::write_linear_model(out, lm, fe);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  } catch (const ModelError& e) {
    throw py::value_error(name + ": " + e.what());
  } catch (const KernelError& e) {
    throw py::value_error(e.what());
  }
  py::dict d;
  d["A"] = matrix(lm.A);
  d["B"] = matrix(lm.B);
  d["C"] = matrix(lm.C);
  d["D"] = matrix(lm.D);
  d["state_names"] = lm.state_names;
  d["state_units"] = lm.state_units;
  d["input_names"] = lm.input_names;
  d["input_units"] = lm.input_units;
  d["output_names"] = lm.output_names;
  d["output_units"] = lm.output_units;
  py::array_t<std::complex<double>> ev(lm.eigenvalues.size());
  for (Eigen::Index k = 0; k < lm.eigenvalues.size(); ++k) ev.mutable_at(k) = lm.eigenvalues[k];
  d["eigenvalues"] = ev;
  d["modes"] = modes(lm.modes, lm.stations);
  py::list fe_modes;
  for (const linear::FeSpin& f : fe) fe_modes.append(modes(f.modes, f.stations));
  d["fe_modes"] = fe_modes;
  const linear::OperatingPoint& p = lm.point;
  nlohmann::json point = {{"kind", linear::point_kind_name(p.kind)},
                          {"how", p.how},
                          {"t", p.t},
                          {"omega", p.omega},
                          {"state", p.state},
                          {"inputs", p.inputs},
                          {"residual", p.residual},
                          {"iterations", p.iterations}};
  d["point_json"] = point.dump();
  d["method"] = lm.method;
  d["model"] = lm.model;
  d["notes"] = lm.notes;
  return d;
}

}  // namespace

void register_linear(py::module_& m) {
  m.def("linearize", &linearize, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("at"),
        py::arg("steady"), py::arg("overrides"), py::arg("out"));
}
