// The field models `consistent` (issue 11) and `nonlinear` (issue 17): Kane's method done
// pointwise, for kernels that apply a quadrature rule over the span at run time.
//
// Nothing of the inertia is truncated. The position of a generic point P of the neutral axis is
//   r_OP = (x + u1) a1 + u2 a2,   u1 = s - F(x),   F(x) = int_0^x f(u2'(xi)) dxi,
// with s = sum phi1_i q1_i and u2 = sum phi2_k q2_k, and a foreshortening law f: Eq. 10's
// f(w) = w^2/2 (consistent) or the exact f(w) = 1 - sqrt(1 - w^2) of an inextensible bending
// field (nonlinear). The generator derives, as functions of the field values at one point
// (u2, u2', u2'', s, s', s'', their rates, and the cumulative integrals F, dF/dq2_k and
// G = qdot2^T (d^2 F/dq2^2) qdot2), the partial velocities v_P,r, the acceleration remainder
// (a_P with every acceleration zero), the strain-energy density and its gradient, and the load
// terms; the emitted kernels integrate them over the span:
//   M_rs = int rho v_P,r . v_P,s dx   (symmetric, positive definite for every q)
//   f_r  = -int rho a_rem . v_P,r dx - dU/dq_r + T . w_B,r + R . v_Q,r
// with the nested integrals F, dF/dq2 and G from one cumulative pass (docs/field_models.md).
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "flexkane/model_id.hpp"

namespace flexkane::gen {

using GiNaC::ex;
using GiNaC::symbol;

// u1 = s - int_0^x f(u2'): the law f.
enum class Foreshortening {
  quadratic,  // f(w) = w^2/2 (Eq. 10)
  exact,      // f(w) = 1 - sqrt(1 - w^2): |r'| = 1 for s = 0 exactly; needs |u2'| < 1
  series      // f(w) = w^2/2 + w^4/8: the exact law's series to w^4
};

// The strain energy U = 1/2 int (EA eps^2 + EI kappa^2) dx per reference length, with the
// planar measures of the FE reference, eps = |r'| - 1 and kappa = (r' x r'') / |r'|^2.
enum class StrainMeasure {
  degree4,  // expanded to degree 4 in the elastic coordinates (the consistent model)
  exact     // unexpanded (the nonlinear model)
};

// How the kernels evaluate the span integrals of M(q) and of the forcing: by the outer rule at
// every call (the shipped form), or as polynomials in q and u whose coefficients are modal
// integrals of products of mode factors (and of the inner integrals I_jk), tabulated by the same
// rule once per parameter set (field_modal.hpp; the quadratic law and the degree-4 energy only:
// issue 11's measurement, docs/field_models.md); the polynomials printed as straight-line code
// (modal) or as index tables and one loop (modal_table); or M alone as straight-line polynomials
// and f by quadrature (modal_mass: the modal form wins M at every size, f only at small ones).
enum class SpanIntegrals { quadrature, modal, modal_table, modal_mass };

struct FieldSpec {
  int n_stretch = 2;  // mu1 >= 0
  int n_bending = 3;  // mu2 >= 1
  LoadSet loads;
  bool hub = false;  // a rigid hub at the left end (issue 27): its mass, inertia and radius as properties
  // Structural damping (issue 27, docs/damping.md): Kelvin-Voigt's eta_KV and the modal dashpots
  // c2_k as properties.
  bool damping = false;
  // A tapered beam (issue 27, docs/tapered.md): rho, EA, EI at each outer node from the node table
  // (the runtime evaluates the scene's tables there) instead of the properties.
  bool taper = false;
  bool tip = false;  // a rigid body at s = L (issue 27): its mass, inertia and offset as properties
  Foreshortening foreshortening = Foreshortening::quadratic;
  StrainMeasure strain = StrainMeasure::degree4;
  // Gauss-Legendre orders: the outer rule over [0, L]; the inner rule on each panel between
  // consecutive outer nodes (the cumulative pass, panels [0, x_1], ..., [x_N, L]); the rule over
  // [0, dR] for the force's point. 0 picks the default for the mode counts.
  int outer_order = 0, inner_order = 0, force_order = 0;
  SpanIntegrals integrals = SpanIntegrals::quadrature;
};

// consistent: Eq. 10 and the energy to degree 4; nonlinear: the exact law and measures.
using flexkane::is_field_variant;
FieldSpec field_spec(const ModelId& id);  // throws SpecError for the truncated variants
// Orders the kernels use for a spec (its own, or the defaults).
int outer_order(const FieldSpec& spec);
int inner_order(const FieldSpec& spec);
int force_order(const FieldSpec& spec);

// Gauss-Legendre rule on [0, 1] (nodes ascending), computed in 40-digit arithmetic (CLN) and
// rounded once, so the emitted numbers do not depend on the machine's libm.
struct GaussRule {
  std::vector<double> node, weight;
};
const GaussRule& gauss_legendre(int order);

// The symbols of the field values at one point of the span (a quadrature node, the torque's
// cross section or the force's point), and the mode factors there.
struct PointSymbols {
  PointSymbols(const std::string& tag, int n_stretch, int n_bending);
  symbol x;                                   // m from the left end
  std::vector<std::vector<symbol>> phi1, phi2;  // [d][i]: d^d phi_i/dx^d at x, d = 0, 1, 2
  symbol s, s1, s2, u2, w, w2;                // s, s', s'', u2, u2', u2'' at x (m, 1, 1/m)
  symbol sd, u2d, wd;                         // sdot, u2dot (m/s), u2dot' (1/s)
  symbol F, Fd, G;                            // F(x) (m), its rate sum_k F_k q2dot_k, and G (1/(m s^2))
  std::vector<symbol> Fk;                     // F_k = dF/dq2_k (1)
  symbol c, ic, nr, inr;                      // sqrt(1 - w^2), 1/c; |r'|, 1/|r'|
};

class FieldDerivation {
 public:
  explicit FieldDerivation(const FieldSpec& spec);

