#include "flexkane/generator/emit.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "flexkane/atomic_file.hpp"
#include "flexkane/generator/codegen.hpp"
#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_emit.hpp"
#include "flexkane/kernel_abi.h"
#include "state_order.hpp"

extern const char* const flexkane_kernel_template_text;  // templates_embedded.cpp

namespace flexkane::gen {

using namespace GiNaC;

const std::string& kernel_template() {
  static const std::string t(flexkane_kernel_template_text);
  return t;
}

namespace {
// Replaces {{name}} from `item` first, then from `outer`.
std::string fill_flat(const std::string& tmpl, const std::map<std::string, std::string>& item,
                      const std::map<std::string, std::string>& outer) {
  std::string out;
  out.reserve(tmpl.size() * 2);
  std::size_t i = 0;
  while (i < tmpl.size()) {
    if (tmpl.compare(i, 2, "{{") == 0) {
      std::size_t j = i + 2;
      while (j < tmpl.size() && (std::isalnum(static_cast<unsigned char>(tmpl[j])) || tmpl[j] == '_')) ++j;
      if (j > i + 2 && tmpl.compare(j, 2, "}}") == 0) {
        const std::string key = tmpl.substr(i + 2, j - i - 2);
        auto it = item.find(key);
        if (it == item.end()) it = outer.find(key);
        if (it == outer.end()) throw EmitError("template placeholder {{" + key + "}} has no value");
        out += it->second;
        i = j + 2;
        continue;
      }
    }
    out += tmpl[i++];
  }
  return out;
}
}  // namespace

std::string fill_template(const std::string& tmpl, const TemplateValues& values) {
  // Sections {{#list}}...{{/list}} first: their text once per item of the list.
  std::string expanded;
  std::size_t i = 0;
  while (true) {
    const std::size_t open = tmpl.find("{{#", i);
    if (open == std::string::npos) {
      expanded += tmpl.substr(i);
      break;
    }
    const std::size_t name_end = tmpl.find("}}", open);
    if (name_end == std::string::npos) throw EmitError("template section at offset " + std::to_string(open) + " is not closed");
    const std::string name = tmpl.substr(open + 3, name_end - open - 3);
    const std::string close = "{{/" + name + "}}";
    const std::size_t close_at = tmpl.find(close, name_end);
    if (close_at == std::string::npos) throw EmitError("template section {{#" + name + "}} has no {{/" + name + "}}");
    auto list = values.lists.find(name);
    if (list == values.lists.end()) throw EmitError("template section {{#" + name + "}} has no list");
    expanded += tmpl.substr(i, open - i);
    const std::string body = tmpl.substr(name_end + 2, close_at - name_end - 2);
    for (const auto& item : list->second) expanded += fill_flat(body, item, values.scalars);
    i = close_at + close.size();
  }
  return fill_flat(expanded, {}, values.scalars);
}

namespace {

std::string location_enum(Location l) {
  switch (l) {
    case Location::L: return "FK_LOCATION_L";
    case Location::torque: return "FK_LOCATION_TORQUE";
    case Location::force: return "FK_LOCATION_FORCE";
    case Location::span_from: return "FK_LOCATION_SPAN_FROM";
    case Location::span_to: return "FK_LOCATION_SPAN_TO";
  }
  return "FK_LOCATION_NONE";
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + ("\"" + names[i] + "\"");
  return s;
}

std::string factor_list(const std::vector<SpatialFactor>& fs) {
  if (fs.empty()) return "{}";
  std::string s = "{";
  for (std::size_t i = 0; i < fs.size(); ++i)
    s += (i ? ", " : "") + ("{" + std::to_string(fs[i].field) + ", " + std::to_string(fs[i].mode) + ", " +
                            std::to_string(fs[i].derivative) + "}");
  return s + "}";
}

// Weight polynomial as ABI terms: x^n, or (L^(n+1) - x^(n+1))/(n+1); a tail with mode
// factors has no polynomial terms (its fields say the rest).
std::string weight_terms(const Weight& w, int& count) {
  std::ostringstream o;
  if (w.kind == Weight::Kind::tail && !w.tail_factors.empty()) {
    count = 0;
    return "{}";
  }
  if (w.kind == Weight::Kind::power_of_x) {
    if (w.power == 0) {
      count = 0;
      return "{}";
    }
    count = 1;
    o << "{{1.0, 0, " << w.power << "}}";
  } else {
    count = 2;
    const int p = w.power + 1;
    o << "{{" << format_rational(numeric(1, p)) << ", " << p << ", 0}, {" << format_rational(numeric(-1, p))
      << ", 0, " << p << "}}";
  }
  return o.str();
}

// One kernel set, emitted in named steps (run() says the order).
class KernelSetEmitter {
 public:
  KernelSetEmitter(const ModelId& spec, const EmitOptions& options)
      : spec_(spec), d_(spec), S_(d_.symbols()), n_(S_.n), loops_{options.min_loop_block_entries} {}

