// The FE's equations in a turning frame (fe_linear.cpp), shared by the FE's operating points
// and linear model. Internal to flexkane::linear; only with the FE (FLEXKANE_HAVE_FE).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "flexkane/fe.hpp"
#include "flexkane/linear.hpp"

namespace flexkane::linear {

// The scene's FE model and what its equations need, built once.
struct FeEquations {
  const Scene& scene;
  fe::Model model;
  std::vector<ResolvedHistory> loads;
  Eigen::MatrixXd M;  // the mass matrix, dense (kg, kg m)
  int n;              // dofs
  explicit FeEquations(const Scene& s);

  // The generalized forces in F at time t of the state x in F (N): R^T (f_ext - f_int) minus M
  // times the fictitious accelerations; on the free coordinates M q~'' equals them.
  Eigen::VectorXd forces(const FeFrame& f, double t, const Eigen::VectorXd& x) const;
  // d forces / d q~ and d forces / d q~' (n x n each), from the FE's tangents.
  void tangents(const FeFrame& f, double t, const Eigen::VectorXd& x, Eigen::MatrixXd& Gq,
                Eigen::MatrixXd& Gw) const;
  // The generalized force of load j at unit value (per N or N m) on configuration q (in N).
  Eigen::VectorXd unit_load(std::size_t j, const Eigen::VectorXd& q, double t) const;
};

// The coordinates not in fixed, and a matrix's rows and columns at given indices.
std::vector<int> free_of(int n, const std::vector<int>& fixed);
Eigen::MatrixXd restrict_to(const Eigen::MatrixXd& A, const std::vector<int>& rows,
                            const std::vector<int>& cols);
// R(theta) on every (x, y) pair.
Eigen::VectorXd rotate(const Eigen::VectorXd& v, double theta);

}  // namespace flexkane::linear
