#include "flexkane/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "flexkane/driver.hpp"
#include "flexkane/generalized_alpha.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/load_slots.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/pinned_system.hpp"
#include "flexkane/prescribed_system.hpp"
#include "flexkane/sampling.hpp"

namespace flexkane {

ModelId kernel_request(const Scene& scene, bool minimal_loads) {
  ModelId r;
  r.variant = variant_of(scene.method);
  r.n_stretch = scene.stretch;
  r.n_bending = scene.bending;
  if (minimal_loads) r.loads = {false, false, false};
  // Each load's slot (kernel_load_slot, modal_system.cpp) asks for the term that carries it.
  for (const Load& l : scene.loads) carry_slot(r.loads, kernel_load_slot(l));
  // Gravity and a tip body are terms of the kernels too (issue 27): only when the scene has them.
  r.loads.gravity = scene.gravity.present;
  r.tip = scene.tip.present;
  r.hub = scene.hub.present;
  r.damping = scene.damping.any();  // structural damping (issue 27, docs/damping.md)
  r.taper = scene.beam.tapered();  // issue 27: the properties inside the integrals
  return r;
}

namespace {

// A linked set, checked like any other and against the scene.
const fk_model_info& linked_kernel(const fk_model_info& info, const ModelId& request) {
  check_kernel_set(info);
  require_kernel_fits(info, request, "the linked kernel set fk_" + std::string(info.model) + "_info");
  return info;
}

void require_modal_method(const Scene& scene) {
  if (!is_modal(scene.method))
    throw PreconditionError("method '" + to_string(scene.method) + "' is not a modal method");
}

const gsl_odeiv2_step_type* stepper_type(const Scene& scene) {
  const Stepper stepper = scene.integrator.stepper == Stepper::automatic
                              ? default_stepper(scene.integrator.rtol, scene.stretch_treatment).stepper
                              : scene.integrator.stepper;
  return gsl_step_type(stepper);
}

StepLimits step_limits(const Integrator& in) {
  return {in.rtol, in.atol, in.first_step, in.step_floor, in.step_budget, in.step, in.rho_infinity};
}

// The kernels bound to the scene, and what the stepper integrates: the modal system itself, the
// one with its stretch modes condensed, or its elastic rows under a prescribed motion.
struct IntegratedModel {
  IntegratedModel(const fk_model_info& info, const Scene& scene)
      : model(info, scene, scene.integrator.mass_solve) {
    const bool driven = scene.motion.kind == Motion::Kind::prescribed;
    if (driven) prescribed = std::make_unique<PrescribedSystem>(model, scene);
    // Condensed under a prescribed motion too: then its elastic rows alone (modal_system.hpp).
    if (scene.stretch_treatment == StretchTreatment::quasi_static)
      condensed = std::make_unique<CondensedStretch>(model, driven ? &scene : nullptr);
    if (scene.root.kind == Root::Kind::pinned) pinned = std::make_unique<PinnedSystem>(model, scene);
  }
  OdeSystem& system() {
    if (condensed) return *condensed;
    if (prescribed) return *prescribed;
    if (pinned) return *pinned;
    return model;
  }

  ModalSystem model;
  std::unique_ptr<CondensedStretch> condensed;    // null: the stretch modes are dynamic
  std::unique_ptr<PrescribedSystem> prescribed;   // null: free flight
  std::unique_ptr<PinnedSystem> pinned;           // null: the root is free
};

// The samples of a modal run: the model state behind the integrated one, the kernels' outputs,
// and the mass matrix's health, whose rcond floor is a failure criterion checked at every sample.
class ModalSampler {
 public:
  ModalSampler(IntegratedModel& integrated, const Scene& scene, const SimulateOptions& options,
               RunResult& result)
      : model_(integrated.model),
        system_(integrated.system()),
        prescribed_(integrated.prescribed.get()),
        pinned_(integrated.pinned.get()),
        length_(scene.beam.L),
        options_(options),
        result_(result),
        recorder_(result.history,
                  {.mass_health = options.mass_health,
                   .mass_singular_value = options.mass_singular_value,
                   .drive = integrated.prescribed != nullptr},
                  SampleTimes{scene.output.t_end, scene.output.interval}.count()),
        state_(static_cast<std::size_t>(system_.model_dimension())) {}

