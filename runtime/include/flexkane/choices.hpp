// The closed choices of a scene, as enums: parsed once at the input edge (scene_io.cpp reads
// the names), compared and switched on as values everywhere else, and named again only for
// output (summary.json, messages). One table per enum holds its names.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "flexkane/errors.hpp"
#include "flexkane/model_id.hpp"

namespace flexkane {

// How the beam is modelled: the modal variants (generated kernels) or the FE reference.
enum class Method { present, present_sym, classical, consistent, nonlinear, fe };
// What integrates the stretch modes: dynamic, or condensed (q1dot = q1ddot = 0).
enum class StretchTreatment { dynamic, quasi_static };
// The modal methods' GSL stepper; automatic: the measured fastest (default_stepper).
// sdirk4: flexkane's own L-stable SDIRK (sdirk.hpp), with the generated Jacobians;
// generalized_alpha: the FE's scheme on the second-order modal form (generalized_alpha.hpp).
enum class Stepper { automatic, rkf45, rkck, rk8pd, rk4imp, msbdf, bsimp, sdirk4, generalized_alpha };
// How M udot = f is solved (modal_system.hpp).
enum class MassSolve {
  automatic,   // structured for present/classical, cholesky for symmetric M
  structured,  // M = M0 + [0 | C(q) - C0]: M0^-1 once, a 3x3 capacitance solve per call
  lu,          // partial-pivot LU of M(q) every call
  cholesky     // LLT of M(q) every call (symmetric M only)
};

// The FE reference's time integration (fe.hpp): generalized-alpha, or the energy-momentum midpoint
// rule with a discrete gradient.
enum class FeScheme { generalized_alpha, energy_momentum };
// The bending mode functions of a modal run (modes.hpp): the cantilever eigenfunctions, or those
// with the static deflection shapes of the scene's loads away from the root appended (issue 25).
enum class ModeFamilyKind { cantilever, static_correction };

template <class E>
struct ChoiceNames;  // names<E>: {value, name} in the order messages list them

template <>
struct ChoiceNames<Method> {
  static constexpr std::array<std::pair<Method, std::string_view>, 6> table{
      {{Method::present, "present"},
       {Method::present_sym, "present-sym"},
       {Method::classical, "classical"},
       {Method::consistent, "consistent"},
       {Method::nonlinear, "nonlinear"},
       {Method::fe, "fe"}}};
};
template <>
struct ChoiceNames<StretchTreatment> {
  static constexpr std::array<std::pair<StretchTreatment, std::string_view>, 2> table{
      {{StretchTreatment::dynamic, "dynamic"}, {StretchTreatment::quasi_static, "quasi-static"}}};
};
template <>
struct ChoiceNames<Stepper> {
  static constexpr std::array<std::pair<Stepper, std::string_view>, 9> table{
      {{Stepper::automatic, "auto"},
       {Stepper::rkf45, "rkf45"},
       {Stepper::rkck, "rkck"},
       {Stepper::rk8pd, "rk8pd"},
       {Stepper::rk4imp, "rk4imp"},
       {Stepper::msbdf, "msbdf"},
       {Stepper::bsimp, "bsimp"},
       {Stepper::sdirk4, "sdirk4"},
       {Stepper::generalized_alpha, "generalized-alpha"}}};
};
template <>
struct ChoiceNames<MassSolve> {
  static constexpr std::array<std::pair<MassSolve, std::string_view>, 4> table{{{MassSolve::automatic, "auto"},
                                                                                {MassSolve::structured, "structured"},
                                                                                {MassSolve::lu, "lu"},
                                                                                {MassSolve::cholesky, "cholesky"}}};
};

template <>
struct ChoiceNames<FeScheme> {
  static constexpr std::array<std::pair<FeScheme, std::string_view>, 2> table{
      {{FeScheme::generalized_alpha, "generalized-alpha"}, {FeScheme::energy_momentum, "energy-momentum"}}};
};

template <>
struct ChoiceNames<ModeFamilyKind> {
  static constexpr std::array<std::pair<ModeFamilyKind, std::string_view>, 2> table{
      {{ModeFamilyKind::cantilever, "cantilever"}, {ModeFamilyKind::static_correction, "static-correction"}}};
};

// The name of a value ("present-sym", "quasi-static", "auto").
template <class E>
std::string to_string(E value) {
  for (const auto& [v, n] : ChoiceNames<E>::table)
    if (v == value) return std::string(n);
  return "?";
}
// The value of a name; nullopt for any other text (the caller says where it came from).
template <class E>
std::optional<E> parse_choice(std::string_view name) {
  for (const auto& [v, n] : ChoiceNames<E>::table)
    if (n == name) return v;
  return std::nullopt;
}
// "present, present-sym, classical, consistent, nonlinear or fe", for messages.
template <class E>
std::string choice_list() {
  std::string out;
  const auto& t = ChoiceNames<E>::table;
  for (std::size_t i = 0; i < t.size(); ++i) out += (i == 0 ? "" : i + 1 == t.size() ? " or " : ", ") + std::string(t[i].second);
  return out;
}

// The value of a name known to be one (code, tests, a plan's table): PreconditionError else, a
// bug of the caller. A name from input is read with parse_choice and refused naming its origin.
template <class E>
E choice_named(std::string_view name) {
  if (const auto v = parse_choice<E>(name)) return *v;
  throw PreconditionError("'" + std::string(name) + "'; expected " + choice_list<E>());
}

inline bool is_modal(Method m) { return m != Method::fe; }

// The modal methods are the kernel variants (model_id.hpp), one for one; fe has no kernels.
inline Variant variant_of(Method m) {
  switch (m) {
    case Method::present: return Variant::present;
    case Method::present_sym: return Variant::present_sym;
    case Method::classical: return Variant::classical;
    case Method::consistent: return Variant::consistent;
    case Method::nonlinear: return Variant::nonlinear;
    case Method::fe: break;
  }
  throw PreconditionError("method fe has no kernel variant");
}
inline Method method_of(Variant v) {
  switch (v) {
    case Variant::present: return Method::present;
    case Variant::present_sym: return Method::present_sym;
    case Variant::classical: return Method::classical;
    case Variant::consistent: return Method::consistent;
    case Variant::nonlinear: return Method::nonlinear;
  }
  throw PreconditionError("an unknown kernel variant");
}

// In summary.json and the sweeps' specs the values are their names.
NLOHMANN_JSON_SERIALIZE_ENUM(Method, {{Method::present, "present"},
                                      {Method::present_sym, "present-sym"},
                                      {Method::classical, "classical"},
                                      {Method::consistent, "consistent"},
                                      {Method::nonlinear, "nonlinear"},
                                      {Method::fe, "fe"}})
NLOHMANN_JSON_SERIALIZE_ENUM(StretchTreatment,
                             {{StretchTreatment::dynamic, "dynamic"}, {StretchTreatment::quasi_static, "quasi-static"}})
NLOHMANN_JSON_SERIALIZE_ENUM(Stepper, {{Stepper::automatic, "auto"},
                                       {Stepper::rkf45, "rkf45"},
                                       {Stepper::rkck, "rkck"},
                                       {Stepper::rk8pd, "rk8pd"},
                                       {Stepper::rk4imp, "rk4imp"},
                                       {Stepper::msbdf, "msbdf"},
                                       {Stepper::bsimp, "bsimp"},
                                       {Stepper::sdirk4, "sdirk4"},
                                       {Stepper::generalized_alpha, "generalized-alpha"}})
NLOHMANN_JSON_SERIALIZE_ENUM(MassSolve, {{MassSolve::automatic, "auto"},
                                         {MassSolve::structured, "structured"},
                                         {MassSolve::lu, "lu"},
                                         {MassSolve::cholesky, "cholesky"}})

}  // namespace flexkane
