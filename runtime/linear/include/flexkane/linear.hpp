// Linear models of a scene (issue 26, docs/linear.md): the state-space matrices about an
// operating point, x' = A x + B w, y = C x + D w, their eigen-analysis (frequencies, damping
// ratios, mode shapes along the span), the FE's eigen-analysis about the same spinning beam, and
// Campbell diagrams (frequencies against a prescribed constant spin).
//
// The operating point is the state at a time T of the scene's run (--at T), or a steady state
// (--steady): the stretched equilibrium under a prescribed constant spin ([motion] prescribed),
// or a steady free spin (a relative equilibrium: elastic coordinates and the speeds in frame A
// constant). A comes from the kernels' Jacobians (fk jacobians: df/dq, df/du, dM/dq contracted
// with the accelerations, M) and the kinematics Jacobian; B from the generalized active forces,
// which are linear in the loads (two forcing evaluations per load); C from the outputs kernel by
// central differences (the outputs are polynomials of degree <= 2 in q for the truncated
// variants, where central differences are exact). D = 0: no output depends on a load.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "flexkane/kernels.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::linear {

enum class PointKind {
  at_time,            // the state at T of the scene's run
  steady_prescribed,  // the stretched equilibrium under a prescribed constant spin
  steady_free         // a steady free spin (relative equilibrium)
};
const char* point_kind_name(PointKind kind);  // "at_time", "steady_prescribed", "steady_free"

struct OperatingPoint {
  PointKind kind = PointKind::at_time;
  double t = 0;                // s: T, or the time the loads and motion were taken at (steady)
  double omega = 0;            // rad/s: the spin w3 at the point
  std::vector<double> state;   // the model state [q, u] (ABI order, kernel_abi.h), 2n values
  std::vector<double> inputs;  // w0: the scene's loads at the point (N m, N), one per load
  double residual = 0;         // steady: |equations| at the point (N), relative: residual_scale
  double residual_scale = 0;   // N: the size of the forces the residual is measured against
  int iterations = 0;          // steady: Newton iterations
  std::string how;             // a sentence: how the point was found
  std::vector<double> outputs; // y at the point, as LinearModel::output_names
};

// One mode of a linear model: an eigenvalue (pair) of A.
struct Mode {
  std::complex<double> eigenvalue;  // 1/s, Im >= 0 (the conjugate is implied)
  bool oscillating = false;         // Im > 0; else a real eigenvalue (pair) or zero
  double frequency = 0;             // rad/s: Im(lambda) (damped); NaN when not oscillating
  double natural = 0;               // rad/s: |lambda|
  double damping_ratio = 0;         // -Re(lambda) / |lambda| (0 for a zero eigenvalue)
  std::string kind;                 // "chordwise", "axial" or "rigid"
  int order = 0;                    // 1-based among the modes of its kind, by |lambda|
  int number = 0;                   // 1-based among the elastic modes, by |lambda| (0: rigid)
  // Along the span at LinearModel::stations (m): u2 and the stretch s (modal), or the FE's
  // lateral and axial displacement in frame A; real after a phase normalization, max |.| = 1.
  std::vector<double> lateral, axial;
};

struct LinearModel {
  std::string method, model;  // "present", "present_2x3"; "fe", "fe_40el"
  int stretch = 0, bending = 0;
  int elements = 0;   // fe
  std::string frame;  // fe: the frame the state is measured in (a sentence; json "frame")
  bool prescribed = false;  // x = [q_e, qdot_e] (rigid motion given), else x = [q, u]
  double hub_radius = 0;    // m (prescribed)
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> state_names, state_units, input_names, input_units, output_names, output_units;
  OperatingPoint point;
  Eigen::VectorXcd eigenvalues;    // of A, sorted by |lambda| then Im
  std::vector<Mode> modes;         // one per pair, by |lambda|
  std::vector<double> stations;    // m
  std::vector<std::string> notes;  // what a user should know about this model (json "notes")
};

