// The field models' analytic Jacobians (issue 25 part 2): df/dq, df/du and
// D[r + n k] = sum_s dM_rs/dq_k a_s, as derivative densities of the pointwise densities of
// field_model.hpp, integrated by the same quadrature rule as M and f (so they are the exact
// derivatives of the emitted M and f, to rounding; docs/field_models.md "Analytic Jacobians").
//
// The densities depend on the coordinates and speeds only through the field values at their
// point (s, s', s'', u2, u2', u2'', their rates, F, F_k, F_d, G) and the rigid variables. The
// chain rule runs in three stages per node, each reading only the ones before it, so that the
// kernel computes every partial once:
//   1. the partials of the node's intermediates (the acceleration remainder A1, A2 and the
//      strain-energy gradient E_*) with respect to each field value, and B = V a (the velocity
//      field of the vector a);
//   2. their total derivatives with respect to each coordinate and speed, through the field
//      values' own derivatives: the node table (d s / d q1_i = phi1_i, ...), F_k (dF/dq2_k),
//      H_kj = d F_k / d q2_j = int_0^x f''(u2') phi2_k' phi2_j' (another sum of the cumulative
//      pass; the quadratic law's I_jk), HU_k = sum_j H_kj q2dot_j (dF_d/dq2_k), and
//      dG/dq2_k = int f''' (u2dot')^2 phi2_k', dG/dq2dot_k = 2 int f'' u2dot' phi2_k';
//   3. the derivative densities of each row of f and of M a.
// Kept apart from the emitter (field_emit.cpp) and from the densities' derivation
// (field_model.cpp): a new density term is differentiated here without change.
#pragma once

#include <string>
#include <vector>

#include "flexkane/generator/field_model.hpp"

namespace flexkane::gen {

// A quantity of a node loop's stage: array[index] = value, read by later stages as `sym`.
struct JacobianLocal {
  std::string array;
  int index = 0;
  symbol sym;
  ex value;
};

struct FieldJacobian {
  explicit FieldJacobian(const FieldDerivation& d);

  std::vector<symbol> a;       // mass_jacobian's vector a (n)
  std::vector<symbol> H, HR;   // d F_k / d q2_j at the node and at dR, packed k, j <= k
  std::vector<symbol> GQ, GU;  // dG/dq2_k, dG/dq2dot_k at the node (the cumulative pass's)
  // At an inner point of the cumulative pass (the node's symbols w, wd and their aux): the
  // densities of H, GQ and GU, in the order of the pass's own f_value, f_slope, f_rate.
  ex foreshortening_curvature;   // f''(w) = d f'(w) / dw
  ex rate_slope;                 // d (f''(w) wd^2) / dw
  ex rate_speed;                 // d (f''(w) wd^2) / dwd
  bool tabulated_pairs = false;  // the quadratic law: H and HR are the tabulated I_jk, G' = 0

  std::vector<JacobianLocal> first;   // stage 1 (and HU)
  std::vector<JacobianLocal> second;  // stage 2
  // Stage 3, densities per unit length at the node: d f_r / d x_j for x = (q, u), j < 2n
  // (without the loads), and d (M a)_r / d q_k.
  std::vector<std::vector<ex>> forcing, mass;
  // The loads' generalized active forces differentiated, in the torque's and force's point
  // symbols (with HR): [r][j], j < 2n.
  std::vector<std::vector<ex>> loads;
  // The tip body's part (issue 27; empty without one), in the tip point's symbols with HC
  // (d F_k / d q2_j at L, packed like H) and GQC, GUC (G's derivatives at L): stage locals (the
  // partials of the tip's force by each field value at L: tip_forcing_first; B_C = (V_C a, w_C a)
  // and its partials: tip_mass_first), then d f_tip,r / d x_j [r][j], j < 2n, and
  // d (M_tip a)_r / d q_k [r][k].
  // The distributed load's density differentiated, [r][j], j < 2n: in the node's symbols (with H
  // at the load rule's node), integrated by that rule (empty without the load).
  std::vector<std::vector<ex>> distributed;
  std::vector<symbol> HC, GQC, GUC;
  std::vector<JacobianLocal> tip_forcing_first, tip_mass_first;
  std::vector<std::vector<ex>> tip_forcing, tip_mass;
};

}  // namespace flexkane::gen
