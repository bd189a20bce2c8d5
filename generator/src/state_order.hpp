// The state in the kernel ABI's order, written once for the two derivations (the truncated
// variants' Symbols and the field models' FieldDerivation, which name their symbols alike) and
// for the two emitters that register it with the code generator.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "flexkane/generator/codegen.hpp"

namespace flexkane::gen {

// base1 .. baseN: a field's mode symbols (q1, q2, their rates and accelerations).
inline std::vector<GiNaC::symbol> numbered_symbols(const std::string& base, int n) {
  std::vector<GiNaC::symbol> v;
  for (int i = 1; i <= n; ++i) v.emplace_back(base + std::to_string(i));
  return v;
}

// coordinates [q1, q2, x, y, theta], speeds [q1d, q2d, v1, v2, w3] and accelerations [q1dd, q2dd,
// v1d, v2d, w3d]: the order of the ABI's q, u and udot (kernel_abi.h).
template <class S>
void list_state(S& s) {
  for (auto& v : s.q1) s.coordinates.push_back(v);
  for (auto& v : s.q2) s.coordinates.push_back(v);
  s.coordinates.insert(s.coordinates.end(), {s.xs, s.ys, s.theta});
  for (auto& v : s.q1d) s.speeds.push_back(v);
  for (auto& v : s.q2d) s.speeds.push_back(v);
  s.speeds.insert(s.speeds.end(), {s.v1, s.v2, s.w3});
  for (auto& v : s.q1dd) s.accelerations.push_back(v);
  for (auto& v : s.q2dd) s.accelerations.push_back(v);
  s.accelerations.insert(s.accelerations.end(), {s.v1d, s.v2d, s.w3d});
}

// The outer variables both emitters register first, in this order (CodeGen's Horner policy):
// sin and cos of theta, the loads, the rigid speeds, the rigid coordinates x and y; spelled as
// the templates spell them.
template <class S>
void register_rigid_variables(CodeGen& cg, const S& s, int n) {
  const GiNaC::ex st = sin(s.theta), ct = cos(s.theta);
  const std::string qtheta = "q[" + std::to_string(n - 1) + "]";
  cg.add_variable(st, {"st", VarClass::outer, "const double st = std::sin(" + qtheta + ");"});
  cg.add_variable(ct, {"ct", VarClass::outer, "const double ct = std::cos(" + qtheta + ");"});
  for (std::size_t i = 0; i < s.loads.size(); ++i)
    cg.add_variable(s.loads[i], {"loads[" + std::to_string(i) + "]", VarClass::outer, ""});
  for (int i = n - 3; i < n; ++i)
    cg.add_variable(s.speeds[i], {"u[" + std::to_string(i) + "]", VarClass::outer, ""});
  for (int i = n - 3; i < n - 1; ++i)
    cg.add_variable(s.coordinates[i], {"q[" + std::to_string(i) + "]", VarClass::outer, ""});
}

}  // namespace flexkane::gen
