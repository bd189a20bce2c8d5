// One identity for a model's kernel set, without GiNaC: the variant, the mode counts and the
// load terms, and every name derived from them (symbol prefix, directory, file, canonical text,
// hash, the generator's arguments). The generator, the runtime's kernel registry and cache, the
// build (through tools/model_names) and the golden test all use this one definition.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace flexkane {

// The generator's release version; part of every emitted header and of the model hash (which
// names the model spec in headers). It does not change with every change of the derivation:
// the kernel cache key carries the generator's source hash instead (flexkane-gen --version).
inline constexpr const char* kGeneratorVersion = "0.1.0";

// Mode counts a kernel set may have (stretch 0..kMaxModes, bending 1..kMaxModes).
inline constexpr int kMaxModes = 40;

// The kernel variants. Adding one: a value here and a row in the table of model_id.cpp
// (name and summary); the derivation decides what it means.
enum class Variant {
  present,      // Seo & Yoo: u1 = s - 1/2 int_0^x (u2')^2, every term of degree >= 2 dropped
  present_sym,  // the same, but M_rs = int rho v_r . v_s to first order for every entry (symmetric)
  classical,    // u1 = s: the classical linear method, the paper's foil
  consistent,   // Eq. 10 kinematics, exact inertia, strain energy to degree 4 (docs/field_models.md)
  nonlinear     // exact foreshortening, exact inertia, the FE's exact strain measures
};

struct VariantInfo {
  Variant variant;
  const char* name;     // "present-sym": the command line's and the directory's spelling
  const char* summary;  // one line for help texts
};
// Every variant, in declaration order.
const std::vector<VariantInfo>& variants();
const char* variant_name(Variant v);
// "present | present-sym | classical", for messages.
std::string variant_choices();

// Bad names, counts or lists; the message says what was given and what was expected.
struct ModelIdError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Accepts the name ("present-sym") and its identifier spelling ("present_sym").
Variant parse_variant(std::string_view name);  // throws ModelIdError
// The field models (consistent, nonlinear): kernels that integrate pointwise densities over the
// span by quadrature, with a full symmetric M, instead of the truncated variants' modal integrals.
bool is_field_variant(Variant v);

// Which external load terms the kernels carry (a scene's shipped kernels carry only what it has;
// on demand, a plain beam's end loads come whole: kernel_cache.cpp's on_demand_model).
struct LoadSet {
  bool torque = true;   // T along a3 at x = dT
  bool force_a = true;  // Ra1, Ra2 along a1, a2 at x = dR
  bool force_n = true;  // Rn1, Rn2 along n1, n2 at x = dR
  // gx, gy: a uniform gravity field, m/s^2 in N (issue 27), on the beam and on the tip body.
  // Not part of "all": a scene without gravity keeps the kernels it had.
  bool gravity = false;
  // Th, Rha1, Rha2, Rhn1, Rhn2: a torque on the hub and a force at its centre along a1, a2 and
  // n1, n2 (issue 27, loads with on = "hub"); only with a hub.
  bool hub = false;
  // Da1, Da2, Dn1, Dn2: a load per unit length, uniform over the span [dD0, dD1] (kernel
  // properties), along a1, a2 and n1, n2 (issue 27, loads with type = "distributed").
  bool distributed = false;
  bool operator==(const LoadSet&) const = default;
  // The paper's load terms (T, Ra, Rn), whatever the gravity.
  bool all() const { return torque && force_a && force_n; }
};
// The kernels' load slots (fk_model_info::load_names) and gravity's parameters: the one spelling
// of them for the model identity, the kernel registry and cache, and the modal system.
namespace slot {
inline constexpr const char* torque = "T";  // along a3 at x = dT
inline constexpr const char* force_a1 = "Ra1", *force_a2 = "Ra2";  // at x = dR along a1, a2
inline constexpr const char* force_n1 = "Rn1", *force_n2 = "Rn2";  // ... along n1, n2
inline constexpr const char* gravity_x = "gx", *gravity_y = "gy";
inline constexpr const char* hub_torque = "Th";  // on the hub, and forces at its centre:
inline constexpr const char* hub_force_a1 = "Rha1", *hub_force_a2 = "Rha2";
inline constexpr const char* hub_force_n1 = "Rhn1", *hub_force_n2 = "Rhn2";
inline constexpr const char* span_a1 = "Da1", *span_a2 = "Da2";  // per unit length on [dD0, dD1]
inline constexpr const char* span_n1 = "Dn1", *span_n2 = "Dn2";
}  // namespace slot

