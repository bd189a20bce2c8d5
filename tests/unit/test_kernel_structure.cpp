// Kernel-level checks of every shipped set: Jacobians against finite differences of the
// emitted forcing and mass, patterns (no write outside them), M0 symmetric positive definite
// with the real modal integrals of the paper's beams.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"
#include "flexkane/model_id.hpp"

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Problem 2's beam (Table 1), torque at L/2 and force at L so no point value is trivial.
std::vector<double> physical_params(const fk_model_info& info) {
  flexkane::ParameterInputs in{1.0, 1e9 * 1e-5, 1e9 * 5e-7, 10.0, 5.0, 10.0};
  return flexkane::parameter_values(info, flexkane::CantileverModes(), in);
}

std::vector<double> constants(const fk_model_info& info, const std::vector<double>& p) {
  std::vector<double> c(static_cast<std::size_t>(std::max(1, info.n_constants)));
  flexkane::check_kernel_status(info, FK_KERNEL_constants, info.constants(p.data(), c.data()));
  return c;
}

class KernelStructure : public ::testing::TestWithParam<const fk_model_info*> {};

TEST_P(KernelStructure, ForcingJacobianMatchesFiniteDifferences) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  const auto p = physical_params(info);
  const auto c = constants(info, p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> q(n), u(n), loads(static_cast<std::size_t>(std::max(1, info.n_loads)));
  for (int i = 0; i < n; ++i) {
    q[i] = (i < n - 3 ? 0.05 : 1.0) * U(rng);
    u[i] = U(rng);
  }
  for (auto& l : loads) l = 10 * U(rng);
  std::vector<double> J(n * 2 * n, 0.0);
  ASSERT_EQ(info.forcing_jacobian(0, q.data(), u.data(), loads.data(), c.data(), J.data()), FK_OK);
  // Fourth-order central differences: truncation O(h^4), rounding ~1e-16 |f| / h, both far below
  // the tolerance (a second-order difference at h = 1e-6 rounds to 1e-6 on the stiff rows, where
  // |f| is of order EA; the field models' Jacobians are exact since issue 25).
  const double h = 1e-4;
  for (int k = 0; k < 2 * n; ++k) {
    auto at = [&](double e) {
      std::vector<double> qe = q, ue = u, f(n, 0.0);
      (k < n ? qe[k] : ue[k - n]) += e;
      EXPECT_EQ(info.forcing(0, qe.data(), ue.data(), loads.data(), c.data(), f.data()), FK_OK);
      return f;
    };
    const std::vector<double> fp2 = at(2 * h), fp = at(h), fm = at(-h), fm2 = at(-2 * h);
    for (int r = 0; r < n; ++r) {
      const double fd = (-fp2[r] + 8 * fp[r] - 8 * fm[r] + fm2[r]) / (12 * h);
      EXPECT_NEAR(J[r + n * k], fd, 1e-6 * (1 + std::abs(fd))) << info.model << " df" << r << "/dy" << k;
    }
  }
}

TEST_P(KernelStructure, MassJacobianMatchesFiniteDifferencesOfTheMassMatrix) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  const auto c = constants(info, physical_params(info));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> q(n), a(n);
  for (int i = 0; i < n; ++i) {
    q[i] = (i < n - 3 ? 0.05 : 1.0) * U(rng);
    a[i] = U(rng);
  }
  std::vector<double> D(n * n, 0.0);
  ASSERT_EQ(info.mass_jacobian(q.data(), c.data(), a.data(), D.data()), FK_OK);
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    std::vector<double> qp = q, qm = q, Mp(n * n, 0.0), Mm(n * n, 0.0);
    qp[k] += h;
    qm[k] -= h;
    ASSERT_EQ(info.mass(qp.data(), c.data(), Mp.data()), FK_OK);
    ASSERT_EQ(info.mass(qm.data(), c.data(), Mm.data()), FK_OK);
    for (int r = 0; r < n; ++r) {
      double fd = 0;
      for (int s = 0; s < n; ++s) fd += (Mp[r + n * s] - Mm[r + n * s]) / (2 * h) * a[s];
      EXPECT_NEAR(D[r + n * k], fd, 1e-6 * (1 + std::abs(fd))) << info.model << " D(" << r << "," << k << ")";
    }
  }
}

