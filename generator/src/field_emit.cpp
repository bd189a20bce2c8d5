#include "flexkane/generator/field_emit.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "flexkane/generator/codegen.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_jacobian.hpp"
#include "flexkane/generator/field_modal.hpp"
#include "flexkane/kernel_abi.h"
#include "flexkane/model_variation.hpp"
#include "state_order.hpp"

extern const char* const flexkane_field_kernel_template_text;  // templates_embedded.cpp

namespace flexkane::gen {

using namespace GiNaC;

const std::string& field_kernel_template() {
  static const std::string t(flexkane_field_kernel_template_text);
  return t;
}

namespace {

// Node code for kLanes nodes at once (the template's *_lanes kernels, SIMD across nodes): the
// scalar text with its locals as V (auto where the value may be scalar: a constant's product
// broadcasts where it meets a V), the square roots and domain checks lane by lane.
std::string lane_text(const std::string& scalar) {
  static const std::regex zero_locals(R"(^(\s*)double (\w+ = 0(, \w+ = 0)*);$)");
  static const std::regex zero(R"( = 0\b)");
  static const std::regex const_local(R"(const double )");
  static const std::regex root(R"(std::sqrt\()");
  static const std::regex outside(R"(!\((\w+) > 0\))");
  // An assignment to a V local whose value is a number alone goes through fk_v (the broadcast).
  static const std::regex assignment(R"(^(\s*)([A-Za-z_]\w*(\[\d+\])?) = (.*);$)");
  std::string r;
  std::istringstream in(scalar);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, zero_locals)) {
      r += m[1].str() + "V " + std::regex_replace(m[2].str(), zero, " = {}") + ";\n";
      continue;
    }
    line = std::regex_replace(line, const_local, "const auto ");
    line = std::regex_replace(line, root, "fk_sqrt(");
    line = std::regex_replace(line, outside, "fk_out($1)");
    r += std::regex_replace(line, assignment, "$1$2 = fk_v($4);") + "\n";
  }
  return r;
}

std::string number_list(const std::vector<double>& v) {
  if (v.empty()) return "0.0";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + exact_double(v[i]);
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
  if (r.field == 0)
    o << "0, {}, ";
  else
    o << "1, {{" << r.field << ", " << r.mode << ", " << r.derivative << "}}, ";
  o << "0, {}, 0, {}, 0, " << exact_double(r.node) << "},";
  return o.str();
}

std::vector<int> all_of(int count) {
  std::vector<int> v(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) v[static_cast<std::size_t>(i)] = i;
  return v;
}

using Entries = std::vector<std::pair<std::string, ex>>;  // (C spelling of the target, value)

// One field kernel set, emitted in named steps (run() says the order). The template
// (templates/field_kernel.cpp.in) holds the quadrature loops; each step prints the expressions
// of one part of them. What the field and the truncated sets share (the do-not-edit header, the
// names of fk_model_info, the kernel rows and the combined kernels' patterns) comes from
// emit.hpp's shared steps.
class FieldSetEmitter {
 public:
  FieldSetEmitter(const ModelId& id, const FieldSpec& spec)
      : id_(id),
        spec_(checked(spec)),
        t0_(clock::now()),
        d_(spec_),
        jac_(d_),
        t1_(clock::now()),
        P_(d_.node),
        n_(d_.n()),
        m_(spec.n_stretch),
        nb_(spec.n_bending),
        torque_(spec.loads.torque),
        force_(spec.loads.force_a || spec.loads.force_n),
        N_outer_(outer_order(spec)),
        N_inner_(inner_order(spec)),
        N_force_(force_ ? force_order(spec) : 0),
        outer_(gauss_legendre(N_outer_)),
        inner_(gauss_legendre(N_inner_)),
        exact_law_(spec.foreshortening == Foreshortening::exact),
        exact_measure_(spec.strain == StrainMeasure::exact),
        precomputed_(spec.foreshortening == Foreshortening::quadratic),
        modal_(spec.integrals != SpanIntegrals::quadrature),
        W_("W") {}

  EmittedKernelSet run() {
    select_parameters();
    register_variables();
    emit_cumulative_pass();
    emit_mass();
    emit_forcing();
    emit_mass_forcing();
    emit_loads();
    emit_jacobians();
    emit_jacobians_lanes();
    emit_modal_form();
    emit_distributed();
    emit_outputs();
    emit_kinematics();
    emit_patterns();
    emit_metadata();
    emit_header();
    out_.text = fill_template(field_kernel_template(), values_);
    out_.directory = id_.directory_name();
    out_.file_name = standard() ? id_.source_file_name() : "fk_" + model_name() + ".cpp";
    out_.n_params = static_cast<int>(params_.size());
    out_.n_constants = n_constants();
    out_.derive_seconds = std::chrono::duration<double>(t1_ - t0_).count();
    out_.emit_seconds = std::chrono::duration<double>(clock::now() - t1_).count();
    return std::move(out_);
  }

 private:
  using clock = std::chrono::steady_clock;

  static const FieldSpec& checked(const FieldSpec& spec) {
    if (spec.integrals != SpanIntegrals::quadrature &&
        (spec.foreshortening != Foreshortening::quadratic || spec.strain != StrainMeasure::degree4))
      throw SpecError(
          "--integrals modal: the consistent model's polynomial densities only (not the exact law)");
    if (spec.integrals != SpanIntegrals::quadrature && spec.loads.distributed)
      throw SpecError(
          "--integrals modal: a distributed load is integrated by quadrature; expected quadrature");
    if (spec.integrals != SpanIntegrals::quadrature && spec.tip)
      throw SpecError(
          "--integrals modal: the tip body's terms are printed with the quadrature kernels; expected "
          "quadrature");
    if (spec.integrals != SpanIntegrals::quadrature && spec.hub)
      throw SpecError(
          "--integrals modal: the hub's terms are printed with the quadrature kernels; expected quadrature");
    if (spec.integrals != SpanIntegrals::quadrature && spec.taper)
      throw SpecError(
          "--integrals modal: a tapered beam's properties sit at the quadrature nodes; expected quadrature");
    if (spec.integrals != SpanIntegrals::quadrature && spec.damping)
      throw SpecError(
          "--integrals modal: damping's densities are printed with the quadrature kernels; expected "
          "quadrature");
    if (spec.integrals != SpanIntegrals::quadrature && spec.loads.gravity)
      throw SpecError(
          "--integrals modal: gravity's densities hold cos(theta), sin(theta); expected quadrature");
    return spec;
  }

  std::string& value(const std::string& key) { return values_.scalars[key]; }

  // ---------------------------------------------------------------- tools

  // A local of the node loops (its spelling as in the template).
  void local(const ex& e, const std::string& spelling) {
    cg_.add_variable(e, {spelling, VarClass::outer, ""});
  }

  // A block of assignments printed by the code generator, indented for the loops. CodeGen writes
  // array[index]; a scalar local (F, G, ...) goes in as index -1, spelled back after.
  std::string block(const std::string& where, const Entries& entries, const std::string& indent) {
    std::vector<KernelOutput> outs;
    for (const auto& [spelling, e] : entries) {
      const std::size_t open = spelling.find('[');
      KernelOutput o;
      o.array = spelling.substr(0, open);
      o.index = open == std::string::npos ? -1 : std::stoi(spelling.substr(open + 1));
      o.poly = cg_.to_poly(e, where + " " + spelling);
      outs.push_back(std::move(o));
    }
    std::string body = cg_.emit(outs);
    for (std::size_t at; (at = body.find("[-1]")) != std::string::npos;) body.erase(at, 4);
    out_.flops[where] += cg_.last_flops();
    std::string r;
    std::istringstream in(body);
    for (std::string line; std::getline(in, line);) r += indent + line + "\n";
    return r;
  }

  // Field values at a node from the table and q, u (only those `uses` reads); `kernel` names
  // the block's operations in EmittedKernelSet::flops ("<kernel> fields").
  std::string fields_for(const std::vector<ex>& uses, bool rates_from_Fk, const std::string& kernel);
  // The loads' points: the torque's section at dT and the force's point at dR (F and F_k there;
  // with `second`, H at dR too, for the Jacobians), as far as `uses` needs them.
  std::string load_points(const std::vector<ex>& uses, bool second);
  // One node of a Jacobian kernel: fields, the forcing's terms where read, the stages' locals that
  // the densities read (directly or through a later stage), the densities.
  std::string jacobian_node(const Entries& finals, const std::string& kernel);
  // A pattern declaration and its fk_pattern value.
  void pattern(const std::string& name, int rows, int cols, const std::vector<int>& entries);

  // ---------------------------------------------------------------- steps

  void select_parameters();
  void select_system_parameters();
  void select_damping_parameters();
  void select_node_properties(const std::string& where, double at, const char* location = "FK_LOCATION_L");
  void register_node_properties();
  bool is_node_property(const ex& sym) const;
  void register_damping_variables();
  std::vector<std::pair<symbol, ex>> damping_fields() const;
  // A point's field values and rates as mode sums of its factor symbols (s = sum_i phi1_i q1_i,
  // ..., Fd = sum_k F_k q2dot_k): the one spelling for the node loops and the tip's point.
  struct FieldSums {
    ex s = 0, s1 = 0, s2 = 0, u2 = 0, w = 0, w2 = 0, sd = 0, s1d = 0, s2d = 0, u2d = 0, wd = 0, w2d = 0, Fd = 0;
  };
  FieldSums field_sums(const PointSymbols& p) const;
  // The tip body (issue 27): its locals, its point's field values at L after a node loop (which
  // kernel says how F, F_k, G and their derivatives get there), a stage of its Jacobian's locals.
  enum class TipKernel { mass, forcing, forcing_jacobian, mass_jacobian, outputs };
  void register_tip_variables();
  std::string tip_point_text(TipKernel kernel);
  std::string tip_stage(const std::vector<JacobianLocal>& locals, const std::string& where);
  std::string tip_mass_jacobian(const std::vector<symbol>& dacc);
  // A distributed load (issue 27): its rule's node values in p, its tables' layout and the
  // constants kernel's code that fills them, its loops after the forcing's and the Jacobian's.
  void select_distributed_parameters();
  void emit_distributed();
  std::string distributed_loop(bool jacobian);
  int distributed_tables() const {
    return spec_.loads.distributed
               ? 2 * N_outer_ * (2 + 3 * m_ + 3 * nb_ + (spec_.taper ? 3 : 0) + (precomputed_ ? nb_ * (nb_ + 1) / 2 : 0)) +
                     2 * N_outer_ * N_inner_ * (1 + nb_)
               : 0;
  }
  std::string mass_store(const std::string& sums);
  void register_variables();
  void emit_cumulative_pass();
  void emit_mass();
  void emit_forcing();
  void emit_mass_forcing();
  void emit_loads();
  void emit_jacobians();
  void emit_jacobians_lanes();
  void emit_modal_form();
  void emit_outputs();
  void emit_mass_outputs(const ex& energy_density, const ex& u2L, const ex& sL);
  void emit_kinematics();
  void emit_patterns();
  void emit_metadata();
  void emit_header();

