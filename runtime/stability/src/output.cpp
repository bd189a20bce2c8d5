// Files of a sweep: cells.csv, boundary.csv, stability.json, and the charts (gnuplot through
// render_chart). Numbers are written in the shortest form that reads back to the same double,
// so reading a part and writing it again gives the same bytes (what merge relies on).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "flexkane/charts.hpp"
#include "flexkane/stability.hpp"
#include "flexkane/output_dir.hpp"
#include "flexkane/format.hpp"

namespace flexkane::stability {
namespace {

namespace fs = std::filesystem;

// Shortest round-trip text; empty for NaN.
std::string fmt(double v) { return std::isnan(v) ? "" : format_shortest(v); }

// Four significant digits, for titles and labels.
std::string short_num(double v) { return format_g(v, 4); }

std::string phase(const StabilitySpec& s, const Cell& c) {
  if (c.ok || std::isnan(c.t_fail)) return "";
  const double tr = c.eta * s.t_star(), tf = 2.5 * tr;
  if (c.t_fail < tr) return "rise";
  if (c.t_fail < tf - tr) return "hold";
  if (c.t_fail < tf) return "fall";
  return "free";
}

const char* kCellColumns =
    "eta,load,outcome,cause,t_fail,tau_fail,phase,det_ratio_at_failure,rcond_at_failure,min_det_ratio,min_rcond,"
    "max_tip_lateral,steps,rhs_evals,t_end,row,kind,seq";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_double(const std::string& s, const std::string& where) {
  if (s.empty()) return kNaN;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) throw InputError(where, 0, "", "'" + s + "' is not a number");
  return v;
}

long parse_long(const std::string& s, const std::string& where) {
  long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw InputError(where, 0, "", "'" + s + "' is not an integer");
  return v;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw InputError(p.string(), 0, "", "cannot read it (is this a stability output directory?)");
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double numj(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : kNaN; }

std::string method_label(const StabilitySpec& s) {
  if (s.method == Method::fe) return "FE reference (" + std::to_string(s.fe.elements) + " elements)";
  return to_string(s.method) + " " + std::to_string(s.stretch) + "x" + std::to_string(s.bending);
}

std::string load_symbol(LoadKind k) {
  switch (k) {
    case LoadKind::torque: return "Tbar_max";
    case LoadKind::axial: return "R1bar_max";
    case LoadKind::lateral: return "R2bar_max";
  }
  return "?";
}

std::string figure(LoadKind k) {
  switch (k) {
    case LoadKind::torque: return "Fig. 11";
    case LoadKind::axial: return "Fig. 12";
    case LoadKind::lateral: return "Fig. 13";
  }
  return "";
}

std::string history_csv(const RunResult& r, const StabilitySpec& spec, double eta, double load_bar) {
  const History& h = r.history;
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < h.columns.size(); ++i)
      if (h.columns[i] == name) return static_cast<long>(i);
    return -1L;
  };
  const long det = col("mass_det_ratio"), rc = col("mass_rcond"), sv = col("mass_min_singular_value"), tip = col("tip_lateral");
  const Scene scene = cell_scene(spec, eta, load_bar);
  const double ts = spec.t_star();
  double sv0 = kNaN;
  std::string out = "t,tau,load,mass_det_ratio,mass_rcond,mass_min_singular_value,singular_value_ratio,tip_lateral_over_L\n";
  for (const auto& row : h.rows) {
    const double t = row[0];
    const double s = sv >= 0 ? row[static_cast<std::size_t>(sv)] : kNaN;
    if (std::isnan(sv0)) sv0 = s;
    const double load = load_value(scene, scene.loads[0], t) / spec.dimensional(1.0);
    out += fmt(t) + "," + fmt(t / ts) + "," + fmt(load) + "," + (det >= 0 ? fmt(row[static_cast<std::size_t>(det)]) : "") + "," +
           (rc >= 0 ? fmt(row[static_cast<std::size_t>(rc)]) : "") + "," + fmt(s) + "," + fmt(s / sv0) + "," +
           (tip >= 0 ? fmt(row[static_cast<std::size_t>(tip)] / spec.beam.L) : "") + "\n";
  }
  return out;
}

