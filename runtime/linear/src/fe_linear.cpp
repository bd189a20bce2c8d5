// The FE's linear model (linear.hpp: fe_linearize; docs/linear.md "The FE's linear model").
//
// The FE's nodal coordinates are absolute (in N), so a beam that spins has no constant state to
// linearize about in N: its frozen tangent there lacks the Coriolis and centrifugal terms that
// decide its frequencies. The model is therefore measured in a frame F that turns with the beam:
// positions q = o(t) + R(theta(t)) q~, slopes R q~, with o'' = 0. Since f_int is rotation
// equivariant and M = m (x) I2 commutes with R and with the quarter turn J,
//   M (q~'' + 2 Omega J q~' + Omega_dot J q~ - Omega^2 q~) = R^T (f_ext - f_int)(q, v) + reaction,
// the reaction acting on the coordinates F holds (a driven or pinned root) only. Its tangent on the
// free coordinates is A; at a steady state (a spin at constant Omega) it is time invariant, and its
// eigenvalues are the spinning beam's, as the modal models' in their frame A.
#include <algorithm>
#include <cmath>
#include <limits>

#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "fe_equations.hpp"
#endif

namespace flexkane::linear {

#ifdef FLEXKANE_HAVE_FE
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

namespace {

double angle_at(const FeFrame& f, double t) {
  const double dt = t - f.t0;
  return f.theta + f.omega * dt + 0.5 * f.omega_dot * dt * dt;
}
double rate_at(const FeFrame& f, double t) { return f.omega + f.omega_dot * (t - f.t0); }

Vec turn(const Vec& v) { return rotate(v, 0.5 * M_PI); }  // J: (x, y) -> (-y, x)

Mat rotation(int n, double theta) {
  Mat R = Mat::Zero(n, n);
  for (int i = 0; i < n; i += 2) {
    R(i, i) = R(i + 1, i + 1) = std::cos(theta);
    R(i + 1, i) = std::sin(theta);
    R(i, i + 1) = -std::sin(theta);
  }
  return R;
}

}  // namespace

Vec rotate(const Vec& v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Vec out(v.size());
  for (Eigen::Index i = 0; i < v.size(); i += 2) {
    out[i] = c * v[i] - s * v[i + 1];
    out[i + 1] = s * v[i] + c * v[i + 1];
  }
  return out;
}

std::vector<int> free_of(int n, const std::vector<int>& fixed) {
  std::vector<int> out;
  for (int i = 0; i < n; ++i)
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) out.push_back(i);
  return out;
}

Mat restrict_to(const Mat& A, const std::vector<int>& rows, const std::vector<int>& cols) {
  Mat out(rows.size(), cols.size());
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = 0; b < cols.size(); ++b) out(a, b) = A(rows[a], cols[b]);
  return out;
}

FeEquations::FeEquations(const Scene& s)
    : scene(s), model(fe::scene_model(s)), loads(resolve_loads(s)), M(model.mass()), n(model.dofs()) {}

Vec FeEquations::forces(const FeFrame& f, double t, const Vec& x) const {
  const Vec y = fe_to_newtonian(f, t, x);
  const Vec q = y.head(n), v = y.tail(n);
  Vec fint, fext = Vec::Zero(n);
  model.internal_force(q, fint, nullptr);
  if (scene.damping.eta_EI > 0) model.damping_force(q, v, scene.damping.eta_EI, fint, nullptr, 0.0);
  fe::add_load_forces(scene, loads, model, q, t, fext, nullptr);
  fe::add_root_torque(scene, q, v, fext, nullptr, 0.0);
  const double w = rate_at(f, t);
  const Vec qt = x.head(n), wt = x.tail(n);
  return rotate(fext - fint, -angle_at(f, t)) - M * (2 * w * turn(wt) + f.omega_dot * turn(qt) - w * w * qt);
}

void FeEquations::tangents(const FeFrame& f, double t, const Vec& x, Mat& Gq, Mat& Gw) const {
  const Vec y = fe_to_newtonian(f, t, x);
  const Vec q = y.head(n), v = y.tail(n);
  Eigen::SparseMatrix<double> K = fe::load_pattern(scene, model);
  Vec fint, scratch = Vec::Zero(n);
  model.internal_force(q, fint, &K);
  fe::add_load_forces(scene, loads, model, q, t, scratch, &K);
  Eigen::SparseMatrix<double> K1 = K;
  fe::add_root_torque(scene, q, v, scratch, &K, 0.0);   // adds -df/dq
  fe::add_root_torque(scene, q, v, scratch, &K1, 1.0);  // adds -df/dq - df/dv
  Mat Kd = Mat::Zero(n, n);
  if (const double eta = scene.damping.eta_EI; eta > 0) {
    // Kelvin-Voigt (docs/damping.md): -df/dv = eta K_mat(q) from the model; -df/dq, which the
    // FE's Newton matrix leaves out, by central differences here: about a spinning beam
    // f_d(q, w J q) = 0 identically, and only both parts together keep that.
    model.damping_force(q, v, eta, scratch, &K1, 1.0);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-7 * std::max(1.0, std::abs(q[j]));
      Vec qp = q, qm = q, fp = Vec::Zero(n), fm = Vec::Zero(n);
      qp[j] += h;
      qm[j] -= h;
      model.damping_force(qp, v, eta, fp, nullptr, 0.0);
      model.damping_force(qm, v, eta, fm, nullptr, 0.0);
      Kd.col(j) = (fp - fm) / (2 * h);
    }
  }
  const Mat Kq = Mat(K) + Kd, Cv = Mat(K1) - Mat(K);    // Cv = -df/dv
  const double th = angle_at(f, t), w = rate_at(f, t);
  const Mat R = rotation(n, th), J = rotation(n, 0.5 * M_PI);
  const Mat RtCvR = R.transpose() * Cv * R;
  // v = R (q~' + w J q~) + o': the velocity forces reach q~ through w J.
  Gq = -R.transpose() * Kq * R - w * RtCvR * J - M * (f.omega_dot * J - w * w * Mat::Identity(n, n));
  Gw = -RtCvR - 2 * w * M * J;
}

