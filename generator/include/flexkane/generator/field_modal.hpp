// The consistent model's M(q) and span forcing as polynomials in the state, with modal-integral
// coefficients: issue 11's other way to evaluate the quartic terms, built to measure it against
// the quadrature kernels (FieldSpec::integrals = SpanIntegrals::modal; docs/field_models.md).
//
// With the field values written out as mode sums (s = sum phi1_i q1_i, u2' = sum phi2_k' q2_k,
// F_k = sum_j I_jk q2_j, F = 1/2 sum I_jk q2_j q2_k, G = sum I_jk q2dot_j q2dot_k, ...), every
// pointwise density of field_model.hpp is a sum over monomials m(q, u) of products P_b(x) of mode
// factors, inner integrals I_jk(x), x and a property. Its integral over the span is
// sum_m m(q, u) C_m with C_m = sum_b a_b J_b, J_b = int_0^L P_b dx: the modal integrals. The
// constants kernel tabulates J_b by the outer rule (the quadrature kernels' own finite sum,
// rearranged: the two forms agree to rounding) and C_m from them; M and f are then straight-line
// dot products of C with the monomials.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "flexkane/generator/field_model.hpp"

namespace flexkane::gen {

struct ModalForm {
  // Factors of each modal integral: an offset into an outer node's row of the constants table
  // (x at 0, the mode factors from 2, I_jk from `pairs_at`), or -1 - i for the property p[i]
  // (rho, EA, EI). The node's weight W is implied.
  std::vector<std::vector<int>> integrals;
  // Each coefficient C = sum of weight * J[integral].
  std::vector<std::vector<std::pair<int, double>>> coefficients;
  // Each monomial's variables, ascending: q[i] is i, u[i] is n + i; monomials[0] is 1.
  std::vector<std::vector<int>> monomials;
  // Per output (a mass entry, a forcing row): its terms, (monomial, coefficient).
  using Terms = std::vector<std::vector<std::pair<int, int>>>;
  Terms mass, forcing;
  std::size_t mass_terms() const;
  std::size_t forcing_terms() const;
};

// The polynomials of the given densities (symbols of d.node; mass entries and forcing rows with
// the remainder and the energy gradient written in). Throws StructureError for a density that is
// not a polynomial in the field values (the exact law or measures).
ModalForm modal_form(const FieldDerivation& d, const std::vector<ex>& mass_densities,
                     const std::vector<ex>& forcing_densities);

// The template's modal pieces (templates/field_kernel.cpp.in: modal_layout, modal_extent,
// modal_tables, modal_constants, modal_mass, modal_forcing) for a form; `mass_store` gives each
// mass entry's column-major positions (the upper one, then the lower one if different).
struct ModalCode {
  std::string layout, extent, tables, constants, mass, forcing;
  int n_constants = 0;                                    // J and C, appended to the constants table
  std::size_t mass_monomials = 0, forcing_monomials = 0;  // the distinct ones each kernel builds
};
// Straight-line code (SpanIntegrals::modal), or tables and loops (modal_table: compiles at any size).
ModalCode emit_modal_form(const ModalForm& form, int n, const std::vector<std::pair<int, int>>& mass_store,
                          bool tabulated);

}  // namespace flexkane::gen