void draw_stability_chart(const std::string& dir, const StabilityResult& r) {
  const StabilitySpec& s = r.spec;
  const std::string cells = (fs::path(dir) / "cells.csv").string();
  const std::string boundary = (fs::path(dir) / "boundary.csv").string();
  Chart c;
  c.title = figure(s.load) + " (" + to_string(s.load) + "): " + method_label(s) + ", alpha^2 = " + fmt(std::round(s.beam.slenderness() * s.beam.slenderness())) +
            ", load at d/L = " + fmt(s.location);
  c.xlabel = load_symbol(s.load);
  c.ylabel = "eta = t_r / t*";
  c.xrange = std::pair{0.0, s.load_max};
  c.yrange = std::pair{0.0, s.eta_max + 0.05 * (s.eta_max - s.eta_min)};
  c.key = "below";
  c.width = 900;
  c.height = 760;
  // Outcomes present among the grid cells, each its own colour (cells.csv columns: 1 eta,
  // 2 load, 4 cause, 17 kind).
  const std::vector<std::pair<std::string, std::string>> causes{
      {"singular_mass", "#d62728"}, {"step_floor", "#ff7f0e"}, {"not_finite", "#9467bd"}, {"step_budget", "#8c564b"},
      {"gsl", "#7f7f7f"},           {"newton", "#1f77b4"},     {"error", "#000000"},      {"unknown", "#bcbd22"}};
  std::map<std::string, int> seen;
  for (const Cell& cell : r.cells)
    if (cell.kind == "grid") ++seen[cell.ok ? "pass" : cell.failure];
  if (seen.count("pass"))
    c.series.push_back({"pass (" + std::to_string(seen["pass"]) + ")", cells,
                        "2:((strcol(17) eq 'grid' && strcol(3) eq 'pass') ? $1 : 1/0)", "points pt 7 ps 0.9 lc rgb '#2ca02c'"});
  for (const auto& [cause, colour] : causes)
    if (seen.count(cause))
      c.series.push_back({"fail: " + cause + " (" + std::to_string(seen[cause]) + ")", cells,
                          "2:((strcol(17) eq 'grid' && strcol(4) eq '" + cause + "') ? $1 : 1/0)",
                          "points pt 5 ps 0.9 lc rgb '" + colour + "'"});
  c.series.push_back({"bisection runs", cells, "2:((strcol(17) eq 'bisect') ? $1 : 1/0)", "points pt 1 ps 0.5 lc rgb '#555555'"});
  c.series.push_back({"boundary (bisection, tol " + fmt(s.tolerance) + ")", boundary, "2:1", "linespoints lw 2 pt 7 ps 0.6 lc rgb 'black'"});
  if (const auto paper = paper_load_axis(s.load)) {
    if (*paper < s.load_max) {
      c.extra.push_back("set arrow from " + fmt(*paper) + ", graph 0 to " + fmt(*paper) + ", graph 1 nohead dt 2 lw 1.5 lc rgb '#444444'");
      c.extra.push_back("set label \"paper's " + figure(s.load) + " axis: 0.." + fmt(*paper) + "\" at " + fmt(*paper) +
                        ", graph 0.97 left offset 0.5,0 front noenhanced");
    } else {
      c.title += " (load axis: the paper's 0.." + fmt(*paper) + ")";
    }
  } else {
    c.title += " (our copy of " + figure(s.load) + " prints no axis)";
  }
  render_chart(c, (fs::path(dir) / "stability").string());
}