  EmittedKernelSet run() {
    select_parameters();
    register_variables();
    emit_kernels();
    emit_metadata();
    emit_header();
    out_.text = fill_template(kernel_template(), values_);
    out_.directory = spec_.directory_name();
    out_.file_name = spec_.source_file_name();
    out_.n_params = static_cast<int>(params_.size());
    out_.n_constants = cg_.n_constants();
    out_.n_scaled_constants = cg_.n_scaled_constants();
    return std::move(out_);
  }

 private:
  // The symbols of a set of expressions, each expression walked once.
  template <class It>
  static std::set<ex, ex_is_less> symbols_of(It first, It last) {
    std::set<ex, ex_is_less> found;
    for (; first != last; ++first)
      for (auto it = first->preorder_begin(); it != first->preorder_end(); ++it)
        if (is_a<symbol>(*it)) found.insert(*it);
    return found;
  }

  // Step 1. The parameters the kernels read, in the derivation's canonical order; the
  // properties always (they keep fixed positions p[0..5]).
  void select_parameters() {
    std::vector<ex> every;
    for (const auto& row : d_.mass) every.insert(every.end(), row.begin(), row.end());
    every.insert(every.end(), d_.forcing.begin(), d_.forcing.end());
    every.insert(every.end(), d_.outputs.begin(), d_.outputs.end());
    const std::set<ex, ex_is_less> used = symbols_of(every.begin(), every.end());
    for (const auto& p : d_.params().ordered())
      if (p.kind == ParamDesc::Kind::property || used.count(p.sym)) params_.push_back(p);
  }

  // Step 2. The kernels' variables, registered in the order that decides the Horner scheme
  // (CodeGen::build): by class first -- outer (sin and cos of theta, loads, rigid speeds,
  // rigid coordinates, the mass Jacobian's contraction vector a), then elastic (coordinates,
  // then speeds), then parameters -- and within a class by this registration order. Outer
  // variables are factored out first, so that each leaf of the Horner form is a polynomial in
  // the parameters alone and becomes one constant c[k].
  void register_variables() {
    register_rigid_variables(cg_, S_, n_);
    for (int i = 0; i < n_; ++i) {
      contraction_.emplace_back("a" + std::to_string(i));
      cg_.add_variable(contraction_.back(), {"a[" + std::to_string(i) + "]", VarClass::outer, ""});
    }
    for (int i = 0; i < n_ - 3; ++i)
      cg_.add_variable(S_.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::elastic, ""});
    for (int i = 0; i < n_ - 3; ++i)
      cg_.add_variable(S_.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::elastic, ""});
    for (std::size_t i = 0; i < params_.size(); ++i)
      cg_.add_variable(params_[i].sym, {"p[" + std::to_string(i) + "]", VarClass::parameter, ""});
  }

  // d e / d[coordinates | speeds], column-major n x 2n.
  std::vector<std::pair<int, ex>> state_jacobian(const std::vector<ex>& e) const {
    std::vector<std::pair<int, ex>> entries;
    for (int k = 0; k < 2 * n_; ++k) {
      const symbol& v = ex_to<symbol>(k < n_ ? S_.coordinates[k] : S_.speeds[k - n_]);
      for (int r = 0; r < n_; ++r) entries.emplace_back(r + n_ * k, e[r].diff(v));
    }
    return entries;
  }

  std::vector<std::pair<int, int>> parts_of(int kernel) const { return combined_kernel_parts(kernel, n_); }

