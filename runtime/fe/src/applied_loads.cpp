// Generalized forces of the scene's torques and forces, and their tangent (see fe.hpp).
#include <algorithm>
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
  return l.kind != Load::Kind::torque && (l.direction == Direction::a1 || l.direction == Direction::a2);
}

// The direction d of a force or distributed load, and dd = d d / d r'(0) for a1, a2: they
// follow the root cross section A, whose axis is node 0's slope r'(0) / |r'(0)|.
void direction_of(const Load& load, const Eigen::VectorXd& q, Eigen::Vector2d& d, Eigen::Matrix2d& dd) {
  dd.setZero();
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
}

// The elements' parts of a span [from, to]: element e, and the part's ends.
template <class F>
void for_each_span_part(const Model& model, double from, double to, F&& f) {
  const std::vector<double>& X = model.nodes();
  for (int e = 0; e < model.elements(); ++e) {
    const double a = std::max(from, X[e]), b = std::min(to, X[e + 1]);
    if (b > a) f(e, a, b);
  }
}

// A load w d per unit length on [from, to]: consistent nodal loads w d int H_a dX over each
// element's part (4-point Gauss-Legendre: exact for the cubic shape functions), and for a follower
// their tangent through d's dependence on r'(0).
void add_distributed_force(const Load& load, double w, const Model& model, const Eigen::VectorXd& q,
                           Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K) {
  static const double xg[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                               0.8611363115940526};
  static const double wg[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                               0.3478548451374538};
  Eigen::Vector2d d;
  Eigen::Matrix2d dd;
  direction_of(load, q, d, dd);
  for_each_span_part(model, load.from, load.to, [&](int e, double a, double b) {
    Eigen::Vector4d integral = Eigen::Vector4d::Zero();  // int_a^b H_a dX on element e
    for (int g = 0; g < 4; ++g) {
      const double X = 0.5 * (a + b) + 0.5 * (b - a) * xg[g];
      integral += (0.5 * (b - a) * wg[g]) * model.at(X).H;
    }
    const int first = 4 * e;
    for (int n = 0; n < 4; ++n) f.segment<2>(first + 2 * n) += (w * integral[n]) * d;
    if (K && is_follower(load))
      for (int n = 0; n < 4; ++n)
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) K->coeffRef(first + 2 * n + i, 2 + j) -= w * integral[n] * dd(i, j);
  });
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
    if (load.kind == Load::Kind::distributed) {
      add_distributed_force(load, value, model, q, f, K);
      continue;
    }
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
    Eigen::Vector2d d;
    Eigen::Matrix2d dd;  // d d / d r'(0)
    direction_of(load, q, d, dd);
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
    if (load.kind == Load::Kind::distributed) {
      if (is_follower(load))
        for_each_span_part(model, load.from, load.to, [&](int e, double, double) {
          for (int a = 0; a < 8; ++a)
            for (int j = 0; j < 2; ++j) trip.emplace_back(4 * e + a, 2 + j, 0.0);
        });
      continue;
    }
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
