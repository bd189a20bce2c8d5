#include "flexkane/generator/field_modal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "flexkane/generator/codegen.hpp"
#include "flexkane/generator/errors.hpp"

namespace flexkane::gen {

using namespace GiNaC;

namespace {

using Key = std::vector<int>;  // a multiset of factor or variable ids, ascending

// One term of a field value's mode sum: coefficient, pointwise factors, state variables.
struct Choice {
  double coefficient;
  Key point, state;
};

void insert_sorted(Key& k, int id) { k.insert(std::upper_bound(k.begin(), k.end(), id), id); }

// Splits densities into (state monomial, pointwise product) terms.
class Expander {
 public:
  explicit Expander(const FieldDerivation& d) {
    const int n = d.n(), m = d.spec().n_stretch, nb = d.spec().n_bending;
    const PointSymbols& P = d.node;
    const int pairs_at = 2 + 3 * m + 3 * nb;
    point_[P.x] = 0;
    for (int der = 0; der < 3; ++der) {
      for (int i = 0; i < m; ++i) point_[P.phi1[der][i]] = 2 + der * m + i;
      for (int k = 0; k < nb; ++k) point_[P.phi2[der][k]] = 2 + 3 * m + der * nb + k;
    }
    point_[d.rho] = -1;
    point_[d.EA] = -2;
    point_[d.EI] = -3;
    for (int i = 0; i < m; ++i) {
      state_[d.q1[i]] = i;
      state_[d.q1d[i]] = n + i;
    }
    for (int k = 0; k < nb; ++k) {
      state_[d.q2[k]] = m + k;
      state_[d.q2d[k]] = n + m + k;
    }
    state_[d.v1] = 2 * n - 3;
    state_[d.v2] = 2 * n - 2;
    state_[d.w3] = 2 * n - 1;
    // I_jk = int_0^x phi2_j' phi2_k' (j <= k packed by k, then j, as in the table's rows).
    auto I = [&](int j, int k) {
      return j <= k ? pairs_at + k * (k + 1) / 2 + j : pairs_at + j * (j + 1) / 2 + k;
    };
    auto sum = [&](const std::vector<std::vector<symbol>>& phi, int der, int count, int var0) {
      std::vector<Choice> c;
      for (int i = 0; i < count; ++i) c.push_back({1.0, {point_.at(phi[der][i])}, {var0 + i}});
      return c;
    };
    field_[P.s] = sum(P.phi1, 0, m, 0);
    field_[P.s1] = sum(P.phi1, 1, m, 0);
    field_[P.s2] = sum(P.phi1, 2, m, 0);
    field_[P.sd] = sum(P.phi1, 0, m, n);
    field_[P.u2] = sum(P.phi2, 0, nb, m);
    field_[P.w] = sum(P.phi2, 1, nb, m);
    field_[P.w2] = sum(P.phi2, 2, nb, m);
    field_[P.u2d] = sum(P.phi2, 0, nb, n + m);
    field_[P.wd] = sum(P.phi2, 1, nb, n + m);
    std::vector<Choice> F, Fd, G;
    for (int k = 0; k < nb; ++k) {
      std::vector<Choice> Fk;
      for (int j = 0; j < nb; ++j) {
        Fk.push_back({1.0, {I(j, k)}, {m + j}});
        F.push_back({0.5, {I(j, k)}, {std::min(m + j, m + k), std::max(m + j, m + k)}});
        Fd.push_back({1.0, {I(j, k)}, {m + j, n + m + k}});
        G.push_back({1.0, {I(j, k)}, {n + std::min(m + j, m + k), n + std::max(m + j, m + k)}});
      }
      field_[P.Fk[k]] = Fk;
    }
    field_[P.F] = F;
    field_[P.Fd] = Fd;
    field_[P.G] = G;
  }

  // Adds the density's terms into `out`: state monomial -> pointwise product -> coefficient.
  void expand(const ex& density, std::map<Key, std::map<Key, double>>& out) const {
    const ex e = density.expand();
    if (e.is_zero()) return;
    if (is_a<add>(e))
      for (const ex& t : e) expand_term(t, out);
    else
      expand_term(e, out);
  }

