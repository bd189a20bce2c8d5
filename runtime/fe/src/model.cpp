// Planar ANCF cable element: mesh, constant mass matrix, strain energy, internal forces and their
// consistent tangent (see fe.hpp for the formulation).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flexkane/errors.hpp"
#include "flexkane/fe.hpp"

namespace flexkane::fe {
namespace {

// Gauss-Legendre points and weights on [0, 1].
struct Gauss {
  std::vector<double> x, w;
};

Gauss gauss(int n) {
  // Abscissae and weights on [-1, 1] (Abramowitz & Stegun 25.4.30), mapped to [0, 1].
  static const std::array<std::vector<double>, 6> xs = {
      std::vector<double>{},
      std::vector<double>{0.0},
      std::vector<double>{-0.57735026918962576451, 0.57735026918962576451},
      std::vector<double>{-0.77459666924148337704, 0.0, 0.77459666924148337704},
      std::vector<double>{-0.86113631159405257522, -0.33998104358485626480, 0.33998104358485626480,
                          0.86113631159405257522},
      std::vector<double>{-0.90617984593866399280, -0.53846931010564413459, 0.0, 0.53846931010564413459,
                          0.90617984593866399280}};
  static const std::array<std::vector<double>, 6> ws = {
      std::vector<double>{},
      std::vector<double>{2.0},
      std::vector<double>{1.0, 1.0},
      std::vector<double>{0.55555555555555555556, 0.88888888888888888889, 0.55555555555555555556},
      std::vector<double>{0.34785484513745385737, 0.65214515486254614263, 0.65214515486254614263,
                          0.34785484513745385737},
      std::vector<double>{0.23692688505618908751, 0.47862867049936646804, 0.56888888888888888889,
                          0.47862867049936646804, 0.23692688505618908751}};
  Gauss g;
  for (std::size_t i = 0; i < xs[n].size(); ++i) {
    g.x.push_back(0.5 * (xs[n][i] + 1.0));
    g.w.push_back(0.5 * ws[n][i]);
  }
  return g;
}

// Quadrature of the strain energy: 3 points. They integrate the linearized stiffness exactly (the
// bending integrand is quadratic, the axial one quartic); the integrand of the nonlinear energy is
// rational, and 3 points gave a smaller error than 4 or 5 on Mattiasson's cantilever for slender
// beams (less membrane locking) at the same observed order (docs/fe.md).
constexpr int kStiffnessPoints = 3;
// The mass integrand H_a H_b is of degree 6: 4 points are exact.
constexpr int kMassPoints = 4;

// Hermite functions on an element of length le at xi in [0, 1], derivatives in X.
void hermite(double xi, double le, Eigen::Vector4d& H, Eigen::Vector4d& dH, Eigen::Vector4d& ddH) {
  const double x2 = xi * xi, x3 = x2 * xi;
  H << 1 - 3 * x2 + 2 * x3, le * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, le * (-x2 + x3);
  dH << (-6 * xi + 6 * x2) / le, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / le, -2 * xi + 3 * x2;
  ddH << (-6 + 12 * xi) / (le * le), (-4 + 6 * xi) / le, (6 - 12 * xi) / (le * le), (-2 + 6 * xi) / le;
}

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat8 = Eigen::Matrix<double, 8, 8>;
using Mat48 = Eigen::Matrix<double, 4, 8>;

// Energy density psi(w) = EA/2 eps^2 + EI/2 kappa^2 of w = (r'_x, r'_y, r''_x, r''_y), its gradient
// and Hessian. eps = |r'| - 1, kappa = c / s with c = r' x r'', s = r'.r'.
struct Density {
  double psi = 0;
  Vec4 grad = Vec4::Zero();
  Mat4 hess = Mat4::Zero();
};

Density density(const Vec4& w, double EA, double EI, bool want_hessian) {
  const double gx = w[0], gy = w[1], hx = w[2], hy = w[3];
  const double s = gx * gx + gy * gy;
  const double n = std::sqrt(s);
  const double eps = n - 1;
  const double c = gx * hy - gy * hx;
  const double kappa = c / s;
  Density d;
  d.psi = 0.5 * EA * eps * eps + 0.5 * EI * kappa * kappa;

  Vec4 deps(gx / n, gy / n, 0, 0);
  Vec4 dc(hy, -hx, -gy, gx);
  Vec4 ds(2 * gx, 2 * gy, 0, 0);
  Vec4 dkappa = dc / s - (c / (s * s)) * ds;
  d.grad = EA * eps * deps + EI * kappa * dkappa;
  if (!want_hessian) return d;

  Mat4 ddeps = Mat4::Zero();
  ddeps(0, 0) = (1 - gx * gx / s) / n;
  ddeps(0, 1) = ddeps(1, 0) = -gx * gy / (s * n);
  ddeps(1, 1) = (1 - gy * gy / s) / n;
  Mat4 ddc = Mat4::Zero();
  ddc(0, 3) = 1;   // d2c / dgx dhy
  ddc(1, 2) = -1;  // d2c / dgy dhx
  ddc(3, 0) = 1;
  ddc(2, 1) = -1;
  Mat4 dds = Mat4::Zero();
  dds(0, 0) = dds(1, 1) = 2;
  const Mat4 ddkappa = ddc / s - (dc * ds.transpose() + ds * dc.transpose()) / (s * s) - (c / (s * s)) * dds +
                       (2 * c / (s * s * s)) * ds * ds.transpose();
  d.hess =
      EA * (deps * deps.transpose() + eps * ddeps) + EI * (dkappa * dkappa.transpose() + kappa * ddkappa);
  return d;
}

// The strains' gradients with respect to w = (r'_x, r'_y, r''_x, r''_y), as in density(): the
// rates eps_dot = deps . w_dot, kappa_dot = dkappa . w_dot of Kelvin-Voigt damping.
void strain_gradients(const Vec4& w, Vec4& deps, Vec4& dkappa) {
  const double gx = w[0], gy = w[1], hx = w[2], hy = w[3];
  const double s = gx * gx + gy * gy, n = std::sqrt(s), c = gx * hy - gy * hx;
  deps = Vec4(gx / n, gy / n, 0, 0);
  dkappa = Vec4(hy, -hx, -gy, gx) / s - (c / (s * s)) * Vec4(2 * gx, 2 * gy, 0, 0);
}

// Discrete gradient of psi between w0 and w1 (energy-momentum scheme, Simo & Tarnow 1992;
// Gonzalez 1996): psi = Psi(s, c) with the quadratic invariants s = g.g and c = g x h, so
//   dpsi = Psi_s_bar grad s(w_m) + Psi_c_bar grad c(w_m),  w_m = (w0 + w1) / 2,
// exact for quadratic invariants (s1 - s0 = grad s(w_m) . (w1 - w0), likewise c), with the divided
// differences of Psi = EA/2 (sqrt(s) - 1)^2 + EI/2 c^2 / s^2 in closed form (no 0/0):
//   Psi_s_bar = EA/2 (n0 + n1 - 2) / (n0 + n1) - EI/4 (c0^2 + c1^2) (s0 + s1) / (s0^2 s1^2),
//   Psi_c_bar = EI/4 (c0 + c1) (1 / s0^2 + 1 / s1^2),
// so that Psi_s_bar (s1 - s0) + Psi_c_bar (c1 - c0) = Psi(s1, c1) - Psi(s0, c0) exactly. The jacobian
// is taken with respect to w1.
struct DiscreteDensity {
  Vec4 grad = Vec4::Zero();
  Mat4 jac = Mat4::Zero();
};

DiscreteDensity discrete_density(const Vec4& w0, const Vec4& w1, double EA, double EI, bool want_jacobian) {
  const auto s_of = [](const Vec4& w) { return w[0] * w[0] + w[1] * w[1]; };
  const auto c_of = [](const Vec4& w) { return w[0] * w[3] - w[1] * w[2]; };
  const auto ds_of = [](const Vec4& w) { return Vec4(2 * w[0], 2 * w[1], 0, 0); };
  const auto dc_of = [](const Vec4& w) { return Vec4(w[3], -w[2], -w[1], w[0]); };
  const double s0 = s_of(w0), s1 = s_of(w1), c0 = c_of(w0), c1 = c_of(w1);
  const double n0 = std::sqrt(s0), n1 = std::sqrt(s1);
  const double q0 = 1 / (s0 * s0), q1 = 1 / (s1 * s1);
  const double Ps =
      0.5 * EA * (n0 + n1 - 2) / (n0 + n1) - 0.25 * EI * (c0 * c0 + c1 * c1) * (s0 + s1) * q0 * q1;
  const double Pc = 0.25 * EI * (c0 + c1) * (q0 + q1);
  const Vec4 wm = 0.5 * (w0 + w1);
  const Vec4 dsm = ds_of(wm), dcm = dc_of(wm);
  DiscreteDensity d;
  d.grad = Ps * dsm + Pc * dcm;
  if (!want_jacobian) return d;
  const double Ps_s1 = 0.5 * EA / (n1 * (n0 + n1) * (n0 + n1)) +
                       0.25 * EI * (c0 * c0 + c1 * c1) * (2 * s0 + s1) * q0 * q1 / s1;
  const double Ps_c1 = -0.5 * EI * c1 * (s0 + s1) * q0 * q1;
  const double Pc_s1 = -0.5 * EI * (c0 + c1) * q1 / s1;
  const double Pc_c1 = 0.25 * EI * (q0 + q1);
  const Vec4 ds1 = ds_of(w1), dc1 = dc_of(w1);
  Mat4 dds = Mat4::Zero();
  dds(0, 0) = dds(1, 1) = 2;
  Mat4 ddc = Mat4::Zero();
  ddc(0, 3) = ddc(3, 0) = 1;
  ddc(1, 2) = ddc(2, 1) = -1;
  d.jac = dsm * (Ps_s1 * ds1 + Ps_c1 * dc1).transpose() + dcm * (Pc_s1 * ds1 + Pc_c1 * dc1).transpose() +
          (0.5 * Ps) * dds + (0.5 * Pc) * ddc;
  return d;
}

Mat48 strain_operator(const Eigen::Vector4d& dH, const Eigen::Vector4d& ddH) {
  Mat48 B = Mat48::Zero();
  for (int a = 0; a < 4; ++a) {
    B(0, 2 * a) = dH[a];
    B(1, 2 * a + 1) = dH[a];
    B(2, 2 * a) = ddH[a];
    B(3, 2 * a + 1) = ddH[a];
  }
  return B;
}

// Adds the 8x8 block B at rows and columns first..first+7 of the compressed column-major K. Those
// rows are consecutive in each column of any pattern that contains pattern(): one search per column.
void add_block(Eigen::SparseMatrix<double>& K, int first, const Mat8& B) {
  if (!K.isCompressed()) K.makeCompressed();
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  double* values = K.valuePtr();
  for (int b = 0; b < 8; ++b) {
    const int c = first + b;
    const int* p = std::lower_bound(inner + outer[c], inner + outer[c + 1], first);
    const int k = static_cast<int>(p - inner);
    if (k + 7 >= outer[c + 1] || inner[k] != first || inner[k + 7] != first + 7)
      throw PreconditionError("fe: the tangent matrix lacks the element pattern");  // our bug, no input's
    for (int a = 0; a < 8; ++a) values[k + a] += B(a, b);
  }
}

}  // namespace

std::vector<double> make_mesh(double L, int elements, const std::vector<double>& required) {
  if (elements < 1)
    throw ModelError("fe.elements: expected an element count >= 1, got " + std::to_string(elements));
  if (!(L > 0) || !std::isfinite(L)) throw ModelError("beam.L: expected a positive, finite length");
  const double tol = 1e-9 * L;
  std::vector<double> breaks{0.0, L};
  for (double x : required)
    if (x > tol && x < L - tol) breaks.push_back(x);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end(), [&](double a, double b) { return b - a <= tol; }),
               breaks.end());
  const int pieces = static_cast<int>(breaks.size()) - 1;

  // First see whether the uniform mesh already has a node at every break.
  const double h = L / elements;
  bool uniform_fits = true;
  for (double b : breaks) {
    const double k = b / h;
    if (std::abs(k - std::round(k)) * h > tol) uniform_fits = false;
  }
  std::vector<double> nodes;
  if (uniform_fits) {
    for (int i = 0; i <= elements; ++i) nodes.push_back(i == elements ? L : i * h);
    return nodes;
  }
  if (elements < pieces)
    throw ModelError("fe.elements: expected at least " + std::to_string(pieces) +
                     " elements to put a node at every load point, got " + std::to_string(elements));
  // Share the elements among the pieces in proportion to length (largest remainder), >= 1 each.
  std::vector<int> count(pieces, 1);
  int left = elements - pieces;
  std::vector<double> want(pieces);
  for (int p = 0; p < pieces; ++p) want[p] = elements * (breaks[p + 1] - breaks[p]) / L - 1.0;
  while (left > 0) {
    int best = 0;
    double best_gap = -1e300;
    for (int p = 0; p < pieces; ++p) {
      const double gap = want[p] - (count[p] - 1);
      if (gap > best_gap) best_gap = gap, best = p;
    }
    ++count[best];
    --left;
  }
  nodes.push_back(0.0);
  for (int p = 0; p < pieces; ++p)
    for (int k = 1; k <= count[p]; ++k)
      nodes.push_back(k == count[p] ? breaks[p + 1] : breaks[p] + (breaks[p + 1] - breaks[p]) * k / count[p]);
  return nodes;
}