  // Records the sample at t of the integrated state y. Returns the failure that ends the run
  // there (the model state not found, the outputs kernel failed, or the mass matrix below the
  // rcond floor or without a value), else none; a sample whose mass matrix fails its check is
  // still recorded (without a value: NaN health), one without outputs is not.
  Failure record(double t, const double* y) {
    if (system_.model_state(t, y, state_.data()) != 0) return system_.failure();
    const int n = model_.n();
    const double* q = state_.data();
    double out[FK_N_OUTPUTS];
    Sample s;
    s.t = t;
    bool healthy = false;
    // The outputs and the check (one kernel call where the set has mass_outputs, kernel_abi.h).
    if (const int status =
            model_.sample(t, q, out, &s.mass_det_ratio, &s.mass_rcond, options_.mass_health, &healthy);
        status != FK_OK)
      return kernel_failure(model_.info(), FK_KERNEL_outputs, status, t);
    s.x_left = q[n - 3];
    s.y_left = q[n - 2];
    s.theta = q[n - 1];
    s.omega = q[2 * n - 1];
    s.tip_lateral = out[FK_OUTPUT_TIP_LATERAL];
    s.tip_axial = out[FK_OUTPUT_TIP_AXIAL];
    s.momentum_n1 = out[FK_OUTPUT_MOMENTUM_N1];
    s.momentum_n2 = out[FK_OUTPUT_MOMENTUM_N2];
    s.angular_momentum = out[FK_OUTPUT_ANGULAR_MOMENTUM];
    s.kinetic_energy = out[FK_OUTPUT_KINETIC_ENERGY];
    // With gravity the kernels' entry holds its potential too; the root's spring is added here:
    // the column is then the whole potential energy (docs/systems.md).
    s.strain_energy = out[FK_OUTPUT_STRAIN_ENERGY];
    if (pinned_) s.strain_energy += pinned_->spring_energy(q);
    if (options_.mass_singular_value) s.mass_min_singular_value = model_.mass_smallest_singular_value(q);
    if (prescribed_) {
      // The drive from the model state (a condensed run integrates another state; its stretch
      // accelerations, zero, are what the elastic block gives there too); the work is the
      // integrated state's last entry in both.
      drive_state_ = prescribed_->integrated_state(state_);
      drive_state_.back() = y[system_.dimension() - 1];
      const DriveLoads d = prescribed_->drive(t, drive_state_.data());
      s.drive_torque = d.torque;
      s.drive_torque_root = d.torque_root;
      s.drive_force_a1 = d.force_a1;
      s.drive_force_a2 = d.force_a2;
      s.drive_work = drive_state_.back();
    }
    recorder_.record(s);
    if (options_.keep_states) result_.states.push_back(state_);
    if (prescribed_) {
      // Only M's elastic block is solved under a prescribed motion (constant for present and
      // classical): the whole M's health is recorded but ends no run. Nothing else stops a linear
      // model that has lost its stiffness (the classical method past its first bending
      // frequency): a tip deflection larger than the beam is no small deformation.
      if (!(std::abs(s.tip_lateral) <= length_)) {
        std::ostringstream o;
        o << "the tip deflection " << s.tip_lateral << " m exceeds the beam's length " << length_
          << " m: the small-deformation model has diverged";
        return {FailureKind::diverged, o.str(), t};
      }
      return {};
    }
    // A pinned run solves M's pinned block (checked at every evaluation): the whole M's health is
    // recorded but ends no run.
    if (!healthy && !pinned_) return {model_.failure().kind, model_.failure().reason, t};
    return {};
  }
  double last_time() const { return recorder_.last_time(); }

