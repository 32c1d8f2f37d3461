// The adaptation laws of `controller.adaptation` (docs/theory.md §6.8) against oracles: the
// least-squares law without its tracking term and without forgetting is the batch regularized
// least-squares fit of the same W, y; its gain P is the inverse of the information-form
// recursion; P stays symmetric positive definite over long closed-loop runs; the memory is the
// exact discretization of its filter; the fixed-size (2-DOF) and run-time-size instantiations
// agree; the closed loop learns.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "cadapt/config/factory.hpp"
#include "cadapt/control/controller.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "test_support.hpp"

namespace cadapt {
namespace {

CompositeOptions options(AdaptationLaw law) {
  CompositeOptions o;
  o.adaptation = law;
  o.torque_limits = Eigen::Vector2d(1e6, 1e6);  // no saturation in these checks
  o.theta0 = Eigen::Vector4d(0.7, 0.1, 0.05, 2.0);
  o.fc0 = Eigen::Vector2d(5.0, 1.0);
  o.fv0 = Eigen::Vector2d(2.0, 0.1);
  return o;
}

// A smooth excitation of the controller (no plant: its inputs are given): the states follow
// sums of sines, so the swapping filter's W, y are those of a plausible motion.
struct Input {
  Vec q, dq;
  TrajectoryPoint ref{2};
};
Input input_at(double t, const Vec& phase) {
  Input in;
  in.q = Vec::Zero(2);
  in.dq = Vec::Zero(2);
  for (int i = 0; i < 2; ++i) {
    const double w = 1.3 + 0.7 * i;
    in.q[i] = 0.8 * std::sin(w * t + phase[i]) + 0.3 * std::sin(3.1 * w * t);
    in.dq[i] = 0.8 * w * std::cos(w * t + phase[i]) + 0.93 * w * std::cos(3.1 * w * t);
    in.ref.q[i] = in.q[i] + 0.01 * std::sin(5.0 * t);
    in.ref.dq[i] = in.dq[i] + 0.05 * std::cos(5.0 * t);
    in.ref.ddq[i] = -w * w * in.q[i];
  }
  return in;
}

double rel_diff(const Mat& a, const Mat& b) { return (a - b).norm() / std::max(1e-300, b.norm()); }

// Without the tracking term (a dead zone wider than any s) and without forgetting, the
// least-squares estimate after K periods is the minimizer of
//   (θ − θ0)ᵀ P0⁻¹ (θ − θ0) + T Σ_k ‖W_k θ − ỹ_k‖²_{cκ},  ỹ = y − W_C θ_C − W_v θ_v,
// i.e. θ_K = R_K⁻¹ (P0⁻¹ θ0 + T Σ W_kᵀ cκ ỹ_k), R_K = P0⁻¹ + T Σ W_kᵀ cκ W_k, and P_K = R_K⁻¹,
// with c the law's prediction weight. With `moving_friction` the friction estimates change
// (their composite terms W_Cᵀκe, W_vᵀκe, the tracking terms being off): every ỹ_k is then the
// one of the friction estimates of the last update, θ_C, θ_v of period K−1, not those of its
// own period (the cross terms C_C, C_v of docs/theory.md §6.8).
void expect_batch_least_squares(bool dynamic, bool moving_friction) {
  auto arm = std::make_shared<TwoLinkArm>();
  const CompositeGains g = paper_gains();
  CompositeOptions o = options(AdaptationLaw::kLeastSquares);
  o.estimate_friction = moving_friction;  // else θ_C, θ_v constant
  o.composite_friction_terms = moving_friction;
  o.dead_zone = 1e12;  // s_Δ = 0: no tracking term
  o.ls_forgetting = 0.0;
  o.ls_initial_gain = 50.0;
  o.ls_prediction_weight = 3.0;
  CompositeAdaptiveController c(arm, g, o);
  if (dynamic) c.use_dynamic_sizes();
  const double T = o.sample_time;
  const Mat kappa = o.ls_prediction_weight * g.kappa;
  const Mat P0 = o.ls_initial_gain * g.Gamma1, R0 = P0.inverse();
  Mat R = R0;
  Vec b = R0 * o.theta0;
  // Σ T W_kᵀ cκ y_k, Σ T W_kᵀ cκ diag(W_C,k), likewise W_v: ỹ with any friction values.
  Vec by = Vec::Zero(4);
  Mat BC = Mat::Zero(4, 2), Bv = Mat::Zero(4, 2);
  Vec b_frozen = b;  // the same sums with the friction of each period (no cross terms)
  Vec tau(2), fc_used, fv_used;
  const Vec phase = Eigen::Vector2d(0.3, 1.1);
  c.reset(0.0, Vec::Zero(2), Vec::Zero(2));
  for (int k = 0; k < 20000; ++k) {
    const double t = k * T;
    const Input in = input_at(t, phase);
    fc_used = c.diagnostics().fc;
    fv_used = c.diagnostics().fv;
    c.update(t, in.q, in.dq, in.ref, tau);
    const Mat& W = c.filter().W();
    const Vec& W_C = c.filter().W_C();
    const Vec& W_v = c.filter().W_v();
    R += T * W.transpose() * kappa * W;
    by += T * W.transpose() * kappa * c.filter().y();
    BC += T * W.transpose() * kappa * W_C.asDiagonal();
    Bv += T * W.transpose() * kappa * W_v.asDiagonal();
    b_frozen += T * W.transpose() * kappa *
                (c.filter().y() - W_C.cwiseProduct(fc_used) - W_v.cwiseProduct(fv_used));
  }
  b += by - BC * fc_used - Bv * fv_used;
  const Vec theta_batch = R.ldlt().solve(b);
  EXPECT_LT(rel_diff(c.diagnostics().theta, theta_batch), 1e-9)
      << c.diagnostics().theta.transpose() << "\n"
      << theta_batch.transpose();
  EXPECT_LT(rel_diff(c.gain(), R.inverse()), 1e-9);
  EXPECT_EQ(c.gain_updates_refused(), 0);
  // The data determine θ here: the estimate moved far from θ0.
  EXPECT_GT((theta_batch - o.theta0).norm(), 0.1 * o.theta0.norm());
  if (moving_friction) {
    // The friction estimates moved, and the fit with each period's own friction differs.
    EXPECT_GT((fc_used - o.fc0).norm(), 0.05 * o.fc0.norm());
    EXPECT_GT(rel_diff(R.ldlt().solve(b_frozen), theta_batch), 1e-4);
  }
}

TEST(LeastSquaresLaw, WithoutTrackingTermAndForgettingIsTheBatchFit) {
  expect_batch_least_squares(false, false);
}
TEST(LeastSquaresLaw, WithoutTrackingTermAndForgettingIsTheBatchFitRunTimeSizes) {
  expect_batch_least_squares(true, false);
}
TEST(LeastSquaresLaw, MovingFrictionEstimatesTheBatchFitWithTheLatestOnes) {
  expect_batch_least_squares(false, true);
}
TEST(LeastSquaresLaw, MovingFrictionEstimatesTheBatchFitWithTheLatestOnesRunTimeSizes) {
  expect_batch_least_squares(true, true);
}

// With forgetting, P_k is the inverse of R_{k+1} = e^{−λ_k T} R_k + T W_kᵀ κ W_k, λ_k =
// λ0 max(0, 1 − tr(Γ1⁻¹ P_k)/(p k0)), computed here from the controller's own P_k; and the
// forgetting stops at the bound.
TEST(LeastSquaresLaw, GainIsTheInverseOfTheInformationFormWithBoundedForgetting) {
  auto arm = std::make_shared<TwoLinkArm>();
  const CompositeGains g = paper_gains();
  CompositeOptions o = options(AdaptationLaw::kLeastSquares);
  o.ls_forgetting = 2.0;
  o.ls_gain_bound = 30.0;
  o.ls_initial_gain = 10.0;
  CompositeAdaptiveController c(arm, g, o);
  const double T = o.sample_time;
  const Mat Ginv = g.Gamma1.inverse();
  Mat R = (o.ls_initial_gain * g.Gamma1).inverse();
  Vec tau(2);
  const Vec phase = Eigen::Vector2d(0.9, 0.2);
  c.reset(0.0, Vec::Zero(2), Vec::Zero(2));
  double worst = 0.0, largest_mean_gain = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const double t = k * T;
    // Excitation for 10 s, then none (q, dq at rest): the gain winds up to the bound.
    const Input in = t < 10.0 ? input_at(t, phase) : input_at(10.0, phase);
    Input held = in;
    if (t >= 10.0) held.dq.setZero(), held.ref.dq.setZero(), held.ref.ddq.setZero();
    const double mean_gain = (Ginv * c.gain()).trace() / 4.0;
    largest_mean_gain = std::max(largest_mean_gain, mean_gain);
    const double lambda = o.ls_forgetting * std::max(0.0, 1.0 - mean_gain / o.ls_gain_bound);
    c.update(t, held.q, held.dq, held.ref, tau);
    const Mat& W = c.filter().W();
    R = std::exp(-lambda * T) * R + T * W.transpose() * (o.ls_prediction_weight * g.kappa) * W;
    if (k % 1000 == 999) worst = std::max(worst, rel_diff(c.gain(), R.inverse()));
  }
  EXPECT_LT(worst, 1e-8);
  // Forgetting stops at tr(Γ1⁻¹ P)/p = k0 (one period's growth e^{λT} past it at most).
  EXPECT_GT(largest_mean_gain, 0.9 * o.ls_gain_bound);
  EXPECT_LT(largest_mean_gain, o.ls_gain_bound * std::exp(o.ls_forgetting * T) * 1.0001);
  EXPECT_EQ(c.gain_updates_refused(), 0);
}

void expect_spd(const Mat& P) {
  EXPECT_EQ((P - P.transpose()).cwiseAbs().maxCoeff(), 0.0);  // mirrored: exactly symmetric
  Eigen::SelfAdjointEigenSolver<Mat> es(P);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

// Closed loop, quantized encoders and the filtered velocity: P stays symmetric positive definite
// and no update is refused, on the twin (60 s) and on the Panda (48 parameters, 10 s).
TEST(LeastSquaresLaw, GainStaysSymmetricPositiveDefiniteInLongRuns) {
  for (const auto& sets :
       {std::vector<std::string>{"controller.adaptation=least_squares"},
        std::vector<std::string>{"controller.adaptation=least_squares", "robot.model=urdf",
                                 "robot.urdf=" CADAPT_SOURCE_DIR "/models/panda.urdf",
                                 "robot.tip_link=panda_link7", "plant.friction.model=sigmoid",
                                 "simulation.duration=10"}}) {
    Scenario sc = build_scenario(parse_config("", sets));
    const Metrics m = simulate(sc);
    EXPECT_EQ(m.status, "completed") << sets.size();
    const auto& c = dynamic_cast<const CompositeAdaptiveController&>(*sc.controller);
    expect_spd(c.gain());
    EXPECT_EQ(c.gain_updates_refused(), 0);
  }
}

// The memory after K periods of a constant W, y: M_K = (1 − a^K) Wᵀ κ W, a = e^{−σT} (the exact
// solution of Ṁ = σ(Wᵀ κ W − M) sampled), likewise m_y = (1 − a^K) Wᵀ κ y.
TEST(MemoryLaw, MemoryIsTheExactDiscretizationOfItsFilter) {
  auto arm = std::make_shared<TwoLinkArm>();
  const CompositeGains g = paper_gains();
  CompositeOptions o = options(AdaptationLaw::kMemory);
  o.memory_forgetting = 0.5;
  CompositeAdaptiveController c(arm, g, o);
  // At rest at a fixed configuration with zero torque history the filter is constant after its
  // transient: run 5 s to settle W, then compare the memory's increments with the formula.
  const Vec q = Eigen::Vector2d(0.4, -0.7), z = Vec::Zero(2);
  TrajectoryPoint ref(2);
  ref.q = q;
  Vec tau(2);
  c.reset(0.0, q, z);
  for (int k = 0; k < 5000; ++k) c.update(k * 1e-3, q, z, ref, tau);
  const Mat M0 = c.memory();
  const Mat& W = c.filter().W();
  const Mat B = W.transpose() * g.kappa * W;
  const double a = std::exp(-o.memory_forgetting * o.sample_time);
  const int K = 2000;
  for (int k = 0; k < K; ++k) c.update((5000 + k) * 1e-3, q, z, ref, tau);
  EXPECT_LT((c.filter().W() - W).norm(), 1e-9 * W.norm());  // W is constant here
  const Mat expected = std::pow(a, K) * M0 + (1.0 - std::pow(a, K)) * B;
  EXPECT_LT(rel_diff(c.memory(), expected), 1e-9);
}

// The fixed-size (2 joints, 4 parameters) and the run-time-size instantiations of both laws
// compute the same estimates (Eigen's kernels may order sums differently: to rounding).
TEST(AdaptationLaws, FixedAndRunTimeSizesAgree) {
  for (const AdaptationLaw law : {AdaptationLaw::kLeastSquares, AdaptationLaw::kMemory}) {
    auto arm = std::make_shared<TwoLinkArm>();
    CompositeOptions o = options(law);
    o.ls_forgetting = 0.5;
    o.memory_weight = 5.0;
    CompositeAdaptiveController fixed(arm, paper_gains(), o), dyn(arm, paper_gains(), o);
    dyn.use_dynamic_sizes();
    Vec t1(2), t2(2);
    const Vec phase = Eigen::Vector2d(0.1, 0.5);
    fixed.reset(0.0, Vec::Zero(2), Vec::Zero(2));
    dyn.reset(0.0, Vec::Zero(2), Vec::Zero(2));
    for (int k = 0; k < 10000; ++k) {
      const Input in = input_at(k * 1e-3, phase);
      fixed.update(k * 1e-3, in.q, in.dq, in.ref, t1);
      dyn.update(k * 1e-3, in.q, in.dq, in.ref, t2);
    }
    EXPECT_LT(rel_diff(dyn.diagnostics().theta, fixed.diagnostics().theta), 1e-10);
    EXPECT_LT(rel_diff(dyn.diagnostics().fc, fixed.diagnostics().fc), 1e-10);
    EXPECT_LT(rel_diff(t2, t1), 1e-10);
  }
}

// Both laws refuse what they cannot run, naming the key.
TEST(AdaptationLaws, RejectBadOptionsNamingThem) {
  auto arm = std::make_shared<TwoLinkArm>();
  const auto expect_throw = [&](CompositeOptions o, const std::string& key) {
    try {
      CompositeAdaptiveController c(arm, paper_gains(), o);
      ADD_FAILURE() << "accepted: " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  CompositeOptions o = options(AdaptationLaw::kLeastSquares);
  o.ls_initial_gain = 0.0;
  expect_throw(o, "controller.least_squares.initial_gain");
  o = options(AdaptationLaw::kLeastSquares);
  o.ls_gain_bound = std::nan("");
  expect_throw(o, "controller.least_squares.gain_bound");
  o = options(AdaptationLaw::kLeastSquares);
  o.ls_prediction_weight = -3.0;
  expect_throw(o, "controller.least_squares.prediction_weight");
  o = options(AdaptationLaw::kLeastSquares);
  o.ls_forgetting = -1.0;
  expect_throw(o, "controller.least_squares.forgetting");
  o = options(AdaptationLaw::kMemory);
  o.memory_forgetting = 0.0;
  expect_throw(o, "controller.memory.forgetting");
  o = options(AdaptationLaw::kMemory);
  o.memory_weight = -1.0;
  expect_throw(o, "controller.memory.weight");
  o = options(AdaptationLaw::kMemory);
  o.update = UpdateMethod::kEuler;
  expect_throw(o, "controller.update");
  o = options(AdaptationLaw::kLeastSquares);
  o.use_prediction_error = false;
  expect_throw(o, "controller.adaptation");
}

// The closed loop on the twin (60 s, the paper's scenario): both laws complete and learn θ; the
// least-squares law enters the 5 % band, and the measured learning times are consistent.
TEST(AdaptationLaws, TheTwinLearnsWithEveryLaw) {
  for (const char* law : {"least_squares", "memory"}) {
    const Metrics m = simulate(parse_config("", {std::string("controller.adaptation=") + law}));
    ASSERT_EQ(m.status, "completed") << law;
    const double rel =
        m.theta_error_norm_final / Eigen::Map<const Vec>(m.theta_true.data(), 4).norm();
    std::printf("%s: |theta~|/|theta*| = %.2f %%, below 10 %% from %.2f s, 5 %% from %.2f s\n", law,
                100 * rel, m.theta_learn_time_10, m.theta_learn_time_5);
    EXPECT_LT(rel, 0.05) << law;
    EXPECT_TRUE(std::isfinite(m.theta_learn_time_10)) << law;
    EXPECT_TRUE(std::isfinite(m.theta_learn_time_5)) << law;
    EXPECT_LE(m.theta_learn_time_10, m.theta_learn_time_5) << law;
    EXPECT_LT(m.rms_error_tail[0], 2e-3) << law;
  }
}

}  // namespace
}  // namespace cadapt
