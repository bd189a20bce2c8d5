// What bounds the explicit step at high mode counts (issue 25 part 3(b); docs/stepper_choice.md
// "What bounds the step at high mode counts"): in free flight the cantilever mode basis, whose
// root is clamped, couples to the rigid coordinates of a free root and its highest frequency at
// rest rises far above the highest cantilever frequency (the clamped elastic block's).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"
#include "flexkane/scene_io.hpp"
#include "flexkane/simulate.hpp"

namespace {

using flexkane::Scene;

// The frequencies sqrt(eig(K, M)) at rest, K = -df/dq from the kernels' Jacobians: of the whole
// free system (clamped = false) or of its elastic block alone (the root clamped). rad/s, sorted.
std::vector<double> frequencies_at_rest(const Scene& s, bool clamped) {
  const fk_model_info& info = flexkane::find_kernel(flexkane::kernel_request(s, true), {});
  flexkane::ModalSystem sys(info, s);
  const int n = sys.n(), e = clamped ? n - 3 : n;
  std::vector<double> q(n, 0.0), u(n, 0.0), loads(std::max(1, info.n_loads), 0.0);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), J = Eigen::MatrixXd::Zero(n, 2 * n);
  EXPECT_EQ(info.mass(q.data(), sys.constants().data(), M.data()), FK_OK);
  EXPECT_EQ(info.forcing_jacobian(0, q.data(), u.data(), loads.data(), sys.constants().data(), J.data()), FK_OK);
  const Eigen::MatrixXd K = -J.leftCols(n);
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> es(K.topLeftCorner(e, e), M.topLeftCorner(e, e));
  std::vector<double> w;
  for (int i = 0; i < e; ++i) w.push_back(std::sqrt(std::abs(es.eigenvalues()[i].real())));
  std::sort(w.begin(), w.end());
  return w;
}

// Problem 2's beam (cantilever frequencies 0.79, 4.9, 13.8, ... rad/s; axial 15.7, 47.1, ...):
// measured for nonlinear (present the same), highest free / clamped: 2x3 74.1 / 47.1, 3x5
// 151.8 / 78.5, 6x10 599.9 / 199.2 (on-demand).
TEST(ModalSpectrum, FreeFlightRaisesTheHighestFrequencyAboveTheCantileverOnes) {
  Scene s = flexkane::load_scene(std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem2.toml");
  s.method = flexkane::Method::nonlinear;
  double previous_ratio = 0;
  for (auto [ns, nb] : {std::pair{2, 3}, std::pair{3, 5}}) {
    s.stretch = ns;
    s.bending = nb;
    const std::vector<double> free = frequencies_at_rest(s, false), clamped = frequencies_at_rest(s, true);
    std::printf("nonlinear %dx%d: highest %.1f rad/s free, %.1f rad/s clamped\n", ns, nb, free.back(), clamped.back());
    // The clamped spectrum holds the first cantilever bending frequency, 1.875^2 sqrt(EI / rho) / L^2.
    EXPECT_NEAR(clamped.front(), 1.8751 * 1.8751 * std::sqrt(500.0) / 100.0, 1e-3);
    const double ratio = free.back() / clamped.back();
    EXPECT_GT(ratio, 1.4) << ns << "x" << nb;
    EXPECT_GT(ratio, previous_ratio) << "the gap grows with the mode count";
    previous_ratio = ratio;
  }
}

}  // namespace
