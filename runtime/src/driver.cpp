#include "flexkane/driver.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <Eigen/Dense>
#include <cmath>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "flexkane/errors.hpp"
#include "flexkane/generalized_alpha.hpp"
#include "flexkane/sdirk.hpp"

namespace flexkane {

void gsl_errors_off() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

const gsl_odeiv2_step_type* gsl_step_type(Stepper stepper) {
  switch (stepper) {
    case Stepper::rkf45: return gsl_odeiv2_step_rkf45;
    case Stepper::rkck: return gsl_odeiv2_step_rkck;
    case Stepper::rk8pd: return gsl_odeiv2_step_rk8pd;
    case Stepper::rk4imp: return gsl_odeiv2_step_rk4imp;
    case Stepper::msbdf: return gsl_odeiv2_step_msbdf;
    case Stepper::bsimp: return gsl_odeiv2_step_bsimp;
    case Stepper::sdirk4: return sdirk4_step_type();
    case Stepper::generalized_alpha:
      return generalized_alpha_step_type();
    case Stepper::automatic: break;
  }
  return nullptr;
}

StepperChoice default_stepper(double rtol, StretchTreatment stretch_treatment) {
  // Chosen from the work-precision fronts of the four paper scenes (docs/stepper_choice.md has
  // the measurements): with dynamic stretch modes Problem 1's axial modes bound every explicit
  // step by stability, and rk8pd's 13 stages buy the longest stable step, at the least CPU time
  // and the smallest error. With the stretch modes condensed the steps follow the motion: rkck
  // is the cheapest at tight tolerances, with rkf45's error; at loose ones rkf45 fails on
  // Problem 2 and rkck is far less accurate than rk8pd on Problem 1 case 3.
  if (stretch_treatment == StretchTreatment::quasi_static && rtol < 1e-5)
    return {Stepper::rkck,
            "condensed stretch at rtol below 1e-5: rkck was the fastest on the paper scenes' work-precision "
            "fronts, with rkf45's accuracy (docs/stepper_choice.md)"};
  if (stretch_treatment == StretchTreatment::quasi_static)
    return {Stepper::rk8pd,
            "condensed stretch at rtol 1e-5 or more: rk8pd was the fastest for its accuracy on the paper scenes' "
            "work-precision fronts, where rkf45 fails on Problem 2 (docs/stepper_choice.md)"};
  return {Stepper::rk8pd,
          "dynamic stretch modes: their high axial frequencies bound the step by stability, and rk8pd was the "
          "fastest at every rtol from 1e-4 to 1e-10 on the paper scenes' work-precision fronts "
          "(docs/stepper_choice.md)"};
}

// What GSL's callbacks reach: the system, and the exception an evaluation threw, if any. Not in
// the anonymous namespace: Driver::Gsl holds one (-Wsubobject-linkage in a unity unit).
namespace driver_detail {
struct CallbackContext {
  OdeSystem* system;
  std::exception_ptr error;
};
}  // namespace driver_detail

namespace {
using driver_detail::CallbackContext;

// C callbacks: no exception crosses them. OdeSystem::rhs records its failures and returns -1;
// anything it throws all the same (std::bad_alloc) is kept here, GSL is told GSL_EBADFUNC (it
// stops at once) and Driver::step rethrows it. A failed evaluation is recoverable (GSL_FAILURE,
// not GSL_EBADFUNC): it may be a trial stage of a step too long for the trajectory, so GSL
// rejects the step and retries with half of it. The run fails only when the accepted states
// themselves approach the failure, which the driver sees as the step collapsing under it
// (docs/spec.md: the mass matrix going singular along the trajectory).
template <class Evaluate>
int guarded(void* params, Evaluate evaluate) noexcept {
  auto* context = static_cast<CallbackContext*>(params);
  try {
    return evaluate(*context->system) == 0 ? GSL_SUCCESS : GSL_FAILURE;
  } catch (...) {
    context->error = std::current_exception();
    return GSL_EBADFUNC;
  }
}

int rhs_callback(double t, const double y[], double dydt[], void* params) {
  return guarded(params, [&](OdeSystem& s) { return s.rhs(t, y, dydt); });
}

int jacobian_callback(double t, const double y[], double* dfdy, double dfdt[], void* params) {
  return guarded(params, [&](OdeSystem& s) { return s.jacobian(t, y, dfdy, dfdt); });
}

// A detached driver's evaluations leave the integration state of the system alone.
int detached_rhs_callback(double t, const double y[], double dydt[], void* params) {
  return guarded(params, [&](OdeSystem& s) { return s.rhs_for_output(t, y, dydt); });
}

}  // namespace

struct Driver::Gsl {
  CallbackContext context;
  gsl_odeiv2_system system;
  gsl_odeiv2_driver* driver = nullptr;
  ~Gsl() {
    if (driver) gsl_odeiv2_driver_free(driver);
  }
};

std::string to_string(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::automatic:
      return "auto";
    case Interpolation::cubic:
      return "cubic Hermite";
    case Interpolation::quintic:
      return "quintic Hermite over two steps";
    case Interpolation::extended:
      return "quintic Hermite refined by two interior derivatives, twice";
    case Interpolation::none:
      return "none (steps stop at the samples)";
  }
  return "?";
}