  const FieldSpec& spec() const { return spec_; }
  int n() const { return n_; }

  // Rigid and elastic variables (the ABI's order), loads, properties.
  symbol theta, xs, ys, v1, v2, w3, v1d, v2d, w3d;
  std::vector<symbol> q1, q2, q1d, q2d, q1dd, q2dd;
  symbol T, Ra1, Ra2, Rn1, Rn2;
  symbol rho, EA, EI, L, dT, dR;
  symbol gx, gy;  // gravity g = gx n1 + gy n2 (m/s^2), kernel properties when the model carries it
  // The hub (issue 27): its mass, inertia about its centre H and radius (H = O - r_hub a1);
  // loads on it, a torque Th and a force at H along a1, a2 (Rha*) and n1, n2 (Rhn*).
  symbol m_hub, J_hub, r_hub, Th, Rha1, Rha2, Rhn1, Rhn2;
  // A distributed load (issue 27, slot D): D = (Da1 + Dn1 cos + Dn2 sin) a1 + (Da2 - Dn1 sin +
  // Dn2 cos) a2 per unit length (N/m; a1, a2 turn with the root section, as the forces' do) on the
  // span [dD0, dD1] (kernel properties).
  symbol Da1, Da2, Dn1, Dn2, dD0, dD1;
  std::vector<ex> coordinates, speeds, accelerations, loads;

  PointSymbols node, torque_point, force_point;  // generic quadrature node; x = dT; x = dR
  symbol A1, A2;  // the acceleration remainder's measure numbers, named for emission
  // dU/d(field value) at the node, named for emission: s', s'', u2', u2''.
  symbol E_s1, E_s2, E_w, E_w2;

