// Values of a kernel's parameters: properties, modal integrals and point values.
#pragma once

#include <vector>

#include "flexkane/kernel_abi.h"
#include "flexkane/modes.hpp"
#include "flexkane/scene.hpp"

namespace flexkane {

struct ParameterInputs {
  double rho = 0, EA = 0, EI = 0, L = 0;  // kg/m, N, N m^2, m
  double dT = 0, dR = 0;                  // torque and force locations, m from the left end
  double m_tip = 0, J_tip = 0, e_tip = 0;  // the tip body (issue 27): kg, kg m^2, m
  double m_hub = 0, J_hub = 0, r_hub = 0;  // the hub (issue 27): kg, kg m^2, m
  double gx = 0, gy = 0;                  // gravity (issue 27): m/s^2 in N
  double dD0 = 0, dD1 = 0;                // a distributed load's span (issue 27), m from the left end
  // Damping (issue 27, docs/damping.md): the Kelvin-Voigt time eta_KV, s, and the modal dashpots
  // c2_k, N s/m per unit q2_k (missing entries are 0).
  double eta_KV = 0;
  std::vector<double> c2 = {};
  // A tapered beam (issue 27): the factors FK_FIELD_RHO, FK_FIELD_EA, FK_FIELD_EI of a tapered
  // set's integrals are beam->rho_at(x), EA_at(x), EI_at(x); null: the numbers rho, EA, EI above.
  const Beam* beam = nullptr;
};

// K_kk = int EI phi2_k''^2 dx of bending mode k (1-based): the structural stiffness of the
// bending coordinate, which with M0_kk sets the modal dashpot c2_k = 2 zeta_k sqrt(K_kk M0_kk).
double bending_stiffness(const ModeFamily& modes, const ParameterInputs& in, int k);

// One parameter's value. Integrals use Gauss-Legendre quadrature of `order` points on
// [0, upper] (order 0 picks one that resolves the modes involved, see default_order()).
double parameter_value(const fk_param_info& param, const ModeFamily& modes, const ParameterInputs& in,
                       int order = 0);

// Every parameter of a kernel, in its metadata order.
std::vector<double> parameter_values(const fk_model_info& info, const ModeFamily& modes,
                                     const ParameterInputs& in, int order = 0);

// Whether a kernel set is a tapered beam's (issue 27): some integral carries rho(x), EA(x) or
// EI(x) as a factor (fields FK_FIELD_RHO, FK_FIELD_EA, FK_FIELD_EI).
bool carries_taper(const fk_model_info& info);

// Enough points for products of the modes in `param` (the highest mode sets the wavenumber).
int default_order(const fk_param_info& param);

}  // namespace flexkane
