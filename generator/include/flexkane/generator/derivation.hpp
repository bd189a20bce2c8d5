// Kane's method for the Seo-Yoo beam, symbolically, from the kinematics.
//
// Every quantity is carried as a Series: its parts of degree 0, 1, 2 in the elastic
// quantities {q, qdot, qddot}. The rigid speeds v1, v2, w3 and their derivatives are not
// small. Mode functions stay abstract: the spatial symbols below stand for phi1_i(x),
// phi2_i(x) and their x-derivatives, and every spatial integral is replaced by a named
// modal integral (a parameter whose integrand is recorded, see ParamRegistry).
#pragma once

#include <ginac/ginac.h>

#include <functional>
#include <map>
#include <tuple>
#include <string>
#include <vector>

#include "flexkane/model_id.hpp"

namespace flexkane::gen {

using GiNaC::ex;
using GiNaC::symbol;

// Degree-graded expression: c[k] is the part of degree k in the elastic quantities.
class Series {
 public:
  static constexpr int kMaxOrder = 2;
  Series() : c(kMaxOrder + 1, ex(0)) {}
  static Series of(const ex& degree0, const ex& degree1 = 0, const ex& degree2 = 0);

  // The sum of the parts of degree <= order.
  ex upto(int order) const;
  Series map(const std::function<ex(const ex&)>& f) const;

  Series operator+(const Series& o) const;
  Series operator-(const Series& o) const;
  Series operator-() const;
  Series operator*(const ex& rigid_factor) const;  // a factor of degree 0
  // Product, parts of degree > order dropped before they are formed.
  friend Series product(const Series& a, const Series& b, int order);

  std::vector<ex> c;
};

// Measure numbers in frame A (a1, a2) of a planar vector.
struct Vec2 {
  Series a1, a2;
};
Series dot(const Vec2& a, const Vec2& b, int order);

// Where a field is evaluated: the right end, the torque's cross section, the force's point, and
// the ends of a distributed load's span [dD0, dD1] (the upper limits of its integrals).
enum class Location { L, torque, force, span_from, span_to };

// One mode-function factor (as in the ABI): field 1 = stretch, 2 = bending; mode 1-based.
struct SpatialFactor {
  int field = 0, mode = 0, derivative = 0;
  auto operator<=>(const SpatialFactor&) const = default;
};

// Weight of a modal integral: x^power (plain), or the result of swapping the order of a
// double integral, int_x^L xi^power prod tail_factors(xi) dxi; without tail factors that is
// the polynomial (L^(power+1) - x^(power+1))/(power+1).
struct Weight {
  enum class Kind { power_of_x, tail } kind = Kind::power_of_x;
  int power = 0;
  std::vector<SpatialFactor> tail_factors;  // sorted; only for Kind::tail
  auto operator<=>(const Weight&) const = default;
};

// A model parameter: a property of the scene, a modal integral, or a point value.
struct ParamDesc {
  enum class Kind { property, integral, point_value } kind = Kind::property;
  std::string name;
  Location location = Location::L;  // upper limit (integral) or point (point_value)
  std::vector<SpatialFactor> factors;
  Weight weight;
  symbol sym;
  // Canonical order: properties, then integrals, then point values, each by structure.
  std::tuple<int, int, std::vector<SpatialFactor>, Weight, std::string> key() const;
};

// Every symbol of the derivation, created in one fixed order.
struct Symbols {
  explicit Symbols(const ModelId& spec);

