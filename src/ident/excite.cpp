#include "cadapt/ident/excite.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef CADAPT_HAS_NLOPT
#include <nlopt.h>
#endif

namespace cadapt {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

}  // namespace

long excite_sample_count(const ExciteOptions& o) {
  if (!(o.duration > 0.0) || !(o.sample_time > 0.0) || o.duration / o.sample_time > 1e7) {
    throw std::invalid_argument(
        fmt::format("excite: duration {} s and sample time {} s: both > 0, at most 1e7 samples",
                    o.duration, o.sample_time));
  }
  return static_cast<long>(std::floor(o.duration / o.sample_time + 1e-9)) + 1;
}

const char* to_string(ExciteCriterion c) {
  return c == ExciteCriterion::kLogDet ? "logdet" : "cond";
}

ExcitationScores excitation_scores(const RobotModel& model, const Trajectory& trajectory,
                                   const ExciteOptions& o) {
  const int n = model.num_joints(), p = model.num_parameters(), P = p + 2 * n;
  auto data = model.make_data();
  TrajectoryPoint x(n);
  Mat Y(n, p), A = Mat::Zero(n, P), G = Mat::Zero(P, P);
  const long K = excite_sample_count(o);
  for (long k = 0; k < K; ++k) {
    trajectory.evaluate(static_cast<double>(k) * o.sample_time, x);
    model.regressor(*data, x.q, x.dq, x.dq, x.ddq, Y);
    A.leftCols(p) = Y;
    for (int i = 0; i < n; ++i) {
      A(i, p + i) = std::tanh(o.tanh_slope * x.dq[i]);
      A(i, p + n + i) = x.dq[i];
    }
    G.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
  }
  G = G.selfadjointView<Eigen::Lower>();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  ExcitationScores r{kInf, -kInf};
  const Vec d = G.diagonal();
  if (!(d.minCoeff() > 0.0)) return r;
  // Column scaling D^{-1/2} G D^{-1/2}: the condition number of the unit-norm columns, and
  // log det G = log det S + Σ log d_j (S is better conditioned than G for the eigensolver).
  const Vec s = d.cwiseSqrt().cwiseInverse();
  const Mat S = s.asDiagonal() * G * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat> eig(S, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  if (!(lo > 0.0)) return r;
  r.condition = std::sqrt(hi / lo);
  r.logdet = (eig.eigenvalues().array().log().sum() + d.array().log().sum()) / P -
             std::log(static_cast<double>(K));
  return r;
}

double excitation_condition_number(const RobotModel& model, const Trajectory& trajectory,
                                   const ExciteOptions& o) {
  return excitation_scores(model, trajectory, o).condition;
}

namespace {

// Scans the samples for the nominal torque: the peaks per joint, or (with `limit`) false at the
// first sample where |τ_i| > limit_i.
bool scan_torque(const NominalDynamics& nd, const Trajectory& trajectory, const ExciteOptions& o,
                 const Vec* limit, Vec* peaks) {
  const RobotModel& m = *nd.model;
  const int n = m.num_joints();
  auto data = m.make_data();
  TrajectoryPoint x(n);
  Mat M(n, n), C(n, n);
  Vec g(n), tau(n);
  if (peaks) *peaks = Vec::Zero(n);
  const long K = excite_sample_count(o);
  for (long k = 0; k < K; ++k) {
    trajectory.evaluate(static_cast<double>(k) * o.sample_time, x);
    m.mass_matrix(*data, x.q, M);
    m.coriolis_matrix(*data, x.q, x.dq, C);
    m.gravity(*data, x.q, g);
    tau.noalias() = M * x.ddq;
    tau.noalias() += C * x.dq;
    tau += g;
    for (int i = 0; i < n; ++i) {
      tau[i] += nd.fc[i] * std::tanh(o.tanh_slope * x.dq[i]) + nd.fv[i] * x.dq[i];
    }
    if (peaks) *peaks = peaks->cwiseMax(tau.cwiseAbs());
    if (limit && !(tau.cwiseAbs().array() <= limit->array()).all()) return false;
  }
  return true;
}

void check_nominal(const NominalDynamics& nd, Eigen::Index n) {
  if (!nd.model || nd.model->num_joints() != n || nd.fc.size() != n || nd.fv.size() != n) {
    throw std::invalid_argument(fmt::format(
        "excite: a torque limit needs the nominal model of the {} joints and their friction", n));
  }
}

}  // namespace

Vec excitation_torque_peaks(const NominalDynamics& nd, const Trajectory& trajectory,
                            const ExciteOptions& o) {
  check_nominal(nd, trajectory.num_joints());
  Vec peaks;
  scan_torque(nd, trajectory, o, nullptr, &peaks);
  return peaks;
}

double largest_torque_scale(const SmoothMultisineParameters& p, const Vec& tau_max,
                            const ExciteOptions& o) {
  const auto n = p.b.size();
  check_nominal(o.nominal, n);
  if (tau_max.size() != n || !(tau_max.array() > 0.0).all()) {
    throw std::invalid_argument(
        fmt::format("excite: the torque limit needs {} values > 0 (one per joint)", n));
  }
  auto fits = [&](double s) {
    SmoothMultisineParameters q = p;
    q.harmonic_amplitude *= s;
    return scan_torque(o.nominal, SmoothMultisineTrajectory(q), o, &tau_max, nullptr);
  };
  if (fits(1.0)) return 1.0;
  if (!fits(0.0)) {
    SmoothMultisineParameters still = p;
    still.harmonic_amplitude.setZero();
    const Vec peaks = excitation_torque_peaks(o.nominal, SmoothMultisineTrajectory(still), o);
    Eigen::Index i = 0;
    (peaks.array() / tau_max.array()).maxCoeff(&i);
    throw std::invalid_argument(fmt::format(
        "excite: joint {}: the trajectory's offset b, start q0 and smooth start d alone need "
        "{:.4g} N m, beyond its torque limit {:.4g} N m, whatever the amplitudes",
        i + 1, peaks[i], tau_max[i]));
  }
  // Invariant: lo keeps the limit, hi does not.
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

TrajectoryExtremes trajectory_extremes(const Trajectory& trajectory, const ExciteOptions& o) {
  const int n = trajectory.num_joints();
  TrajectoryPoint x(n);
  TrajectoryExtremes e;
  e.q_min = Vec::Constant(n, std::numeric_limits<double>::infinity());
  e.q_max = -e.q_min;
  e.dq_max = e.ddq_max = Vec::Zero(n);
  const long K = excite_sample_count(o);
  for (long k = 0; k < K; ++k) {
    trajectory.evaluate(static_cast<double>(k) * o.sample_time, x);
    e.q_min = e.q_min.cwiseMin(x.q);
    e.q_max = e.q_max.cwiseMax(x.q);
    e.dq_max = e.dq_max.cwiseMax(x.dq.cwiseAbs());
    e.ddq_max = e.ddq_max.cwiseMax(x.ddq.cwiseAbs());
  }
  return e;
}

bool within(const TrajectoryExtremes& e, const ExcitationLimits& l) {
  auto le = [](const Vec& a, const Vec& b) {
    return ((a - b).array() <= 1e-9 * (1.0 + b.array().abs())).all();
  };
  return le(l.q_min, e.q_min) && le(e.q_max, l.q_max) && le(e.dq_max, l.dq_max) &&
         le(e.ddq_max, l.ddq_max);
}

SmoothMultisineParameters as_multisine(SmoothMultisineParameters p) {
  if (p.harmonic_amplitude.size() == 0) {
    const auto n = p.b.size();
    p.harmonic_amplitude = Mat::Zero(n, 3);
    p.harmonic_phase = Mat::Zero(n, 3);
    p.harmonic_amplitude.col(0) = p.c;
    if (!p.single_sine) {  // (51): sin ωt + cos 3ωt + sin 5ωt, cos 3ωt = sin(3ωt + π/2)
      p.harmonic_amplitude.col(1) = p.c;
      p.harmonic_amplitude.col(2) = p.c;
      p.harmonic_phase.col(1).setConstant(kHalfPi);
    }
  }
  p.single_sine = false;
  return p;
}

#ifdef CADAPT_HAS_NLOPT
bool excite_available() { return true; }
#else
bool excite_available() { return false; }
#endif

}  // namespace cadapt