TEST_P(KernelStructure, KinematicsJacobianMatchesFiniteDifferences) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  std::vector<double> q(n, 0.1), u(n, 0.2);
  q[n - 1] = 0.7;
  std::vector<double> J(n * 2 * n, 0.0);
  ASSERT_EQ(info.kinematics_jacobian(q.data(), u.data(), J.data()), FK_OK);
  const double h = 1e-6;
  for (int k = 0; k < 2 * n; ++k) {
    std::vector<double> qp = q, qm = q, up = u, um = u, fp(n, 0.0), fm(n, 0.0);
    (k < n ? qp[k] : up[k - n]) += h;
    (k < n ? qm[k] : um[k - n]) -= h;
    ASSERT_EQ(info.kinematics(qp.data(), up.data(), fp.data()), FK_OK);
    ASSERT_EQ(info.kinematics(qm.data(), um.data(), fm.data()), FK_OK);
    for (int r = 0; r < n; ++r) EXPECT_NEAR(J[r + n * k], (fp[r] - fm[r]) / (2 * h), 1e-8);
  }
}

// The combined kernels (kernel_abi.h) are their parts side by side: at random states, each
// part equals its single kernel to 1e-13 relative to the part's largest entry (they evaluate the
// same expressions; only the temporaries differ), and the pattern is the parts' patterns shifted
// to the part's columns (mass_outputs: [M | outputs], the outputs from entry n * n on, a column of
// n * n + FK_N_OUTPUTS entries).
TEST_P(KernelStructure, CombinedKernelsEqualTheSingleKernels) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  const auto p = physical_params(info);
  const auto c = constants(info, p);
  const auto table = flexkane::kernel_table(info);
  struct Part {
    fk_kernel single;
    int first_column;
  };
  const std::vector<std::pair<fk_kernel, std::vector<Part>>> combined = {
      {FK_KERNEL_mass_forcing, {{FK_KERNEL_mass, 0}, {FK_KERNEL_forcing, n}}},
      {FK_KERNEL_rigid_columns_forcing, {{FK_KERNEL_mass_rigid_columns, 0}, {FK_KERNEL_forcing, 3}}},
      {FK_KERNEL_jacobians,
       {{FK_KERNEL_forcing_jacobian, 0}, {FK_KERNEL_mass_jacobian, 2 * n}, {FK_KERNEL_mass, 3 * n}}},
      {FK_KERNEL_mass_outputs, {{FK_KERNEL_mass, 0}, {FK_KERNEL_outputs, n}}}};
  for (const auto& [id, parts] : combined) {
    const auto& k = table[id];
    std::vector<int> pattern;
    int size = 0;
    for (const Part& part : parts) {
      const fk_pattern& pp = *table[part.single].pattern;
      for (int i = 0; i < pp.nnz; ++i) pattern.push_back(pp.index[i] + n * part.first_column);
      size = n * part.first_column + table[part.single].rows * table[part.single].cols;
    }
    EXPECT_EQ(size, k.rows * k.cols) << k.name;
    EXPECT_EQ(std::vector<int>(k.pattern->index, k.pattern->index + k.pattern->nnz), pattern)
        << info.model << " " << k.name;
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> q(n), u(n), a(n), loads(5);
    for (int i = 0; i < n; ++i) {
      q[i] = (i < n - 3 ? 0.05 : 3.0) * U(rng);
      u[i] = 2 * U(rng);
      a[i] = U(rng);
    }
    for (auto& l : loads) l = 10 * U(rng);
    const flexkane::KernelArguments in{0.1 * trial, q.data(), u.data(), loads.data(),
                                       p.data(),    c.data(), a.data()};
    for (const auto& [id, parts] : combined) {
      const auto& k = table[id];
      std::vector<double> out(static_cast<std::size_t>(k.rows * k.cols), 0.0);
      flexkane::call_kernel(info, id, in, out.data());
      for (const Part& part : parts) {
        const auto& single = table[part.single];
        std::vector<double> want(static_cast<std::size_t>(single.rows * single.cols), 0.0);
        flexkane::call_kernel(info, part.single, in, want.data());
        double scale = 0;
        for (double v : want) scale = std::max(scale, std::abs(v));
        for (std::size_t i = 0; i < want.size(); ++i)
          ASSERT_LE(std::abs(out[i + static_cast<std::size_t>(n * part.first_column)] - want[i]),
                    1e-13 * scale)
              << info.model << " " << k.name << " part " << single.name << " entry " << i << " (trial "
              << trial << ")";
      }
    }
  }
}