  // The expressions of a single kernel of the table, as (column-major output index, expression).
  std::vector<std::pair<int, ex>> entries_of(int kernel) const {
    std::vector<std::pair<int, ex>> e;
    switch (kernel) {
      case FK_KERNEL_mass:
        for (int s = 0; s < n_; ++s)
          for (int r = 0; r < n_; ++r) e.emplace_back(r + n_ * s, d_.mass[r][s]);
        return e;
      case FK_KERNEL_mass_rigid_columns:
        for (int j = 0; j < 3; ++j)
          for (int r = 0; r < n_; ++r) e.emplace_back(r + n_ * j, d_.mass[r][n_ - 3 + j]);
        return e;
      case FK_KERNEL_forcing:
        for (int r = 0; r < n_; ++r) e.emplace_back(r, d_.forcing[r]);
        return e;
      case FK_KERNEL_forcing_jacobian: return state_jacobian(d_.forcing);
      case FK_KERNEL_mass_jacobian:
        for (int k = 0; k < n_; ++k) {
          const symbol& v = ex_to<symbol>(S_.coordinates[k]);
          for (int r = 0; r < n_; ++r) {
            ex sum = 0;
            for (int s = 0; s < n_; ++s) sum += d_.mass[r][s].diff(v) * contraction_[s];
            e.emplace_back(r + n_ * k, sum);
          }
        }
        return e;
      case FK_KERNEL_kinematics:
        for (int r = 0; r < n_; ++r) e.emplace_back(r, d_.kinematics[r]);
        return e;
      case FK_KERNEL_kinematics_jacobian: return state_jacobian(d_.kinematics);
      case FK_KERNEL_outputs:
        for (int i = 0; i < static_cast<int>(d_.outputs.size()); ++i) e.emplace_back(i, d_.outputs[i]);
        return e;
    }
    throw EmitError(std::string("the ABI's kernel table has a kernel the emitter has no expressions for: ") +
                    kernel_rows()[kernel].name);
  }

  // The structurally nonzero entries of a kernel's output as polynomials, written to `array`:
  // a combined kernel's are its parts' (each single kernel's converted once), shifted to the
  // part's columns.
  std::vector<KernelOutput> outputs_of(int kernel, const std::string& array) {
    const std::vector<std::pair<int, int>> parts = parts_of(kernel);
    std::vector<KernelOutput> outs;
    if (parts.empty()) {
      if (auto it = single_outputs_.find(kernel); it != single_outputs_.end()) {
        outs = it->second;
      } else {
        for (const auto& [idx, e] : entries_of(kernel)) {
          Poly p = cg_.to_poly(e, std::string(kernel_rows()[kernel].name) + " entry " + std::to_string(idx));
          if (!p.empty()) outs.push_back({"", idx, std::move(p)});
        }
        single_outputs_.emplace(kernel, outs);
      }
    } else {
      for (const auto& [part, first_column] : parts)
        for (KernelOutput& o : outputs_of(part, "")) {
          o.index += n_ * first_column;
          o.part = part;
          outs.push_back(std::move(o));
        }
    }
    for (KernelOutput& o : outs) o.array = array;
    return outs;
  }

  // Step 3. Every kernel of the table: its body and the pattern of its output. A combined
  // kernel is one emit() of its parts' outputs: one scope, so a subexpression its parts share
  // becomes one temporary; each part keeps its single kernel's loops (KernelOutput::part), so
  // the values are the single kernels' bit for bit and the runtime's results do not move. The
  // constants kernel comes last, when every other kernel has hoisted its constants.
  // mass_outputs (kernel_abi.h's optional row) is absent here: M(q) = M0 + the rigid columns
  // costs no pass over the span, so one scope for M and the outputs saves about as much as the
  // call costs (docs/kernel_bench.md, "One pass for a sample's M and outputs"). Its pattern is the
  // fallback's (mass_sample's M, then the outputs), what call_kernel writes for it.
  static bool absent(int kernel) { return kernel == FK_KERNEL_mass_outputs; }

