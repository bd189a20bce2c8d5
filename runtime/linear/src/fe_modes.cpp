// The FE's eigen-analysis about a spinning beam (linear.hpp: fe_spin_modes). In the frame that
// spins with the hub, every position and slope pair of the ANCF coordinates is q_N = R(Omega t) q;
// the mass matrix is m (x) I2 and commutes with R, so the kinetic energy gives
//   M q'' + 2 Omega M J q' + f_int(q) - Omega^2 M q = 0,   J: (x, y) -> (-y, x) on every pair,
// whose equilibrium is the stretched beam and whose tangent there is the quadratic eigenproblem
// solved below (the companion form, dimension twice the free coordinates).
#include <cmath>
#include <sstream>

#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/run.hpp"
#include "mode_list.hpp"
#include "newton_test.hpp"
#ifdef FLEXKANE_HAVE_FE
#include "flexkane/fe.hpp"
#endif

namespace flexkane::linear {

#ifdef FLEXKANE_HAVE_FE
bool have_fe() { return has_fe(); }

namespace {

// The cantilever's free coordinates: all but node 0's x, y (fixed at the hub radius) and its
// lateral slope y' (zero); its axial slope x' is free, as the modal cantilever's root strain.
std::vector<int> free_coordinates(int dofs) {
  std::vector<int> out;
  for (int i = 0; i < dofs; ++i)
    if (i != 0 && i != 1 && i != 3) out.push_back(i);
  return out;
}

Eigen::MatrixXd restrict(const Eigen::MatrixXd& A, const std::vector<int>& idx) {
  const int m = static_cast<int>(idx.size());
  Eigen::MatrixXd out(m, m);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) out(a, b) = A(idx[a], idx[b]);
  return out;
}

// J (a quarter turn of every pair) as a dense matrix.
Eigen::MatrixXd quarter_turn(int dofs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(dofs, dofs);
  for (int i = 0; i < dofs; i += 2) {
    J(i, i + 1) = -1;
    J(i + 1, i) = 1;
  }
  return J;
}

}  // namespace