 private:
  void expand_term(const ex& term, std::map<Key, std::map<Key, double>>& out) const {
    double coefficient = 1;
    Key point, state;
    std::vector<const std::vector<Choice>*> sums;
    auto factor = [&](const ex& f) {
      ex base = f;
      int power = 1;
      if (is_a<GiNaC::power>(f)) {
        base = f.op(0);
        const ex exponent = f.op(1);
        if (!is_a<numeric>(exponent) || !ex_to<numeric>(exponent).is_pos_integer())
          throw StructureError("modal form", "a density holds a non-polynomial factor");
        power = ex_to<numeric>(exponent).to_int();
      }
      if (is_a<numeric>(base)) {
        coefficient *= std::pow(ex_to<numeric>(base).to_double(), power);
        return;
      }
      if (!is_a<symbol>(base)) throw StructureError("modal form", "a density holds a non-polynomial factor");
      for (int i = 0; i < power; ++i) {
        if (auto it = point_.find(base); it != point_.end())
          insert_sorted(point, it->second);
        else if (auto js = state_.find(base); js != state_.end())
          insert_sorted(state, js->second);
        else if (auto ks = field_.find(base); ks != field_.end())
          sums.push_back(&ks->second);
        else
          throw StructureError("modal form", "a density holds the symbol " + ex_to<symbol>(base).get_name() +
                                                 ", which is no field value, mode factor or state variable");
      }
    };
    if (is_a<mul>(term))
      for (const ex& f : term) factor(f);
    else
      factor(term);
    // Multiply out the mode sums.
    std::function<void(std::size_t, double, Key&, Key&)> product = [&](std::size_t i, double a, Key& pt,
                                                                       Key& st) {
      if (i == sums.size()) {
        out[st][pt] += a;
        return;
      }
      for (const Choice& c : *sums[i]) {
        Key p2 = pt, s2 = st;
        for (int id : c.point) insert_sorted(p2, id);
        for (int id : c.state) insert_sorted(s2, id);
        product(i + 1, a * c.coefficient, p2, s2);
      }
    };
    product(0, coefficient, point, state);
  }

  std::map<ex, int, ex_is_less> point_, state_;
  std::map<ex, std::vector<Choice>, ex_is_less> field_;
};

// A constant array's initializer, wrapped.
template <class T, class Print>
std::string array_text(const std::string& decl, const std::vector<T>& v, Print print) {
  std::string s = decl + " = {";
  if (v.empty()) s += "0";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % 16 == 0) s += "\n    ";
    s += print(v[i]) + ",";
  }
  return s + "\n};\n";
}

std::string variable(int id, int n) {
  return id < n ? "q[" + std::to_string(id) + "]" : "u[" + std::to_string(id - n) + "]";
}

// The monomials a kernel's terms use, and their prefixes (each built from its prefix by one
// multiply), declared in order of degree; returns the spelling of each used monomial.
std::map<int, std::string> declare_monomials(const ModalForm& form, const ModalForm::Terms& terms, int n,
                                             std::string& code, std::size_t& count) {
  std::set<int> used;
  for (const auto& row : terms)
    for (const auto& [mono, coef] : row) used.insert(mono);
  std::map<std::pair<std::size_t, Key>, int> needed;  // (degree, key) ordered; value: used index or -1
  for (int mono : used) {
    Key k = form.monomials[static_cast<std::size_t>(mono)];
    needed[{k.size(), k}] = mono;
    while (k.size() > 2) {
      k.pop_back();
      needed.emplace(std::make_pair(k.size(), k), -1);
    }
  }
  std::map<Key, std::string> name;
  std::map<int, std::string> spelling;
  for (const auto& [dk, mono] : needed) {
    const Key& k = dk.second;
    std::string s;
    if (k.empty())
      s = "";
    else if (k.size() == 1)
      s = variable(k[0], n);
    else {
      s = "m" + std::to_string(name.size());
      const Key prefix(k.begin(), k.end() - 1);
      const std::string p = prefix.size() == 1 ? variable(prefix[0], n) : name.at(prefix);
      code += "  const double " + s + " = " + p + " * " + variable(k.back(), n) + ";\n";
      name[k] = s;
      ++count;
    }
    if (mono >= 0) spelling[mono] = s;
  }
  return spelling;
}

