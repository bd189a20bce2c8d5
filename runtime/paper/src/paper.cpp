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
//   Free numbers (between, or 100..980) are for sections beyond the paper.
// - A figure: inside its section, compute the TimeSeries, ctx.write_csv("figNN_x.csv", ...),
//   ctx.chart(chart, "figNN_x") and ctx.document().figure("figNN_x.png", caption).
// - A run: ctx.run(key, scene, what) runs once per key and writes runs/KEY/; the runs several
//   sections share are problem1_run / problem2_run (paper_context.hpp).
// Every number in the prose must come from a run, a scene or a setting (fmt(...)), never typed.
#include <algorithm>
#include <filesystem>
#include <stdexcept>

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

SectionRegistration::SectionRegistration(int order, const char* name, SectionWriter write) {
  auto& t = section_table();
  t.push_back({order, name, write});
  std::sort(t.begin(), t.end(), [](const Section& a, const Section& b) {
    return a.order != b.order ? a.order < b.order : std::string(a.name) < b.name;
  });
}

const std::vector<Section>& registered_sections() { return section_table(); }

void write_paper(const PaperOptions& options) {
  // Whole or not at all (issue 30 item 8: an interrupted paper left about 100 partial files):
  // written into a private sibling of out_dir and put in place at the end; an interruption or a
  // failure removes the sibling and leaves an earlier report as it was.
  StagedDirectory staged(options.out_dir);
  PaperOptions inside = options;
  inside.out_dir = staged.path();
  PaperContext ctx(inside);
  try {
    for (const Section& s : registered_sections()) s.write(ctx);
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
