// Every kernel returns a status (kernel_abi.h: FK_OK, FK_OUT_OF_DOMAIN) and the runtime checks
// it on every call: outside a run a non-zero status is a KernelError naming the kernel and the
// model; in a run it is a Failure of kind out_of_domain (kernel_failed for any other status)
// that ends the run through the driver. The kernels here are the shipped present_2x3 set with
// one kernel replaced by one that fails.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "flexkane/driver.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#include "unit_scenes.hpp"

namespace {

using flexkane::KernelError;
using flexkane::ModalSystem;

const fk_model_info& shipped() { return *flexkane::find_shipped_kernel("present_2x3"); }

using flexkane::test::problem2;

constexpr double kOutOfDomainFrom = 0.05;  // s: the replaced forcing fails from here on

// The shipped forcing, out of its domain from kOutOfDomainFrom on.
int forcing_failing_late(double t, const double* q, const double* u, const double* loads, const double* c,
                         double* f) {
  const int status = shipped().forcing(t, q, u, loads, c, f);
  return t >= kOutOfDomainFrom ? FK_OUT_OF_DOMAIN : status;
}
// The combined kernels the runtime calls in rhs (rigid_columns_forcing for the structured solve
// of present_2x3, mass_forcing for the LU, Cholesky and condensed solves), failing likewise.
int rigid_columns_forcing_failing_late(double t, const double* q, const double* u, const double* loads,
                                       const double* c, double* Cf) {
  const int status = shipped().rigid_columns_forcing(t, q, u, loads, c, Cf);
  return t >= kOutOfDomainFrom ? FK_OUT_OF_DOMAIN : status;
}
int mass_forcing_failing_late(double t, const double* q, const double* u, const double* loads,
                              const double* c, double* Mf) {
  const int status = shipped().mass_forcing(t, q, u, loads, c, Mf);
  return t >= kOutOfDomainFrom ? FK_OUT_OF_DOMAIN : status;
}
fk_model_info forcing_fails_late() {
  fk_model_info info = shipped();
  info.forcing = forcing_failing_late;
  info.rigid_columns_forcing = rigid_columns_forcing_failing_late;
  info.mass_forcing = mass_forcing_failing_late;
  return info;
}
int constants_out_of_domain(const double*, double*) { return FK_OUT_OF_DOMAIN; }
int mass_status_7(const double*, const double*, double*) { return 7; }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(KernelStatus, CallKernelThrowsNamingTheKernelAndTheModel) {
  fk_model_info info = shipped();
  info.mass = mass_status_7;
  const int n = info.n;
  std::vector<double> q(n, 0.0), c(info.n_constants, 1.0), M(n * n, 0.0);
  flexkane::KernelArguments in;
  in.q = q.data();
  in.c = c.data();
  try {
    flexkane::call_kernel(info, FK_KERNEL_mass, in, M.data());
    FAIL() << "a status of 7 was not reported";
  } catch (const KernelError& e) {
    EXPECT_TRUE(contains(e.what(), "kernel mass of model present_2x3")) << e.what();
    EXPECT_TRUE(contains(e.what(), "7")) << e.what();
  }
  EXPECT_EQ(flexkane::kernel_failure_kind(7), flexkane::FailureKind::kernel_failed);
  EXPECT_EQ(flexkane::kernel_failure_kind(FK_OUT_OF_DOMAIN), flexkane::FailureKind::out_of_domain);
}

TEST(KernelStatus, ConstantsOutOfDomainIsAKernelErrorAtSetUp) {
  fk_model_info info = shipped();
  info.constants = constants_out_of_domain;
  try {
    ModalSystem system(info, problem2());
    FAIL() << "the constants kernel's FK_OUT_OF_DOMAIN was not reported";
  } catch (const KernelError& e) {
    EXPECT_TRUE(contains(e.what(), "kernel constants of model present_2x3")) << e.what();
    EXPECT_TRUE(contains(e.what(), "FK_OUT_OF_DOMAIN")) << e.what();
  }
}

TEST(KernelStatus, RightHandSideRecordsTheKernelsFailure) {
  const fk_model_info info = forcing_fails_late();
  const auto scene = problem2();
  ModalSystem system(info, scene);
  const std::vector<double> y = system.initial_state(scene);
  std::vector<double> dy(y.size());
  EXPECT_EQ(system.rhs(0.0, y.data(), dy.data()), 0) << system.failure().reason;
  EXPECT_FALSE(system.failure().failed());
  EXPECT_EQ(system.rhs(0.1, y.data(), dy.data()), -1);
  EXPECT_EQ(system.failure().kind, flexkane::FailureKind::out_of_domain);
  EXPECT_TRUE(contains(system.failure().reason, "kernel rigid_columns_forcing of model present_2x3"))
      << system.failure().reason;
  EXPECT_DOUBLE_EQ(system.failure().t, 0.1);

  // The condensed system calls mass_forcing in its stretch solve.
  system.clear_failure();
  flexkane::CondensedStretch condensed(system);
  const std::vector<double> yr = condensed.integrated_state(y);
  std::vector<double> dyr(yr.size());
  EXPECT_EQ(condensed.rhs(0.0, yr.data(), dyr.data()), 0) << condensed.failure().reason;
  EXPECT_EQ(condensed.rhs(0.1, yr.data(), dyr.data()), -1);
  EXPECT_EQ(condensed.failure().kind, flexkane::FailureKind::out_of_domain);
  EXPECT_TRUE(contains(condensed.failure().reason, "kernel mass_forcing")) << condensed.failure().reason;
}

// The run's driver: the steps shrink against the failing evaluations until the floor, and the
// run ends with the kernel's failure kind, its last accepted state before kOutOfDomainFrom.
TEST(KernelStatus, TheDriverEndsTheRunWithTheKernelsFailureKind) {
  const fk_model_info info = forcing_fails_late();
  const auto scene = problem2();
  ModalSystem system(info, scene);
  flexkane::StepLimits limits;
  limits.rtol = 1e-6;
  limits.atol = 1e-9;
  flexkane::Driver driver(system, flexkane::gsl_step_type(flexkane::Stepper::rkf45), limits, system.initial_state(scene));
  flexkane::Failure failure;
  for (int i = 0; i < 100000 && !failure.failed() && driver.t() < 1.0; ++i) failure = driver.step(1.0);
  ASSERT_TRUE(failure.failed()) << "reached t = " << driver.t() << " s";
  EXPECT_EQ(failure.kind, flexkane::FailureKind::out_of_domain) << failure.reason;
  EXPECT_TRUE(contains(failure.reason, "forcing")) << failure.reason;
  EXPECT_LT(driver.t_accepted(), kOutOfDomainFrom);
  EXPECT_GT(driver.t_accepted(), 0.9 * kOutOfDomainFrom);
}

}  // namespace