// The tabulated evaluation: every monomial a kernel's terms use and its prefixes, 1 first, each
// as (parent, variable) so that value = value[parent] * variable; and each used monomial's slot.
struct MonomialTable {
  std::vector<int> parent, variable;
  std::map<int, int> slot;
};
MonomialTable monomial_table(const ModalForm& form, const ModalForm::Terms& terms) {
  std::set<int> used;
  for (const auto& row : terms)
    for (const auto& [mono, coef] : row) used.insert(mono);
  std::map<std::pair<std::size_t, Key>, int> needed;  // (degree, key) ordered; value: used index or -1
  needed[{0, Key{}}] = -1;
  for (int mono : used) {
    Key k = form.monomials[static_cast<std::size_t>(mono)];
    needed[{k.size(), k}] = mono;
    while (k.size() > 1) {
      k.pop_back();
      needed.emplace(std::make_pair(k.size(), k), -1);
    }
  }
  MonomialTable table;
  std::map<Key, int> index;
  for (const auto& [dk, mono] : needed) {
    const Key& k = dk.second;
    const int at = static_cast<int>(table.parent.size());
    if (k.empty()) {
      table.parent.push_back(0);
      table.variable.push_back(0);
    } else {
      table.parent.push_back(index.at(Key(k.begin(), k.end() - 1)));
      table.variable.push_back(k.back());
    }
    index[k] = at;
    if (mono >= 0) table.slot[mono] = at;
  }
  return table;
}

// A kernel's polynomials as tables and one loop: monomials, then each output's dot product.
// `stores` spell each output's assignment; `speed` is u[i] (the forcing) or 0.0 (M(q) has no u).
std::string tabulated_text(const std::string& tag, const ModalForm::Terms& terms, const ModalForm& form,
                           const std::vector<std::string>& stores, const std::string& speed,
                           std::string& tables, std::size_t& count) {
  const MonomialTable mt = monomial_table(form, terms);
  count = mt.parent.size() - 1;
  std::vector<int> start{0}, mono, coef;
  for (const auto& row : terms) {
    for (const auto& [mi, ci] : row) {
      mono.push_back(mt.slot.at(mi));
      coef.push_back(ci);
    }
    start.push_back(static_cast<int>(mono.size()));
  }
  auto int_text = [](int v) { return std::to_string(v); };
  const std::string N = std::to_string(mt.parent.size()), R = std::to_string(terms.size());
  const std::string T = std::to_string(std::max<std::size_t>(1, mono.size()));
  tables += "// " + tag +
            ": monomial i = monomial[parent i] * variable i (x: q, then u); then per output its terms.\n";
  tables += array_text("const int k" + tag + "Parent[" + N + "]", mt.parent, int_text);
  tables += array_text("const int k" + tag + "Variable[" + N + "]", mt.variable, int_text);
  tables += array_text("const int k" + tag + "Start[" + R + " + 1]", start, int_text);
  tables += array_text("const int k" + tag + "Monomial[" + T + "]", mono, int_text);
  tables += array_text("const int k" + tag + "Coefficient[" + T + "]", coef, int_text);
  std::string s;
  s += "  const double* k = c + kCoefficientTable;\n";
  // On the stack even when large (10x20: 0.7 MB, within a thread's default 8 MB): a thread_local
  // table costs a TLS lookup per access in a dlopen'ed set (docs/field_models.md, "Quadrature
  // or modal integrals", has the measurement).
  s += "  double mono[" + N + "];\n";
  s += "  double x[2 * kN];  // q, then u: the variables' ids\n";
  s += "  for (int i = 0; i < kN; ++i) {\n    x[i] = q[i];\n    x[kN + i] = " + speed + ";\n  }\n";
  s += "  mono[0] = 1.0;\n";
  s += "  for (int i = 1; i < " + N + "; ++i) mono[i] = mono[k" + tag + "Parent[i]] * x[k" + tag +
       "Variable[i]];\n";
  s += "  double out[" + R + "];\n";
  s += "  for (int e = 0; e < " + R + "; ++e) {\n";
  s += "    double a = 0;\n";
  s += "    for (int t = k" + tag + "Start[e]; t < k" + tag + "Start[e + 1]; ++t)\n      a += k[k" + tag +
       "Coefficient[t]] * mono[k" + tag + "Monomial[t]];\n";
  s += "    out[e] = a;\n  }\n";
  for (std::size_t e = 0; e < stores.size(); ++e)
    if (!stores[e].empty()) s += stores[e] + std::to_string(e) + "];\n";
  return s;
}

