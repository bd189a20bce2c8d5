// A scene: the beam, its loads, its initial state, and how to integrate and sample it.
// Plain data; parsing and validation live in scene_io.hpp. Units SI throughout.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flexkane/choices.hpp"

namespace flexkane {

// Upper bounds of a scene's counts (scene_io.cpp refuses more, up front).
constexpr long kMaxStepBudget = 1'000'000'000;  // integrator.step_budget
constexpr long kMaxSamplesLimit = 100'000'000;  // output.max_samples (rows of history.csv)
constexpr int kMaxElements = 10'000;            // fe.elements
constexpr int kMaxNewtonIterations = 1'000;     // fe.newton_max_iterations
constexpr std::size_t kMaxLoads = 1'000;        // [loads.NAME] tables

// A beam property along the undeformed axis (issue 27, tapered beams: [beam] rho, E, S or I given
// as { s = [...], value = [...] }): linear between the points (s_k, value_k), s strictly
// increasing in [0, L], and held at its end values beyond the first and the last point. Empty
// when the scene gave a number.
struct Profile {
  std::vector<double> s, value;  // m from the left end O; the property's unit
  bool tabulated() const { return !s.empty(); }
  // The value at x (m); `number` when not tabulated.
  double at(double x, double number) const {
    if (s.empty()) return number;
    if (!(x > s.front())) return value.front();
    if (!(x < s.back())) return value.back();
    std::size_t k = 1;
    while (s[k] < x) ++k;  // s[k-1] < x <= s[k]
    const double w = (x - s[k - 1]) / (s[k] - s[k - 1]);
    return value[k - 1] + w * (value[k] - value[k - 1]);
  }
};

// Euler-Bernoulli beam (docs/spec.md, Table 1); homogeneous unless a property is tabulated.
struct Beam {
  double rho = 0;  // mass per unit length, kg/m
  double EA = 0;   // axial stiffness, N
  double EI = 0;   // bending stiffness, N m^2
  double L = 0;    // length, m
  // Radius of gyration squared I/S (m^2), for models that carry rotary inertia (FE).
  // NaN when the scene gave EA and EI directly without S and I.
  double I_over_S = std::numeric_limits<double>::quiet_NaN();
  // A tapered beam (issue 27): the tables the scene gave for rho, E, S, I (empty: uniform). The
  // numbers rho, EA, EI, I_over_S above are then the values at the root s = 0 (reference time,
  // slenderness, scales); E, S and I hold the root's E, S, I when the scene gave them (else NaN).
  Profile rho_s{}, E_s{}, S_s{}, I_s{};
  double E = std::numeric_limits<double>::quiet_NaN(), S = std::numeric_limits<double>::quiet_NaN(),
         I = std::numeric_limits<double>::quiet_NaN();
  bool tapered() const { return rho_s.tabulated() || E_s.tabulated() || S_s.tabulated() || I_s.tabulated(); }
  // The properties at x (m from O along the undeformed axis): kg/m, N, N m^2, m^2. A tabulated E
  // multiplies S and I pointwise, so EA(x) and EI(x) may be piecewise quadratic.
  double rho_at(double x) const { return rho_s.at(x, rho); }
  double EA_at(double x) const {
    return E_s.tabulated() || S_s.tabulated() ? E_s.at(x, E) * S_s.at(x, S) : EA;
  }
  double EI_at(double x) const {
    return E_s.tabulated() || I_s.tabulated() ? E_s.at(x, E) * I_s.at(x, I) : EI;
  }
  double I_over_S_at(double x) const {
    return S_s.tabulated() || I_s.tabulated() ? I_s.at(x, I) / S_s.at(x, S) : I_over_S;
  }
  // Every point of the tables strictly inside (0, L), sorted, without repeats: where the
  // properties may have kinks (quadrature splits its intervals there).
  std::vector<double> profile_breaks() const {
    std::vector<double> b;
    for (const Profile* p : {&rho_s, &E_s, &S_s, &I_s})
      for (double x : p->s)
        if (x > 0 && x < L) b.push_back(x);
    std::sort(b.begin(), b.end());
    b.erase(std::unique(b.begin(), b.end()), b.end());
    return b;
  }