  symbol t, theta, xs, ys;                 // time; attitude of A; position of O in N
  symbol v1, v2, w3, v1d, v2d, w3d;        // rigid speeds (frame A) and their derivatives
  std::vector<symbol> q1, q2, q1d, q2d, q1dd, q2dd;  // elastic coordinates, speeds, accelerations
  symbol T, Ra1, Ra2, Rn1, Rn2;            // load measure numbers
  // Gravity, m/s^2 in N (issue 27): kernel properties, not load inputs, so that the outputs
  // kernel (which takes no loads) has its potential; constant over a run.
  symbol gx, gy;
  symbol Th, Rha1, Rha2, Rhn1, Rhn2;       // loads on the hub (slot H): torque, force at its centre
  symbol Da1, Da2, Dn1, Dn2;               // a distributed load (slot D), N/m along a1, a2, n1, n2
  symbol dD0, dD1;                         // its span [dD0, dD1], m from O (kernel properties)
  symbol rho, EA, EI, L, dT, dR;           // properties
  symbol m_tip, J_tip, e_tip;              // the tip body's properties (kg, kg m^2, m; issue 27)
  symbol m_hub, J_hub, r_hub;              // the hub's (kg, kg m^2 about its centre, m)
  // Structural damping (issue 27, docs/damping.md): the Kelvin-Voigt time eta_KV (s) and a modal
  // dashpot c2_k (N s/m per unit q2_k) on each bending coordinate; kernel properties.
  symbol eta_KV;
  std::vector<symbol> c2;
  bool damping = false;                    // the model carries damping (properties eta_KV, c2_k)
  bool tip = false;                        // the model carries a tip body
  bool hub = false;                        // the model carries a hub
  bool gravity = false;                    // the model carries gravity (properties gx, gy)
  bool distributed = false;                // the model carries a distributed load (properties dD0, dD1)
  // A tapered beam (issue 27): rho(x), EA(x), EI(x) are factors inside the modal integrals
  // (fields FK_FIELD_RHO, FK_FIELD_EA, FK_FIELD_EI of kernel_abi.h), not the properties rho, EA, EI.
  bool taper = false;
  symbol x;                                // position along the undeformed axis
  std::vector<std::vector<symbol>> s, b;   // s[d][i] = d^d phi1_{i+1}/dx^d, b[d][i] likewise phi2
  std::vector<std::vector<symbol>> inner;  // inner[j][k], j <= k: int_0^x phi2_j' phi2_k' dxi

  int n_stretch = 0, n_bending = 0, n = 0;
  std::vector<ex> coordinates, speeds, accelerations;  // in the ABI's order
  std::vector<ex> loads;                               // the loads the model carries
};

class ParamRegistry {
 public:
  explicit ParamRegistry(const Symbols& s);
  // The named modal integral int_0^upper weight(x) prod factors(x) dx.
  ex integral(std::vector<SpatialFactor> factors, Weight w, Location upper);
  // A mode factor evaluated at a location.
  ex point_value(const SpatialFactor& f, Location at);
  ex property(Location at) const;  // x at the location: L, dT or dR

  // All parameters in canonical order (properties first).
  std::vector<ParamDesc> ordered() const;

 private:
  const Symbols& s_;
  std::vector<ParamDesc> properties_;
  std::map<std::tuple<int, int, std::vector<SpatialFactor>, Weight>, ParamDesc> by_key_;
};

class Derivation {
 public:
  explicit Derivation(const ModelId& spec);

  const Symbols& symbols() const { return s_; }
  const ParamRegistry& params() const { return params_; }

  // d/dt by the chain rule (q -> qdot -> qddot, v -> vdot, theta -> w3).
  ex time_derivative(const ex& e) const;
  Series time_derivative(const Series& e) const;
  // d/dx of spatial symbols (x, mode functions, inner integrals).
  ex space_derivative(const ex& e) const;
  Series space_derivative(const Series& e) const;
  // int_0^L e dx, with every spatial monomial replaced by its named modal integral.
  ex integrate(const ex& e);
  // int_0^L p(x) e dx for the beam property p (FK_FIELD_RHO, FK_FIELD_EA, FK_FIELD_EI): for a
  // tapered model p(x) is a factor of every integral (inside the tail of a swapped double
  // integral), otherwise the property symbol times integrate(e) (issue 27).
  ex integrate_weighted(int property_field, const ex& e);
  // int_dD0^dD1 e dx over a distributed load's span: int_0^dD1 - int_0^dD0, each monomial a modal
  // integral with that upper limit (an inner integral swapped to plain ones; e's monomials may
  // carry x^n and mode factors, or x^n and one inner integral).
  ex integrate_span(const ex& e);
  // int_0^upper e dx (integrate_span's halves).
  ex integrate_upto(const ex& e, Location upper);
  // The field evaluated at a location: spatial symbols replaced by point values.
  ex at(const ex& e, Location where);
  Vec2 at(const Vec2& v, Location where);
  Series at(const Series& v, Location where);