 private:
  ModalSystem& model_;
  OdeSystem& system_;
  PrescribedSystem* prescribed_;  // null: free flight
  PinnedSystem* pinned_;          // null: the root is free
  double length_;                 // m
  const SimulateOptions& options_;
  RunResult& result_;
  Recorder recorder_;
  std::vector<double> state_;
  std::vector<double> drive_state_;  // the prescribed system's state of a sample
};

// Where and why a run stopped: its failure (none: it reached the end time), and the last good
// state (t, y): the last accepted step's end, or the sample where a check failed.
struct Stop {
  Failure failure;
  double t = 0;
  std::vector<double> y;
  bool at_sample = false;  // the failure is a sample's check (the state (t, y) is recorded)
};

// The interpolation error at sample t of the driver's latest step, against a tight integration
// from the step's start: max over the components of |y - y_ref| / (atol + rtol |y_ref|).
class InterpolationCheck {
 public:
  explicit InterpolationCheck(const StepLimits& limits) : limits_(limits) {}
  void check(Driver& driver, double t, const double* y) {
    if (!(t > driver.t_start())) return;
    StepLimits tight = limits_;
    tight.rtol *= 1e-3;
    tight.atol *= 1e-3;
    tight.first_step = std::min(limits_.first_step, t - driver.t_start());
    Driver reference(driver.system(), gsl_step_type(Stepper::rk8pd), tight, driver.y_start(), driver.t_start(),
                     Interpolation::cubic, true);
    while (reference.t() < t)
      if (reference.step(t).failed()) return;
    double e = 0;
    for (std::size_t i = 0; i < reference.y().size(); ++i)
      e = std::max(
          e, std::abs(y[i] - reference.y()[i]) / (limits_.atol + limits_.rtol * std::abs(reference.y()[i])));
    errors_.push_back(e);
  }
  nlohmann::json summary() const {
    std::vector<double> e = errors_;
    std::sort(e.begin(), e.end());
    return {{"samples", e.size()},
            {"max", e.empty() ? 0.0 : e.back()},
            {"median", e.empty() ? 0.0 : e[e.size() / 2]},
            {"unit", "atol + rtol |y| (the step's tolerance)"}};
  }

 private:
  StepLimits limits_;
  std::vector<double> errors_;
};

// The modal method as the sampling loop steps it (sampling.hpp): the driver's accepted steps, its
// interpolation inside them, and the sampler's records; the state where a sample's check failed.
class ModalStepping : public SteppedMethod {
 public:
  ModalStepping(Driver& driver, ModalSampler& sampler, InterpolationCheck* check)
      : driver_(driver), sampler_(sampler), check_(check), y_(driver.y().size()) {}
  Failure step(double t_stop) override { return driver_.step(t_stop); }
  double t() const override { return driver_.t(); }
  long steps() const override { return driver_.steps(); }
  Failure sample(double ts, bool at_step_end) override {
    const double* ys = driver_.y().data();
    if (!at_step_end) {
      driver_.interpolate(ts, y_.data());
      ys = y_.data();
      if (check_) check_->check(driver_, ts, ys);
    }
    Failure f = sampler_.record(ts, ys);
    if (f.failed()) {
      failed_t_ = ts;
      failed_state_.assign(ys, ys + y_.size());
    }
    return f;
  }
  // Where and why the run stopped: the failed sample's state, else the last accepted step's.
  Stop stop(const SamplingEnd& end) const {
    if (end.at_sample) return {end.failure, failed_t_, failed_state_, true};
    if (!end.failure.failed()) return {};
    return {end.failure, driver_.t_accepted(), driver_.y_accepted(), false};
  }

