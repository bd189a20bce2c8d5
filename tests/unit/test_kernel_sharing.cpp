// The combined kernels share work (issue 15, kernel_abi.h). For every shipped set:
// - the truncated models (present, present-sym, classical): mass_forcing, rigid_columns_forcing
//   and jacobians are emitted in one scope, so a subexpression their parts have in common is
//   computed once. In the straight-line form (no loops) the combined kernel's operations (adds
//   and multiplies of the emitted DAG, EmittedKernelSet::flops) are fewer than its parts'
//   together and at least its largest part's, and sin and cos of theta are evaluated at most
//   once. In the shipped loop form each part keeps its own loops (checked below), so that the
//   combined kernel's values are its parts' bit for bit; what is shared there is the rest.
// - the field models (consistent, nonlinear, by quadrature): mass_forcing runs one loop over the
//   outer nodes (kLanes a step) with one nested pass, and its operations per node (the node's
//   fields, the forcing's terms, the densities) are fewer than the mass's and the forcing's
//   together (docs/field_models.md, "Combined kernels").
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "flexkane/generator/emit.hpp"

namespace fg = flexkane::gen;

namespace {

std::vector<flexkane::ModelId> shipped(bool field) {
  std::vector<flexkane::ModelId> out;
  std::stringstream ss(FLEXKANE_SHIPPED_MODELS);
  for (std::string item; std::getline(ss, item, ',');) {
    flexkane::ModelId spec = flexkane::parse_model_entry(item);
    if (flexkane::is_field_variant(spec.variant) == field) out.push_back(spec);
  }
  return out;
}

// The body of kernel fk_<model>_<name> in the emitted text.
// A kernel's body: the exported function's, or, in a field set, the <name>_body it calls
// (templates/field_kernel.cpp.in).
std::string body_of(const std::string& text, const std::string& model, const std::string& name) {
  std::size_t start = text.find("int " + name + "_body(");
  if (start == std::string::npos) start = text.find("int fk_" + model + "_" + name + "(");
  if (start == std::string::npos) return {};
  return text.substr(start, text.find("\n}\n", start) - start);
}

int occurrences(const std::string& text, const std::string& part) {
  int count = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++count;
  return count;
}

int flops_of(const fg::EmittedKernelSet& set, const std::string& key) {
  const auto it = set.flops.find(key);
  return it == set.flops.end() ? 0 : it->second;
}

TEST(KernelSharing, CombinedKernelsCostLessThanTheirParts) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> combined = {
      {"mass_forcing", {"mass", "forcing"}},
      {"rigid_columns_forcing", {"mass_rigid_columns", "forcing"}},
      {"jacobians", {"forcing_jacobian", "mass_jacobian", "mass"}}};
  const auto specs = shipped(false);
  ASSERT_FALSE(specs.empty());
  fg::EmitOptions straight_line;
  straight_line.min_loop_block_entries = 0;
  for (const auto& spec : specs) {
    const fg::EmittedKernelSet set = fg::emit_kernel_set(spec, straight_line);
    for (const auto& [name, parts] : combined) {
      int sum = 0, largest = 0;
      for (const auto& part : parts) {
        sum += set.flops.at(part);
        largest = std::max(largest, set.flops.at(part));
      }
      const int flops = set.flops.at(name);
      EXPECT_LT(flops, sum) << spec.canonical() << " " << name;
      EXPECT_GE(flops, largest) << spec.canonical() << " " << name;
      const std::string body = body_of(set.text, spec.symbol_prefix(), name);
      ASSERT_FALSE(body.empty()) << spec.canonical() << " " << name;
      EXPECT_LE(occurrences(body, "std::sin("), 1) << spec.canonical() << " " << name;
      EXPECT_LE(occurrences(body, "std::cos("), 1) << spec.canonical() << " " << name;
      std::printf("%-24s %-22s %5d operations, parts %5d (%.0f%% fewer)\n", spec.symbol_prefix().c_str(),
                  name.c_str(), flops, sum, 100.0 * (sum - flops) / sum);
    }
  }
}

