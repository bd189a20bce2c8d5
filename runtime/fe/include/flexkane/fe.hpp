// The nonlinear finite-element reference model (docs/spec.md "Nonlinear FE reference", issue 4).
//
// Formulation: planar ANCF cable elements (absolute nodal coordinates, cubic Hermite interpolation of
// the position r(X) with nodal coordinates r and dr/dX; Gerstmayr & Irschik, J. Sound Vib. 318 (2008)).
// Euler-Bernoulli kinematics, exact in large rotation and large deflection: the axial strain is
// eps = |r'| - 1 and the curvature kappa = (r' x r'') / |r'|^2, the derivative of the cross-section
// angle phi = atan2(r'_y, r'_x) with respect to the undeformed arc length X (Reissner's planar beam
// with the shear strain held at zero). Strain energy U = 1/2 int EA eps^2 + EI kappa^2 dX. The mass
// matrix int rho S^T S dX is constant; there is no rotary inertia (as in the modal model); frame A
// is the left-end cross section, a1 = r'(0) / |r'(0)|.
//
// Time integration: generalized-alpha in the form of Arnold & Brüls (Multibody Syst. Dyn. 18, 2007;
// parameters of Chung & Hulbert, J. Appl. Mech. 60, 1993), equations of motion at t_{n+1}, Newton
// iterations on the consistent tangent. rho_infinity = 1 is the average-acceleration rule: no
// numerical dissipation.
//
// Units SI. Generalized coordinates q, per node i (4 each): x_i, y_i (m, position in N),
// dx/dX_i, dy/dX_i (dimensionless, the slope in N). Element e owns q[4e .. 4e+7].
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <functional>
#include <string>
#include <vector>

#include "flexkane/errors.hpp"  // ModelError for bad settings
#include "flexkane/progress.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::fe {

// Runs a scene with scene.fe settings (scheme, elements, rho_infinity, time_step, adaptive,
// newton_tol, newton_max_iterations). The history has the columns of every method (Recorder in
// result.hpp): the contract columns, omega (rad/s, rate of the left-end cross section),
// momentum_n1, momentum_n2 (N s, linear momentum in N), angular_momentum (kg m^2/s, about O* of N,
// along n3), kinetic_energy, strain_energy, energy (J); then x_cm, y_cm (m, centre of mass in N).
// Throws ModelError for bad settings; a numerical failure (Newton not converging) is
// reported in the RunResult (ok = false, failure = "newton") with the history up to the failure.
RunResult simulate(const Scene& scene);

// Time integration schemes (scene.fe.scheme; Options override it). generalized_alpha is the
// default. energy_momentum is the midpoint rule with a discrete gradient of the strain energy
// (Simo & Tarnow 1992; Gonzalez 1996): it conserves energy and linear and angular momentum exactly
// once the loads vanish and stays stable at steps where rho_infinity = 1 generalized-alpha blows up,
// without numerical dissipation; rho_infinity is ignored by it.
using Scheme = FeScheme;  // choices.hpp names them
Scheme parse_scheme(const std::string& name);  // "generalized-alpha" | "energy-momentum"; ModelError else
std::string scheme_name(Scheme scheme);
struct Options {
  Scheme scheme = Scheme::generalized_alpha;
  bool keep_states = false;  // RunResult::states: the coordinates q at every history row (shapes)
  bool keep_velocities = false;  // with keep_states: each state is [q, v] (linearization, issue 26)
  std::function<void(const RunProgress&)> progress = {};  // at every output sample; may be empty
  // Adaptive mode only, for comparisons (docs/dense_output.md): the steps stop at every output
  // sample instead of the samples being interpolated inside the steps.
  bool stop_at_samples = false;
  // Adaptive mode only, a diagnostic: at every interpolated sample, the interpolated q against one
  // step of the scheme from the step's start to the sample; summary "interpolation_error" (max,
  // median) in the units of the step control, atol + rtol L for positions, atol + rtol for slopes.
  // Its Newton iterations count in the summary's figures and cpu_s.
  bool measure_interpolation = false;
  // On a stop request (interrupt.hpp) the run ends at its next step: it throws Interrupted, or
  // with keep_interrupted returns what it computed (failure "interrupted"), as SimulateOptions.
  bool keep_interrupted = false;
};
RunResult simulate(const Scene& scene, const Options& options);

// Node positions 0 = X_0 < ... < X_elements = L along the undeformed axis: uniform, except that a
// node is put at every point of `required` strictly inside (0, L) (load points), the elements
// shared among the pieces in proportion to their length. Throws ModelError when
// elements < 1 or when there are fewer elements than pieces.
std::vector<double> make_mesh(double L, int elements, const std::vector<double>& required = {});

class Model;
// The model fe::simulate builds for a scene: scene.fe.elements elements, a node at every load point.
Model scene_model(const Scene& scene);

// The state [q, v] (in N) a run of scene starts from (its first sample), on model (scene_model's):
// the straight beam in the scene's initial pose and rigid motion, or the driven root's start.
Eigen::VectorXd initial_state(const Scene& scene, const Model& model);

