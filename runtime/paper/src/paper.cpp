// The paper report's entry point: runs every registered section in order, then writes
// report.md and report.html.
//
// HOW TO ADD TO THE REPORT (one file each):
// - A section: a new file runtime/paper/sections/NAME.cpp (CMake picks up every .cpp there)
//   with a function void write_NAME(PaperContext& ctx) and, at namespace scope,
//   FLEXKANE_PAPER_SECTION(ORDER, "Title", write_NAME). ORDER places it among the others:
//     10 introduction          20 agreement with the FE   25 the classical method diverges
//     30 Problem 1 (Figs. 3-6)  40 Problem 2 (Figs. 7-9)   50 Fig. 10 (flexibility)
//     60 mode convergence      70 differences from the paper
//     80 stability (Figs. 11-13)  90 speed against accuracy  990 run times (keep it last)
//   Free numbers (between, or 100..980) are for sections beyond the paper. A section that takes
//   far longer than the others registers with FLEXKANE_PAPER_SECTION_EARLY(ORDER, "Title",
//   write_NAME, RANK): it starts before the others (rank 1 first) and is still written in its place.
// - A figure: inside its section, compute the TimeSeries, ctx.write_csv("figNN_x.csv", ...),
//   ctx.chart(chart, "figNN_x") and ctx.document().figure("figNN_x.png", caption).
// - A run: ctx.run(key, scene, what) runs once per key and writes runs/KEY/; the runs several
//   sections share are problem1_run / problem2_run (paper_context.hpp).
// Every number in the prose must come from a run, a scene or a setting (fmt(...)), never typed.
// Sections run in parallel, each writing its own part of the document (PaperContext::document),
// so a section must not rely on another's figures or runs but through ctx.run, which runs each
// key once and lets a second caller wait for it. Sections numbered 990 and later run after all
// the others (they report on every run).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "flexkane/errors.hpp"
#include "flexkane/paper/paper.hpp"
#include "flexkane/output_dir.hpp"
#include "section.hpp"

namespace flexkane::paper {
namespace {

std::vector<Section>& section_table() {
  static std::vector<Section> sections;
  return sections;
}

}  // namespace

SectionRegistration::SectionRegistration(int order, const char* name, SectionWriter write, int early) {
  auto& t = section_table();
  t.push_back({order, name, write, early});
  std::sort(t.begin(), t.end(), [](const Section& a, const Section& b) {
    return a.order != b.order ? a.order < b.order : std::string(a.name) < b.name;
  });
}

const std::vector<Section>& registered_sections() { return section_table(); }

namespace {

constexpr int kLastSections = 990;  // from here on, sections run after all the others, in order

// A section, and how long it took (progress: where the reproduction's time goes).
void write_timed(PaperContext& ctx, const Section& s) {
  const auto start = std::chrono::steady_clock::now();
  s.write(ctx);
  ctx.log(std::string("section ") + s.name + ": " +
          fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 3) + " s");
}

// Every section into its own part, on as many threads as the machine has cores (the runs are
// single-threaded; a stability sweep's cells and the work-precision sweep's runs use the cores
// too), the early (longest) sections started first, then the parts in order. The first exception (an interruption, a failed chart) stops handing out sections and is rethrown
// once every thread has returned.
void write_sections(PaperContext& ctx) {
  const std::vector<Section>& all = registered_sections();
  const std::size_t parallel = static_cast<std::size_t>(
      std::find_if(all.begin(), all.end(), [](const Section& s) { return s.order >= kLastSections; }) - all.begin());
  std::vector<Document> parts(all.size(), Document(""));
  std::vector<std::size_t> start_order(parallel);
  for (std::size_t i = 0; i < parallel; ++i) start_order[i] = i;
  std::stable_sort(start_order.begin(), start_order.end(), [&](std::size_t a, std::size_t b) {
    const int ra = all[a].early > 0 ? all[a].early : INT_MAX, rb = all[b].early > 0 ? all[b].early : INT_MAX;
    return ra < rb;
  });
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto worker = [&] {
    while (!failed) {
      const std::size_t k = next++;
      if (k >= parallel) break;
      const std::size_t i = start_order[k];
      PaperContext::write_into(&parts[i]);
      try {
        write_timed(ctx, all[i]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    PaperContext::write_into(nullptr);
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned wanted = ctx.options().threads > 0 ? static_cast<unsigned>(ctx.options().threads) : cores;
  const unsigned threads = std::max(1u, std::min(wanted, static_cast<unsigned>(parallel)));
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  for (std::size_t i = 0; i < parallel; ++i) ctx.document().append(parts[i]);
  for (std::size_t i = parallel; i < all.size(); ++i) write_timed(ctx, all[i]);
}

}  // namespace

void write_paper(const PaperOptions& options) {
  // Whole or not at all (issue 30 item 8: an interrupted paper left about 100 partial files):
  // written into a private sibling of out_dir and put in place at the end; an interruption or a
  // failure removes the sibling and leaves an earlier report as it was.
  StagedDirectory staged(options.out_dir);
  PaperOptions inside = options;
  inside.out_dir = staged.path();
  PaperContext ctx(inside);
  try {
    write_sections(ctx);
    write_file_atomic(ctx.path("report.md"), ctx.document().markdown());
    write_file_atomic(ctx.path("report.html"), ctx.document().html(inside.out_dir));
  } catch (const EnvironmentError& e) {
    throw EnvironmentError(staged.named_by_target(e.what()));
  }
  // An earlier report's directory is replaced whole; one that holds other files keeps them.
  staged.commit([](const std::string& d) {
    std::error_code ec;
    return std::filesystem::exists(std::filesystem::path(d) / "report.md", ec) || std::filesystem::is_empty(d, ec);
  }, {"report.html", "report.md"});
  ctx.log("wrote " + (std::filesystem::path(options.out_dir) / "report.html").string() + " (" + fmt(ctx.elapsed_s(), 3) + " s)");
}

}  // namespace flexkane::paper