Model::Model(const Beam& beam, std::vector<double> nodes) : beam_(beam), nodes_(std::move(nodes)) {
  if (nodes_.size() < 2) throw ModelError("fe mesh: expected at least two nodes");
  for (std::size_t i = 1; i < nodes_.size(); ++i)
    if (!(nodes_[i] > nodes_[i - 1])) throw ModelError("fe mesh: node positions must increase");
  const int n = dofs();
  std::vector<Eigen::Triplet<double>> trip;
  mass_moment_ = Eigen::VectorXd::Zero(n);
  const Gauss g = gauss(kMassPoints);
  double tapered_mass = 0;  // int rho dX
  for (int e = 0; e < elements(); ++e) {
    const double le = nodes_[e + 1] - nodes_[e];
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    Eigen::Vector4d mm = Eigen::Vector4d::Zero();
    for (std::size_t k = 0; k < g.x.size(); ++k) {
      Eigen::Vector4d H, dH, ddH;
      hermite(g.x[k], le, H, dH, ddH);
      // A tapered beam's rho at the point (issue 27); rho itself when uniform. Four points
      // integrate a linear rho times the cubic Hermite products exactly.
      const double rho = beam_.rho_at(nodes_[e] + g.x[k] * le);
      m += (rho * le * g.w[k]) * H * H.transpose();
      mm += (rho * le * g.w[k]) * H;
      tapered_mass += rho * le * g.w[k];
    }
    for (int a = 0; a < 4; ++a) {
      for (int c = 0; c < 2; ++c) mass_moment_[4 * e + 2 * a + c] += mm[a];
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 2; ++c) trip.emplace_back(4 * e + 2 * a + c, 4 * e + 2 * b + c, m(a, b));
    }
  }
  const Gauss gs = gauss(kStiffnessPoints);
  for (int e = 0; e < elements(); ++e) {
    const double le = nodes_[e + 1] - nodes_[e];
    for (std::size_t k = 0; k < gs.x.size(); ++k) {
      Eigen::Vector4d H, dH, ddH;
      hermite(gs.x[k], le, H, dH, ddH);
      strain_op_.push_back(strain_operator(dH, ddH));
      strain_weight_.push_back(le * gs.w[k]);
      const double X = nodes_[e] + gs.x[k] * le;  // issue 27: a tapered beam's EA, EI at the point
      strain_EA_.push_back(beam_.EA_at(X));
      strain_EI_.push_back(beam_.EI_at(X));
    }
  }
  mass_.resize(n, n);
  mass_.setFromTriplets(trip.begin(), trip.end());
  mass_.makeCompressed();
  total_mass_ = beam_.tapered() ? tapered_mass : beam_.rho * beam_.L;
}

