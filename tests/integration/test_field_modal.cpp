// The consistent model's modal form (issue 11's measurement, docs/field_models.md "Quadrature or
// modal integrals (measured)"): `flexkane-gen --variant consistent --integrals modal` writes M(q)
// and the forcing as polynomials in the state with modal-integral coefficients. It must be the
// same model as the quadrature kernels: both are emitted here, compiled and loaded like a
// `--kernel DIR` set, and compared at random states of large deflection. The coefficients are
// the quadrature's own finite sum rearranged (the same outer rule and inner integrals), so the
// two agree to rounding, not merely to the quadrature's accuracy: a lost or doubled term, a
// wrong factor or sign shows as a difference of order one.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "cli_process.hpp"
#include "flexkane/generator/emit.hpp"
#include "flexkane/generator/errors.hpp"
#include "flexkane/generator/field_emit.hpp"
#include "flexkane/generator/field_model.hpp"
#include "flexkane/kernel_directory.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/modes.hpp"

namespace fg = flexkane::gen;
namespace fs = std::filesystem;

namespace {

// Problem 2's beam (Table 1), the torque at 3 m and the force at 6 m so that every term acts.
const flexkane::ParameterInputs kBeam{1.0, 1e4, 500.0, 10.0, 3.0, 6.0};

struct Loaded {
  const fk_model_info* info = nullptr;
  std::vector<double> c;
};

// Emits the set in `form` into DIR/<form>, compiles and loads it, and tabulates its constants.
Loaded load(const flexkane::ModelId& id, fg::SpanIntegrals form, const fs::path& dir) {
  fg::FieldSpec spec = fg::field_spec(id);
  spec.integrals = form;
  const fs::path out = dir / (form == fg::SpanIntegrals::modal         ? "modal"
                              : form == fg::SpanIntegrals::modal_table ? "modal-table"
                              : form == fg::SpanIntegrals::modal_mass  ? "modal-mass"
                                                                       : "quadrature");
  fg::write_kernel_set(fg::emit_field_kernel_set(id, spec), out.string());
  Loaded l;
  l.info = &flexkane::load_kernel_directory(out.string());
  const auto p = flexkane::parameter_values(*l.info, flexkane::CantileverModes(), kBeam);
  l.c.assign(static_cast<std::size_t>(std::max(1, l.info->n_constants)), 0.0);
  EXPECT_EQ(l.info->constants(p.data(), l.c.data()), FK_OK);
  return l;
}

class ModalForm : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(ModalForm, MassAndForcingEqualTheQuadratureKernels) {
  const auto [m, nb] = GetParam();
  flexkane::ModelId id;
  id.variant = flexkane::Variant::consistent;
  id.n_stretch = m;
  id.n_bending = nb;  // every load term
  const fs::path dir = fs::path(FLEXKANE_BINARY_DIR) / "tests" / "field-modal" / id.directory_name();
  fs::remove_all(dir);
  const Loaded quad = load(id, fg::SpanIntegrals::quadrature, dir);
  // Both printings of the polynomials (straight-line code, tables with one loop), and M alone.
  for (fg::SpanIntegrals form :
       {fg::SpanIntegrals::modal, fg::SpanIntegrals::modal_table, fg::SpanIntegrals::modal_mass}) {
    SCOPED_TRACE(form == fg::SpanIntegrals::modal         ? "modal"
                 : form == fg::SpanIntegrals::modal_table ? "modal-table"
                                                          : "modal-mass");
    const Loaded modal = load(id, form, dir);
    ASSERT_NE(std::string(quad.info->model), modal.info->model)
        << "the variation must carry a name of its own";
    ASSERT_EQ(quad.info->n, modal.info->n);
    ASSERT_EQ(quad.info->n_loads, 5);
    const int n = quad.info->n;
    // The mass kernels write their structural nonzeros: the same pattern.
    ASSERT_EQ(quad.info->mass_pattern.nnz, modal.info->mass_pattern.nnz);

    std::mt19937 rng(23u);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int trial = 0; trial < 10; ++trial) {
      // Large deflection (a tip of about 2 m on the 10 m beam, a slope below 1), stretch, rigid
      // motion, elastic rates and every load.
      std::vector<double> q(n), u(n), loads(5);
      for (int i = 0; i < m; ++i) q[i] = 1e-3 * U(rng) / (i + 1);
      for (int k = 0; k < nb; ++k) q[m + k] = 1.0 * U(rng) / std::pow(k + 1, 2);
      q[n - 3] = 5 * U(rng);
      q[n - 2] = 5 * U(rng);
      q[n - 1] = 3 * U(rng);
      for (int i = 0; i < n; ++i) u[i] = U(rng) * (i < m ? 0.01 : 1.0);
      for (double& l : loads) l = 50 * U(rng);

      Eigen::MatrixXd Mq = Eigen::MatrixXd::Zero(n, n), Mm = Eigen::MatrixXd::Zero(n, n);
      ASSERT_EQ(quad.info->mass(q.data(), quad.c.data(), Mq.data()), FK_OK);
      ASSERT_EQ(modal.info->mass(q.data(), modal.c.data(), Mm.data()), FK_OK);
      const double mscale = Mq.cwiseAbs().maxCoeff();
      EXPECT_LT((Mm - Mq).cwiseAbs().maxCoeff() / mscale, 1e-12)
          << id.directory_name() << " trial " << trial << " seed 23: M differs";
      EXPECT_EQ((Mm - Mm.transpose()).norm(), 0.0) << "trial " << trial;

      Eigen::VectorXd fq = Eigen::VectorXd::Zero(n), fm = Eigen::VectorXd::Zero(n);
      ASSERT_EQ(quad.info->forcing(0.0, q.data(), u.data(), loads.data(), quad.c.data(), fq.data()), FK_OK);
      ASSERT_EQ(modal.info->forcing(0.0, q.data(), u.data(), loads.data(), modal.c.data(), fm.data()), FK_OK);
      const double fscale = fq.cwiseAbs().maxCoeff();
      ASSERT_GT(fscale, 0.0);
      for (int r = 0; r < n; ++r)
        EXPECT_LT(std::abs(fm[r] - fq[r]) / fscale, 1e-11)
            << id.directory_name() << " trial " << trial << " seed 23: f[" << r << "] " << fm[r]
            << " against " << fq[r];
    }
  }
}

