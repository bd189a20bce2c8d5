// Validation entry points of the FE model: the large static deflection of a tip-loaded cantilever
// (load-stepped Newton) and linear natural frequencies (generalized eigenproblem K v = w^2 M v).
#include <Eigen/Eigenvalues>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/fe.hpp"

namespace flexkane::fe {
namespace {

using Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

void check_beam(const Beam& b) {
  const auto pos = [](double x) { return std::isfinite(x) && x > 0; };
  if (!pos(b.rho) || !pos(b.EA) || !pos(b.EI) || !pos(b.L))
    throw ModelError("beam: expected positive, finite rho, EA, EI and L");
}

// Rows and columns `keep` of A.
SpMat restrict_to(const SpMat& A, const std::vector<int>& keep, int n) {
  std::vector<int> map(n, -1);
  for (std::size_t i = 0; i < keep.size(); ++i) map[keep[i]] = static_cast<int>(i);
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it)
      if (map[it.row()] >= 0 && map[it.col()] >= 0)
        trip.emplace_back(map[it.row()], map[it.col()], it.value());
  SpMat R(static_cast<int>(keep.size()), static_cast<int>(keep.size()));
  R.setFromTriplets(trip.begin(), trip.end());
  R.makeCompressed();
  return R;
}

}  // namespace

StaticSolution cantilever_tip_force(const Beam& beam, int elements, double P, int min_load_steps,
                                    double newton_tol) {
  check_beam(beam);
  if (min_load_steps < 1)
    throw ModelError("min_load_steps: expected >= 1, got " + std::to_string(min_load_steps));
  const Model model(beam, make_mesh(beam.L, elements));
  const int n = model.dofs();
  // Clamp at X = 0 along n1: x0, y0 and the lateral slope y'0 fixed; x'0 (axial strain) free.
  std::vector<int> free;
  for (int i = 0; i < n; ++i)
    if (i != 0 && i != 1 && i != 3) free.push_back(i);
  const int tip_y = n - 3;  // y of the last node

  StaticSolution sol;
  VectorXd q = model.straight(0, 0, 0);
  VectorXd f(n);
  SpMat K = model.pattern();
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;

  double lambda = 0, dlambda = 1.0 / min_load_steps;
  int halvings = 0;
  while (lambda < 1 - 1e-14) {
    const double target = std::min(1.0, lambda + dlambda);
    VectorXd qt = q;
    bool converged = false;
    double previous = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 50; ++it) {
      model.internal_force(qt, f, nullptr);
      f[tip_y] -= target * P;
      VectorXd r(free.size());
      for (std::size_t i = 0; i < free.size(); ++i) r[i] = f[free[i]];
      if (!r.allFinite()) break;
      // Converged at the tolerance, or at the round-off level once Newton stops reducing it.
      const double res = r.norm();
      if (res <= newton_tol * std::abs(P) ||
          (it > 0 && res <= model.force_roundoff(qt) && res > 0.1 * previous)) {
        converged = true;
        break;
      }
      previous = res;
      K.coeffs().setZero();
      model.internal_force(qt, f, &K);
      const SpMat Kr = restrict_to(K, free, n);
      lu.compute(Kr);
      if (lu.info() != Eigen::Success) break;
      const VectorXd dq = -lu.solve(r);
      if (!dq.allFinite()) break;
      for (std::size_t i = 0; i < free.size(); ++i) qt[free[i]] += dq[i];
      ++sol.newton_iterations;
      if (dq.lpNorm<Eigen::Infinity>() <= 64 * std::numeric_limits<double>::epsilon() * beam.L) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      dlambda *= 0.5;
      if (++halvings > 30) {
        sol.reason = "load stepping stalled at load factor " + std::to_string(lambda);
        return sol;
      }
      continue;
    }
    q = qt;
    lambda = target;
    ++sol.load_steps;
  }
  sol.ok = true;
  sol.q = q;
  const Eigen::Vector2d tip = q.segment<2>(n - 4), g = q.segment<2>(n - 2);
  sol.u = beam.L - tip[0];
  sol.w = tip[1];
  sol.phi = std::atan2(g[1], g[0]);
  return sol;
}

LinearFrequencies linear_frequencies(const Beam& beam, int elements, Support support, double tip_mass) {
  check_beam(beam);
  if (!(tip_mass >= 0 && std::isfinite(tip_mass))) throw ModelError("tip mass: expected a finite mass >= 0 kg");
  Model model(beam, make_mesh(beam.L, elements));
  if (tip_mass > 0) model.add_tip_mass(tip_mass);
  const int n = model.dofs();
  const VectorXd q = model.straight(0, 0, 0);
  VectorXd f(n);
  SpMat K = model.pattern();
  model.internal_force(q, f, &K);
  const Eigen::MatrixXd Kd(K), Md(model.mass());

  // Along n1 the axial coordinates (x, x') and the lateral ones (y, y') decouple.
  std::vector<int> axial, lateral;
  for (int i = 0; i < n; i += 4) {
    if (!(support == Support::cantilever && i == 0)) axial.push_back(i);  // x0 clamped
    axial.push_back(i + 2);                                               // x'0 free even when clamped
    if (!(support == Support::cantilever && i == 0)) {
      lateral.push_back(i + 1);
      lateral.push_back(i + 3);
    }
  }
  const auto solve = [&](const std::vector<int>& idx) {
    const int m = static_cast<int>(idx.size());
    Eigen::MatrixXd Ks(m, m), Ms(m, m);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) Ks(a, b) = Kd(idx[a], idx[b]), Ms(a, b) = Md(idx[a], idx[b]);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ks, Ms, Eigen::EigenvaluesOnly);
    std::vector<double> w;
    for (int k = 0; k < m; ++k) w.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[k])));
    std::sort(w.begin(), w.end());
    return w;
  };
  LinearFrequencies out;
  out.axial = solve(axial);
  out.bending = solve(lateral);
  if (support == Support::free_free) {
    out.rigid = {out.axial[0], out.bending[0], out.bending[1]};
    out.axial.erase(out.axial.begin());
    out.bending.erase(out.bending.begin(), out.bending.begin() + 2);
  }
  return out;
}

}  // namespace flexkane::fe