Interpolation interpolation_for(const std::string& stepper) {
  // From the paper scenes (docs/dense_output.md has the measurements): the two-step quintic is
  // within a few tolerances for rkf45, rkck, msbdf and rk4imp; rk8pd's steps need the interior
  // derivatives; bsimp's long steps are beyond any of them.
  if (stepper == "rk8pd") return Interpolation::extended;
  if (stepper == "bsimp") return Interpolation::none;
  // A second-order method: cubic Hermite from the step's ends is within its own error.
  if (stepper == "generalized-alpha") return Interpolation::cubic;
  return Interpolation::quintic;
}

Driver::Driver(OdeSystem& system, const gsl_odeiv2_step_type* type, const StepLimits& limits,
               std::vector<double> y0, double t0, Interpolation interpolation, bool detached)
    : system_(system),
      limits_(limits),
      interpolation_(interpolation),
      gsl_(std::make_unique<Gsl>()),
      y_(std::move(y0)),
      y_accepted_(y_),
      t_(t0),
      t_accepted_(t0),
      step_size_(limits.first_step),
      t0_(t0),
      tp_(t0) {
  gsl_errors_off();
  gsl_->context.system = &system_;
  if (static_cast<int>(y_.size()) != system.dimension())
    throw PreconditionError("the initial state does not fit the integrated system");
  if (interpolation_ == Interpolation::automatic) interpolation_ = interpolation_for(type->name);
  gsl_->system = {detached ? detached_rhs_callback : rhs_callback, jacobian_callback,
                  static_cast<std::size_t>(system.dimension()), &gsl_->context};
  // GSL's driver ties step, control and evolve together (msbdf and rk4imp need that); we still
  // step with evolve_apply ourselves, to stop at breakpoints and check the floor and budget.
  gsl_->driver =
      gsl_odeiv2_driver_alloc_y_new(&gsl_->system, type, limits.first_step, limits.atol, limits.rtol);
  if (!gsl_->driver) throw EnvironmentError("GSL could not allocate the integrator");
  y0_ = f0_ = f1_ = yp_ = fp_ = y_;
  if (type == generalized_alpha_step_type()) {
    // The second-order form needs y = [q, u, w] with qdot = u (or the planar pose's kinematics)
    // and w quadratures.
    const int pose = system.planar_pose_index(), quadratures = system.quadrature_rows();
    if (pose < -1 || quadratures < 0 || (system.dimension() - quadratures) % 2 != 0)
      throw ModelError(
          "the generalized-alpha stepper integrates states [q, u] of second order (with "
          "quadratures); this system's state is not one: choose another stepper");
    // Newton on the mass form where the system has one (M factorized once a step, not at every
    // evaluation).
    OdeSystem* mass_form = quadratures == 0 && system.has_mass_form() ? &system : nullptr;
    configure_generalized_alpha(gsl_->driver->s, {limits.rho_infinity, pose, quadratures, mass_form});
  } else if (limits.fixed_step > 0) {
    throw PreconditionError("a fixed step is for the generalized-alpha stepper only");
  }
}

Driver::~Driver() = default;

std::string Driver::stepper_name() const { return gsl_->driver->s->type->name; }

const gsl_odeiv2_step* Driver::gsl_step() const { return gsl_->driver->s; }

// The step's status: evolve's own (the step follows the control), or at a fixed step h (shortened
// to t_stop) evolve's fixed step without control. Generalized-alpha restarts its
// pseudo-acceleration after a stop (a load breakpoint, where F has a kink).
int Driver::apply(double t_stop) {
  gsl_odeiv2_driver* d = gsl_->driver;
  const bool alpha = d->s->type == generalized_alpha_step_type();
  if (alpha && steps_ > 0 && ended_at_stop_) gsl_odeiv2_step_reset(d->s);
  if (!(limits_.fixed_step > 0))
    return gsl_odeiv2_evolve_apply(d->e, d->c, d->s, &gsl_->system, &t_, t_stop, &step_size_, y_.data());
  const double remaining = t_stop - t_;
  const bool last = remaining <= limits_.fixed_step * (1 + 1e-6);  // no sliver of rounding after it
  step_size_ = last ? remaining : limits_.fixed_step;
  const int status =
      gsl_odeiv2_evolve_apply_fixed_step(d->e, nullptr, d->s, &gsl_->system, &t_, step_size_, y_.data());
  if (status == GSL_SUCCESS && last) t_ = t_stop;
  return status;
}

