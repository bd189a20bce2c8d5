// Mode families: the spatial functions the abstract mode symbols of a kernel stand for.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "flexkane/kernel_abi.h"
#include "flexkane/scene.hpp"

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
  // value at each of the count points x[i], into out[i]: the same numbers (a family may make what
  // the points share once: set-up evaluates every factor at every node of the integrals' rules).
  virtual void values(int field, int mode, int derivative, const double* x, int count, double L,
                      double* out) const {
    for (int i = 0; i < count; ++i) out[i] = value(field, mode, derivative, x[i], L);
  }
  // Points strictly inside (0, L) where a function's derivatives jump (a static shape's load
  // point): quadrature splits its intervals there (modal_integrals.cpp). None for smooth families.
  virtual std::vector<double> breaks(double /*L*/) const { return {}; }
};

// Cantilever eigenfunctions (docs/reference-values.md): bending
//   phi_i(xi) = cosh(b xi) - cos(b xi) - sigma_i (sinh(b xi) - sin(b xi)),  b = beta_i L,
// axial psi_k(xi) = sqrt(2) sin((2k - 1) pi xi / 2); both with int_0^1 f^2 dxi = 1.
// Evaluated in a form without the cosh - sinh cancellation, so high modes stay accurate.
class CantileverModes final : public ModeFamily {
 public:
  std::string name() const override { return "cantilever"; }
  double value(int field, int mode, int derivative, double x, double L) const override;
  void values(int field, int mode, int derivative, const double* x, int count, double L,
              double* out) const override;

  // beta_i L: the i-th root of 1 + cos b cosh b = 0.
  static double bending_root(int mode);
  static double bending_sigma(int mode);
};

// The cantilever eigenfunctions, the bending ones followed by static shapes: with B bending modes
// in the set and k shapes, modes 1..B-k are the cantilever modes 1..B-k and modes B-k+1..B the
// shapes in static_shapes' order, each made mass-orthogonal (int rho(x) phi_i phi_j dx = 0) to
// every mode before it by Gram-Schmidt and normalized like the cantilever modes,
// int rho(x) phi^2 dx = int rho(x) dx (uniform beam: int_0^1 phi^2 dxi = 1). The stretch modes
// are the cantilever ones. Each shape is a combination of the shapes' polynomials and the
// cantilever modes, so its derivatives of every order are exact; they jump at an interior load
// point (breaks()).
class StaticCorrectionModes final : public ModeFamily {
 public:
  // Throws ModelError when the set has fewer bending modes than shapes or a shape lies in the span
  // of the modes before it.
  StaticCorrectionModes(std::vector<StaticShape> shapes, int n_bending, const Beam& beam);
  std::string name() const override { return "static-correction"; }
  double value(int field, int mode, int derivative, double x, double L) const override;
  std::vector<double> breaks(double L) const override;
  const std::vector<StaticShape>& shapes() const { return shapes_; }
  int cantilever_count() const { return n_cantilever_; }

 private:
  // The basis f_0..f_{B-1}: cantilever bending modes 1..B-k, then the shapes' polynomials.
  double basis(int i, int derivative, double x, double L) const;
  std::vector<StaticShape> shapes_;
  int n_cantilever_ = 0;
  double L_ = 0;
  std::vector<std::vector<double>> coefficients_;  // shape j = sum_i coefficients_[j][i] f_i
  CantileverModes cantilever_;
};

// The mode family of a run of `scene` with a kernel set of n_bending bending modes (the set's, which
// --modes auto or a --kernel set may choose): the scene's [model] mode_family; static-correction
// with no load away from the root (static_shapes empty) is the cantilever family.
std::unique_ptr<ModeFamily> make_mode_family(const Scene& scene, int n_bending);

// summary.json's description of the family a run used: "mode_family" (the family's name),
// "mode_family_requested" and, for static-correction, the appended shapes or why there are none.
void describe_mode_family(const Scene& scene, const ModeFamily& family, nlohmann::json& summary);

}  // namespace flexkane
