#include "flexkane/generator/codegen.hpp"

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

#include "flexkane/generator/errors.hpp"
#include "terms.hpp"

namespace flexkane::gen {

using namespace GiNaC;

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

bool CodeGen::Node::operator<(const Node& o) const {
  if (op != o.op) return op < o.op;
  if (op == Op::number) {
    const int c = value.compare(o.value);
    if (c != 0) return c < 0;
  }
  if (id != o.id) return id < o.id;
  return args < o.args;
}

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

int CodeGen::constant_for(const Poly& p) {
  // Normalize the sign so that c and -c share one constant.
  const bool negative = p.begin()->second.is_negative();
  Poly pn = p;
  if (negative)
    for (auto& [m, c] : pn) c = -c;
  auto it = constant_index_.find(pn);
  int k;
  if (it == constant_index_.end()) {
    k = static_cast<int>(constants_.size());
    constants_.push_back(pn);
    constant_index_.emplace(pn, k);
  } else {
    k = it->second;
  }
  const int node = intern(Node{Node::Op::constant, 0, k, {}});
  return negative ? intern(Node{Node::Op::neg, 0, -1, {node}}) : node;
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
      // Horner step on the most frequent variable of the highest class present; ties go to
      // the lowest id. Depends on the polynomial only, so the output is reproducible.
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

std::string CodeGen::print(int node, const std::vector<std::string>& temps) const {
  if (!temps[node].empty()) return temps[node];
  const Node& n = nodes_[node];
  auto wrapped = [&](int child) {
    const Node& c = nodes_[child];
    const std::string s = print(child, temps);
    const bool compound = temps[child].empty() &&
                          (c.op == Node::Op::add || c.op == Node::Op::neg ||
                           (c.op == Node::Op::number && c.value.is_negative()));
    return compound ? "(" + s + ")" : s;
  };
  switch (n.op) {
    case Node::Op::number: return format_rational(n.value);
    case Node::Op::variable: return vars_[n.id].spelling;
    case Node::Op::constant: return "c[" + std::to_string(n.id) + "]";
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
        const Node& m = nodes_[id];
        if (temps[id].empty() && m.op == Node::Op::add) {
          for (int a : m.args) flatten(a, negated);
        } else if (temps[id].empty() && m.op == Node::Op::neg) {
          flatten(m.args[0], !negated);
        } else {
          terms.emplace_back(negated, id);
        }
      };
      flatten(node, false);
      std::string s;
      for (std::size_t i = 0; i < terms.size(); ++i) {
        const auto [neg, id] = terms[i];
        const Node& m = nodes_[id];
        std::string t = print(id, temps);
        if (temps[id].empty() && m.op == Node::Op::number && m.value.is_negative()) t = "(" + t + ")";
        if (i == 0) s = neg ? "-" + t : t;
        else s += (neg ? " - " : " + ") + t;
      }
      return s;
    }
  }
  return "0.0";
}

std::string CodeGen::emit(const std::vector<std::pair<std::string, Poly>>& outputs) {
  std::vector<std::pair<std::string, int>> roots;
  for (const auto& [spelling, poly] : outputs)
    if (!poly.empty()) roots.emplace_back(spelling, build(poly));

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
      const std::string name = "t" + std::to_string(next_temp++);
      body << "  const double " << name << " = " << print(id, temps) << ";\n";
      temps[id] = name;
    }
  };
  for (const auto& [spelling, r] : roots) {
    prepare(r);
    body << "  " << spelling << " = " << print(r, temps) << ";\n";
  }
  std::string pre;
  for (int v : used_vars)
    if (!vars_[v].preamble.empty()) pre += "  " + vars_[v].preamble + "\n";
  return pre + body.str();
}

std::string CodeGen::emit_constants() {
  constants_phase_ = true;
  std::vector<std::pair<std::string, Poly>> outs;
  for (std::size_t k = 0; k < constants_.size(); ++k) outs.emplace_back("c[" + std::to_string(k) + "]", constants_[k]);
  return emit(outs);
}

}  // namespace flexkane::gen
