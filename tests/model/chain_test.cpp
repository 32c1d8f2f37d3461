// The chain algorithms against each other and against the identities of docs/theory.md §10:
// Y_SL π = M a + C v + g, Y_p π = M q̇, Y_h π = g − Cᵀ q̇, RNEA = M q̈ + C q̇ + g, C(q, x) y =
// C(q, y) x, Ṁ = C + Cᵀ, forward dynamics inverts RNEA — on seeded random chains.

#include "cadapt/model/chain.hpp"

#include <gtest/gtest.h>

#include <random>

#include "random_chain.hpp"
#include "test_support.hpp"

namespace cadapt {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Relative max-norm error of `got` against `want`.
double rel(const MatrixXd& got, const MatrixXd& want) {
  return (got - want).cwiseAbs().maxCoeff() / std::max(1.0, want.cwiseAbs().maxCoeff());
}

struct State {
  VectorXd q, dq, v, a;
};

State random_state(std::mt19937_64& rng, int n) {
  return {test::uniform(rng, n, -2.0, 2.0), test::uniform(rng, n, -2.0, 2.0),
          test::uniform(rng, n, -2.0, 2.0), test::uniform(rng, n, -5.0, 5.0)};
}

class ChainIdentities : public ::testing::TestWithParam<int> {};

TEST_P(ChainIdentities, RegressorsReproduceTheDynamics) {
  std::mt19937_64 rng(test::seed() + static_cast<unsigned>(GetParam()));
  for (int c = 0; c < test::cases(20); ++c) {
    const ChainModel model(test::random_chain_spec(rng, GetParam()));
    ChainData d(model);
    const int n = model.num_joints();
    const State s = random_state(rng, n);
    const VectorXd& pi = model.parameters();
    const MatrixXd M = crba(model, d, s.q);
    const MatrixXd C = coriolis_matrix(model, d, s.q, s.dq);
    const VectorXd g = gravity(model, d, s.q);
    EXPECT_LE(rel(slotine_li_regressor(model, d, s.q, s.dq, s.v, s.a) * pi, M * s.a + C * s.v + g),
              1e-12);
    EXPECT_LE(rel(momentum_regressor(model, d, s.q, s.dq) * pi, M * s.dq), 1e-12);
    EXPECT_LE(rel(remainder_regressor(model, d, s.q, s.dq) * pi, g - C.transpose() * s.dq), 1e-12);
    EXPECT_LE(rel(rnea(model, d, s.q, s.dq, s.a), M * s.a + C * s.dq + g), 1e-12);
    EXPECT_LE(rel(nonlinear_effects(model, d, s.q, s.dq), C * s.dq + g), 1e-12);
    // With v = q̇ the Slotine–Li regressor is the torque regressor.
    EXPECT_LE(rel(slotine_li_regressor(model, d, s.q, s.dq, s.dq, s.a) * pi,
                  rnea(model, d, s.q, s.dq, s.a)),
              1e-12);
  }
}

TEST_P(ChainIdentities, FusedRegressorsEqualTheSeparateOnes) {
  std::mt19937_64 rng(test::seed() + 100u + static_cast<unsigned>(GetParam()));
  const ChainModel model(test::random_chain_spec(rng, GetParam()));
  ChainData d(model), e(model);
  for (int c = 0; c < test::cases(20); ++c) {
    const State s = random_state(rng, model.num_joints());
    regressors(model, d, s.q, s.dq, s.v, s.a);
    EXPECT_EQ(d.Y_SL, slotine_li_regressor(model, e, s.q, s.dq, s.v, s.a));
    EXPECT_EQ(d.Y_p, momentum_regressor(model, e, s.q, s.dq));
    EXPECT_EQ(d.Y_h, remainder_regressor(model, e, s.q, s.dq));
  }
}

TEST_P(ChainIdentities, CoriolisIsChristoffel) {
  std::mt19937_64 rng(test::seed() + 200u + static_cast<unsigned>(GetParam()));
  for (int c = 0; c < test::cases(20); ++c) {
    const ChainModel model(test::random_chain_spec(rng, GetParam()));
    ChainData d(model);
    const int n = model.num_joints();
    const State s = random_state(rng, n);
    const VectorXd x = test::uniform(rng, n, -1.0, 1.0), y = test::uniform(rng, n, -1.0, 1.0);
    // Symmetry C(q, x) y = C(q, y) x.
    const VectorXd Cxy = coriolis_matrix(model, d, s.q, x) * y;
    const VectorXd Cyx = coriolis_matrix(model, d, s.q, y) * x;
    EXPECT_LE(rel(Cxy, Cyx), 1e-12);
    // Ṁ = C + Cᵀ, Ṁ by central differences along q̇ (fourth-order, h = 1e-4).
    const double h = 1e-4;
    auto Mq = [&](double t) { return MatrixXd(crba(model, d, s.q + t * s.dq)); };
    const MatrixXd Mdot = (8.0 * (Mq(h) - Mq(-h)) - (Mq(2.0 * h) - Mq(-2.0 * h))) / (12.0 * h);
    const MatrixXd C = coriolis_matrix(model, d, s.q, s.dq);
    EXPECT_LE(rel(C + C.transpose(), Mdot), 1e-8);
    // Ṁ − 2C is skew-symmetric.
    const MatrixXd N = Mdot - 2.0 * C;
    EXPECT_LE(rel(N + N.transpose(), MatrixXd::Zero(n, n)), 1e-8);
  }
}

TEST_P(ChainIdentities, ForwardDynamicsInvertsInverseDynamics) {
  std::mt19937_64 rng(test::seed() + 300u + static_cast<unsigned>(GetParam()));
  for (int c = 0; c < test::cases(20); ++c) {
    const ChainModel model(test::random_chain_spec(rng, GetParam()));
    ChainData d(model);
    const State s = random_state(rng, model.num_joints());
    const VectorXd tau = rnea(model, d, s.q, s.dq, s.a);
    const VectorXd via_aba = aba(model, d, s.q, s.dq, tau);
    const VectorXd via_chol = forward_dynamics_cholesky(model, d, s.q, s.dq, tau);
    EXPECT_LE(rel(via_aba, s.a), 1e-9);
    EXPECT_LE(rel(via_chol, s.a), 1e-9);
    EXPECT_LE(rel(forward_dynamics(model, d, s.q, s.dq, tau), s.a), 1e-9);
    // Another algorithm's output as the input (data.tau, written by rnea).
    rnea(model, d, s.q, s.dq, s.a);
    EXPECT_LE(rel(forward_dynamics(model, d, s.q, s.dq, d.tau), s.a), 1e-9);
    rnea(model, d, s.q, s.dq, s.a);
    EXPECT_LE(rel(aba(model, d, s.q, s.dq, d.tau), s.a), 1e-9);
    // The factors reproduce M = L D Lᵀ (L unit lower triangular), D's reciprocal is stored.
    const MatrixXd L =
        d.L.triangularView<Eigen::StrictlyLower>().toDenseMatrix() + MatrixXd::Identity(d.n, d.n);
    EXPECT_LE(rel(L * d.ldl_d.asDiagonal() * L.transpose(), d.M), 1e-12);
    EXPECT_LE(rel(d.ldl_d.cwiseProduct(d.ldl_d_inv), VectorXd::Ones(d.n)), 1e-15);
  }
}

TEST_P(ChainIdentities, CompositeInertiasAreTheCongruenceSums) {
  // The CRBA's I^c_i (ten parameters, carried to the parent joint by joint) against the plain
  // 6×6 formula I^c_i = Σ_{k ≥ i} (ᵏX_i)ᵀ I_k ᵏX_i with ᵏX_i = X_k ⋯ X_{i+1} as motion matrices.
  std::mt19937_64 rng(test::seed() + 400u + static_cast<unsigned>(GetParam()));
  for (int c = 0; c < test::cases(20); ++c) {
    const ChainModel model(test::random_chain_spec(rng, GetParam()));
    ChainData d(model);
    const int n = model.num_joints();
    crba(model, d, random_state(rng, n).q);
    for (int i = 0; i < n; ++i) {
      spatial::Matrix6 want = spatial::Matrix6::Zero(), X = spatial::Matrix6::Identity();
      for (int k = i; k < n; ++k) {
        if (k > i) X = d.X[k].motion_matrix() * X;
        want += X.transpose() * spatial::inertia_matrix(model.body(k).inertia) * X;
      }
      EXPECT_LE(rel(spatial::inertia_matrix(d.Ic[i]), want), 1e-12) << "body " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, ChainIdentities, ::testing::Values(1, 2, 3, 7, 12));

TEST(Chain, GravityIsRneaAtRest) {
  std::mt19937_64 rng(test::seed());
  const ChainModel model(test::random_chain_spec(rng, 6));
  ChainData d(model);
  const int n = model.num_joints();
  const VectorXd q = test::uniform(rng, n, -2.0, 2.0), zero = VectorXd::Zero(n);
  EXPECT_LE(rel(gravity(model, d, q), rnea(model, d, q, zero, zero)), 1e-14);
}

TEST(Chain, ForwardKinematicsComposesTheJointTransforms) {
  // A planar arm of two revolute joints about z, links of 1 m along x: the tip frame's origin.
  ChainSpec spec;
  spec.name = "planar";
  for (int i = 0; i < 2; ++i) {
    ChainJoint j;
    j.name = "j" + std::to_string(i);
    j.origin.r = i == 0 ? spatial::Vector3::Zero() : spatial::Vector3(1.0, 0.0, 0.0);
    spec.joints.push_back(j);
    ChainBody b;
    b.link = "l" + std::to_string(i);
    b.inertia =
        spatial::inertia_parameters(1.0, {0.5, 0.0, 0.0}, spatial::Matrix3::Identity() * 0.01);
    spec.bodies.push_back(b);
  }
  const ChainModel model(spec);
  ChainData d(model);
  const VectorXd q = Eigen::Vector2d(0.3, 0.4);
  const auto& X0 = forward_kinematics(model, d, q);
  // Body 1's origin in base coordinates, and its x axis at angle q1 + q2.
  EXPECT_NEAR(X0[1].r.x(), std::cos(0.3), 1e-15);
  EXPECT_NEAR(X0[1].r.y(), std::sin(0.3), 1e-15);
  EXPECT_NEAR(X0[1].E(0, 0), std::cos(0.7), 1e-15);
  EXPECT_NEAR(X0[1].E(0, 1), std::sin(0.7), 1e-15);  // E = Rᵀ: row 0 = x axis in the base
}

TEST(Chain, RejectsInvalidSpecs) {
  std::mt19937_64 rng(test::seed());
  auto expect_throw = [](ChainSpec spec, const std::string& needle) {
    try {
      ChainModel m(std::move(spec));
      ADD_FAILURE() << "expected an exception containing '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  ChainSpec s = test::random_chain_spec(rng, 3);
  expect_throw(ChainSpec{}, "no moving joint");
  ChainSpec a = s;
  a.joints[1].axis = spatial::Vector3(0.0, 0.0, 0.0);
  expect_throw(a, "joint2");
  ChainSpec b = s;
  b.bodies[2].inertia[0] = -1.0;
  expect_throw(b, "link3");
  ChainSpec c = s;
  c.bodies.pop_back();
  expect_throw(c, "one body per joint");
  ChainSpec e = s;
  e.joints[0].armature = -0.1;
  expect_throw(e, "armature");
  ChainSpec f = s;
  f.joints[2].name = "joint1";
  expect_throw(f, "twice");
}

}  // namespace
}  // namespace cadapt
