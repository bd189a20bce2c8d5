// Campbell diagrams (linear.hpp): the beam spun at prescribed constant rates on the scene's hub
// radius, each method linearized about its stretched equilibrium (linearize --steady), the FE from
// its tangent stiffness about its own (fe_spin_modes).
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "flexkane/charts.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/interrupt.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/modes.hpp"
#include "flexkane/result.hpp"
#include "output_dir.hpp"
#include "flexkane/format.hpp"

namespace flexkane::linear {
namespace {

std::string short_num(double v) { return format_g(v, 8); }

// The scene spun at Omega from the start on its hub radius, without its loads.
Scene spun(const Scene& scene, Method method, double omega) {
  Scene s = scene;
  s.method = method;
  s.loads.clear();
  s.initial = {};
  s.motion.kind = Motion::Kind::prescribed;
  s.motion.given = Motion::Given::angular_velocity;
  s.motion.history = {};
  s.motion.history.kind = TimeHistory::Kind::constant;
  s.motion.history.amplitude = omega;
  s.stretch_treatment = StretchTreatment::dynamic;
  return s;
}

void add_rows(CampbellResult& r, const std::string& method, double omega, const std::vector<Mode>& modes,
              int chord, int axial) {
  for (const Mode& m : modes) {
    if (m.kind == "rigid") continue;
    if (m.order > (m.kind == "axial" ? axial : chord)) continue;
    r.rows.push_back({method, omega, m.number, m.frequency, m.kind, m.order});
  }
}

// omega^2 signed: +Im^2 for an oscillating mode, -|lambda|^2 for a lost one.
double signed_square(const CampbellRow& row,
                     const std::map<std::pair<std::string, double>, double>& natural) {
  if (std::isfinite(row.frequency)) return row.frequency * row.frequency;
  const auto it = natural.find({row.method, row.omega});
  return it == natural.end() ? NAN : -it->second * it->second;
}

void find_crossings(CampbellResult& r, const std::map<std::pair<std::string, double>, double>& lost_natural) {
  // Per method, kind and order: the frequency along the Omega grid.
  std::map<std::tuple<std::string, std::string, int>, std::vector<const CampbellRow*>> tracks;
  for (const CampbellRow& row : r.rows) tracks[{row.method, row.kind, row.order}].push_back(&row);
  for (const auto& [key, track] : tracks) {
    const auto& [method, kind, order] = key;
    for (int k = 1; k <= r.spec.harmonics; ++k)
      for (std::size_t i = 1; i < track.size(); ++i) {
        const double w0 = track[i - 1]->omega, w1 = track[i]->omega;
        const double g0 = track[i - 1]->frequency - k * w0, g1 = track[i]->frequency - k * w1;
        if (!(std::isfinite(g0) && std::isfinite(g1)) || (g0 > 0) == (g1 > 0) || g0 == g1) continue;
        const double w = w0 + (w1 - w0) * g0 / (g0 - g1);
        r.crossings.push_back({method, kind, order, k, w, k * w});
      }
    if (kind != "chordwise" || order != 1) continue;
    double lost = NAN;
    for (std::size_t i = 1; i < track.size() && std::isnan(lost); ++i) {
      const double s0 = signed_square(*track[i - 1], lost_natural),
                   s1 = signed_square(*track[i], lost_natural);
      if (s0 > 0 && s1 <= 0) {
        const double a = track[i - 1]->omega * track[i - 1]->omega, b = track[i]->omega * track[i]->omega;
        lost = std::sqrt(a + (b - a) * s0 / (s0 - s1));
      }
    }
    r.lost_at.emplace_back(method, lost);
  }
}

}  // namespace

void check_campbell(const CampbellSpec& s) {
  auto bad = [](const std::string& flag, const std::string& what) { throw InputError(flag, 0, "", what); };
  if (!(std::isfinite(s.omega_min) && std::isfinite(s.omega_max)))
    bad("--omega",
        "expected A:B:N with finite rates A <= B in rad/s; got " + short_num(s.omega_min) + ":" + short_num(s.omega_max));
  if (s.omega_min < 0)
    bad("--omega", "expected rates >= 0 rad/s (the spin's sense does not change the frequencies); got A = " +
                       short_num(s.omega_min));
  if (s.count < 1)
    bad("--omega", "expected N >= 1 rates; got an empty range (N = " + std::to_string(s.count) + ")");
  if (s.omega_min > s.omega_max)
    bad("--omega", "expected A <= B; got an empty range " + short_num(s.omega_min) + ":" + short_num(s.omega_max));
  if (s.count > 10000) bad("--omega", "expected at most 10000 rates; got N = " + std::to_string(s.count));
  if (s.count == 1 && s.omega_min != s.omega_max)
    bad("--omega", "one rate (N = 1) needs A = B; got " + short_num(s.omega_min) + ":" + short_num(s.omega_max));
  if (s.methods.empty()) bad("--methods", "expected at least one method");
  for (Method m : s.methods)
    if (m == Method::fe && !have_fe()) throw EnvironmentError("method fe: this build has no FE reference");
}

CampbellResult campbell(const Scene& scene, const CampbellSpec& spec, const KernelOptions& kernels) {
  check_campbell(spec);
  CampbellResult r;
  r.spec = spec;
  r.hub_radius = scene.motion.hub_radius;
  const Beam& b = scene.beam;
  const double b1 = CantileverModes::bending_root(1);
  r.first_bending_frequency = b1 * b1 * std::sqrt(b.EI / (b.rho * std::pow(b.L, 4)));
  int chord = 3, axial = 1;
  for (Method m : spec.methods)
    if (m != Method::fe) chord = std::max(chord, scene.bending), axial = std::max(axial, scene.stretch);
  std::map<std::pair<std::string, double>, double>
      lost_natural;  // (method, Omega) -> |lambda| of mode chordwise 1
  const int elements = spec.fe_elements > 0 ? spec.fe_elements : scene.fe.elements;
  for (int i = 0; i < spec.count; ++i) {
    const double omega = spec.count == 1
                             ? spec.omega_min
                             : spec.omega_min + (spec.omega_max - spec.omega_min) * i / (spec.count - 1);
    for (Method m : spec.methods) {
      if (interrupt_signal()) throw Interrupted(interrupt_signal(), "at Omega = " + short_num(omega) + " rad/s");
      const std::string name = to_string(m);
      std::vector<Mode> modes;
      if (m == Method::fe) {
        modes = fe_spin_modes(b, r.hub_radius, omega, elements, 2, chord).modes;
      } else {
        LinearizeOptions o;
        o.steady = true;
        o.kernels = kernels;
        o.stations = 2;
        o.steady_origin = "--omega";
        modes = linearize(spun(scene, m, omega), o).modes;
      }
      for (const Mode& md : modes)
        if (md.kind == "chordwise" && md.order == 1) lost_natural[{name, omega}] = md.natural;
      add_rows(r, name, omega, modes, chord, axial);
    }
  }
  find_crossings(r, lost_natural);
  return r;
}

// ---------------------------------------------------------------- output

namespace {

std::string rows_csv(const CampbellResult& r) {
  std::string out = "method,omega,mode,frequency,kind,order\n";
  for (const CampbellRow& row : r.rows)
    out += row.method + "," + csv_number(row.omega) + "," + std::to_string(row.mode) + "," +
           csv_number(row.frequency) + "," + row.kind + "," + std::to_string(row.order) + "\n";
  return out;
}

std::string crossings_csv(const CampbellResult& r) {
  std::string out = "method,kind,order,harmonic,omega,frequency,name\n";
  for (const Crossing& c : r.crossings)
    out += c.method + "," + c.kind + "," + std::to_string(c.order) + "," + std::to_string(c.harmonic) + "," +
           csv_number(c.omega) + "," + csv_number(c.frequency) + "," + c.method + " " + c.kind + " " +
           std::to_string(c.order) + " x " + std::to_string(c.harmonic) + "P\n";
  return out;
}

// One column per (method, kind, order) over the Omega grid, then the kP lines, for the chart.
struct Wide {
  std::string text;
  std::vector<std::tuple<std::string, std::string, int>> columns;
};
Wide wide(const CampbellResult& r) {
  std::vector<double> omegas;
  std::map<std::tuple<std::string, std::string, int>, std::map<double, double>> tracks;
  for (const CampbellRow& row : r.rows) {
    if (omegas.empty() || omegas.back() != row.omega) omegas.push_back(row.omega);
    tracks[{row.method, row.kind, row.order}][row.omega] = row.frequency;
  }
  Wide w;
  w.text = "omega";
  for (const auto& [key, t] : tracks) {
    w.columns.push_back(key);
    w.text += "," + std::get<0>(key) + "_" + std::get<1>(key) + "_" + std::to_string(std::get<2>(key));
  }
  for (int k = 1; k <= r.spec.harmonics; ++k) w.text += "," + std::to_string(k) + "P";
  w.text += "\n";
  for (double om : omegas) {
    w.text += csv_number(om);
    for (const auto& key : w.columns) {
      const auto& t = tracks[key];
      const auto it = t.find(om);
      w.text += "," + csv_number(it == t.end() ? NAN : it->second);
    }
    for (int k = 1; k <= r.spec.harmonics; ++k) w.text += "," + csv_number(k * om);
    w.text += "\n";
  }
  return w;
}

// The chordwise modes on a linear axis (the classical method's loss), or (all) with the axial
// modes far above them on a logarithmic one.
Chart campbell_chart(const CampbellResult& r, const Wide& w, const std::string& dir, bool all) {
  Chart c;
  c.title = std::string("Campbell diagram: ") +
            (all ? "chordwise (solid) and axial (dashed)" : "lowest chordwise") +
            " frequencies; hub radius " + short_num(r.hub_radius) + " m";
  c.xlabel = "spin Omega (rad/s)";
  c.ylabel = "frequency (rad/s)";
  c.key = "outside right";
  c.width = 1100;
  c.height = 640;
  const std::string data = dir + "/campbell_chart.csv", cross = dir + "/crossings.csv";
  std::map<std::string, int> colour;
  double top = 0;
  for (const CampbellRow& row : r.rows)
    if (row.kind == "chordwise" && row.order <= 3 && std::isfinite(row.frequency))
      top = std::max(top, row.frequency);
  top = std::max(top * 1.1, r.spec.harmonics * r.spec.omega_max * 1.05);
  c.yrange = std::make_pair(0.0, top > 0 ? top : 1.0);
  if (all) {
    double high = 1, low = top;
    for (const CampbellRow& row : r.rows)
      if (std::isfinite(row.frequency) && row.frequency > 0)
        high = std::max(high, row.frequency), low = std::min(low, row.frequency);
    c.logy = true;
    c.yrange = std::make_pair(std::max(low * 0.3, 1e-3 * high), high * 1.5);
  }
  for (std::size_t i = 0; i < w.columns.size(); ++i) {
    const auto& [method, kind, order] = w.columns[i];
    const int lc = colour.emplace(method, static_cast<int>(colour.size()) + 1).first->second;
    const bool first = order == 1 && kind == "chordwise";
    if (!all && kind == "axial") continue;
    c.series.push_back(
        {first ? method : "", data, "1:" + std::to_string(i + 2),
         std::string(kind == "axial" ? "linespoints lw 2 dt 2 pt 6 ps 0.6" : "linespoints lw 2 pt 7 ps 0.5") +
             " lc " + std::to_string(lc)});
  }
  for (int k = 1; k <= r.spec.harmonics; ++k)
    c.series.push_back({k == 1 ? "1P, 2P, ... (k Omega)" : "", data,
                        "1:" + std::to_string(static_cast<int>(w.columns.size()) + 1 + k),
                        "lines lw 1 lc rgb '#808080'"});
  if (!r.crossings.empty())
    c.series.push_back({"crossings", cross, "5:6", "points pt 4 ps 1.4 lc rgb 'black'"});
  for (const auto& [method, at] : r.lost_at)
    if (std::isfinite(at) && !all) {
      std::ostringstream l;
      l << "set arrow from " << at << ",0 to " << at << "," << top * 0.35 << " nohead dt 3 lw 2 lc rgb 'red'";
      c.extra.push_back(l.str());
      std::ostringstream t;
      char text[160];
      std::snprintf(text, sizeof text, "%s: mode 1 -> 0 at Omega = %.4g rad/s (omega_1 = %.4g)",
                    method.c_str(), at, r.first_bending_frequency);
      t << "set label " << gnuplot_quote(text) << " at " << at << "," << top * 0.37
        << (at > 0.5 * r.spec.omega_max ? " right" : " left") << " front tc rgb 'red' noenhanced";
      c.extra.push_back(t.str());
    }
  return c;
}

nlohmann::json campbell_json(const CampbellResult& r) {
  nlohmann::json j;
  j["omega"] = {
      {"min", r.spec.omega_min}, {"max", r.spec.omega_max}, {"count", r.spec.count}, {"unit", "rad/s"}};
  for (Method m : r.spec.methods) j["methods"].push_back(to_string(m));
  j["hub_radius"] = r.hub_radius;
  j["harmonics"] = r.spec.harmonics;
  j["first_bending_frequency_at_rest"] = r.first_bending_frequency;
  for (const auto& [method, at] : r.lost_at)
    j["lowest_chordwise_lost_at"][method] = std::isfinite(at) ? nlohmann::json(at) : nlohmann::json(nullptr);
  for (const Crossing& c : r.crossings)
    j["crossings"].push_back({{"method", c.method},
                              {"kind", c.kind},
                              {"order", c.order},
                              {"harmonic", c.harmonic},
                              {"omega", c.omega},
                              {"frequency", c.frequency}});
  j["files"] = {{"campbell", "campbell.csv"},
                {"crossings", "crossings.csv"},
                {"chart", "campbell.png"},
                {"chart_with_axial", "campbell_all.png"}};
  j["notes"] = {"frequencies in rad/s; a lost (non-oscillating) mode has frequency NaN",
                "the scene's loads are left out: the beam spins at each rate from the start"};
  return j;
}

}  // namespace

std::vector<std::string> write_campbell(const std::string& dir, const CampbellResult& r) {
  std::vector<std::string> notices;
  const Wide w = wide(r);
  write_directory(
      dir,
      [&](const std::filesystem::path& d) {
        write_file_atomic((d / "campbell.csv").string(), rows_csv(r));
        write_file_atomic((d / "crossings.csv").string(), crossings_csv(r));
        write_file_atomic((d / "campbell_chart.csv").string(), w.text);
        for (const bool all : {false, true}) {
          const Chart c = campbell_chart(r, w, d.string(), all);
          const std::string base = (d / (all ? "campbell_all" : "campbell")).string();
          if (gnuplot_available()) {
            const std::string warn = render_chart(c, base);
            if (!warn.empty()) notices.push_back("gnuplot: " + warn);
          } else {
            notices.push_back("gnuplot is not installed: " + base + ".gp is written, the picture is not");
            write_chart_script(c, base);
          }
        }
        write_file_atomic((d / "campbell.json").string(), campbell_json(r).dump(2) + "\n");
      },
      [&](const std::filesystem::path& d) {
        write_chart_script(campbell_chart(r, w, d.string(), false), (d / "campbell").string());
        write_chart_script(campbell_chart(r, w, d.string(), true), (d / "campbell_all").string());
      });
  return notices;
}

}  // namespace flexkane::linear
