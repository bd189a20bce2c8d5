// From derived expressions to C++ statements, deterministically.
//
// GiNaC orders the terms of a sum by symbol serial numbers, which depend on what else the
// process created; so nothing here prints a GiNaC expression. Each expression is turned
// into our own sparse polynomial over variables numbered in a fixed order, factored by a
// Horner scheme whose choices depend only on that polynomial (see CodeGen::build), and
// hash-consed into a DAG; nodes used more than once become temporaries t0, t1, ... numbered
// in emission order. Sub-polynomials in the parameters alone are hoisted into constants c[k],
// computed once per parameter set by the constants kernel; constants equal up to a rational
// factor are evaluated once (the others are that factor times it).
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace flexkane::gen {

// Role of a variable: decides where it goes in the Horner order and how it is spelled.
// The order of the values is the Horner priority (outer first).
enum class VarClass { outer, elastic, parameter };

struct Variable {
  std::string spelling;  // C expression: "q[3]", "u[0]", "loads[1]", "st" ...
  VarClass cls = VarClass::outer;
  // A helper the kernel must define before use (e.g. "const double st = std::sin(q[7]);").
  std::string preamble;
};

using Monomial = std::vector<std::pair<int, int>>;  // (variable id, exponent), ascending ids
using Poly = std::map<Monomial, GiNaC::numeric>;

// The expression DAG: numbers, variables, constants c[k], sums, products, negations.
struct Node {
  enum class Op { number, variable, constant, add, mul, neg } op;
  GiNaC::numeric value;  // number
  int id = -1;           // variable or constant index
  std::vector<int> args;
  bool operator<(const Node& o) const;
};

// How the DAG is spelled in C. The base prints double arithmetic with exact rational
// literals, sums flattened into one signed list of terms and compound operands in
// parentheses; a dialect overrides only what differs, as GiNaC's print_csrc_double does for
// its own expressions.
class CPrinter {
 public:
  virtual ~CPrinter() = default;
  // The expression of `node`; a node with a name in `names` (a temporary) prints as the name.
  std::string expression(const std::vector<Node>& nodes, const std::vector<Variable>& vars, int node,
                         const std::vector<std::string>& names) const;
  virtual std::string number(const GiNaC::numeric& v) const;  // "2.0", "(1.0/3.0)", "-0.5"
  virtual std::string variable(const Variable& v) const { return v.spelling; }
  virtual std::string constant(int k) const { return "c[" + std::to_string(k) + "]"; }
  virtual std::string temporary(int k) const { return "t" + std::to_string(k); }
  // One statement of a kernel body.
  virtual std::string definition(const std::string& name, const std::string& value) const {
    return "  const double " + name + " = " + value + ";\n";
  }
  virtual std::string assignment(const std::string& target, const std::string& value) const {
    return "  " + target + " = " + value + ";\n";
  }
  // The loop that forms one chunk of a matrix-vector product (see LoopPolicy): y[first_row + i] =
  // sum_j c[offset + i + padded_rows * j] * x_j for i < padded_rows (an even count: packed
  // pairs), x_j read as `column_base[j]`.
  virtual std::string product_chunk(const std::string& y, int first_row, int padded_rows, int offset,
                                    const std::string& column_base, int n_columns) const;
};

// One output entry of a kernel: array[index] = poly.
struct KernelOutput {
  std::string array;  // "f", "M", ...
  int index = 0;      // column-major linear index
  Poly poly;
  // In a combined kernel, the single kernel the output belongs to: each part's matrix-vector
  // loops are its single kernel's (so the values are the same bit for bit), the straight-line
  // code is one scope.
  int part = 0;
};

// When a kernel's matrix-vector parts are printed as loops over constant arrays instead of
// straight-line code. Every term of an output is (scalar factor s) x (linear variable x) x
// (coefficient in the parameters), x the term's last elastic variable (q_j or u_j of an elastic
// mode) and s the rest (w3^2, v2, a load, sin theta, other elastic variables ...). For each
// output and s, the terms over x form one dot product sum_x a_x x; dot products with the same
// coefficients up to a rational factor are one (R1 = loads[1] + ct loads[3] + st loads[4] multiplies
// one kR q2 in three terms). The distinct dot products over the same set of linear variables form
// a matrix A, stored column-major in c, and y = A x is one loop over x on packed pairs of rows;
// the outputs then sum s * factor * y_i in straight-line code, as the Horner form sums s * (its
// dot product). So the multiply-adds are those of the matrix-vector products, on pairs.
// Terms without an elastic variable, and matrices of fewer entries than the threshold, stay
// straight-line.
struct LoopPolicy {
  int min_block_entries = 0;  // a matrix with fewer (rows x columns) entries stays straight-line; 0: no loops
};

class CodeGen {
 public:
  CodeGen();
  // Registers variables in the order given; the id is the registration index (the Horner
  // tie-break, see build()).
  int add_variable(const GiNaC::ex& e, Variable v);

  // Converts an expanded polynomial expression; throws StructureError naming `where` if
  // it meets anything that is not a polynomial in the registered variables.
  Poly to_poly(const GiNaC::ex& e, const std::string& where) const;

  // Emits a kernel body: for each output, in order, an assignment; entries whose polynomial
  // is zero are skipped (structurally zero, costs nothing). One call is one scope: the outputs
  // of kernels computed together share their temporaries. With a loop policy, matrix-vector
  // parts that qualify become loops over constant arrays (see LoopPolicy).
  std::string emit(const std::vector<KernelOutput>& outputs, const LoopPolicy& loops = {});
  // The constants kernel body, c[k] = ... in p[...]; call once, after every emit() (it
  // switches the generator to building constants from the parameters).
  std::string emit_constants();
  int n_constants() const { return static_cast<int>(constants_.size()); }
  // Constants that are a rational multiple of an earlier one (computed as that multiple).
  int n_scaled_constants() const;
  // Floating-point operations of the last emit() (adds and multiplies), for reports.
  int last_flops() const { return last_flops_; }

 private:
  // Takes the matrix-vector parts out of the outputs (LoopPolicy): their terms become s * factor
  // * y_i with new variables y_i, the loops forming the y are returned as code, their
  // coefficients reserved in the constants; flops_ counts their multiply-adds.
  // The loops are named y<product>, y<product + 1>, ...; product is advanced past them.
  std::string extract_products(std::vector<KernelOutput>& outputs, const LoopPolicy& loops, int& product);
  // The constant slot for an exact polynomial (a matrix entry): shared with an equal or
  // proportional constant when there is one.
  int block_constant(const Poly& p);
  int intern(Node n);
  int number(const GiNaC::numeric& v);
  int build(const Poly& p);
  int constant_for(const Poly& p);  // a parameter-only polynomial -> node

  std::vector<Variable> vars_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> var_index_;
  std::vector<Node> nodes_;
  std::map<Node, int> node_index_;
  std::map<Poly, int> memo_[2];   // [0] kernels, [1] the constants kernel
  bool constants_phase_ = false;  // building c[k] from p: parameters are not hoisted
  // c[k] = scale * (the polynomial normalized[k]) or scale * c[base]: every constant is a
  // rational multiple of a normalized polynomial (leading coefficient 1); the first constant
  // of each normalized polynomial evaluates it, later multiples scale that one.
  struct Constant {
    Poly value;             // the polynomial c[k] stands for (empty: c[k] = 0, matrix padding)
    int base = -1;          // -1: evaluated from value; else c[k] = factor * c[base]
    GiNaC::numeric factor;  // (base >= 0)
  };
  // An earlier evaluated constant that p is a rational multiple of: (base, factor), or base -1.
  std::pair<int, GiNaC::numeric> multiple_of(const Poly& p) const;
  std::vector<Constant> constants_;
  std::map<Poly, int> constant_index_;  // exact polynomial -> k
  std::map<Poly, int> normalized_index_;  // normalized polynomial -> first k with it
  CPrinter printer_;
  int last_flops_ = 0;
  int flops_ = 0;  // the loops' share of the emit() in progress
};

std::string format_rational(const GiNaC::numeric& v);  // "2.0", "(1.0/3.0)", "-0.5"

// Round-trip decimal of a double (%.17g, ".0" appended where it would read as an integer): a
// tabulated number (quadrature nodes, weights) emitted exactly as computed.
std::string exact_double(double v);

// The symbols the expressions use, in GiNaC's canonical order (so emission order is fixed).
std::set<GiNaC::ex, GiNaC::ex_is_less> symbols_of(const std::vector<GiNaC::ex>& es);

}  // namespace flexkane::gen
