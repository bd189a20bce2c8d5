#include "flexkane/model_id.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include "flexkane/load_slots.hpp"
#include "flexkane/model_variation.hpp"

namespace flexkane {

const std::vector<VariantInfo>& variants() {
  static const std::vector<VariantInfo> table = {
      {Variant::present, "present", "Seo & Yoo's method: Eq. 10 coupling, first order (M not symmetric)"},
      {Variant::present_sym, "present-sym", "present with the whole first-order Gram matrix as M (symmetric)"},
      {Variant::classical, "classical", "the classical linear method (u1 = s), the paper's foil"},
      {Variant::consistent, "consistent", "Eq. 10 kinematics, exact inertia, strain energy to degree 4 (symmetric M)"},
      {Variant::nonlinear, "nonlinear", "exact foreshortening and strain measures, exact inertia (symmetric M)"},
  };
  return table;
}

const char* variant_name(Variant v) {
  for (const auto& row : variants())
    if (row.variant == v) return row.name;
  return "?";
}

std::string variant_choices() {
  std::string s;
  for (const auto& row : variants()) s += (s.empty() ? "" : " | ") + std::string(row.name);
  return s;
}

Variant parse_variant(std::string_view name) {
  for (const auto& row : variants()) {
    std::string identifier = row.name;
    for (char& ch : identifier)
      if (ch == '-') ch = '_';
    if (name == row.name || name == identifier) return row.variant;
  }
  throw ModelIdError("variant '" + std::string(name) + "': expected " + variant_choices());
}

bool is_field_variant(Variant v) { return v == Variant::consistent || v == Variant::nonlinear; }

const std::vector<LoadLetter>& load_letters() {
  static const std::vector<LoadLetter> table = {
      {"T", &LoadSet::torque, ""},          {"Ra", &LoadSet::force_a, ""},
      {"Rn", &LoadSet::force_n, ""},        {"G", &LoadSet::gravity, "gravity"},
      {"H", &LoadSet::hub, "on the hub"},   {"D", &LoadSet::distributed, "distributed"},
  };
  return table;
}

std::string load_letters_help() {
  std::string s;
  for (const LoadLetter& l : load_letters())
    s += (s.empty() ? "" : ", ") + std::string(l.letter) + (*l.help ? " (" + std::string(l.help) + ")" : "");
  return s;
}

namespace {
// "T, Ra, Rn, G, H, D"
std::string letter_list() {
  std::string s;
  for (const LoadLetter& l : load_letters()) s += (s.empty() ? "" : ", ") + std::string(l.letter);
  return s;
}
}  // namespace

LoadSet parse_loads(std::string_view list) {
  if (list == "all") return LoadSet{};
  LoadSet l{false, false, false, false, false};
  if (list == "none") return l;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string_view item = list.substr(start, end - start);
    const auto& letters = load_letters();
    const auto hit = std::find_if(letters.begin(), letters.end(), [&](const LoadLetter& x) { return item == x.letter; });
    if (hit != letters.end())
      l.*hit->term = true;
    else if (item == "all")
      l.torque = l.force_a = l.force_n = true;
    else
      throw ModelIdError("load term '" + std::string(item) + "': expected a comma-separated list of " +
                         letter_list() + " (or all, none)");
    start = end + 1;
  }
  return l;
}

const std::vector<SlotTerm>& slot_terms() {
  static const std::vector<SlotTerm> table = {
      {slot::torque, &LoadSet::torque, false},
      {slot::force_a1, &LoadSet::force_a, false},
      {slot::force_a2, &LoadSet::force_a, false},
      {slot::force_n1, &LoadSet::force_n, false},
      {slot::force_n2, &LoadSet::force_n, false},
      {slot::gravity_x, &LoadSet::gravity, true},
      {slot::gravity_y, &LoadSet::gravity, true},
      {slot::hub_torque, &LoadSet::hub, false},
      {slot::hub_force_a1, &LoadSet::hub, false},
      {slot::hub_force_a2, &LoadSet::hub, false},
      {slot::hub_force_n1, &LoadSet::hub, false},
      {slot::hub_force_n2, &LoadSet::hub, false},
      {slot::span_a1, &LoadSet::distributed, false},
      {slot::span_a2, &LoadSet::distributed, false},
      {slot::span_n1, &LoadSet::distributed, false},
      {slot::span_n2, &LoadSet::distributed, false},
  };
  return table;
}

std::vector<const char*> load_slot_names(const LoadSet& loads) {
  std::vector<const char*> out;
  for (const SlotTerm& row : slot_terms())
    if (loads.*row.term) out.push_back(row.name);
  return out;
}

void carry_slot(LoadSet& loads, std::string_view name) {
  for (const SlotTerm& row : slot_terms())
    if (!row.parameter && name == row.name) {
      loads.*row.term = true;
      return;
    }
  throw ModelIdError("load slot '" + std::string(name) + "': not a slot of the kernels");
}

std::string ModelId::variant_name() const { return flexkane::variant_name(variant); }

std::string ModelId::load_suffix() const {
  const std::string body = std::string(hub ? "_hub" : "") + (tip ? "_tip" : "") + (damping ? "_damp" : "") +
                           (taper ? "_taper" : "");
  if (loads.all() && !loads.gravity && !loads.hub && !loads.distributed) return body;
  std::string s = "_";
  for (const LoadLetter& l : load_letters())
    if (loads.*l.term) s += l.letter;
  return (s == "_" ? "_free" : s) + body;
}

std::string ModelId::directory_name() const {
  return variant_name() + "_" + std::to_string(n_stretch) + "x" + std::to_string(n_bending) + load_suffix();
}

std::string ModelId::symbol_prefix() const {
  std::string s = directory_name();
  for (char& ch : s)
    if (ch == '-') ch = '_';
  return s;
}