 private:
  Driver& driver_;
  ModalSampler& sampler_;
  InterpolationCheck* check_;
  std::vector<double> y_, failed_state_;
  double failed_t_ = 0;
};

// The summary's method specifics, and on failure why, when and the state there.
void summarize(RunResult& result, const Scene& scene, const fk_model_info& info, IntegratedModel& integrated,
               Driver& driver, ModalSampler& sampler, const Stop& stop) {
  ModalSystem& model = integrated.model;
  OdeSystem& system = integrated.system();
  result.steps = driver.steps();
  result.rhs_evals = system.rhs_evaluations();
  result.ok = !stop.failure.failed();
  if (result.ok) {
    result.t_reached = scene.output.t_end;
  } else {
    result.failure = to_string(stop.failure.kind);
    result.signal = stop.failure.signal;
    std::ostringstream o;
    o << stop.failure.reason << " at t = " << stop.failure.t << " s";
    // A fixed step has no error estimate to shrink it: the likely cause, and what to change.
    if (scene.integrator.stepper == Stepper::generalized_alpha && scene.integrator.step > 0 &&
        stop.failure.kind != FailureKind::interrupted && stop.failure.kind != FailureKind::step_budget)
      o << " (generalized-alpha at a fixed step of " << scene.integrator.step
        << " s, which no error estimate controls; expected a smaller integrator.step, or 0 for the "
           "error-controlled step)";
    result.reason = o.str();
    result.t_reached = stop.t;
    // Keep what was computed: the last accepted state, if it is past the last sample.
    if (!stop.at_sample && stop.t > sampler.last_time()) sampler.record(stop.t, stop.y.data());
  }
  nlohmann::json& x = result.extra;
  x["stretch_modes"] = scene.stretch;
  x["bending_modes"] = scene.bending;
  x["model"] = info.model;
  x["kernel"] = find_shipped_kernel(info.model) ? "shipped" : "on-demand";
  describe_mode_family(scene, integrated.model.family(), x);
  x["stepper"] = driver.stepper_name();
  if (scene.integrator.stepper == Stepper::automatic)
    x["stepper_choice"] = {{"requested", "auto"},
                           {"chosen", driver.stepper_name()},
                           {"why", default_stepper(scene.integrator.rtol, scene.stretch_treatment).why}};
  x["rtol"] = scene.integrator.rtol;
  x["atol"] = scene.integrator.atol;
  x["dense_output"] = to_string(driver.interpolation());
  x["interpolation_evals"] = driver.interpolation_evaluations();
  x["mass_solve"] = to_string(model.mass_solve());
  x["jacobian_evals"] = model.jacobian_evaluations();
  if (driver.stepper_name() == "generalized-alpha") {
    const GeneralizedAlphaCounters c = generalized_alpha_counters(driver.gsl_step());
    x["generalized_alpha"] = {{"rho_infinity", scene.integrator.rho_infinity},
                              {"step", scene.integrator.step > 0 ? nlohmann::json(scene.integrator.step)
                                                                 : nlohmann::json("adaptive")},
                              {"newton_iterations", c.newton_iterations},
                              {"jacobians", c.jacobians},
                              {"factorizations", c.factorizations},
                              {"newton_failures", c.newton_failures}};
  }
  x["stretch_treatment"] = to_string(scene.stretch_treatment);
  x["motion"] = integrated.prescribed ? "prescribed" : "free";
  if (integrated.prescribed) x["hub_radius"] = scene.motion.hub_radius;
  x["root"] = integrated.pinned ? "pinned" : "free";
  if (scene.gravity.present) x["gravity"] = {scene.gravity.gx, scene.gravity.gy};
  if (scene.damping.any()) x["damping"] = {{"eta_EI", scene.damping.eta_EI}, {"ratios", scene.damping.ratios}};
  if (scene.tip.present)
    x["tip"] = {{"mass", scene.tip.mass}, {"inertia", scene.tip.inertia}, {"offset", scene.tip.offset}};
  if (scene.hub.present)
    x["hub"] = {{"mass", scene.hub.mass}, {"inertia", scene.hub.inertia}, {"radius", scene.hub.radius}};
  if (integrated.condensed) {
    x["condensed_newton_iterations"] = integrated.condensed->newton_iterations();
    x["condensed_factorizations"] = integrated.condensed->factorizations();
  }
  if (result.ok) return;
  x["t_failed"] = stop.failure.t;
  std::vector<double> state(static_cast<std::size_t>(system.model_dimension()));
  if (system.model_state(stop.t, stop.y.data(), state.data()) != 0) {
    x["state_at_failure"] = {{"unknown", system.failure().reason}};
    return;
  }
  const int n = model.n();
  double outputs[FK_N_OUTPUTS];
  double det = 0, rcond = 0;
  fk_kernel kernel = FK_KERNEL_outputs;
  int status = model.outputs(state.data(), outputs);
  if (status == FK_OK) {
    kernel = FK_KERNEL_mass;
    status = model.mass_health(state.data(), &det, &rcond);
  }
  if (status != FK_OK) {
    x["state_at_failure"] = {{"unknown", kernel_status_message(info, kernel, status)}};
    return;
  }
  x["state_at_failure"] = {{"theta", state[n - 1]},
                           {"w3", state[2 * n - 1]},
                           {"tip_lateral", outputs[FK_OUTPUT_TIP_LATERAL]},
                           {"tip_axial", outputs[FK_OUTPUT_TIP_AXIAL]},
                           {"mass_det_ratio", det},
                           {"mass_rcond", rcond}};
}

}  // namespace

RunResult simulate_modal(const Scene& scene, const SimulateOptions& options) {
  require_modal_method(scene);
  const gsl_odeiv2_step_type* stepper = stepper_type(scene);
  // Kernels carry the load terms the scene has (fewer operations per evaluation), or all three
  // end loads where made on demand (find_kernel).
  // --kernel (the options) overrides the scene's [model] kernel.
  // A linked set (the options) comes first.
  const std::string& kernel_directory = options.model                      ? std::string()
                                        : options.kernel_directory.empty() ? scene.kernel_directory
                                                                           : options.kernel_directory;
  const ModelId request = kernel_request(scene, true);
  const fk_model_info& info = options.model             ? linked_kernel(*options.model, request)
                              : kernel_directory.empty() ? find_kernel(request, options.kernels)
                                                         : load_kernel_directory(kernel_directory, request, options.kernels);
  // A whole run's time, like the FE's: the model's set-up (modal integrals, M0^-1) and the
  // integration; not the kernel's lookup, which may compile one on first use.
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  IntegratedModel integrated(info, scene);
  OdeSystem& system = integrated.system();
  Driver driver(system, stepper, step_limits(scene.integrator),
                system.integrated_state(integrated.model.initial_state(scene)), 0, options.interpolation);
  RunResult result;
  result.method = to_string(scene.method);
  ModalSampler sampler(integrated, scene, options, result);
  std::unique_ptr<InterpolationCheck> check;
  if (options.measure_interpolation)
    check = std::make_unique<InterpolationCheck>(step_limits(scene.integrator));
  ModalStepping stepping(driver, sampler, check.get());
  const Stop stop = stepping.stop(step_and_sample(
      stepping, scene,
      {.stop_at_samples = driver.interpolation() == Interpolation::none,
       .keep_interrupted = options.keep_interrupted,
       .progress = options.progress}));
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.cpu_s = thread_cpu_seconds() - cpu0;
  summarize(result, scene, info, integrated, driver, sampler, stop);
  if (check) result.extra["interpolation_error"] = check->summary();
  if (options.model && options.model != find_shipped_kernel(info.model)) result.extra["kernel"] = "linked";
  if (!kernel_directory.empty()) {
    result.extra["kernel"] = "directory";
    result.extra["kernel_directory"] = kernel_directory;
  }
  return result;
}


}  // namespace flexkane
