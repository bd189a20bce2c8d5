// The loop form of the kernels' matrix-vector parts (LoopPolicy, codegen.hpp; issue 12): a set
// emitted with loops over constant arrays must be the same kernels as the straight-line form.
// Both forms of a set are emitted here with the threshold forced low (so that the small sets
// have loops too), compiled and loaded like a `--kernel DIR` set, and every kernel of the ABI's
// table is compared at seeded random states. The loop form only reorders the sums (each dot
// product is summed over its linear variable first, then scaled by its factor), so the two agree
// to rounding; a lost, doubled or misplaced term shows as a difference of order one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "flexkane/generator/emit.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace fg = flexkane::gen;
namespace fs = std::filesystem;

namespace {

// Problem 2's beam (Table 1), the torque at 3 m and the force at 6 m so that every term acts.
const flexkane::ParameterInputs kBeam{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};

// A threshold low enough that the 2x3 sets' bending matrices (3 columns) become loops.
constexpr int kLowThreshold = 6;

struct Loaded {
  const fk_model_info* info = nullptr;
  std::vector<double> c;
  std::string text;
};

Loaded load(const flexkane::ModelId& spec, int min_entries, const fs::path& dir) {
  const fg::EmittedKernelSet set =
      fg::emit_kernel_set(spec, fg::EmitOptions{.min_loop_block_entries = min_entries});
  fg::write_kernel_set(set, dir.string());
  Loaded l;
  l.text = set.text;
  l.info = &flexkane::load_kernel_directory(dir.string());
  const auto p = flexkane::parameter_values(*l.info, flexkane::CantileverModes(), kBeam);
  l.c.assign(static_cast<std::size_t>(std::max(1, l.info->n_constants)), 0.0);
  EXPECT_EQ(l.info->constants(p.data(), l.c.data()), FK_OK);
  return l;
}

struct Inputs {
  double t = 0;
  std::vector<double> q, u, loads, a;
};

// Calls kernel `id` of the ABI's table by its row (the table's argument lists name the inputs).
int call(const fk_model_info& info, int id, const Inputs& in, const std::vector<double>& constants,
         double* out) {
  const double t = in.t;
  const double* q = in.q.data();
  const double* u = in.u.data();
  const double* loads = in.loads.data();
  const double* a = in.a.data();
  const double* c = constants.data();
  const double* p = c;
  (void)t, (void)q, (void)u, (void)loads, (void)a, (void)c, (void)p;
  switch (id) {
#define FK_TEST_CALL(name, type, params, args, rows, cols, description) \
  case FK_KERNEL_##name:                                                \
    return info.name args;
    FK_KERNEL_TABLE(FK_TEST_CALL)
#undef FK_TEST_CALL
  }
  return -1;
}

const char* kernel_name(int id) {
  switch (id) {
#define FK_TEST_NAME(name, type, params, args, rows, cols, description) \
  case FK_KERNEL_##name:                                                \
    return #name;
    FK_KERNEL_TABLE(FK_TEST_NAME)
#undef FK_TEST_NAME
  }
  return "?";
}

class LoopForm : public ::testing::TestWithParam<std::string> {};

TEST_P(LoopForm, EveryKernelEqualsTheStraightLineForm) {
  const std::string variant = GetParam();
  flexkane::ModelId spec;
  spec.variant = flexkane::parse_variant(variant);
  spec.n_stretch = 2;
  spec.n_bending = 3;  // every load term
  const fs::path dir = fs::path(FLEXKANE_BINARY_DIR) / "tests" / "kernel-loops" / spec.directory_name();
  fs::remove_all(dir);
  const Loaded straight = load(spec, 0, dir / "straight");
  const Loaded loops = load(spec, kLowThreshold, dir / "loops");

  // The forms are what they say: the loops are there, over packed pairs, and only there.
  EXPECT_EQ(straight.text.find("fk_pair"), std::string::npos);
  EXPECT_NE(loops.text.find("for (int j = 0; j < 3; ++j, a += "), std::string::npos);
  EXPECT_NE(loops.text.find("+= fk_load(a + 0) * x;"), std::string::npos);
  ASSERT_NE(straight.text, loops.text);

  const fk_model_info& s = *straight.info;
  const fk_model_info& l = *loops.info;
  ASSERT_EQ(s.n, l.n);
  ASSERT_EQ(s.n_loads, l.n_loads);
  const int n = s.n;
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0;
  std::string worst_where;
  for (int trial = 0; trial < 25; ++trial) {
    // Deflections and rates of order 0.1-1 (the elastic coordinates are modal amplitudes in m).
    Inputs in;
    in.t = unit(rng);
    for (int i = 0; i < n; ++i) {
      in.q.push_back(unit(rng));
      in.u.push_back(3 * unit(rng));
      in.a.push_back(unit(rng));
    }
    for (int i = 0; i < std::max(1, s.n_loads); ++i) in.loads.push_back(100 * unit(rng));
    for (int id = 0; id < FK_N_KERNELS; ++id) {
      if (id == FK_KERNEL_constants) continue;  // the loop form has more constants (its matrices)
      if (id == FK_KERNEL_mass_outputs && !s.mass_outputs) {  // the optional row these sets leave out
        EXPECT_EQ(l.mass_outputs, nullptr);
        continue;
      }
      int rows = 0, cols = 0;
      fk_kernel_shape(id, n, s.n_constants, &rows, &cols);
      std::vector<double> a(static_cast<std::size_t>(rows * cols), 0.0), b = a;
      ASSERT_EQ(call(s, id, in, straight.c, a.data()), FK_OK) << kernel_name(id);
      ASSERT_EQ(call(l, id, in, loops.c, b.data()), FK_OK) << kernel_name(id);
      double scale = 0, diff = 0;
      int at = -1;
      for (std::size_t k = 0; k < a.size(); ++k) {
        scale = std::max(scale, std::abs(a[k]));
        if (!(std::abs(a[k] - b[k]) <= diff)) {
          diff = std::abs(a[k] - b[k]);
          at = static_cast<int>(k);
        }
      }
      const double rel = diff / std::max(scale, 1e-300);
      if (rel > worst) {
        worst = rel;
        worst_where =
            std::string(kernel_name(id)) + " entry " + std::to_string(at) + " trial " + std::to_string(trial);
      }
    }
  }
  std::printf("[%s] max |loop - straight| / max |straight| = %.3e (%s)\n", s.model, worst,
              worst_where.c_str());
  EXPECT_LE(worst, 1e-13) << worst_where;
}

INSTANTIATE_TEST_SUITE_P(ModalIntegralVariants, LoopForm,
                         ::testing::Values("present", "classical", "present-sym"), [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