  // The default orders, the variant's own law and measures and quadrature integrals: the
  // identity's own name and hash (the runtime's cache and registry know them).
  bool default_orders() const {
    return spec_.outer_order == 0 && spec_.inner_order == 0 && spec_.force_order == 0;
  }
  bool same_law() const {
    const FieldSpec standard = field_spec(id_);
    return spec_.foreshortening == standard.foreshortening && spec_.strain == standard.strain;
  }
  bool standard_law() const { return same_law() && !modal_; }
  bool standard() const { return default_orders() && standard_law(); }
  std::string law_text() const;
  std::string variation() const;
  // A variation's hash and name are the identity's (model_id: variation_hash, variation_symbol_prefix).
  std::string hash() const { return variation_hash(id_, variation()); }
  std::string model_name() const { return variation_symbol_prefix(id_, variation()); }
  int n_tables() const {
    const int pairs = nb_ * (nb_ + 1) / 2;
    return N_outer_ * (2 + 3 * m_ + 3 * nb_ + (spec_.taper ? 3 : 0) + (precomputed_ ? pairs : 0)) +
           (N_outer_ + 1) * N_inner_ * (1 + nb_) + N_force_ * (1 + nb_) + (precomputed_ ? 2 * pairs : 0) + 1 +
           distributed_tables();
  }
  int n_constants() const { return cg_.n_constants() + n_tables() + modal_code_.n_constants; }

  const ModelId& id_;
  const FieldSpec& spec_;
  const clock::time_point t0_;
  const FieldDerivation d_;
  const FieldJacobian jac_;
  const clock::time_point t1_;
  const PointSymbols& P_;
  const int n_, m_, nb_;
  const bool torque_, force_;
  const int N_outer_, N_inner_, N_force_;
  const GaussRule &outer_, &inner_;
  const bool exact_law_, exact_measure_, precomputed_, modal_;
  const symbol W_;  // the node's weight (m), a local of the loops

  CodeGen cg_;
  std::vector<ParamRow> params_;
  int outer_values_ = 0;                             // where the node values start in p
  int dist_values_ = 0, dist_from_ = 0, dist_to_ = 0;  // the distributed rule's values, dD0, dD1 in p
  std::vector<symbol> stretch_at_L_, bending_at_L_;  // point values at the right end
  std::vector<symbol> acc_, acc_out_;                // the forcing's and the outputs' node sums
  std::vector<std::vector<symbol>> pair_sym_;        // the tabulated I_jk, j <= k
  std::vector<int> upper_, lower_, mass_pattern_;    // M's stored entries (upper, mirrored) and pattern
  std::vector<ex> mass_uses_;                        // M's densities, in upper_'s order
  Entries terms_;                                    // the forcing's terms A1, A2, E_* at a node
  std::vector<ex> term_uses_;                        // what the forcing's node code reads
  Entries force_entries_;                            // the forcing's node sums
  GiNaC::exmap load_x_;                              // x at the loads' points: dT, dR
  ModalCode modal_code_;
  TemplateValues values_;
  EmittedKernelSet out_;
};

// Step 1. Properties, point values, node values, in the constants kernel's order.
void FieldSetEmitter::select_parameters() {
  for (const symbol& p : {d_.rho, d_.EA, d_.EI, d_.L, d_.dT, d_.dR})
    params_.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
  select_system_parameters();
  auto point = [&](const symbol& sym, int field, int mode, int der, const char* loc, const char* where) {
    params_.push_back({factor_name(field, mode, der) + "(" + where + ")", "FK_PARAM_POINT_VALUE", loc, field,
                       mode, der, 0, sym});
  };
  if (torque_) {
    for (int i = 0; i < m_; ++i) point(d_.torque_point.phi1[1][i], 1, i + 1, 1, "FK_LOCATION_TORQUE", "dT");
    for (int k = 0; k < nb_; ++k) point(d_.torque_point.phi2[1][k], 2, k + 1, 1, "FK_LOCATION_TORQUE", "dT");
  }
  if (force_) {
    for (int i = 0; i < m_; ++i) point(d_.force_point.phi1[0][i], 1, i + 1, 0, "FK_LOCATION_FORCE", "dR");
    for (int k = 0; k < nb_; ++k) point(d_.force_point.phi2[0][k], 2, k + 1, 0, "FK_LOCATION_FORCE", "dR");
  }
  // The right end (outputs): symbols of their own.
  for (int i = 0; i < m_; ++i) {
    stretch_at_L_.push_back(spec_.tip ? d_.tip_point.phi1[0][i]
                                      : symbol("s" + std::to_string(i + 1) + "(L)"));
    point(stretch_at_L_.back(), 1, i + 1, 0, "FK_LOCATION_L", "L");
  }
  for (int k = 0; k < nb_; ++k) {
    bending_at_L_.push_back(spec_.tip ? d_.tip_point.phi2[0][k]
                                      : symbol("b" + std::to_string(k + 1) + "(L)"));
    point(bending_at_L_.back(), 2, k + 1, 0, "FK_LOCATION_L", "L");
  }
  outer_values_ = static_cast<int>(params_.size());
  auto node_value = [&](const std::string& where, int field, int mode, int der, const char* loc, double at) {
    params_.push_back({factor_name(field, mode, der) + "(" + where + ")", "FK_PARAM_NODE_VALUE", loc, field,
                       mode, der, at, ex()});
  };
  for (int g = 0; g < N_outer_; ++g) {
    const std::string where = "outer node " + std::to_string(g + 1);
    for (int der = 0; der < 3; ++der)
      for (int i = 0; i < m_; ++i) node_value(where, 1, i + 1, der, "FK_LOCATION_L", outer_.node[g]);
    for (int der = 0; der < 3; ++der)
      for (int k = 0; k < nb_; ++k) node_value(where, 2, k + 1, der, "FK_LOCATION_L", outer_.node[g]);
    select_node_properties(where, outer_.node[g]);
  }
  for (int panel = 0; panel <= N_outer_; ++panel) {
    const double a = panel == 0 ? 0.0 : outer_.node[panel - 1];
    const double b = panel == N_outer_ ? 1.0 : outer_.node[panel];
    for (int i = 0; i < N_inner_; ++i) {
      const std::string where = "panel " + std::to_string(panel + 1) + " point " + std::to_string(i + 1);
      for (int k = 0; k < nb_; ++k)
        node_value(where, 2, k + 1, 1, "FK_LOCATION_L", a + (b - a) * inner_.node[i]);
    }
  }
  if (force_) {
    const GaussRule& fr = gauss_legendre(N_force_);
    for (int i = 0; i < N_force_; ++i)
      for (int k = 0; k < nb_; ++k)
        node_value("force node " + std::to_string(i + 1), 2, k + 1, 1, "FK_LOCATION_FORCE", fr.node[i]);
  }
  select_distributed_parameters();
}

// The distributed load's rules: the outer rule's nodes over [0, dD1] and over [0, dD0] (the span's
// integral is their difference), each with the inner points of its own cumulative pass (panels
// [0, x_1], ..., [x_{N-1}, x_N]); node values as the outer nodes', then the inner points' slopes.
void FieldSetEmitter::select_distributed_parameters() {
  if (!spec_.loads.distributed) return;
  dist_values_ = static_cast<int>(params_.size());
  const char* locations[2] = {"FK_LOCATION_SPAN_TO", "FK_LOCATION_SPAN_FROM"};
  auto node_value = [&](const std::string& where, int field, int mode, int der, const char* loc, double at) {
    params_.push_back({factor_name(field, mode, der) + "(" + where + ")", "FK_PARAM_NODE_VALUE", loc, field,
                       mode, der, at, ex()});
  };
  for (int rule = 0; rule < 2; ++rule)
    for (int g = 0; g < N_outer_; ++g) {
      const std::string where = std::string(rule ? "dD0" : "dD1") + " node " + std::to_string(g + 1);
      for (int der = 0; der < 3; ++der)
        for (int i = 0; i < m_; ++i) node_value(where, 1, i + 1, der, locations[rule], outer_.node[g]);
      for (int der = 0; der < 3; ++der)
        for (int k = 0; k < nb_; ++k) node_value(where, 2, k + 1, der, locations[rule], outer_.node[g]);
      // A tapered set's rows are longer by rho, EA, EI (the distributed density reads none of them).
      select_node_properties(where, outer_.node[g], locations[rule]);
    }
  for (int rule = 0; rule < 2; ++rule)
    for (int g = 0; g < N_outer_; ++g) {
      const double a = g == 0 ? 0.0 : outer_.node[g - 1], b = outer_.node[g];
      for (int i = 0; i < N_inner_; ++i) {
        const std::string where = std::string(rule ? "dD0" : "dD1") + " panel " + std::to_string(g + 1) +
                                  " point " + std::to_string(i + 1);
        for (int k = 0; k < nb_; ++k)
          node_value(where, 2, k + 1, 1, locations[rule], a + (b - a) * inner_.node[i]);
      }
    }
}

