#include "flexkane/charts.hpp"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "flexkane/errors.hpp"
#include "flexkane/result.hpp"
#include "process.hpp"

namespace flexkane {
namespace {

std::string script(const Chart& c, const std::string& terminal, const std::string& output) {
  std::ostringstream g;
  g << terminal << "\n"
    << "set output " << gnuplot_quote(output) << "\n"
    << "set datafile separator ','\n"
    << "set title " << gnuplot_quote(c.title) << " noenhanced\n"
    << "set xlabel " << gnuplot_quote(c.xlabel) << " noenhanced\n"
    << "set ylabel " << gnuplot_quote(c.ylabel) << " noenhanced\n";
  if (!c.y2label.empty()) g << "set y2label " << gnuplot_quote(c.y2label) << " noenhanced\nset y2tics\nset ytics nomirror\n";
  g << "set grid lc rgb '#d0d0d0'\n"
    << "set key " << c.key << " noenhanced\n";
  if (c.xrange) g << "set xrange [" << c.xrange->first << ":" << c.xrange->second << "]\n";
  if (c.yrange) g << "set yrange [" << c.yrange->first << ":" << c.yrange->second << "]\n";
  // Log axes label decades as 0.001, 1e-05 rather than gnuplot's fixed 0.0010000.
  if (c.logx) g << "set logscale x\nset format x '%g'\n";
  if (c.logy) g << "set logscale y\nset format y '%g'\n";
  if (c.logy2) g << "set logscale y2\nset format y2 '%g'\n";
  if (c.equal_axes) g << "set size ratio -1\n";
  for (const auto& e : c.extra) g << e << "\n";
  g << "plot ";
  for (std::size_t i = 0; i < c.series.size(); ++i) {
    const auto& s = c.series[i];
    g << (i ? ", \\\n     " : "") << gnuplot_quote(s.csv) << (s.every.empty() ? "" : " every " + s.every) << " using "
      << s.using_ << (s.axes.empty() ? "" : " axes " + s.axes) << " with " << s.style << " title " << gnuplot_quote(s.title);
  }
  g << "\n";
  return g.str();
}

GnuplotScript chart_script(const Chart& c) {
  return [c](const std::vector<std::string>& out) {
    const std::string size = std::to_string(c.width) + "," + std::to_string(c.height);
    return script(c, "set terminal pngcairo size " + size + " font 'sans,11'", out.at(0)) + "\n" +
           script(c, "set terminal svg size " + size + " dynamic", out.at(1));
  };
}

// NAME.ext -> NAME.tmp.ext (same directory, same extension: gnuplot's terminals do not care).
// gnuplot exits 0 after writing a cut-off picture (a full disk: a 4096-byte SVG), so a picture
// counts as drawn only when it ends as its format ends: an SVG with </svg>, a PNG with its IEND
// chunk; any other terminal's output when it is not empty.
bool drawn_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad() || data.empty()) return false;
  const auto ends_with = [&](const std::string& tail) {
    std::size_t end = data.find_last_not_of(" \t\r\n");
    if (end == std::string::npos) return false;
    ++end;
    return end >= tail.size() && data.compare(end - tail.size(), tail.size(), tail) == 0;
  };
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".svg") return ends_with("</svg>");
  if (ext == ".png") {
    static const std::string iend("IEND\xae\x42\x60\x82", 8);
    return data.size() >= iend.size() && data.compare(data.size() - iend.size(), iend.size(), iend) == 0;
  }
  return true;
}

std::string temporary_name(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".tmp" + p.extension().string())).string();
}

}  // namespace

std::string gnuplot_quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

bool gnuplot_available() {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / "gnuplot")) return true;
  return false;
}

std::string render_gnuplot(const std::string& base, const std::vector<std::string>& outputs, const GnuplotScript& make_script) {
  namespace fs = std::filesystem;
  // Draw into temporary names, then rename: a picture is there whole or not at all.
  std::vector<std::string> tmp;
  for (const auto& o : outputs) tmp.push_back(temporary_name(o));
  write_file_atomic(base + ".gp", make_script(tmp));
  int rc = 0;
  try {
    rc = detail::run_process({"gnuplot", base + ".gp"}, base + ".log");
  } catch (...) {  // a stop request (interrupt.hpp): no half-drawn picture, script or log stays
    std::error_code ec;
    for (const auto& t : tmp) fs::remove(t, ec);
    fs::remove(base + ".log", ec);
    fs::remove(base + ".gp", ec);
    throw;
  }
  std::string cut_off;  // the first picture gnuplot left incomplete although it exited 0
  for (std::size_t i = 0; i < tmp.size() && rc == 0 && cut_off.empty(); ++i)
    if (!drawn_whole(tmp[i])) cut_off = outputs[i];
  if (rc != 0 || !cut_off.empty()) {
    std::error_code ec;
    for (const auto& t : tmp) fs::remove(t, ec);
    if (!cut_off.empty())
      throw EnvironmentError("gnuplot left " + cut_off + " missing or incomplete (is the disk full? see " + base + ".log)");
    throw EnvironmentError("gnuplot failed to draw " + base + " (see " + base + ".log" +
                           (rc == -1 ? "; is gnuplot installed?" : "") + ")");
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) fs::rename(tmp[i], outputs[i]);
  // gnuplot exits 0 after a warning (an empty data set, a bad range): hand the warnings back.
  std::string warnings;
  {
    std::ifstream log(base + ".log");
    for (std::string line; std::getline(log, line);) {
      std::string lower = line;  // gnuplot writes both "warning:" and "Warning:"
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (lower.find("warning") != std::string::npos) warnings += (warnings.empty() ? "" : "; ") + line;
    }
  }
  std::error_code ec;
  fs::remove(base + ".log", ec);
  write_file_atomic(base + ".gp", make_script(outputs));  // the script as kept names the final files
  return warnings;
}

std::string render_chart(const Chart& c, const std::string& base) {
  return render_gnuplot(base, {base + ".png", base + ".svg"}, chart_script(c));
}

void write_chart_script(const Chart& c, const std::string& base) {
  write_file_atomic(base + ".gp", chart_script(c)({base + ".png", base + ".svg"}));
}

}  // namespace flexkane
