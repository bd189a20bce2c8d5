// Writing linear models and Campbell diagrams (linear.hpp): JSON, CSV, .npz and charts; a new
// output directory appears whole, every file is written whole.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "flexkane/charts.hpp"
#include "flexkane/errors.hpp"
#include "flexkane/linear.hpp"
#include "flexkane/result.hpp"
#include "output_dir.hpp"
#include "flexkane/format.hpp"
#include "flexkane/output_dir.hpp"

namespace flexkane::linear {

namespace fs = std::filesystem;

std::string csv_number(double v) { return std::isnan(v) ? "NaN" : format_g(v, 17); }

// The directory written whole (StagedDirectory): into a private sibling, renamed in; an existing
// directory gets the staged files moved in one by one, each whole. write(staging) writes the
// files; after they are in place, fix(final) may rewrite what names its own directory (the
// charts' scripts).
void write_directory(const std::string& dir, const std::function<void(const fs::path&)>& write,
                     const std::function<void(const fs::path&)>& fix) {
  StagedDirectory staged(dir);
  try {
    write(staged.path());
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));
  }
  staged.commit([](const std::string&) { return false; });  // an existing directory keeps its other files
  fs::path target = fs::path(dir).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();
  fix(target);
}

namespace {

std::string matrix_csv(const Eigen::MatrixXd& m) {
  std::string out;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out += (c ? "," : "") + csv_number(m(r, c));
    out += '\n';
  }
  return out;
}

nlohmann::json names(const std::vector<std::string>& n, const std::vector<std::string>& u) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t i = 0; i < n.size(); ++i) a.push_back({{"name", n[i]}, {"unit", u[i]}});
  return a;
}

nlohmann::json mode_json(const Mode& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"number", m.number},
          {"kind", m.kind},
          {"order", m.order},
          {"eigenvalue", {m.eigenvalue.real(), m.eigenvalue.imag()}},
          {"oscillating", m.oscillating},
          {"frequency_rad_s", num(m.frequency)},
          {"frequency_hz", num(m.frequency / (2 * M_PI))},
          {"natural_rad_s", m.natural},
          {"damping_ratio", m.damping_ratio}};
}

std::string modes_csv(const std::string& method, const std::vector<Mode>& modes) {
  std::string out;
  for (const Mode& m : modes)
    out += method + "," + std::to_string(m.number) + "," + m.kind + "," + std::to_string(m.order) + "," +
           csv_number(m.eigenvalue.real()) + "," + csv_number(m.eigenvalue.imag()) + "," +
           csv_number(m.frequency) + "," + csv_number(m.frequency / (2 * M_PI)) + "," +
           csv_number(m.natural) + "," + csv_number(m.damping_ratio) + "\n";
  return out;
}

std::string shapes_csv(const std::string& method, const std::vector<Mode>& modes,
                       const std::vector<double>& x) {
  std::string out;
  for (const Mode& m : modes) {
    if (m.kind == "rigid" || m.lateral.size() != x.size()) continue;
    for (std::size_t s = 0; s < x.size(); ++s)
      out += method + "," + std::to_string(m.number) + "," + m.kind + "," + std::to_string(m.order) + "," +
             csv_number(x[s]) + "," + csv_number(m.lateral[s]) + "," + csv_number(m.axial[s]) + "\n";
  }
  return out;
}

// The lowest elastic modes' shapes, one column pair per mode, for the chart.
std::string shapes_wide(const std::vector<Mode>& modes, const std::vector<double>& x, int count,
                        std::vector<const Mode*>& used) {
  for (const Mode& m : modes)
    if (m.kind != "rigid" && static_cast<int>(used.size()) < count && m.lateral.size() == x.size())
      used.push_back(&m);
  std::string out = "x";
  for (const Mode* m : used)
    out += ",lateral_" + std::to_string(m->number) + ",axial_" + std::to_string(m->number);
  out += "\n";
  for (std::size_t s = 0; s < x.size(); ++s) {
    out += csv_number(x[s]);
    for (const Mode* m : used) out += "," + csv_number(m->lateral[s]) + "," + csv_number(m->axial[s]);
    out += "\n";
  }
  return out;
}

Chart shapes_chart(const LinearModel& lm, const std::vector<const Mode*>& used, const std::string& csv) {
  Chart c;
  c.title = "Mode shapes of " + lm.model + " at the operating point (" + point_kind_name(lm.point.kind) + ")";
  c.xlabel = "x (m)";
  c.ylabel = lm.method == "fe" ? "u2 (solid), u1 (dashed) in frame A; max |.| = 1"
                               : "u2 (solid), stretch s (dashed); max |.| = 1";
  c.key = "outside right";
  for (std::size_t i = 0; i < used.size(); ++i) {
    const Mode& m = *used[i];
    char title[96];
    std::snprintf(title, sizeof title, "%d %s %d: %.4g rad/s", m.number, m.kind.c_str(), m.order,
                  m.oscillating ? m.frequency : m.natural);
    const int col = 2 + 2 * static_cast<int>(i);
    c.series.push_back({title, csv, "1:" + std::to_string(col), "lines lw 2 lc " + std::to_string(i + 1)});
    c.series.push_back(
        {"", csv, "1:" + std::to_string(col + 1), "lines lw 1 dt 2 lc " + std::to_string(i + 1)});
  }
  return c;
}

