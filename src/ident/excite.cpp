#include "cadapt/ident/excite.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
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
// Bisection steps of largest_dynamics_scale(): the scale within 2^-8 (0.4 %) of a boundary.
constexpr int kHalvings = 8;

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

// What one pass over the samples checks: the nominal torque against `tau_max` (if set) and the
// slowest damping rate λ_min(M(q)⁻¹ K_D) against `min_rate` (if K_D is set).
struct MotionCheck {
  const Vec* tau_max = nullptr;
  const Mat* damping = nullptr;
  double min_rate = 0.0;
};

// Scans the samples: the torque peaks per joint and the slowest damping rate (when asked for),
// or false at the first sample where a check of `c` fails.
bool scan_motion(const NominalDynamics& nd, const Trajectory& trajectory, const ExciteOptions& o,
                 const MotionCheck& c, Vec* peaks, double* slowest) {
  const RobotModel& m = *nd.model;
  const int n = m.num_joints();
  auto data = m.make_data();
  TrajectoryPoint x(n);
  Mat M(n, n), C(n, n), X(n, n);
  Vec g(n), tau(n);
  Eigen::LLT<Mat> llt(n);
  Eigen::SelfAdjointEigenSolver<Mat> eig(n);
  const bool torque = c.tau_max || peaks, rate = c.damping != nullptr;
  if (peaks) *peaks = Vec::Zero(n);
  if (slowest) *slowest = std::numeric_limits<double>::infinity();
  const long K = excite_sample_count(o);
  for (long k = 0; k < K; ++k) {
    trajectory.evaluate(static_cast<double>(k) * o.sample_time, x);
    m.mass_matrix(*data, x.q, M);
    if (torque) {
      m.coriolis_matrix(*data, x.q, x.dq, C);
      m.gravity(*data, x.q, g);
      tau.noalias() = M * x.ddq;
      tau.noalias() += C * x.dq;
      tau += g;
      for (int i = 0; i < n; ++i) {
        tau[i] += nd.fc[i] * std::tanh(o.tanh_slope * x.dq[i]) + nd.fv[i] * x.dq[i];
      }
      if (peaks) *peaks = peaks->cwiseMax(tau.cwiseAbs());
      if (c.tau_max && !(tau.cwiseAbs().array() <= c.tau_max->array()).all()) return false;
    }
    if (rate && slowest) {
      // The eigenvalues of M⁻¹K_D are those of L⁻¹ K_D L⁻ᵀ, M = L Lᵀ (symmetric).
      llt.compute(M);
      X = llt.matrixL().solve(*c.damping);
      X = llt.matrixL().solve(X.transpose()).eval();
      eig.compute(0.5 * (X + X.transpose()), Eigen::EigenvaluesOnly);
      *slowest = std::min(*slowest, eig.eigenvalues().minCoeff());
    } else if (rate) {
      // λ_min(M⁻¹K_D) ≥ r ⇔ K_D − r M ⪰ 0: one Cholesky factorization instead of eigenvalues
      // (a semidefinite K_D − r M, on the boundary, counts as outside).
      X = *c.damping - c.min_rate * M;
      llt.compute(X);
      if (llt.info() != Eigen::Success) return false;
    }
  }
  return true;
}

void check_nominal(const NominalDynamics& nd, Eigen::Index n) {
  if (!nd.model || nd.model->num_joints() != n || nd.fc.size() != n || nd.fv.size() != n) {
    throw std::invalid_argument(fmt::format(
        "excite: a torque or damping limit needs the nominal model of the {} joints and their "
        "friction",
        n));
  }
}

}  // namespace

Vec nominal_torque(const NominalDynamics& nd, const TrajectoryPoint& x, double tanh_slope) {
  check_nominal(nd, static_cast<int>(x.q.size()));
  const RobotModel& m = *nd.model;
  const int n = m.num_joints();
  auto data = m.make_data();
  Mat M(n, n), C(n, n);
  Vec g(n);
  m.mass_matrix(*data, x.q, M);
  m.coriolis_matrix(*data, x.q, x.dq, C);
  m.gravity(*data, x.q, g);
  Vec tau = M * x.ddq + C * x.dq + g;
  for (int i = 0; i < n; ++i) {
    tau[i] += nd.fc[i] * std::tanh(tanh_slope * x.dq[i]) + nd.fv[i] * x.dq[i];
  }
  return tau;
}