// Issue 27's properties, only when the model carries them (the shipped sets' bytes unchanged):
// gravity's gx, gy (the names the runtime's parameter_value and the truncated sets use).
// The hub's m_hub, J_hub, r_hub likewise.
void FieldSetEmitter::select_system_parameters() {
  if (spec_.loads.gravity)
    for (const symbol& p : {d_.gx, d_.gy})
      params_.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
  if (spec_.hub)
    for (const symbol& p : {d_.m_hub, d_.J_hub, d_.r_hub})
      params_.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
  // A distributed load's span [dD0, dD1].
  if (spec_.loads.distributed) {
    dist_from_ = static_cast<int>(params_.size());
    dist_to_ = dist_from_ + 1;
    for (const symbol& p : {d_.dD0, d_.dD1})
      params_.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
  }
  // The tip body's m_tip, J_tip, e_tip and the mode slopes at L (its section's direction).
  if (spec_.tip) {
    for (const symbol& p : {d_.m_tip, d_.J_tip, d_.e_tip})
      params_.push_back({p.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, p});
    for (int i = 0; i < m_; ++i)
      params_.push_back({factor_name(1, i + 1, 1) + "(L)", "FK_PARAM_POINT_VALUE", "FK_LOCATION_L", 1, i + 1,
                         1, 0, d_.tip_point.phi1[1][i]});
    for (int k = 0; k < nb_; ++k)
      params_.push_back({factor_name(2, k + 1, 1) + "(L)", "FK_PARAM_POINT_VALUE", "FK_LOCATION_L", 2, k + 1,
                         1, 0, d_.tip_point.phi2[1][k]});
  }
  select_damping_parameters();
}

// Damping (issue 27, docs/damping.md): eta_KV and c2_1..c2_mu2, the truncated sets' names (the
// runtime's parameter_value and set_modal_dashpots serve both), only when the model carries it.
void FieldSetEmitter::select_damping_parameters() {
  if (!spec_.damping) return;
  params_.push_back({d_.eta_KV.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, d_.eta_KV});
  for (const symbol& c : d_.c2)
    params_.push_back({c.get_name(), "FK_PARAM_PROPERTY", "FK_LOCATION_NONE", 0, 0, 0, 0, c});
}

// A tapered beam (issue 27, docs/tapered.md): rho(x), EA(x), EI(x) at each outer node, node values
// of the property fields (the runtime's factor_value evaluates the scene's tables there), after
// the node's mode factors; the densities read them from the node table instead of the properties.
void FieldSetEmitter::select_node_properties(const std::string& where, double at, const char* location) {
  if (!spec_.taper) return;
  const std::pair<const char*, int> props[] = {
      {"rho", FK_FIELD_RHO}, {"EA", FK_FIELD_EA}, {"EI", FK_FIELD_EI}};
  for (const auto& [name, field] : props)
    params_.push_back({std::string(name) + "(" + where + ")", "FK_PARAM_NODE_VALUE", location, field, 0, 0, at,
                       ex()});
}

bool FieldSetEmitter::is_node_property(const ex& sym) const {
  return spec_.taper && (sym == d_.rho || sym == d_.EA || sym == d_.EI);
}

void FieldSetEmitter::register_node_properties() {
  if (!spec_.taper) return;
  const int at = 2 + 3 * m_ + 3 * nb_;
  local(d_.rho, "nd[" + std::to_string(at) + "]");
  local(d_.EA, "nd[" + std::to_string(at + 1) + "]");
  local(d_.EI, "nd[" + std::to_string(at + 2) + "]");
}

// The node's strain rates the dissipation density reads (locals of the node loops).
void FieldSetEmitter::register_damping_variables() {
  if (!spec_.damping) return;
  local(d_.s1d, "s1d");
  local(d_.s2d, "s2d");
  local(d_.w2d, "w2d");
}

// Their values at a node from the table and u (fields_for declares those a block reads).
std::vector<std::pair<symbol, ex>> FieldSetEmitter::damping_fields() const {
  if (!spec_.damping) return {};
  const FieldSums f = field_sums(P_);
  return {{d_.s1d, f.s1d}, {d_.s2d, f.s2d}, {P_.wd, f.wd}, {d_.w2d, f.w2d}};
}

FieldSetEmitter::FieldSums FieldSetEmitter::field_sums(const PointSymbols& p) const {
  FieldSums f;
  for (int i = 0; i < m_; ++i) {
    f.s += p.phi1[0][i] * d_.q1[i];
    f.s1 += p.phi1[1][i] * d_.q1[i];
    f.s2 += p.phi1[2][i] * d_.q1[i];
    f.sd += p.phi1[0][i] * d_.q1d[i];
    f.s1d += p.phi1[1][i] * d_.q1d[i];
    f.s2d += p.phi1[2][i] * d_.q1d[i];
  }
  for (int k = 0; k < nb_; ++k) {
    f.u2 += p.phi2[0][k] * d_.q2[k];
    f.w += p.phi2[1][k] * d_.q2[k];
    f.w2 += p.phi2[2][k] * d_.q2[k];
    f.u2d += p.phi2[0][k] * d_.q2d[k];
    f.wd += p.phi2[1][k] * d_.q2d[k];
    f.w2d += p.phi2[2][k] * d_.q2d[k];
    f.Fd += p.Fk[k] * d_.q2d[k];
  }
  return f;
}

// The stores of M: node sums mirrored; with a hub, its constant mass added to each entry it has
// (hoisted into the constants by the code generator), through the printer. `sums` spells the
// node sums (acc or macc).
std::string FieldSetEmitter::mass_store(const std::string& sums) {
  std::ostringstream o;
  if (!spec_.hub && !spec_.tip) {
    for (std::size_t j = 0; j < upper_.size(); ++j) {
      o << "  M[" << upper_[j] << "] = " << sums << "[" << j << "];\n";
      if (lower_[j] != upper_[j]) o << "  M[" << lower_[j] << "] = " << sums << "[" << j << "];\n";
    }
    return o.str();
  }
  Entries e;
  std::set<int> stored;
  for (std::size_t j = 0; j < upper_.size(); ++j) {
    const int r = upper_[j] % n_, c = upper_[j] / n_;
    const symbol sum(sums + "_store" + std::to_string(j));
    local(sum, sums + "[" + std::to_string(j) + "]");
    const ex value = (sum + d_.hub_mass[r][c] + d_.tip_mass[r][c]).expand();
    e.emplace_back("M[" + std::to_string(upper_[j]) + "]", value);
    if (lower_[j] != upper_[j]) e.emplace_back("M[" + std::to_string(lower_[j]) + "]", value);
    stored.insert(upper_[j]);
  }
  for (int c = 0; c < n_; ++c)
    for (int r = 0; r <= c; ++r)
      if ((!d_.hub_mass[r][c].is_zero() || !d_.tip_mass[r][c].is_zero()) && !stored.count(r + n_ * c))
        throw StructureError("field model hub or tip body",
                             "the body's mass falls on an entry the beam's M does not store");
  const std::string tip = spec_.tip ? tip_point_text(TipKernel::mass) : "";
  return "  {\n" + tip + block("mass store", e, "  ") + "  }\n";
}

// Step 2. The code generator's variables, in registration order (CodeGen's Horner policy), spelled
// as the template spells them.
void FieldSetEmitter::register_variables() {
  register_rigid_variables(cg_, d_, n_);
  // acc: the forcing's node sums; acc_out: the outputs' (kinetic energy, momentum a1, a2,
  // angular momentum about O, strain energy).
  for (int r = 0; r < n_; ++r) acc_.emplace_back("acc" + std::to_string(r));
  for (int j = 0; j < 5; ++j) acc_out_.emplace_back("accout" + std::to_string(j));
  for (const auto& [sym, name] : std::vector<std::pair<symbol, std::string>>{{d_.A1, "A1"},
                                                                             {d_.A2, "A2"},
                                                                             {d_.E_s1, "E_s1"},
                                                                             {d_.E_s2, "E_s2"},
                                                                             {d_.E_w, "E_w"},
                                                                             {d_.E_w2, "E_w2"}})
    local(sym, name);
  for (int r = 0; r < n_; ++r) local(acc_[r], "acc[" + std::to_string(r) + "]");
  for (int j = 0; j < 5; ++j) local(acc_out_[j], "acc[" + std::to_string(j) + "]");
  auto point_locals = [&](const PointSymbols& p, const std::string& tag) {
    const std::vector<std::pair<symbol, std::string>> names = {
        {p.s, "s"},   {p.s1, "s1"},   {p.s2, "s2"}, {p.u2, "u2"}, {p.w, "w"},   {p.w2, "w2"},
        {p.sd, "sd"}, {p.u2d, "u2d"}, {p.wd, "wd"}, {p.F, "F"},   {p.Fd, "Fd"}, {p.G, "G"}};
    for (const auto& [sym, name] : names) local(sym, name + tag);
    for (int k = 0; k < nb_; ++k) local(p.Fk[k], "Fk" + tag + "[" + std::to_string(k) + "]");
    local(p.c, "sq" + tag);
    local(p.ic, "isq" + tag);
    local(p.nr, "nrm" + tag);
    local(p.inr, "inrm" + tag);
  };
  point_locals(d_.node, "");
  local(W_, "W");
  // Precomputed inner integrals I_jk (j <= k), read from a row of the table.
  pair_sym_.assign(nb_, {});
  for (int k = 0, idx = 0; k < nb_; ++k)
    for (int j = 0; j <= k; ++j, ++idx) {
      pair_sym_[k].emplace_back("I" + std::to_string(j) + "_" + std::to_string(k));
      local(pair_sym_[k].back(), "pairs[" + std::to_string(idx) + "]");
    }
  point_locals(d_.torque_point, "T");
  point_locals(d_.force_point, "R");
  if (spec_.tip) {
    point_locals(d_.tip_point, "C");
    register_tip_variables();
  }
  // The node table: x, W, phi1 (d = 0..2), phi2 (d = 0..2).
  local(P_.x, "nd[0]");
  for (int der = 0; der < 3; ++der)
    for (int i = 0; i < m_; ++i) local(P_.phi1[der][i], "nd[" + std::to_string(2 + der * m_ + i) + "]");
  for (int der = 0; der < 3; ++der)
    for (int k = 0; k < nb_; ++k)
      local(P_.phi2[der][k], "nd[" + std::to_string(2 + 3 * m_ + der * nb_ + k) + "]");
  for (int i = 0; i < n_ - 3; ++i)
    cg_.add_variable(d_.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::elastic, ""});
  register_node_properties();
  for (int i = 0; i < n_ - 3; ++i)
    cg_.add_variable(d_.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::elastic, ""});
  for (std::size_t i = 0; i < params_.size(); ++i)
    if (!params_[i].sym.is_zero() && is_a<symbol>(params_[i].sym) && !is_node_property(params_[i].sym))
      cg_.add_variable(params_[i].sym, {"p[" + std::to_string(i) + "]", VarClass::parameter, ""});
  register_damping_variables();
}