struct LinearizeOptions {
  std::optional<double> at;  // s: --at T
  bool steady = false;       // --steady
  KernelOptions kernels;
  // The names the messages give the choices (the command line's flags; Python's keywords).
  std::string at_origin = "--at", steady_origin = "--steady", method_origin = "--method";
  int stations = 21;  // points along the span of the mode shapes
};

// The linear model of scene about the operating point the options choose. Throws InputError
// naming the option for a point that does not exist (a T outside the run or past its failure,
// --steady where no steady state exists, both or neither of at/steady), ModelError / KernelError
// as the model's set-up does. Method fe: fe_linearize (below).
LinearModel linearize(const Scene& scene, const LinearizeOptions& options);

// The eigen-analysis of a model's A (fills eigenvalues, modes, stations), the shapes at the
// stations from the run's mode family (ModalSystem::family): used by linearize.
void analyze(LinearModel& model, const fk_model_info& info, const ModeFamily& family, double length,
             int stations);

// The Jacobian of the free system's y' = F(y) at state y (2n), time t, by central differences of
// ModalSystem::rhs: the check of A (tests) and a fallback for nothing else.
Eigen::MatrixXd central_difference_A(const fk_model_info& info, const Scene& scene, double t,
                                     const std::vector<double>& y);

// ---------------------------------------------------------------- the FE about a spinning beam

// The FE (runtime/fe) cantilever clamped at the hub radius and spun at a constant Omega: its
// stretched equilibrium (Newton on f_int(q) = Omega^2 M q in the rotating frame, root position
// fixed, root lateral slope zero, axial slope free, as the modal cantilever modes), and the
// eigenvalues of M q'' + 2 Omega M J q' + (K_T(q_s) - Omega^2 M) q = 0 there (J: a quarter turn of
// every position and slope pair; M = m (x) I2 commutes with it), K_T the FE's tangent stiffness.
struct FeSpin {
  int elements = 0;
  double omega = 0;  // rad/s
  int iterations = 0;
  double residual = 0;           // N, |f_int - Omega^2 M q| on the free coordinates at the solution
  double tip_axial = 0;          // m, the steady stretch of the tip
  std::vector<Mode> modes;       // elastic modes, by |lambda|; kind chordwise or axial
  std::vector<double> stations;  // m
};
FeSpin fe_spin_modes(const Beam& beam, double hub_radius, double omega, int elements, int stations = 21,
                     int keep_modes = 12);
bool have_fe();

// ---------------------------------------------------------------- the FE's linear model
// (method fe, docs/linear.md "The FE's linear model"): the ANCF equations of runtime/fe about an
// FE state at T or an FE steady state, measured in a frame that spins with the beam.

// Where the FE's state is measured: positions q = o(t) + R(theta(t)) q~ and slopes R q~ per node,
// theta(t) = theta + omega (t - t0) + omega_dot (t - t0)^2 / 2, o(t) = origin + origin_velocity (t - t0).
// The coordinates in `fixed` are held in it (a driven root: node 0's position and lateral slope; a
// pinned root: node 0's position).
struct FeFrame {
  double t0 = 0;                                              // s: T, where the frame is as below
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();           // m, in N at T
  Eigen::Vector2d origin_velocity = Eigen::Vector2d::Zero();  // m/s, in N
  double theta = 0, omega = 0, omega_dot = 0;                 // rad, rad/s, rad/s^2
  std::vector<int> fixed;
};

// The FE's equations in the frame at time t: the accelerations q~'' (every coordinate; the fixed
// ones 0) of the state x~ = [q~, q~'] (2 dofs). The right-hand side the FE's linear model is the
// tangent of (the tests' central differences check it).
Eigen::VectorXd fe_frame_rhs(const Scene& scene, const FeFrame& frame, double t, const Eigen::VectorXd& x);

// A as the analytic tangent of fe_frame_rhs on the free coordinates [q~_f, q~'_f], from the FE's
// tangent stiffness, its loads' and root's tangents and its mass.
Eigen::MatrixXd fe_frame_jacobian(const Scene& scene, const FeFrame& frame, double t, const Eigen::VectorXd& x);