Failure Driver::step(double t_stop) {
  gsl_odeiv2_driver* d = gsl_->driver;
  const double t_before = t_;
  // The record holds the latest failed evaluation of this step's attempts, if any.
  system_.clear_failure();
  // Steppers that take F at the start from evolve (all of GSL's explicit ones) get it evaluated
  // there; for the others the previous step's end derivative is it.
  if (!d->s->type->can_use_dydt_in && steps_ == 0) {
    if (system_.rhs(t_, y_.data(), d->e->dydt_in) != 0) return system_.failure();
  } else if (!d->s->type->can_use_dydt_in) {
    std::copy(f1_.begin(), f1_.end(), d->e->dydt_in);
  }
  const int status = apply(t_stop);
  if (gsl_->context.error) std::rethrow_exception(std::exchange(gsl_->context.error, nullptr));
  const Failure& rejected = system_.failure();
  if (status != GSL_SUCCESS && generalized_alpha_counters(d->s).last_failed) {
    std::ostringstream o;
    o << "the generalized-alpha Newton iteration did not converge with a fresh Jacobian at h = " << step_size_
      << " s" << (limits_.fixed_step > 0 ? " (fixed step)" : " (every step down to rounding)");
    return {FailureKind::newton, o.str(), t_};
  }
  if (status != GSL_SUCCESS) {
    // GSL halved the step down to rounding and every attempt failed.
    if (rejected.failed())
      return {rejected.kind,
              rejected.reason +
                  (limits_.fixed_step > 0 ? " (at the fixed step)" : " (every step down to rounding met it)"),
              rejected.t};
    return {step_size_ < limits_.step_floor ? FailureKind::step_floor : FailureKind::gsl,
            std::string("GSL: ") + gsl_strerror(status), t_};
  }
  ++steps_;
  for (double v : y_)
    if (!std::isfinite(v)) return {FailureKind::not_finite, "the state is not finite", t_};
  // The accepted step [t_before, t_]: evolve kept its start and both end derivatives. The step
  // before it counts for the interpolation unless a stop (a load breakpoint, where F has a kink)
  // lies between them.
  const std::size_t N = y_.size();
  have_previous_ = steps_ > 1 && !ended_at_stop_;
  if (have_previous_) {
    tp_ = t0_;
    std::swap(yp_, y0_);
    std::swap(fp_, f0_);
  }
  t0_ = t_before;
  std::copy(d->e->y0, d->e->y0 + N, y0_.begin());
  std::copy(d->e->dydt_in, d->e->dydt_in + N, f0_.begin());
  std::copy(d->e->dydt_out, d->e->dydt_out + N, f1_.begin());
  ended_at_stop_ = t_ == t_stop;
  fitted_ = false;
  y_accepted_ = y_;
  t_accepted_ = t_;
  if (t_ < t_stop && step_size_ < limits_.step_floor) {
    // A step that collapsed because longer ones met a failed evaluation fails by that
    // evaluation's criterion (e.g. det M changing sign just ahead); otherwise by the floor.
    std::ostringstream o;
    o << "the step size fell to " << step_size_ << " s, below the floor " << limits_.step_floor << " s";
    if (rejected.failed())
      return {rejected.kind, rejected.reason + " just ahead of the accepted state (" + o.str() + ")",
              rejected.t};
    return {FailureKind::step_floor, o.str(), t_};
  }
  if (steps_ >= limits_.step_budget)
    return {FailureKind::step_budget,
            "the step budget of " + std::to_string(limits_.step_budget) + " steps is spent", t_};
  return {};
}