// Interpolation data at a point X of the undeformed axis: the element's first coordinate index
// (it owns q[first .. first+7]) and the Hermite functions H_a, dH_a/dX, d2H_a/dX2 (a = 0..3 for
// r_i, r'_i, r_j, r'_j).
struct Interpolation {
  int first = 0;
  Eigen::Vector4d H, dH, ddH;
};

// The discretized beam: mesh, constant mass matrix, internal forces and their tangent.
class Model {
 public:
  Model(const Beam& beam, std::vector<double> nodes);

  const Beam& beam() const { return beam_; }
  const std::vector<double>& nodes() const { return nodes_; }
  int elements() const { return static_cast<int>(nodes_.size()) - 1; }
  int dofs() const { return 4 * static_cast<int>(nodes_.size()); }

  // Straight, unstressed beam with its left end at (x0, y0) (m, in N) and axis at angle theta (rad).
  Eigen::VectorXd straight(double x0, double y0, double theta) const;
  // Velocities of the rigid motion of configuration q with left-end velocity (vx, vy) (m/s, in N)
  // and angular velocity omega (rad/s).
  Eigen::VectorXd rigid_velocity(const Eigen::VectorXd& q, double vx, double vy, double omega) const;

  const Eigen::SparseMatrix<double>& mass() const { return mass_; }  // kg (and kg m, kg m^2)
  double total_mass() const { return total_mass_; }                  // kg, the tip mass included

  // A rigid body on a node (issue 27: the tip body on the last node, the hub on node 0): mass m,
  // rotary inertia J about its centre C = r + e r' (e the offset along the cross section's axis,
  // m). Its kinetic energy 1/2 m |v_C|^2 + 1/2 J phi'^2 is taken with |r'| = 1 at the node, where
  // it is the constant quadratic form m |r_dot + e r'_dot|^2 + J |r'_dot|^2 of the node's
  // velocities: the neglected part is of the order of the node's axial strain (EA-limited).
  // Added to the mass matrix and the mass moments (momentum, gravity, centre of mass follow).
  void add_rigid_body(int node, double mass, double inertia, double offset);
  void add_tip_mass(double mass) { add_rigid_body(static_cast<int>(nodes_.size()) - 1, mass, 0.0, 0.0); }
  // Gravity's generalized forces (N): the consistent nodal loads g int rho H_a dX, and the tip
  // mass's m g; constant. Its potential -g . (sum of the mass moments times q) = -g . m r_cm (J).
  Eigen::VectorXd gravity_force(double gx, double gy) const;
  double gravity_potential(const Eigen::VectorXd& q, double gx, double gy) const;

  double strain_energy(const Eigen::VectorXd& q) const;  // J
  // Sets f = dU/dq (N); if K is given, adds d2U/dq2 into K (whose pattern must contain pattern()).
  void internal_force(const Eigen::VectorXd& q, Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K) const;
  // Discrete gradient of U between q0 and q1 (N): f . (q1 - q0) = U(q1) - U(q0) exactly, f rotation
  // equivariant at (q0 + q1) / 2 (energy-momentum scheme); if K is given, adds d f / d q1 into K.
  void discrete_internal_force(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, Eigen::VectorXd& f,
                               Eigen::SparseMatrix<double>* K) const;
  // Kelvin-Voigt damping (issue 27, [beam] eta_EI, docs/damping.md): the generalized forces of
  // Rayleigh's R = 1/2 eta int (EA eps_dot^2 + EI kappa_dot^2) dX in the FE's own strain measures,
  // f_d = eta K_mat(q) v with the material tangent K_mat = int B^T (EA deps deps^T + EI dkappa
  // dkappa^T) B only: the geometric part (eps d2eps + kappa d2kappa) would damp the rigid rotation
  // of a prestressed beam, for which eps_dot = kappa_dot = 0. Adds f_d into f (N); if K is given,
  // adds dv_dq eta K_mat into K (the q-derivative of K_mat is left out of Newton's matrix: the
  // iterations converge to the same solution). Returns 2R = v . f_d (W).
  double damping_force(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double eta, Eigen::VectorXd& f,
                       Eigen::SparseMatrix<double>* K, double dv_dq) const;
  // Round-off level of the internal forces at q (N, 2-norm): the slope r' is a difference of nodal
  // positions of size max|x| divided by the element length h, so the strains carry an error of
  // ~eps max|x| / h, and the forces one of ~(EA + EI / h^2) eps max|x| / h. Newton cannot reduce a
  // residual below this level; it is used to recognize stagnation, never alone as convergence.
  double force_roundoff(const Eigen::VectorXd& q) const;
  // The block-tridiagonal sparsity pattern of the element matrices (all stored values zero).
  Eigen::SparseMatrix<double> pattern() const;

  Interpolation at(double X) const;
  Eigen::Vector2d position(const Eigen::VectorXd& q, double X) const;  // r(X), m, in N
  Eigen::Vector2d slope(const Eigen::VectorXd& q, double X) const;     // dr/dX, in N
  double angle(const Eigen::VectorXd& q, double X) const;  // cross-section angle in (-pi, pi], rad

