// flexkane campbell SCENE --omega A:B:N [--methods present,nonlinear,...] [--out DIR] (issue 26,
// docs/linear.md): frequencies of the beam spun at N prescribed constant rates on the scene's hub
// radius, per method and the FE; the kP lines and their crossings; campbell.csv and a chart.
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "flags.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/scene_io.hpp"

namespace flexkane::cli {
namespace {

struct CampbellArgs {
  std::string scene, out, omega, methods, stretch, bending, elements, harmonics = "4";
  bool quiet = false;
  CLI::Option *out_opt = nullptr, *stretch_opt = nullptr, *bending_opt = nullptr, *elements_opt = nullptr,
              *methods_opt = nullptr;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}

void parse_omega(const std::string& text, linear::CampbellSpec& spec) {
  const std::vector<std::string> p = split(text, ':');
  const std::string form =
      "expected A:B:N, N spin rates from A to B rad/s (e.g. 0:10:21); got '" + text + "'";
  if (p.size() != 3) bad_flag("--omega", form);
  try {
    spec.omega_min = number_flag("--omega", p[0]);
    spec.omega_max = number_flag("--omega", p[1]);
    const std::int64_t n = integer_flag("--omega", p[2]);
    if (n < 0 || n > 1000000) bad_flag("--omega", "expected N from 1 to 10000 rates; got " + p[2]);
    spec.count = static_cast<int>(n);
  } catch (const InputError&) {
    bad_flag("--omega", form);
  }
}

std::vector<Method> parse_methods(const std::string& text) {
  std::vector<Method> out;
  for (const std::string& name : split(text, ',')) {
    const auto m = parse_choice<Method>(name);
    if (!m)
      bad_flag("--methods", "expected a comma-separated list of " + choice_list<Method>() + "; got '" + name +
                                "' in '" + text + "'");
    for (Method have : out)
      if (have == *m) bad_flag("--methods", "names " + name + " twice");
    out.push_back(*m);
  }
  return out;
}

int run_campbell(const CampbellArgs& a) {
  namespace fs = std::filesystem;
  std::vector<SceneOverride> o;
  if (a.stretch_opt->count())
    o.push_back({"model.stretch", "--stretch", integer_flag("--stretch", a.stretch)});
  if (a.bending_opt->count())
    o.push_back({"model.bending", "--bending", integer_flag("--bending", a.bending)});
  if (a.elements_opt->count())
    o.push_back({"fe.elements", "--elements", integer_flag("--elements", a.elements)});
  const Scene scene = load_scene(a.scene, o);
  linear::CampbellSpec spec;
  parse_omega(a.omega, spec);
  spec.methods =
      a.methods_opt->count()
          ? parse_methods(a.methods)
          : (linear::have_fe() ? std::vector<Method>{Method::present, Method::classical, Method::fe}
                               : std::vector<Method>{Method::present, Method::classical});
  spec.harmonics = static_cast<int>(count_flag("--harmonics", a.harmonics, 0, 50, "the number of kP lines"));
  linear::check_campbell(spec);
  const std::string out =
      a.out_opt->count() ? a.out : "out/" + fs::path(a.scene).stem().string() + "_campbell";
  check_output_dir("--out", out);
  linear::CampbellResult r;
  try {
    r = linear::campbell(scene, spec, kernel_options(a.quiet));
  } catch (const ModelError& e) {
    throw ModelError(a.scene + ": " + e.what());
  }
  for (const std::string& n : linear::write_campbell(out, r))
    if (!a.quiet) std::cerr << "flexkane campbell: note: " << n << "\n";
  if (!a.quiet) {
    for (const auto& [method, at] : r.lost_at)
      if (std::isfinite(at))
        std::cerr << "flexkane campbell: " << method
                  << ": the lowest chordwise frequency reaches 0 at Omega = " << at
                  << " rad/s (omega_1 at rest " << r.first_bending_frequency << " rad/s)\n";
    std::cerr << "flexkane campbell: " << r.rows.size() << " rows, " << r.crossings.size()
              << " crossings; wrote " << out << "\n";
  }
  return kOk;
}

}  // namespace

Runner add_campbell_command(CLI::App& app) {
  auto a = std::make_shared<CampbellArgs>();
  auto* c = app.add_subcommand(
      "campbell",
      "frequencies against a prescribed constant spin on the scene's hub radius (a Campbell "
      "diagram) per method and the FE; writes DIR/campbell.csv, crossings.csv and a chart");
  c->add_option("scene", a->scene, "scene file (TOML): the beam and the hub radius ([motion] hub_radius)")
      ->required();
  c->add_option("--omega", a->omega, "A:B:N: N spin rates from A to B rad/s")->required();
  a->methods_opt =
      c->add_option("--methods", a->methods,
                    "comma-separated: present, present-sym, classical, consistent, nonlinear, fe (default "
                    "present,classical,fe)");
  a->stretch_opt =
      c->add_option("--stretch", a->stretch, "stretch modes of the modal methods (overrides the scene)");
  a->bending_opt =
      c->add_option("--bending", a->bending, "bending modes of the modal methods (overrides the scene)");
  a->elements_opt = c->add_option("--elements", a->elements, "FE elements (overrides the scene)");
  c->add_option("--harmonics", a->harmonics,
                "the kP excitation lines drawn and crossed, k = 1..K (default 4)");
  a->out_opt = c->add_option("--out", a->out, "output directory (default out/<scene>_campbell)");
  switch_flag(c, "--quiet", a->quiet, "no summary");
  return [a] { return run_campbell(*a); };
}

}  // namespace flexkane::cli