void Model::add_rigid_body(int node, double mass, double inertia, double offset) {
  if (node < 0 || node >= static_cast<int>(nodes_.size())) throw ModelError("fe rigid body: no node " + std::to_string(node));
  const int k = 4 * node;  // x, y, then x', y' of the node
  const double e = offset;
  for (int c = 0; c < 2; ++c) {
    mass_.coeffRef(k + c, k + c) += mass;
    mass_.coeffRef(k + c, k + 2 + c) += mass * e;
    mass_.coeffRef(k + 2 + c, k + c) += mass * e;
    mass_.coeffRef(k + 2 + c, k + 2 + c) += mass * e * e + inertia;
    mass_moment_[k + c] += mass;
    mass_moment_[k + 2 + c] += mass * e;
  }
  mass_.makeCompressed();
  total_mass_ += mass;
}

Eigen::VectorXd Model::gravity_force(double gx, double gy) const {
  Eigen::VectorXd f(dofs());
  for (int k = 0; k < dofs(); k += 2) {
    f[k] = gx * mass_moment_[k];
    f[k + 1] = gy * mass_moment_[k + 1];
  }
  return f;
}

double Model::gravity_potential(const Eigen::VectorXd& q, double gx, double gy) const {
  return -gravity_force(gx, gy).dot(q);
}

