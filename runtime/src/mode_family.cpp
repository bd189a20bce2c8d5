#include <gsl/gsl_integration.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "flexkane/errors.hpp"
#include "flexkane/modes.hpp"

namespace flexkane {

using std::numbers::pi;

double CantileverModes::bending_root(int mode) {
  if (mode < 1) throw PreconditionError("bending mode index must be >= 1");
  static std::mutex m;
  static std::vector<double> cache;
  std::lock_guard<std::mutex> lock(m);
  while (static_cast<int>(cache.size()) < mode) {
    const int i = static_cast<int>(cache.size()) + 1;
    // Newton on g(b) = cos b + 1/cosh b (the same roots, well scaled for large b).
    double b = (2 * i - 1) * pi / 2;
    if (i == 1) b = 1.875;
    for (int it = 0; it < 100; ++it) {
      const double g = std::cos(b) + 1 / std::cosh(b);
      const double dg = -std::sin(b) - std::tanh(b) / std::cosh(b);
      const double step = g / dg;
      b -= step;
      if (std::abs(step) < 1e-15 * b) break;
    }
    cache.push_back(b);
  }
  return cache[mode - 1];
}

double CantileverModes::bending_sigma(int mode) {
  const double b = bending_root(mode);
  return (std::cosh(b) + std::cos(b)) / (std::sinh(b) + std::sin(b));
}

namespace {

// What a bending mode's values share: b = beta L, sigma and the factors of (1 - sigma) e^z below,
// computed once per mode (the same expressions, so the same numbers as computed at every call).
struct BendingConstants {
  double b, sigma, eb, numerator, denominator;
};

BendingConstants bending_constants_of(int mode) {
  const double b = CantileverModes::bending_root(mode);
  const double eb = std::exp(-b);
  return {b, CantileverModes::bending_sigma(mode), eb, std::sin(b) - std::cos(b) - eb,
          1.0 - eb * eb + 2.0 * std::sin(b) * eb};
}

// The first modes' constants, made once per process (set-up evaluates the modes at every node of
// every integral); beyond them computed at each call.
BendingConstants bending_constants(int mode) {
  constexpr int kTabulated = 64;
  static const std::vector<BendingConstants> table = [] {
    std::vector<BendingConstants> t;
    for (int i = 1; i <= kTabulated; ++i) t.push_back(bending_constants_of(i));
    return t;
  }();
  return mode <= kTabulated ? table[static_cast<std::size_t>(mode - 1)] : bending_constants_of(mode);
}

}  // namespace

double CantileverModes::value(int field, int mode, int derivative, double x, double L) const {
  if (mode < 1 || derivative < 0) throw PreconditionError("mode >= 1 and derivative >= 0 expected");
  const double xi = x / L;
  if (field == 1) {
    const double k = (2 * mode - 1) * pi / 2;  // wavenumber in xi
    // d^d/dxi^d sin(k xi) = k^d sin(k xi + d pi/2)
    return std::sqrt(2.0) * std::pow(k / L, derivative) * std::sin(k * xi + derivative * pi / 2);
  }
  if (field != 2) throw PreconditionError("field must be 1 (stretch) or 2 (bending)");
  const BendingConstants c = bending_constants(mode);
  const double b = c.b;
  const double sigma = c.sigma;
  const double z = b * xi;
  // cosh z - sigma sinh z = ((1 - sigma) e^z + (1 + sigma) e^-z) / 2 and its derivatives
  // ((1 - sigma) e^z + (-1)^d (1 + sigma) e^-z) / 2, with (1 - sigma) e^z computed as
  // (sin b - cos b - e^-b) e^(z - b) * 2 / (1 - e^-2b + 2 sin b e^-b): no cancellation.
  const double one_minus_sigma_ez = c.numerator * std::exp(z - b) * 2.0 / c.denominator;
  const double hyper =
      0.5 * (one_minus_sigma_ez + ((derivative % 2) ? -1.0 : 1.0) * (1 + sigma) * std::exp(-z));
  const double trig = -std::cos(z + derivative * pi / 2) + sigma * std::sin(z + derivative * pi / 2);
  return std::pow(b / L, derivative) * (hyper + trig);
}

void CantileverModes::values(int field, int mode, int derivative, const double* x, int count, double L,
                             double* out) const {
  if (mode < 1 || derivative < 0) throw PreconditionError("mode >= 1 and derivative >= 0 expected");
  // value's expressions with what the points share made once, in value's order of operations.
  const double phase = derivative * pi / 2;
  if (field == 1) {
    const double k = (2 * mode - 1) * pi / 2;
    const double scale = std::sqrt(2.0) * std::pow(k / L, derivative);
    for (int i = 0; i < count; ++i) out[i] = scale * std::sin(k * (x[i] / L) + phase);
    return;
  }
  if (field != 2) throw PreconditionError("field must be 1 (stretch) or 2 (bending)");
  const BendingConstants c = bending_constants(mode);
  const double b = c.b, sigma = c.sigma;
  const double decaying = ((derivative % 2) ? -1.0 : 1.0) * (1 + sigma);
  const double scale = std::pow(b / L, derivative);
  for (int i = 0; i < count; ++i) {
    const double z = b * (x[i] / L);
    const double one_minus_sigma_ez = c.numerator * std::exp(z - b) * 2.0 / c.denominator;
    const double hyper = 0.5 * (one_minus_sigma_ez + decaying * std::exp(-z));
    const double trig = -std::cos(z + phase) + sigma * std::sin(z + phase);
    out[i] = scale * (hyper + trig);
  }
}

namespace {

// The static shapes' polynomials in xi = x/L with delta = d/L, and their xi-derivatives: the left
// piece up to delta, its tangent line beyond (value and slope continuous at delta).
double shape_polynomial(StaticShape::Kind kind, double delta, int derivative, double xi) {
  const bool left = xi <= delta;
  if (kind == StaticShape::Kind::moment) {  // xi^2/2; delta xi - delta^2/2
    switch (derivative) {
      case 0:
        return left ? xi * xi / 2 : delta * xi - delta * delta / 2;
      case 1:
        return left ? xi : delta;
      case 2:
        return left ? 1.0 : 0.0;
      default:
        return 0.0;
    }
  }
  switch (derivative) {  // xi^2 (3 delta - xi); 3 delta^2 xi - delta^3
    case 0:
      return left ? xi * xi * (3 * delta - xi) : 3 * delta * delta * xi - delta * delta * delta;
    case 1:
      return left ? 6 * delta * xi - 3 * xi * xi : 3 * delta * delta;
    case 2:
      return left ? 6 * delta - 6 * xi : 0.0;
    case 3:
      return left ? -6.0 : 0.0;
    default:
      return 0.0;
  }
}

// Gauss-Legendre nodes and weights over [0, L], split at `breaks` (each piece its own rule of
// `order` points): every integrand of the Gram matrix is smooth on each piece.
std::vector<std::pair<double, double>> split_rule(double L, std::vector<double> breaks, int order) {
  std::unique_ptr<gsl_integration_glfixed_table, void (*)(gsl_integration_glfixed_table*)> t(
      gsl_integration_glfixed_table_alloc(static_cast<std::size_t>(order)),
      gsl_integration_glfixed_table_free);
  if (!t) throw EnvironmentError("cannot allocate a Gauss-Legendre table of order " + std::to_string(order));
  breaks.insert(breaks.begin(), 0.0);
  breaks.push_back(L);
  std::vector<std::pair<double, double>> rule;
  for (std::size_t p = 0; p + 1 < breaks.size(); ++p)
    for (std::size_t i = 0; i < t->n; ++i) {
      double x, w;
      gsl_integration_glfixed_point(breaks[p], breaks[p + 1], i, &x, &w, t.get());
      rule.emplace_back(x, w);
    }
  return rule;
}

}  // namespace

StaticCorrectionModes::StaticCorrectionModes(std::vector<StaticShape> shapes, int n_bending, const Beam& beam)
    : shapes_(std::move(shapes)), L_(beam.L) {
  const int k = static_cast<int>(shapes_.size()), n = n_bending;
  if (n < k)
    throw ModelError("model.mode_family = static-correction appends " + std::to_string(k) +
                     " static shapes; the set has " + std::to_string(n) +
                     " bending modes (expected at least " + std::to_string(k) + ")");
  n_cantilever_ = n - k;
  // The Gram matrix G_ij = int rho(x) f_i f_j dx of the basis, by a rule split at the load points
  // and the beam's table points (where rho(x) has kinks).
  std::vector<double> cuts = breaks(L_);
  for (double b : beam.profile_breaks()) cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const auto rule = split_rule(L_, cuts, 256);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  double mass = 0;
  for (const auto& [x, w] : rule) {
    Eigen::VectorXd f(n);
    for (int i = 0; i < n; ++i) f[i] = basis(i, 0, x, L_);
    G.noalias() += w * beam.rho_at(x) * f * f.transpose();
    mass += w * beam.rho_at(x);
  }
  // Gram-Schmidt in the mass inner product, on coefficient vectors (column j of B: mode j in the
  // basis); the projection solves with the Gram matrix of the modes before it, since cantilever
  // modes are mass-orthogonal only on a uniform beam. Twice, for rounding (a shape may lie close
  // to the span of many cantilever modes).
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(n, n_cantilever_);
  for (int j = 0; j < k; ++j) {
    Eigen::VectorXd v = Eigen::VectorXd::Unit(n, n_cantilever_ + j);
    const double raw = v.dot(G * v);
    for (int pass = 0; pass < 2 && B.cols() > 0; ++pass) {
      const Eigen::MatrixXd H = B.transpose() * G * B;
      v -= B * H.ldlt().solve(B.transpose() * (G * v));
    }
    const double left = v.dot(G * v);
    if (!(left > 1e-20 * raw))
      throw ModelError("model.mode_family = static-correction: the static shape of loads." + shapes_[j].load +
                       " lies in the span of the modes before it; expected fewer modes");
    v *= std::sqrt(mass / left);
    B.conservativeResize(n, B.cols() + 1);
    B.col(B.cols() - 1) = v;
    coefficients_.emplace_back(v.data(), v.data() + n);
  }
}

double StaticCorrectionModes::basis(int i, int derivative, double x, double L) const {
  if (i < n_cantilever_) return cantilever_.value(2, i + 1, derivative, x, L);
  const StaticShape& s = shapes_[static_cast<std::size_t>(i - n_cantilever_)];
  return std::pow(1 / L, derivative) * shape_polynomial(s.kind, s.at / L_, derivative, x / L);
}

double StaticCorrectionModes::value(int field, int mode, int derivative, double x, double L) const {
  if (field != 2 || mode <= n_cantilever_) return cantilever_.value(field, mode, derivative, x, L);
  const int j = mode - n_cantilever_ - 1;
  if (mode < 1 || derivative < 0 || j >= static_cast<int>(shapes_.size()))
    throw PreconditionError("bending mode " + std::to_string(mode) + " of a static-correction family of " +
                            std::to_string(n_cantilever_ + static_cast<int>(shapes_.size())) + " modes");
  const std::vector<double>& c = coefficients_[static_cast<std::size_t>(j)];
  double sum = 0;
  for (std::size_t i = 0; i < c.size(); ++i) sum += c[i] * basis(static_cast<int>(i), derivative, x, L);
  return sum;
}

std::vector<double> StaticCorrectionModes::breaks(double L) const {
  std::vector<double> b;
  for (const StaticShape& s : shapes_)
    if (s.at < L_) b.push_back(s.at / L_ * L);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

std::unique_ptr<ModeFamily> make_mode_family(const Scene& scene, int n_bending) {
  if (scene.mode_family == ModeFamilyKind::static_correction) {
    std::vector<StaticShape> shapes = static_shapes(scene);
    if (!shapes.empty())
      return std::make_unique<StaticCorrectionModes>(std::move(shapes), n_bending, scene.beam);
  }
  return std::make_unique<CantileverModes>();
}

void describe_mode_family(const Scene& scene, const ModeFamily& family, nlohmann::json& summary) {
  summary["mode_family"] = family.name();
  summary["mode_family_requested"] = to_string(scene.mode_family);
  if (scene.mode_family != ModeFamilyKind::static_correction) return;
  const auto* sc = dynamic_cast<const StaticCorrectionModes*>(&family);
  if (!sc) {
    summary["mode_family_note"] =
        "no load away from the root: the static-correction family is the cantilever family";
    return;
  }
  nlohmann::json shapes = nlohmann::json::array();
  int mode = sc->cantilever_count();
  for (const StaticShape& s : sc->shapes())
    shapes.push_back(
        {{"bending_mode", ++mode}, {"shape", to_string(s.kind)}, {"at", s.at}, {"load", s.load}});
  summary["mode_family_cantilever_modes"] = sc->cantilever_count();
  summary["mode_family_shapes"] = shapes;
}

}  // namespace flexkane
