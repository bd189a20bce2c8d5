// The one run front (runtime/include/flexkane/run.hpp, issues 28 and 29): flexkane::run serves
// every method through the one sampling loop (sampling.hpp), takes a linked kernel set, and
// ModalSystem's public M(q) and f are the equations the runs integrate.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <type_traits>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/run.hpp"
#include "fk_nonlinear_2x3_TRn.h"  // the generated sets' own headers (generated/<set>/fk_<model>.h)
#include "fk_present_2x3_TRn.h"
#include "unit_scenes.hpp"

namespace {

// Every kernel a set's header declares has the type of its row of FK_KERNEL_TABLE.
#define FK_CHECK_DECLARATION(model, name, type) \
  static_assert(std::is_same_v<decltype(&fk_##model##_##name), type>, #model " " #name);
#define FK_CHECK_PRESENT(name, type, params, args, rows, cols, description) FK_CHECK_DECLARATION(present_2x3_TRn, name, type)
#define FK_CHECK_NONLINEAR(name, type, params, args, rows, cols, description) FK_CHECK_DECLARATION(nonlinear_2x3_TRn, name, type)
FK_KERNEL_TABLE(FK_CHECK_PRESENT)
FK_KERNEL_TABLE(FK_CHECK_NONLINEAR)

using flexkane::RunResult;
using flexkane::SimulateOptions;
using flexkane::test::problem2;

flexkane::Scene short_run(double t_end) {
  flexkane::Scene s = problem2();
  s.output.t_end = t_end;
  return s;
}

// A modal run and an FE run of the same scene sample the same times: t = k interval and the end
// time, also when the end time is not a multiple of the interval (docs/dense_output.md).
TEST(RunFront, EveryMethodSamplesTheSameTimes) {
  flexkane::Scene s = short_run(0.555);
  s.fe.elements = 8;
  const RunResult modal = flexkane::run(s);
  ASSERT_TRUE(modal.ok) << modal.reason;
  ASSERT_TRUE(flexkane::has_fe());
  s.method = flexkane::Method::fe;
  const RunResult fe = flexkane::run(s);
  ASSERT_TRUE(fe.ok) << fe.reason;
  EXPECT_EQ(fe.method, "fe");
  ASSERT_EQ(modal.history.rows.size(), fe.history.rows.size());
  for (std::size_t i = 0; i < fe.history.rows.size(); ++i)
    EXPECT_EQ(modal.history.rows[i][0], fe.history.rows[i][0]) << "sample " << i;
  EXPECT_EQ(fe.history.rows.back()[0], 0.555);
  EXPECT_EQ(fe.t_reached, 0.555);
}

// A linked set (SimulateOptions::model) runs the same as the one the lookup finds, and one that
// does not fit the scene is refused, saying what it holds.
TEST(RunFront, LinkedKernelSet) {
  const flexkane::Scene s = short_run(0.5);
  const RunResult looked_up = flexkane::run(s);
  SimulateOptions o;
  o.model = fk_present_2x3_TRn_info();  // declared by the set's header
  ASSERT_EQ(o.model, flexkane::find_shipped_kernel("present_2x3_TRn"));
  const RunResult linked = flexkane::run(s, o);
  ASSERT_TRUE(linked.ok) << linked.reason;
  EXPECT_EQ(linked.history.rows, looked_up.history.rows);
  EXPECT_EQ(linked.extra["model"], "present_2x3_TRn");

  o.model = flexkane::find_shipped_kernel("present_3x5");
  ASSERT_NE(o.model, nullptr);
  try {
    flexkane::run(s, o);
    FAIL() << "a 3x5 set ran a 2x3 scene";
  } catch (const flexkane::KernelError& e) {
    EXPECT_NE(std::string(e.what()).find("holds present 3x5"), std::string::npos) << e.what();
  }
  flexkane::Scene f = s;
  f.method = flexkane::Method::fe;
  EXPECT_THROW(flexkane::run(f, o), flexkane::ModelError);
}

// M(q) udot = f with ModalSystem's public mass and forcing reproduces the accelerations its rhs
// integrates, and qdot its kinematics, for a truncated and a field model.
TEST(RunFront, PublicMassAndForcingAreTheIntegratedEquations) {
  const flexkane::Scene s = problem2();
  for (const char* name : {"present_2x3_TRn", "nonlinear_2x3_TRn"}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(name);
    ASSERT_NE(info, nullptr) << name;
    flexkane::ModalSystem system(*info, s, flexkane::MassSolve::lu);
    const int n = system.n();
    std::vector<double> y = system.initial_state(s);
    for (int i = 0; i < n - 3; ++i) y[i] = 1e-3 * (i + 1);  // deformed
    y[2 * n - 1] = 0.3;                                      // spinning
    std::vector<double> dydt(2 * n);
    ASSERT_EQ(system.rhs(1.0, y.data(), dydt.data()), 0) << system.failure().reason;
    Eigen::MatrixXd M(n, n);
    Eigen::VectorXd f(n), qdot(n);
    ASSERT_EQ(system.mass(y.data(), M.data()), FK_OK);
    ASSERT_EQ(system.forcing(1.0, y.data(), y.data() + n, f.data()), FK_OK);
    ASSERT_EQ(system.kinematics(y.data(), y.data() + n, qdot.data()), FK_OK);
    const Eigen::VectorXd udot = M.partialPivLu().solve(f);
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(qdot[i], dydt[i], 1e-14 * (1 + std::abs(dydt[i]))) << name << " qdot " << i;
      EXPECT_NEAR(udot[i], dydt[n + i], 1e-8 * (1 + std::abs(dydt[n + i]))) << name << " udot " << i;
    }
    EXPECT_GT(f.norm(), 0) << "the loads at t = 1 s act";
  }
}

}  // namespace
