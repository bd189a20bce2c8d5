// From derived expressions to C++ statements, deterministically.
//
// GiNaC orders the terms of a sum by symbol serial numbers, which depend on what else the
// process created; so nothing here prints a GiNaC expression. Each expression is turned
// into our own sparse polynomial over variables numbered in a fixed order, factored by a
// Horner scheme whose choices depend only on that polynomial, and hash-consed into a DAG;
// nodes used more than once become temporaries t0, t1, ... numbered in emission order.
// Sub-polynomials in the parameters alone are hoisted into constants c[k], computed once
// per parameter set by the constants kernel.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

namespace flexkane::gen {

// Role of a variable: decides where it goes in the Horner order and how it is spelled.
enum class VarClass { outer, elastic, parameter };

struct Variable {
  std::string spelling;  // C expression: "q[3]", "u[0]", "loads[1]", "st" ...
  VarClass cls = VarClass::outer;
  // A helper the kernel must define before use (e.g. "const double st = std::sin(q[7]);").
  std::string preamble;
};

using Monomial = std::vector<std::pair<int, int>>;  // (variable id, exponent), ascending ids
using Poly = std::map<Monomial, GiNaC::numeric>;

class CodeGen {
 public:
  // Registers variables in the order given; the id is the registration index.
  int add_variable(const GiNaC::ex& e, Variable v);

  // Converts an expanded polynomial expression; throws StructureError naming `where` if
  // it meets anything that is not a polynomial in the registered variables.
  Poly to_poly(const GiNaC::ex& e, const std::string& where) const;

  // Emits a kernel body: for each (output spelling, polynomial), in order, an assignment;
  // entries whose polynomial is zero are skipped (structurally zero, costs nothing).
  std::string emit(const std::vector<std::pair<std::string, Poly>>& outputs);
  // The constants kernel body, c[k] = ... in p[...]; call once, after every emit() (it
  // switches the generator to building constants from the parameters).
  std::string emit_constants();
  int n_constants() const { return static_cast<int>(constants_.size()); }
  // Floating-point operations of the last emit() (adds and multiplies), for reports.
  int last_flops() const { return last_flops_; }

 private:
  struct Node {
    enum class Op { number, variable, constant, add, mul, neg } op;
    GiNaC::numeric value;  // number
    int id = -1;           // variable or constant index
    std::vector<int> args;
    bool operator<(const Node& o) const;
  };
  int intern(Node n);
  int number(const GiNaC::numeric& v);
  int build(const Poly& p);
  int constant_for(const Poly& p);  // a parameter-only polynomial -> node
  std::string print(int node, const std::vector<std::string>& temps) const;
  std::string number_text(const GiNaC::numeric& v) const;

  std::vector<Variable> vars_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> var_index_;
  std::vector<Node> nodes_;
  std::map<Node, int> node_index_;
  std::map<Poly, int> memo_[2];  // [0] kernels, [1] the constants kernel
  bool constants_phase_ = false;  // building c[k] from p: parameters are not hoisted
  std::vector<Poly> constants_;  // c[k] = constants_[k] (polynomial in parameters)
  std::map<Poly, int> constant_index_;
  int last_flops_ = 0;
};

std::string format_rational(const GiNaC::numeric& v);  // "2.0", "(1.0/3.0)", "-0.5"

}  // namespace flexkane::gen
