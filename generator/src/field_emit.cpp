#include "flexkane/generator/field_emit.hpp"

#include <chrono>
#include <cstdio>
#include <set>
#include <sstream>

#include "flexkane/generator/codegen.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_jacobian.hpp"
#include "flexkane/generator/field_modal.hpp"
#include "flexkane/kernel_abi.h"

extern const char* const flexkane_field_kernel_template_text;  // templates_embedded.cpp

namespace flexkane::gen {

using namespace GiNaC;

const std::string& field_kernel_template() {
  static const std::string t(flexkane_field_kernel_template_text);
  return t;
}

namespace {

std::string number_list(const std::vector<double>& v) {
  if (v.empty()) return "0.0";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + exact_double(v[i]);
  return s;
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + ("\"" + names[i] + "\"");
  return s;
}

std::string factor_name(int field, int mode, int derivative) {
  return (field == 1 ? "s" : "b") + std::to_string(mode) + std::string(derivative, '\'');
}

// One row of the parameter table (see fk_param_info).
struct ParamRow {
  std::string name;
  const char* kind;
  const char* location;
  int field = 0, mode = 0, derivative = 0;
  double node = 0;
  ex sym;  // the symbol the densities use (properties and point values), or empty
};

std::string param_row_text(const ParamRow& r) {
  std::ostringstream o;
  o << "    {\"" << r.name << "\", " << r.kind << ", " << r.location << ", ";
  if (r.field == 0) o << "0, {}, ";
  else o << "1, {{" << r.field << ", " << r.mode << ", " << r.derivative << "}}, ";
  o << "0, {}, 0, {}, 0, " << exact_double(r.node) << "},";
  return o.str();
}

}  // namespace

EmittedKernelSet emit_field_kernel_set(const ModelSpec& id) { return emit_field_kernel_set(id, field_spec(id)); }

EmittedKernelSet emit_field_kernel_set(const ModelSpec& id, const FieldSpec& spec) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  if (spec.integrals != SpanIntegrals::quadrature &&
      (spec.foreshortening != Foreshortening::quadratic || spec.strain != StrainMeasure::degree4))
    throw SpecError("--integrals modal: the consistent model's polynomial densities only (not the exact law)");
  FieldDerivation d(spec);
  const auto t1 = clock::now();
  const int n = d.n(), m = spec.n_stretch, nb = spec.n_bending;
  const bool torque = spec.loads.torque, force = spec.loads.force_a || spec.loads.force_n;
  const int N_outer = outer_order(spec), N_inner = inner_order(spec), N_force = force ? force_order(spec) : 0;
  const GaussRule& outer = gauss_legendre(N_outer);
  const GaussRule& inner = gauss_legendre(N_inner);

  // ---- parameters: properties, point values, node values (in the constants kernel's order)
  std::vector<ParamRow> params;
  for (const symbol& p : {d.rho, d.EA, d.EI, d.L, d.dT, d.dR})
    params.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
  auto point = [&](const symbol& sym, int field, int mode, int der, const char* loc, const char* where) {
    params.push_back({factor_name(field, mode, der) + "(" + where + ")", "FK_PARAM_POINT_VALUE", loc, field, mode,
                      der, 0, sym});
  };
  if (torque) {
    for (int i = 0; i < m; ++i) point(d.torque_point.phi1[1][i], 1, i + 1, 1, "FK_LOCATION_TORQUE", "dT");
    for (int k = 0; k < nb; ++k) point(d.torque_point.phi2[1][k], 2, k + 1, 1, "FK_LOCATION_TORQUE", "dT");
  }
  if (force) {
    for (int i = 0; i < m; ++i) point(d.force_point.phi1[0][i], 1, i + 1, 0, "FK_LOCATION_FORCE", "dR");
    for (int k = 0; k < nb; ++k) point(d.force_point.phi2[0][k], 2, k + 1, 0, "FK_LOCATION_FORCE", "dR");
  }
  // The right end (outputs): symbols of their own.
  std::vector<symbol> stretch_at_L, bending_at_L;
  for (int i = 0; i < m; ++i) {
    stretch_at_L.emplace_back("s" + std::to_string(i + 1) + "(L)");
    point(stretch_at_L.back(), 1, i + 1, 0, "FK_LOCATION_L", "L");
  }
  for (int k = 0; k < nb; ++k) {
    bending_at_L.emplace_back("b" + std::to_string(k + 1) + "(L)");
    point(bending_at_L.back(), 2, k + 1, 0, "FK_LOCATION_L", "L");
  }
  const int outer_values = static_cast<int>(params.size());
  auto node_value = [&](const std::string& where, int field, int mode, int der, const char* loc, double at) {
    params.push_back({factor_name(field, mode, der) + "(" + where + ")", "FK_PARAM_NODE_VALUE", loc, field, mode, der,
                      at, ex()});
  };
  for (int g = 0; g < N_outer; ++g) {
    const std::string where = "outer node " + std::to_string(g + 1);
    for (int der = 0; der < 3; ++der)
      for (int i = 0; i < m; ++i) node_value(where, 1, i + 1, der, "FK_LOCATION_L", outer.node[g]);
    for (int der = 0; der < 3; ++der)
      for (int k = 0; k < nb; ++k) node_value(where, 2, k + 1, der, "FK_LOCATION_L", outer.node[g]);
  }
  for (int panel = 0; panel <= N_outer; ++panel) {
    const double a = panel == 0 ? 0.0 : outer.node[panel - 1];
    const double b = panel == N_outer ? 1.0 : outer.node[panel];
    for (int i = 0; i < N_inner; ++i) {
      const std::string where = "panel " + std::to_string(panel + 1) + " point " + std::to_string(i + 1);
      for (int k = 0; k < nb; ++k) node_value(where, 2, k + 1, 1, "FK_LOCATION_L", a + (b - a) * inner.node[i]);
    }
  }
  if (force) {
    const GaussRule& fr = gauss_legendre(N_force);
    for (int i = 0; i < N_force; ++i)
      for (int k = 0; k < nb; ++k)
        node_value("force node " + std::to_string(i + 1), 2, k + 1, 1, "FK_LOCATION_FORCE", fr.node[i]);
  }

