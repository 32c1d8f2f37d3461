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

double excitation_condition_number(const RobotModel& model, const Trajectory& trajectory,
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
  const Vec d = G.diagonal();
  if (!(d.minCoeff() > 0.0)) return std::numeric_limits<double>::infinity();
  const Vec s = d.cwiseSqrt().cwiseInverse();
  const Mat S = s.asDiagonal() * G * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat> eig(S, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  return lo > 0.0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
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