double Model::force_roundoff(const Eigen::VectorXd& q) const {
  double h = nodes_.back(), X = nodes_.back();
  for (std::size_t i = 1; i < nodes_.size(); ++i) h = std::min(h, nodes_[i] - nodes_[i - 1]);
  for (int k = 0; k < dofs(); k += 4) X = std::max({X, std::abs(q[k]), std::abs(q[k + 1])});
  // The stiffest point of a tapered beam sets the level (the uniform beam's EA, EI otherwise).
  const double EA = *std::max_element(strain_EA_.begin(), strain_EA_.end());
  const double EI = *std::max_element(strain_EI_.begin(), strain_EI_.end());
  return 4 * std::numeric_limits<double>::epsilon() * std::sqrt(static_cast<double>(dofs())) * (1 + X / h) *
         (EA + EI / (h * h));
}

Eigen::SparseMatrix<double> Model::pattern() const {
  std::vector<Eigen::Triplet<double>> trip;
  for (int e = 0; e < elements(); ++e)
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) trip.emplace_back(4 * e + a, 4 * e + b, 0.0);
  Eigen::SparseMatrix<double> P(dofs(), dofs());
  P.setFromTriplets(trip.begin(), trip.end());
  P.makeCompressed();
  return P;
}

Eigen::VectorXd Model::straight(double x0, double y0, double theta) const {
  Eigen::VectorXd q(dofs());
  const double c = std::cos(theta), s = std::sin(theta);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    q.segment<4>(4 * i) << x0 + nodes_[i] * c, y0 + nodes_[i] * s, c, s;
  }
  return q;
}