// Every kernel of the ABI's table writes exactly its pattern: entries outside stay untouched,
// entries inside are written (and finite).
TEST_P(KernelStructure, KernelsWriteOnlyTheirPattern) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  const auto p = physical_params(info);
  const auto c = constants(info, p);
  std::vector<double> q(n, 0.01), u(n, 0.3), a(n, 0.5), loads(5, 1.0);
  flexkane::check_kernel_set(info);
  const flexkane::KernelArguments in{0.0, q.data(), u.data(), loads.data(), p.data(), c.data(), a.data()};
  const auto table = flexkane::kernel_table(info);
  ASSERT_EQ(static_cast<int>(table.size()), FK_N_KERNELS);
  for (const auto& k : table) {
    std::vector<double> buf(static_cast<std::size_t>(k.rows * k.cols), kNaN);
    flexkane::call_kernel(info, k.id, in, buf.data());
    std::vector<char> inside(buf.size(), 0);
    for (int i = 0; i < k.pattern->nnz; ++i) inside[static_cast<std::size_t>(k.pattern->index[i])] = 1;
    for (std::size_t i = 0; i < buf.size(); ++i) {
      if (inside[i]) {
        EXPECT_TRUE(std::isfinite(buf[i])) << info.model << " " << k.name << "[" << i << "] not written";
      } else {
        EXPECT_TRUE(std::isnan(buf[i])) << info.model << " " << k.name << "[" << i << "] written outside the pattern";
      }
    }
  }
}

// A set whose metadata contradicts the ABI's table is refused (find_kernel checks every set it
// loads): another ABI version, a pattern of the wrong shape, indices out of order.
TEST_P(KernelStructure, ASetThatContradictsTheTableIsRefused) {
  const fk_model_info& info = *GetParam();
  EXPECT_NO_THROW(flexkane::check_kernel_set(info));
  fk_model_info bad = info;
  bad.abi_version = FK_ABI_VERSION - 1;
  EXPECT_THROW(flexkane::check_kernel_set(bad), flexkane::KernelError);
  bad = info;
  bad.forcing_jacobian_pattern.cols = info.n;
  EXPECT_THROW(flexkane::check_kernel_set(bad), flexkane::KernelError);
  bad = info;
  const std::vector<int> reversed(info.mass_pattern.index, info.mass_pattern.index + info.mass_pattern.nnz);
  std::vector<int> shuffled(reversed.rbegin(), reversed.rend());
  bad.mass_pattern.index = shuffled.data();
  EXPECT_THROW(flexkane::check_kernel_set(bad), flexkane::KernelError);
  bad = info;
  bad.outputs = nullptr;
  EXPECT_THROW(flexkane::check_kernel_set(bad), flexkane::KernelError);
}

// docs/spec.md: M0 = M(0) is symmetric positive definite (for every variant, with real modal
// integrals), and the rigid columns kernel returns M's last three columns.
TEST_P(KernelStructure, MassAtRestIsSymmetricPositiveDefinite) {
  const fk_model_info& info = *GetParam();
  const int n = info.n;
  const auto c = constants(info, physical_params(info));
  std::vector<double> q(n, 0.0);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  ASSERT_EQ(info.mass(q.data(), c.data(), M.data()), FK_OK);
  EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm()) << info.model;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0) << info.model;
  // Symmetric: present-sym and the field models (consistent, nonlinear: M = int rho v_r . v_s
  // exactly); M's elastic columns are constant only for the paper's method and the classical one.
  const flexkane::Variant variant = flexkane::parse_variant(info.variant);
  const bool truncated_nonsymmetric = variant == flexkane::Variant::present || variant == flexkane::Variant::classical;
  EXPECT_EQ(info.mass_symmetric, truncated_nonsymmetric ? 0 : 1);
  EXPECT_EQ(info.mass_elastic_columns_constant, truncated_nonsymmetric ? 1 : 0);

  std::vector<double> qq(n, 0.02);
  Eigen::MatrixXd Mq = Eigen::MatrixXd::Zero(n, n), Cq = Eigen::MatrixXd::Zero(n, 3);
  ASSERT_EQ(info.mass(qq.data(), c.data(), Mq.data()), FK_OK);
  ASSERT_EQ(info.mass_rigid_columns(qq.data(), c.data(), Cq.data()), FK_OK);
  EXPECT_EQ((Mq.rightCols(3) - Cq).norm(), 0.0);
  if (info.mass_elastic_columns_constant) {
    EXPECT_EQ((Mq.leftCols(n - 3) - M.leftCols(n - 3)).norm(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, KernelStructure, ::testing::ValuesIn(flexkane::shipped_kernels()),
                         [](const auto& info) { return std::string(info.param->model); });

}  // namespace