  void emit_kernels() {
    for (const KernelRow& row : kernel_rows()) {
      if (row.id == FK_KERNEL_constants) continue;
      const std::vector<KernelOutput> outs = outputs_of(row.id, parameter_names(row.parameters).back());
      std::vector<int>& pattern = patterns_[row.id];
      for (const KernelOutput& o : outs) pattern.push_back(o.index);
      if (absent(row.id)) continue;
      bodies_[row.id] = cg_.emit(outs, loops_);
      out_.flops[row.name] = cg_.last_flops();
    }
    bodies_[FK_KERNEL_constants] = cg_.emit_constants();
    out_.flops["constants"] = cg_.last_flops();
    std::vector<int>& pattern = patterns_[FK_KERNEL_constants];
    for (int k = 0; k < cg_.n_constants(); ++k) pattern.push_back(k);

    auto& rows = values_.lists["kernels"];
    std::ostringstream decls;
    for (const KernelRow& row : kernel_rows()) {
      int r = 0, c = 0;
      fk_kernel_shape(row.id, n_, cg_.n_constants(), &r, &c);
      std::string unused;
      for (const auto& name : parameter_names(row.parameters)) unused += "  (void)" + name + ";\n";
      const std::vector<int>& pattern = patterns_[row.id];
      std::string pattern_value;
      if (pattern.empty()) {
        pattern_value = "{" + std::to_string(r) + ", " + std::to_string(c) + ", 0, nullptr}";
      } else {
        decls << "const int fk_pattern_" << row.name << "[] = {";
        for (std::size_t i = 0; i < pattern.size(); ++i) decls << (i ? ", " : "") << pattern[i];
        decls << "};\n";
        pattern_value = "{" + std::to_string(r) + ", " + std::to_string(c) + ", " + std::to_string(pattern.size()) +
                        ", fk_pattern_" + row.name + "}";
      }
      std::map<std::string, std::string> item = kernel_row_values(row, n_, cg_.n_constants(), pattern_value);
      item["unused"] = unused;
      item["body"] = bodies_[row.id];
      item["function"] = absent(row.id) ? "nullptr" : "fk_" + spec_.symbol_prefix() + "_" + row.name;
      values_.lists["kernel_rows"].push_back(item);
      if (!absent(row.id)) rows.push_back(std::move(item));
    }
    values_.scalars["pattern_decls"] = decls.str();
  }

  // Step 4. What fk_model_info says besides the kernels: names, parameters and their
  // integrands, structure flags.
  void emit_metadata() {
    auto& v = values_.scalars;
    std::vector<ex> elastic_columns;
    for (int r = 0; r < n_; ++r) elastic_columns.insert(elastic_columns.end(), d_.mass[r].begin(), d_.mass[r].end() - 3);
    const std::set<ex, ex_is_less> in_elastic = symbols_of(elastic_columns.begin(), elastic_columns.end());
    bool elastic_constant = true;
    for (const ex& q : S_.coordinates) elastic_constant = elastic_constant && !in_elastic.count(q);
    bool symmetric = true;
    for (int r = 0; r < n_; ++r)
      for (int s = r + 1; s < n_; ++s)
        if (!(d_.mass[r][s] - d_.mass[s][r]).expand().is_zero()) symmetric = false;

    set_model_names(values_, S_.coordinates, S_.speeds, S_.loads);

    std::ostringstream table;
    for (const auto& p : params_) {
      int nw = 0;
      const std::string w = weight_terms(p.weight, nw);
      const std::string factors = factor_list(p.factors);
      const bool tail = p.weight.kind == Weight::Kind::tail && !p.weight.tail_factors.empty();
      if (p.factors.size() > FK_MAX_FACTORS) throw EmitError("parameter " + p.name + " has more than FK_MAX_FACTORS factors");
      const char* kind = p.kind == ParamDesc::Kind::property   ? "FK_PARAM_PROPERTY"
                         : p.kind == ParamDesc::Kind::integral ? "FK_PARAM_INTEGRAL"
                                                               : "FK_PARAM_POINT_VALUE";
      table << "    {\"" << p.name << "\", " << kind << ", "
            << (p.kind == ParamDesc::Kind::property ? "FK_LOCATION_NONE" : location_enum(p.location)) << ", "
            << p.factors.size() << ", " << factors << ", " << nw << ", " << w << ", "
            << (tail ? p.weight.tail_factors.size() : 0) << ", " << (tail ? factor_list(p.weight.tail_factors) : "{}")
            << ", " << (tail ? p.weight.power : 0) << ", 0.0},\n";
    }
    std::string tbl = table.str();
    if (!tbl.empty()) tbl.pop_back();
    v["param_table"] = tbl;

    set_model_sizes(values_, spec_, spec_.symbol_prefix(), spec_.hash(), static_cast<int>(S_.loads.size()),
                    static_cast<int>(params_.size()), cg_.n_constants());
    v["mass_elastic_columns_constant"] = elastic_constant ? "1" : "0";
    v["mass_symmetric"] = symmetric ? "1" : "0";
  }

