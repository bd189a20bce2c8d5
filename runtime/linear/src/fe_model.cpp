// The FE's linear model (linear.hpp: fe_linearize; docs/linear.md "The FE's linear model"): A from
// the FE's tangents in the frame F (fe_linear.cpp), B from its loads' generalized forces, C from
// its outputs (tip_outputs, the root's rate) by central differences, and the eigen-analysis.
#include <algorithm>
#include <cmath>

#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/load_unit.hpp"
#include "messages.hpp"
#include "mode_list.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "fe_equations.hpp"
#endif

namespace flexkane::linear {

FeSpin as_fe_spin(const LinearModel& lm) {
  FeSpin f;
  f.elements = lm.elements;
  f.omega = lm.point.omega;
  f.iterations = lm.point.iterations;
  f.residual = lm.point.residual;
  f.tip_axial = lm.point.outputs.size() > 1 ? lm.point.outputs[1] : std::nan("");
  for (const Mode& m : lm.modes)
    if (m.kind != "rigid") f.modes.push_back(m);
  f.stations = lm.stations;
  return f;
}

#ifdef FLEXKANE_HAVE_FE
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using CVec = Eigen::VectorXcd;

// history.csv's outputs of a state [q, v] in N: tip_lateral, tip_axial, x_left, y_left, theta,
// omega (the root cross section's rate).
Vec outputs(const fe::Model& model, const Vec& y) {
  const int n = model.dofs();
  const fe::TipOutputs o = fe::tip_outputs(model, y.head(n));
  const double gx = y[2], gy = y[3], dx = y[n + 2], dy = y[n + 3];
  Vec out(6);
  out << o.tip_lateral, o.tip_axial, o.x_left, o.y_left, o.theta, (gx * dy - gy * dx) / (gx * gx + gy * gy);
  return out;
}

// The rows of C over the free coordinates [q~_f, q~'_f] by central differences (theta's difference
// taken modulo 2 pi).
Mat output_rows(const FeEquations& eq, const FeFrame& f, const Vec& x, const std::vector<int>& idx,
                int rows) {
  const int F = static_cast<int>(idx.size());
  Mat C(rows, 2 * F);
  for (int k = 0; k < 2 * F; ++k) {
    const int i = (k < F ? 0 : eq.n) + idx[k % F];
    const double h = 1e-6 * (idx[k % F] % 4 < 2 ? eq.scene.beam.L : 1.0);
    Vec xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    Vec d = outputs(eq.model, fe_to_newtonian(f, f.t0, xp)) - outputs(eq.model, fe_to_newtonian(f, f.t0, xm));
    d[4] = std::remainder(d[4], 2 * M_PI);
    C.col(k) = d.head(rows) / (2 * h);
  }
  return C;
}

// u2 and u1 along the span in frame A (relative to the root cross section, as the modal models'
// shapes) of a complex deviation dq~ at the configuration q~, at the stations X.
// Also the energies of the deformation across and along the deformed axis (the kind of a mode of a
// bent beam): the displacement less the root's rigid motion, on the local normal and tangent.
void span_shapes(const fe::Model& model, const Vec& q, const CVec& dq, const std::vector<double>& X,
                 std::vector<std::complex<double>>& lat, std::vector<std::complex<double>>& ax,
                 double& e_across, double& e_along) {
  const Eigen::Vector2d g0 = q.segment<2>(2), r0 = q.head<2>();
  const double n0 = g0.norm();
  const Eigen::Vector2d a1 = g0 / n0, a2(-a1[1], a1[0]);
  const Eigen::Vector2cd dg0 = dq.segment<2>(2), dr0 = dq.head<2>();
  const Eigen::Vector2cd da1 = ((Eigen::Matrix2d::Identity() - a1 * a1.transpose()) / n0) * dg0;
  const Eigen::Vector2cd da2(-da1[1], da1[0]);
  lat.assign(X.size(), 0.0);
  ax.assign(X.size(), 0.0);
  for (std::size_t s = 0; s < X.size(); ++s) {
    const fe::Interpolation I = model.at(X[s]);
    Eigen::Vector2d r = Eigen::Vector2d::Zero();
    Eigen::Vector2cd dr = Eigen::Vector2cd::Zero();
    for (int a = 0; a < 4; ++a) {
      r += I.H[a] * q.segment<2>(I.first + 2 * a);
      dr += I.H[a] * dq.segment<2>(I.first + 2 * a);
    }
    const Eigen::Vector2cd drel = dr - dr0;
    const Eigen::Vector2d rel = r - r0;
    lat[s] = drel.dot(a2.cast<std::complex<double>>()) + rel.cast<std::complex<double>>().dot(da2);
    ax[s] = drel.dot(a1.cast<std::complex<double>>()) + rel.cast<std::complex<double>>().dot(da1);
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (int a = 0; a < 4; ++a) g += I.dH[a] * q.segment<2>(I.first + 2 * a);
    const Eigen::Vector2d t = g.normalized(), nrm(-t[1], t[0]);
    const std::complex<double> turn = da1.dot(a2.cast<std::complex<double>>());  // the root's d(angle)
    const Eigen::Vector2cd d = drel - turn * Eigen::Vector2d(-rel[1], rel[0]).cast<std::complex<double>>();
    e_across += std::norm(d.dot(nrm.cast<std::complex<double>>()));
    e_along += std::norm(d.dot(t.cast<std::complex<double>>()));
  }
}

// A rigid motion (free flight; a pinned root's turn) moves the nodes without deforming much: its
// largest deformation along the span below this share of its largest nodal motion (an elastic
// mode's is of order 1 and more, docs/linear.md).
constexpr double kRigid = 0.5;

// A mode's displacement on the free coordinates and what it does along the span.
struct Shape {
  std::complex<double> lambda;
  CVec qf;
  std::vector<std::complex<double>> lat, ax;
  double e_lat = 0, e_ax = 0, ratio = 0;  // energies across and along the axis; deformation / motion
};

Shape shape_of(const FeEquations& eq, const Vec& q, const CVec& qf, const std::vector<int>& idx,
               const std::vector<double>& stations) {
  Shape sh;
  sh.qf = qf;
  CVec dq = CVec::Zero(eq.n);
  for (std::size_t a = 0; a < idx.size(); ++a) dq[idx[a]] = qf[static_cast<Eigen::Index>(a)];
  span_shapes(eq.model, q, dq, stations, sh.lat, sh.ax, sh.e_lat, sh.e_ax);
  double elastic = 0, motion = 0;
  for (std::size_t s = 0; s < sh.lat.size(); ++s) {
    elastic = std::max({elastic, std::abs(sh.lat[s]), std::abs(sh.ax[s])});
  }
  for (int i = 0; i < eq.n; i += 4) motion = std::max(motion, std::abs(dq[i]) + std::abs(dq[i + 1]));
  sh.ratio = motion > 0 ? elastic / motion : 1.0;
  return sh;
}

Mode to_mode(Shape sh, double zero, bool rigid) {
  Mode mode;
  fill_mode(mode, sh.lambda, zero);
  mode.kind = rigid ? "rigid" : sh.e_lat >= sh.e_ax ? "chordwise" : "axial";
  normalize_shape(sh.lat, sh.ax, mode);
  return mode;
}

// The eigen-analysis of M q = Gq q + Gw q on the free coordinates, in the basis of the symmetric
// problem sym(-Gq) phi = mu M phi scaled by sqrt|mu| (fe_modes.cpp: Eigen's nonsymmetric solver
// does not balance, and the ANCF matrices span axial against bending stiffness).
void fe_analyze(LinearModel& lm, const FeEquations& eq, const Mat& Gq, const Mat& Gw,
                const std::vector<int>& idx, const Vec& x, int stations, int keep) {
  const int F = static_cast<int>(idx.size());
  const Mat Mf = restrict_to(eq.M, idx, idx), K = -restrict_to(Gq, idx, idx), C = -restrict_to(Gw, idx, idx);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> sym(0.5 * (K + K.transpose()), Mf);
  const Mat& Phi = sym.eigenvectors();
  const Vec mu = sym.eigenvalues();
  const double floor = 1e-14 * mu.cwiseAbs().maxCoeff() + 1e-300;
  const Vec S = mu.cwiseAbs().cwiseMax(floor).cwiseSqrt();
  Mat Ab = Mat::Zero(2 * F, 2 * F);
  Ab.topRightCorner(F, F) = S.asDiagonal();
  Ab.bottomLeftCorner(F, F) = -(Phi.transpose() * K * Phi) * S.cwiseInverse().asDiagonal();
  Ab.bottomRightCorner(F, F) = -(Phi.transpose() * C * Phi);
  const Eigen::EigenSolver<Mat> es(Ab, true);
  const CVec ev = es.eigenvalues();
  const double zero = sort_spectrum(ev, lm);
  const double L = eq.scene.beam.L;
  lm.stations.clear();
  for (int s = 0; s < stations; ++s) lm.stations.push_back(L * s / (stations - 1));
  const Vec q = x.head(eq.n);
  lm.modes.clear();
  std::vector<Shape> zeros, others;  // of the zero eigenvalues and the rest
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    const std::complex<double> l = ev[k];
    const bool is_zero = std::abs(l) <= zero;
    if (!is_zero && !(l.imag() > zero || (std::abs(l.imag()) <= zero && l.real() > zero))) continue;
    const CVec top = es.eigenvectors().col(k).head(F);
    const CVec qf = Phi.cast<std::complex<double>>() * top.cwiseQuotient(S.cast<std::complex<double>>());
    Shape sh = shape_of(eq, q, qf, idx, lm.stations);
    sh.lambda = l;
    (is_zero ? zeros : others).push_back(std::move(sh));
  }
  int rigid_left = lm.prescribed ? 0 : eq.scene.root.kind == Root::Kind::pinned ? 1 : 3;
  if (!lm.prescribed) {
    // A free or pinned beam's zero eigenvalues are its rigid motions (a displacement and its rate
    // each): their vectors from the solver are round-off mixtures, the modes are the motions.
    for (std::size_t k = 0; k < (zeros.size() + 1) / 2; ++k, --rigid_left) {
      Mode rigid;
      fill_mode(rigid, 0.0, zero);
      rigid.kind = "rigid";
      lm.modes.push_back(rigid);
    }
    zeros.clear();
  }
  // The rest of the rigid motions (a turning frame's translations at +-i Omega; a turn frozen at
  // a state that is not steady): the least deformed modes.
  std::sort(others.begin(), others.end(), [](const Shape& a, const Shape& b) { return a.ratio < b.ratio; });
  std::vector<bool> rigid(others.size(), false);
  for (std::size_t k = 0; k < others.size() && rigid_left > 0 && others[k].ratio < kRigid; ++k, --rigid_left)
    rigid[k] = true;
  // Off a steady state a free beam's turn is not a null direction of the frozen tangent
  // (docs/linear.md): a slow mode, below a tenth of every other, is that turn.
  if (rigid_left > 0) {
    std::vector<std::size_t> by_size;
    for (std::size_t k = 0; k < others.size(); ++k)
      if (!rigid[k]) by_size.push_back(k);
    std::sort(by_size.begin(), by_size.end(), [&](std::size_t a, std::size_t b) {
      return std::abs(others[a].lambda) < std::abs(others[b].lambda);
    });
    for (std::size_t i = 0; i + 1 < by_size.size() && rigid_left > 0; ++i, --rigid_left) {
      if (!(std::abs(others[by_size[i]].lambda) < 0.1 * std::abs(others[by_size[i + 1]].lambda))) break;
      rigid[by_size[i]] = true;
    }
  }
  for (std::size_t k = 0; k < others.size(); ++k) lm.modes.push_back(to_mode(others[k], zero, rigid[k]));
  // Under a prescribed motion a zero eigenvalue is a mode at its loss (defective: the solver's
  // vectors near-parallel): one mode per independent displacement.
  Eigen::MatrixXcd basis(F, 0);
  for (const Shape& z : zeros) {
    Eigen::MatrixXcd with(F, basis.cols() + 1);
    with << basis, z.qf / z.qf.norm();
    if (Eigen::ColPivHouseholderQR<Eigen::MatrixXcd>(with).setThreshold(1e-6).rank() <= basis.cols())
      continue;
    basis = with;
    lm.modes.push_back(to_mode(z, zero, false));
  }
  number_modes(lm.modes);
  std::vector<Mode> kept;
  for (Mode& m : lm.modes)
    if (m.kind == "rigid" || m.order <= keep) kept.push_back(std::move(m));
  lm.modes = std::move(kept);
}