  // Kinematics of the generic point P, measure numbers in A, exact to second order.
  Series u1, u2;          // deformation (Eq. 10 for present, u1 = s for classical)
  Vec2 position;          // r_OP = (x + u1) a1 + u2 a2, m
  Vec2 velocity;          // v_P in N (Eq. 4), m/s
  Vec2 acceleration;      // a_P in N (Eq. 5), m/s^2
  Series angular_velocity_B;  // w_B . a3 at x = dT (Eq. 6), rad/s
  Vec2 velocity_Q;            // v at x = dR

  std::vector<Vec2> partial_velocity;            // v_P,r for each generalized speed
  std::vector<Series> partial_angular_velocity;  // w_B,r
  std::vector<Vec2> partial_velocity_Q;          // v_Q,r
  // The tip body (issue 27), when the model has one: its centre C at e_tip beyond s = L along
  // the end cross section, whose angle to a1 is beta = atan(u2'(L) / (1 + u1'(L))) (to degree 2).
  Series tip_angle;                              // beta, rad
  Vec2 tip_position, tip_velocity, tip_acceleration;  // r_OC, v_C, a_C in A
  Series tip_angular_velocity, tip_angular_acceleration;  // w3 + beta', its derivative
  std::vector<Vec2> partial_velocity_tip;        // v_C,r
  std::vector<Series> partial_angular_velocity_tip;  // w_tip,r
  // The hub (issue 27), when the model has one: a rigid body whose centre H sits at -r_hub a1
  // from O, rotating with A.
  Vec2 hub_position, hub_velocity, hub_acceleration;  // r_OH, v_H, a_H in A
  std::vector<Vec2> partial_velocity_hub;             // v_H,r
  // Gravity's measure numbers in A (g = g1 a1 + g2 a2), zero without gravity.
  ex gravity_a1 = 0, gravity_a2 = 0;

  // Kane's quantities, truncated to first order, integrals named (rho included).
  std::vector<ex> generalized_inertia_force;  // F*_r = -int rho a_P . v_P,r dx
  std::vector<ex> generalized_active_force;   // F_r = -dU/dq_r + T . w_B,r + R . v_Q,r
  ex strain_energy;                           // U (exact: quadratic)
  // Rayleigh's dissipation function (issue 27): R = 1/2 eta_KV int (EA eps'^2 + EI kappa'^2) dx
  // + 1/2 sum c2_k q2dot_k^2 in the model's strain measures (eps = s', kappa = u2''); its
  // generalized forces -dR/du_r are part of F_r. 0 without damping.
  ex dissipation = 0;
  // Gravity's potential -g . (m_total r_O + int rho r_OP dx + m_tip r_OC), to degree 2; 0 without
  // gravity. The outputs' "strain energy" entry is strain_energy + gravity_potential.
  ex gravity_potential = 0;

  // Equations of motion M(q) udot = f.
  std::vector<std::vector<ex>> mass;  // mass[r][s]
  std::vector<ex> forcing;
  std::vector<ex> kinematics;  // qdot in terms of q and u

  // tip_lateral, tip_axial, momentum (N), angular momentum about O*, kinetic and strain
  // energy, to second order (the ABI's FK_OUTPUT_* order).
  std::vector<ex> outputs;

  // int rho v_r . v_s dx truncated to `order` (tests compare M against it).
  ex gram_entry(int r, int s, int order);

 private:
  void derive_kinematics();
  void derive_tip_kinematics();
  void derive_hub_kinematics();
  void derive_generalized_forces();
  // The distributed load's generalized active force for speed r (slot D).
  ex distributed_force(int r);
  void derive_equations();
  void derive_outputs();

  struct SpatialTerm;
  SpatialTerm split(const ex& term) const;

  ModelId spec_;
  Symbols s_;
  ParamRegistry params_;
  std::map<ex, int, GiNaC::ex_is_less> spatial_index_;  // spatial symbol -> index into info_
  struct SpatialInfo {
    enum class Kind { x, mode, inner } kind;
    SpatialFactor factor;  // mode
    int j = 0, k = 0;      // inner (1-based)
  };
  std::vector<SpatialInfo> spatial_info_;
  GiNaC::exmap time_map_;  // symbol -> its time derivative
};

}  // namespace flexkane::gen