// The shipped (loop) form: a combined kernel's matrix-vector loops are its parts' own (the same
// coordinates, rows and columns; KernelOutput::part), so that its values are its single kernels'
// (docs/kernel_bench.md, "Combined kernels"), and it costs no more operations than its parts.
TEST(KernelSharing, CombinedKernelsKeepTheirPartsLoops) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> combined = {
      {"mass_forcing", {"mass", "forcing"}},
      {"rigid_columns_forcing", {"mass_rigid_columns", "forcing"}},
      {"jacobians", {"forcing_jacobian", "mass_jacobian", "mass"}}};
  // "  // y3 = (c[277 ...]) * (q[2 .. 4]): 16 x 3" -> "q[2 .. 4]): 16 x 3"
  const auto loops_of = [](const std::string& body) {
    std::multiset<std::string> found;
    for (std::size_t at = body.find(" = (c["); at != std::string::npos; at = body.find(" = (c[", at + 1)) {
      const std::size_t open = body.find(") * (", at), end = body.find('\n', at);
      if (open != std::string::npos && open < end) found.insert(body.substr(open + 5, end - open - 5));
    }
    return found;
  };
  int loops = 0;
  for (const auto& spec : shipped(false)) {
    const fg::EmittedKernelSet set = fg::emit_kernel_set(spec);
    for (const auto& [name, parts] : combined) {
      const std::multiset<std::string> mine = loops_of(body_of(set.text, spec.symbol_prefix(), name));
      std::multiset<std::string> theirs;
      int sum = 0;
      for (const auto& part : parts) {
        const auto l = loops_of(body_of(set.text, spec.symbol_prefix(), part));
        theirs.insert(l.begin(), l.end());
        sum += set.flops.at(part);
      }
      EXPECT_EQ(mine, theirs) << spec.canonical() << " " << name;
      EXPECT_LE(set.flops.at(name), sum) << spec.canonical() << " " << name;
      loops += static_cast<int>(mine.size());
    }
  }
  EXPECT_GT(loops, 0);  // the shipped sets are in the loop form
}

TEST(KernelSharing, FieldMassForcingRunsOneLoopAndSharesTheNodesWork) {
  const auto specs = shipped(true);
  ASSERT_FALSE(specs.empty());
  for (const auto& spec : specs) {
    const fg::EmittedKernelSet set = fg::emit_kernel_set(spec);
    // Per outer node (the forcing's terms are one block, emitted once, in both kernels).
    const int mass = flops_of(set, "mass fields") + flops_of(set, "mass");
    const int forcing =
        flops_of(set, "forcing fields") + flops_of(set, "forcing terms") + flops_of(set, "forcing");
    const int fused = flops_of(set, "mass and forcing fields") + flops_of(set, "forcing terms") +
                      flops_of(set, "mass and forcing");
    ASSERT_GT(flops_of(set, "mass and forcing"), 0) << spec.canonical();
    EXPECT_LT(fused, mass + forcing) << spec.canonical();
    EXPECT_GE(fused, std::max(mass, forcing)) << spec.canonical();
    // kLanes nodes at a time (SIMD across nodes: mass_forcing_lanes, one loop, one nested pass a
    // step), the nodes left in the scalar loop after it (docs/kernel_bench.md).
    const std::string body = body_of(set.text, spec.symbol_prefix(), "mass_forcing");
    EXPECT_EQ(occurrences(body, "mass_forcing_lanes("), 1) << spec.canonical();
    EXPECT_EQ(occurrences(body, "for (int g = paired; g < kOuter"), 1) << spec.canonical();
    EXPECT_EQ(occurrences(body, "nested<true>"), 1)
        << spec.canonical();  // (nested<false>: the force's point)
    const std::size_t lanes_at = set.text.find("int mass_forcing_lanes(");
    ASSERT_NE(lanes_at, std::string::npos) << spec.canonical();
    const std::string lanes = set.text.substr(lanes_at, set.text.find("\n}\n", lanes_at) - lanes_at);
    EXPECT_EQ(occurrences(lanes, "for (int g = 0; g + kLanes <= kOuter; g += kLanes"), 1) << spec.canonical();
    EXPECT_EQ(occurrences(lanes, "nested_lanes<true>("), 1) << spec.canonical();
    std::printf("%-24s mass_forcing per node %5d operations, mass + forcing %5d (%.0f%% fewer)\n",
                spec.symbol_prefix().c_str(), fused, mass + forcing,
                100.0 * (mass + forcing - fused) / (mass + forcing));
  }
}

}  // namespace