void Driver::fit_extended() {
  fitted_ = true;
  const int N = static_cast<int>(y_.size());
  const double h = t_ - t0_;
  // The data in theta = (t - t0_) / h: values and h y' at the ends, at the previous step's start
  // when it is near enough for a well-conditioned fit, and h y' inside the step.
  struct Datum {
    double theta;
    bool derivative;
    const double* values;
  };
  std::vector<Datum> data;
  const double theta_previous = (tp_ - t0_) / h;
  if (have_previous_ && theta_previous > -3) {
    data.push_back({theta_previous, false, yp_.data()});
    data.push_back({theta_previous, true, fp_.data()});
  }
  data.push_back({0, false, y0_.data()});
  data.push_back({0, true, f0_.data()});
  data.push_back({1, false, y_.data()});
  data.push_back({1, true, f1_.data()});
  const double inner[2] = {1.0 / 3, 2.0 / 3};
  std::vector<double> f_inner(2 * static_cast<std::size_t>(N)), y_inner(static_cast<std::size_t>(N));
  auto fit = [&] {
    const int m = static_cast<int>(data.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m), D(m, N);
    for (int j = 0; j < m; ++j) {
      const Datum& d = data[static_cast<std::size_t>(j)];
      for (int k = 0; k < m; ++k)
        A(j, k) = d.derivative ? (k ? k * std::pow(d.theta, k - 1) : 0.0) : std::pow(d.theta, k);
      for (int i = 0; i < N; ++i) D(j, i) = d.derivative ? h * d.values[i] : d.values[i];
    }
    const Eigen::MatrixXd C = A.partialPivLu().solve(D);
    degree_ = m - 1;
    coefficients_.assign(C.data(), C.data() + C.size());  // column-major: [k + m i]
  };
  auto value = [&](double theta, double* out) {
    const int m = degree_ + 1;
    for (int i = 0; i < N; ++i) {
      double v = 0;
      for (int k = m - 1; k >= 0; --k) v = v * theta + coefficients_[static_cast<std::size_t>(k + m * i)];
      out[i] = v;
    }
  };
  fit();
  for (int round = 0; round < 2; ++round) {
    for (int j = 0; j < 2; ++j) {
      value(inner[j], y_inner.data());
      ++interpolation_evals_;
      if (system_.rhs_for_output(t0_ + inner[j] * h, y_inner.data(), f_inner.data() + j * N) != 0) return;
    }
    if (round == 0)
      for (int j = 0; j < 2; ++j) data.push_back({inner[j], true, f_inner.data() + j * N});
    fit();
  }
}

void Driver::interpolate(double t, double* y) {
  const std::size_t N = y_.size();
  const double h = t_ - t0_;
  if (!(h > 0)) {
    std::copy(y_.begin(), y_.end(), y);
    return;
  }
  if (interpolation_ == Interpolation::extended) {
    if (!fitted_) fit_extended();
    const double theta = (t - t0_) / h;
    const int m = degree_ + 1;
    for (std::size_t i = 0; i < N; ++i) {
      double v = 0;
      for (int k = m - 1; k >= 0; --k) v = v * theta + coefficients_[static_cast<std::size_t>(k) + m * i];
      y[i] = v;
    }
    return;
  }
  if (interpolation_ == Interpolation::quintic && have_previous_) {
    // Hermite data y, y' at a = tp_, b = t0_, c = t_: the degree-5 polynomial in Newton form
    // on the nodes a, a, b, b, c, c (divided differences with repeated nodes).
    const double a = tp_, b = t0_, c = t_;
    const double ba = b - a, cb = c - b, ca = c - a;
    const double wa = t - a, wb = t - b, wc = t - c;
    for (std::size_t i = 0; i < N; ++i) {
      const double ab = (y0_[i] - yp_[i]) / ba, bc = (y_[i] - y0_[i]) / cb;
      const double aab = (ab - fp_[i]) / ba, abb = (f0_[i] - ab) / ba;
      const double bbc = (bc - f0_[i]) / cb, bcc = (f1_[i] - bc) / cb;
      const double aabb = (abb - aab) / ba, abbc = (bbc - abb) / ca, bbcc = (bcc - bbc) / cb;
      const double aabbc = (abbc - aabb) / ca, abbcc = (bbcc - abbc) / ca;
      const double aabbcc = (abbcc - aabbc) / ca;
      y[i] = yp_[i] + wa * (fp_[i] + wa * (aab + wb * (aabb + wb * (aabbc + wc * aabbcc))));
    }
    return;
  }
  // Cubic Hermite from y, y' at the step's ends.
  const double x = (t - t0_) / h, x2 = x * x, x3 = x2 * x;
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = (x3 - 2 * x2 + x) * h, h01 = -2 * x3 + 3 * x2,
               h11 = (x3 - x2) * h;
  for (std::size_t i = 0; i < N; ++i) y[i] = h00 * y0_[i] + h10 * f0_[i] + h01 * y_[i] + h11 * f1_[i];
}

}  // namespace flexkane
