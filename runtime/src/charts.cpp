#include "flexkane/charts.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "flexkane/result.hpp"
#include "process.hpp"

namespace flexkane {
namespace {

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string script(const Chart& c, const std::string& terminal, const std::string& output) {
  std::ostringstream g;
  g << terminal << "\n"
    << "set output " << quote(output) << "\n"
    << "set datafile separator ','\n"
    << "set title " << quote(c.title) << " noenhanced\n"
    << "set xlabel " << quote(c.xlabel) << " noenhanced\n"
    << "set ylabel " << quote(c.ylabel) << " noenhanced\n"
    << "set grid lc rgb '#d0d0d0'\n"
    << "set key " << c.key << " noenhanced\n";
  if (c.xrange) g << "set xrange [" << c.xrange->first << ":" << c.xrange->second << "]\n";
  if (c.yrange) g << "set yrange [" << c.yrange->first << ":" << c.yrange->second << "]\n";
  // Log axes label decades as 0.001, 1e-05 rather than gnuplot's fixed 0.0010000.
  if (c.logx) g << "set logscale x\nset format x '%g'\n";
  if (c.logy) g << "set logscale y\nset format y '%g'\n";
  if (c.equal_axes) g << "set size ratio -1\n";
  for (const auto& e : c.extra) g << e << "\n";
  g << "plot ";
  for (std::size_t i = 0; i < c.series.size(); ++i) {
    const auto& s = c.series[i];
    g << (i ? ", \\\n     " : "") << quote(s.csv) << " every ::1 using " << s.using_ << " with " << s.style
      << " title " << quote(s.title);
  }
  g << "\n";
  return g.str();
}

}  // namespace

bool gnuplot_available() {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / "gnuplot")) return true;
  return false;
}

void render_chart(const Chart& c, const std::string& base) {
  namespace fs = std::filesystem;
  const std::string png = base + ".png", svg = base + ".svg";
  // Draw into temporary names, then rename: a chart is there whole or not at all.
  const std::string tmp_png = base + ".tmp.png", tmp_svg = base + ".tmp.svg";
  const std::string text =
      script(c, "set terminal pngcairo size " + std::to_string(c.width) + "," + std::to_string(c.height) +
                    " font 'sans,11'",
             tmp_png) +
      "\n" + script(c, "set terminal svg size " + std::to_string(c.width) + "," + std::to_string(c.height) + " dynamic",
                    tmp_svg);
  write_file_atomic(base + ".gp", text);
  const int rc = detail::run_process({"gnuplot", base + ".gp"}, base + ".log");
  if (rc != 0 || !fs::exists(tmp_png) || !fs::exists(tmp_svg))
    throw std::runtime_error("gnuplot failed to draw " + base + " (see " + base + ".log" +
                             (rc == -1 ? "; is gnuplot installed?" : "") + ")");
  fs::rename(tmp_png, png);
  fs::rename(tmp_svg, svg);
  std::error_code ec;
  fs::remove(base + ".log", ec);
  // The script as kept names the final files.
  std::string final_text = text;
  for (auto [from, to] : {std::pair{tmp_png, png}, std::pair{tmp_svg, svg}}) {
    for (auto p = final_text.find(from); p != std::string::npos; p = final_text.find(from)) final_text.replace(p, from.size(), to);
  }
  write_file_atomic(base + ".gp", final_text);
}

}  // namespace flexkane
