// Generalized forces of the scene's torques and forces, and their tangent (see fe.hpp).
#include <cmath>
#include <vector>

#include "flexkane/fe.hpp"

namespace flexkane::fe {
namespace {

Eigen::Vector2d slope_at(const Interpolation& I, const Eigen::VectorXd& q) {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (int a = 0; a < 4; ++a) g += I.dH[a] * q.segment<2>(I.first + 2 * a);
  return g;
}

bool is_follower(const Load& l) {
  return l.kind == Load::Kind::force && (l.direction == Direction::a1 || l.direction == Direction::a2);
}

}  // namespace

void add_load_forces(const Scene& scene, const Model& model, const Eigen::VectorXd& q, double t,
                     Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K) {
  add_load_forces(scene, resolve_loads(scene), model, q, t, f, K);
}

void add_load_forces(const Scene& scene, const std::vector<ResolvedHistory>& resolved, const Model& model,
                     const Eigen::VectorXd& q, double t, Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K) {
  // Gravity (issue 27): dead loads, no tangent.
  if (scene.gravity.present) f += model.gravity_force(scene.gravity.gx, scene.gravity.gy);
  for (std::size_t k = 0; k < scene.loads.size(); ++k) {
    const Load& load = scene.loads[k];
    const double value = resolved[k].factor * history_value(*resolved[k].history, t);
    if (value == 0.0) continue;
    const Interpolation I = model.at(load.location);
    if (load.kind == Load::Kind::torque) {
      // Virtual work T delta(phi), phi = atan2(g_y, g_x), g = r'(X_P): conservative, symmetric tangent.
      const Eigen::Vector2d g = slope_at(I, q);
      const double s = g.squaredNorm();
      const Eigen::Vector2d dphi(-g[1] / s, g[0] / s);
      Eigen::Matrix2d ddphi;
      ddphi << 2 * g[0] * g[1], g[1] * g[1] - g[0] * g[0], g[1] * g[1] - g[0] * g[0], -2 * g[0] * g[1];
      ddphi /= s * s;
      for (int a = 0; a < 4; ++a) f.segment<2>(I.first + 2 * a) += (value * I.dH[a]) * dphi;
      if (K)
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b)
            for (int i = 0; i < 2; ++i)
              for (int j = 0; j < 2; ++j)
                K->coeffRef(I.first + 2 * a + i, I.first + 2 * b + j) -=
                    value * I.dH[a] * I.dH[b] * ddphi(i, j);
      continue;
    }
    // A force R d at X_P: virtual work R d . delta r(X_P).
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    Eigen::Matrix2d dd = Eigen::Matrix2d::Zero();  // d d / d r'(0)
    switch (load.direction) {
      case Direction::n1:
        d << 1, 0;
        break;
      case Direction::n2:
        d << 0, 1;
        break;
      case Direction::a1:
      case Direction::a2: {
        const Eigen::Vector2d g0 = q.segment<2>(2);  // r'(0): node 0's slope coordinates
        const double n0 = g0.norm();
        const Eigen::Vector2d a1 = g0 / n0;
        const Eigen::Matrix2d da1 = (Eigen::Matrix2d::Identity() - a1 * a1.transpose()) / n0;
        Eigen::Matrix2d J;
        J << 0, -1, 1, 0;
        if (load.direction == Direction::a1) {
          d = a1;
          dd = da1;
        } else {
          d = J * a1;
          dd = J * da1;
        }
        break;
      }
    }
    for (int a = 0; a < 4; ++a) f.segment<2>(I.first + 2 * a) += (value * I.H[a]) * d;
    if (K && is_follower(load))
      for (int a = 0; a < 4; ++a)
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) K->coeffRef(I.first + 2 * a + i, 2 + j) -= value * I.H[a] * dd(i, j);
    // A force on the hub acts at its centre H = r(0) - r r'(0): its virtual work R d . delta H
    // also reaches node 0's slope, times -r (the hub taken at |r'(0)| = 1, as its mass is).
    if (load.on_hub && scene.hub.present && scene.hub.radius != 0) {
      const double rad = scene.hub.radius;
      f.segment<2>(2) -= (rad * value) * d;
      if (K && is_follower(load))
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) K->coeffRef(2 + i, 2 + j) += rad * value * dd(i, j);
    }
  }
}

Eigen::SparseMatrix<double> load_pattern(const Scene& scene, const Model& model) {
  std::vector<Eigen::Triplet<double>> trip;
  for (int e = 0; e < model.elements(); ++e)
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) trip.emplace_back(4 * e + a, 4 * e + b, 0.0);
  for (const Load& load : scene.loads) {
    const Interpolation I = model.at(load.location);
    for (int a = 0; a < 8; ++a) {
      if (load.kind == Load::Kind::torque)
        for (int b = 0; b < 8; ++b) trip.emplace_back(I.first + a, I.first + b, 0.0);
      if (is_follower(load))
        for (int j = 0; j < 2; ++j) trip.emplace_back(I.first + a, 2 + j, 0.0);
    }
  }
  Eigen::SparseMatrix<double> P(model.dofs(), model.dofs());
  P.setFromTriplets(trip.begin(), trip.end());
  P.makeCompressed();
  return P;
}

}  // namespace flexkane::fe
