// Exciting trajectories: the multisine form reproduces (51), the condition number and the log
// determinant against an SVD of the explicitly stacked matrix, the nominal torque against the
// regressor times the truth's parameters, and excite() improving either criterion within every
// limit, the torque limit included.

#include "cadapt/ident/excite.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"

namespace cadapt {
namespace {

std::shared_ptr<const RobotModel> twin() { return make_robot(Config{}).controller; }

TEST(Excite, TheMultisineFormWithTheDefaultHarmonicsIsThePapersTrajectory) {
  const SmoothMultisineParameters paper = paper_trajectory_parameters();
  const SmoothMultisineTrajectory a(paper), b(as_multisine(paper));
  TrajectoryPoint x(2), y(2);
  for (double t = 0.0; t < 30.0; t += 0.137) {
    a.evaluate(t, x);
    b.evaluate(t, y);
    EXPECT_NEAR((x.q - y.q).cwiseAbs().maxCoeff(), 0.0, 1e-12) << t;
    EXPECT_NEAR((x.dq - y.dq).cwiseAbs().maxCoeff(), 0.0, 1e-11) << t;
    EXPECT_NEAR((x.ddq - y.ddq).cwiseAbs().maxCoeff(), 0.0, 1e-10) << t;
  }
}

TEST(Excite, ConditionNumberIsThatOfTheColumnScaledStack) {
  ExciteOptions o;
  o.duration = 10.0;
  o.sample_time = 0.05;
  const auto model = twin();
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  const long K = 201;
  Mat A(2 * K, 8);
  auto data = model->make_data();
  TrajectoryPoint x(2);
  Mat Y(2, 4);
  for (long k = 0; k < K; ++k) {
    traj.evaluate(0.05 * static_cast<double>(k), x);
    model->regressor(*data, x.q, x.dq, x.dq, x.ddq, Y);
    A.block(2 * k, 0, 2, 8).setZero();
    A.block(2 * k, 0, 2, 4) = Y;
    for (int i = 0; i < 2; ++i) {
      A(2 * k + i, 4 + i) = std::tanh(100.0 * x.dq[i]);
      A(2 * k + i, 6 + i) = x.dq[i];
    }
  }
  for (int j = 0; j < 8; ++j) A.col(j) /= A.col(j).norm();
  const Eigen::JacobiSVD<Mat> svd(A);
  const Vec s = svd.singularValues();
  const double expected = s[0] / s[7];
  EXPECT_NEAR(excitation_condition_number(*model, traj, o), expected, 1e-8 * expected);
}

// log det of the information matrix per sample, (1/P) log det(AᵀA / K), from the singular values
// of the explicitly stacked, unscaled matrix A (2K × 8).
TEST(Excite, LogDetIsThatOfTheInformationMatrixPerSample) {
  ExciteOptions o;
  o.duration = 10.0;
  o.sample_time = 0.05;
  const auto model = twin();
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  const long K = 201;
  Mat A = Mat::Zero(2 * K, 8);
  auto data = model->make_data();
  TrajectoryPoint x(2);
  Mat Y(2, 4);
  for (long k = 0; k < K; ++k) {
    traj.evaluate(0.05 * static_cast<double>(k), x);
    model->regressor(*data, x.q, x.dq, x.dq, x.ddq, Y);
    A.block(2 * k, 0, 2, 4) = Y;
    for (int i = 0; i < 2; ++i) {
      A(2 * k + i, 4 + i) = std::tanh(100.0 * x.dq[i]);
      A(2 * k + i, 6 + i) = x.dq[i];
    }
  }
  const Vec s = Eigen::JacobiSVD<Mat>(A).singularValues();
  const double expected = 2.0 * s.array().log().sum() / 8.0 - std::log(static_cast<double>(K));
  const ExcitationScores e = excitation_scores(*model, traj, o);
  EXPECT_NEAR(e.logdet, expected, 1e-9 * (1.0 + std::abs(expected)));
  EXPECT_EQ(e.condition, excitation_condition_number(*model, traj, o));
  // Scaling a column (a parameter's unit) shifts it by a constant: twice the viscous column of
  // joint 1 adds log(4)/8 (checked on the explicit matrix, the invariance the criterion relies on).
  A.col(6) *= 2.0;
  const Vec s2 = Eigen::JacobiSVD<Mat>(A).singularValues();
  EXPECT_NEAR(2.0 * s2.array().log().sum() / 8.0 - std::log(static_cast<double>(K)),
              expected + std::log(4.0) / 8.0, 1e-9);
}

// The twin's nominal dynamics: θ* and the friction truth's equivalent coefficients.
NominalDynamics twin_nominal() {
  const Robot r = make_robot(Config{});
  return {r.truth, Vec::Constant(2, 0.3), Vec::Constant(2, 0.05)};
}

// Halfway between the peak torques of `p` without its harmonics and with them: a limit the
// amplitudes must be scaled down for, and one the offset and the smooth start alone keep.
Vec binding_torque_limit(const SmoothMultisineParameters& p, const ExciteOptions& o) {
  SmoothMultisineParameters still = as_multisine(p);
  still.harmonic_amplitude.setZero();
  const Vec full =
      excitation_torque_peaks(o.nominal, SmoothMultisineTrajectory(as_multisine(p)), o);
  const Vec rest = excitation_torque_peaks(o.nominal, SmoothMultisineTrajectory(still), o);
  return 0.5 * (full + rest);
}

// |Y(q, q̇, q̇, q̈) θ* + fc tanh(k q̇) + fv q̇| per joint at every sample: the torque through the
// regressor (an independent formulation of M q̈ + C q̇ + g).
Mat regressor_torques(const NominalDynamics& nd, const Trajectory& t, const ExciteOptions& o) {
  const int n = t.num_joints();
  auto data = nd.model->make_data();
  TrajectoryPoint x(n);
  Mat Y(n, nd.model->num_parameters());
  const long K = excite_sample_count(o);
  Mat tau(n, K);
  for (long k = 0; k < K; ++k) {
    t.evaluate(static_cast<double>(k) * o.sample_time, x);
    nd.model->regressor(*data, x.q, x.dq, x.dq, x.ddq, Y);
    tau.col(k) = Y * nd.model->parameters();
    for (int i = 0; i < n; ++i) {
      tau(i, k) += nd.fc[i] * std::tanh(o.tanh_slope * x.dq[i]) + nd.fv[i] * x.dq[i];
    }
  }
  return tau.cwiseAbs();
}

TEST(Excite, TorquePeaksAreTheRegressorsTorque) {
  ExciteOptions o;
  o.duration = 10.0;
  o.sample_time = 0.01;
  o.nominal = twin_nominal();
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  const Vec expected = regressor_torques(o.nominal, traj, o).rowwise().maxCoeff();
  const Vec peaks = excitation_torque_peaks(o.nominal, traj, o);
  EXPECT_LT((peaks - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.maxCoeff())
      << peaks.transpose() << " vs " << expected.transpose();
}

// nominal_torque (the torque panel of excite's figures, motion.csv's tau columns) is the
// regressor's torque plus the friction at each point.
TEST(Excite, NominalTorqueIsTheRegressorsTorque) {
  ExciteOptions o;
  o.duration = 2.0;
  o.sample_time = 0.1;
  o.nominal = twin_nominal();
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  const Mat expected = regressor_torques(o.nominal, traj, o);  // |τ| at the samples
  TrajectoryPoint x(traj.num_joints());
  for (long k = 0; k < excite_sample_count(o); ++k) {
    traj.evaluate(static_cast<double>(k) * o.sample_time, x);
    const Vec tau = nominal_torque(o.nominal, x, o.tanh_slope);
    EXPECT_LT((tau.cwiseAbs() - expected.col(k)).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + expected.col(k).maxCoeff()))
        << k;
  }
}

// The same on the Panda: the chain's M, C, g against its base-parameter regressor.
TEST(Excite, PandaTorquePeaksAreTheRegressorsTorque) {
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml", {});
  const Robot panda = make_robot(cfg);
  ExciteOptions o;
  o.duration = 2.0;
  o.sample_time = 0.01;
  o.nominal = {panda.truth, Vec::Constant(7, 0.5), Vec::Constant(7, 0.1)};
  const SmoothMultisineTrajectory traj(
      as_multisine(trajectory_parameters(cfg.trajectory, cfg.plant.initial_q)));
  const Vec expected = regressor_torques(o.nominal, traj, o).rowwise().maxCoeff();
  const Vec peaks = excitation_torque_peaks(o.nominal, traj, o);
  EXPECT_LT((peaks - expected).cwiseAbs().maxCoeff(), 1e-8 * expected.maxCoeff())
      << peaks.transpose() << " vs " << expected.transpose();
}

// The slowest damping rate, against the generalized eigenproblem K_D v = μ M(q) v solved
// directly at every sample; the damping limit's scale is its bisection boundary.
TEST(Excite, DampingRateIsTheSlowestGeneralizedEigenvalue) {
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml", {});
  const Robot panda = make_robot(cfg);
  ExciteOptions o;
  o.duration = 6.0;
  o.sample_time = 0.02;
  o.nominal = {panda.truth, Vec::Zero(7), Vec::Zero(7)};
  const Mat& K = cfg.controller.gains.K_D;
  SmoothMultisineParameters p =
      as_multisine(trajectory_parameters(cfg.trajectory, cfg.plant.initial_q));
  p.harmonic_amplitude.row(1) *= 3.0;  // joint 2 away from home: joints 1 and 3 no longer coaxial
  auto slowest = [&](double f) {
    SmoothMultisineParameters q = p;
    q.harmonic_amplitude *= f;
    const SmoothMultisineTrajectory t(q);
    auto data = panda.truth->make_data();
    TrajectoryPoint x(7);
    Mat M(7, 7);
    double r = std::numeric_limits<double>::infinity();
    for (long k = 0; k < excite_sample_count(o); ++k) {
      t.evaluate(static_cast<double>(k) * o.sample_time, x);
      panda.truth->mass_matrix(*data, x.q, M);
      const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> g(K, M, Eigen::EigenvaluesOnly);
      r = std::min(r, g.eigenvalues().minCoeff());
    }
    return r;
  };
  const double full = slowest(1.0);
  EXPECT_NEAR(excitation_damping_rate(o.nominal, K, SmoothMultisineTrajectory(p), o), full,
              1e-9 * full);
  ExcitationLimits l;
  l.damping = K;
  l.min_damping_rate = 0.5 * (full + slowest(0.0));
  ASSERT_GT(l.min_damping_rate, full) << "the limit must bind";
  const double s = largest_dynamics_scale(p, l, o);
  ASSERT_GT(s, 0.0);
  ASSERT_LT(s, 1.0);
  EXPECT_GE(slowest(s), l.min_damping_rate * (1.0 - 1e-12));
  EXPECT_LT(slowest(s + std::ldexp(1.0, -8)), l.min_damping_rate);
}

// The torque scale keeps the limit at every sample and is the bisection's boundary: 2^-8 more
// crosses it (checked through the regressor).
TEST(Excite, TorqueScaleKeepsTheLimitAtTheBoundary) {
  ExciteOptions o;
  o.duration = 10.0;
  o.sample_time = 0.01;
  o.nominal = twin_nominal();
  const SmoothMultisineParameters p = as_multisine(paper_trajectory_parameters());
  const Vec full = excitation_torque_peaks(o.nominal, SmoothMultisineTrajectory(p), o);
  const Vec limit = binding_torque_limit(p, o);
  const double s = largest_torque_scale(p, limit, o);
  ASSERT_GT(s, 0.0);
  ASSERT_LT(s, 1.0);
  auto peaks_at = [&](double f) {
    SmoothMultisineParameters q = p;
    q.harmonic_amplitude *= f;
    return Vec(regressor_torques(o.nominal, SmoothMultisineTrajectory(q), o).rowwise().maxCoeff());
  };
  EXPECT_TRUE((peaks_at(s).array() <= limit.array() * (1.0 + 1e-12)).all());
  EXPECT_FALSE((peaks_at(s + std::ldexp(1.0, -8)).array() <= limit.array()).all());
  EXPECT_EQ(largest_torque_scale(p, 2.0 * full, o), 1.0);
  // A limit below what the offset and the smooth start alone need: the joint named.
  try {
    largest_torque_scale(p, Vec::Constant(2, 1e-3), o);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("torque limit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("joint "), std::string::npos) << e.what();
  }
}

// Samples every 20 ms over `duration` [s], a budget of `evaluations`.
ExciteOptions optimizing(double duration, int evaluations) {
  ExciteOptions o;
  o.duration = duration;
  o.sample_time = 0.02;
  o.max_evaluations = evaluations;
  return o;
}

// Limits the paper's trajectory keeps: its own acceleration bound, wide positions and speeds.
ExcitationLimits roomy_limits(const SmoothMultisineParameters& start) {
  ExcitationLimits l;
  l.q_min = Vec::Constant(2, -3.0);
  l.q_max = Vec::Constant(2, 3.0);
  l.dq_max = Vec::Constant(2, 10.0);
  // As violent as the paper's may be, no more (its bound in the multisine form, Σ_h |A_ih| h²,
  // is what excite() checks: above the sharper bound of (51) itself).
  l.ddq_max = trajectory_bounds(as_multisine(start)).ddq_max;
  return l;
}

TEST(Excite, LowersTheConditionNumberWithinEveryLimit) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const ExciteOptions o = optimizing(20.0, 400);
  const auto model = twin();
  const SmoothMultisineParameters start = paper_trajectory_parameters();
  const ExcitationLimits l = roomy_limits(start);
  const ExciteResult r = excite(*model, start, l, o);
  EXPECT_TRUE(r.initial_within_limits);
  EXPECT_LT(r.condition_optimized, 0.9 * r.condition_initial)
      << r.condition_initial << " -> " << r.condition_optimized << " (" << r.stop_reason << ")";
  // The bounds over all t keep the limits, and so do the extremes at the samples.
  EXPECT_TRUE(within(trajectory_bounds(r.optimized), l));
  EXPECT_TRUE(within(r.extremes_optimized, l));
  // The extremes reported are the optimized trajectory's.
  const TrajectoryExtremes e = trajectory_extremes(SmoothMultisineTrajectory(r.optimized), o);
  EXPECT_EQ(e.ddq_max, r.extremes_optimized.ddq_max);
  EXPECT_NEAR(excitation_condition_number(*model, SmoothMultisineTrajectory(r.optimized), o),
              r.condition_optimized, 1e-12 * r.condition_optimized);
  // b, d and ω are kept.
  EXPECT_EQ(r.optimized.b, start.b);
  EXPECT_EQ(r.optimized.omega, start.omega);
}

// A torque limit that binds: every sample of the result within it (through the regressor), the
// peaks reported are the result's, and the criterion still improves.
TEST(Excite, KeepsTheTorqueLimitAtEverySample) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  ExciteOptions o = optimizing(20.0, 200);
  o.nominal = twin_nominal();
  const auto model = twin();
  const SmoothMultisineParameters start = paper_trajectory_parameters();
  ExcitationLimits l = roomy_limits(start);
  l.tau_max = binding_torque_limit(start, o);
  for (ExciteCriterion c : {ExciteCriterion::kCondition, ExciteCriterion::kLogDet}) {
    o.criterion = c;
    const ExciteResult r = excite(*model, start, l, o);
    EXPECT_FALSE(r.initial_within_limits);
    EXPECT_EQ(r.criterion, c);
    const SmoothMultisineTrajectory best(r.optimized);
    const Mat tau = regressor_torques(o.nominal, best, o);
    for (Eigen::Index i = 0; i < 2; ++i) {
      EXPECT_LE(tau.row(i).maxCoeff(), l.tau_max[i] * (1.0 + 1e-9)) << "joint " << i + 1;
      EXPECT_NEAR(r.torque_peaks_optimized[i], tau.row(i).maxCoeff(), 1e-9 * l.tau_max[i]);
    }
    EXPECT_TRUE(within(r.bounds_optimized, l));
    const ExcitationScores e = excitation_scores(*model, best, o);
    EXPECT_EQ(e.logdet, r.logdet_optimized);
    EXPECT_EQ(e.condition, r.condition_optimized);
    // The start scaled into the limits is where the search begins: the result is no worse.
    SmoothMultisineParameters scaled = as_multisine(start);
    scaled.harmonic_amplitude =
        largest_amplitude_scales(scaled, l).asDiagonal() * scaled.harmonic_amplitude;
    scaled.harmonic_amplitude *= largest_torque_scale(scaled, l.tau_max, o);
    const ExcitationScores s0 = excitation_scores(*model, SmoothMultisineTrajectory(scaled), o);
    if (c == ExciteCriterion::kLogDet) {
      EXPECT_GT(r.logdet_optimized, s0.logdet) << r.stop_reason;
    } else {
      EXPECT_LT(r.condition_optimized, s0.condition) << r.stop_reason;
    }
  }
}

TEST(Excite, AStartBeyondTheLimitsIsScaledIntoThem) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const ExciteOptions o = optimizing(10.0, 50);
  const SmoothMultisineParameters start = paper_trajectory_parameters();
  ExcitationLimits l = roomy_limits(start);
  l.ddq_max *= 0.5;
  const ExciteResult r = excite(*twin(), start, l, o);
  EXPECT_FALSE(r.initial_within_limits);
  EXPECT_FALSE(within(r.bounds_initial, l));
  EXPECT_TRUE(within(r.bounds_optimized, l));
}