  double kinetic_energy(const Eigen::VectorXd& v) const;                              // J
  Eigen::Vector2d linear_momentum(const Eigen::VectorXd& v) const;                    // N s, in N
  double angular_momentum(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;  // about O*, n3
  Eigen::Vector2d centre_of_mass(const Eigen::VectorXd& q) const;                     // m, in N
  // The kinetic energy and the angular momentum from Mv = mass() * v formed by the caller once,
  // in storage of its own (a run's samples): the same numbers, without a temporary each.
  double kinetic_energy_of(const Eigen::VectorXd& v, const Eigen::VectorXd& Mv) const;
  double angular_momentum_of(const Eigen::VectorXd& q, const Eigen::VectorXd& Mv) const;

 private:
  Beam beam_;
  std::vector<double> nodes_;
  Eigen::SparseMatrix<double> mass_;
  Eigen::VectorXd mass_moment_;  // rho int H_a dX for each coordinate: p = mass_moment_ . v per axis
  double total_mass_ = 0;        // kg
  // Per element and quadrature point: the strain operator (r', r'') = B q_e and the weight le w_k.
  std::vector<Eigen::Matrix<double, 4, 8>> strain_op_;
  std::vector<double> strain_weight_;
  // EA and EI at each of those points (issue 27: a tapered beam's tables at the point's X).
  std::vector<double> strain_EA_, strain_EI_;
};

// Generalized forces of the scene's loads at time t on configuration q (N), added to f; if K is
// given, adds -d f / dq (the loads' part of the tangent stiffness) into K, which must contain
// load_pattern(). Torques do virtual work T delta(phi(X_P)); a force R at X_P does R d . delta r(X_P)
// with d = n1, n2 (fixed) or a1, a2 of the left-end cross section (follower: d depends on r'(0)).
// `resolved` is resolve_loads(scene), resolved once per run (not per right-hand side); the form
// without it resolves on each call.
void add_load_forces(const Scene& scene, const std::vector<ResolvedHistory>& resolved, const Model& model,
                     const Eigen::VectorXd& q, double t, Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K);
void add_load_forces(const Scene& scene, const Model& model, const Eigen::VectorXd& q, double t,
                     Eigen::VectorXd& f, Eigen::SparseMatrix<double>* K);
// The pinned root's torsional spring and damper (issue 27, [root] type = "pinned"): the torque
// tau = -stiffness (phi - theta0) - damping phi' on the root cross section, phi = atan2(r'(0)),
// does virtual work tau delta(phi); added to f (N). If K is given, adds -d f / dq - dv_dq d f / dv
// (dv_dq: the scheme's d v / d q of a Newton increment) into K (node 0's block).
void add_root_torque(const Scene& scene, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& f,
                     Eigen::SparseMatrix<double>* K, double dv_dq);
// The spring's potential 1/2 stiffness (phi - theta0)^2 at q (J).
double root_spring_energy(const Scene& scene, const Eigen::VectorXd& q);

// Model pattern plus the entries the scene's loads touch in the tangent.
Eigen::SparseMatrix<double> load_pattern(const Scene& scene, const Model& model);

// Outputs of a configuration as in history.csv: theta (rad, in (-pi, pi]: unwrap it yourself),
// tip_lateral = (r(L) - r(0)) . a2(0), tip_axial = (r(L) - r(0)) . a1(0) - L (m).
struct TipOutputs {
  double x_left = 0, y_left = 0, theta = 0, tip_lateral = 0, tip_axial = 0;
};
TipOutputs tip_outputs(const Model& model, const Eigen::VectorXd& q);

// Static large deflection of a cantilever (clamped at X = 0 along n1: x, y and the lateral slope
// fixed, the axial slope free) under a dead tip force P along n2 (N), by load-stepped Newton
// (at least min_load_steps equal increments, halved on a failed increment).
struct StaticSolution {
  bool ok = false;
  std::string reason;
  Eigen::VectorXd q;
  int load_steps = 0;
  int newton_iterations = 0;
  double u = 0;    // shortening of the horizontal projection of the tip, m
  double w = 0;    // tip deflection along n2, m
  double phi = 0;  // tip rotation, rad
};
StaticSolution cantilever_tip_force(const Beam& beam, int elements, double P, int min_load_steps = 10,
                                    double newton_tol = 1e-12);

// Linear natural frequencies (rad/s, ascending) of the straight beam from the tangent stiffness and
// the mass matrix at the undeformed state; bending and axial modes separate there. Free-free: the
// rigid-body modes (one axial, two lateral) are dropped. Cantilever: clamped at X = 0.
enum class Support { free_free, cantilever };
struct LinearFrequencies {
  std::vector<double> bending, axial;
  std::vector<double> rigid;  // free-free: the dropped rigid-body frequencies (should be ~0), rad/s
};
// tip_mass: a point mass at X = L (kg; issue 27).
LinearFrequencies linear_frequencies(const Beam& beam, int elements, Support support, double tip_mass = 0);

}  // namespace flexkane::fe