std::string ModelId::source_file_name() const { return "fk_" + symbol_prefix() + ".cpp"; }

std::string ModelId::load_list() const {
  std::string s;
  for (const char* n : load_slot_names(loads)) s += (s.empty() ? "" : " ") + std::string(n);
  return s.empty() ? "none" : s;
}

std::string ModelId::loads_argument() const {
  if (loads.all() && !loads.gravity && !loads.hub && !loads.distributed) return "all";
  std::string s;
  for (const LoadLetter& l : load_letters())
    if (loads.*l.term) s += "," + std::string(l.letter);
  return s.empty() ? "none" : s.substr(1);
}

std::string ModelId::canonical() const {
  // A model without a tip body keeps the text (and so the hash) it had before bodies existed.
  return "variant=" + variant_name() + " stretch=" + std::to_string(n_stretch) +
         " bending=" + std::to_string(n_bending) + " loads=" + load_list() +
         (hub && tip ? " bodies=hub,tip" : hub ? " bodies=hub" : tip ? " bodies=tip" : "") +
         (damping ? " damping=rayleigh" : "") + (taper ? " beam=tapered" : "");
}

std::string ModelId::hash() const { return fnv1a_hex(std::string(kGeneratorVersion) + " " + canonical()); }

std::string variation_hash(const ModelId& id, const std::string& variation) {
  return variation.empty() ? id.hash() : fnv1a_hex(std::string(kGeneratorVersion) + " " + id.canonical() + variation);
}

std::string variation_symbol_prefix(const ModelId& id, const std::string& variation) {
  return variation.empty() ? id.symbol_prefix() : id.symbol_prefix() + "_v" + variation_hash(id, variation).substr(0, 8);
}

std::string ModelId::describe() const {
  return variant_name() + " " + std::to_string(n_stretch) + "x" + std::to_string(n_bending) + " (loads " +
         loads_argument() + (hub ? "; hub" : "") + (tip ? "; tip body" : "") + (damping ? "; damping" : "") +
         (taper ? "; tapered beam" : "") + ")";
}

std::vector<std::string> ModelId::generator_arguments() const {
  std::vector<std::string> a{"--variant", variant_name(), "--stretch", std::to_string(n_stretch),
                             "--bending", std::to_string(n_bending)};
  if (loads_argument() != "all") a.insert(a.end(), {"--loads", loads_argument()});
  if (hub) a.push_back("--hub");
  if (tip) a.push_back("--tip");
  if (damping) a.push_back("--damping");
  if (taper) a.push_back("--taper");
  return a;
}

void validate(const ModelId& id) {
  if (id.n_stretch < 0 || id.n_stretch > kMaxModes)
    throw ModelIdError("stretch modes = " + std::to_string(id.n_stretch) + ": expected 0.." +
                       std::to_string(kMaxModes));
  if (id.n_bending < 1 || id.n_bending > kMaxModes)
    throw ModelIdError("bending modes = " + std::to_string(id.n_bending) + ": expected 1.." +
                       std::to_string(kMaxModes));
}

namespace {
int parse_count(std::string_view text, std::string_view entry, const char* what) {
  int v = 0;
  if (text.empty() || text.size() > 3) v = -1;
  for (char ch : text) {
    if (ch < '0' || ch > '9') v = -1;
    if (v >= 0) v = 10 * v + (ch - '0');
  }
  if (v < 0)
    throw ModelIdError("model entry '" + std::string(entry) + "': " + what + " '" + std::string(text) +
                       "' is not a count");
  return v;
}
}  // namespace

ModelId parse_model_entry(std::string_view entry) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = entry.find(':', start);
    f.push_back(entry.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  if (f.size() < 3 || f.size() > 5)
    throw ModelIdError("model entry '" + std::string(entry) + "': expected variant:stretch:bending[:loads[:tip]]");
  ModelId id;
  id.variant = parse_variant(f[0]);
  id.n_stretch = parse_count(f[1], entry, "stretch");
  id.n_bending = parse_count(f[2], entry, "bending");
  if (f.size() >= 4 && f[3] != "all") {
    // The suffix form: "T", "TRa", "TRn", "RaRn", "TG", "free".
    std::string_view s = f[3];
    id.loads = {false, false, false, false};
    if (s != "free") {
      for (const LoadLetter& l : load_letters()) {
        const std::string_view letter = l.letter;
        if (s.substr(0, letter.size()) == letter) id.loads.*l.term = true, s.remove_prefix(letter.size());
      }
      if (!s.empty() || f[3].empty())
        throw ModelIdError("model entry '" + std::string(entry) + "': loads '" + std::string(f[3]) +
                           "': expected " + letter_list() + " in that order (e.g. TRnG), all or free");
    }
  }
  if (f.size() == 5) {
    // A body list ("tip", "hub", "hub+tip") and the beam's flags ("damp", "taper"), joined by '+'
    // in any order; each at most once.
    const std::string_view b = f[4];
    std::size_t at = 0;
    while (!b.empty() && at <= b.size()) {
      const std::size_t end = std::min(b.find('+', at), b.size());
      const std::string_view part = b.substr(at, end - at);
      bool* flag = part == "tip" ? &id.tip : part == "hub" ? &id.hub : part == "damp" ? &id.damping
                 : part == "taper" ? &id.taper : nullptr;
      if (!flag || *flag)
        throw ModelIdError("model entry '" + std::string(entry) + "': bodies '" + std::string(f[4]) +
                           "': expected tip, hub or hub+tip, optionally +damp and +taper (or damp, taper alone)");
      *flag = true;
      at = end + 1;
    }
  }
  validate(id);
  return id;
}

std::string fnv1a_hex(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;  // the FNV-1a 64-bit offset basis
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace flexkane
