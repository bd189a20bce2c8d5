#include "flexkane/run.hpp"

#include "flexkane/deformed_shape.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene_io.hpp"
// The one place that knows whether this build has the FE reference.
#ifdef FLEXKANE_HAVE_FE
#include "flexkane/fe.hpp"
#endif

namespace flexkane {

bool has_fe() {
#ifdef FLEXKANE_HAVE_FE
  return true;
#else
  return false;
#endif
}

#ifndef FLEXKANE_HAVE_FE
namespace {
[[noreturn]] void no_fe() { throw EnvironmentError("method fe: this build has no FE reference"); }
}  // namespace
#endif

void take_model_from_kernel_set(Scene& scene, const SimulateOptions& options) {
  if (options.model) return;
  const bool from_outside = !options.kernel_directory.empty();
  const std::string& dir = from_outside ? options.kernel_directory : scene.kernel_directory;
  if (dir.empty()) return;
  const fk_model_info& info = load_kernel_directory(dir, options.kernels);
  const Method method = method_of(parse_variant(info.variant));
  const std::string holds = std::string(info.variant) + " " + std::to_string(info.n_stretch) + "x" + std::to_string(info.n_bending);
  const auto agree = [&](const std::string& key, bool same, const std::string& given) {
    if (same) return;
    const std::string what = "the kernel set " + dir + " is " + holds + "; this gives " + given +
                             " (leave it out: the set decides the method and the mode counts)";
    if (const auto it = scene.key_origins.find(key); it != scene.key_origins.end()) throw SceneError(it->second, 0, "", what);
    if (const auto it = scene.key_lines.find(key); it != scene.key_lines.end() && !from_outside)
      throw SceneError(scene.file, it->second, key, what);
  };
  agree("model.method", scene.method == method, "method " + to_string(scene.method));
  agree("model.stretch", scene.stretch == info.n_stretch, std::to_string(scene.stretch) + " stretch modes");
  agree("model.bending", scene.bending == info.n_bending, std::to_string(scene.bending) + " bending modes");
  scene.method = method;
  scene.stretch = info.n_stretch;
  scene.bending = info.n_bending;
  validate_scene(scene);  // the set's model with the scene's other settings (a treatment, ...)
}

RunResult run(const Scene& scene, const SimulateOptions& options) {
  if (scene.method != Method::fe) return simulate_modal(scene, options);
  if (options.model || !options.kernel_directory.empty())
    throw ModelError("a kernel set is a modal model; it cannot go with method fe");
#ifdef FLEXKANE_HAVE_FE
  fe::Options o;
  o.scheme = scene.fe.scheme;
  o.keep_states = options.keep_states;
  o.progress = options.progress;
  o.measure_interpolation = options.measure_interpolation;
  o.keep_interrupted = options.keep_interrupted;
  return fe::simulate(scene, o);
#else
  no_fe();
#endif
}

std::vector<BeamPoints> deformed_shapes(const Scene& scene, const RunResult& run, int points,
                                        const KernelOptions& kernels) {
  if (points < 2) throw PreconditionError("a shape needs at least two points along the beam");
  if (run.states.size() != run.history.rows.size())
    throw PreconditionError("the run kept no states (simulate with keep_states) to draw its shape from");
  const double L = scene.beam.L;
  std::vector<BeamPoints> shapes;
  if (scene.method == Method::fe) {
#ifdef FLEXKANE_HAVE_FE
    // The FE's own interpolation between its nodes (cubic Hermite in position and slope).
    const fe::Model model = fe::scene_model(scene);
    for (const auto& q : run.states) {
      const Eigen::Map<const Eigen::VectorXd> qv(q.data(), static_cast<Eigen::Index>(q.size()));
      BeamPoints pts;
      for (int k = 0; k < points; ++k) {
        const Eigen::Vector2d r = model.position(qv, L * k / (points - 1));
        pts.emplace_back(r[0], r[1]);
      }
      shapes.push_back(std::move(pts));
    }
    return shapes;
#else
    no_fe();
#endif
  }
  // The model's own kinematics (u1 = s - 1/2 int (u2')^2 for the present variants), with the
  // kernel set the run used: the shipped or on-demand one, or `simulate --kernel DIR`'s.
  const std::string kernel_dir = run.extra.value("kernel_directory", std::string());
  const fk_model_info& info = kernel_dir.empty() ? find_kernel(kernel_request(scene), kernels)
                                                 : load_kernel_directory(kernel_dir, kernel_request(scene), kernels);
  const auto family = make_mode_family(scene, info.n_bending);  // the run's: its scene's, for its set
  for (const auto& y : run.states) shapes.push_back(deformed_shape(*family, info, y, L, points));
  return shapes;
}

}  // namespace flexkane
