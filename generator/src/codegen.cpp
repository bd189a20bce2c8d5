#include "flexkane/generator/codegen.hpp"

#include <algorithm>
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

std::string CPrinter::block(const std::string& array, int first_row, int rows, int padded_rows, int offset, int id,
                            const std::vector<std::string>& columns, bool assign) const {
  const std::string b = std::to_string(id), cols = std::to_string(columns.size()), pr = std::to_string(padded_rows);
  std::string s = "  // " + array + "[" + std::to_string(first_row) + " .. " + std::to_string(first_row + rows - 1) +
                  "] " + (assign ? "=" : "+=") + " (c[" + std::to_string(offset) + " ...], " + pr + " x " + cols +
                  ") * w" + b + "\n";
  s += "  const double w" + b + "[" + cols + "] = {";
  for (std::size_t j = 0; j < columns.size(); ++j) s += (j ? ", " : "") + columns[j];
  s += "};\n";
  s += "  double acc" + b + "[" + pr + "] = {};\n";
  s += "  for (int j = 0; j < " + cols + "; ++j)\n";
  s += "    for (int i = 0; i < " + pr + "; ++i) acc" + b + "[i] += c[" + std::to_string(offset) + " + i + " + pr +
       " * j] * w" + b + "[j];\n";
  s += "  for (int i = 0; i < " + std::to_string(rows) + "; ++i) " + array + "[" + std::to_string(first_row) + " + i] " +
       (assign ? "=" : "+=") + " acc" + b + "[i];\n";
  return s;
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

std::vector<CodeGen::Block> CodeGen::find_blocks(std::vector<KernelOutput>& outputs, const LoopPolicy& loops) {
  std::vector<Block> blocks;
  if (loops.min_block_entries <= 0 || constants_phase_) return blocks;
  // Per array: which outputs each monomial (the part in the kernels' variables) occurs in.
  std::map<std::string, std::map<Monomial, std::map<int, Poly>>> terms;  // array -> w -> index -> coefficient
  std::map<std::pair<std::string, int>, std::size_t> position;             // (array, index) -> outputs[i]
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    position[{outputs[i].array, outputs[i].index}] = i;
    for (const auto& [m, c] : outputs[i].poly) {
      Monomial w, coefficient;
      for (const auto& ve : m) (vars_[ve.first].cls == VarClass::parameter ? coefficient : w).push_back(ve);
      terms[outputs[i].array][w][outputs[i].index].emplace(coefficient, c);
    }
  }
  for (const auto& [array, by_w] : terms) {
    // Monomials with the same set of outputs form one group; each run of consecutive outputs
    // in that set is a block candidate.
    std::map<std::vector<int>, std::vector<Monomial>> groups;
    for (const auto& [w, by_index] : by_w) {
      std::vector<int> rows;
      for (const auto& [index, coefficient] : by_index) rows.push_back(index);
      groups[rows].push_back(w);
    }
    for (const auto& [rows, columns] : groups) {
      std::size_t start = 0;
      while (start < rows.size()) {
        std::size_t end = start + 1;
        while (end < rows.size() && rows[end] == rows[end - 1] + 1) ++end;
        const int run = static_cast<int>(end - start);
        if (run * static_cast<int>(columns.size()) >= loops.min_block_entries) {
          Block b;
          b.array = array;
          b.first_row = rows[start];
          b.rows = run;
          b.padded_rows = run + (run % 2);  // even: the vectorized loop needs no remainder
          b.columns = columns;
          b.offset = static_cast<int>(constants_.size());
          for (const Monomial& w : columns) {
            const auto& by_index = by_w.at(w);
            for (int i = 0; i < b.padded_rows; ++i) {
              const int index = b.first_row + i;
              if (i >= run) {
                block_constant(Poly{});
                continue;
              }
              block_constant(by_index.at(index));
              // The term leaves the straight-line part of its output.
              Poly& poly = outputs[position.at({array, index})].poly;
              for (const auto& [pm, c] : by_index.at(index)) {
                Monomial m = w;
                m.insert(m.end(), pm.begin(), pm.end());
                std::sort(m.begin(), m.end());
                poly.erase(m);
              }
            }
          }
          blocks.push_back(std::move(b));
        }
        start = end;
      }
    }
  }
  return blocks;
}

