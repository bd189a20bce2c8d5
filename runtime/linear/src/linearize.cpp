// The linear model of a scene about an operating point (flexkane/linear.hpp, docs/linear.md).
#include <cmath>
#include <cstring>
#include <sstream>

#include "flexkane/errors.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/load_unit.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/motion.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/run.hpp"
#include "flexkane/simulate.hpp"
#include "messages.hpp"
#include "steady.hpp"

namespace flexkane::linear {

const char* point_kind_name(PointKind kind) {
  switch (kind) {
    case PointKind::at_time:
      return "at_time";
    case PointKind::steady_prescribed:
      return "steady_prescribed";
    case PointKind::steady_free:
      return "steady_free";
  }
  return "?";
}

namespace {

// The method's origin for messages: the flag that set it, else the scene file's key.
[[noreturn]] void bad_method(const Scene& scene, const std::string& what) {
  const auto flag = scene.key_origins.find("model.method");
  if (flag != scene.key_origins.end()) bad(flag->second, what);
  const auto line = scene.key_lines.find("model.method");
  throw InputError(scene.file, line == scene.key_lines.end() ? 0 : line->second, "model.method", what);
}

const fk_model_info& kernels_for(const Scene& scene, const KernelOptions& options) {
  const ModelId request = kernel_request(scene, true);
  return scene.kernel_directory.empty() ? find_kernel(request, options)
                                        : load_kernel_directory(scene.kernel_directory, request, options);
}

// The kernel's load slot of each of the scene's loads (KernelLoads' mapping: T, Ra1, ... ).
std::vector<int> load_slots(const fk_model_info& info, const Scene& scene) {
  std::vector<int> slots;
  for (const Load& l : scene.loads) {
    const char* name = kernel_load_slot(l);
    int slot = -1;
    for (int i = 0; i < info.n_loads; ++i)
      if (std::strcmp(info.load_names[i], name) == 0) slot = i;
    if (slot < 0)
      throw ModelError("load '" + l.name + "' needs the kernel term " + name + ", which " + info.model +
                       " lacks");
    slots.push_back(slot);
  }
  return slots;
}

// The state of the scene's run at T (s): the initial state for T = 0, else the run's sample at T.
std::vector<double> state_at(const fk_model_info& info, const Scene& scene, ModalSystem& model, double T,
                             const LinearizeOptions& options) {
  if (T == 0) {
    const std::vector<double> y0 = model.initial_state(scene);
    if (scene.motion.kind != Motion::Kind::prescribed) return y0;
    PrescribedSystem p(model, scene);
    const std::vector<double> yp = p.integrated_state(y0);
    return p.expand(0, yp.data());
  }
  Scene s = scene;
  s.output.t_end = T;
  s.output.interval = std::min(scene.output.interval, T);
  SimulateOptions o;
  o.kernels = options.kernels;
  o.keep_states = true;
  o.mass_health = false;
  const RunResult r = flexkane::run(s, o);
  if (!r.ok || r.states.empty())
    bad(options.at_origin, "expected a time inside the scene's run; the run fails before T = " + num(T) +
                               " s (" + r.reason + ")");
  (void)info;
  return r.states.back();
}

}  // namespace

// ---------------------------------------------------------------- the matrices

namespace {

struct Names {
  std::vector<std::string> names, units;
  void add(std::string n, std::string u) {
    names.push_back(std::move(n));
    units.push_back(std::move(u));
  }
};

std::string speed_unit(const fk_model_info& info, int i) { return i == info.n - 1 ? "rad/s" : "m/s"; }
std::string coordinate_unit(const fk_model_info& info, int i) { return i == info.n - 1 ? "rad" : "m"; }

// f at the point with load slot `slot` moved by +-1 (N m or N): the active forces are linear in
// the loads, so the half difference is df/dw exactly (up to rounding).
Eigen::VectorXd forcing_per_load(const fk_model_info& info, const std::vector<double>& c, double t,
                                 const std::vector<double>& y, std::vector<double> loads, int slot) {
  const int n = info.n;
  Eigen::VectorXd fp = Eigen::VectorXd::Zero(n), fm = Eigen::VectorXd::Zero(n);
  const double w = loads[slot];
  loads[slot] = w + 1;
  check_kernel_status(info, FK_KERNEL_forcing,
                      info.forcing(t, y.data(), y.data() + n, loads.data(), c.data(), fp.data()));
  loads[slot] = w - 1;
  check_kernel_status(info, FK_KERNEL_forcing,
                      info.forcing(t, y.data(), y.data() + n, loads.data(), c.data(), fm.data()));
  return (fp - fm) / 2;
}

// tip_lateral, tip_axial (m, in frame A) at the state y.
std::vector<double> tip_outputs_at(const fk_model_info& info, const std::vector<double>& c,
                                   const std::vector<double>& y) {
  double o[FK_N_OUTPUTS] = {};
  check_kernel_status(info, FK_KERNEL_outputs, info.outputs(y.data(), y.data() + info.n, c.data(), o));
  return {o[FK_OUTPUT_TIP_LATERAL], o[FK_OUTPUT_TIP_AXIAL]};
}

// The outputs' rows by central differences of the outputs kernel in q (tip_lateral, tip_axial).
Eigen::MatrixXd tip_rows(const fk_model_info& info, const std::vector<double>& c,
                         const std::vector<double>& y, double L, int columns) {
  const int n = info.n;
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(2, columns);
  const double h = 1e-6 * L;
  for (int k = 0; k < columns; ++k) {
    std::vector<double> yp = y, ym = y;
    yp[k] += h;
    ym[k] -= h;
    double op[FK_N_OUTPUTS] = {}, om[FK_N_OUTPUTS] = {};
    check_kernel_status(info, FK_KERNEL_outputs, info.outputs(yp.data(), yp.data() + n, c.data(), op));
    check_kernel_status(info, FK_KERNEL_outputs, info.outputs(ym.data(), ym.data() + n, c.data(), om));
    rows(0, k) = (op[FK_OUTPUT_TIP_LATERAL] - om[FK_OUTPUT_TIP_LATERAL]) / (2 * h);
    rows(1, k) = (op[FK_OUTPUT_TIP_AXIAL] - om[FK_OUTPUT_TIP_AXIAL]) / (2 * h);
  }
  return rows;
}

void free_matrices(LinearModel& lm, const fk_model_info& info, ModalSystem& model, const Scene& scene,
                   const std::vector<int>& slots) {
  const int n = info.n, N = 2 * n;
  const OperatingPoint& p = lm.point;
  std::vector<double> dfdy(static_cast<std::size_t>(N * N)), dfdt(N);
  if (model.jacobian(p.t, p.state.data(), dfdy.data(), dfdt.data()) != 0)
    throw ModelError("the model has no Jacobian at the operating point: " + model.failure().reason);
  lm.A =
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(dfdy.data(), N, N);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  check_kernel_status(info, FK_KERNEL_mass, info.mass(p.state.data(), model.constants().data(), M.data()));
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  std::vector<double> loads(std::max(1, info.n_loads), 0.0);
  model.loads_at(p.t, loads.data());
  lm.B = Eigen::MatrixXd::Zero(N, static_cast<int>(slots.size()));
  for (std::size_t j = 0; j < slots.size(); ++j)
    lm.B.col(static_cast<int>(j)).tail(n) =
        lu.solve(forcing_per_load(info, model.constants(), p.t, p.state, loads, slots[j]));
  lm.C = Eigen::MatrixXd::Zero(6, N);
  lm.C.topRows(2) = tip_rows(info, model.constants(), p.state, scene.beam.L, N);
  const std::vector<double> tip = tip_outputs_at(info, model.constants(), p.state);
  lm.point.outputs = {tip[0], tip[1], p.state[n - 3], p.state[n - 2], p.state[n - 1], p.state[2 * n - 1]};
  lm.C(2, n - 3) = lm.C(3, n - 2) = lm.C(4, n - 1) = lm.C(5, 2 * n - 1) = 1;
  Names s, y;
  for (int i = 0; i < n; ++i) s.add(info.coordinate_names[i], coordinate_unit(info, i));
  for (int i = 0; i < n; ++i) s.add(info.speed_names[i], speed_unit(info, i));
  y.add("tip_lateral", "m");
  y.add("tip_axial", "m");
  y.add("x_left", "m");
  y.add("y_left", "m");
  y.add("theta", "rad");
  y.add("omega", "rad/s");
  lm.state_names = s.names, lm.state_units = s.units, lm.output_names = y.names, lm.output_units = y.units;
}

// The elastic rows under a prescribed motion (prescribed_system.hpp): M_ee qddot = f_e - M_er a_r,
// x = [q_e, qdot_e]; the rigid speeds and accelerations are given.
void prescribed_matrices(LinearModel& lm, const fk_model_info& info, ModalSystem& model, const Scene& scene,
                         const std::vector<int>& slots, const RigidMotion& rm) {
  const int n = info.n, m = n - 3;
  const OperatingPoint& p = lm.point;
  const double* q = p.state.data();
  const double* u = q + n;
  const std::vector<double>& c = model.constants();
  std::vector<double> loads(std::max(1, info.n_loads), 0.0);
  model.loads_at(p.t, loads.data());
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  a[n - 3] = rm.v1_dot, a[n - 2] = rm.v2_dot, a[n - 1] = rm.omega_dot;
  Eigen::MatrixXd JDM = Eigen::MatrixXd::Zero(n, 4 * n);
  check_kernel_status(info, FK_KERNEL_jacobians,
                      info.jacobians(p.t, q, u, loads.data(), c.data(), a.data(), JDM.data()));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  check_kernel_status(info, FK_KERNEL_forcing, info.forcing(p.t, q, u, loads.data(), c.data(), f.data()));
  const Eigen::MatrixXd M = JDM.rightCols(n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M.topLeftCorner(m, m));
  a.head(m) = lu.solve(f.head(m) - M.block(0, m, m, 3) * a.tail(3));  // qddot at the point
  JDM.setZero();
  check_kernel_status(info, FK_KERNEL_jacobians,
                      info.jacobians(p.t, q, u, loads.data(), c.data(), a.data(), JDM.data()));
  const Eigen::MatrixXd dq = JDM.block(0, 0, m, m) - JDM.block(0, 2 * n, m, m);  // df_e/dq_e - d(M a)_e/dq_e
  const Eigen::MatrixXd du = JDM.block(0, n, m, m);
  lm.A = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  lm.A.topRightCorner(m, m).setIdentity();
  lm.A.bottomLeftCorner(m, m) = lu.solve(dq);
  lm.A.bottomRightCorner(m, m) = lu.solve(du);
  lm.B = Eigen::MatrixXd::Zero(2 * m, static_cast<int>(slots.size()));
  for (std::size_t j = 0; j < slots.size(); ++j)
    lm.B.col(static_cast<int>(j)).tail(m) =
        lu.solve(forcing_per_load(info, c, p.t, p.state, loads, slots[j]).head(m));
  // C over x = [q_e, qdot_e]: the tip outputs depend on q_e only.
  lm.C = Eigen::MatrixXd::Zero(2, 2 * m);
  lm.C.leftCols(m) = tip_rows(info, c, p.state, scene.beam.L, m);
  lm.point.outputs = tip_outputs_at(info, c, p.state);
  Names s, y;
  for (int i = 0; i < m; ++i) s.add(info.coordinate_names[i], "m");
  for (int i = 0; i < m; ++i) s.add(info.speed_names[i], "m/s");
  y.add("tip_lateral", "m");
  y.add("tip_axial", "m");
  lm.state_names = s.names, lm.state_units = s.units, lm.output_names = y.names, lm.output_units = y.units;
}

}  // namespace

// ---------------------------------------------------------------- linearize

LinearModel linearize(const Scene& scene, const LinearizeOptions& options) {
  if (!is_modal(scene.method) && scene.method != Method::fe)
    bad_method(scene, "method '" + to_string(scene.method) +
                          "' has no linear model; expected a modal method (present, present-sym, classical, "
                          "consistent or nonlinear) or fe");
  if (options.at && options.steady)
    bad(options.at_origin, "is an operating point of its own; it cannot go with " + options.steady_origin);
  const double T = options.at.value_or(0.0);
  if (options.at && !(std::isfinite(T) && T >= 0 && T <= scene.output.t_end))
    bad(options.at_origin, "expected a time of the scene's run, in [0, " + num(scene.output.t_end) +
                               "] s (output.t_end); got " + num(T));
  if (!(options.stations >= 2 && options.stations <= 100000))
    throw PreconditionError("linearize: stations must be in [2, 100000]");
  if (scene.method == Method::fe) {
    if (!have_fe()) bad_method(scene, "method 'fe': this build has no FE reference");
    if (options.steady) (void)steady_request(scene, options.steady_origin);  // its checks first
    return fe_linearize(scene, options);
  }
  const bool prescribed = scene.motion.kind == Motion::Kind::prescribed;
  // The steady point's own checks come before any kernel is made.
  SteadyRequest steady;
  if (options.steady) steady = steady_request(scene, options.steady_origin);
  const fk_model_info& info = kernels_for(scene, options.kernels);
  ModalSystem model(info, scene);
  LinearModel lm;
  lm.method = to_string(scene.method);
  lm.model = info.model;
  lm.stretch = info.n_stretch;
  lm.bending = info.n_bending;
  lm.prescribed = prescribed;
  lm.hub_radius = prescribed ? scene.motion.hub_radius : 0;
  OperatingPoint& p = lm.point;
  if (options.steady) {
    p = find_steady(info, model, scene, steady, options);
  } else {
    p.kind = PointKind::at_time;
    p.t = T;
    p.state = state_at(info, scene, model, T, options);
    p.omega = p.state[2 * info.n - 1];
    p.how =
        T == 0 ? "the scene's initial state (t = 0)" : "the state of the scene's run at t = " + num(T) + " s";
  }
  for (const Load& l : scene.loads) p.inputs.push_back(load_value(scene, l, p.t));
  const std::vector<int> slots = load_slots(info, scene);
  if (prescribed)
    prescribed_matrices(lm, info, model, scene, slots,
                        steady.prescribed ? steady.motion : PrescribedMotion(scene).at(p.t));
  else
    free_matrices(lm, info, model, scene, slots);
  for (const Load& l : scene.loads) {
    lm.input_names.push_back(l.name);
    lm.input_units.push_back(load_unit(l.kind));
  }
  lm.D = Eigen::MatrixXd::Zero(lm.C.rows(), lm.B.cols());
  if (scene.stretch_treatment == StretchTreatment::quasi_static)
    lm.notes.push_back(
        "the scene condenses the stretch modes (quasi-static); the linear model keeps them dynamic");
  if (p.kind == PointKind::at_time && T > 0)
    lm.notes.push_back("A is the tangent of the run's equations frozen at t = " + num(T) +
                       " s; along a changing run it holds for deviations over a short time");
  analyze(lm, info, model.family(), scene.beam.L, options.stations);
  return lm;
}

Eigen::MatrixXd central_difference_A(const fk_model_info& info, const Scene& scene, double t,
                                     const std::vector<double>& y) {
  ModalSystem model(info, scene);
  const int N = model.dimension();
  Eigen::MatrixXd A(N, N);
  std::vector<double> fp(N), fm(N);
  for (int k = 0; k < N; ++k) {
    std::vector<double> yp = y, ym = y;
    const double h = 1e-6 * std::max(1.0, std::abs(y[k]));
    yp[k] += h;
    ym[k] -= h;
    if (model.rhs(t, yp.data(), fp.data()) != 0 || model.rhs(t, ym.data(), fm.data()) != 0)
      throw ModelError("central differences: " + model.failure().reason);
    for (int r = 0; r < N; ++r) A(r, k) = (fp[r] - fm[r]) / (2 * h);
  }
  return A;
}

}  // namespace flexkane::linear
