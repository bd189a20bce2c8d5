#include "flexkane/generator/model.hpp"

#include <sstream>

#include "flexkane/generator/errors.hpp"

namespace flexkane::gen {

std::string ModelSpec::variant_name() const {
  switch (variant) {
    case Variant::present: return "present";
    case Variant::present_sym: return "present-sym";
    case Variant::classical: return "classical";
  }
  return "?";
}

namespace {
std::string load_suffix(const LoadSet& l) {
  if (l == LoadSet{}) return "";
  std::string s = "_";
  if (l.torque) s += "T";
  if (l.force_a) s += "Ra";
  if (l.force_n) s += "Rn";
  return s == "_" ? "_free" : s;
}
}  // namespace

std::string ModelSpec::model_name() const {
  std::string v = variant_name();
  for (char& ch : v)
    if (ch == '-') ch = '_';
  return v + "_" + std::to_string(n_stretch) + "x" + std::to_string(n_bending) + load_suffix(loads);
}

std::string ModelSpec::directory_name() const {
  return variant_name() + "_" + std::to_string(n_stretch) + "x" + std::to_string(n_bending) +
         load_suffix(loads);
}

std::string ModelSpec::load_list() const {
  std::string s;
  auto add = [&](const char* n) { s += (s.empty() ? "" : " ") + std::string(n); };
  if (loads.torque) add("T");
  if (loads.force_a) add("Ra1 Ra2");
  if (loads.force_n) add("Rn1 Rn2");
  return s.empty() ? "none" : s;
}

std::string ModelSpec::canonical() const {
  std::ostringstream o;
  o << "variant=" << variant_name() << " stretch=" << n_stretch << " bending=" << n_bending
    << " loads=" << load_list();
  return o.str();
}

Variant parse_variant(const std::string& name) {
  if (name == "present") return Variant::present;
  if (name == "present-sym" || name == "present_sym") return Variant::present_sym;
  if (name == "classical") return Variant::classical;
  throw SpecError("variant '" + name + "': expected present, present-sym or classical");
}

LoadSet parse_loads(const std::string& list) {
  if (list == "all") return LoadSet{};
  LoadSet l{false, false, false};
  if (list == "none") return l;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "T") l.torque = true;
    else if (item == "Ra") l.force_a = true;
    else if (item == "Rn") l.force_n = true;
    else throw SpecError("load term '" + item + "': expected a comma-separated list of T, Ra, Rn (or all, none)");
  }
  return l;
}

void validate(const ModelSpec& spec) {
  if (spec.n_stretch < 0 || spec.n_stretch > 40)
    throw SpecError("stretch modes = " + std::to_string(spec.n_stretch) + ": expected 0..40");
  if (spec.n_bending < 1 || spec.n_bending > 40)
    throw SpecError("bending modes = " + std::to_string(spec.n_bending) + ": expected 1..40");
}

}  // namespace flexkane::gen