nlohmann::json model_json(const LinearModel& lm, const std::vector<FeSpin>& fe) {
  const OperatingPoint& p = lm.point;
  nlohmann::json j;
  j["method"] = lm.method;
  j["model"] = lm.model;
  if (lm.method == "fe") {
    j["elements"] = lm.elements;
    j["frame"] = lm.frame;
  } else {
    j["stretch_modes"] = lm.stretch;
    j["bending_modes"] = lm.bending;
  }
  j["motion"] = lm.prescribed ? "prescribed" : "free";
  if (lm.prescribed) j["hub_radius"] = lm.hub_radius;
  j["form"] = "x' = A x + B w, y = C x + D w; x, w, y deviations from the operating point";
  j["states"] = names(lm.state_names, lm.state_units);
  j["inputs"] = names(lm.input_names, lm.input_units);
  j["outputs"] = names(lm.output_names, lm.output_units);
  nlohmann::json op = {{"kind", point_kind_name(p.kind)}, {"how", p.how}, {"t", p.t}, {"omega", p.omega}};
  const int N = static_cast<int>(p.state.size()), n = N / 2;
  op["q"] = std::vector<double>(p.state.begin(), p.state.begin() + n);
  op["u"] = std::vector<double>(p.state.begin() + n, p.state.end());
  op["inputs"] = p.inputs;
  if (!p.outputs.empty()) op["outputs"] = p.outputs;
  if (p.kind != PointKind::at_time)
    op.update(
        {{"residual_N", p.residual}, {"residual_scale_N", p.residual_scale}, {"iterations", p.iterations}});
  j["operating_point"] = op;
  j["files"] = {{"A", "A.csv"},
                {"B", "B.csv"},
                {"C", "C.csv"},
                {"D", "D.csv"},
                {"npz", "linear_model.npz"},
                {"modes", "modes.csv"},
                {"mode_shapes", "mode_shapes.csv"}};
  nlohmann::json ev = nlohmann::json::array();
  for (Eigen::Index k = 0; k < lm.eigenvalues.size(); ++k)
    ev.push_back({lm.eigenvalues[k].real(), lm.eigenvalues[k].imag()});
  j["eigenvalues"] = ev;
  for (const Mode& m : lm.modes) j["modes"].push_back(mode_json(m));
  for (const FeSpin& f : fe) {
    nlohmann::json fj = {{"elements", f.elements},
                         {"omega", f.omega},
                         {"newton_iterations", f.iterations},
                         {"residual_N", f.residual},
                         {"tip_axial_m", f.tip_axial}};
    for (const Mode& m : f.modes) fj["modes"].push_back(mode_json(m));
    j["fe"].push_back(fj);
  }
  j["notes"] = lm.notes;
  return j;
}

const char* kModesHeader =
    "method,number,kind,order,re,im,frequency_rad_s,frequency_hz,natural_rad_s,damping_ratio\n";
const char* kShapesHeader = "method,number,kind,order,x,lateral,axial\n";

}  // namespace

std::vector<std::string> write_linear_model(const std::string& dir, const LinearModel& lm,
                                            const std::vector<FeSpin>& fe) {
  std::vector<std::string> notices;
  std::vector<const Mode*> used;
  const std::string wide = shapes_wide(lm.modes, lm.stations, 6, used);
  auto chart_at = [&](const fs::path& d) {
    return shapes_chart(lm, used, (d / "mode_shapes_chart.csv").string());
  };
  bool drew = false;
  write_directory(
      dir,
      [&](const fs::path& d) {
        write_file_atomic((d / "A.csv").string(), matrix_csv(lm.A));
        write_file_atomic((d / "B.csv").string(), matrix_csv(lm.B));
        write_file_atomic((d / "C.csv").string(), matrix_csv(lm.C));
        write_file_atomic((d / "D.csv").string(), matrix_csv(lm.D));
        write_file_atomic(
            (d / "linear_model.npz").string(),
            npz_bytes({npz_matrix("A", lm.A), npz_matrix("B", lm.B), npz_matrix("C", lm.C),
                       npz_matrix("D", lm.D), npz_complex("eigenvalues", lm.eigenvalues),
                       npz_strings("state_names", lm.state_names), npz_strings("input_names", lm.input_names),
                       npz_strings("output_names", lm.output_names)}));
        std::string modes = kModesHeader + modes_csv(lm.method, lm.modes);
        std::string shapes = kShapesHeader + shapes_csv(lm.method, lm.modes, lm.stations);
        for (const FeSpin& f : fe) {
          modes += modes_csv("fe", f.modes);
          shapes += shapes_csv("fe", f.modes, f.stations);
        }
        write_file_atomic((d / "modes.csv").string(), modes);
        write_file_atomic((d / "mode_shapes.csv").string(), shapes);
        write_file_atomic((d / "mode_shapes_chart.csv").string(), wide);
        if (gnuplot_available() && !used.empty()) {
          const std::string w = render_chart(chart_at(d), (d / "mode_shapes").string());
          if (!w.empty()) notices.push_back("gnuplot: " + w);
          drew = true;
        } else {
          notices.push_back("gnuplot is not installed: mode_shapes.gp is written, the picture is not");
          write_chart_script(chart_at(d), (d / "mode_shapes").string());
        }
        // Last: linear_model.json present means the files beside it are whole.
        write_file_atomic((d / "linear_model.json").string(), model_json(lm, fe).dump(2) + "\n");
      },
      [&](const fs::path& d) { write_chart_script(chart_at(d), (d / "mode_shapes").string()); });
  (void)drew;
  return notices;
}

}  // namespace flexkane::linear