void draw_mechanism_chart(const std::string& dir, const StabilityResult& r) {
  const Mechanism& m = *r.mechanism;
  const StabilitySpec& s = r.spec;
  const std::string pass = (fs::path(dir) / "mechanism_pass.csv").string();
  const std::string fail = (fs::path(dir) / "mechanism_fail.csv").string();
  const std::string half = (fs::path(dir) / "mechanism_half.csv").string();
  Chart c;
  c.title = "Mass matrix along three runs at eta = " + short_num(m.eta) + ": " + method_label(s) + ", " + to_string(s.load);
  c.xlabel = "tau = t / t*";
  c.ylabel = "ratio to the value at t = 0";
  c.logy = true;
  c.key = "below";
  c.width = 1000;
  c.height = 720;
  const std::string lp = load_symbol(s.load) + " = " + short_num(m.load_pass) + " (" + (m.pass.ok ? "passes" : "fails: " + m.pass.failure) + ")";
  const std::string lf = load_symbol(s.load) + " = " + short_num(m.load_fail) + " (" + (m.fail.ok ? "passes" : "fails: " + m.fail.failure) + ")";
  const std::string lh = load_symbol(s.load) + " = " + short_num(m.load_half) + " (" + (m.half.ok ? "passes" : "fails: " + m.half.failure) + ")";
  c.series.push_back({"det M / det M0, " + lh, half, "2:4", "lines lw 2 lc rgb '#1f77b4'"});
  c.series.push_back({"det M / det M0, " + lp, pass, "2:4", "lines lw 5 lc rgb '#98df8a'"});
  c.series.push_back({"sigma_min(M) / sigma_min(M0), " + lp, pass, "2:7", "lines lw 1.5 dt 2 lc rgb '#1a6b1a'"});
  c.series.push_back({"det M / det M0, " + lf, fail, "2:4", "lines lw 5 lc rgb '#ff9896'"});
  c.series.push_back({"sigma_min(M) / sigma_min(M0), " + lf, fail, "2:7", "lines lw 1.5 dt 2 lc rgb '#8b0000'"});
  const double ts = s.t_star(), tr = m.eta;
  c.extra.push_back("set arrow from " + fmt(tr) + ", graph 0 to " + fmt(tr) + ", graph 1 nohead dt 3 lc rgb '#888888'");
  c.extra.push_back("set arrow from " + fmt(1.5 * tr) + ", graph 0 to " + fmt(1.5 * tr) + ", graph 1 nohead dt 3 lc rgb '#888888'");
  c.extra.push_back("set arrow from " + fmt(2.5 * tr) + ", graph 0 to " + fmt(2.5 * tr) + ", graph 1 nohead dt 3 lc rgb '#888888'");
  c.extra.push_back("set label 't_r' at " + fmt(tr) + ", graph 0.96 offset 0.3,0 noenhanced");
  c.extra.push_back("set label 't_f - t_r' at " + fmt(1.5 * tr) + ", graph 0.96 offset 0.3,0 noenhanced");
  c.extra.push_back("set label 't_f' at " + fmt(2.5 * tr) + ", graph 0.96 offset 0.3,0 noenhanced");
  if (!m.fail.ok) {
    const double tf = m.fail.extra.contains("t_failed") ? m.fail.extra["t_failed"].get<double>() : m.fail.t_reached;
    c.extra.push_back("set label 'fails at tau = " + fmt(std::round(tf / ts * 1e4) / 1e4) + "' at " + fmt(tf / ts) +
                      ", graph 0.5 right offset -0.5,0 tc rgb '#d62728' noenhanced");
  }
  render_chart(c, (fs::path(dir) / "mechanism").string());
}

