// Walking an expanded GiNaC expression: its terms, and a term's factors with multiplicities.
// Shared by the derivation (naming modal integrals) and the code generator (our polynomials).
#pragma once

#include <ginac/ginac.h>

#include <utility>
#include <vector>

namespace flexkane::gen::terms {

// A product term's factors: x^3 * y -> (x, 3), (y, 1); numbers and other atoms with 1.
inline void factors_of(const GiNaC::ex& term, std::vector<std::pair<GiNaC::ex, int>>& out) {
  using namespace GiNaC;
  if (is_a<mul>(term)) {
    for (std::size_t i = 0; i < term.nops(); ++i) factors_of(term.op(i), out);
  } else if (is_a<power>(term) && is_a<numeric>(term.op(1)) && ex_to<numeric>(term.op(1)).is_pos_integer()) {
    out.emplace_back(term.op(0), ex_to<numeric>(term.op(1)).to_int());
  } else {
    out.emplace_back(term, 1);
  }
}

// Calls f on every term of an expanded expression (nothing for zero).
template <class F>
void for_each_term(const GiNaC::ex& expanded, F&& f) {
  if (GiNaC::is_a<GiNaC::add>(expanded)) {
    for (std::size_t i = 0; i < expanded.nops(); ++i) f(expanded.op(i));
  } else if (!expanded.is_zero()) {
    f(expanded);
  }
}

}  // namespace flexkane::gen::terms