// "T,Ra,Rn,G,H,D" style lists (any of T, Ra, Rn, G, H, D; or all, none; all = T,Ra,Rn); throws ModelIdError.
LoadSet parse_loads(std::string_view list);

struct ModelId {
  Variant variant = Variant::present;
  int n_stretch = 2;  // mu1 >= 0
  int n_bending = 3;  // mu2 >= 1
  LoadSet loads;
  // A rigid body at s = L (issue 27): its mass m_tip, inertia J_tip about its centre and the
  // centre's offset e_tip beyond s = L along the end cross section's axis (kernel properties).
  bool tip = false;
  // A rigid hub at the left end (issue 27): the beam clamped to it at r_hub from its centre along
  // a1; its mass m_hub and inertia J_hub about its centre (kernel properties).
  bool hub = false;
  // Structural damping (issue 27): the Rayleigh dissipation function's generalized forces,
  // Kelvin-Voigt (eta, kernel property: R = 1/2 eta int EA eps'^2 + EI kappa'^2 in the model's own
  // strain measures) and a modal dashpot c2_k on each bending coordinate (kernel properties
  // c2_1..c2_mu2: R += 1/2 c2_k q2dot_k^2); suffix "_damp", --damping (docs/damping.md).
  bool damping = false;
  // A tapered beam (issue 27, [beam] tables along s): rho(x), EA(x) and EI(x) stand inside the
  // modal integrals (int rho phi_i phi_j, ...), which the runtime computes from the scene's tables,
  // instead of multiplying them; one set serves every profile. Suffix "_taper", --taper.
  bool taper = false;
  bool operator==(const ModelId&) const = default;

  std::string variant_name() const;  // "present-sym"
  // "" for the full load set without gravity or bodies, else "_T", "_TRa", "_TRn", "_Rn", "_TG",
  // ... ("_free" for none), then "_tip" with a tip body ("_tip" alone for the full set).
  std::string load_suffix() const;
  // The C identifier after fk_ in every kernel symbol: "present_sym_2x3_T".
  std::string symbol_prefix() const;
  // Directory under generated/ (and in the kernel cache): "present-sym_2x3_T".
  std::string directory_name() const;
  // The emitted source's file name: "fk_present_sym_2x3_T.cpp".
  std::string source_file_name() const;
  // The load symbols carried, "T Ra1 Ra2 Rn1 Rn2 gx gy"; "none" when empty.
  std::string load_list() const;
  // The generator's --loads value: "all", "T,Rn", "T,Ra,Rn,G", "none".
  std::string loads_argument() const;
  // Canonical one-line description: everything that decides the emitted bytes.
  std::string canonical() const;
  // fnv1a_hex of the generator version and canonical(): names the model in headers.
  std::string hash() const;
  // "present-sym 2x3 (loads T,Rn)", for messages.
  std::string describe() const;
  // The generator's arguments that make this set: --variant V --stretch N --bending N
  // [--loads L] (no --loads for the full set) [--hub] [--tip] [--taper].
  std::vector<std::string> generator_arguments() const;
};

// Throws ModelIdError when a mode count is outside its range.
void validate(const ModelId& id);

// The build's list form "variant:stretch:bending[:loads[:bodies]]" (bodies: tip, hub or hub+tip,
// each optionally followed by "+taper", or "taper" alone for a tapered beam) (loads as in the suffix: T, TRa,
// TRn, Rn, TG, ..., free; absent or "all" = T, Ra, Rn), e.g. "present-sym:2:3:TRn",
// "present:2:3:G:tip"; validated.
ModelId parse_model_entry(std::string_view entry);

// 64-bit FNV-1a, as 16 lower-case hex digits.
std::string fnv1a_hex(std::string_view text);

}  // namespace flexkane