// Step 3. The nested integrals: the quadratic law's from the tabulated I_jk (straight-line), the
// others' densities at a point of the cumulative pass (w, wd are the loop's locals).
void FieldSetEmitter::emit_cumulative_pass() {
  value("inner_aux") =
      exact_law_
          ? "      const double cw = 1.0 - w * w;\n"
            "      if (!(cw > 0)) return FK_OUT_OF_DOMAIN;  // |u2'| >= 1: the section turned past 90 deg\n"
            "      const double sq = std::sqrt(cw), isq = 1.0 / sq;\n"
            "      (void)sq;\n"
          : "";
  value("precomputed_inner") = precomputed_ ? "true" : "false";
  // The quadratic law: F_k = sum_j I_jk q2_j, F = sum_k q2_k F_k / 2, G = sum_jk I_jk q2dot_j q2dot_k.
  Entries e;
  auto I = [&](int j, int k) { return ex(j <= k ? pair_sym_[k][j] : pair_sym_[j][k]); };
  ex Fsum = 0, Gsum = 0;
  for (int k = 0; k < nb_; ++k) {
    ex Fk = 0;
    for (int j = 0; j < nb_; ++j) {
      Fk += I(j, k) * d_.q2[j];
      Gsum += I(j, k) * d_.q2d[j] * d_.q2d[k];
    }
    e.emplace_back("Fk[" + std::to_string(k) + "]", Fk);
    Fsum += Fk * d_.q2[k];
  }
  e.emplace_back("F", (Fsum / 2).expand());
  Entries er = e;
  er.emplace_back("G", Gsum.expand());
  value("nested_without_rates") = precomputed_ ? block("nested integrals", e, "      ") : "";
  value("nested_with_rates") = precomputed_ ? block("nested integrals", er, "      ") : "";
  value("inner_densities") = block("cumulative pass",
                                   {{"f_value", d_.foreshortening},
                                    {"f_slope", d_.foreshortening_slope},
                                    {"f_rate", d_.foreshortening_rate},
                                    {"f_curv", jac_.foreshortening_curvature},
                                    {"f_rate_w", jac_.rate_slope},
                                    {"f_rate_wd", jac_.rate_speed}},
                                   "      ");
}

std::string FieldSetEmitter::fields_for(const std::vector<ex>& uses, bool rates_from_Fk,
                                        const std::string& kernel) {
  const std::set<ex, ex_is_less> used = symbols_of(uses);
  Entries e;
  const FieldSums f = field_sums(P_);
  const ex& Fd = f.Fd;
  std::vector<std::pair<symbol, ex>> all = {{P_.s, f.s}, {P_.s1, f.s1}, {P_.s2, f.s2}, {P_.u2, f.u2},
                                            {P_.w, f.w},  {P_.w2, f.w2}, {P_.sd, f.sd}, {P_.u2d, f.u2d}};
  for (const auto& rate : damping_fields()) all.push_back(rate);
  std::string decl;
  // Aux quantities pull in the fields they are made of.
  const bool need_sq = used.count(P_.c) || used.count(P_.ic) || used.count(P_.nr) || used.count(P_.inr);
  const bool need_nr = used.count(P_.nr) || used.count(P_.inr);
  for (const auto& [sym, val] : all) {
    const bool base = (sym == P_.w && need_sq) || (sym == P_.s1 && need_nr) || (sym == P_.w && need_nr);
    if (!used.count(sym) && !base) continue;
    decl += "    double " + sym.get_name() + " = 0;\n";
    e.emplace_back(sym.get_name(), val);
  }
  if (rates_from_Fk && used.count(P_.Fd)) {
    decl += "    double Fd = 0;\n";
    e.emplace_back("Fd", Fd);
  }
  std::string text = decl;
  if (!e.empty()) text += "    {\n" + block(kernel + " fields", e, "    ") + "    }\n";
  if (need_sq && exact_law_) {
    text +=
        "    const double cw = 1.0 - w * w;\n"
        "    if (!(cw > 0)) return FK_OUT_OF_DOMAIN;\n"
        "    const double sq = std::sqrt(cw), isq = 1.0 / sq;\n"
        "    (void)sq;\n"
        "    (void)isq;\n";
  }
  if (need_nr && exact_measure_) {
    text += "    double rr = 0;\n    {\n" + block("node stretch", {{"rr", d_.stretch_squared}}, "    ") +
            "    }\n";
    text +=
        "    const double nrm = std::sqrt(rr), inrm = 1.0 / nrm;\n"
        "    (void)nrm;\n"
        "    (void)inrm;\n";
  }
  return text;
}

void FieldSetEmitter::pattern(const std::string& name, int rows, int cols, const std::vector<int>& entries) {
  std::string list;
  for (std::size_t i = 0; i < entries.size(); ++i) list += (i ? ", " : "") + std::to_string(entries[i]);
  value("pattern_decls") += "const int fk_pattern_" + name + "[] = {" + list + "};\n";
  value("pattern_" + name) = "{" + std::to_string(rows) + ", " + std::to_string(cols) + ", " +
                             std::to_string(entries.size()) + ", fk_pattern_" + name + "}";
}

// Step 4. M = sum over the nodes of W rho v_r . v_s: its upper triangle's node sums, mirrored.
void FieldSetEmitter::emit_mass() {
  Entries entries;
  for (int s = 0; s < n_; ++s)
    for (int r = 0; r <= s; ++r) {
      const ex e = d_.mass_density[r][s];
      // An entry the beam lacks but the tip body has (a stretch speed turns the end section) is
      // stored too, its node sum zero.
      if (e.is_zero() && (!spec_.tip || d_.tip_mass[r][s].is_zero())) continue;
      // acc[j] += W * density: the weight folded into the printed sum.
      const symbol sum("macc" + std::to_string(upper_.size()));
      local(sum, "acc[" + std::to_string(upper_.size()) + "]");
      if (!e.is_zero())
        entries.emplace_back("acc[" + std::to_string(upper_.size()) + "]", (sum + W_ * e).expand());
      upper_.push_back(r + n_ * s);
      lower_.push_back(s + n_ * r);
      mass_uses_.push_back(e);
    }
  value("mass_nnz") = std::to_string(upper_.size());
  value("mass_fields") = fields_for(mass_uses_, false, "mass");
  value("mass_densities") = block("mass", entries, "    ");
  for (std::size_t j = 0; j < upper_.size(); ++j) {
    mass_pattern_.push_back(upper_[j]);
    if (lower_[j] != upper_[j]) mass_pattern_.push_back(lower_[j]);
  }
  value("mass_store") = mass_store("acc");
  std::sort(mass_pattern_.begin(), mass_pattern_.end());
  value("pattern_decls") = "";
  pattern("mass", n_, n_, mass_pattern_);
}

// Step 5. The forcing's span part: the remainder and the energy gradient at the node (its terms),
// then the densities -rho a_rem . v_r - dU/dq_r.
void FieldSetEmitter::emit_forcing() {
  terms_ = {{"A1", d_.remainder_a1},         {"A2", d_.remainder_a2},        {"E_s1", d_.energy_gradient[0]},
            {"E_s2", d_.energy_gradient[1]}, {"E_w", d_.energy_gradient[2]}, {"E_w2", d_.energy_gradient[3]}};
  if (m_ == 0) terms_.erase(terms_.begin() + 2, terms_.begin() + 4);  // no stretch: E_s1, E_s2 unused
  for (const auto& [s, e] : terms_) term_uses_.push_back(e);
  for (int r = 0; r < n_; ++r) {
    const ex e = (d_.inertia_force_density[r] + d_.elastic_force_density[r]).expand();
    term_uses_.push_back(e);
    if (!e.is_zero())
      force_entries_.emplace_back("acc[" + std::to_string(r) + "]", (acc_[r] + W_ * e).expand());
  }
  value("forcing_fields") = fields_for(term_uses_, true, "forcing");
  value("forcing_terms") = block("forcing terms", terms_, "    ");
  value("forcing_densities") = block("forcing", force_entries_, "    ");
}

// Step 6. Mass and forcing in one loop (the combined kernel mass_forcing): the nested integrals,
// the node's fields and the forcing's terms once a node, and the mass and forcing densities in
// one scope, so that the subexpressions they have in common are computed once. The mass's node
// sums are macc here (acc is the forcing's).
void FieldSetEmitter::emit_mass_forcing() {
  Entries entries;
  for (std::size_t j = 0; j < mass_uses_.size(); ++j) {
    const std::string spelling = "macc[" + std::to_string(j) + "]";
    const symbol sum("fused_macc" + std::to_string(j));
    local(sum, spelling);
    if (!mass_uses_[j].is_zero()) entries.emplace_back(spelling, (sum + W_ * mass_uses_[j]).expand());
  }
  entries.insert(entries.end(), force_entries_.begin(), force_entries_.end());
  std::vector<ex> uses = mass_uses_;
  uses.insert(uses.end(), term_uses_.begin(), term_uses_.end());
  value("mass_forcing_fields") = fields_for(uses, true, "mass and forcing");
  value("mass_forcing_densities") = block("mass and forcing", entries, "    ");
  value("mass_forcing_store") = mass_store("macc");
  value("mass_forcing_fields_lanes") = lane_text(value("mass_forcing_fields"));
  value("forcing_terms_lanes") = lane_text(value("forcing_terms"));
  value("mass_forcing_densities_lanes") = lane_text(value("mass_forcing_densities"));
  value("inner_aux_lanes") = lane_text(value("inner_aux"));
  value("inner_densities_lanes") = lane_text(value("inner_densities"));
  value("nested_with_rates_lanes") = lane_text(value("nested_with_rates"));
  value("nested_without_rates_lanes") = lane_text(value("nested_without_rates"));
}