// a = sum of k[coefficient] * monomial, a few terms per line.
std::string dot_text(const std::vector<std::pair<int, int>>& row,
                     const std::map<int, std::string>& spelling) {
  std::string s = "    double a = ";
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i > 0 && i % 6 == 0)
      s += ";\n    a += ";
    else if (i > 0)
      s += " + ";
    const std::string& mono = spelling.at(row[i].first);
    s += "k[" + std::to_string(row[i].second) + "]" + (mono.empty() ? "" : " * " + mono);
  }
  return s + ";\n";
}

}  // namespace

std::size_t ModalForm::mass_terms() const {
  std::size_t t = 0;
  for (const auto& r : mass) t += r.size();
  return t;
}
std::size_t ModalForm::forcing_terms() const {
  std::size_t t = 0;
  for (const auto& r : forcing) t += r.size();
  return t;
}

ModalForm modal_form(const FieldDerivation& d, const std::vector<ex>& mass_densities,
                     const std::vector<ex>& forcing_densities) {
  if (d.spec().foreshortening != Foreshortening::quadratic || d.spec().strain != StrainMeasure::degree4)
    throw SpecError("modal integrals: the consistent model's quadratic law and degree-4 energy only");
  const Expander expander(d);
  ModalForm form;
  std::map<Key, int> integral_index, monomial_index;
  std::map<std::vector<std::pair<int, double>>, int> coefficient_index;
  monomial_index[{}] = 0;
  form.monomials.push_back({});
  auto build = [&](const std::vector<ex>& densities, ModalForm::Terms& terms) {
    for (const ex& density : densities) {
      std::map<Key, std::map<Key, double>> acc;
      expander.expand(density, acc);
      std::vector<std::pair<int, int>> row;
      for (const auto& [state, products] : acc) {
        std::vector<std::pair<int, double>> combination;
        for (const auto& [product, a] : products) {
          if (a == 0) continue;  // cancelled (the coefficients are dyadic: exact in double)
          const auto [it, fresh] = integral_index.emplace(product, static_cast<int>(form.integrals.size()));
          if (fresh) form.integrals.push_back(product);
          combination.emplace_back(it->second, a);
        }
        if (combination.empty()) continue;
        const auto [ci, cfresh] =
            coefficient_index.emplace(combination, static_cast<int>(form.coefficients.size()));
        if (cfresh) form.coefficients.push_back(combination);
        const auto [mi, mfresh] = monomial_index.emplace(state, static_cast<int>(form.monomials.size()));
        if (mfresh) form.monomials.push_back(state);
        row.emplace_back(mi->second, ci->second);
      }
      terms.push_back(std::move(row));
    }
  };
  build(mass_densities, form.mass);
  build(forcing_densities, form.forcing);
  return form;
}

namespace {
// The modal form's tables: the factor offsets of each integral J_b, and each coefficient C_a's
// terms (integral, weight).
std::string modal_tables(const ModalForm& form) {
  std::vector<int> istart{0}, ifactor, cstart{0}, cintegral;
  std::vector<double> cweight;
  for (const auto& f : form.integrals) {
    ifactor.insert(ifactor.end(), f.begin(), f.end());
    istart.push_back(static_cast<int>(ifactor.size()));
  }
  for (const auto& c : form.coefficients) {
    for (const auto& [b, w] : c) {
      cintegral.push_back(b);
      cweight.push_back(w);
    }
    cstart.push_back(static_cast<int>(cintegral.size()));
  }
  auto int_text = [](int v) { return std::to_string(v); };
  return "// J_b's factors: offsets into an outer node's row, or -1 - i for the property p[i].\n" +
         array_text("const int kIntegralStart[kModalIntegrals + 1]", istart, int_text) +
         array_text(
             "const int kIntegralFactor[" + std::to_string(std::max<std::size_t>(1, ifactor.size())) + "]",
             ifactor, int_text) +
         array_text("const int kCoefficientStart[kModalCoefficients + 1]", cstart, int_text) +
         array_text("const int kCoefficientIntegral[" +
                        std::to_string(std::max<std::size_t>(1, cintegral.size())) + "]",
                    cintegral, int_text) +
         array_text("const double kCoefficientWeight[" +
                        std::to_string(std::max<std::size_t>(1, cweight.size())) + "]",
                    cweight, exact_double);
}

}  // namespace