  // Step 5. The do-not-edit header (do_not_edit_header).
  void emit_header() { values_.scalars["header"] = do_not_edit_header(spec_, ".\n", spec_.hash()); }

  const ModelId& spec_;
  Derivation d_;
  const Symbols& S_;
  const int n_;
  CodeGen cg_;
  const LoopPolicy loops_;
  std::vector<ParamDesc> params_;
  std::vector<symbol> contraction_;  // a, the mass Jacobian's contraction vector
  std::map<int, std::vector<KernelOutput>> single_outputs_;  // by kernel, converted once
  std::map<int, std::vector<int>> patterns_;  // by kernel
  std::map<int, std::string> bodies_;         // by kernel
  TemplateValues values_;
  EmittedKernelSet out_;
};

}  // namespace

const std::vector<KernelRow>& kernel_rows() {
#define FK_EMITTER_ROW(name, type, params, args, rows, cols, description) \
  {FK_KERNEL_##name, #name, #params, description},
  static const std::vector<KernelRow> rows = {FK_KERNEL_TABLE(FK_EMITTER_ROW)};
#undef FK_EMITTER_ROW
  return rows;
}

std::vector<std::string> parameter_names(const std::string& list) {
  std::vector<std::string> names;
  std::string current;
  for (char ch : list) {
    if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') {
      current += ch;
    } else if (ch == ',' || ch == ')') {
      names.push_back(current);
      current.clear();
    } else {
      current.clear();
    }
  }
  return names;
}

std::map<std::string, std::string> kernel_row_values(const KernelRow& row, int n, int n_constants,
                                                     const std::string& pattern_value) {
  int r = 0, c = 0;
  fk_kernel_shape(row.id, n, n_constants, &r, &c);
  std::string arguments;
  for (const std::string& a : parameter_names(row.parameters)) arguments += (arguments.empty() ? "" : ", ") + a;
  return {{"name", row.name},
          {"description", row.description},
          {"parameters", row.parameters},
          {"arguments", "(" + arguments + ")"},
          {"rows", std::to_string(r)},
          {"cols", std::to_string(c)},
          {"pattern", pattern_value}};
}

std::vector<std::pair<int, int>> combined_kernel_parts(int kernel, int n) {
  switch (kernel) {
    case FK_KERNEL_mass_forcing: return {{FK_KERNEL_mass, 0}, {FK_KERNEL_forcing, n}};
    case FK_KERNEL_mass_sample: return {{FK_KERNEL_mass, 0}};
    case FK_KERNEL_mass_outputs:
      return {{FK_KERNEL_mass, 0}, {FK_KERNEL_outputs, n}};  // outputs at n * n
    case FK_KERNEL_rigid_columns_forcing: return {{FK_KERNEL_mass_rigid_columns, 0}, {FK_KERNEL_forcing, 3}};
    case FK_KERNEL_jacobians:
      return {{FK_KERNEL_forcing_jacobian, 0}, {FK_KERNEL_mass_jacobian, 2 * n}, {FK_KERNEL_mass, 3 * n}};
  }
  return {};
}

std::string do_not_edit_header(const ModelId& spec, const std::string& after_loads, const std::string& hash) {
  std::string generate_command = "flexkane generate";
  for (const auto& a : spec.generator_arguments()) generate_command += " " + a;
  std::ostringstream header;
  header << "// GENERATED FILE - DO NOT EDIT.\n"
         << "// Generated by the flexkane generator " << kGeneratorVersion << " (GiNaC, Kane's method).\n"
         << "// Model: variant " << spec.variant_name() << ", " << spec.n_stretch << " stretch modes, "
         << spec.n_bending << " bending modes, loads " << spec.load_list() << (spec.hub ? ", a hub" : "")
         << (spec.tip ? ", a tip body" : "") << (spec.damping ? ", damping" : "") << (spec.taper ? ", a tapered beam" : "")
         << after_loads << "// Model hash " << hash
         << ". Regenerate with:\n"
         << "//   " << generate_command << " --out DIR";
  return header.str();
}

