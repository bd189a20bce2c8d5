#include "flexkane/generator/codegen.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <functional>
#include <set>
#include <sstream>

#include "flexkane/generator/errors.hpp"
#include "terms.hpp"

namespace flexkane::gen {

using namespace GiNaC;

std::string exact_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::set<ex, ex_is_less> symbols_of(const std::vector<ex>& es) {
  std::set<ex, ex_is_less> found;
  for (const ex& e : es)
    for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (is_a<symbol>(*it)) found.insert(*it);
  return found;
}

std::string format_rational(const numeric& v) {
  // Exact rationals only: the derivation produces integers and simple fractions.
  if (!v.is_rational()) throw StructureError("printer", "a coefficient that is not rational");
  std::ostringstream o;
  const numeric num = v.numer(), den = v.denom();
  if (den == 1) {
    o << num << ".0";
  } else {
    o << "(" << num << ".0/" << den << ".0)";
  }
  return o.str();
}

bool Node::operator<(const Node& o) const {
  if (op != o.op) return op < o.op;
  if (op == Op::number) {
    const int c = value.compare(o.value);
    if (c != 0) return c < 0;
  }
  if (id != o.id) return id < o.id;
  return args < o.args;
}

CodeGen::CodeGen() = default;

int CodeGen::add_variable(const ex& e, Variable v) {
  const int id = static_cast<int>(vars_.size());
  var_index_.emplace(e, id);
  vars_.push_back(std::move(v));
  return id;
}


Poly CodeGen::to_poly(const ex& e, const std::string& where) const {
  Poly p;
  const ex ee = e.expand();
  auto handle = [&](const ex& term) {
    std::vector<std::pair<ex, int>> fs;
    terms::factors_of(term, fs);
    numeric coef = 1;
    std::map<int, int> exps;
    for (const auto& [f, m] : fs) {
      if (is_a<numeric>(f)) {
        coef = coef * GiNaC::pow(ex_to<numeric>(f), numeric(m));
        continue;
      }
      auto it = var_index_.find(f);
      if (it == var_index_.end()) {
        std::ostringstream o;
        o << f;
        throw StructureError(where, "the factor " + o.str() + " is not a kernel input");
      }
      exps[it->second] += m;
    }
    Monomial mono(exps.begin(), exps.end());
    auto [it, inserted] = p.emplace(mono, coef);
    if (!inserted) {
      it->second += coef;
      if (it->second.is_zero()) p.erase(it);
    }
  };
  terms::for_each_term(ee, handle);
  return p;
}

int CodeGen::intern(Node n) {
  auto it = node_index_.find(n);
  if (it != node_index_.end()) return it->second;
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(n);
  node_index_.emplace(std::move(n), id);
  return id;
}

int CodeGen::number(const numeric& v) {
  Node n{Node::Op::number, v, -1, {}};
  return intern(n);
}

namespace {
bool is_number_one(const std::vector<std::pair<int, int>>& m, const numeric& c) { return m.empty() && c == 1; }
}  // namespace

std::pair<int, numeric> CodeGen::multiple_of(const Poly& p) const {
  const numeric lead = p.begin()->second;
  Poly normalized = p;
  for (auto& [m, c] : normalized) c = c / lead;
  auto it = normalized_index_.find(normalized);
  if (it == normalized_index_.end()) return {-1, 1};
  return {it->second, lead / constants_[it->second].value.begin()->second};
}

int CodeGen::constant_for(const Poly& p) {
  // c and -c share one constant: every constant made here has a positive leading coefficient.
  if (p.begin()->second.is_negative()) {
    Poly pn = p;
    for (auto& [m, c] : pn) c = -c;
    return intern(Node{Node::Op::neg, 0, -1, {constant_for(pn)}});
  }
  int k;
  if (auto it = constant_index_.find(p); it != constant_index_.end()) {
    k = it->second;
  } else {
    k = static_cast<int>(constants_.size());
    const auto [base, factor] = multiple_of(p);
    constants_.push_back({p, base, factor});
    constant_index_.emplace(p, k);
    if (base < 0) {
      Poly normalized = p;
      const numeric lead = p.begin()->second;
      for (auto& [m, c] : normalized) c = c / lead;
      normalized_index_.emplace(std::move(normalized), k);
    }
  }
  return intern(Node{Node::Op::constant, 0, k, {}});
}

int CodeGen::block_constant(const Poly& p) {
  const int k = static_cast<int>(constants_.size());
  if (p.empty()) {
    constants_.push_back({p, -1, 1});
    return k;
  }
  const auto [base, factor] = multiple_of(p);
  constants_.push_back({p, base, factor});
  if (base < 0) {
    // A new polynomial: later constants may scale this one.
    Poly normalized = p;
    const numeric lead = p.begin()->second;
    for (auto& [m, c] : normalized) c = c / lead;
    normalized_index_.emplace(std::move(normalized), k);
  }
  return k;
}

int CodeGen::n_scaled_constants() const {
  int count = 0;
  for (const auto& con : constants_) count += con.base >= 0 ? 1 : 0;
  return count;
}

int CodeGen::build(const Poly& p) {
  if (p.empty()) return number(0);
  const bool phase = constants_phase_;
  auto& memo = memo_[phase ? 1 : 0];  // constants and kernels never share a memo entry
  if (auto it = memo.find(p); it != memo.end()) return it->second;

  int result;
  if (p.size() == 1 && p.begin()->first.empty()) {
    result = number(p.begin()->second);
  } else {
    // Which variables occur, and how often (in how many monomials).
    std::map<int, int> count;
    bool only_parameters = true;
    for (const auto& [m, c] : p)
      for (const auto& [v, e] : m) {
        ++count[v];
        if (vars_[v].cls != VarClass::parameter) only_parameters = false;
      }
    if (only_parameters && !phase) {
      result = constant_for(p);
    } else if (std::all_of(p.begin(), p.end(), [](const auto& kv) { return kv.second.is_negative(); })) {
      Poly q = p;
      for (auto& [m, c] : q) c = -c;
      result = intern(Node{Node::Op::neg, 0, -1, {build(q)}});
    } else {
      // The Horner order policy: factor out the variable of the highest class present
      // (outer before elastic before parameter, VarClass order), among those the one that
      // occurs in the most monomials, ties to the lowest id (registration order). Outer
      // variables go first so that what remains at the leaves is in the parameters alone and
      // becomes one constant; the choice depends on the polynomial only, so the output is
      // reproducible.
      int best = -1, best_count = -1, best_rank = 99;
      for (const auto& [v, n] : count) {
        const int rank = static_cast<int>(vars_[v].cls);
        if (rank < best_rank || (rank == best_rank && n > best_count)) {
          best = v;
          best_count = n;
          best_rank = rank;
        }
      }
      Poly q, r;
      for (const auto& [m, c] : p) {
        auto pos = std::find_if(m.begin(), m.end(), [&](const auto& ve) { return ve.first == best; });
        if (pos == m.end()) {
          r.emplace(m, c);
          continue;
        }
        Monomial mm = m;
        auto mp = mm.begin() + (pos - m.begin());
        if (--mp->second == 0) mm.erase(mp);
        q.emplace(mm, c);
      }
      const int var = intern(Node{Node::Op::variable, 0, best, {}});
      const int qn = build(q);
      int left;
      if (q.size() == 1 && is_number_one(q.begin()->first, q.begin()->second)) {
        left = var;
      } else if (nodes_[qn].op == Node::Op::neg) {
        left = intern(Node{Node::Op::neg, 0, -1, {intern(Node{Node::Op::mul, 0, -1, {var, nodes_[qn].args[0]}})}});
      } else {
        left = intern(Node{Node::Op::mul, 0, -1, {var, qn}});
      }
      result = r.empty() ? left : intern(Node{Node::Op::add, 0, -1, {left, build(r)}});
    }
  }
  memo.emplace(p, result);
  return result;
}

std::string CPrinter::number(const numeric& v) const { return format_rational(v); }

std::string CPrinter::product_chunk(const std::string& y, int first_row, int padded_rows, int offset,
                                   const std::string& column_base, int n_columns) const {
  const int pairs = padded_rows / 2;
  std::string s = "  {\n    fk_pair ";
  for (int i = 0; i < pairs; ++i) s += (i ? ", s" : "s") + std::to_string(i) + " = {}";
  s += ";\n    const double* a = c + " + std::to_string(offset) + ";\n";
  s += "    for (int j = 0; j < " + std::to_string(n_columns) + "; ++j, a += " + std::to_string(padded_rows) + ") {\n";
  s += "      const fk_pair x = {" + column_base + "[j], " + column_base + "[j]};\n";
  for (int i = 0; i < pairs; ++i)
    s += "      s" + std::to_string(i) + " += fk_load(a + " + std::to_string(2 * i) + ") * x;\n";
  s += "    }\n";
  for (int i = 0; i < pairs; ++i)
    s += "    __builtin_memcpy(" + y + " + " + std::to_string(first_row + 2 * i) + ", &s" + std::to_string(i) +
         ", sizeof s" + std::to_string(i) + ");\n";
  return s + "  }\n";
}

std::string CPrinter::expression(const std::vector<Node>& nodes, const std::vector<Variable>& vars, int node,
                                 const std::vector<std::string>& names) const {
  if (!names[node].empty()) return names[node];
  const Node& n = nodes[node];
  auto wrapped = [&](int child) {
    const Node& c = nodes[child];
    const std::string s = expression(nodes, vars, child, names);
    const bool compound = names[child].empty() &&
                          (c.op == Node::Op::add || c.op == Node::Op::neg ||
                           (c.op == Node::Op::number && c.value.is_negative()));
    return compound ? "(" + s + ")" : s;
  };
  switch (n.op) {
    case Node::Op::number: return number(n.value);
    case Node::Op::variable: return variable(vars[n.id]);
    case Node::Op::constant: return constant(n.id);
    case Node::Op::neg: return "-" + wrapped(n.args[0]);
    case Node::Op::mul: {
      std::string s;
      for (std::size_t i = 0; i < n.args.size(); ++i) s += (i ? " * " : "") + wrapped(n.args[i]);
      return s;
    }
    case Node::Op::add: {
      // Flatten nested sums that are not temporaries into one signed list of terms.
      std::vector<std::pair<bool, int>> terms;  // (negated, node)
      std::function<void(int, bool)> flatten = [&](int id, bool negated) {
        const Node& m = nodes[id];
        if (names[id].empty() && m.op == Node::Op::add) {
          for (int a : m.args) flatten(a, negated);
        } else if (names[id].empty() && m.op == Node::Op::neg) {
          flatten(m.args[0], !negated);
        } else {
          terms.emplace_back(negated, id);
        }
      };
      flatten(node, false);
      std::string s;
      for (std::size_t i = 0; i < terms.size(); ++i) {
        const auto [neg, id] = terms[i];
        const Node& m = nodes[id];
        std::string t = expression(nodes, vars, id, names);
        if (names[id].empty() && m.op == Node::Op::number && m.value.is_negative()) t = "(" + t + ")";
        if (i == 0) s = neg ? "-" + t : t;
        else s += (neg ? " - " : " + ") + t;
      }
      return s;
    }
  }
  return "0.0";
}

namespace {
// "q[12]" -> ("q", 12); false for anything else.
bool array_element(const std::string& spelling, std::string* base, int* index) {
  const std::size_t open = spelling.find('['), close = spelling.size() - 1;
  if (open == std::string::npos || open == 0 || spelling[close] != ']' || close == open + 1) return false;
  for (std::size_t i = open + 1; i < close; ++i)
    if (!std::isdigit(static_cast<unsigned char>(spelling[i]))) return false;
  *base = spelling.substr(0, open);
  *index = std::stoi(spelling.substr(open + 1, close - open - 1));
  return true;
}

// The dot products of the outputs' terms: (output, s) -> linear variable x -> coefficient in the
// parameters, where a term is s * coefficient * x with x its last elastic variable.
using Dot = std::map<int, Poly>;
using DotMap = std::map<std::pair<std::size_t, Monomial>, Dot>;
DotMap collect_dots(const std::vector<KernelOutput>& outputs, const std::vector<Variable>& vars) {
  DotMap dots;
  for (std::size_t o = 0; o < outputs.size(); ++o)
    for (const auto& [m, c] : outputs[o].poly) {
      int x = -1;
      for (const auto& ve : m)
        if (vars[ve.first].cls == VarClass::elastic) x = ve.first;  // the last: ids ascend
      if (x < 0) continue;
      Monomial s, coefficient;
      for (const auto& [v, e] : m) {
        if (v == x) {
          if (e > 1) s.emplace_back(v, e - 1);
        } else {
          (vars[v].cls == VarClass::parameter ? coefficient : s).emplace_back(v, e);
        }
      }
      dots[{o, s}][x].emplace(coefficient, c);
    }
  return dots;
}

// A dot product of an output's terms, as one row (class cls) of a product matrix times factor.
struct Use {
  std::size_t output;
  const Monomial* s;
  const Dot* dot;
  int cls;
  numeric factor;
};

// Each use of a matrix row (y_var[cls] >= 0) leaves its terms and becomes s * factor * y_i.
void replace_uses(std::vector<KernelOutput>& outputs, const std::vector<Use>& uses,
                  const std::vector<int>& y_var) {
  for (const Use& use : uses) {
    const int yv = y_var[use.cls];
    if (yv < 0) continue;
    Poly& poly = outputs[use.output].poly;
    for (const auto& [x, coefficient] : *use.dot)
      for (const auto& [pm, c] : coefficient) {
        Monomial m = *use.s;
        m.insert(m.end(), pm.begin(), pm.end());
        m.emplace_back(x, 1);
        std::sort(m.begin(), m.end());
        for (std::size_t i = 1; i < m.size(); ++i)  // x may already be in s
          if (m[i].first == m[i - 1].first) {
            m[i - 1].second += m[i].second;
            m.erase(m.begin() + static_cast<std::ptrdiff_t>(i));
            break;
          }
        poly.erase(m);
      }
    Monomial m = *use.s;
    m.emplace_back(yv, 1);  // the y are the newest variables
    poly.emplace(std::move(m), use.factor);
  }
}

// Rows of one loop: 8 packed pairs keep the accumulators, the column and a loaded pair within
// the 16 SSE registers.
constexpr int kChunkRows = 16;
}  // namespace

std::string CodeGen::extract_products(std::vector<KernelOutput>& outputs, const LoopPolicy& loops,
                                      int& product) {
  const DotMap dots = collect_dots(outputs, vars_);
  // Distinct dot products up to a rational factor, keyed by their linear variables and their
  // coefficients normalized by the first one's leading number.
  using Key = std::pair<std::vector<int>, std::vector<Poly>>;
  std::map<Key, int> class_index;
  std::vector<const Key*> classes;
  std::vector<Use> uses;
  for (const auto& [where, dot] : dots) {
    Key key;
    const numeric lead = dot.begin()->second.begin()->second;
    for (const auto& [x, coefficient] : dot) {
      key.first.push_back(x);
      Poly normalized = coefficient;
      for (auto& [m, c] : normalized) c = c / lead;
      key.second.push_back(std::move(normalized));
    }
    auto [it, inserted] = class_index.emplace(std::move(key), static_cast<int>(classes.size()));
    if (inserted) classes.push_back(&it->first);
    uses.push_back({where.first, &where.second, &dot, it->second, lead});
  }
  // Dot products over the same linear variables are the rows of one matrix.
  std::map<std::vector<int>, std::vector<int>> matrices;  // columns -> classes (rows)
  for (std::size_t k = 0; k < classes.size(); ++k) matrices[classes[k]->first].push_back(static_cast<int>(k));

  std::string code;
  std::vector<int> y_var(classes.size(), -1);
  const int first_product = product;
  for (const auto& [columns, rows] : matrices) {
    const int n_rows = static_cast<int>(rows.size()), n_columns = static_cast<int>(columns.size());
    if (n_columns < 2 || n_rows * n_columns < loops.min_block_entries) continue;
    const std::string y = "y" + std::to_string(product++);
    for (int i = 0; i < n_rows; ++i) {
      y_var[rows[i]] = static_cast<int>(vars_.size());
      vars_.push_back({y + "[" + std::to_string(i) + "]", VarClass::outer, ""});
    }
    // The columns straight from q or u when they are consecutive entries of one of them.
    std::string base, column_base;
    int first = 0;
    bool consecutive = array_element(vars_[columns[0]].spelling, &base, &first);
    for (int j = 1; consecutive && j < n_columns; ++j) {
      std::string b;
      int index = 0;
      consecutive = array_element(vars_[columns[j]].spelling, &b, &index) && b == base && index == first + j;
    }
    std::string head = "  // " + y + " = (c[" + std::to_string(constants_.size()) + " ...]) * (";
    if (consecutive) {
      column_base = "x" + y.substr(1);
      head += base + "[" + std::to_string(first) + " .. " + std::to_string(first + n_columns - 1) + "])";
      code += head + ": " + std::to_string(n_rows) + " x " + std::to_string(n_columns) + "\n";
      code += "  const double* " + column_base + " = " + base + " + " + std::to_string(first) + ";\n";
    } else {
      column_base = "w" + y.substr(1);
      code += head + column_base + "): " + std::to_string(n_rows) + " x " + std::to_string(n_columns) + "\n";
      code += "  const double " + column_base + "[" + std::to_string(n_columns) + "] = {";
      for (int j = 0; j < n_columns; ++j) code += (j ? ", " : "") + vars_[columns[j]].spelling;
      code += "};\n";
    }
    code += "  double " + y + "[" + std::to_string(n_rows + n_rows % 2) + "];\n";
    for (int r0 = 0; r0 < n_rows; r0 += kChunkRows) {
      const int chunk = std::min(kChunkRows, n_rows - r0), padded = chunk + chunk % 2;
      const int offset = static_cast<int>(constants_.size());
      for (int j = 0; j < n_columns; ++j)
        for (int i = 0; i < padded; ++i) block_constant(i < chunk ? classes[rows[r0 + i]]->second[j] : Poly{});
      code += printer_.product_chunk(y, r0, padded, offset, column_base, n_columns);
      flops_ += 2 * padded * n_columns;
    }
  }
  if (product == first_product) return code;
  replace_uses(outputs, uses, y_var);
  return code;
}

std::string CodeGen::emit(const std::vector<KernelOutput>& given, const LoopPolicy& loops) {
  std::vector<KernelOutput> outputs = given;
  flops_ = 0;
  std::string products;
  if (loops.min_block_entries > 0 && !constants_phase_) {
    // Part by part (KernelOutput::part), in order of first appearance.
    std::vector<int> parts;
    for (const auto& o : outputs)
      if (std::find(parts.begin(), parts.end(), o.part) == parts.end()) parts.push_back(o.part);
    int product = 0;
    for (int part : parts) {
      std::vector<KernelOutput> group;
      for (const auto& o : outputs)
        if (o.part == part) group.push_back(o);
      products += extract_products(group, loops, product);
      std::size_t g = 0;
      for (auto& o : outputs)
        if (o.part == part) o.poly = std::move(group[g++].poly);
    }
    if (product > 0)
      products =
          "  typedef double fk_pair __attribute__((vector_size(16)));  // a packed pair, SSE2\n"
          "  const auto fk_load = [](const double* p) {\n"
          "    fk_pair v;\n"
          "    __builtin_memcpy(&v, p, sizeof v);\n"
          "    return v;\n"
          "  };\n" +
          products;
  }

  std::vector<std::pair<std::string, int>> roots;
  for (const auto& o : outputs)
    if (!o.poly.empty()) roots.emplace_back(o.array + "[" + std::to_string(o.index) + "]", build(o.poly));

  // Reference counts within this kernel: a node used twice or more becomes a temporary.
  std::vector<int> refs(nodes_.size(), 0);
  std::vector<char> seen(nodes_.size(), 0);
  std::function<void(int)> count = [&](int id) {
    if (seen[id]) return;
    seen[id] = 1;
    for (int a : nodes_[id].args) {
      ++refs[a];
      count(a);
    }
  };
  for (const auto& [s, r] : roots) {
    ++refs[r];
    count(r);
  }

  std::vector<std::string> temps(nodes_.size());
  std::ostringstream body;
  std::set<int> used_vars;
  int next_temp = 0;
  last_flops_ = flops_;
  std::vector<char> done(nodes_.size(), 0);
  std::function<void(int)> prepare = [&](int id) {
    if (done[id]) return;
    done[id] = 1;
    const Node& n = nodes_[id];
    for (int a : n.args) prepare(a);
    if (n.op == Node::Op::variable) used_vars.insert(n.id);
    if (n.op == Node::Op::add || n.op == Node::Op::mul) last_flops_ += static_cast<int>(n.args.size()) - 1;
    const bool compound = n.op == Node::Op::add || n.op == Node::Op::mul || n.op == Node::Op::neg;
    if (compound && refs[id] >= 2) {
      const std::string name = printer_.temporary(next_temp++);
      body << printer_.definition(name, printer_.expression(nodes_, vars_, id, temps));
      temps[id] = name;
    }
  };
  for (const auto& [spelling, r] : roots) {
    prepare(r);
    body << printer_.assignment(spelling, printer_.expression(nodes_, vars_, r, temps));
  }
  std::string pre;
  for (int v : used_vars)
    if (!vars_[v].preamble.empty()) pre += "  " + vars_[v].preamble + "\n";
  return pre + products + body.str();
}

std::string CodeGen::emit_constants() {
  constants_phase_ = true;
  // The evaluated constants in one scope (they share temporaries), the zeros that pad the loops'
  // matrices, then each multiple as its factor times its base.
  std::vector<KernelOutput> evaluated;
  for (std::size_t k = 0; k < constants_.size(); ++k)
    if (constants_[k].base < 0 && !constants_[k].value.empty())
      evaluated.push_back({"c", static_cast<int>(k), constants_[k].value});
  std::string body = emit(evaluated);
  std::vector<int> multiples;
  for (std::size_t k = 0; k < constants_.size(); ++k) {
    const Constant& con = constants_[k];
    if (con.base >= 0) multiples.push_back(static_cast<int>(k));
    else if (con.value.empty()) body += printer_.assignment(printer_.constant(static_cast<int>(k)), printer_.number(0));
  }
  // Many multiples (the loops' matrices repeat constants of the straight-line code) go through a
  // table: thousands of c[k] = f * c[base] statements, loads after stores to the same array, took
  // GCC's alias analysis most of a 10x20 set's compile time.
  constexpr std::size_t kTableMultiples = 64;
  if (multiples.size() >= kTableMultiples) {
    std::string pairs, factors;
    for (std::size_t i = 0; i < multiples.size(); ++i) {
      const Constant& con = constants_[multiples[i]];
      pairs += (i == 0 ? "" : i % 8 == 0 ? ",\n      " : ", ") +
               ("{" + std::to_string(multiples[i]) + ", " + std::to_string(con.base) + "}");
      factors += (i == 0 ? "" : i % 8 == 0 ? ",\n      " : ", ") + printer_.number(con.factor);
      if (con.factor != 1 && con.factor != -1) ++last_flops_;
    }
    const std::string count = std::to_string(multiples.size());
    body += "  // c[k] = f * c[base]: the constants that are a rational multiple of an evaluated one\n";
    body += "  static const int fk_multiple_of[" + count + "][2] = {" + pairs + "};\n";
    body += "  static const double fk_multiple_factor[" + count + "] = {" + factors + "};\n";
    body += "  for (int i = 0; i < " + count +
            "; ++i) c[fk_multiple_of[i][0]] = fk_multiple_factor[i] * c[fk_multiple_of[i][1]];\n";
    return body;
  }
  for (int k : multiples) {
    const Constant& con = constants_[k];
    std::string value = printer_.constant(con.base);
    if (con.factor == -1) {
      value = "-" + value;
    } else if (con.factor != 1) {
      value = printer_.number(con.factor) + " * " + value;
      ++last_flops_;
    }
    body += printer_.assignment(printer_.constant(k), value);
  }
  return body;
}

}  // namespace flexkane::gen
