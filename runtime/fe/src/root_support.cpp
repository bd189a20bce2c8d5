// The pinned root's torsional spring and damper on the FE beam (issue 27; see fe.hpp).
#include <cmath>
#include <numbers>

#include "flexkane/fe.hpp"

namespace flexkane::fe {
namespace {

// The root cross section's angle, continuous about theta0 (the spring's rest angle).
double root_angle(const Scene& scene, const Eigen::Vector2d& g) {
  const double theta0 = scene.initial.theta, two_pi = 2 * std::numbers::pi;
  const double raw = std::atan2(g[1], g[0]);
  return raw + two_pi * std::round((theta0 - raw) / two_pi);
}

}  // namespace

double root_spring_energy(const Scene& scene, const Eigen::VectorXd& q) {
  if (scene.root.kind != Root::Kind::pinned) return 0.0;
  const double d = root_angle(scene, q.segment<2>(2)) - scene.initial.theta;
  return 0.5 * scene.root.stiffness * d * d;
}

void add_root_torque(const Scene& scene, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K, double dv_dq) {
  const Root& root = scene.root;
  if (root.kind != Root::Kind::pinned || (root.stiffness == 0 && root.damping == 0)) return;
  const Eigen::Vector2d g = q.segment<2>(2), gd = v.segment<2>(2);  // r'(0) and its rate
  const double s = g.squaredNorm();
  const Eigen::Vector2d dphi(-g[1] / s, g[0] / s);        // d phi / d r'(0)
  const double rate = (g[0] * gd[1] - g[1] * gd[0]) / s;  // phi' = (g x g') / |g|^2
  const double tau = -root.stiffness * (root_angle(scene, g) - scene.initial.theta) - root.damping * rate;
  f.segment<2>(2) += tau * dphi;
  if (!K) return;
  Eigen::Matrix2d ddphi;
  ddphi << 2 * g[0] * g[1], g[1] * g[1] - g[0] * g[0], g[1] * g[1] - g[0] * g[0], -2 * g[0] * g[1];
  ddphi /= s * s;
  // d phi' / d g (at fixed g') and d phi' / d g' = dphi.
  const Eigen::Vector2d drate(gd[1] / s - 2 * rate * g[0] / s, -gd[0] / s - 2 * rate * g[1] / s);
  const Eigen::Vector2d dtau = -root.stiffness * dphi - root.damping * (drate + dv_dq * dphi);
  const Eigen::Matrix2d df = tau * ddphi + dphi * dtau.transpose();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) K->coeffRef(2 + i, 2 + j) -= df(i, j);
}

}  // namespace flexkane::fe