  // ---- code generator variables (registration order: see CodeGen's Horner policy)
  CodeGen cg;
  const ex st = sin(d.theta), ct = cos(d.theta);
  const std::string qtheta = "q[" + std::to_string(n - 1) + "]";
  cg.add_variable(st, {"st", VarClass::outer, "const double st = std::sin(" + qtheta + ");"});
  cg.add_variable(ct, {"ct", VarClass::outer, "const double ct = std::cos(" + qtheta + ");"});
  for (std::size_t i = 0; i < d.loads.size(); ++i)
    cg.add_variable(d.loads[i], {"loads[" + std::to_string(i) + "]", VarClass::outer, ""});
  for (int i = n - 3; i < n; ++i) cg.add_variable(d.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::outer, ""});
  for (int i = n - 3; i < n - 1; ++i)
    cg.add_variable(d.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::outer, ""});
  // Locals of the node loops (names as spelled in the template).
  // acc: the forcing's node sums; acc_out: the outputs' (kinetic energy, momentum a1, a2,
  // angular momentum about O, strain energy).
  std::vector<symbol> acc, acc_out;
  for (int r = 0; r < n; ++r) acc.emplace_back("acc" + std::to_string(r));
  for (int j = 0; j < 5; ++j) acc_out.emplace_back("accout" + std::to_string(j));
  auto local = [&](const ex& e, const std::string& spelling) { cg.add_variable(e, {spelling, VarClass::outer, ""}); };
  for (const auto& [sym, name] : std::vector<std::pair<symbol, std::string>>{
           {d.A1, "A1"}, {d.A2, "A2"}, {d.E_s1, "E_s1"}, {d.E_s2, "E_s2"}, {d.E_w, "E_w"}, {d.E_w2, "E_w2"}})
    local(sym, name);
  for (int r = 0; r < n; ++r) local(acc[r], "acc[" + std::to_string(r) + "]");
  for (int j = 0; j < 5; ++j) local(acc_out[j], "acc[" + std::to_string(j) + "]");
  auto point_locals = [&](const PointSymbols& p, const std::string& tag) {
    local(p.s, "s" + tag);
    local(p.s1, "s1" + tag);
    local(p.s2, "s2" + tag);
    local(p.u2, "u2" + tag);
    local(p.w, "w" + tag);
    local(p.w2, "w2" + tag);
    local(p.sd, "sd" + tag);
    local(p.u2d, "u2d" + tag);
    local(p.wd, "wd" + tag);
    local(p.F, "F" + tag);
    local(p.Fd, "Fd" + tag);
    local(p.G, "G" + tag);
    for (int k = 0; k < nb; ++k) local(p.Fk[k], "Fk" + tag + "[" + std::to_string(k) + "]");
    local(p.c, "sq" + tag);
    local(p.ic, "isq" + tag);
    local(p.nr, "nrm" + tag);
    local(p.inr, "inrm" + tag);
  };
  point_locals(d.node, "");
  const symbol W("W");  // the node's weight (m), a local of the loops
  local(W, "W");
  // Precomputed inner integrals I_jk (j <= k), read from a row of the table.
  std::vector<std::vector<symbol>> pair_sym(nb);
  for (int k = 0, idx = 0; k < nb; ++k)
    for (int j = 0; j <= k; ++j, ++idx) {
      pair_sym[k].emplace_back("I" + std::to_string(j) + "_" + std::to_string(k));
      local(pair_sym[k].back(), "pairs[" + std::to_string(idx) + "]");
    }
  point_locals(d.torque_point, "T");
  point_locals(d.force_point, "R");
  // The node table: x, W, phi1 (d = 0..2), phi2 (d = 0..2).
  local(d.node.x, "nd[0]");
  for (int der = 0; der < 3; ++der)
    for (int i = 0; i < m; ++i) local(d.node.phi1[der][i], "nd[" + std::to_string(2 + der * m + i) + "]");
  for (int der = 0; der < 3; ++der)
    for (int k = 0; k < nb; ++k) local(d.node.phi2[der][k], "nd[" + std::to_string(2 + 3 * m + der * nb + k) + "]");
  for (int i = 0; i < n - 3; ++i)
    cg.add_variable(d.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::elastic, ""});
  for (int i = 0; i < n - 3; ++i) cg.add_variable(d.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::elastic, ""});
  for (std::size_t i = 0; i < params.size(); ++i)
    if (!params[i].sym.is_zero() && is_a<symbol>(params[i].sym))
      cg.add_variable(params[i].sym, {"p[" + std::to_string(i) + "]", VarClass::parameter, ""});

  TemplateValues template_values;
  std::map<std::string, std::string>& values = template_values.scalars;
  EmittedKernelSet out;
  // A block of assignments printed by the code generator, indented for the loops.
  auto block = [&](const std::string& where, const std::vector<std::pair<std::string, ex>>& entries,
                   const std::string& indent) {
    // CodeGen writes array[index]; a scalar local (F, G, ...) goes in as index -1, spelled back after.
    std::vector<KernelOutput> outs;
    for (const auto& [spelling, e] : entries) {
      const std::size_t open = spelling.find('[');
      KernelOutput o;
      o.array = spelling.substr(0, open);
      o.index = open == std::string::npos ? -1 : std::stoi(spelling.substr(open + 1));
      o.poly = cg.to_poly(e, where + " " + spelling);
      outs.push_back(std::move(o));
    }
    std::string body = cg.emit(outs);
    for (std::size_t at; (at = body.find("[-1]")) != std::string::npos;) body.erase(at, 4);
    out.flops[where] += cg.last_flops();
    std::string r;
    std::istringstream in(body);
    for (std::string line; std::getline(in, line);) r += indent + line + "\n";
    return r;
  };
  const PointSymbols& P = d.node;

  // ---- the cumulative pass: aux and densities at an inner point (w, wd are the loop's locals)
  const bool exact_law = spec.foreshortening == Foreshortening::exact;
  const bool exact_measure = spec.strain == StrainMeasure::exact;
  values["inner_aux"] = exact_law ? "      const double cw = 1.0 - w * w;\n"
                                    "      if (!(cw > 0)) return FK_OUT_OF_DOMAIN;  // |u2'| >= 1: the section turned past 90 deg\n"
                                    "      const double sq = std::sqrt(cw), isq = 1.0 / sq;\n"
                                    "      (void)sq;\n"
                                  : "";
  const bool precomputed = spec.foreshortening == Foreshortening::quadratic;
  values["precomputed_inner"] = precomputed ? "true" : "false";
  {
    // The quadratic law: F_k = sum_j I_jk q2_j, F = sum_k q2_k F_k / 2, G = sum_jk I_jk q2dot_j q2dot_k.
    std::vector<std::pair<std::string, ex>> e, er;
    auto I = [&](int j, int k) { return ex(j <= k ? pair_sym[k][j] : pair_sym[j][k]); };
    ex Fsum = 0, Gsum = 0;
    for (int k = 0; k < nb; ++k) {
      ex Fk = 0;
      for (int j = 0; j < nb; ++j) {
        Fk += I(j, k) * d.q2[j];
        Gsum += I(j, k) * d.q2d[j] * d.q2d[k];
      }
      e.emplace_back("Fk[" + std::to_string(k) + "]", Fk);
      Fsum += Fk * d.q2[k];
    }
    e.emplace_back("F", (Fsum / 2).expand());
    er = e;
    er.emplace_back("G", Gsum.expand());
    values["nested_without_rates"] = precomputed ? block("nested integrals", e, "      ") : "";
    values["nested_with_rates"] = precomputed ? block("nested integrals", er, "      ") : "";
  }
  const FieldJacobian jac(d);
  values["inner_densities"] =
      block("cumulative pass",
            {{"f_value", d.foreshortening},
             {"f_slope", d.foreshortening_slope},
             {"f_rate", d.foreshortening_rate},
             {"f_curv", jac.foreshortening_curvature},
             {"f_rate_w", jac.rate_slope},
             {"f_rate_wd", jac.rate_speed}},
            "      ");

  // Field values at a node from the table and q, u (only those a block uses).
  // `kernel` names the block's operations in EmittedKernelSet::flops ("<kernel> fields").
  auto fields_for = [&](const std::vector<ex>& uses, bool rates_from_Fk, const std::string& kernel) {
    const std::set<ex, ex_is_less> used = symbols_of(uses);
    std::vector<std::pair<std::string, ex>> e;
    ex s = 0, s1 = 0, s2 = 0, u2 = 0, w = 0, w2 = 0, sd = 0, u2d = 0, Fd = 0;
    for (int i = 0; i < m; ++i) {
      s += P.phi1[0][i] * d.q1[i];
      s1 += P.phi1[1][i] * d.q1[i];
      s2 += P.phi1[2][i] * d.q1[i];
      sd += P.phi1[0][i] * d.q1d[i];
    }
    for (int k = 0; k < nb; ++k) {
      u2 += P.phi2[0][k] * d.q2[k];
      w += P.phi2[1][k] * d.q2[k];
      w2 += P.phi2[2][k] * d.q2[k];
      u2d += P.phi2[0][k] * d.q2d[k];
      Fd += P.Fk[k] * d.q2d[k];
    }
    const std::vector<std::pair<symbol, ex>> all = {{P.s, s},   {P.s1, s1},   {P.s2, s2}, {P.u2, u2}, {P.w, w},
                                                    {P.w2, w2}, {P.sd, sd},   {P.u2d, u2d}};
    std::string decl;
    // Aux quantities pull in the fields they are made of.
    const bool need_sq = used.count(P.c) || used.count(P.ic) || used.count(P.nr) || used.count(P.inr);
    const bool need_nr = used.count(P.nr) || used.count(P.inr);
    for (const auto& [sym, value] : all) {
      const bool base = (sym == P.w && need_sq) || (sym == P.s1 && need_nr) || (sym == P.w && need_nr);
      if (!used.count(sym) && !base) continue;
      decl += "    double " + sym.get_name() + " = 0;\n";
      e.emplace_back(sym.get_name(), value);
    }
    if (rates_from_Fk && used.count(P.Fd)) {
      decl += "    double Fd = 0;\n";
      e.emplace_back("Fd", Fd);
    }
    std::string text = decl;
    if (!e.empty()) text += "    {\n" + block(kernel + " fields", e, "    ") + "    }\n";
    if (need_sq && exact_law) {
      text += "    const double cw = 1.0 - w * w;\n"
              "    if (!(cw > 0)) return FK_OUT_OF_DOMAIN;\n"
              "    const double sq = std::sqrt(cw), isq = 1.0 / sq;\n"
              "    (void)sq;\n"
              "    (void)isq;\n";
    }
    if (need_nr && exact_measure) {
      text += "    double rr = 0;\n    {\n" + block("node stretch", {{"rr", d.stretch_squared}}, "    ") + "    }\n";
      text += "    const double nrm = std::sqrt(rr), inrm = 1.0 / nrm;\n"
              "    (void)nrm;\n"
              "    (void)inrm;\n";
    }
    return text;
  };

  // ---- mass
  std::vector<std::pair<std::string, ex>> mass_entries;
  std::vector<int> upper, lower, mass_pattern;
  std::vector<ex> mass_uses;
  std::vector<symbol> mass_acc;
  for (int s = 0; s < n; ++s)
    for (int r = 0; r <= s; ++r) {
      const ex e = d.mass_density[r][s];
      if (e.is_zero()) continue;
      // acc[j] += W * density: the weight folded into the printed sum.
      mass_acc.emplace_back("macc" + std::to_string(upper.size()));
      local(mass_acc.back(), "acc[" + std::to_string(upper.size()) + "]");
      mass_entries.emplace_back("acc[" + std::to_string(upper.size()) + "]", (mass_acc.back() + W * e).expand());
      upper.push_back(r + n * s);
      lower.push_back(s + n * r);
      mass_uses.push_back(e);
    }
  values["mass_nnz"] = std::to_string(upper.size());
  values["mass_fields"] = fields_for(mass_uses, false, "mass");
  values["mass_densities"] = block("mass", mass_entries, "    ");
  {
    std::ostringstream o;
    std::vector<int> pattern;
    for (std::size_t j = 0; j < upper.size(); ++j) {
      o << "  M[" << upper[j] << "] = acc[" << j << "];\n";
      pattern.push_back(upper[j]);
      if (lower[j] != upper[j]) {
        o << "  M[" << lower[j] << "] = acc[" << j << "];\n";
        pattern.push_back(lower[j]);
      }
    }
    values["mass_store"] = o.str();
    std::sort(pattern.begin(), pattern.end());
    std::string list;
    for (std::size_t i = 0; i < pattern.size(); ++i) list += (i ? ", " : "") + std::to_string(pattern[i]);
    values["pattern_decls"] = "const int fk_pattern_mass[] = {" + list + "};\n";
    values["pattern_mass"] = "{" + std::to_string(n) + ", " + std::to_string(n) + ", " +
                             std::to_string(pattern.size()) + ", fk_pattern_mass}";
    mass_pattern = pattern;
  }

  // ---- forcing: remainder and energy gradient at the node, then the densities
  std::vector<std::pair<std::string, ex>> terms = {{"A1", d.remainder_a1}, {"A2", d.remainder_a2},
                                                   {"E_s1", d.energy_gradient[0]}, {"E_s2", d.energy_gradient[1]},
                                                   {"E_w", d.energy_gradient[2]},  {"E_w2", d.energy_gradient[3]}};
  if (m == 0) terms.erase(terms.begin() + 2, terms.begin() + 4);  // no stretch: E_s1, E_s2 unused
  std::vector<ex> term_uses;
  for (const auto& [s, e] : terms) term_uses.push_back(e);
  std::vector<std::pair<std::string, ex>> force_entries;
  for (int r = 0; r < n; ++r) {
    const ex e = (d.inertia_force_density[r] + d.elastic_force_density[r]).expand();
    term_uses.push_back(e);
    if (!e.is_zero()) force_entries.emplace_back("acc[" + std::to_string(r) + "]", (acc[r] + W * e).expand());
  }
  values["forcing_fields"] = fields_for(term_uses, true, "forcing");
  values["forcing_terms"] = block("forcing terms", terms, "    ");
  values["forcing_densities"] = block("forcing", force_entries, "    ");

  // ---- mass and forcing in one loop (the combined kernel mass_forcing): the nested integrals,
  // the node's fields and the forcing's terms once a node, and the mass and forcing densities
  // in one scope, so that the subexpressions they have in common are computed once. The mass's
  // node sums are macc here (acc is the forcing's).
  {
    std::vector<std::pair<std::string, ex>> entries;
    std::vector<symbol> macc;
    for (std::size_t j = 0; j < mass_uses.size(); ++j) {
      const std::string spelling = "macc[" + std::to_string(j) + "]";
      macc.emplace_back("fused_macc" + std::to_string(j));
      local(macc.back(), spelling);
      entries.emplace_back(spelling, (macc.back() + W * mass_uses[j]).expand());
    }
    entries.insert(entries.end(), force_entries.begin(), force_entries.end());
    std::vector<ex> uses = mass_uses;
    uses.insert(uses.end(), term_uses.begin(), term_uses.end());
    values["mass_forcing_fields"] = fields_for(uses, true, "mass and forcing");
    values["mass_forcing_densities"] = block("mass and forcing", entries, "    ");
    std::ostringstream o;
    for (std::size_t j = 0; j < upper.size(); ++j) {
      o << "  M[" << upper[j] << "] = macc[" << j << "];\n";
      if (lower[j] != upper[j]) o << "  M[" << lower[j] << "] = macc[" << j << "];\n";
    }
    values["mass_forcing_store"] = o.str();
  }
  // The loads' points: the torque's section at dT and the force's point at dR (F and F_k there;
  // with `second`, H at dR too, for the Jacobians), as far as `uses` needs them.
  auto load_points = [&](const std::vector<ex>& uses, bool second) {
    std::string text;
    const std::set<ex, ex_is_less> used = symbols_of(uses);
    if (torque) {
      const PointSymbols& Tp = d.torque_point;
      ex s1 = 0, w = 0;
      for (int i = 0; i < m; ++i) s1 += Tp.phi1[1][i] * d.q1[i];
      for (int k = 0; k < nb; ++k) w += Tp.phi2[1][k] * d.q2[k];
      text += "  double s1T = 0, wT = 0;\n  {\n" + block("torque point", {{"s1T", s1}, {"wT", w}}, "  ") + "  }\n";
      if (exact_law)
        text += "  const double cwT = 1.0 - wT * wT;\n"
                "  if (!(cwT > 0)) return FK_OUT_OF_DOMAIN;\n"
                "  const double sqT = std::sqrt(cwT), isqT = 1.0 / sqT;\n"
                "  (void)isqT;\n";
      if (used.count(Tp.inr) || used.count(Tp.nr)) {
        const ex r1 = (1 + Tp.s1 - (exact_law ? ex(1 - Tp.c) : ex(Tp.w * Tp.w / 2))).expand();
        text += "  double rrT = 0;\n  {\n" + block("torque stretch", {{"rrT", (r1 * r1 + Tp.w * Tp.w).expand()}}, "  ") +
                "  }\n  const double inrmT = 1.0 / std::sqrt(rrT);\n";
      }
      text += "  (void)s1T;\n";
    }
    if (force) {
      const PointSymbols& Rp = d.force_point;
      // At dR = 0 (a force on the left end) F and F_k vanish: no pass.
      if (second)
        text += "  double FR = 0, GR = 0, FkR[kBending] = {}, HRl[kPairs] = {};\n"
                "  if (c[kForceLength] != 0 && nested<false, true>(c + kForceTable, kForce, c + kEndPairs + kPairs, q,\n"
                "                                                  nullptr, FR, FkR, GR, HRl) != FK_OK)\n"
                "    return FK_OUT_OF_DOMAIN;\n"
                "  const double* HR = kPrecomputed ? c + kEndPairs + kPairs : HRl;\n"
                "  (void)HR;\n";
      else
        text += "  double FR = 0, GR = 0, FkR[kBending] = {};\n"
                "  if (c[kForceLength] != 0 &&\n"
                "      nested<false>(c + kForceTable, kForce, c + kEndPairs + kPairs, q, nullptr, FR, FkR, GR) != FK_OK)\n"
                "    return FK_OUT_OF_DOMAIN;\n";
      ex s = 0, u2 = 0;
      for (int i = 0; i < m; ++i) s += Rp.phi1[0][i] * d.q1[i];
      for (int k = 0; k < nb; ++k) u2 += Rp.phi2[0][k] * d.q2[k];
      text += "  double sR = 0, u2R = 0;\n  {\n" + block("force point", {{"sR", s}, {"u2R", u2}}, "  ") + "  }\n";
      text += "  (void)sR;\n  (void)u2R;\n";
    }
    return text;
  };
  // x at the force's point is dR, at the torque's dT: properties.
  const GiNaC::exmap load_x{{d.force_point.x, d.dR}, {d.torque_point.x, d.dT}};
  {
    // f = acc + F_active.
    std::string text = load_points(d.active_force, false);
    std::vector<std::pair<std::string, ex>> fin;
    for (int r = 0; r < n; ++r)
      fin.emplace_back("f[" + std::to_string(r) + "]", (acc[r] + d.active_force[r].subs(load_x)).expand());
    text += "  {\n" + block("forcing loads", fin, "  ") + "  }\n";
    values["forcing_loads"] = text;
  }

  // ---- the analytic Jacobians (field_jacobian.hpp): the derivative densities integrated by the
  // same rule in the node loop, in three stages, then the loads' part at their points.
  {
    for (const symbol& h : jac.H) local(h, "H[" + std::to_string(&h - jac.H.data()) + "]");
    for (const symbol& h : jac.HR) local(h, "HR[" + std::to_string(&h - jac.HR.data()) + "]");
    for (int k = 0; k < nb; ++k) {
      local(jac.GQ[k], "GQ[" + std::to_string(k) + "]");
      local(jac.GU[k], "GU[" + std::to_string(k) + "]");
    }
    for (int s = 0; s < n; ++s) cg.add_variable(jac.a[s], {"a[" + std::to_string(s) + "]", VarClass::outer, ""});
    auto scalar = [](const JacobianLocal& l) { return l.array + std::to_string(l.index); };
    for (const auto* stage : {&jac.first, &jac.second})
      for (const JacobianLocal& l : *stage) local(l.sym, scalar(l));
    std::vector<symbol> jacc, dacc;
    std::vector<std::pair<std::string, ex>> j_entries, d_entries;
    for (int j = 0; j < 2 * n; ++j)
      for (int r = 0; r < n; ++r) {
        const std::string spelling = "jacc[" + std::to_string(r + n * j) + "]";
        jacc.emplace_back("jacc" + std::to_string(r + n * j));
        local(jacc.back(), spelling);
        if (!jac.forcing[r][j].is_zero())
          j_entries.emplace_back(spelling, (jacc.back() + W * jac.forcing[r][j]).expand());
      }
    for (int k = 0; k < n; ++k)
      for (int r = 0; r < n; ++r) {
        const std::string spelling = "dacc[" + std::to_string(r + n * k) + "]";
        dacc.emplace_back("dacc" + std::to_string(r + n * k));
        local(dacc.back(), spelling);
        if (!jac.mass[r][k].is_zero()) d_entries.emplace_back(spelling, (dacc.back() + W * jac.mass[r][k]).expand());
      }
    const std::vector<std::pair<std::string, ex>> forcing_terms_list = terms;
    // One node's code: fields, the forcing's terms where read, the stages' locals that the
    // densities read (directly or through a later stage), the densities.
    auto node = [&](const std::vector<std::pair<std::string, ex>>& finals, const std::string& kernel) {
      std::vector<ex> uses;
      for (const auto& [spelling, e] : finals) uses.push_back(e);
      std::set<ex, ex_is_less> used = symbols_of(uses);
      std::vector<std::pair<std::string, ex>> stage[2];
      for (int st = 1; st >= 0; --st) {
        const std::vector<JacobianLocal>& all = st == 1 ? jac.second : jac.first;
        for (const JacobianLocal& l : all)
          if (used.count(l.sym)) {
            stage[st].emplace_back(scalar(l), l.value);
            uses.push_back(l.value);
          }
        used = symbols_of(uses);
      }
      const bool need_terms = used.count(d.A1) || used.count(d.A2) || used.count(d.E_s1) || used.count(d.E_s2) ||
                              used.count(d.E_w) || used.count(d.E_w2);
      if (need_terms)
        for (const auto& [name, e] : forcing_terms_list) uses.push_back(e);
      std::string text = fields_for(uses, true, kernel);
      if (need_terms)
        text += "    double A1 = 0, A2 = 0, E_s1 = 0, E_s2 = 0, E_w = 0, E_w2 = 0;\n    {\n" +
                block("forcing terms", forcing_terms_list, "    ") +
                "    }\n    (void)A1;\n    (void)A2;\n    (void)E_s1;\n    (void)E_s2;\n    (void)E_w;\n    (void)E_w2;\n";
      for (int st = 0; st < 2; ++st) {
        if (stage[st].empty()) continue;
        std::string decl;
        for (const auto& [spelling, e] : stage[st]) decl += (decl.empty() ? "" : ", ") + spelling + " = 0";
        text += "    double " + decl + ";\n    {\n" + block(kernel + " stage " + std::to_string(st + 1), stage[st], "    ") +
                "    }\n";
      }
      text += "    {\n" + block(kernel, finals, "    ") + "    }\n";
      return text;
    };
    values["forcing_jacobian_node"] = node(j_entries, "forcing_jacobian");
    values["mass_jacobian_node"] = node(d_entries, "mass_jacobian");
    // The loads' part: J = jacc + d(active force)/dx at the points.
    std::vector<ex> load_uses;
    std::vector<std::pair<std::string, ex>> fin;
    for (int j = 0; j < 2 * n; ++j)
      for (int r = 0; r < n; ++r) {
        const ex e = jac.loads[r][j].subs(load_x).expand();
        if (e.is_zero()) continue;
        load_uses.push_back(e);
        fin.emplace_back("J[" + std::to_string(r + n * j) + "]", (jacc[r + n * j] + e).expand());
      }
    values["forcing_jacobian_loads"] =
        fin.empty() ? "" : load_points(load_uses, true) + "  {\n" + block("forcing_jacobian loads", fin, "  ") + "  }\n";
  }

  // ---- the modal form (issue 11's measurement): M and the span part of f as polynomials
  const bool modal = spec.integrals != SpanIntegrals::quadrature;
  ModalCode modal_code;
  if (modal) {
    const GiNaC::exmap written{{d.A1, d.remainder_a1}, {d.A2, d.remainder_a2}, {d.E_s1, d.energy_gradient[0]},
                               {d.E_s2, d.energy_gradient[1]}, {d.E_w, d.energy_gradient[2]},
                               {d.E_w2, d.energy_gradient[3]}};
    std::vector<ex> forcing_densities;
    if (spec.integrals != SpanIntegrals::modal_mass)  // modal_mass: f by quadrature
      for (int r = 0; r < n; ++r)
        forcing_densities.push_back((d.inertia_force_density[r] + d.elastic_force_density[r]).subs(written).expand());
    const ModalForm form = modal_form(d, mass_uses, forcing_densities);
    std::vector<std::pair<int, int>> store;
    for (std::size_t j = 0; j < upper.size(); ++j) store.emplace_back(upper[j], lower[j]);
    modal_code = emit_modal_form(form, n, store, spec.integrals == SpanIntegrals::modal_table);
    out.flops["modal mass"] = static_cast<int>(2 * form.mass_terms() + modal_code.mass_monomials);
    out.flops["modal forcing"] = static_cast<int>(2 * form.forcing_terms() + modal_code.forcing_monomials);
    out.modal_summary = std::to_string(form.integrals.size()) + " modal integrals, " +
                        std::to_string(form.coefficients.size()) + " coefficients; M(q): " +
                        std::to_string(form.mass_terms()) + " terms in " + std::to_string(modal_code.mass_monomials) +
                        " built monomials; f: " + std::to_string(form.forcing_terms()) + " terms in " +
                        std::to_string(modal_code.forcing_monomials) + " built monomials";
  }
  // The quadrature loops of each kernel, or none (a section with an empty list). The modal
  // forms' mass_forcing calls mass and forcing.
  template_values.lists["quadrature_mass"];
  template_values.lists["quadrature_forcing"];
  template_values.lists["fused_mass_forcing"];
  template_values.lists["composed_mass_forcing"];
  template_values.lists[modal ? "composed_mass_forcing" : "fused_mass_forcing"].push_back({});
  if (!modal) template_values.lists["quadrature_mass"].push_back({});
  if (!modal || spec.integrals == SpanIntegrals::modal_mass) {
    template_values.lists["quadrature_forcing"].push_back({});
    modal_code.forcing.clear();
  }
  values["modal_layout"] = modal_code.layout;
  values["modal_extent"] = modal_code.extent;
  values["modal_tables"] = modal_code.tables;
  values["modal_constants"] = modal_code.constants;
  values["modal_mass"] = modal_code.mass;
  values["modal_forcing"] = modal_code.forcing;

  // ---- outputs
  {
    std::vector<ex> dens = {d.kinetic_energy_density, d.momentum_density_a1, d.momentum_density_a2,
                            d.angular_momentum_density, d.strain_energy_density};
    std::vector<std::pair<std::string, ex>> e;
    for (int j = 0; j < 5; ++j) e.emplace_back("acc[" + std::to_string(j) + "]", (acc_out[j] + W * dens[j]).expand());
    values["outputs_fields"] = fields_for(dens, true, "outputs");
    values["outputs_densities"] = block("outputs", e, "    ");
    // Right end: u2(L), u1(L) = s(L) - F(L); momenta in N; angular momentum about O*.
    ex u2L = 0, sL = 0;
    for (int i = 0; i < m; ++i) sL += stretch_at_L[i] * d.q1[i];
    for (int k = 0; k < nb; ++k) u2L += bending_at_L[k] * d.q2[k];
    const ex P1 = acc_out[1], P2 = acc_out[2];
    const ex rO1 = d.xs * ct + d.ys * st, rO2 = -d.xs * st + d.ys * ct;
    std::vector<std::pair<std::string, ex>> fin = {
        {"out[0]", u2L},
        {"out[1]", sL - P.F},
        {"out[2]", P1 * ct - P2 * st},
        {"out[3]", P1 * st + P2 * ct},
        {"out[4]", (rO1 * P2 - rO2 * P1 + acc_out[3]).expand()},
        {"out[5]", acc_out[0]},
        {"out[6]", acc_out[4]}};
    values["outputs_store"] = "  {\n" + block("outputs store", fin, "  ") + "  }\n";
  }

  // ---- kinematics and its Jacobian (as for the truncated models)
  {
    std::vector<std::pair<std::string, ex>> e;
    for (int r = 0; r < n; ++r) e.emplace_back("qdot[" + std::to_string(r) + "]", d.kinematics[r]);
    values["kinematics_body"] = block("kinematics", e, "");
    std::vector<std::pair<std::string, ex>> je;
    std::vector<int> pat;
    for (int k = 0; k < 2 * n; ++k) {
      const symbol& v = ex_to<symbol>(k < n ? d.coordinates[k] : d.speeds[k - n]);
      for (int r = 0; r < n; ++r) {
        const ex de = d.kinematics[r].diff(v);
        if (de.is_zero()) continue;
        je.emplace_back("J[" + std::to_string(r + n * k) + "]", de);
        pat.push_back(r + n * k);
      }
    }
    values["kinematics_jacobian_body"] = block("kinematics_jacobian", je, "");
    std::string list;
    for (std::size_t i = 0; i < pat.size(); ++i) list += (i ? ", " : "") + std::to_string(pat[i]);
    values["pattern_decls"] += "const int fk_pattern_kinematics_jacobian[] = {" + list + "};\n";
    values["pattern_kinematics_jacobian"] = "{" + std::to_string(n) + ", " + std::to_string(2 * n) + ", " +
                                            std::to_string(pat.size()) + ", fk_pattern_kinematics_jacobian}";
  }
  // Dense outputs (the finite-difference kernels and the rigid columns write every entry).
  auto dense = [&](const std::string& name, int rows, int cols) {
    std::string list;
    for (int i = 0; i < rows * cols; ++i) list += (i ? ", " : "") + std::to_string(i);
    values["pattern_decls"] += "const int fk_pattern_" + name + "[] = {" + list + "};\n";
    values["pattern_" + name] = "{" + std::to_string(rows) + ", " + std::to_string(cols) + ", " +
                                std::to_string(rows * cols) + ", fk_pattern_" + name + "}";
  };
  // The combined kernels: their parts' patterns side by side (kernel_abi.h).
  auto side_by_side =
      [&](const std::string& name, int cols,
          const std::vector<std::pair<std::vector<int>, int>>& parts) {  // (pattern, first column)
        std::string list;
        int nnz = 0;
        for (const auto& [pattern, first_column] : parts)
          for (int i : pattern) list += (nnz++ ? ", " : "") + std::to_string(i + n * first_column);
        values["pattern_decls"] += "const int fk_pattern_" + name + "[] = {" + list + "};\n";
        values["pattern_" + name] = "{" + std::to_string(n) + ", " + std::to_string(cols) + ", " +
                                    std::to_string(nnz) + ", fk_pattern_" + name + "}";
      };
  auto all_of = [](int count) {
    std::vector<int> v(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) v[static_cast<std::size_t>(i)] = i;
    return v;
  };
  side_by_side("mass_forcing", n + 1, {{mass_pattern, 0}, {all_of(n), n}});
  side_by_side("rigid_columns_forcing", 4, {{all_of(3 * n), 0}, {all_of(n), 3}});
  side_by_side("jacobians", 4 * n, {{all_of(2 * n * n), 0}, {all_of(n * n), 2 * n}, {mass_pattern, 3 * n}});
  dense("mass_rigid_columns", n, 3);
  dense("forcing", n, 1);
  dense("forcing_jacobian", n, 2 * n);
  dense("mass_jacobian", n, n);
  dense("kinematics", n, 1);
  dense("outputs", FK_N_OUTPUTS, 1);

  values["constants_body"] = cg.emit_constants();
  const int hoisted = cg.n_constants();
  const int pairs = nb * (nb + 1) / 2;
  const int tables = N_outer * (2 + 3 * m + 3 * nb + (precomputed ? pairs : 0)) + (N_outer + 1) * N_inner * (1 + nb) +
                     N_force * (1 + nb) + (precomputed ? 2 * pairs : 0) + 1;
  dense("constants", hoisted + tables + modal_code.n_constants, 1);
  // fk_model_info's members in the order of the ABI's kernel table: the patterns, then the
  // functions (the template writes one function per row by hand; a row it lacks fails to compile).
