#include "common_figures.hpp"

#include <algorithm>
#include <cmath>

namespace flexkane::paper {

void tip_chart(PaperContext& ctx, const std::string& base, const std::string& title, const RunResult& present,
               const RunResult& other, const std::string& other_column, const std::string& other_title, double t_end,
               const std::string& key, std::optional<std::pair<double, double>> yrange) {
  ctx.write_csv(base + ".csv", {"present", other_column}, {column(present, "tip_lateral"), column(other, "tip_lateral")});
  Chart c;
  c.title = title;
  c.xlabel = "Time (s)";
  c.ylabel = "Lateral deflection (m)";
  c.series = {{"Present modeling", base + ".csv", "1:2", kPresentStyle}, {other_title, base + ".csv", "1:3", kOtherStyle}};
  c.xrange = {{0, t_end}};
  c.yrange = yrange;
  c.key = key;
  ctx.chart(c, base);
}

void trajectory_chart(PaperContext& ctx, const std::string& base, const std::string& title, const RunResult& present,
                      const RunResult& fe) {
  const TimeSeries xp = column(present, "x_left"), yp = column(present, "y_left"), xf = column(fe, "x_left"),
                   yf = column(fe, "y_left");
  ctx.write_csv(base + ".csv", {"x_present", "y_present", "x_fe", "y_fe"}, {xp, yp, xf, yf});
  Chart c;
  c.title = title;
  c.xlabel = "Displacement in x direction (m)";
  c.ylabel = "Displacement in y direction (m)";
  c.series = {{"Present modeling", base + ".csv", "2:3", kPresentStyle}, {kFeTitle, base + ".csv", "4:5", kOtherStyle}};
  c.equal_axes = true;
  c.extra = {"set label 'Initial point' at " + fmt(xp.v[0] + 0.3) + "," + fmt(yp.v[0] + 0.6),
             "set object circle at " + fmt(xp.v[0]) + "," + fmt(yp.v[0]) + " size 0.15 fc rgb 'black' fs solid"};
  ctx.chart(c, base);
}

double max_difference(const RunResult& a, const RunResult& b, const std::string& name) {
  const TimeSeries x = column(a, name), y = column(b, name);
  double d = 0;
  for (std::size_t i = 0; i < std::min(x.v.size(), y.v.size()); ++i) d = std::max(d, std::abs(x.v[i] - y.v[i]));
  return d;
}

}  // namespace flexkane::paper