std::string FieldSetEmitter::load_points(const std::vector<ex>& uses, bool second) {
  std::string text;
  const std::set<ex, ex_is_less> used = symbols_of(uses);
  if (torque_) {
    const PointSymbols& Tp = d_.torque_point;
    ex s1 = 0, w = 0;
    for (int i = 0; i < m_; ++i) s1 += Tp.phi1[1][i] * d_.q1[i];
    for (int k = 0; k < nb_; ++k) w += Tp.phi2[1][k] * d_.q2[k];
    text +=
        "  double s1T = 0, wT = 0;\n  {\n" + block("torque point", {{"s1T", s1}, {"wT", w}}, "  ") + "  }\n";
    if (exact_law_)
      text +=
          "  const double cwT = 1.0 - wT * wT;\n"
          "  if (!(cwT > 0)) return FK_OUT_OF_DOMAIN;\n"
          "  const double sqT = std::sqrt(cwT), isqT = 1.0 / sqT;\n"
          "  (void)isqT;\n";
    if (used.count(Tp.inr) || used.count(Tp.nr)) {
      const ex r1 = (1 + Tp.s1 - (exact_law_ ? ex(1 - Tp.c) : ex(Tp.w * Tp.w / 2))).expand();
      text += "  double rrT = 0;\n  {\n" +
              block("torque stretch", {{"rrT", (r1 * r1 + Tp.w * Tp.w).expand()}}, "  ") +
              "  }\n  const double inrmT = 1.0 / std::sqrt(rrT);\n";
    }
    text += "  (void)s1T;\n";
  }
  if (force_) {
    const PointSymbols& Rp = d_.force_point;
    // At dR = 0 (a force on the left end) F and F_k vanish: no pass.
    if (second)
      text +=
          "  double FR = 0, GR = 0, FkR[kBending] = {}, HRl[kPairs] = {};\n"
          "  if (c[kForceLength] != 0 &&\n"
          "      nested_sum<true>(c + kForceTable, kForce, c + kEndPairs + kPairs, q, FR, FkR, GR, HRl) != "
          "FK_OK)\n"
          "    return FK_OUT_OF_DOMAIN;\n"
          "  const double* HR = kPrecomputed ? c + kEndPairs + kPairs : HRl;\n"
          "  (void)HR;\n";
    else
      text +=
          "  double FR = 0, GR = 0, FkR[kBending] = {};\n"
          "  if (c[kForceLength] != 0 &&\n"
          "      nested_sum<false>(c + kForceTable, kForce, c + kEndPairs + kPairs, q, FR, FkR, GR) != "
          "FK_OK)\n"
          "    return FK_OUT_OF_DOMAIN;\n";
    ex s = 0, u2 = 0;
    for (int i = 0; i < m_; ++i) s += Rp.phi1[0][i] * d_.q1[i];
    for (int k = 0; k < nb_; ++k) u2 += Rp.phi2[0][k] * d_.q2[k];
    text +=
        "  double sR = 0, u2R = 0;\n  {\n" + block("force point", {{"sR", s}, {"u2R", u2}}, "  ") + "  }\n";
    text += "  (void)sR;\n  (void)u2R;\n";
  }
  return text;
}

// Step 7. The loads' generalized active forces at their points: f = acc + F_active.
void FieldSetEmitter::emit_loads() {
  // x at the force's point is dR, at the torque's dT: properties.
  load_x_ = {{d_.force_point.x, d_.dR}, {d_.torque_point.x, d_.dT}};
  std::string text =
      load_points(d_.active_force, false) + (spec_.tip ? tip_point_text(TipKernel::forcing) : "");
  Entries fin;
  for (int r = 0; r < n_; ++r)
    fin.emplace_back(
        "f[" + std::to_string(r) + "]",
        (acc_[r] + d_.active_force[r].subs(load_x_) + d_.hub_force[r] + d_.tip_force[r]).expand());
  text += "  {\n" + block("forcing loads", fin, "  ") + "  }\n";
  value("forcing_loads") = text;
}

std::string FieldSetEmitter::jacobian_node(const Entries& finals, const std::string& kernel) {
  auto scalar = [](const JacobianLocal& l) { return l.array + std::to_string(l.index); };
  std::vector<ex> uses;
  for (const auto& [spelling, e] : finals) uses.push_back(e);
  std::set<ex, ex_is_less> used = symbols_of(uses);
  Entries stage[2];
  for (int st = 1; st >= 0; --st) {
    for (const JacobianLocal& l : st == 1 ? jac_.second : jac_.first)
      if (used.count(l.sym)) {
        stage[st].emplace_back(scalar(l), l.value);
        uses.push_back(l.value);
      }
    used = symbols_of(uses);
  }
  const bool need_terms = used.count(d_.A1) || used.count(d_.A2) || used.count(d_.E_s1) ||
                          used.count(d_.E_s2) || used.count(d_.E_w) || used.count(d_.E_w2);
  if (need_terms)
    for (const auto& [name, e] : terms_) uses.push_back(e);
  std::string text = fields_for(uses, true, kernel);
  if (need_terms)
    text += "    double A1 = 0, A2 = 0, E_s1 = 0, E_s2 = 0, E_w = 0, E_w2 = 0;\n    {\n" +
            block("forcing terms", terms_, "    ") +
            "    }\n    (void)A1;\n    (void)A2;\n    (void)E_s1;\n    (void)E_s2;\n    (void)E_w;\n    "
            "(void)E_w2;\n";
  for (int st = 0; st < 2; ++st) {
    if (stage[st].empty()) continue;
    std::string decl;
    for (const auto& [spelling, e] : stage[st]) decl += (decl.empty() ? "" : ", ") + spelling + " = 0";
    text += "    double " + decl + ";\n    {\n" +
            block(kernel + " stage " + std::to_string(st + 1), stage[st], "    ") + "    }\n";
  }
  text += "    {\n" + block(kernel, finals, "    ") + "    }\n";
  return text;
}