// The scale is the largest that keeps the bounds: 1e-6 more crosses a limit of that joint.
TEST(Excite, AmplitudeScalesAreTheLargestWithinTheBounds) {
  SmoothMultisineParameters p = as_multisine(paper_trajectory_parameters());
  p.harmonic_amplitude.col(2) *= 3.0;
  ExcitationLimits l = roomy_limits(p);
  l.q_max = Vec::Constant(2, 1.6);      // joint 1: b = π/3, room 0.55 rad above
  l.dq_max = Vec::Constant(2, 2.0);     // joint 2 (ω = 1) reaches 5·3·π/16 ≈ 2.9 in ψ' alone
  l.ddq_max = Vec::Constant(2, 100.0);  // not binding
  const Vec s = largest_amplitude_scales(p, l);
  for (Eigen::Index i = 0; i < 2; ++i) {
    ASSERT_GT(s[i], 0.0);
    ASSERT_LT(s[i], 1.0) << "joint " << i + 1 << " should be limited";
    auto scaled = [&](double f) {
      SmoothMultisineParameters q = p;
      q.harmonic_amplitude.row(i) *= f * s[i];
      const TrajectoryBounds b = trajectory_bounds(q);
      return b.q_max[i] <= l.q_max[i] && b.q_min[i] >= l.q_min[i] && b.dq_max[i] <= l.dq_max[i] &&
             b.ddq_max[i] <= l.ddq_max[i];
    };
    EXPECT_TRUE(scaled(1.0)) << "joint " << i + 1;
    EXPECT_FALSE(scaled(1.0 + 1e-6)) << "joint " << i + 1;
  }
  // An offset beyond the limit: no amplitude fits, the joint and the limit named.
  l.q_max[0] = 1.0;
  try {
    largest_amplitude_scales(p, l);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("upper position"), std::string::npos) << e.what();
  }
}