Eigen::VectorXd Model::rigid_velocity(const Eigen::VectorXd& q, double vx, double vy, double omega) const {
  Eigen::VectorXd v(dofs());
  const double x0 = q[0], y0 = q[1];
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const int k = 4 * static_cast<int>(i);
    v[k] = vx - omega * (q[k + 1] - y0);
    v[k + 1] = vy + omega * (q[k] - x0);
    v[k + 2] = -omega * q[k + 3];
    v[k + 3] = omega * q[k + 2];
  }
  return v;
}

double Model::strain_energy(const Eigen::VectorXd& q) const {
  double U = 0;
  for (int e = 0; e < elements(); ++e) {
    const Vec8 qe = q.segment<8>(4 * e);
    for (int k = 0; k < kStiffnessPoints; ++k) {
      const int i = e * kStiffnessPoints + k;
      U += strain_weight_[i] * density(strain_op_[i] * qe, strain_EA_[i], strain_EI_[i], false).psi;
    }
  }
  return U;
}

void Model::internal_force(const Eigen::VectorXd& q, Eigen::VectorXd& f,
                           Eigen::SparseMatrix<double>* K) const {
  f.setZero(dofs());
  for (int e = 0; e < elements(); ++e) {
    const Vec8 qe = q.segment<8>(4 * e);
    Vec8 fe = Vec8::Zero();
    Mat8 Ke = Mat8::Zero();
    for (int k = 0; k < kStiffnessPoints; ++k) {
      const int i = e * kStiffnessPoints + k;
      const Mat48& B = strain_op_[i];
      const Density d = density(B * qe, strain_EA_[i], strain_EI_[i], K != nullptr);
      const double wk = strain_weight_[i];
      fe.noalias() += wk * B.transpose() * d.grad;
      if (K) {
        const Mat48 HB = d.hess * B;
        Ke.noalias() += wk * B.transpose().lazyProduct(HB);  // small: no GEMM kernel
      }
    }
    f.segment<8>(4 * e) += fe;
    if (K) add_block(*K, 4 * e, Ke);
  }
}