// Step 8. The analytic Jacobians (field_jacobian.hpp): the derivative densities integrated by the
// same rule in the node loop, in three stages, then the loads' part at their points.
void FieldSetEmitter::emit_jacobians() {
  for (std::size_t i = 0; i < jac_.H.size(); ++i) local(jac_.H[i], "H[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < jac_.HR.size(); ++i) local(jac_.HR[i], "HR[" + std::to_string(i) + "]");
  for (int k = 0; k < nb_; ++k) {
    local(jac_.GQ[k], "GQ[" + std::to_string(k) + "]");
    local(jac_.GU[k], "GU[" + std::to_string(k) + "]");
  }
  for (int s = 0; s < n_; ++s)
    cg_.add_variable(jac_.a[s], {"a[" + std::to_string(s) + "]", VarClass::outer, ""});
  for (const auto* stage : {&jac_.first, &jac_.second})
    for (const JacobianLocal& l : *stage) local(l.sym, l.array + std::to_string(l.index));
  std::vector<symbol> jacc;
  Entries j_entries, d_entries;
  for (int j = 0; j < 2 * n_; ++j)
    for (int r = 0; r < n_; ++r) {
      const std::string spelling = "jacc[" + std::to_string(r + n_ * j) + "]";
      jacc.emplace_back("jacc" + std::to_string(r + n_ * j));
      local(jacc.back(), spelling);
      if (!jac_.forcing[r][j].is_zero())
        j_entries.emplace_back(spelling, (jacc.back() + W_ * jac_.forcing[r][j]).expand());
    }
  std::vector<symbol> dacc;
  for (int k = 0; k < n_; ++k)
    for (int r = 0; r < n_; ++r) {
      const std::string spelling = "dacc[" + std::to_string(r + n_ * k) + "]";
      dacc.emplace_back("dacc" + std::to_string(r + n_ * k));
      const symbol& sum = dacc.back();
      local(sum, spelling);
      if (!jac_.mass[r][k].is_zero()) d_entries.emplace_back(spelling, (sum + W_ * jac_.mass[r][k]).expand());
    }
  value("forcing_jacobian_node") = jacobian_node(j_entries, "forcing_jacobian");
  value("mass_jacobian_node") = jacobian_node(d_entries, "mass_jacobian");
  value("forcing_jacobian_node_lanes") = lane_text(value("forcing_jacobian_node"));
  value("mass_jacobian_node_lanes") = lane_text(value("mass_jacobian_node"));
  // The loads' part: J = jacc + d(active force)/dx at the points.
  std::vector<ex> load_uses;
  Entries fin;
  for (int j = 0; j < 2 * n_; ++j)
    for (int r = 0; r < n_; ++r) {
      const ex x = j < n_ ? d_.coordinates[j] : d_.speeds[j - n_];
      const ex e =
          (jac_.loads[r][j].subs(load_x_) + d_.hub_force[r].diff(ex_to<symbol>(x)) + jac_.tip_forcing[r][j])
              .expand();
      if (e.is_zero()) continue;
      load_uses.push_back(e);
      fin.emplace_back("J[" + std::to_string(r + n_ * j) + "]", (jacc[r + n_ * j] + e).expand());
    }
  const std::string tip = spec_.tip ? tip_point_text(TipKernel::forcing_jacobian) +
                                          tip_stage(jac_.tip_forcing_first, "forcing_jacobian tip")
                                    : "";
  value("forcing_jacobian_loads") = fin.empty() ? ""
                                                : load_points(load_uses, true) + tip + "  {\n" +
                                                      block("forcing_jacobian loads", fin, "  ") + "  }\n";
  value("mass_jacobian_points") = spec_.tip ? tip_mass_jacobian(dacc) : "";
}

// The tip body's locals: its point's (tip_point, spelled with C, as point_locals), s'dot at L,
// the pass's H, dG/dq2, dG/dq2dot at L, and its Jacobians' stage locals.
void FieldSetEmitter::register_tip_variables() {
  local(d_.tip_s1d, "s1dC");
  for (std::size_t i = 0; i < jac_.HC.size(); ++i) local(jac_.HC[i], "HC[" + std::to_string(i) + "]");
  for (int k = 0; k < nb_; ++k) {
    local(jac_.GQC[k], "GQC[" + std::to_string(k) + "]");
    local(jac_.GUC[k], "GUC[" + std::to_string(k) + "]");
  }
  for (const auto* stage : {&jac_.tip_forcing_first, &jac_.tip_mass_first})
    for (const JacobianLocal& l : *stage) local(l.sym, l.array + std::to_string(l.index));
}

// The tip point's field values after a kernel's node loop: F, F_k, G (and H, dG/dq2, dG/dq2dot
// for the Jacobians) continued over the last panel [x_N, L] (the outputs' loop has done so), the
// mode sums at L, and the auxiliary c = sqrt(1 - u2'^2) (the exact law) and |r'(L)|.
std::string FieldSetEmitter::tip_point_text(TipKernel kernel) {
  const PointSymbols& C = d_.tip_point;
  const bool rates =
      kernel == TipKernel::forcing || kernel == TipKernel::forcing_jacobian || kernel == TipKernel::outputs;
  std::string t =
      "  double FC = F, GC = G, FkC[kBending];\n  for (int k = 0; k < kBending; ++k) FkC[k] = Fk[k];\n";
  switch (kernel) {
    case TipKernel::mass:
      t += "  if (nested<false>(inner, kInner, c + kEndPairs, q, nullptr, FC, FkC, GC) != FK_OK) return "
           "FK_OUT_OF_DOMAIN;\n";
      break;
    case TipKernel::forcing:
      t += "  if (nested<true>(inner, kInner, c + kEndPairs, q, u, FC, FkC, GC) != FK_OK) return "
           "FK_OUT_OF_DOMAIN;\n";
      break;
    case TipKernel::forcing_jacobian:
      t += "  double HCl[kPairs], GQC[kBending], GUC[kBending];\n"
           "  for (int j = 0; j < kPairs; ++j) HCl[j] = Hl[j];\n"
           "  for (int k = 0; k < kBending; ++k) {\n    GQC[k] = GQ[k];\n    GUC[k] = GU[k];\n  }\n"
           "  if (nested<true, true>(inner, kInner, c + kEndPairs, q, u, FC, FkC, GC, HCl, GQC, GUC) != "
           "FK_OK)\n"
           "    return FK_OUT_OF_DOMAIN;\n"
           "  const double* HC = kPrecomputed ? c + kEndPairs : HCl;\n  (void)HC;\n  (void)GQC;\n  "
           "(void)GUC;\n";
      break;
    case TipKernel::mass_jacobian:
      t += "  double HCl[kPairs];\n  for (int j = 0; j < kPairs; ++j) HCl[j] = Hl[j];\n"
           "  if (nested<false, true>(inner, kInner, c + kEndPairs, q, nullptr, FC, FkC, GC, HCl) != FK_OK)\n"
           "    return FK_OUT_OF_DOMAIN;\n"
           "  const double* HC = kPrecomputed ? c + kEndPairs : HCl;\n  (void)HC;\n";
      break;
    case TipKernel::outputs:
      break;  // F, F_k are at L already
  }
  t += "  (void)GC;\n";
  const FieldSums f = field_sums(C);
  Entries e = {{"sC", f.s}, {"s1C", f.s1}, {"u2C", f.u2}, {"wC", f.w}};
  if (rates) e.insert(e.end(), {{"sdC", f.sd}, {"s1dC", f.s1d}, {"u2dC", f.u2d}, {"wdC", f.wd}, {"FdC", f.Fd}});
  std::string decl, voids;
  for (const auto& [name, value] : e) {
    decl += (decl.empty() ? "" : ", ") + name + " = 0";
    voids += "  (void)" + name + ";\n";
  }
  t += "  double " + decl + ";\n  {\n" + block("tip point", e, "  ") + "  }\n" + voids;
  if (exact_law_)
    t += "  const double cwC = 1.0 - wC * wC;\n"
         "  if (!(cwC > 0)) return FK_OUT_OF_DOMAIN;\n"
         "  const double sqC = std::sqrt(cwC), isqC = 1.0 / sqC;\n  (void)sqC;\n  (void)isqC;\n";
  const ex r1 = (1 + C.s1 - (exact_law_ ? ex(1 - C.c) : ex(C.w * C.w / 2))).expand();
  t += "  double rrC = 0;\n  {\n" + block("tip stretch", {{"rrC", (r1 * r1 + C.w * C.w).expand()}}, "  ") +
       "  }\n  const double nrmC = std::sqrt(rrC), inrmC = 1.0 / nrmC;\n  (void)nrmC;\n  (void)inrmC;\n";
  return t;
}

// A stage of the tip's Jacobian locals, declared and printed.
std::string FieldSetEmitter::tip_stage(const std::vector<JacobianLocal>& locals, const std::string& where) {
  if (locals.empty()) return "";
  std::string decl;
  Entries e;
  for (const JacobianLocal& l : locals) {
    const std::string name = l.array + std::to_string(l.index);
    decl += (decl.empty() ? "" : ", ") + name + " = 0";
    e.emplace_back(name, l.value);
  }
  return "  double " + decl + ";\n  {\n" + block(where, e, "  ") + "  }\n";
}

// mass_jacobian's tip part: D = dacc + d(M_tip a)/dq at L, after the node loop.
std::string FieldSetEmitter::tip_mass_jacobian(const std::vector<symbol>& dacc) {
  Entries fin;
  for (int k = 0; k < n_; ++k)
    for (int r = 0; r < n_; ++r)
      if (!jac_.tip_mass[r][k].is_zero())
        fin.emplace_back("D[" + std::to_string(r + n_ * k) + "]",
                         (dacc[r + n_ * k] + jac_.tip_mass[r][k]).expand());
  if (fin.empty()) return "";
  return tip_point_text(TipKernel::mass_jacobian) + tip_stage(jac_.tip_mass_first, "mass_jacobian tip") +
         "  {\n" + block("mass_jacobian tip", fin, "  ") + "  }\n";
}

// A distributed load's loop after the node loop of the forcing (f += its generalized forces) or
// of forcing_jacobian (J += their derivatives): the rule over [0, dD1] with positive weights, then
// over [0, dD0] with negative ones (a pass of its own from 0), the node's fields and the density
// D . v_P,r (or its derivatives, with H at the rule's node) as in the span's loop.
std::string FieldSetEmitter::distributed_loop(bool jacobian) {
  // sin and cos of theta once, before the loop (the printer would declare st, ct in its body).
  const symbol stD(jacobian ? "stDJ" : "stD"), ctD(jacobian ? "ctDJ" : "ctD");
  local(stD, "stD");
  local(ctD, "ctD");
  const GiNaC::exmap trig{{sin(d_.theta), stD}, {cos(d_.theta), ctD}};
  Entries fin;
  std::vector<ex> uses;
  for (int r = 0; r < n_; ++r) {
    if (!jacobian) {
      const symbol sum("fdist" + std::to_string(r));
      local(sum, "f[" + std::to_string(r) + "]");
      if (d_.distributed_density[r].is_zero()) continue;
      const ex e = d_.distributed_density[r].subs(trig);
      fin.emplace_back("f[" + std::to_string(r) + "]", (sum + W_ * e).expand());
      uses.push_back(e);
      continue;
    }
    for (int j = 0; j < 2 * n_; ++j) {
      const symbol sum("Jdist" + std::to_string(r + n_ * j));
      local(sum, "J[" + std::to_string(r + n_ * j) + "]");
      if (jac_.distributed[r][j].is_zero()) continue;
      const ex e = jac_.distributed[r][j].subs(trig);
      fin.emplace_back("J[" + std::to_string(r + n_ * j) + "]", (sum + W_ * e).expand());
      uses.push_back(e);
    }
  }
  std::string t = "  {\n    // the distributed load over [0, dD1] minus [0, dD0]\n"
                  "    const double stD = std::sin(q[kN - 1]), ctD = std::cos(q[kN - 1]);\n"
                  "    (void)stD;\n    (void)ctD;\n";
  t += jacobian ? "    double F = 0, G = 0, Fk[kBending] = {}, Hl[kPairs] = {};\n"
                : "    double F = 0, G = 0, Fk[kBending] = {};\n";
  t += "    const double* inner = c + kDistInner;\n"
       "    for (int g = 0; g < 2 * kDist; ++g, inner += kInner * kPointStride) {\n"
       "      if (g == kDist) {  // [0, dD0]: a pass of its own\n"
       "        F = G = 0;\n"
       "        for (int k = 0; k < kBending; ++k) Fk[k] = 0;\n";
  if (jacobian) t += "        for (int j = 0; j < kPairs; ++j) Hl[j] = 0;\n";
  t += "      }\n      const double* nd = c + kDistTable + g * kOuterStride;\n";
  t += jacobian ? "      if (nested<false, true>(inner, kInner, nd + kPairsAt, q, nullptr, F, Fk, G, Hl) != "
                  "FK_OK)\n"
                  "        return FK_OUT_OF_DOMAIN;\n"
                  "      const double* H = kPrecomputed ? nd + kPairsAt : Hl;\n      (void)H;\n"
                : "      if (nested<false>(inner, kInner, nd + kPairsAt, q, nullptr, F, Fk, G) != FK_OK)\n"
                  "        return FK_OUT_OF_DOMAIN;\n";
  t += "      const double W = nd[1];\n";
  std::string fields = fields_for(uses, true, jacobian ? "distributed jacobian" : "distributed");
  std::string body;
  std::istringstream in(fields);
  for (std::string line; std::getline(in, line);) body += "  " + line + "\n";
  t += body + "      {\n" +
       block(jacobian ? "forcing_jacobian distributed" : "forcing distributed", fin, "        ") +
       "      }\n    }\n  }\n";
  return t;
}

// Step 8b. The distributed load (issue 27): the layout of its tables after the force's, the
// constants kernel's code that fills them (nodes and weights from dD0, dD1, the node values from p,
// the quadratic law's inner integrals I_jk at its nodes), and its loops after the forcing's and the
// forcing Jacobian's node loops (in forcing, mass_forcing and forcing_jacobian alike).
void FieldSetEmitter::emit_distributed() {
  if (!spec_.loads.distributed) return;
  value("modal_layout") +=
      "// The distributed load's rules over [0, dD1] and [0, dD0] (the outer rule's nodes): kDist rows\n"
      "// each as the outer rows (signed weights), then their panels' inner points.\n"
      "constexpr int kDist = kOuter;\n"
      "constexpr int kDistTable = kForceLength + 1;\n"
      "constexpr int kDistInner = kDistTable + 2 * kDist * kOuterStride;\n"
      "constexpr int kDistValues = " +
      std::to_string(dist_values_) +
      ";\n"
      "constexpr int kDistInnerValues = kDistValues + 2 * kDist * kNodeValues;\n";
  value("modal_extent") += " + 2 * kDist * kOuterStride + 2 * kDist * kInner * kPointStride";
  value("modal_constants") +=
      "  {\n"
      "    const double span[2] = {p[" +
      std::to_string(dist_to_) + "], p[" + std::to_string(dist_from_) +
      "]};\n"
      "    for (int rule = 0; rule < 2; ++rule) {\n"
      "      double pairs[kPairs] = {};\n"
      "      (void)pairs;\n"
      "      for (int g = 0; g < kDist; ++g) {\n"
      "        const int index = rule * kDist + g;\n"
      "        double* row = c + kDistTable + index * kOuterStride;\n"
      "        row[0] = kOuterNode[g] * span[rule];\n"
      "        row[1] = (rule == 0 ? 1.0 : -1.0) * kOuterWeight[g] * span[rule];\n"
      "        for (int j = 0; j < kNodeValues; ++j) row[2 + j] = p[kDistValues + index * kNodeValues + j];\n"
      "        const double a = g == 0 ? 0.0 : kOuterNode[g - 1], b = kOuterNode[g];\n"
      "        for (int i = 0; i < kInner; ++i) {\n"
      "          const int point = index * kInner + i;\n"
      "          double* pt = c + kDistInner + point * kPointStride;\n"
      "          pt[0] = kInnerWeight[i] * (b - a) * span[rule];\n"
      "          for (int k = 0; k < kBending; ++k) pt[1 + k] = p[kDistInnerValues + point * kBending + k];\n"
      "        }\n"
      "        if constexpr (kPrecomputed) {\n"
      "          add_pairs(c + kDistInner + index * kInner * kPointStride, kInner, pairs);\n"
      "          for (int j = 0; j < kPairs; ++j) row[kPairsAt + j] = pairs[j];\n"
      "        }\n"
      "      }\n"
      "    }\n"
      "  }\n";
  value("forcing_loads") += distributed_loop(false);
  value("forcing_jacobian_loads") += distributed_loop(true);
}

// Step 8b. The combined jacobians' one loop (the template's jacobians_lanes): the mass's node code
// with vector locals beside the two Jacobians' (no new expressions: the mass's own text).
void FieldSetEmitter::emit_jacobians_lanes() {
  value("mass_fields_lanes") = lane_text(value("mass_fields"));
  value("mass_densities_lanes") = lane_text(value("mass_densities"));
}

// Step 9. The modal form (issue 11's measurement, field_modal.hpp): M and the span part of f as
// polynomials; and which of the template's quadrature loops each kernel keeps.
void FieldSetEmitter::emit_modal_form() {
  if (modal_) {
    const GiNaC::exmap written{{d_.A1, d_.remainder_a1},         {d_.A2, d_.remainder_a2},
                               {d_.E_s1, d_.energy_gradient[0]}, {d_.E_s2, d_.energy_gradient[1]},
                               {d_.E_w, d_.energy_gradient[2]},  {d_.E_w2, d_.energy_gradient[3]}};
    std::vector<ex> forcing_densities;
    if (spec_.integrals != SpanIntegrals::modal_mass)  // modal_mass: f by quadrature
      for (int r = 0; r < n_; ++r)
        forcing_densities.push_back(
            (d_.inertia_force_density[r] + d_.elastic_force_density[r]).subs(written).expand());
    const ModalForm form = modal_form(d_, mass_uses_, forcing_densities);
    std::vector<std::pair<int, int>> store;
    for (std::size_t j = 0; j < upper_.size(); ++j) store.emplace_back(upper_[j], lower_[j]);
    modal_code_ = gen::emit_modal_form(form, n_, store, spec_.integrals == SpanIntegrals::modal_table);
    out_.flops["modal mass"] = static_cast<int>(2 * form.mass_terms() + modal_code_.mass_monomials);
    out_.flops["modal forcing"] = static_cast<int>(2 * form.forcing_terms() + modal_code_.forcing_monomials);
    out_.modal_summary = std::to_string(form.integrals.size()) + " modal integrals, " +
                         std::to_string(form.coefficients.size()) +
                         " coefficients; M(q): " + std::to_string(form.mass_terms()) + " terms in " +
                         std::to_string(modal_code_.mass_monomials) +
                         " built monomials; f: " + std::to_string(form.forcing_terms()) + " terms in " +
                         std::to_string(modal_code_.forcing_monomials) + " built monomials";
  }
  // The quadrature loops of each kernel, or none (a section with an empty list). The modal
  // forms' mass_forcing calls mass and forcing.
  auto& lists = values_.lists;
  lists["quadrature_mass"];
  lists["quadrature_forcing"];
  lists["fused_mass_forcing"];
  lists["composed_mass_forcing"];
  lists[modal_ ? "composed_mass_forcing" : "fused_mass_forcing"].push_back({});
  // The jacobians kernel's one lane loop covers the node densities and the point loads; a tip
  // body's and a distributed load's parts live in forcing_jacobian and mass_jacobian, which it
  // then calls in turn instead.
  lists["jacobians_lanes"];
  if (!modal_ && !spec_.tip && !spec_.loads.distributed) lists["jacobians_lanes"].push_back({});
  if (!modal_) lists["quadrature_mass"].push_back({});
  if (!modal_ || spec_.integrals == SpanIntegrals::modal_mass) {
    lists["quadrature_forcing"].push_back({});
    modal_code_.forcing.clear();
  }
  value("modal_layout") = modal_code_.layout;
  value("modal_extent") = modal_code_.extent;
  value("modal_tables") = modal_code_.tables;
  value("modal_constants") = modal_code_.constants;
  value("modal_mass") = modal_code_.mass;
  value("modal_forcing") = modal_code_.forcing;
}

// Step 10. The outputs: energies and momenta by the same rule, the right end's displacements.
void FieldSetEmitter::emit_outputs() {
  // The energy entry: strain energy, and gravity's potential when the model carries it.
  const std::vector<ex> dens = {d_.kinetic_energy_density, d_.momentum_density_a1, d_.momentum_density_a2,
                                d_.angular_momentum_density,
                                (d_.strain_energy_density + d_.gravity_potential_density).expand()};
  Entries e;
  for (int j = 0; j < 5; ++j)
    e.emplace_back("acc[" + std::to_string(j) + "]", (acc_out_[j] + W_ * dens[j]).expand());
  value("outputs_fields") = fields_for(dens, true, "outputs");
  value("outputs_densities") = block("outputs", e, "    ");
  value("outputs_fields_lanes") = lane_text(value("outputs_fields"));
  value("outputs_densities_lanes") = lane_text(value("outputs_densities"));
  // mass_sample (the template): the mass's sums in lanes, or the modal forms' mass.
  values_.lists["modal_mass_sample"];
  if (modal_) values_.lists["modal_mass_sample"].push_back({});
  // Right end: u2(L), u1(L) = s(L) - F(L); momenta in N; angular momentum about O*.
  ex u2L = 0, sL = 0;
  for (int i = 0; i < m_; ++i) sL += stretch_at_L_[i] * d_.q1[i];
  for (int k = 0; k < nb_; ++k) u2L += bending_at_L_[k] * d_.q2[k];
  const ex st = sin(d_.theta), ct = cos(d_.theta);
  // The hub's parts (0 without one): its momentum, angular momentum about O, energies.
  // The tip body's likewise.
  const ex P1 = acc_out_[1] + d_.hub_momentum_a1 + d_.tip_momentum_a1,
           P2 = acc_out_[2] + d_.hub_momentum_a2 + d_.tip_momentum_a2;
  const ex rO1 = d_.xs * ct + d_.ys * st, rO2 = -d_.xs * st + d_.ys * ct;
  const Entries fin = {
      {"out[0]", u2L},
      {"out[1]", sL - P_.F},
      {"out[2]", P1 * ct - P2 * st},
      {"out[3]", P1 * st + P2 * ct},
      {"out[4]",
       (rO1 * P2 - rO2 * P1 + acc_out_[3] + d_.hub_angular_momentum + d_.tip_angular_momentum).expand()},
      {"out[5]", (acc_out_[0] + d_.hub_kinetic_energy + d_.tip_kinetic_energy).expand()},
      {"out[6]", (acc_out_[4] + d_.hub_potential + d_.tip_potential).expand()}};
  value("outputs_store") = (spec_.tip ? tip_point_text(TipKernel::outputs) : "") + "  {\n" +
                           block("outputs store", fin, "  ") + "  }\n";
  emit_mass_outputs(dens.back(), u2L, sL);
}

// Step 10b. mass_outputs (kernel_abi.h): in the node loop the mass's own code (its sums are then
// mass_sample's) beside the outputs' strain (and gravity) energy density, sacc; after it the tip
// as in outputs, the energy entry from sacc and the hub's and tip body's potentials, and the
// kinetic energy and momenta from M u (T = u^T M u / 2, M u's rigid rows the momenta along a1, a2
// and about O: FieldKernels.OutputsAreTheMassMatrixsEnergyAndMomenta), where the outputs kernel
// sums densities of their own. The modal forms' (the template) call mass and outputs.
void FieldSetEmitter::emit_mass_outputs(const ex& energy_density, const ex& u2L, const ex& sL) {
  for (const char* key : {"mass_outputs_fields", "mass_outputs_fields_lanes", "mass_outputs_strain",
                          "mass_outputs_strain_lanes", "mass_outputs_store"})
    value(key) = "";
  if (modal_) return;
  const symbol strain_sum("mass_outputs_sacc");
  local(strain_sum, "sacc[0]");
  std::vector<ex> uses = mass_uses_;
  uses.push_back(energy_density);
  value("mass_outputs_fields") = fields_for(uses, false, "mass_outputs");
  value("mass_outputs_strain") =
      block("mass_outputs strain", {{"sacc[0]", (strain_sum + W_ * energy_density).expand()}}, "    ");
  value("mass_outputs_fields_lanes") = lane_text(value("mass_outputs_fields"));
  value("mass_outputs_strain_lanes") = lane_text(value("mass_outputs_strain"));
  const Entries fin = {{"out[0]", u2L},
                       {"out[1]", sL - P_.F},
                       {"out[6]", (strain_sum + d_.hub_potential + d_.tip_potential).expand()}};
  // p = M u over M's pattern (the entries the mass kernel writes; the rest are zero).
  std::vector<std::string> row(n_);
  for (int idx : mass_pattern_) {
    const int r = idx % n_, col = idx / n_;
    row[r] += (row[r].empty() ? "" : " + ") + std::string("M[") + std::to_string(idx) + "] * u[" +
              std::to_string(col) + "]";
  }
  std::string t = "    double p[kN];\n";
  for (int r = 0; r < n_; ++r)
    t += "    p[" + std::to_string(r) + "] = " + (row[r].empty() ? "0" : row[r]) + ";\n";
  std::string kinetic;
  for (int r = 0; r < n_; ++r)
    kinetic += (r ? " + " : "") + std::string("u[") + std::to_string(r) + "] * p[" + std::to_string(r) + "]";
  t += "    const double cth = std::cos(q[kN - 1]), sth = std::sin(q[kN - 1]);\n"
       "    const double P1 = p[kN - 3], P2 = p[kN - 2];  // momentum along a1, a2\n"
       "    out[2] = P1 * cth - P2 * sth;\n"
       "    out[3] = P1 * sth + P2 * cth;\n"
       "    // about O*: r_O x p (r_O in A) and the angular momentum about O, M u's last row\n"
       "    out[4] = (q[kN - 3] * cth + q[kN - 2] * sth) * P2 - (q[kN - 2] * cth - q[kN - 3] * sth) * P1 + "
       "p[kN - 1];\n"
       "    out[5] = 0.5 * (" +
       kinetic + ");\n";
  // (The tip's F at L enters its point only through its potential: FC may go unread.)
  const std::string tip = spec_.tip ? tip_point_text(TipKernel::outputs) + "  (void)FC;\n  (void)FkC;\n" : "";
  value("mass_outputs_store") =
      tip + "  {\n" + block("mass_outputs store", fin, "  ") + "  }\n  {\n" + t + "  }\n";
}

// Step 11. The kinematics and its Jacobian (as for the truncated models).
void FieldSetEmitter::emit_kinematics() {
  Entries e;
  for (int r = 0; r < n_; ++r) e.emplace_back("qdot[" + std::to_string(r) + "]", d_.kinematics[r]);
  value("kinematics_body") = block("kinematics", e, "");
  Entries je;
  std::vector<int> pat;
  for (int k = 0; k < 2 * n_; ++k) {
    const symbol& v = ex_to<symbol>(k < n_ ? d_.coordinates[k] : d_.speeds[k - n_]);
    for (int r = 0; r < n_; ++r) {
      const ex de = d_.kinematics[r].diff(v);
      if (de.is_zero()) continue;
      je.emplace_back("J[" + std::to_string(r + n_ * k) + "]", de);
      pat.push_back(r + n_ * k);
    }
  }
  value("kinematics_jacobian_body") = block("kinematics_jacobian", je, "");
  pattern("kinematics_jacobian", n_, 2 * n_, pat);
}

// Step 12. The other kernels' patterns: dense for the single ones, the combined kernels' their
// parts' side by side (combined_kernel_parts, as for the truncated sets); then the constants
// kernel, which comes last (every kernel has hoisted its constants by now), and one row a kernel
// of the ABI's table (kernel_row_values): the template's exported functions and fk_model_info.
void FieldSetEmitter::emit_patterns() {
  std::map<int, std::vector<int>> single = {{FK_KERNEL_mass, mass_pattern_},
                                            {FK_KERNEL_mass_rigid_columns, all_of(3 * n_)},
                                            {FK_KERNEL_forcing, all_of(n_)},
                                            {FK_KERNEL_forcing_jacobian, all_of(2 * n_ * n_)},
                                            {FK_KERNEL_mass_jacobian, all_of(n_ * n_)},
                                            {FK_KERNEL_outputs, all_of(FK_N_OUTPUTS)}};
  for (const KernelRow& row : kernel_rows()) {
    const auto parts = combined_kernel_parts(row.id, n_);
    if (parts.empty()) continue;
    std::vector<int> entries;
    for (const auto& [part, first_column] : parts)
      for (int i : single.at(part)) entries.push_back(i + n_ * first_column);
    int rows = 0, cols = 0;
    fk_kernel_shape(row.id, n_, 0, &rows, &cols);
    pattern(row.name, rows, cols, entries);
  }
  pattern("mass_rigid_columns", n_, 3, all_of(3 * n_));
  pattern("forcing", n_, 1, all_of(n_));
  pattern("forcing_jacobian", n_, 2 * n_, all_of(2 * n_ * n_));
  pattern("mass_jacobian", n_, n_, all_of(n_ * n_));
  pattern("kinematics", n_, 1, all_of(n_));
  pattern("outputs", FK_N_OUTPUTS, 1, all_of(FK_N_OUTPUTS));
  value("constants_body") = cg_.emit_constants();
  pattern("constants", n_constants(), 1, all_of(n_constants()));
  for (const KernelRow& row : kernel_rows())
    values_.lists["kernels"].push_back(
        kernel_row_values(row, n_, n_constants(), values_.scalars.at(std::string("pattern_") + row.name)));
}

// Step 13. What fk_model_info says besides the kernels: names, parameters, rules, sizes.
void FieldSetEmitter::emit_metadata() {
  set_model_names(values_, d_.coordinates, d_.speeds, d_.loads);
  std::string table;
  for (const auto& r : params_) table += param_row_text(r) + "\n";
  if (!table.empty()) table.pop_back();
  value("param_table") = table;
  const GaussRule& frule = gauss_legendre(std::max(1, N_force_));
  value("outer_order") = std::to_string(N_outer_);
  value("inner_order") = std::to_string(N_inner_);
  value("force_order") = std::to_string(N_force_);
  value("outer_nodes") = number_list(outer_.node);
  value("outer_weights") = number_list(outer_.weight);
  value("inner_weights") = number_list(inner_.weight);
  value("force_weights") = N_force_ ? number_list(frule.weight) : "0.0";
  value("n_hoisted") = std::to_string(cg_.n_constants());
  value("outer_values") = std::to_string(outer_values_);
  value("node_properties") = spec_.taper ? " + 3" : "";  // rho, EA, EI in a tapered set's node rows
  set_model_sizes(values_, id_, model_name(), hash(), static_cast<int>(d_.loads.size()),
                  static_cast<int>(params_.size()), n_constants());
}

std::string FieldSetEmitter::law_text() const {
  const char* law = spec_.foreshortening == Foreshortening::series  ? "series"
                    : spec_.foreshortening == Foreshortening::exact ? "exact"
                                                                    : "quadratic";
  return (same_law() ? std::string() : std::string(" foreshortening=") + law) +
         (!modal_                                         ? ""
          : spec_.integrals == SpanIntegrals::modal       ? " integrals=modal"
          : spec_.integrals == SpanIntegrals::modal_table ? " integrals=modal-table"
                                                          : " integrals=modal-mass");
}

// What a variation varies, as text: nothing for the standard orders and law; else the orders and
// the law, which the bytes depend on.
std::string FieldSetEmitter::variation() const {
  if (standard()) return "";
  return " quadrature=" + std::to_string(N_outer_) + "x" + std::to_string(N_inner_) + "+" + std::to_string(N_force_) +
         law_text();
}

// Step 14. The do-not-edit header, with the rules and what a variation varies.
void FieldSetEmitter::emit_header() {
  std::ostringstream extra;
  extra << ";\n// quadrature: " << N_outer_ << " outer Gauss nodes, " << N_inner_
        << " per panel of the cumulative pass, " << N_force_ << " over [0, dR].\n"
        << (standard_law() ? "" : "// A measurement variation:" + law_text() + " (docs/field_models.md).\n")
        << (modal_ ? "// The modal form: " + out_.modal_summary + ".\n" : "");
  value("header") = do_not_edit_header(id_, extra.str(), hash());
}

}  // namespace

EmittedKernelSet emit_field_kernel_set(const ModelId& id) {
  return emit_field_kernel_set(id, field_spec(id));
}

EmittedKernelSet emit_field_kernel_set(const ModelId& id, const FieldSpec& spec) {
  return FieldSetEmitter(id, spec).run();
}

}  // namespace flexkane::gen
