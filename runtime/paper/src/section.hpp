// Sections of the paper report register themselves; see src/paper.cpp for how to add one.
#pragma once

#include "paper_context.hpp"

namespace flexkane::paper {

using SectionWriter = void (*)(PaperContext&);

struct Section {
  int order;         // sections are written in increasing order (ties: by name)
  const char* name;  // for progress and error messages
  SectionWriter write;
  int early = 0;  // > 0: started before the others, rank 1 first (the longest); still written in its order
};

// Registers a section at static initialization (the paper module is an object library, so
// every section file is linked).
struct SectionRegistration {
  SectionRegistration(int order, const char* name, SectionWriter write, int early = 0);
};

const std::vector<Section>& registered_sections();  // sorted

}  // namespace flexkane::paper

// In a section file, at namespace scope: FLEXKANE_PAPER_SECTION(30, "Problem 1", write_problem1);
#define FLEXKANE_PAPER_SECTION(order, name, writer) \
  static const ::flexkane::paper::SectionRegistration flexkane_paper_section_##writer { order, name, writer }

// The same for a section that takes much longer than the others (its runs are most of the
// report's time): it starts before them, the sections of rank 1 first, then 2, ..., so that no
// long section is left to end alone after the others.
#define FLEXKANE_PAPER_SECTION_EARLY(order, name, writer, rank) \
  static const ::flexkane::paper::SectionRegistration flexkane_paper_section_##writer { order, name, writer, rank }