void Model::discrete_internal_force(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, Eigen::VectorXd& f,
                                    Eigen::SparseMatrix<double>* K) const {
  f.setZero(dofs());
  for (int e = 0; e < elements(); ++e) {
    const Vec8 qe0 = q0.segment<8>(4 * e), qe1 = q1.segment<8>(4 * e);
    Vec8 fe = Vec8::Zero();
    Mat8 Ke = Mat8::Zero();
    for (int k = 0; k < kStiffnessPoints; ++k) {
      const int i = e * kStiffnessPoints + k;
      const Mat48& B = strain_op_[i];
      const DiscreteDensity d = discrete_density(B * qe0, B * qe1, strain_EA_[i], strain_EI_[i], K != nullptr);
      const double wk = strain_weight_[i];
      fe.noalias() += wk * B.transpose() * d.grad;
      if (K) {
        const Mat48 JB = d.jac * B;
        Ke.noalias() += wk * B.transpose().lazyProduct(JB);
      }
    }
    f.segment<8>(4 * e) += fe;
    if (K) add_block(*K, 4 * e, Ke);
  }
}

double Model::damping_force(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double eta, Eigen::VectorXd& f,
                            Eigen::SparseMatrix<double>* K, double dv_dq) const {
  double power = 0;
  for (int e = 0; e < elements(); ++e) {
    const Vec8 qe = q.segment<8>(4 * e), ve = v.segment<8>(4 * e);
    Vec8 fe = Vec8::Zero();
    Mat8 Ke = Mat8::Zero();
    for (int k = 0; k < kStiffnessPoints; ++k) {
      const int i = e * kStiffnessPoints + k;
      const Mat48& B = strain_op_[i];
      Vec4 deps, dkappa;
      strain_gradients(B * qe, deps, dkappa);
      const Eigen::Matrix<double, 1, 8> ge = deps.transpose() * B, gk = dkappa.transpose() * B;
      const double eps_dot = ge * ve, kappa_dot = gk * ve, wk = strain_weight_[i];
      // EA and EI at the point, as the strain energy takes them: a tapered beam's (issue 27).
      const double EA = strain_EA_[i], EI = strain_EI_[i];
      fe.noalias() += (wk * eta) * (EA * eps_dot * ge.transpose() + EI * kappa_dot * gk.transpose());
      power += wk * eta * (EA * eps_dot * eps_dot + EI * kappa_dot * kappa_dot);
      if (K) Ke.noalias() += (wk * eta * dv_dq) * (EA * ge.transpose() * ge + EI * gk.transpose() * gk);
    }
    f.segment<8>(4 * e) += fe;
    if (K) add_block(*K, 4 * e, Ke);
  }
  return power;
}

