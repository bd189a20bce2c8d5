// What the sections of the paper report share: the options, the document being written, the
// runs (each run once per key, written to runs/KEY/), and the figure writers. Internal to the
// paper module. Sections run on several threads at once (paper.cpp): everything here may be
// called from any of them.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "flexkane/charts.hpp"
#include "flexkane/paper/document.hpp"
#include "flexkane/paper/paper.hpp"
#include "flexkane/result.hpp"
#include "flexkane/scene.hpp"

namespace flexkane::paper {

// One history column of a run against time (the paper's curves).
struct TimeSeries {
  std::vector<double> t, v;
};
TimeSeries column(const RunResult& run, const std::string& name);
double max_abs(const TimeSeries& s);
// %.Ng, "n/a" when not finite: how numbers appear in the report.
std::string fmt(double v, int digits = 4);

// Line styles of the paper's figures: the present method solid black, the other dashed red.
inline constexpr const char* kPresentStyle = "lines lw 2 lc rgb '#000000'";
inline constexpr const char* kOtherStyle = "lines lw 2 dt 2 lc rgb '#d62728'";

class PaperContext {
 public:
  explicit PaperContext(const PaperOptions& options);

  const PaperOptions& options() const { return options_; }
  bool quick() const { return options_.quick; }
  // The part of the report that the calling thread's section writes (write_into), else the
  // report's own document. write_paper puts the parts together in the sections' order.
  Document& document();
  // Makes `part` the calling thread's document (nullptr: the report's own again).
  static void write_into(Document* part);

  // A scene file of the scenes directory (with --quick at most 6 s long).
  Scene scene(const std::string& file) const;
  // Runs `scene` once per key (later calls with the key return the first run, whatever scene
  // they pass; a call while another section runs the key waits for it) and writes
  // runs/KEY/{history.csv,summary.json}. `what` names it in progress.
  const RunResult& run(const std::string& key, const Scene& scene, const std::string& what, bool keep_states = false);
  const std::map<std::string, RunResult>& runs() const { return runs_; }

  // OUT/file: t and the named series side by side (NaN where a run had stopped).
  void write_csv(const std::string& file, const std::vector<std::string>& names, const std::vector<TimeSeries>& columns) const;
  // Draws OUT/base.{png,svg,gp}; the series' CSV names are relative to OUT.
  void chart(Chart chart, const std::string& base);
  bool has_figure(const std::string& base) const;

  std::string path(const std::string& relative) const;  // OUT/relative
  void log(const std::string& line) const;              // a progress line unless quiet
  double elapsed_s() const;                             // wall time since the start

 private:
  PaperOptions options_;
  Document document_;
  mutable std::mutex mutex_;  // runs_, running_, figures_
  std::condition_variable finished_;
  std::map<std::string, RunResult> runs_;
  std::set<std::string> running_;  // keys some section is running now
  std::atomic<int> runs_started_{0};
  std::vector<std::string> figures_;
  std::chrono::steady_clock::time_point start_;
};

// The paper's scenes and the runs several sections share. Keys: p1_caseN_METHOD, p2_METHOD.
Scene problem1_scene(const PaperContext& ctx, int case_number);  // 1, 2, 3
Scene problem2_scene(const PaperContext& ctx);
Scene with_method(Scene scene, const std::string& method);
// method: "present" (the scene's own: 2 + 3 modes), "classical", "fe". Problem 1 case 2 and
// Problem 2 with the present method keep their states (shapes, Fig. 9).
const RunResult& problem1_run(PaperContext& ctx, int case_number, const std::string& method);
const RunResult& problem2_run(PaperContext& ctx, const std::string& method);

}  // namespace flexkane::paper
