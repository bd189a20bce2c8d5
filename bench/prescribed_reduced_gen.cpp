// The alternative to PrescribedSystem's partition, for measuring it (bench_prescribed.cpp, issue
// 16, docs/prescribed_motion.md): the generator derives the model, substitutes the prescribed
// rigid motion symbolically (v1 = 0, v2 = r w3, v1dot = 0, v2dot = r w3dot) and emits the reduced
// equations directly,
//   elastic:        b = f_e - M_er a_r                       (m rows; qddot = M_ee^-1 b)
//   elastic_drive:  b and h = M_rr a_r - f_r                  (m + 3 rows; the drive = M_re qddot + h)
// with the shipped kernels' parameters p (the same selection and order as emit.cpp), so that the
// benchmark feeds both from one parameter vector. Only for the variants whose M_ee is constant
// (present, classical): there the runtime needs nothing else of M.
//   prescribed_reduced_gen VARIANT STRETCH BENDING LOADS OUT.cpp
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "flexkane/generator/codegen.hpp"
#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/emit.hpp"
#include "flexkane/model_id.hpp"

using namespace GiNaC;
using namespace flexkane;
using namespace flexkane::gen;

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s VARIANT STRETCH BENDING LOADS OUT.cpp\n", argv[0]);
    return 2;
  }
  ModelId spec;
  spec.variant = parse_variant(argv[1]);
  spec.n_stretch = std::stoi(argv[2]);
  spec.n_bending = std::stoi(argv[3]);
  spec.loads = parse_loads(argv[4]);
  Derivation d(spec);
  const Symbols& S = d.symbols();
  const int n = S.n, m = n - 3;

  // The parameters exactly as emit.cpp selects them: the shipped kernels' p.
  std::vector<ex> every;
  for (const auto& row : d.mass) every.insert(every.end(), row.begin(), row.end());
  every.insert(every.end(), d.forcing.begin(), d.forcing.end());
  every.insert(every.end(), d.outputs.begin(), d.outputs.end());
  const auto used = symbols_of(every);
  std::vector<ParamDesc> params;
  for (const auto& p : d.params().ordered())
    if (p.kind == ParamDesc::Kind::property || used.count(p.sym)) params.push_back(p);

  // The prescribed motion, substituted before the code is generated.
  const symbol hub("hub");
  const exmap motion{{S.v1, 0}, {S.v2, hub * S.w3}, {S.v1d, 0}, {S.v2d, hub * S.w3d}};
  const ex a_r[3] = {0, hub * S.w3d, S.w3d};
  for (int r = 0; r < m; ++r)
    for (int s = 0; s < m; ++s)
      for (const ex& q : S.coordinates)
        if (d.mass[r][s].has(q)) {
          std::fprintf(stderr, "%s: M_ee depends on q; the reduced form needs a constant M_ee\n", argv[1]);
          return 2;
        }
  std::vector<ex> rows(n);
  for (int r = 0; r < n; ++r) {
    ex inertia = 0;
    for (int j = 0; j < 3; ++j) inertia += d.mass[r][m + j] * a_r[j];
    rows[r] = (r < m ? d.forcing[r] - inertia : inertia - d.forcing[r]).subs(motion).expand();
  }

  // Variables in emit.cpp's order of classes (outer, elastic, parameters).
  CodeGen cg;
  const std::string qtheta = "q[" + std::to_string(n - 1) + "]";
  cg.add_variable(sin(S.theta), {"st", VarClass::outer, "const double st = std::sin(" + qtheta + ");"});
  cg.add_variable(cos(S.theta), {"ct", VarClass::outer, "const double ct = std::cos(" + qtheta + ");"});
  for (std::size_t i = 0; i < S.loads.size(); ++i)
    cg.add_variable(S.loads[i], {"loads[" + std::to_string(i) + "]", VarClass::outer, ""});
  cg.add_variable(S.w3, {"w3", VarClass::outer, ""});
  cg.add_variable(hub, {"hub", VarClass::outer, ""});
  cg.add_variable(S.w3d, {"w3d", VarClass::outer, ""});
  for (int i = n - 3; i < n - 1; ++i)
    cg.add_variable(S.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::outer, ""});
  for (int i = 0; i < m; ++i)
    cg.add_variable(S.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::elastic, ""});
  for (int i = 0; i < m; ++i)
    cg.add_variable(S.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::elastic, ""});
  for (std::size_t i = 0; i < params.size(); ++i)
    cg.add_variable(params[i].sym, {"p[" + std::to_string(i) + "]", VarClass::parameter, ""});

  auto outputs = [&](int count) {
    std::vector<KernelOutput> outs;
    for (int r = 0; r < count; ++r) {
      Poly p = cg.to_poly(rows[r], "row " + std::to_string(r));
      if (!p.empty()) outs.push_back({"b", r, std::move(p)});
    }
    return outs;
  };
  const std::string elastic = cg.emit(outputs(m));
  const int elastic_flops = cg.last_flops();
  const std::string elastic_drive = cg.emit(outputs(n));
  const int drive_flops = cg.last_flops();
  const std::string constants = cg.emit_constants();

  // What the partition evaluates instead: the free set's forcing and rigid mass columns.
  const EmittedKernelSet free_set = emit_kernel_set(spec);
  const int partition_flops = free_set.flops.at("forcing") + free_set.flops.at("mass_rigid_columns");
  const std::string name = spec.symbol_prefix();
  std::ostringstream o;
  o << "// GENERATED FILE - DO NOT EDIT. bench/prescribed_reduced_gen " << argv[1] << " " << argv[2] << " "
    << argv[3] << " " << argv[4] << "\n"
    << "// " << name
    << " under a prescribed rotation: the elastic rows with v1 = 0, v2 = hub w3 substituted\n"
    << "// (" << elastic_flops << " flops), and with the drive's rigid rows (" << drive_flops << " flops);\n"
    << "// the free set's forcing and rigid mass columns: " << partition_flops << " flops.\n"
    << "#include <cmath>\n\n"
    << "namespace reduced_" << name << " {\n"
    << "const int n = " << n << ", n_params = " << params.size() << ", n_constants = " << cg.n_constants()
    << ";\n"
    << "const char* const param_names[] = {";
  for (std::size_t i = 0; i < params.size(); ++i) o << (i ? ", " : "") << "\"" << params[i].name << "\"";
  o << "};\n"
    << "const int elastic_flops = " << elastic_flops << ", drive_flops = " << drive_flops
    << ", partition_flops = " << partition_flops << ";\n\n"
    << "void constants(const double* p, double* c) {\n"
    << constants << "}\n\n"
    << "// b[m]: f_e - M_er a_r.\n"
    << "void elastic(const double* q, const double* u, const double* loads, double w3, double w3d, double "
       "hub,\n"
    << "             const double* c, double* b) {\n"
    << "  (void)q; (void)u; (void)loads; (void)w3; (void)w3d; (void)hub; (void)c;\n"
    << elastic << "}\n\n"
    << "// b[m + 3]: f_e - M_er a_r, then M_rr a_r - f_r.\n"
    << "void elastic_drive(const double* q, const double* u, const double* loads, double w3, double w3d, "
       "double hub,\n"
    << "                   const double* c, double* b) {\n"
    << "  (void)q; (void)u; (void)loads; (void)w3; (void)w3d; (void)hub; (void)c;\n"
    << elastic_drive << "}\n"
    << "}  // namespace reduced_" << name << "\n";
  std::ofstream f(argv[5], std::ios::binary);
  f << o.str();
  f.close();
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", argv[5]);
    return 2;
  }
  return 0;
}
