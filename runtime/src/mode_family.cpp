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

double CantileverModes::value(int field, int mode, int derivative, double x, double L) const {
  if (mode < 1 || derivative < 0) throw PreconditionError("mode >= 1 and derivative >= 0 expected");
  const double xi = x / L;
  if (field == 1) {
    const double k = (2 * mode - 1) * pi / 2;  // wavenumber in xi
    // d^d/dxi^d sin(k xi) = k^d sin(k xi + d pi/2)
    return std::sqrt(2.0) * std::pow(k / L, derivative) * std::sin(k * xi + derivative * pi / 2);
  }
  if (field != 2) throw PreconditionError("field must be 1 (stretch) or 2 (bending)");
  const double b = bending_root(mode);
  const double sigma = bending_sigma(mode);
  const double z = b * xi;
  // cosh z - sigma sinh z = ((1 - sigma) e^z + (1 + sigma) e^-z) / 2 and its derivatives
  // ((1 - sigma) e^z + (-1)^d (1 + sigma) e^-z) / 2, with (1 - sigma) e^z computed as
  // (sin b - cos b - e^-b) e^(z - b) * 2 / (1 - e^-2b + 2 sin b e^-b): no cancellation.
  const double eb = std::exp(-b);
  const double one_minus_sigma_ez =
      (std::sin(b) - std::cos(b) - eb) * std::exp(z - b) * 2.0 / (1.0 - eb * eb + 2.0 * std::sin(b) * eb);
  const double hyper =
      0.5 * (one_minus_sigma_ez + ((derivative % 2) ? -1.0 : 1.0) * (1 + sigma) * std::exp(-z));
  const double trig = -std::cos(z + derivative * pi / 2) + sigma * std::sin(z + derivative * pi / 2);
  return std::pow(b / L, derivative) * (hyper + trig);
}

std::unique_ptr<ModeFamily> make_mode_family(const std::string& name) {
  if (name == "cantilever") return std::make_unique<CantileverModes>();
  throw ModelError("mode family '" + name + "': expected cantilever");
}

}  // namespace flexkane