void set_model_names(TemplateValues& values, const std::vector<ex>& coordinates, const std::vector<ex>& speeds,
                     const std::vector<ex>& loads) {
  auto names = [](const std::vector<ex>& symbols) {
    std::vector<std::string> out;
    for (const auto& c : symbols) out.push_back(ex_to<symbol>(c).get_name());
    return quoted_list(out);
  };
  auto& v = values.scalars;
  v["coordinate_names"] = names(coordinates);
  v["speed_names"] = names(speeds);
  v["load_names_decl"] = loads.empty() ? "" : "const char* const fk_load_names[] = {" + names(loads) + "};";
  v["load_names_ref"] = loads.empty() ? "nullptr" : "fk_load_names";
}

void set_model_sizes(TemplateValues& values, const ModelId& spec, const std::string& model, const std::string& hash,
                     int n_loads, int n_params, int n_constants) {
  auto& v = values.scalars;
  v["model"] = model;
  v["variant"] = spec.variant_name();
  v["model_hash"] = hash;
  v["generator_version"] = kGeneratorVersion;
  v["n"] = std::to_string(spec.n_stretch + spec.n_bending + 3);
  v["n_stretch"] = std::to_string(spec.n_stretch);
  v["n_bending"] = std::to_string(spec.n_bending);
  v["n_loads"] = std::to_string(n_loads);
  v["n_params"] = std::to_string(n_params);
  v["n_constants"] = std::to_string(n_constants);
}

EmittedKernelSet emit_kernel_set(const ModelId& spec, const EmitOptions& options) {
  try {
    validate(spec);
  } catch (const ModelIdError& e) {
    throw SpecError(e.what());
  }
  if (is_field_variant(spec.variant)) return emit_field_kernel_set(spec);  // consistent, nonlinear: quadrature
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  KernelSetEmitter emitter(spec, options);
  const auto t1 = clock::now();
  EmittedKernelSet out = emitter.run();
  const auto t2 = clock::now();
  out.derive_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.emit_seconds = std::chrono::duration<double>(t2 - t1).count();
  return out;
}

std::string header_file_name(const EmittedKernelSet& set) {
  const std::string& f = set.file_name;
  return f.substr(0, f.size() - std::string(".cpp").size()) + ".h";
}

std::string kernel_set_header(const EmittedKernelSet& set) {
  const std::string prefix = set.file_name.substr(0, set.file_name.size() - std::string(".cpp").size());  // fk_<model>
  std::string guard = prefix + "_H";
  for (char& ch : guard) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  std::ostringstream h;
  // The source's leading comment lines, up to the layout notes: generator, model, hash, regenerate.
  std::istringstream text(set.text);
  for (std::string line; std::getline(text, line) && line.rfind("//", 0) == 0;) {
    if (line.rfind("// Equations of motion", 0) == 0) break;
    h << line << "\n";
  }
  h << "// The declarations of the kernel set " << set.file_name << ": link that source (or, for a\n"
    << "// shipped set, libflexkane_kernels) and pass " << prefix << "_info() to\n"
    << "// flexkane::SimulateOptions::model, or call the kernels yourself (layouts: flexkane/kernel_abi.h).\n"
    << "#ifndef " << guard << "\n#define " << guard << "\n\n#include \"flexkane/kernel_abi.h\"\n\n"
    << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "const fk_model_info* " << prefix << "_info(void);\n";
  // Every row of the table (an optional row the set leaves out, its fk_model_info entry null, is
  // declared too but not defined: call it through the info).
#define FK_DECLARE(name, type, params, args, rows, cols, description) \
  h << "int " << prefix << "_" #name #params ";\n";
  FK_KERNEL_TABLE(FK_DECLARE)
#undef FK_DECLARE
  h << "\n#ifdef __cplusplus\n}  // extern \"C\"\n#endif\n\n#endif  // " << guard << "\n";
  return h.str();
}

namespace {

// Whole or not at all (flexkane/atomic_file.hpp, shared with the runtime): a kernel cache or
// generated/ never holds a part of a set.
void write_atomically(const std::filesystem::path& target, const std::string& text) {
  try {
    files::write_file_atomic(target.string(), text);
  } catch (const files::WriteError& e) {
    throw EmitError(e.what());
  }
}

}  // namespace

std::string write_kernel_set(const EmittedKernelSet& set, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw EmitError("cannot create " + out_dir + ": " + ec.message());
  // The header first: a directory with the source always has the header that goes with it.
  write_atomically(fs::path(out_dir) / header_file_name(set), kernel_set_header(set));
  const fs::path target = fs::path(out_dir) / set.file_name;
  write_atomically(target, set.text);
  return target.string();
}

}  // namespace flexkane::gen