FeSpin fe_spin_modes(const Beam& beam, double r, double omega, int elements, int stations, int keep_modes) {
  const fe::Model model(beam, fe::make_mesh(beam.L, elements));
  const int n = model.dofs();
  const std::vector<int> idx = free_coordinates(n);
  const int F = static_cast<int>(idx.size());
  const Eigen::MatrixXd M(model.mass());
  Eigen::VectorXd q = model.straight(r, 0, 0), f(n);
  FeSpin out;
  out.elements = elements;
  out.omega = omega;
  const double w2 = omega * omega;
  const double scale = beam.rho * beam.L * (r + beam.L) * w2 + beam.EI / (beam.L * beam.L);
  Eigen::MatrixXd K;
  const NewtonTest converged{scale, beam.L};
  for (int it = 0;; ++it) {
    Eigen::SparseMatrix<double> Ks = model.pattern();
    model.internal_force(q, f, &Ks);
    const Eigen::VectorXd R = f - w2 * (M * q);
    Eigen::VectorXd Rf(F);
    for (int a = 0; a < F; ++a) Rf[a] = R[idx[a]];
    K = Eigen::MatrixXd(Ks) - w2 * M;
    out.residual = Rf.norm();
    out.iterations = it;
    if (converged.residual_converged(out.residual, it, model.force_roundoff(q))) break;
    if (it == 50 || !std::isfinite(out.residual)) {
      std::ostringstream o;
      o << "the FE's stretched equilibrium at Omega = " << omega << " rad/s was not found (residual "
        << out.residual << " N after " << it << " Newton iterations)";
      throw ModelError(o.str());
    }
    const Eigen::VectorXd step = restrict(K, idx).partialPivLu().solve(Rf);
    Eigen::VectorXd qf(F);
    for (int a = 0; a < F; ++a) qf[a] = q[idx[a]];
    if (converged.step_negligible(step, qf)) break;  // K stays the tangent at q
    for (int a = 0; a < F; ++a) q[idx[a]] -= step[a];
  }
  out.tip_axial = model.position(q, beam.L).x() - r - beam.L;
  // M q'' + G q' + Kt q = 0 on the free coordinates, in the basis of the symmetric problem
  // Kt phi = mu M phi (phi^T M phi = 1): eta'' + g eta' + diag(mu) eta = 0, g = Phi^T G Phi
  // (skew). As a first-order system in a = sqrt|mu| eta, b = eta' its entries are frequencies,
  // not stiffnesses over masses: the nonsymmetric eigensolver (which does not balance) then
  // converges in a few sweeps, where the plain companion form of the ANCF matrices (axial
  // stiffness against bending) took seconds.
  const Eigen::MatrixXd Mf = restrict(M, idx), Kt = restrict(K, idx);
  const Eigen::MatrixXd G = restrict(2 * omega * M * quarter_turn(n), idx);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> sym(0.5 * (Kt + Kt.transpose()), Mf);
  const Eigen::MatrixXd& Phi = sym.eigenvectors();
  const Eigen::VectorXd mu = sym.eigenvalues();
  const Eigen::VectorXd S = mu.cwiseAbs().cwiseSqrt();
  const Eigen::MatrixXd g = Phi.transpose() * G * Phi;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * F, 2 * F);
  A.topRightCorner(F, F) = S.asDiagonal();
  for (int i = 0; i < F; ++i) A(F + i, i) = mu[i] < 0 ? S[i] : -S[i];
  A.bottomRightCorner(F, F) = -g;
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
  const Eigen::VectorXcd ev = es.eigenvalues();
  double biggest = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) biggest = std::max(biggest, std::abs(ev[k]));
  const double zero = 1e-9 * biggest + 1e-9;
  for (int s = 0; s < stations; ++s) out.stations.push_back(beam.L * s / (stations - 1));
  for (const std::size_t k : mode_candidates(ev, zero)) {
    Mode mode;
    fill_mode(mode, ev[static_cast<Eigen::Index>(k)], zero);
    const Eigen::VectorXcd top = es.eigenvectors().col(static_cast<Eigen::Index>(k)).head(F);
    const Eigen::VectorXcd eta = top.cwiseQuotient(S.cast<std::complex<double>>());
    const Eigen::VectorXcd qf = Phi.cast<std::complex<double>>() * eta;
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(n);
    for (int a = 0; a < F; ++a) v[idx[a]] = qf[a];
    double ex = 0, ey = 0;
    for (int i = 4; i < n; i += 4) ex += std::norm(v[i]), ey += std::norm(v[i + 1]);
    mode.kind = ey >= ex ? "chordwise" : "axial";
    std::vector<std::complex<double>> lat(stations), ax(stations);
    for (int s = 0; s < stations; ++s) {
      const fe::Interpolation I = model.at(out.stations[s]);
      for (int a = 0; a < 4; ++a) {
        ax[s] += I.H[a] * v[I.first + 2 * a];
        lat[s] += I.H[a] * v[I.first + 2 * a + 1];
      }
    }
    normalize_shape(lat, ax, mode);
    out.modes.push_back(std::move(mode));
  }
  number_modes(out.modes);
  if (keep_modes > 0 && static_cast<int>(out.modes.size()) > keep_modes) {
    // Keep the lowest keep_modes of each kind (the axial modes lie far up the spectrum).
    std::vector<Mode> kept;
    for (Mode& m : out.modes)
      if (m.order <= keep_modes) kept.push_back(std::move(m));
    out.modes = std::move(kept);
  }
  return out;
}
#else
bool have_fe() { return false; }
FeSpin fe_spin_modes(const Beam&, double, double, int, int, int) {
  throw EnvironmentError("method fe: this build has no FE reference");
}
#endif

}  // namespace flexkane::linear