nlohmann::json summary_json(const StabilityResult& r) {
  nlohmann::json j;
  j["spec"] = to_json(r.spec);
  j["shard"] = r.shard;
  j["shards"] = r.shards;
  j["complete"] = r.complete();
  nlohmann::json rows = nlohmann::json::array();
  for (const BoundaryPoint& b : r.boundary)
    rows.push_back({{"row", b.row},
                    {"eta", b.eta},
                    {"critical_load", jnum(b.critical)},
                    {"lo", jnum(b.lo)},
                    {"hi", jnum(b.hi)},
                    {"found", b.found},
                    {"first_fail_k", b.first_fail_k},
                    {"passes_above", b.passes_above}});
  j["boundary"] = rows;
  std::map<std::string, long> counts;
  long errors = 0;
  for (const Cell& c : r.cells) {
    ++counts[c.ok ? "pass" : c.failure];
    errors += c.failure == "error";
  }
  j["outcomes"] = counts;
  j["cells"] = r.cells.size();
  j["errors"] = errors;
  for (const Cell& c : r.cells)
    if (c.failure == "error") {
      j["first_error"] = {{"eta", c.eta}, {"load", c.load}, {"message", c.error}};
      break;
    }
  // Not deterministic (the only part of the output that is not).
  j["timing"] = {{"wall_s", r.wall_s}, {"cell_wall_s", r.cell_wall_s}, {"cell_cpu_s", r.cell_cpu_s}, {"threads", r.threads}};
  if (r.mechanism) {
    const Mechanism& m = *r.mechanism;
    auto run = [&](const RunResult& x, double load) {
      nlohmann::json o{{"load", load}, {"status", x.ok ? "ok" : "failed"}, {"t_reached", x.t_reached}};
      if (!x.ok) {
        o["failure"] = x.failure;
        o["reason"] = x.reason;
      }
      return o;
    };
    j["mechanism"] = {{"eta", m.eta},
                      {"pass", run(m.pass, m.load_pass)},
                      {"fail", run(m.fail, m.load_fail)},
                      {"half", run(m.half, m.load_half)}};
  }
  j["files"] = {{"cells", "cells.csv"}, {"boundary", "boundary.csv"}};
  return j;
}

}  // namespace

std::string cells_csv(const StabilityResult& r) {
  std::string out = std::string(kCellColumns) + "\n";
  const double ts = r.spec.t_star();
  for (const Cell& c : r.cells) {
    const bool failed = !c.ok;
    out += fmt(c.eta) + "," + fmt(c.load) + "," + (c.ok ? "pass" : (c.failure == "error" ? "error" : "fail")) + "," + c.failure + "," +
           (failed ? fmt(c.t_fail) : "") + "," + (failed ? fmt(c.t_fail / ts) : "") + "," + phase(r.spec, c) + "," +
           (failed ? fmt(c.det_ratio_at_failure) : "") + "," + (failed ? fmt(c.rcond_at_failure) : "") + "," + fmt(c.min_det_ratio) + "," +
           fmt(c.min_rcond) + "," + fmt(c.max_tip_lateral) + "," + std::to_string(c.steps) + "," + std::to_string(c.rhs_evals) + "," +
           fmt(c.t_end) + "," + std::to_string(c.row) + "," + c.kind + "," + std::to_string(c.seq) + "\n";
  }
  return out;
}

std::string boundary_csv(const StabilityResult& r) {
  std::string out = "eta,critical_load\n";
  for (const BoundaryPoint& b : r.boundary) out += fmt(b.eta) + "," + (b.found ? fmt(b.critical) : "nan") + "\n";
  return out;
}

namespace {
void write_stability_files(const std::string& dir, const StabilityResult& r, bool charts) {
  const fs::path d(dir);
  write_file_atomic((d / "cells.csv").string(), cells_csv(r));
  write_file_atomic((d / "boundary.csv").string(), boundary_csv(r));
  if (r.mechanism) {
    write_file_atomic((d / "mechanism_pass.csv").string(), history_csv(r.mechanism->pass, r.spec, r.mechanism->eta, r.mechanism->load_pass));
    write_file_atomic((d / "mechanism_fail.csv").string(), history_csv(r.mechanism->fail, r.spec, r.mechanism->eta, r.mechanism->load_fail));
    write_file_atomic((d / "mechanism_half.csv").string(), history_csv(r.mechanism->half, r.spec, r.mechanism->eta, r.mechanism->load_half));
  }
  if (charts && r.complete()) {
    draw_stability_chart(dir, r);
    if (r.mechanism) draw_mechanism_chart(dir, r);
  }
  // Last: stability.json present means the files beside it are whole.
  write_file_atomic((d / "stability.json").string(), summary_json(r).dump(2) + "\n");
}
}  // namespace