// The FE's linear model of the scene (method fe) about options' operating point.
LinearModel fe_linearize(const Scene& scene, const LinearizeOptions& options);

// The FE's frame and state the model of fe_linearize was built about (tests: the small
// perturbation run starts from it).
struct FePoint {
  FeFrame frame;
  Eigen::VectorXd x;    // [q~, q~'] in the frame, 2 dofs
  OperatingPoint point;  // point.state = x
};
FePoint fe_operating_point(const Scene& scene, const LinearizeOptions& options);

// The FE model's elastic modes as the FE's comparison beside a modal model (linearize --steady).
FeSpin as_fe_spin(const LinearModel& fe_model);

// A state [q, v] in N at time t from one in the frame, and back.
Eigen::VectorXd fe_to_newtonian(const FeFrame& frame, double t, const Eigen::VectorXd& x);
Eigen::VectorXd fe_from_newtonian(const FeFrame& frame, double t, const Eigen::VectorXd& y);

// ---------------------------------------------------------------- Campbell diagrams

struct CampbellSpec {
  double omega_min = 0, omega_max = 0;  // rad/s
  int count = 0;                        // N rates from omega_min to omega_max
  std::vector<Method> methods;          // modal methods and fe
  int harmonics = 4;                    // 1P .. kP lines
  int fe_elements = 0;                  // 0: the scene's fe.elements
};
struct CampbellRow {
  std::string method;
  double omega = 0;      // rad/s
  int mode = 0;          // 1-based among the elastic modes at this Omega, by |lambda|
  double frequency = 0;  // rad/s, NaN for a lost (non-oscillating) mode
  std::string kind;      // chordwise, axial
  int order = 0;         // within its kind
};
struct Crossing {
  std::string method, kind;
  int order = 0, harmonic = 0;
  double omega = 0, frequency = 0;  // rad/s, where frequency = harmonic * omega
};
struct CampbellResult {
  CampbellSpec spec;
  double hub_radius = 0;
  std::vector<CampbellRow> rows;
  std::vector<Crossing> crossings;
  // Per method: where its lowest chordwise frequency reaches zero (the mode lost, rad/s;
  // interpolated in Omega^2 between the last oscillating and the first real eigenvalue), NaN if
  // it stays.
  std::vector<std::pair<std::string, double>> lost_at;
  double first_bending_frequency = 0;  // rad/s, (beta_1 L)^2 sqrt(EI / rho L^4)
};
// The spec's checks name the flag (--omega, --methods). Throws InputError.
void check_campbell(const CampbellSpec& spec);
CampbellResult campbell(const Scene& scene, const CampbellSpec& spec, const KernelOptions& kernels);

// ---------------------------------------------------------------- output

// linear_model.json, A.csv, B.csv, C.csv, D.csv, linear_model.npz, modes.csv, mode_shapes.csv and
// the picture mode_shapes.png/.svg (when gnuplot is there): a new directory appears whole (written
// in a private sibling and renamed in), every file is written whole (temp, fsync, rename).
// Returns notices (a chart that could not be drawn).
std::vector<std::string> write_linear_model(const std::string& dir, const LinearModel& model,
                                            const std::vector<FeSpin>& fe = {});
std::vector<std::string> write_campbell(const std::string& dir, const CampbellResult& result);

// The bytes of a numpy .npz (an uncompressed zip of .npy files) holding the named arrays: real
// matrices as float64, complex vectors as complex128, string lists as unicode arrays.
struct NpzArray {
  std::string name;
  std::vector<long> shape;
  std::string descr;  // "<f8", "<c16", "<U<k>"
  std::string data;   // C order
};
NpzArray npz_matrix(const std::string& name, const Eigen::MatrixXd& m);
NpzArray npz_complex(const std::string& name, const Eigen::VectorXcd& v);
NpzArray npz_strings(const std::string& name, const std::vector<std::string>& s);
std::string npz_bytes(const std::vector<NpzArray>& arrays);

}  // namespace flexkane::linear