std::string CodeGen::emit(const std::vector<KernelOutput>& given, const LoopPolicy& loops) {
  std::vector<KernelOutput> outputs = given;
  const std::vector<Block> blocks = find_blocks(outputs, loops);
  // Outputs a block writes first (nothing straight-line before it) take '=' from it.
  std::set<std::pair<std::string, int>> written;
  for (const auto& o : outputs)
    if (!o.poly.empty()) written.insert({o.array, o.index});
  std::vector<char> block_assigns(blocks.size(), 0);
  std::set<std::pair<std::string, int>> zeroed;  // written as 0.0 before a block adds to them
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    bool fresh = true;
    for (int i = 0; i < blocks[b].rows; ++i) fresh = fresh && !written.count({blocks[b].array, blocks[b].first_row + i});
    block_assigns[b] = fresh;
    for (int i = 0; i < blocks[b].rows; ++i) {
      const std::pair<std::string, int> key{blocks[b].array, blocks[b].first_row + i};
      if (!fresh && !written.count(key)) zeroed.insert(key);
      written.insert(key);
    }
  }

  std::vector<std::pair<std::string, int>> roots;  // straight-line assignments
  for (const auto& o : outputs) {
    const std::string spelling = o.array + "[" + std::to_string(o.index) + "]";
    if (!o.poly.empty()) roots.emplace_back(spelling, build(o.poly));
    else if (zeroed.count({o.array, o.index})) roots.emplace_back(spelling, number(0));
  }
  std::vector<std::vector<int>> columns(blocks.size());  // the w_j of each block, as nodes
  for (std::size_t b = 0; b < blocks.size(); ++b)
    for (const Monomial& w : blocks[b].columns) columns[b].push_back(build(Poly{{w, 1}}));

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
  for (const auto& cols : columns)
    for (int r : cols) {
      ++refs[r];
      count(r);
    }

  std::vector<std::string> temps(nodes_.size());
  std::ostringstream body;
  std::set<int> used_vars;
  int next_temp = 0;
  last_flops_ = 0;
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
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const Block& B = blocks[b];
    for (int r : columns[b]) prepare(r);
    body << printer_.block(B.array, B.first_row, B.rows, B.padded_rows, B.offset, static_cast<int>(b),
                           [&] {
                             std::vector<std::string> w;
                             for (int r : columns[b]) w.push_back(printer_.expression(nodes_, vars_, r, temps));
                             return w;
                           }(),
                           block_assigns[b] != 0);
    last_flops_ += 2 * B.rows * static_cast<int>(B.columns.size());
  }
  std::string pre;
  for (int v : used_vars)
    if (!vars_[v].preamble.empty()) pre += "  " + vars_[v].preamble + "\n";
  return pre + body.str();
}

std::string CodeGen::emit_constants() {
  constants_phase_ = true;
  // The evaluated constants in one scope (they share temporaries), then each multiple as its
  // factor times its base, and the zeros that pad loop blocks.
  std::vector<KernelOutput> evaluated;
  for (std::size_t k = 0; k < constants_.size(); ++k)
    if (constants_[k].base < 0 && !constants_[k].value.empty())
      evaluated.push_back({"c", static_cast<int>(k), constants_[k].value});
  std::string body = emit(evaluated);
  for (std::size_t k = 0; k < constants_.size(); ++k) {
    const Constant& con = constants_[k];
    const std::string target = printer_.constant(static_cast<int>(k));
    if (con.base < 0) {
      if (con.value.empty()) body += printer_.assignment(target, printer_.number(0));
      continue;
    }
    std::string value = printer_.constant(con.base);
    if (con.factor == -1) {
      value = "-" + value;
    } else if (con.factor != 1) {
      value = printer_.number(con.factor) + " * " + value;
      ++last_flops_;
    }
    body += printer_.assignment(target, value);
  }
  return body;
}

}  // namespace flexkane::gen