// 0x1 to 3x5: the sizes of docs/field_models.md's cost table that compile within seconds.
INSTANTIATE_TEST_SUITE_P(
    Sizes, ModalForm, ::testing::Values(std::pair{0, 1}, std::pair{1, 2}, std::pair{2, 3}, std::pair{3, 5}),
    [](const auto& p) { return std::to_string(p.param.first) + "x" + std::to_string(p.param.second); });

// The option is refused where the densities are not polynomials (the exact law and measures).
TEST(ModalFormSpec, NonlinearIsRefused) {
  flexkane::ModelId id;
  id.variant = flexkane::Variant::nonlinear;
  fg::FieldSpec spec = fg::field_spec(id);
  spec.integrals = fg::SpanIntegrals::modal;
  EXPECT_THROW(fg::emit_field_kernel_set(id, spec), fg::SpecError);
}

// Deterministic: the same spec gives the same bytes, and the shipped form is untouched by the
// option's existence (the golden test checks the shipped sets; here the default spec).
// The measurement flags as a hostile user gives them: each is refused with exit 2, names the
// flag, and writes nothing (0 or a negative order would otherwise read as "the default order",
// an empty form as the option left out).
TEST(ModalFormSpec, BadMeasurementFlagsAreRefused) {
  const fs::path dir = fs::temp_directory_path() / ("flexkane_modal_flags_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--integrals", "bogus"}, "--integrals bogus"},
      {{"--integrals", ""}, "--integrals"},
      {{"--foreshortening", ""}, "--foreshortening"},
      {{"--quadrature", "0"}, "--quadrature 0"},
      {{"--quadrature", "-1"}, "--quadrature -1"},
      {{"--quadrature", "24", "0"}, "--quadrature 0"},
      {{"--quadrature", "100000"}, "--quadrature 100000"},
      {{"--quadrature", "4294967298"}, "--quadrature 4294967298"},
      {{"--quadrature", "nan"}, "--quadrature nan"},
      // The loop threshold of the modal-integral variants (docs/kernel_bench.md), on present.
      {{"--variant", "present", "--loop-entries", "-1"}, "--loop-entries -1: expected"},
      {{"--variant", "present", "--loop-entries", "4294967298"}, "--loop-entries 4294967298: expected"},
      {{"--variant", "present", "--loop-entries", "nan"}, "--loop-entries nan: expected"},
      {{"--variant", "present", "--loop-entries", "8x"}, "--loop-entries 8x: expected"},
      {{"--variant", "present", "--loop-entries", ""}, "--loop-entries : expected"}};
  for (const auto& [flags, named] : cases) {
    const fs::path out = dir / "out";
    std::vector<std::string> args{"--stretch", "1", "--bending", "2", "--out", out.string()};
    if (flags.front() != "--variant") args.insert(args.end(), {"--variant", "consistent"});
    args.insert(args.end(), flags.begin(), flags.end());
    std::string err;
    EXPECT_EQ(flexkane::test::run_process(FLEXKANE_GEN_EXE, args, &err, dir / "err.txt"), 2) << named << "\n" << err;
    // The one flag-check edge (flags.cpp): "FLAG: expected WHAT; got VALUE" (or "FLAG: VALUE: expected ...").
    const std::string flag = named.substr(0, named.find(' '));
    std::string value = named.size() > flag.size() ? named.substr(flag.size() + 1) : "";
    if (const auto colon = value.find(": expected"); colon != std::string::npos) value.erase(colon);
    EXPECT_NE(err.find(flag + ":"), std::string::npos) << "the message must name " << flag << ":\n" << err;
    EXPECT_NE(err.find("expected"), std::string::npos) << named << ": the message must say what was expected:\n" << err;
    EXPECT_NE(err.find(value), std::string::npos) << "the message must name the value of " << named << ":\n" << err;
    EXPECT_FALSE(fs::exists(out)) << named << ": wrote " << out;
  }
  fs::remove_all(dir);
}

TEST(ModalFormSpec, EmissionIsDeterministic) {
  flexkane::ModelId id;
  id.variant = flexkane::Variant::consistent;
  fg::FieldSpec spec = fg::field_spec(id);
  spec.integrals = fg::SpanIntegrals::modal;
  EXPECT_EQ(fg::emit_field_kernel_set(id, spec).text, fg::emit_field_kernel_set(id, spec).text);
  EXPECT_NE(fg::emit_field_kernel_set(id, spec).text, fg::emit_field_kernel_set(id).text);
}

}  // namespace