void name_states(LinearModel& lm, const std::vector<int>& idx) {
  static const char* coordinate[4] = {"x", "y", "slope_x", "slope_y"};
  static const char* unit[4] = {"m", "m", "1", "1"};
  static const char* rate[4] = {"m/s", "m/s", "1/s", "1/s"};
  for (int i : idx) lm.state_names.push_back(std::string(coordinate[i % 4]) + "_" + std::to_string(i / 4));
  for (int i : idx) lm.state_units.push_back(unit[i % 4]);
  for (int i : idx)
    lm.state_names.push_back(std::string(coordinate[i % 4]) + "_" + std::to_string(i / 4) + "_dot");
  for (int i : idx) lm.state_units.push_back(rate[i % 4]);
  const char* out[6] = {"tip_lateral", "tip_axial", "x_left", "y_left", "theta", "omega"};
  const char* out_unit[6] = {"m", "m", "m", "m", "rad", "rad/s"};
  for (int k = 0; k < (lm.prescribed ? 2 : 6); ++k) {
    lm.output_names.push_back(out[k]);
    lm.output_units.push_back(out_unit[k]);
  }
}

std::string frame_sentence(const Scene& scene, const FeFrame& f) {
  const std::string turning = "axes at " + num(f.theta) + " rad from n1 at t = " + num(f.t0) +
                              " s, turning at " + num(f.omega) + " rad/s" +
                              (f.omega_dot != 0 ? " accelerating at " + num(f.omega_dot) + " rad/s^2" : "");
  if (scene.motion.kind == Motion::Kind::prescribed)
    return "the drive's frame: origin on the hub's axis, " + turning +
           " with the root; node 0's position and lateral slope are held in it (not states)";
  if (scene.root.kind == Root::Kind::pinned)
    return "origin at the pin, " + turning +
           " (the root cross section's rate at T); node 0's position is held";
  return "origin at the left end O at T moving with the centre of mass's velocity, " + turning +
         " (the root cross section's rate at T)";
}

}  // namespace