  // ---- the cumulative pass, at an inner point (field values of `node`)
  ex foreshortening;        // f(w)
  ex foreshortening_slope;  // f'(w)
  ex foreshortening_rate;   // f''(w) wd^2
  // ---- auxiliary quantities (the kernel computes them before the densities)
  ex axial_slope;           // 1 + u1' = 1 + s' - f(w)
  ex stretch_squared;       // |r'|^2 (nr = sqrt of it)
  // ---- kinematics at the node, measure numbers in A
  ex position_a1, position_a2;            // r_OP, m
  ex velocity_a1, velocity_a2;            // v_P, m/s
  std::vector<ex> partial_velocity_a1, partial_velocity_a2;  // v_P,r
  // a_P with all accelerations zero, minus gravity's field g when the model carries it (m/s^2):
  // the inertia and gravity densities are then one, -rho (a_rem - g) . v_P,r.
  ex remainder_a1, remainder_a2;
  ex gravity_a1, gravity_a2;  // g in A (0 without gravity)
  // ---- densities per unit length at the node
  std::vector<std::vector<ex>> mass_density;  // rho v_r . v_s (r, s), symmetric
  std::vector<std::vector<ex>> mass_density_at_rest;  // the same at q = 0
  std::vector<ex> inertia_force_density;      // -rho (A1, A2) . v_P,r, with A1, A2 the symbols
  std::vector<ex> elastic_force_density;      // -dU/dq_r density, with E_* the symbols
  ex strain_energy_density;                   // J/m
  ex gravity_potential_density;               // -rho g . r_P (J/m; 0 without gravity)
  ex energy_gradient[4];                      // d(density)/d(s', s'', u2', u2'')
  ex kinetic_energy_density;                  // rho |v|^2 / 2
  ex momentum_density_a1, momentum_density_a2;  // rho v in A
  ex angular_momentum_density;                // rho (r_OP x v) . a3 (about O)
  // ---- loads: generalized active forces, in the symbols of torque_point / force_point
  std::vector<ex> active_force;  // T . w_B,r + R . v_Q,r
  ex cross_section_angle_slope[2];  // d psi / d(s', u2') at dT (psi: the section's angle to a1)
  // ---- the hub (rigid, no field values; 0 without a hub): point terms added after the span's
  // quadrature. M_hub[r][s] = m_hub v_H,r . v_H,s + J_hub (w3, w3), constant; hub_force[r] =
  // -m_hub a_rem,H . v_H,r + m_hub g . v_H,r + Th (w3) + R_h . v_H,r; its outputs' parts.
  std::vector<std::vector<ex>> hub_mass;
  std::vector<ex> hub_force;
  ex hub_kinetic_energy, hub_momentum_a1, hub_momentum_a2, hub_angular_momentum, hub_potential;
  // ---- damping (issue 27; 0 without): Rayleigh's dissipation function D = int d dx +
  // 1/2 sum c2_k q2dot_k^2, its density d = 1/2 eta_KV (EA epsdot^2 + EI kappadot^2) in the
  // model's own measures (those of its strain energy: exact for nonlinear, expanded to degree 4
  // for consistent) at the node, with the field rates s1d = sdot', s2d = sdot'', wd = u2dot',
  // w2d = u2dot''. Its gradient by those rates is added to the energy gradient (so E_* are the
  // stress resultants, elastic and viscous, and F_r -= dD/du_r follows as -dU/dq_r does); the
  // dashpots' -c2_k q2dot_k join the point terms of active_force.
  symbol eta_KV;
  std::vector<symbol> c2;
  symbol s1d, s2d, w2d;        // the node's sdot', sdot'' (1/s, 1/(m s)), u2dot'' (1/(m s))
  ex dissipation_density;      // W/m
  ex dissipation_gradient[4];  // d(density)/d(s1d, s2d, wd, w2d)
  // ---- equations
  std::vector<ex> kinematics;    // qdot(q, u)
  // ---- the distributed load (0 without one): its generalized active force's density D . v_P,r
  // at a point of its span, in the node's symbols (the kernels integrate it by a rule of their own
  // over [0, dD1] minus one over [0, dD0], each with its own cumulative pass).
  std::vector<ex> distributed_density;
  // ---- the tip body (issue 27; empty without one): a rigid body whose centre C sits at e_tip
  // beyond the right end along the end section's exact direction r'(L)/|r'(L)|, turning with it
  // (angle theta + psi(L)). In the symbols of tip_point (the field values at x = L, with F, F_k, G
  // of the cumulative pass at L) and tip_s1d (the rate of s' at L): point terms added after the
  // quadrature, as the hub's. tip_mass[r][s] = m_tip v_C,r . v_C,s + J_tip w_C,r w_C,s;
  // tip_force[r] = -m_tip (a_rem,C - g) . v_C,r - J_tip alpha_rem,C w_C,r.
  symbol m_tip, J_tip, e_tip;
  PointSymbols tip_point;
  symbol tip_s1d;
  ex tip_position_a1, tip_position_a2, tip_velocity_a1, tip_velocity_a2, tip_angular_velocity;
  std::vector<ex> tip_partial_a1, tip_partial_a2, tip_partial_w;  // v_C,r and w_C,r
  std::vector<std::vector<ex>> tip_mass;
  std::vector<ex> tip_force;
  ex tip_kinetic_energy, tip_momentum_a1, tip_momentum_a2, tip_angular_momentum, tip_potential;
  // d/dt of an expression in tip_point's symbols (field values, their rates, aux symbols), with
  // the rates' own rates `second` (the field accelerations, or zero and G).
  ex tip_time_derivative(const ex& e, const std::vector<std::pair<ex, ex>>& second) const;

  // Total derivative of a pointwise expression with respect to a field value of `p`
  // (s1, s2, w or w2), through the auxiliary symbols c, ic, nr, inr.
  ex field_derivative(const ex& e, const PointSymbols& p, const symbol& field) const;
  // The auxiliary symbols' values in terms of the field values (for evaluation in tests).
  GiNaC::exmap auxiliary_values(const PointSymbols& p) const;

 private:
  ex f_of(const ex& w, const PointSymbols& p) const;  // f(w) in the symbols of p
  ex point_position(const PointSymbols& p, int component) const;  // r_OP . a1 or a2
  ex point_velocity(const PointSymbols& p, int component) const;  // v_P . a1 or a2
  ex partial_velocity(const ex& v, const PointSymbols& p, int speed) const;  // d v / d u_speed
  void derive_point_kinematics();
  void derive_energy();
  void derive_loads();
  void derive_gravity();
  void derive_hub();
  void derive_damping();
  void derive_tip();
  void derive_distributed();

  FieldSpec spec_;
  int n_ = 0;
};

}  // namespace flexkane::gen