void write_stability(const std::string& dir, const StabilityResult& r, bool charts) {
  // Whole or not at all (issue 30): written into a private sibling, then put in place; an earlier
  // plane's directory is replaced whole, and a directory that holds other files keeps them.
  StagedDirectory staged(dir);
  try {
    write_stability_files(staged.path(), r, charts);
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));
  }
  std::vector<std::string> remove{"stability.json", "cells.csv", "boundary.csv"};
  for (const char* base : {"mechanism_pass", "mechanism_fail", "mechanism_half"}) remove.push_back(std::string(base) + ".csv");
  for (const char* base : {"stability", "mechanism"})
    for (const char* ext : {".png", ".svg", ".gp"}) remove.push_back(std::string(base) + ext);
  staged.commit([&](const std::string& d) { return holds_only(d, remove); }, remove);
}

StabilityResult read_stability(const std::string& dir) {
  const fs::path d(dir);
  const fs::path jp = d / "stability.json", cp = d / "cells.csv";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(jp));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(jp.string(), 0, "", std::string("not valid JSON (") + e.what() + ")");
  }
  StabilityResult r;
  try {
    r.spec = spec_from_json(j.at("spec"));
    r.shard = j.at("shard").get<int>();
    r.shards = j.at("shards").get<int>();
    for (const auto& b : j.at("boundary")) {
      BoundaryPoint p;
      p.row = b.at("row").get<int>();
      p.eta = b.at("eta").get<double>();
      p.critical = numj(b.at("critical_load"));
      p.lo = numj(b.at("lo"));
      p.hi = numj(b.at("hi"));
      p.found = b.at("found").get<bool>();
      p.first_fail_k = b.at("first_fail_k").get<int>();
      p.passes_above = b.at("passes_above").get<bool>();
      r.boundary.push_back(p);
    }
    const auto& t = j.at("timing");
    r.wall_s = t.at("wall_s").get<double>();
    r.cell_wall_s = t.at("cell_wall_s").get<double>();
    r.cell_cpu_s = t.value("cell_cpu_s", 0.0);
    r.threads = t.at("threads").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(jp.string(), 0, "", e.what());
  } catch (const InputError& e) {  // the spec's checks (spec_from_json)
    throw InputError(jp.string(), 0, "", e.what());
  }
  std::istringstream in(read_text(cp));
  std::string line;
  std::getline(in, line);
  if (line != kCellColumns) throw InputError(cp.string(), 0, "", "unexpected header (expected '" + std::string(kCellColumns) + "')");
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const auto f = split(line);
    const std::string where = cp.string() + ":" + std::to_string(n);
    if (f.size() != 18) throw InputError(where, 0, "", "expected 18 fields, found " + std::to_string(f.size()));
    Cell c;
    c.eta = parse_double(f[0], where);
    c.load = parse_double(f[1], where);
    // A cell's place in the plane: finite, or the merged sweep would draw and bisect nonsense.
    if (!std::isfinite(c.eta) || !std::isfinite(c.load) || c.eta <= 0)
      throw InputError(where, 0, "", "a cell at eta = " + f[0] + ", load = " + f[1] + "; expected a positive eta and a finite load");
    c.ok = f[2] == "pass";
    c.failure = f[3];
    if (c.failure == "error") c.error = "(read back from " + cp.string() + ")";
    c.t_fail = parse_double(f[4], where);
    c.det_ratio_at_failure = parse_double(f[7], where);
    c.rcond_at_failure = parse_double(f[8], where);
    c.min_det_ratio = parse_double(f[9], where);
    c.min_rcond = parse_double(f[10], where);
    c.max_tip_lateral = parse_double(f[11], where);
    c.steps = parse_long(f[12], where);
    c.rhs_evals = parse_long(f[13], where);
    c.t_end = parse_double(f[14], where);
    c.row = static_cast<int>(parse_long(f[15], where));
    c.kind = f[16];
    c.seq = static_cast<int>(parse_long(f[17], where));
    r.cells.push_back(std::move(c));
  }
  return r;
}

}  // namespace flexkane::stability