ModalCode emit_modal_form(const ModalForm& form, int n, const std::vector<std::pair<int, int>>& mass_store,
                          bool tabulated) {
  ModalCode code;
  const std::size_t J = form.integrals.size(), C = form.coefficients.size();
  code.n_constants = static_cast<int>(J + C);
  std::ostringstream layout;
  layout << "// The modal form (issue 11's measurement): the modal integrals J_b = int P_b dx, then the\n"
         << "// coefficients C_a = sum w J_b of the polynomials M(q) = sum C m(q), f = sum C m(q, u).\n"
         << "constexpr int kModalTable = kForceLength + 1;\n"
         << "constexpr int kModalIntegrals = " << J << ";\n"
         << "constexpr int kModalCoefficients = " << C << ";\n"
         << "constexpr int kCoefficientTable = kModalTable + kModalIntegrals;\n";
  code.layout = layout.str();
  code.extent = " + kModalIntegrals + kModalCoefficients";

  code.tables = modal_tables(form);
  code.constants =
      "  // The modal integrals by the outer rule, once per parameter set; the coefficients from them.\n"
      "  for (int b = 0; b < kModalIntegrals; ++b) {\n"
      "    double sum = 0;\n"
      "    for (int g = 0; g < kOuter; ++g) {\n"
      "      const double* row = c + kOuterTable + g * kOuterStride;\n"
      "      double v = row[1];\n"
      "      for (int f = kIntegralStart[b]; f < kIntegralStart[b + 1]; ++f)\n"
      "        v *= kIntegralFactor[f] >= 0 ? row[kIntegralFactor[f]] : p[-1 - kIntegralFactor[f]];\n"
      "      sum += v;\n"
      "    }\n"
      "    c[kModalTable + b] = sum;\n"
      "  }\n"
      "  for (int a = 0; a < kModalCoefficients; ++a) {\n"
      "    double sum = 0;\n"
      "    for (int t = kCoefficientStart[a]; t < kCoefficientStart[a + 1]; ++t)\n"
      "      sum += kCoefficientWeight[t] * c[kModalTable + kCoefficientIntegral[t]];\n"
      "    c[kCoefficientTable + a] = sum;\n"
      "  }\n";

  if (tabulated) {
    std::vector<std::string> mass_stores, forcing_stores;
    for (const auto& [upper, lower] : mass_store)
      mass_stores.push_back(
          "  M[" + std::to_string(upper) +
          "] = " + (lower != upper ? "M[" + std::to_string(lower) + "] = " : std::string()) + "out[");
    for (int r = 0; r < n; ++r) forcing_stores.push_back("  acc[" + std::to_string(r) + "] = out[");
    code.mass = tabulated_text("Mass", form.mass, form, mass_stores, "0.0", code.tables, code.mass_monomials);
    code.forcing = "  double acc[kN] = {};\n" + tabulated_text("Forcing", form.forcing, form, forcing_stores,
                                                               "u[i]", code.tables, code.forcing_monomials);
    return code;
  }
  // M(q): the monomials of q, then each entry's dot product.
  {
    std::string text = "  const double* k = c + kCoefficientTable;\n";
    const auto spelling = declare_monomials(form, form.mass, n, text, code.mass_monomials);
    for (std::size_t j = 0; j < form.mass.size(); ++j) {
      const auto [upper, lower] = mass_store[j];
      if (form.mass[j].empty()) {
        text += "  M[" + std::to_string(upper) + "] = 0.0;\n";
        if (lower != upper) text += "  M[" + std::to_string(lower) + "] = 0.0;\n";
        continue;
      }
      text += "  {\n" + dot_text(form.mass[j], spelling) + "    M[" + std::to_string(upper) + "] = a;\n";
      if (lower != upper) text += "    M[" + std::to_string(lower) + "] = a;\n";
      text += "  }\n";
    }
    code.mass = text;
  }
  // The span part of f(q, u); the loads follow (the template's forcing_loads reads acc).
  {
    std::string text = "  double acc[kN] = {};\n  const double* k = c + kCoefficientTable;\n";
    const auto spelling = declare_monomials(form, form.forcing, n, text, code.forcing_monomials);
    for (std::size_t r = 0; r < form.forcing.size(); ++r) {
      if (form.forcing[r].empty()) continue;
      text +=
          "  {\n" + dot_text(form.forcing[r], spelling) + "    acc[" + std::to_string(r) + "] = a;\n  }\n";
    }
    code.forcing = text;
  }
  return code;
}

}  // namespace flexkane::gen
