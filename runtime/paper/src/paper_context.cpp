#include "paper_context.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "flexkane/scene_io.hpp"
#include "flexkane/run.hpp"
#include "flexkane/format.hpp"

namespace flexkane::paper {

namespace fs = std::filesystem;

TimeSeries column(const RunResult& r, const std::string& name) {
  TimeSeries s;
  const std::size_t t = r.history.column("t"), c = r.history.column(name);
  for (const auto& row : r.history.rows) {
    s.t.push_back(row[t]);
    s.v.push_back(row[c]);
  }
  return s;
}

double max_abs(const TimeSeries& s) {
  double m = 0;
  for (double v : s.v) m = std::max(m, std::abs(v));
  return m;
}

std::string fmt(double v, int digits) { return std::isfinite(v) ? format_g(v, digits) : "n/a"; }

PaperContext::PaperContext(const PaperOptions& options)
    : options_(options), document_("flexkane: Seo & Yoo (2002) reproduced"), start_(std::chrono::steady_clock::now()) {}

Scene PaperContext::scene(const std::string& file) const {
  Scene s = load_scene((fs::path(options_.scenes_dir) / file).string());
  if (options_.quick) s.output.t_end = std::min(s.output.t_end, 6.0);
  return s;
}

namespace {
thread_local Document* t_part = nullptr;
}  // namespace

Document& PaperContext::document() { return t_part ? *t_part : document_; }
void PaperContext::write_into(Document* part) { t_part = part; }

const RunResult& PaperContext::run(const std::string& key, const Scene& s, const std::string& what, bool keep_states) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&] { return running_.count(key) == 0; });
    if (auto it = runs_.find(key); it != runs_.end()) return it->second;
    running_.insert(key);
  }
  // Whatever happens, the key is free again for a section waiting on it.
  struct Release {
    PaperContext& ctx;
    const std::string& key;
    ~Release() {
      std::lock_guard<std::mutex> lock(ctx.mutex_);
      ctx.running_.erase(key);
      ctx.finished_.notify_all();
    }
  } release{*this, key};
  const int number = ++runs_started_;
  RunResult r;
  if (s.method == Method::fe && !has_fe()) {
    r.ok = false;
    r.failure = "unavailable";
    r.reason = "this build has no FE reference";
  } else {
    SimulateOptions o;
    o.kernels = options_.kernels;
    // Every modal run keeps its states (a few kB): sections sharing a key may ask in any order.
    o.keep_states = keep_states || is_modal(s.method);
    r = flexkane::run(s, o);
  }
  // One line per run, written whole (sections run in parallel).
  if (!options_.quiet)
    std::cerr << "flexkane paper: [" + std::to_string(number) + "] " + what + " ... " +
                     (r.ok ? "ok" : "failed (" + r.reason + ")") + ", " + fmt(r.wall_s, 3) + " s\n"
              << std::flush;
  write_run(path("runs/" + key), r);  // history and summary only
  std::lock_guard<std::mutex> lock(mutex_);
  return runs_.emplace(key, std::move(r)).first->second;
}

void PaperContext::write_csv(const std::string& file, const std::vector<std::string>& names,
                             const std::vector<TimeSeries>& cols) const {
  std::size_t rows = 0;
  for (const auto& c : cols) rows = std::max(rows, c.t.size());
  std::ostringstream o;
  o << "t";
  for (const auto& n : names) o << "," << n;
  o << "\n";
  for (std::size_t i = 0; i < rows; ++i) {
    double t = NAN;
    for (const auto& c : cols)
      if (i < c.t.size()) t = c.t[i];
    o << format_g(t, 6);
    for (const auto& c : cols) o << ',' << (i < c.v.size() ? format_g(c.v[i], 9) : std::string("NaN"));
    o << "\n";
  }
  write_file_atomic(path(file), o.str());
}

void PaperContext::chart(Chart c, const std::string& base) {
  for (auto& s : c.series) s.csv = path(s.csv);
  // gnuplot draws after a warning (an empty range, a bad aspect ratio): say so even when quiet.
  const std::string warnings = render_chart(c, path(base));
  if (!warnings.empty()) std::cerr << "flexkane paper: note: gnuplot warned while drawing " << base << ": " << warnings << "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  figures_.push_back(base);
}

bool PaperContext::has_figure(const std::string& base) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::find(figures_.begin(), figures_.end(), base) != figures_.end();
}

std::string PaperContext::path(const std::string& relative) const { return (fs::path(options_.out_dir) / relative).string(); }

void PaperContext::log(const std::string& line) const {
  if (!options_.quiet) std::cerr << "flexkane paper: " + line + "\n" << std::flush;
}

double PaperContext::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

// ------------------------------------------------------------------ the shared runs

Scene problem1_scene(const PaperContext& ctx, int case_number) {
  return ctx.scene("problem1_case" + std::to_string(case_number) + ".toml");
}
Scene problem2_scene(const PaperContext& ctx) { return ctx.scene("problem2.toml"); }

Scene with_method(Scene s, const std::string& method) {
  s.method = choice_named<Method>(method);
  return s;
}

namespace {
std::string method_label(const std::string& method) { return method == "fe" ? "FE" : method; }
}  // namespace

const RunResult& problem1_run(PaperContext& ctx, int n, const std::string& method) {
  const std::string c = std::to_string(n);
  return ctx.run("p1_case" + c + "_" + method, with_method(problem1_scene(ctx, n), method),
                 "Problem 1 case " + c + ", " + method_label(method), method == "present" && n == 2);
}

const RunResult& problem2_run(PaperContext& ctx, const std::string& method) {
  return ctx.run("p2_" + method, with_method(problem2_scene(ctx), method), "Problem 2, " + method_label(method),
                 method == "present");
}

}  // namespace flexkane::paper
