// Mode families: the spatial functions the abstract mode symbols of a kernel stand for.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexkane/kernel_abi.h"

namespace flexkane {

// A family of admissible functions for the stretch s (field 1) and the lateral deflection
// u2 (field 2), measured in the left-end frame A: they must satisfy the clamped conditions
// s(0) = 0, u2(0) = u2'(0) = 0.
class ModeFamily {
 public:
  virtual ~ModeFamily() = default;
  virtual std::string name() const = 0;
  // d^derivative/dx^derivative of mode `mode` (1-based) of `field` at x (m) on a beam of
  // length L (m). The functions are dimensionless; their x-derivatives carry 1/m^k.
  virtual double value(int field, int mode, int derivative, double x, double L) const = 0;
};

// Cantilever eigenfunctions (docs/reference-values.md): bending
//   phi_i(xi) = cosh(b xi) - cos(b xi) - sigma_i (sinh(b xi) - sin(b xi)),  b = beta_i L,
// axial psi_k(xi) = sqrt(2) sin((2k - 1) pi xi / 2); both with int_0^1 f^2 dxi = 1.
// Evaluated in a form without the cosh - sinh cancellation, so high modes stay accurate.
class CantileverModes final : public ModeFamily {
 public:
  std::string name() const override { return "cantilever"; }
  double value(int field, int mode, int derivative, double x, double L) const override;

  // beta_i L: the i-th root of 1 + cos b cosh b = 0.
  static double bending_root(int mode);
  static double bending_sigma(int mode);
};

std::unique_ptr<ModeFamily> make_mode_family(const std::string& name);  // "cantilever"

}  // namespace flexkane
