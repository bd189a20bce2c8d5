// The emitted kernels of every shipped set against GiNaC's own numeric evaluation of the same
// derived expressions, at seeded random states and parameter values.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernels.hpp"

namespace fg = flexkane::gen;
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::numeric;
using GiNaC::symbol;

namespace {

// Every shipped set of the modal-integral variants, by its symbol prefix (the test's parameter).
// The field models (consistent, nonlinear) integrate over the span by quadrature at run time and
// have no closed-form derivation here: tests/unit/test_field_kernels.cpp checks every shipped
// field set against GiNaC's evaluation of the derived densities.
std::vector<std::string> shipped_models() {
  std::vector<std::string> names;
  for (const fk_model_info* info : flexkane::shipped_kernels())
    if (!fg::is_field_variant(flexkane::parse_variant(info->variant))) names.emplace_back(info->model);
  return names;
}

// The model identity of a kernel set, from its metadata.
flexkane::ModelId spec_of(const fk_model_info& info) {
  flexkane::ModelId spec{.variant = flexkane::parse_variant(info.variant), .n_stretch = info.n_stretch,
                     .n_bending = info.n_bending, .loads = {false, false, false}};
  for (int i = 0; i < info.n_loads; ++i) {
    const std::string l = info.load_names[i];
    spec.loads.torque = spec.loads.torque || l == "T";
    spec.loads.force_a = spec.loads.force_a || l == "Ra1";
    spec.loads.force_n = spec.loads.force_n || l == "Rn1";
  }
  return spec;
}

class KernelsVsGinac : public ::testing::TestWithParam<std::string> {};

double rel_err(double a, double b) { return std::abs(a - b) / (1.0 + std::abs(b)); }

TEST_P(KernelsVsGinac, EveryKernelAgreesWithTheDerivation) {
  const std::string model = GetParam();
  const fk_model_info* info = flexkane::find_shipped_kernel(model);
  ASSERT_NE(info, nullptr) << model;
  const flexkane::ModelId spec = spec_of(*info);
  ASSERT_EQ(spec.symbol_prefix(), model);
  fg::Derivation d(spec);
  const fg::Symbols& S = d.symbols();
  const int n = info->n;
  ASSERT_EQ(n, S.n);
  ASSERT_EQ(info->n_loads, static_cast<int>(S.loads.size()));
  for (int i = 0; i < info->n_loads; ++i) ASSERT_EQ(info->load_names[i], ex_to<symbol>(S.loads[i]).get_name());

  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    // Parameters by name: the kernel's metadata names each one; the derivation knows them too.
    std::vector<double> p(static_cast<std::size_t>(info->n_params));
    GiNaC::exmap values;
    const auto params = d.params().ordered();
    for (int i = 0; i < info->n_params; ++i) {
      p[i] = 0.5 + std::abs(U(rng));
      bool found = false;
      for (const auto& pd : params)
        if (pd.name == info->params[i].name) {
          values[pd.sym] = numeric(p[i]);
          found = true;
        }
      ASSERT_TRUE(found) << "kernel parameter " << info->params[i].name << " unknown to the derivation";
    }
    std::vector<double> q(n), u(n), loads(std::max(1, info->n_loads)), a(n);
    for (int i = 0; i < n; ++i) {
      q[i] = 0.3 * U(rng);
      u[i] = U(rng);
      a[i] = U(rng);
      values[S.coordinates[i]] = numeric(q[i]);
      values[S.speeds[i]] = numeric(u[i]);
    }
    for (int i = 0; i < info->n_loads; ++i) {
      loads[i] = U(rng);
      values[S.loads[i]] = numeric(loads[i]);
    }
    auto eval = [&](const ex& e) { return ex_to<numeric>(GiNaC::evalf(e.subs(values))).to_double(); };

    std::vector<double> cc(static_cast<std::size_t>(std::max(1, info->n_constants)));
    ASSERT_EQ(info->constants(p.data(), cc.data()), FK_OK);
    std::vector<double> M(n * n, 0.0), C(n * 3, 0.0), f(n, 0.0), J(n * 2 * n, 0.0), D(n * n, 0.0), qd(n, 0.0),
        Jk(n * 2 * n, 0.0), out(FK_N_OUTPUTS, 0.0);
    ASSERT_EQ(info->mass(q.data(), cc.data(), M.data()), FK_OK);
    ASSERT_EQ(info->mass_rigid_columns(q.data(), cc.data(), C.data()), FK_OK);
    ASSERT_EQ(info->forcing(0.0, q.data(), u.data(), loads.data(), cc.data(), f.data()), FK_OK);
    ASSERT_EQ(info->forcing_jacobian(0.0, q.data(), u.data(), loads.data(), cc.data(), J.data()), FK_OK);
    ASSERT_EQ(info->mass_jacobian(q.data(), cc.data(), a.data(), D.data()), FK_OK);
    ASSERT_EQ(info->kinematics(q.data(), u.data(), qd.data()), FK_OK);
    ASSERT_EQ(info->kinematics_jacobian(q.data(), u.data(), Jk.data()), FK_OK);
    ASSERT_EQ(info->outputs(q.data(), u.data(), cc.data(), out.data()), FK_OK);

    double worst = 0;
    for (int r = 0; r < n; ++r) {
      for (int s = 0; s < n; ++s) {
        worst = std::max(worst, rel_err(M[r + n * s], eval(d.mass[r][s])));
        if (s >= n - 3) worst = std::max(worst, rel_err(C[r + n * (s - n + 3)], eval(d.mass[r][s])));
      }
      worst = std::max(worst, rel_err(f[r], eval(d.forcing[r])));
      worst = std::max(worst, rel_err(qd[r], eval(d.kinematics[r])));
      for (int k = 0; k < 2 * n; ++k) {
        const symbol& v = ex_to<symbol>(k < n ? S.coordinates[k] : S.speeds[k - n]);
        worst = std::max(worst, rel_err(J[r + n * k], eval(d.forcing[r].diff(v))));
        worst = std::max(worst, rel_err(Jk[r + n * k], eval(d.kinematics[r].diff(v))));
      }
      for (int k = 0; k < n; ++k) {
        ex sum = 0;
        for (int s = 0; s < n; ++s) sum += d.mass[r][s].diff(ex_to<symbol>(S.coordinates[k])) * a[s];
        worst = std::max(worst, rel_err(D[r + n * k], eval(sum)));
      }
    }
    for (int i = 0; i < FK_N_OUTPUTS; ++i) worst = std::max(worst, rel_err(out[i], eval(d.outputs[i])));
    EXPECT_LT(worst, 1e-13) << model;
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, KernelsVsGinac, ::testing::ValuesIn(shipped_models()),
                         [](const auto& info) { return info.param; });

}  // namespace