LinearModel fe_linearize(const Scene& scene, const LinearizeOptions& options) {
  const FeEquations eq(scene);
  FePoint fp = fe_operating_point(scene, options);
  const FeFrame& f = fp.frame;
  const std::vector<int> idx = free_of(eq.n, f.fixed);
  const int F = static_cast<int>(idx.size());
  LinearModel lm;
  lm.method = "fe";
  lm.elements = eq.model.elements();
  lm.model = "fe_" + std::to_string(lm.elements) + "el";
  lm.prescribed = scene.motion.kind == Motion::Kind::prescribed;
  lm.hub_radius = lm.prescribed ? scene.motion.hub_radius : 0;
  lm.frame = frame_sentence(scene, f);
  lm.point = fp.point;
  lm.point.state.assign(fp.x.data(), fp.x.data() + fp.x.size());
  for (const Load& l : scene.loads) lm.point.inputs.push_back(load_value(scene, l, f.t0));
  Mat Gq, Gw;
  eq.tangents(f, f.t0, fp.x, Gq, Gw);
  const auto Mf = restrict_to(eq.M, idx, idx).ldlt();
  lm.A = Mat::Zero(2 * F, 2 * F);
  lm.A.topRightCorner(F, F).setIdentity();
  lm.A.bottomLeftCorner(F, F) = Mf.solve(restrict_to(Gq, idx, idx));
  lm.A.bottomRightCorner(F, F) = Mf.solve(restrict_to(Gw, idx, idx));
  const Vec q = fe_to_newtonian(f, f.t0, fp.x).head(eq.n);
  lm.B = Mat::Zero(2 * F, static_cast<int>(scene.loads.size()));
  for (std::size_t j = 0; j < scene.loads.size(); ++j) {
    const Vec g = rotate(eq.unit_load(j, q, f.t0), -f.theta);
    Vec gf(F);
    for (int a = 0; a < F; ++a) gf[a] = g[idx[a]];
    lm.B.col(static_cast<int>(j)).tail(F) = Mf.solve(gf);
    lm.input_names.push_back(scene.loads[j].name);
    lm.input_units.push_back(load_unit(scene.loads[j].kind));
  }
  name_states(lm, idx);
  const Vec y0 = outputs(eq.model, fe_to_newtonian(f, f.t0, fp.x)).head(lm.output_names.size());
  lm.point.outputs.assign(y0.data(), y0.data() + y0.size());
  lm.C = output_rows(eq, f, fp.x, idx, static_cast<int>(lm.output_names.size()));
  lm.D = Mat::Zero(lm.C.rows(), lm.B.cols());
  lm.notes.push_back(
      "the FE's state is its nodal coordinates (positions and slopes dr/dX, node i at X_i) "
      "measured in a frame F: " +
      lm.frame);
  if (fp.point.kind == PointKind::at_time && fp.point.t > 0)
    lm.notes.push_back(
        "A is the tangent of the FE's equations in F frozen at t = " + num(fp.point.t) +
        " s; along a changing run it holds for deviations over a short time. Away from a steady "
        "state the rigid turn of the absolute coordinates is not a null direction of the frozen "
        "tangent: a free beam's spectrum then has a slow mode (|lambda| far below the elastic "
        "frequencies) that the modal models, whose angle is cyclic, do not");
  lm.notes.push_back("modes: the lowest 12 of each kind (eigenvalues: all)");
  fe_analyze(lm, eq, Gq, Gw, idx, fp.x, options.stations, 12);
  return lm;
}

#else
LinearModel fe_linearize(const Scene&, const LinearizeOptions&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
#endif

}  // namespace flexkane::linear
