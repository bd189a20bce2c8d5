// Unit tests of the FE model's building blocks: element forces and tangents against finite
// differences, invariance under rigid motion, the mass matrix's rigid-body inertia, load tangents,
// meshing and the output quantities.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "flexkane/fe.hpp"

namespace {

using flexkane::Beam;
using flexkane::Direction;
using flexkane::Load;
using flexkane::Scene;
using flexkane::TimeHistory;
using namespace flexkane::fe;
using Eigen::VectorXd;

Beam test_beam() {
  Beam b;
  b.rho = 1.3;
  b.EA = 2.0e4;
  b.EI = 3.0e2;
  b.L = 2.5;
  return b;
}

// A deformed configuration: a rotated, translated arc plus random perturbations (seed printed).
VectorXd deformed(const Model& m, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  VectorXd q = m.straight(0.3, -0.2, 0.7);
  for (std::size_t i = 0; i < m.nodes().size(); ++i) {
    const double X = m.nodes()[i], phi = 0.7 + 0.4 * X;
    q.segment<4>(4 * i) << 0.3 + std::sin(0.4 * X + 0.7) / 0.4 - std::sin(0.7) / 0.4,
        -0.2 - std::cos(0.4 * X + 0.7) / 0.4 + std::cos(0.7) / 0.4, 1.01 * std::cos(phi),
        1.01 * std::sin(phi);
  }
  for (int k = 0; k < q.size(); ++k) q[k] += 0.02 * u(gen);
  return q;
}

TEST(FeModel, InternalForceIsTheGradientOfTheStrainEnergy) {
  const unsigned seed = 20240611;
  std::printf("seed %u\n", seed);
  const Model m(test_beam(), make_mesh(2.5, 5));
  const VectorXd q = deformed(m, seed);
  VectorXd f;
  m.internal_force(q, f, nullptr);
  VectorXd fd(q.size());
  const double d = 1e-6;
  for (int k = 0; k < q.size(); ++k) {
    VectorXd qp = q, qm = q;
    qp[k] += d;
    qm[k] -= d;
    fd[k] = (m.strain_energy(qp) - m.strain_energy(qm)) / (2 * d);
  }
  // Central differences: truncation O(d^2) and round-off eps U / d, both ~1e-9 of |f| here.
  EXPECT_LT((f - fd).norm(), 1e-6 * f.norm()) << "seed " << seed;
}

TEST(FeModel, TangentIsTheJacobianOfTheInternalForce) {
  const unsigned seed = 7;
  std::printf("seed %u\n", seed);
  const Model m(test_beam(), make_mesh(2.5, 4));
  const VectorXd q = deformed(m, seed);
  Eigen::SparseMatrix<double> K = m.pattern();
  VectorXd f;
  m.internal_force(q, f, &K);
  const Eigen::MatrixXd Kd(K);
  Eigen::MatrixXd Kfd(q.size(), q.size());
  const double d = 1e-6;
  for (int k = 0; k < q.size(); ++k) {
    VectorXd qp = q, qm = q, fp, fm;
    qp[k] += d;
    qm[k] -= d;
    m.internal_force(qp, fp, nullptr);
    m.internal_force(qm, fm, nullptr);
    Kfd.col(k) = (fp - fm) / (2 * d);
  }
  EXPECT_LT((Kd - Kfd).norm(), 1e-6 * Kd.norm()) << "seed " << seed;
  EXPECT_LT((Kd - Kd.transpose()).norm(), 1e-12 * Kd.norm());  // a Hessian: symmetric
}

TEST(FeModel, DiscreteGradientIsExactAndConsistent) {
  // Energy-momentum scheme (Gonzalez 1996): f_bar(q0, q1) . (q1 - q0) = U(q1) - U(q0) exactly,
  // f_bar(q, q) = dU/dq, and its jacobian in q1 matches finite differences.
  const unsigned seed = 99;
  std::printf("seed %u\n", seed);
  const Model m(test_beam(), make_mesh(2.5, 4));
  const VectorXd q0 = deformed(m, seed), q1 = deformed(m, seed + 1);
  Eigen::SparseMatrix<double> K = m.pattern();
  VectorXd fbar, f;
  m.discrete_internal_force(q0, q1, fbar, &K);
  const double dU = m.strain_energy(q1) - m.strain_energy(q0);
  EXPECT_NEAR(fbar.dot(q1 - q0), dU, 1e-12 * m.strain_energy(q1));
  m.discrete_internal_force(q0, q0, fbar, nullptr);
  m.internal_force(q0, f, nullptr);
  EXPECT_LT((fbar - f).norm(), 1e-12 * f.norm());
  const Eigen::MatrixXd Kd(K);
  Eigen::MatrixXd Kfd(q1.size(), q1.size());
  const double d = 1e-6;
  for (int k = 0; k < q1.size(); ++k) {
    VectorXd qp = q1, qm = q1, fp, fm;
    qp[k] += d;
    qm[k] -= d;
    m.discrete_internal_force(q0, qp, fp, nullptr);
    m.discrete_internal_force(q0, qm, fm, nullptr);
    Kfd.col(k) = (fp - fm) / (2 * d);
  }
  EXPECT_LT((Kd - Kfd).norm(), 1e-6 * Kd.norm()) << "seed " << seed;
}

TEST(FeModel, StrainEnergyIsInvariantUnderRigidMotion) {
  const Model m(test_beam(), make_mesh(2.5, 6));
  // Straight and unstressed at any attitude: no energy, no force.
  for (double th : {0.0, 1.0, -2.5, 3.1}) {
    const VectorXd q = m.straight(4.0, -7.0, th);
    VectorXd f;
    m.internal_force(q, f, nullptr);
    EXPECT_LT(m.strain_energy(q), 1e-18);
    EXPECT_LT(f.norm(), 1e-9);
  }
  // A deformed configuration, rotated by 1.2 rad and shifted: same energy.
  const VectorXd q = deformed(m, 3);
  const double c = std::cos(1.2), s = std::sin(1.2);
  VectorXd qr = q;
  for (int k = 0; k < q.size(); k += 2) {
    qr[k] = c * q[k] - s * q[k + 1];
    qr[k + 1] = s * q[k] + c * q[k + 1];
  }
  for (int k = 0; k < q.size(); k += 4) qr[k] += 5.0, qr[k + 1] -= 1.0;
  EXPECT_NEAR(m.strain_energy(qr), m.strain_energy(q), 1e-12 * m.strain_energy(q));
}

TEST(FeModel, MassMatrixCarriesTheRigidBodyInertia) {
  // Closed forms for a uniform rod: m = rho L, centre at L/2, inertia about the end m L^2 / 3.
  const Beam b = test_beam();
  const Model m(b, make_mesh(b.L, 7));
  const double mass = b.rho * b.L, omega = 0.8;
  const VectorXd q = m.straight(0, 0, 0);
  const VectorXd v_trans = m.rigid_velocity(q, 2.0, -1.0, 0.0);
  EXPECT_NEAR(m.kinetic_energy(v_trans), 0.5 * mass * 5.0, 1e-12);
  EXPECT_NEAR(m.linear_momentum(v_trans)[0], 2.0 * mass, 1e-12);
  EXPECT_NEAR(m.linear_momentum(v_trans)[1], -1.0 * mass, 1e-12);
  const VectorXd v_rot = m.rigid_velocity(q, 0.0, 0.0, omega);
  EXPECT_NEAR(m.kinetic_energy(v_rot), 0.5 * mass * b.L * b.L / 3 * omega * omega, 1e-12);
  EXPECT_NEAR(m.angular_momentum(q, v_rot), mass * b.L * b.L / 3 * omega, 1e-12);
  EXPECT_NEAR(m.centre_of_mass(q)[0], b.L / 2, 1e-12);
  EXPECT_NEAR(m.centre_of_mass(q)[1], 0.0, 1e-12);
  EXPECT_NEAR(m.total_mass(), mass, 1e-15);
}

Scene load_scene(const Beam& b) {
  Scene s;
  s.beam = b;
  const auto constant = [](double amplitude) {
    TimeHistory h;
    h.kind = TimeHistory::Kind::constant;
    h.amplitude = amplitude;
    return h;
  };
  Load t{"t", Load::Kind::torque, 0.93, Direction::n1, constant(2.0)};
  Load t0{"t0", Load::Kind::torque, 0.0, Direction::n1, constant(-1.5)};
  Load f1{"f1", Load::Kind::force, 1.7, Direction::a1, constant(3.0)};
  Load f2{"f2", Load::Kind::force, 2.5, Direction::a2, constant(-4.0)};
  Load f0{"f0", Load::Kind::force, 0.0, Direction::a2, constant(1.0)};
  Load fn{"fn", Load::Kind::force, 1.1, Direction::n2, constant(5.0)};
  s.loads = {t, t0, f1, f2, f0, fn};
  return s;
}

TEST(FeModel, LoadTangentIsMinusTheJacobianOfTheLoadForces) {
  // Torques and the follower forces (a1, a2 of the left-end cross section) depend on q.
  const Beam b = test_beam();
  const Scene s = load_scene(b);
  const Model m(b, make_mesh(b.L, 5));
  const VectorXd q = deformed(m, 11);
  Eigen::SparseMatrix<double> K = load_pattern(s, m);
  VectorXd f = VectorXd::Zero(q.size());
  add_load_forces(s, m, q, 0.5, f, &K);
  const Eigen::MatrixXd Kd(K);
  Eigen::MatrixXd Kfd(q.size(), q.size());
  const double d = 1e-6;
  for (int k = 0; k < q.size(); ++k) {
    VectorXd qp = q, qm = q, fp = VectorXd::Zero(q.size()), fm = VectorXd::Zero(q.size());
    qp[k] += d;
    qm[k] -= d;
    add_load_forces(s, m, qp, 0.5, fp, nullptr);
    add_load_forces(s, m, qm, 0.5, fm, nullptr);
    Kfd.col(k) = -(fp - fm) / (2 * d);
  }
  EXPECT_LT((Kd - Kfd).norm(), 1e-6 * Kd.norm());
}

TEST(FeModel, LoadForcesHaveTheRightResultant) {
  // On a straight beam along n1: a1 = n1, a2 = n2; the resultant force is the sum of the forces and
  // the moment about the left end is the sum of the torques plus X_P x F.
  const Beam b = test_beam();
  const Scene s = load_scene(b);
  const Model m(b, make_mesh(b.L, 5));
  const VectorXd q = m.straight(0, 0, 0);
  VectorXd f = VectorXd::Zero(q.size());
  add_load_forces(s, m, q, 0.5, f, nullptr);
  // Virtual rigid translations and rotation give the resultant and the moment.
  const VectorXd tx = m.rigid_velocity(q, 1, 0, 0), ty = m.rigid_velocity(q, 0, 1, 0),
                 rz = m.rigid_velocity(q, 0, 0, 1);
  EXPECT_NEAR(f.dot(tx), 3.0, 1e-12);
  EXPECT_NEAR(f.dot(ty), -4.0 + 1.0 + 5.0, 1e-12);
  EXPECT_NEAR(f.dot(rz), 2.0 - 1.5 + 2.5 * -4.0 + 1.1 * 5.0, 1e-12);
}

TEST(FeModel, MeshPutsANodeAtEveryLoadPoint) {
  const auto n = make_mesh(10.0, 7, {5.0});
  ASSERT_EQ(n.size(), 8u);
  EXPECT_NE(std::find(n.begin(), n.end(), 5.0), n.end());
  EXPECT_DOUBLE_EQ(n.front(), 0.0);
  EXPECT_DOUBLE_EQ(n.back(), 10.0);
  const auto u = make_mesh(10.0, 8, {5.0, 0.0, 10.0});  // fits the uniform mesh
  for (int i = 0; i <= 8; ++i) EXPECT_NEAR(u[i], 1.25 * i, 1e-12);
  EXPECT_THROW(make_mesh(10.0, 0), flexkane::ModelError);
  EXPECT_THROW(make_mesh(10.0, 2, {1.0, 3.3}), flexkane::ModelError);  // 3 pieces, 2 elements
  try {
    make_mesh(10.0, -3);
    ADD_FAILURE() << "a negative element count was accepted";
  } catch (const flexkane::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("fe.elements"), std::string::npos);
  }
}

TEST(FeModel, TipOutputsOfABentBeamInTheLeftEndFrame) {
  // A straight beam at 0.4 rad, then the tip node moved by (dl, dt) along (a1, a2).
  const Beam b = test_beam();
  const Model m(b, make_mesh(b.L, 3));
  VectorXd q = m.straight(1.0, 2.0, 0.4);
  const TipOutputs o0 = tip_outputs(m, q);
  EXPECT_NEAR(o0.theta, 0.4, 1e-15);
  EXPECT_NEAR(o0.tip_lateral, 0.0, 1e-14);
  EXPECT_NEAR(o0.tip_axial, 0.0, 1e-14);
  EXPECT_NEAR(o0.x_left, 1.0, 1e-15);
  const double dl = -0.05, dt = 0.3;
  q[q.size() - 4] += dl * std::cos(0.4) - dt * std::sin(0.4);
  q[q.size() - 3] += dl * std::sin(0.4) + dt * std::cos(0.4);
  const TipOutputs o = tip_outputs(m, q);
  EXPECT_NEAR(o.tip_lateral, dt, 1e-14);
  EXPECT_NEAR(o.tip_axial, dl, 1e-14);
}

}  // namespace