#define FK_FIELD_KERNEL_ROW(name, type, params, args, rows, cols, description) \
  template_values.lists["kernels"].push_back({{"name", #name}, {"pattern", values.at("pattern_" #name)}});
  FK_KERNEL_TABLE(FK_FIELD_KERNEL_ROW)
#undef FK_FIELD_KERNEL_ROW

  // ---- metadata and header
  std::vector<std::string> coord_names, speed_names, load_names;
  for (const auto& c : d.coordinates) coord_names.push_back(ex_to<symbol>(c).get_name());
  for (const auto& c : d.speeds) speed_names.push_back(ex_to<symbol>(c).get_name());
  for (const auto& c : d.loads) load_names.push_back(ex_to<symbol>(c).get_name());
  values["coordinate_names"] = quoted_list(coord_names);
  values["speed_names"] = quoted_list(speed_names);
  if (load_names.empty()) {
    values["load_names_decl"] = "";
    values["load_names_ref"] = "nullptr";
  } else {
    values["load_names_decl"] = "const char* const fk_load_names[] = {" + quoted_list(load_names) + "};";
    values["load_names_ref"] = "fk_load_names";
  }
  std::string table;
  for (const auto& r : params) table += param_row_text(r) + "\n";
  if (!table.empty()) table.pop_back();
  values["param_table"] = table;

  const GaussRule& frule = gauss_legendre(std::max(1, N_force));
  values["outer_order"] = std::to_string(N_outer);
  values["inner_order"] = std::to_string(N_inner);
  values["force_order"] = std::to_string(N_force);
  values["outer_nodes"] = number_list(outer.node);
  values["outer_weights"] = number_list(outer.weight);
  values["inner_weights"] = number_list(inner.weight);
  values["force_weights"] = N_force ? number_list(frule.weight) : "0.0";
  values["n_hoisted"] = std::to_string(hoisted);
  values["outer_values"] = std::to_string(outer_values);

  const std::string orders = " quadrature=" + std::to_string(N_outer) + "x" + std::to_string(N_inner) + "+" +
                             std::to_string(N_force);
  // The default orders keep the identity's own hash (the runtime's cache and registry know it);
  // other orders are part of what the bytes depend on.
  const bool default_orders = spec.outer_order == 0 && spec.inner_order == 0 && spec.force_order == 0;
  // The variant's own law and measures likewise; another (the series law, for measurements) too.
  const FieldSpec standard = field_spec(id);
  const bool same_law = spec.foreshortening == standard.foreshortening && spec.strain == standard.strain;
  const bool standard_law = same_law && !modal;
  const std::string law = (same_law ? std::string() : std::string(" foreshortening=") +
                                                          (spec.foreshortening == Foreshortening::series  ? "series"
                                                           : spec.foreshortening == Foreshortening::exact ? "exact"
                                                                                                           : "quadratic")) +
                          (!modal                                        ? ""
                           : spec.integrals == SpanIntegrals::modal       ? " integrals=modal"
                           : spec.integrals == SpanIntegrals::modal_table ? " integrals=modal-table"
                                                                          : " integrals=modal-mass");
  const std::string hash = default_orders && standard_law
                               ? id.hash()
                               : fnv1a_hex(std::string(kGeneratorVersion) + " " + id.canonical() + orders + law);
  std::string regenerate = "flexkane generate";
  for (const auto& a : id.generator_arguments()) regenerate += " " + a;
  regenerate += " --out DIR";
  std::ostringstream header;
  header << "// GENERATED FILE - DO NOT EDIT.\n"
         << "// Generated by the flexkane generator " << kGeneratorVersion << " (GiNaC, Kane's method).\n"
         << "// Model: variant " << id.variant_name() << ", " << m << " stretch modes, " << nb << " bending modes, loads "
         << id.load_list() << ";\n"
         << "// quadrature: " << N_outer << " outer Gauss nodes, " << N_inner << " per panel of the cumulative pass, "
         << N_force << " over [0, dR].\n"
         << (standard_law ? "" : "// A measurement variation:" + law + " (docs/field_models.md).\n")
         << (modal ? "// The modal form: " + out.modal_summary + ".\n" : "")
         << "// Model hash " << hash << ". Regenerate with:\n"
         << "//   " << regenerate;
  values["header"] = header.str();
  // A variation carries a name of its own: loaded with --kernel DIR under a shipped set's name, its
  // functions would bind to the shipped ones (libflexkane_kernels.so comes first in the lookup).
  const std::string model = default_orders && standard_law ? id.symbol_prefix() : id.symbol_prefix() + "_v" + hash.substr(0, 8);
  values["model"] = model;
  values["variant"] = id.variant_name();
  values["model_hash"] = hash;
  values["generator_version"] = kGeneratorVersion;
  values["n"] = std::to_string(n);
  values["n_stretch"] = std::to_string(m);
  values["n_bending"] = std::to_string(nb);
  values["n_loads"] = std::to_string(load_names.size());
  values["n_params"] = std::to_string(params.size());
  values["n_constants"] = std::to_string(hoisted + tables + modal_code.n_constants);

  out.text = fill_template(field_kernel_template(), template_values);
  out.directory = id.directory_name();
  out.file_name = default_orders && standard_law ? id.source_file_name() : "fk_" + model + ".cpp";
  out.n_params = static_cast<int>(params.size());
  out.n_constants = hoisted + tables + modal_code.n_constants;
  const auto t2 = clock::now();
  out.derive_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.emit_seconds = std::chrono::duration<double>(t2 - t1).count();
  return out;
}

}  // namespace flexkane::gen