Vec FeEquations::unit_load(std::size_t j, const Vec& q, double t) const {
  Scene one = scene;
  one.loads = {scene.loads[j]};
  one.loads[0].history = TimeHistory{};
  one.loads[0].history.amplitude = 1;
  one.loads[0].history.t_start = -std::numeric_limits<double>::infinity();
  one.gravity.present = false;
  Vec f = Vec::Zero(n);
  fe::add_load_forces(one, model, q, t, f, nullptr);
  return f;
}

Vec fe_to_newtonian(const FeFrame& f, double t, const Vec& x) {
  const int n = static_cast<int>(x.size() / 2);
  const double th = angle_at(f, t), w = rate_at(f, t);
  const Vec qt = x.head(n), wt = x.tail(n);
  Vec y(2 * n);
  y.head(n) = rotate(qt, th);
  y.tail(n) = rotate(wt + w * turn(qt), th);
  const Eigen::Vector2d o = f.origin + f.origin_velocity * (t - f.t0);
  for (int i = 0; i < n; i += 4) {
    y.segment<2>(i) += o;
    y.segment<2>(n + i) += f.origin_velocity;
  }
  return y;
}

Vec fe_from_newtonian(const FeFrame& f, double t, const Vec& y) {
  const int n = static_cast<int>(y.size() / 2);
  const double th = angle_at(f, t), w = rate_at(f, t);
  Vec q = y.head(n), v = y.tail(n);
  const Eigen::Vector2d o = f.origin + f.origin_velocity * (t - f.t0);
  for (int i = 0; i < n; i += 4) {
    q.segment<2>(i) -= o;
    v.segment<2>(i) -= f.origin_velocity;
  }
  Vec x(2 * n);
  x.head(n) = rotate(q, -th);
  x.tail(n) = rotate(v, -th) - w * turn(x.head(n));
  return x;
}

Vec fe_frame_rhs(const Scene& scene, const FeFrame& frame, double t, const Vec& x) {
  const FeEquations eq(scene);
  const std::vector<int> idx = free_of(eq.n, frame.fixed);
  const Vec g = eq.forces(frame, t, x);
  Vec gf(idx.size());
  for (std::size_t a = 0; a < idx.size(); ++a) gf[a] = g[idx[a]];
  const Vec af = restrict_to(eq.M, idx, idx).ldlt().solve(gf);
  Vec acc = Vec::Zero(eq.n);
  for (std::size_t a = 0; a < idx.size(); ++a) acc[idx[a]] = af[a];
  return acc;
}

Mat fe_frame_jacobian(const Scene& scene, const FeFrame& frame, double t, const Vec& x) {
  const FeEquations eq(scene);
  const std::vector<int> idx = free_of(eq.n, frame.fixed);
  const int F = static_cast<int>(idx.size());
  Mat Gq, Gw;
  eq.tangents(frame, t, x, Gq, Gw);
  const auto Mf = restrict_to(eq.M, idx, idx).ldlt();
  Mat A = Mat::Zero(2 * F, 2 * F);
  A.topRightCorner(F, F).setIdentity();
  A.bottomLeftCorner(F, F) = Mf.solve(restrict_to(Gq, idx, idx));
  A.bottomRightCorner(F, F) = Mf.solve(restrict_to(Gw, idx, idx));
  return A;
}

#else
Eigen::VectorXd fe_to_newtonian(const FeFrame&, double, const Eigen::VectorXd&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
Eigen::VectorXd fe_from_newtonian(const FeFrame&, double, const Eigen::VectorXd&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
Eigen::VectorXd fe_frame_rhs(const Scene&, const FeFrame&, double, const Eigen::VectorXd&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
Eigen::MatrixXd fe_frame_jacobian(const Scene&, const FeFrame&, double, const Eigen::VectorXd&) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
#endif

}  // namespace flexkane::linear
