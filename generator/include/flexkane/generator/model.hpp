// What the generator is asked for: a model variant, mode counts and load terms.
#pragma once

#include <string>

namespace flexkane::gen {

// The generator's version; it is part of every emitted header and of the kernel cache key.
inline constexpr const char* kGeneratorVersion = "0.1.0";

enum class Variant {
  present,      // Seo & Yoo: u1 = s - 1/2 int_0^x (u2')^2, every term of degree >= 2 dropped
  present_sym,  // the same, but M_rs = int rho v_r . v_s to first order for every entry (symmetric)
  classical     // u1 = s: the classical linear method, the paper's foil
};

// Which external load terms the kernels carry (issue: kernels carry only the loads a scene has).
struct LoadSet {
  bool torque = true;   // T along a3 at x = dT
  bool force_a = true;  // Ra1, Ra2 along a1, a2 at x = dR
  bool force_n = true;  // Rn1, Rn2 along n1, n2 at x = dR
  bool operator==(const LoadSet&) const = default;
};

struct ModelSpec {
  Variant variant = Variant::present;
  int n_stretch = 2;  // mu1 >= 0
  int n_bending = 3;  // mu2 >= 1
  LoadSet loads;

  // "present", "present-sym", "classical"
  std::string variant_name() const;
  // C identifier used as symbol prefix after fk_: "present_sym_2x3", with a load suffix
  // ("_T", "_TRa", ...) only when the load set is not the full one.
  std::string model_name() const;
  // Directory name under generated/: "present-sym_2x3" (+ the same load suffix).
  std::string directory_name() const;
  // "T Ra1 Ra2 Rn1 Rn2" (the loads carried), "none" when empty.
  std::string load_list() const;
  // Canonical one-line description: everything that decides the emitted bytes.
  std::string canonical() const;
};

Variant parse_variant(const std::string& name);  // throws SpecError
// Parses "T,Ra,Rn" style lists (any of T, Ra, Rn, all, none); throws SpecError.
LoadSet parse_loads(const std::string& list);
void validate(const ModelSpec& spec);  // throws SpecError

}  // namespace flexkane::gen
