// The driver's edges (docs/architecture.md "Failures and errors"; STYLE.md: no exception across
// a C callback): a failed evaluation ends a step with the system's FailureKind, an exception an
// evaluation throws reaches the caller of Driver::step (GSL's C frames never unwind), and every
// FailureKind has one name.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "flexkane/driver.hpp"
#include "flexkane/ode_system.hpp"

namespace {

using flexkane::Failure;
using flexkane::FailureKind;

// y' = -y, which throws or fails (FailureKind::singular_mass) from t = t_bad on.
class Decay : public flexkane::OdeSystem {
 public:
  enum class Bad { fail, throw_ } bad;
  double t_bad;
  Decay(Bad b, double t) : bad(b), t_bad(t) {}
  int dimension() const override { return 1; }
  int rhs(double t, const double* y, double* dydt) override {
    ++evaluations_;
    if (t >= t_bad) {
      if (bad == Bad::throw_) throw std::runtime_error("thrown inside the right-hand side");
      failure_ = {FailureKind::singular_mass, "made to fail", t};
      return -1;
    }
    dydt[0] = -y[0];
    return 0;
  }
  int jacobian(double t, const double* y, double* dfdy, double* dfdt) override {
    dfdy[0] = -1;
    dfdt[0] = 0;
    return t >= t_bad ? rhs(t, y, dfdt) : 0;
  }
  int model_dimension() const override { return 1; }
  int model_state(double, const double* y, double* state) override {
    state[0] = y[0];
    return 0;
  }
  std::vector<double> integrated_state(const std::vector<double>& state) const override { return state; }
  const Failure& failure() const override { return failure_; }
  void clear_failure() override { failure_ = {}; }
  long rhs_evaluations() const override { return evaluations_; }

 private:
  Failure failure_;
  long evaluations_ = 0;
};

Failure run_to(flexkane::Driver& driver, double t_end) {
  while (driver.t() < t_end)
    if (Failure f = driver.step(t_end); f.failed()) return f;
  return {};
}

TEST(Driver, AFailedEvaluationEndsTheRunWithItsKind) {
  for (const auto stepper : {flexkane::Stepper::rkf45, flexkane::Stepper::rk8pd, flexkane::Stepper::msbdf}) {
    Decay system(Decay::Bad::fail, 0.5);
    flexkane::Driver driver(system, flexkane::gsl_step_type(stepper), {}, {1.0});
    const Failure f = run_to(driver, 1.0);
    EXPECT_EQ(f.kind, FailureKind::singular_mass) << to_string(stepper) << ": " << f.reason;
    EXPECT_EQ(to_string(f.kind), "singular_mass");
    EXPECT_LE(driver.t_accepted(), 0.5) << to_string(stepper);
  }
}

TEST(Driver, AnExceptionInTheRightHandSideReachesTheCallerOfStep) {
  for (const auto stepper : {flexkane::Stepper::rkf45, flexkane::Stepper::rk8pd, flexkane::Stepper::msbdf,
                             flexkane::Stepper::bsimp}) {
    Decay system(Decay::Bad::throw_, 0.5);
    flexkane::Driver driver(system, flexkane::gsl_step_type(stepper), {}, {1.0});
    try {
      run_to(driver, 1.0);
      ADD_FAILURE() << to_string(stepper) << ": no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "thrown inside the right-hand side") << to_string(stepper);
    }
    EXPECT_LT(driver.t_accepted(), 0.5) << to_string(stepper);
  }
}

TEST(FailureKind, EveryKindHasOneName) {
  const auto& table = flexkane::ChoiceNames<FailureKind>::table;
  for (const auto& [kind, name] : table) {
    EXPECT_EQ(to_string(kind), name);
    EXPECT_EQ(flexkane::parse_choice<FailureKind>(name), kind) << name;
  }
  EXPECT_EQ(to_string(FailureKind::none), "");  // RunResult::failure of a run that is ok
  EXPECT_FALSE(Failure{}.failed());
}

}  // namespace