Interpolation Model::at(double X) const {
  const double L = nodes_.back();
  X = std::clamp(X, 0.0, L);
  auto it = std::upper_bound(nodes_.begin(), nodes_.end(), X);
  int e = static_cast<int>(it - nodes_.begin()) - 1;
  e = std::clamp(e, 0, elements() - 1);
  const double le = nodes_[e + 1] - nodes_[e];
  Interpolation I;
  I.first = 4 * e;
  hermite((X - nodes_[e]) / le, le, I.H, I.dH, I.ddH);
  return I;
}

Eigen::Vector2d Model::position(const Eigen::VectorXd& q, double X) const {
  const Interpolation I = at(X);
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (int a = 0; a < 4; ++a) r += I.H[a] * q.segment<2>(I.first + 2 * a);
  return r;
}

Eigen::Vector2d Model::slope(const Eigen::VectorXd& q, double X) const {
  const Interpolation I = at(X);
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (int a = 0; a < 4; ++a) g += I.dH[a] * q.segment<2>(I.first + 2 * a);
  return g;
}

double Model::angle(const Eigen::VectorXd& q, double X) const {
  const Eigen::Vector2d g = slope(q, X);
  return std::atan2(g[1], g[0]);
}

double Model::kinetic_energy(const Eigen::VectorXd& v) const { return 0.5 * v.dot(mass_ * v); }

double Model::kinetic_energy_of(const Eigen::VectorXd& v, const Eigen::VectorXd& Mv) const {
  return 0.5 * v.dot(Mv);
}

Eigen::Vector2d Model::linear_momentum(const Eigen::VectorXd& v) const {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (int k = 0; k < dofs(); k += 2)
    p += Eigen::Vector2d(mass_moment_[k] * v[k], mass_moment_[k + 1] * v[k + 1]);
  return p;
}

double Model::angular_momentum(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  // H = int rho r x rdot dX = sum_ab m_ab (q_a x v_b), with M = m (x) I2 in the interleaved layout.
  return angular_momentum_of(q, mass_ * v);
}

double Model::angular_momentum_of(const Eigen::VectorXd& q, const Eigen::VectorXd& Mv) const {
  double h = 0;
  for (int k = 0; k < dofs(); k += 2) h += q[k] * Mv[k + 1] - q[k + 1] * Mv[k];
  return h;
}

Eigen::Vector2d Model::centre_of_mass(const Eigen::VectorXd& q) const {
  return linear_momentum(q) / total_mass();
}

TipOutputs tip_outputs(const Model& model, const Eigen::VectorXd& q) {
  const double L = model.nodes().back();
  const Eigen::Vector2d r0 = q.segment<2>(0);
  const Eigen::Vector2d g0 = q.segment<2>(2);
  const Eigen::Vector2d a1 = g0.normalized();
  const Eigen::Vector2d a2(-a1[1], a1[0]);
  const Eigen::Vector2d d = q.segment<2>(model.dofs() - 4) - r0;
  TipOutputs o;
  o.x_left = r0[0];
  o.y_left = r0[1];
  o.theta = std::atan2(g0[1], g0[0]);
  o.tip_lateral = d.dot(a2);
  o.tip_axial = d.dot(a1) - L;
  return o;
}

}  // namespace flexkane::fe