Vec excitation_torque_peaks(const NominalDynamics& nd, const Trajectory& trajectory,
                            const ExciteOptions& o) {
  check_nominal(nd, trajectory.num_joints());
  Vec peaks;
  scan_motion(nd, trajectory, o, {}, &peaks, nullptr);
  return peaks;
}

double excitation_damping_rate(const NominalDynamics& nd, const Mat& damping,
                               const Trajectory& trajectory, const ExciteOptions& o) {
  check_nominal(nd, trajectory.num_joints());
  double slowest = 0.0;
  MotionCheck c;
  c.damping = &damping;
  c.min_rate = -std::numeric_limits<double>::infinity();
  scan_motion(nd, trajectory, o, c, nullptr, &slowest);
  return slowest;
}

double largest_dynamics_scale(const SmoothMultisineParameters& p, const ExcitationLimits& l,
                              const ExciteOptions& o) {
  const auto n = p.b.size();
  const bool torque = l.tau_max.size() > 0, rate = l.damping.size() > 0;
  if (!torque && !rate) return 1.0;
  check_nominal(o.nominal, n);
  if (torque && (l.tau_max.size() != n || !(l.tau_max.array() > 0.0).all())) {
    throw std::invalid_argument(
        fmt::format("excite: the torque limit needs {} values > 0 (one per joint)", n));
  }
  if (rate && (l.damping.rows() != n || l.damping.cols() != n || !l.damping.allFinite() ||
               !std::isfinite(l.min_damping_rate))) {
    throw std::invalid_argument(
        fmt::format("excite: the damping limit needs a finite {0} x {0} K_D and rate", n));
  }
  MotionCheck c;
  if (torque) c.tau_max = &l.tau_max;
  if (rate) {
    c.damping = &l.damping;
    c.min_rate = l.min_damping_rate;
  }
  auto fits = [&](double s) {
    SmoothMultisineParameters q = p;
    q.harmonic_amplitude *= s;
    return scan_motion(o.nominal, SmoothMultisineTrajectory(q), o, c, nullptr, nullptr);
  };
  if (fits(1.0)) return 1.0;
  if (!fits(0.0)) {
    SmoothMultisineParameters still = p;
    still.harmonic_amplitude.setZero();
    const SmoothMultisineTrajectory rest(still);
    if (torque) {
      const Vec peaks = excitation_torque_peaks(o.nominal, rest, o);
      Eigen::Index i = 0;
      if ((peaks.array() / l.tau_max.array()).maxCoeff(&i) > 1.0) {
        throw std::invalid_argument(fmt::format(
            "excite: joint {}: the trajectory's offset b, start q0 and smooth start d alone need "
            "{:.4g} N m, beyond its torque limit {:.4g} N m, whatever the amplitudes",
            i + 1, peaks[i], l.tau_max[i]));
      }
    }
    throw std::invalid_argument(fmt::format(
        "excite: the trajectory's offset b, start q0 and smooth start d alone reach "
        "configurations where the slowest damping rate of M(q)^-1 K_D is {:.4g}/s, below the "
        "{:.4g}/s required, whatever the amplitudes",
        excitation_damping_rate(o.nominal, l.damping, rest, o), l.min_damping_rate));
  }
  // Invariant: lo keeps the limits, hi does not.
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < kHalvings; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

double largest_torque_scale(const SmoothMultisineParameters& p, const Vec& tau_max,
                            const ExciteOptions& o) {
  const auto n = p.b.size();
  if (tau_max.size() != n) {
    throw std::invalid_argument(
        fmt::format("excite: the torque limit needs {} values > 0 (one per joint)", n));
  }
  ExcitationLimits l;
  l.tau_max = tau_max;
  return largest_dynamics_scale(p, l, o);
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