  // Reference time t* = sqrt(rho L^4 / EI), s (paper Eq. 46).
  double reference_time() const { return std::sqrt(rho * L * L * L * L / EI); }
  // Slenderness alpha = sqrt(S L^2 / I) = sqrt(EA L^2 / EI) (paper Eq. 54).
  double slenderness() const { return std::sqrt(EA * L * L / EI); }
};

// Time history of a load's magnitude.
struct TimeHistory {
  enum class Kind {
    cosine_pulse,      // Eq. 68: amplitude (1 - cos(2 pi t / t_f)) on 0 < t < t_f
    smooth_trapezoid,  // Eq. 69: rise over t_r, hold, fall over t_r, zero after t_f
    constant,          // amplitude on [t_start, t_end)
    tabulated,         // piecewise linear through (times, values); 0 outside
    scaled,            // factor * (the history of the load named `source`)
    spin_up            // Kane et al. 1987: amplitude (t/t_r - sin(2 pi t/t_r)/(2 pi)) for t < t_r, then amplitude
  };
  Kind kind = Kind::constant;
  double amplitude = 0;  // Tmax (N m) or Rmax (N)
  double t_rise = 0;     // t_r, s (smooth_trapezoid; spin_up: the spin-up time T_s)
  double t_final = 0;    // t_f, s (cosine_pulse, smooth_trapezoid)
  double t_start = 0;    // s (constant)
  double t_end = std::numeric_limits<double>::infinity();  // s (constant)
  std::vector<double> times, values;                        // tabulated
  std::string source;                                       // scaled
  double factor = 1;                                        // scaled
};

enum class Direction { n1, n2, a1, a2 };  // n: Newtonian frame; a: left-end cross section A

struct Load {
  // distributed (issue 27): a load per unit length, uniform over [from, to], along direction.
  enum class Kind { torque, force, distributed };
  std::string name;       // the scene's table name, e.g. "torque" or "force"
  Kind kind = Kind::torque;
  double location = 0;    // distance from the left end O along the undeformed axis, m
  Direction direction = Direction::n1;  // forces only; a torque acts along n3 = a3
  TimeHistory history;
  // on = "hub" (issue 27): the load acts on the hub -- a torque on it, a force at its centre --
  // instead of on the beam at `location`. Last, so that {name, kind, location, direction,
  // history} initializers stay valid.
  bool on_hub = false;
  double from = 0, to = 0;  // a distributed load's span, m from O along the undeformed axis
};

struct Initial {
  double x = 0, y = 0;   // position of the left end O in N, m
  double theta = 0;      // angle from n1 to a1, rad
  double vx = 0, vy = 0; // velocity of O in N, m/s
  double omega = 0;      // angular velocity, rad/s
};

// Overall motion (issue 16): free flight (the paper's problems), or the left-end cross section
// driven about a fixed axis through a prescribed angular velocity or angle (motion.hpp).
struct Motion {
  enum class Kind { free, prescribed } kind = Kind::free;
  enum class Given {
    angular_velocity,  // history = Omega(t), rad/s; theta = theta0 + int_0^t Omega
    angle              // history = theta(t) - theta0, rad
  } given = Given::angular_velocity;
  TimeHistory history;
  double hub_radius = 0;  // r, m: O sits at r from the axis along a1
};

// A rigid hub at the left end (issue 27, [hub]): the beam is clamped to it at `radius` from its
// centre H along a1 (O = H + radius a1); it turns with the root cross section A.
struct Hub {
  bool present = false;
  double mass = 0;     // kg
  double inertia = 0;  // kg m^2, about its centre
  double radius = 0;   // m
};

// A rigid body at the beam's right end s = L (issue 27, [tip]); absent when mass = inertia = 0
// and no [tip] table was given.
struct TipBody {
  bool present = false;
  double mass = 0;     // kg
  double inertia = 0;  // kg m^2, about its centre
  double offset = 0;   // m, its centre beyond s = L along the end cross section's axis
};

// How the left end O is held (issue 27, [root]): free flight (the paper's problems), or pinned:
// O (with a hub: the hub's centre) fixed in N, the angle theta free, with a torsional spring and
// damper on the root cross section (torque -stiffness (theta - theta0) - damping w3).
struct Root {
  enum class Kind { free, pinned } kind = Kind::free;
  double stiffness = 0;  // N m/rad
  double damping = 0;    // N m s/rad
};

// A uniform gravity field (issue 27, [gravity] g = [gx, gy]), m/s^2 in N.
struct Gravity {
  bool present = false;
  double gx = 0, gy = 0;
};

// Structural damping (issue 27): Kelvin-Voigt, [beam] eta_EI (stress = E (eps + eta_EI eps'), s),
// and modal ratios, [damping] ratios (one per bending mode, the first ones; the modal methods
// only). docs/damping.md.
struct Damping {
  double eta_EI = 0;           // s; 0 = none
  std::vector<double> ratios;  // zeta_k of bending coordinate k = 1, 2, ...; empty = none
  bool any() const { return eta_EI > 0 || !ratios.empty(); }
};

struct Integrator {
  // The modal methods' stepper (the FE has its own); automatic: the measured fastest for rtol
  // and the stretch treatment (default_stepper in driver.hpp).
  Stepper stepper = Stepper::automatic;
  double rtol = 1e-8;
  double atol = 1e-10;
  double first_step = 1e-4;  // s
  double step_floor = 1e-12; // s: a step below this is a failure
  long step_budget = 5'000'000;
  // Modal methods: how M udot = f is solved and the reciprocal condition number below which
  // the mass matrix counts as singular.
  MassSolve mass_solve = MassSolve::automatic;
  double rcond_floor = 1e-13;
  // stepper generalized-alpha (docs/stepper_choice.md): a fixed step (s; 0: the step follows the
  // local error estimate at rtol, atol) and the spectral radius at infinity (Chung & Hulbert).
  double step = 0;
  double rho_infinity = 0.8;
};

struct Output {
  double t_end = 15;        // s
  double interval = 0.01;   // sampling interval of history.csv, s
  // The most samples (rows of history.csv) a run may write; a longer run is refused up front.
  long max_samples = 500'000;
};

// Settings of the nonlinear FE reference (docs/spec.md "Nonlinear FE reference").
struct FeSettings {
  FeScheme scheme = FeScheme::generalized_alpha;  // or energy_momentum (midpoint, discrete gradient)
  int elements = 40;
  double rho_infinity = 1.0;   // generalized-alpha spectral radius at infinity (1 = no dissipation)
  double time_step = 1e-3;     // s; fixed step unless adaptive
  bool adaptive = false;
  double newton_tol = 1e-10;   // relative residual tolerance
  int newton_max_iterations = 25;
  double shear_factor = 5.0 / 6.0;  // for beam theories that carry shear
  double poisson = 0.3;
};

struct Scene {
  std::string file;     // where it came from, for messages
  std::map<std::string, int> key_lines;  // "beam.rho" -> its line in the file, for messages
  // Keys set from outside the file: "integrator.rtol" -> "--rtol" (the flag), for messages.
  std::map<std::string, std::string> key_origins;
  std::string title;
  Beam beam;
  Method method = Method::present;
  int stretch = 2;
  int bending = 3;
  // dynamic, or quasi-static: the stretch modes condensed (q1dot = q1ddot = 0), so their high
  // frequencies do not limit the step.
  StretchTreatment stretch_treatment = StretchTreatment::dynamic;
  // [model] mode_family: the bending mode functions of the modal methods (modes.hpp); the FE has
  // none. static-correction appends the static shapes of the loads away from the root (issue 25).
  ModeFamilyKind mode_family = ModeFamilyKind::cantilever;
  // [model] kernel = "DIR": a kernel set written by `flexkane generate --out DIR`, resolved
  // against the scene file's directory; empty means shipped or on-demand kernels.
  std::string kernel_directory;
  std::vector<Load> loads;
  Initial initial;
  Motion motion;
  TipBody tip;
  Hub hub;
  Root root;
  Gravity gravity;
  Damping damping;
  Integrator integrator;
  Output output;
  FeSettings fe;
};

// The static deflection of the clamped beam under one of the scene's loads away from the root
// (issue 25, docs/field_models.md "The static-correction mode family"): a moment at d,
// x^2/2 up to d and linear beyond; a lateral force at d, x^2 (3d - x) up to d and linear beyond.
struct StaticShape {
  enum class Kind { moment, force } kind = Kind::moment;
  double at = 0;     // d, m from the left end O
  std::string load;  // the scene's load that asks for it (its table name)
};
const char* to_string(StaticShape::Kind kind);  // "moment", "force"

// The shapes a static-correction family appends for this scene: one for the torque point and one
// for the force point when they lie away from the root (d > 0) and act on the beam (not on a hub);
// a force along a1 (axial in A) bends nothing and asks for none; distributed loads ask for none.
// The moment's first, then the force's; at most two (a modal set carries one point of each).
std::vector<StaticShape> static_shapes(const Scene& scene);

// A direction's name ("n1", "n2", "a1", "a2") and back; nullopt for any other name.
std::string direction_name(Direction d);
std::optional<Direction> parse_direction(const std::string& name);

// A history with its chain of `scaled` references followed to the source: its value is
// factor * history_value(*history, t). Throws ModelError for an unknown source or a
// loop.
struct ResolvedHistory {
  const TimeHistory* history;
  double factor;
};
ResolvedHistory resolve_history(const Scene& scene, const TimeHistory& history);
// Every load's history resolved at once, in the loads' order, in time linear in the loads (the
// runs resolve once, before their first step). Throws ModelError for an unknown source or a loop.
std::vector<ResolvedHistory> resolve_loads(const Scene& scene);

// Value of a history at time t; a `scaled` history needs the scene (load_value).
double history_value(const TimeHistory& history, double t);
// Value of a load's history at time t (resolves `scaled` through the scene's other loads).
double load_value(const Scene& scene, const Load& load, double t);
// Times where a load's history, or a prescribed motion's, is not smooth (starts, ends, kinks),
// sorted, within (0, t_end).
std::vector<double> load_breakpoints(const Scene& scene, double t_end);

}  // namespace flexkane