// A 7-joint arm: the search must leave the start (every amplitude on its bound) and still keep
// the limits that configuration validation checks.
TEST(Excite, LowersThePandasConditionNumber) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml", {});
  const Robot panda = make_robot(cfg);
  const ExciteOptions o = optimizing(10.0, 100);
  const SmoothMultisineParameters start =
      as_multisine(trajectory_parameters(cfg.trajectory, cfg.plant.initial_q));
  ExcitationLimits l;
  l.q_min = cfg.safety.position_min.array() + 0.1;
  l.q_max = cfg.safety.position_max.array() - 0.1;
  l.dq_max = 0.8 * cfg.safety.velocity_max;
  l.ddq_max = trajectory_bounds(start).ddq_max;
  const ExciteResult r = excite(*panda.controller, start, l, o);
  EXPECT_LT(r.condition_optimized, 0.5 * r.condition_initial)
      << r.condition_initial << " -> " << r.condition_optimized << " (" << r.stop_reason << ")";
  EXPECT_TRUE(within(r.bounds_optimized, l));
}

TEST(Excite, RefusesEmptyRanges) {
  ExcitationLimits l;
  l.q_min = Vec::Constant(2, 1.0);
  l.q_max = Vec::Constant(2, -1.0);
  l.dq_max = l.ddq_max = Vec::Ones(2);
  EXPECT_THROW(excite(*twin(), paper_trajectory_parameters(), l), std::invalid_argument);
}

}  // namespace
}  // namespace cadapt
