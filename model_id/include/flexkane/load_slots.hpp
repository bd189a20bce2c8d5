// The kernels' load slots and the model identity's load terms (LoadSet) that carry them: one
// table, in fk_model_info's order. A new load type is a term of LoadSet (model_id.hpp) and its
// rows here; the load list, the cache key, the terms a scene's loads ask for (kernel_request) and
// the check that a set carries them (require_kernel_fits) follow from the table.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "flexkane/model_id.hpp"

namespace flexkane {

struct SlotTerm {
  const char* name;  // slot::
  bool LoadSet::*term;
  bool parameter;  // a kernel property (gravity's gx, gy), not a load slot
};
const std::vector<SlotTerm>& slot_terms();

// The load slots and gravity's parameters `loads` carries, in fk_model_info's order ("T", "Ra1",
// "Ra2", ..., "gx", "gy", ...).
std::vector<const char*> load_slot_names(const LoadSet& loads);
// The load terms' letters: the --loads list, the set's name (load_suffix, "_TRn") and the build's
// entry form, in that order; `help` says what a letter stands for beyond its slots' names
// (flexkane-gen --help). A new load type is one row here.
struct LoadLetter {
  const char* letter;
  bool LoadSet::*term;
  const char* help;  // "" where the letter is the slot's own name
};
const std::vector<LoadLetter>& load_letters();
// "T, Ra, Rn, G (gravity), H (on the hub), D (distributed)": the letters with their help.
std::string load_letters_help();

// Sets the term of `loads` that carries the load slot `name` (a scene load's kernel_load_slot);
// throws ModelIdError for a name that is no load slot.
void carry_slot(LoadSet& loads, std::string_view name);

}  // namespace flexkane
