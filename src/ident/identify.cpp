#include "cadapt/ident/identify.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "cadapt/control/swapping_filter.hpp"
#include "ident/regression.hpp"

namespace cadapt {
namespace {

using detail::RegressionStream;
using detail::ScaledSolution;
using detail::UnknownLayout;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_inputs(const LogData& log, const RobotModel& model, const IdentifyOptions& o, long P) {
  if (log.num_joints() != model.num_joints()) {
    throw LogError(fmt::format("{}: a log of {} joints; the model {} has {}", log.source,
                               log.num_joints(), model.name(), model.num_joints()));
  }
  if (!(o.batches >= 2)) {
    throw std::invalid_argument(fmt::format("identify: batches {}: at least 2", o.batches));
  }
  if (std::isnan(o.settle) || std::isinf(o.settle)) {
    throw std::invalid_argument(fmt::format(
        "identify: settle {}: expected a finite time >= 0 [s] (or < 0: 5/lambda_f)", o.settle));
  }
  // The filter at the log's own spacing (a decimated log has another than the control period).
  const double rate = o.lambda_f * log.sample_time;
  if (!(rate >= kFilterRateMin && rate <= kFilterRateMax)) {
    throw LogError(fmt::format(
        "{}: its spacing {:g} s with controller.gains.lambda_f {:g} rad/s gives lambda_f T = "
        "{:.3g}; the discrete filter represents {:g} to {:g} (lambda_f in [{:.4g}, {:.4g}] rad/s "
        "at this spacing)",
        log.source, log.sample_time, o.lambda_f, rate, kFilterRateMin, kFilterRateMax,
        kFilterRateMin / log.sample_time, kFilterRateMax / log.sample_time));
  }
  // In double before any count is sized by it: a settling of 1e300 s is refused, not cast.
  const double duration = static_cast<double>(log.num_samples() - 1) * log.sample_time;
  const double settle = detail::settle_time(o);
  const double first = std::ceil(settle / log.sample_time - 1e-9);
  const long fitted = std::max<long>(P, 2L * o.batches);
  if (static_cast<double>(log.num_samples()) < first + static_cast<double>(fitted) ||
      detail::stacked_samples(log, detail::settle_samples(o, log.sample_time)) < fitted) {
    throw LogError(fmt::format(
        "{}: {} samples ({:.4g} s at {:.4g} s); the swapping filter settles in its first {:.4g} "
        "samples ({} = {:.4g} s) and {} unknowns need at least {} samples after that",
        log.source, log.num_samples(), duration, log.sample_time, first,
        o.settle >= 0.0 ? "--settle" : "5/lambda_f", settle, P, fitted));
  }
}

// The fit's numbers, every one finite (x, the residuals, the spread of what is identifiable):
// with the log's values and the filter bounded (kLogMagnitudeMax, kFilterRateMax) they are, and
// a file of zeros in place of NaN would be mistaken for a result. `what` names the stage.
void check_finite(const LogData& log, bool finite, const char* what) {
  if (finite) return;
  const double q = log.q.cwiseAbs().maxCoeff(), dq = log.dq.cwiseAbs().maxCoeff();
  const double tau = log.tau.cwiseAbs().maxCoeff();
  throw LogError(fmt::format(
      "{}: the identification gives a non-finite {} (the log's largest |q| {:.3g} rad, |dq| "
      "{:.3g} rad/s, |tau| {:.3g} N m): its values or the filter settings are beyond what the "
      "least squares represents; no results are written",
      log.source, what, q, dq, tau));
}

// Pass 1: the per-joint triangular factors [R_i z_i; 0 ρ_i] of the stacked rows [A_i | y_i].
std::vector<Mat> factor_joints(const LogData& log, const RobotModel& model,
                               const IdentifyOptions& o, long& samples) {
  RegressionStream stream(log, model, o);
  const int n = stream.layout().n, P = stream.layout().size();
  std::vector<detail::TriangularAccumulator> acc(static_cast<std::size_t>(n),
                                                 detail::TriangularAccumulator(P + 1));
  Eigen::RowVectorXd row(P + 1);
  samples = 0;
  for (long k = 0; k < log.num_samples(); ++k) {
    stream.step(k);
    if (!stream.stacked(k)) continue;
    ++samples;
    for (int i = 0; i < n; ++i) {
      row.head(P) = stream.rows().row(i);
      row[P] = stream.y()[i];
      acc[static_cast<std::size_t>(i)].add(row.data());
    }
  }
  std::vector<Mat> factors;
  for (auto& a : acc) factors.push_back(a.factor());
  return factors;
}

ScaledSolution solve_weighted(const std::vector<Mat>& factors, const Vec& inv_sigma, double tol) {
  const Mat R = detail::combine(factors, inv_sigma);
  const Eigen::Index P = R.cols() - 1;
  return detail::solve_scaled(R.topLeftCorner(P, P), R.col(P).head(P), tol);
}

// ‖A_i x − y_i‖² from the factor of joint i.
double joint_ssr(const Mat& F, const Vec& x) {
  const Eigen::Index P = F.cols() - 1;
  const double rho = F(P, P);
  return (F.topLeftCorner(P, P) * x - F.col(P).head(P)).squaredNorm() + rho * rho;
}

// Pass 2: the residuals of the final fit, their RMS per joint, and the batch sums of the
// weighted scores g_k = Σ_i A_i(k)ᵀ r_i(k) / σ_i² (for the covariance, see identify()).
struct Scores {
  Vec rms;
  Mat batch_sums;  // P × batches
};
Scores score(const LogData& log, const RobotModel& model, const IdentifyOptions& o, const Vec& x,
             const Vec& inv_sigma, long samples) {
  RegressionStream stream(log, model, o);
  const int n = stream.layout().n;
  Scores s;
  s.rms = Vec::Zero(n);
  s.batch_sums = Mat::Zero(x.size(), o.batches);
  Vec g(x.size());
  long j = 0;
  for (long k = 0; k < log.num_samples(); ++k) {
    stream.step(k);
    if (!stream.stacked(k)) continue;
    const Vec r = stream.y() - stream.rows() * x;
    s.rms += r.cwiseAbs2();
    g.noalias() = stream.rows().transpose() * (r.cwiseProduct(inv_sigma.cwiseAbs2()));
    s.batch_sums.col(std::min<long>(j * o.batches / samples, o.batches - 1)) += g;
    ++j;
  }
  s.rms = (s.rms / static_cast<double>(samples)).cwiseSqrt();
  return s;
}

// "0.71 theta2 − 0.7 theta3": a direction in parameter space, largest coefficients first.
std::string combination_text(const Vec& d, const std::vector<std::string>& names) {
  const Vec v = d / d.cwiseAbs().maxCoeff();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(v.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return std::abs(v[a]) > std::abs(v[b]); });
  std::string s;
  for (const Eigen::Index j : order) {
    if (std::abs(v[j]) < 1e-3) break;
    const double c = s.empty() ? v[j] : std::abs(v[j]);
    s += fmt::format("{}{:.3g} {}", s.empty() ? "" : (v[j] < 0 ? " - " : " + "), c,
                     names[static_cast<std::size_t>(j)]);
  }
  return s;
}

void describe_excitation(IdentificationResult& r, const ScaledSolution& s,
                         const std::vector<std::string>& names, const IdentifyOptions& o) {
  const Eigen::Index P = s.scale.size();
  for (Eigen::Index k = s.rank; k < P; ++k) {
    r.unexcited.push_back(combination_text(s.scale.asDiagonal() * s.V.col(k), names));
  }
  if (s.rank < P) {
    std::string list;
    for (const auto& u : r.unexcited) list += (list.empty() ? "" : "; ") + u;
    r.warnings.push_back(fmt::format(
        "rank deficient: the log determines {} of the {} unknowns; not excited: {} (the values "
        "of the parameters in these combinations are not reliable)",
        s.rank, P, list));
  }
  for (const auto& p : r.parameters) {
    if (p.excited && p.rel_std > o.poorly_excited) {
      r.warnings.push_back(fmt::format("poorly excited: {} = {:.4g} +/- {:.2g} ({:.0f} %)", p.name,
                                       p.value, p.std, 100.0 * p.rel_std));
    }
  }
}

void fill_parameters(IdentificationResult& r, const UnknownLayout& L, const RobotModel& model,
                     const ScaledSolution& s) {
  const std::vector<std::string> names = L.names(model);
  const Eigen::Index P = L.size();
  // A parameter is determined when its axis lies in the well-determined subspace (in scaled
  // coordinates): the null-space part of e_j is what the data cannot see.
  for (Eigen::Index j = 0; j < P; ++j) {
    ParameterEstimate e;
    e.name = names[static_cast<std::size_t>(j)];
    e.value = r.x[j];
    const double hidden = s.V.row(j).tail(P - s.rank).squaredNorm();
    e.excited = hidden < 1e-6;
    e.std = e.excited ? std::sqrt(r.covariance(j, j)) : kNaN;
    e.rel_std = e.excited && e.value != 0.0 ? e.std / std::abs(e.value) : kNaN;
    if (!e.excited) {
      r.covariance.row(j).setConstant(kNaN);
      r.covariance.col(j).setConstant(kNaN);
    }
    r.parameters.push_back(e);
  }
  const int n = L.n;
  Vec sd(P);
  for (Eigen::Index j = 0; j < P; ++j) sd[j] = r.parameters[static_cast<std::size_t>(j)].std;
  r.theta = r.x.head(L.p);
  r.theta_std = sd.head(L.p);
  r.fv = r.x.segment(L.viscous(0), n);
  r.fv_std = sd.segment(L.viscous(0), n);
  if (L.offsets) {
    r.tau_offset = r.x.segment(L.offset(0), n);
    r.tau_offset_std = sd.segment(L.offset(0), n);
  }
  if (L.asymmetric) {
    r.fc_pos = r.x.segment(L.coulomb(0), n);
    r.fc_neg = r.x.segment(L.coulomb_neg(0), n);
    r.fc_pos_std = sd.segment(L.coulomb(0), n);
    r.fc_neg_std = sd.segment(L.coulomb_neg(0), n);
    r.fc = 0.5 * (r.fc_pos + r.fc_neg);
    // Var((a + b)/2) = (Var a + Var b + 2 Cov(a, b))/4 (NaN if either is not identifiable).
    r.fc_std.resize(n);
    for (int i = 0; i < n; ++i) {
      const int a = L.coulomb(i), b = L.coulomb_neg(i);
      const double v = r.covariance(a, a) + r.covariance(b, b) + 2.0 * r.covariance(a, b);
      r.fc_std[i] = 0.5 * std::sqrt(std::max(v, 0.0));
      if (std::isnan(v)) r.fc_std[i] = kNaN;
    }
  } else {
    r.fc = r.x.segment(L.coulomb(0), n);
    r.fc_std = sd.segment(L.coulomb(0), n);
  }
}

}  // namespace

IdentificationResult identify(const LogData& log, const RobotModel& model,
                              const IdentifyOptions& o) {
  const UnknownLayout L{model.num_joints(), model.num_parameters(), o.asymmetric_coulomb,
                        o.torque_offsets};
  const int n = L.n, P = L.size();
  check_inputs(log, model, o, P);
  IdentificationResult r;
  r.joints = n;
  r.base_parameters = L.p;
  r.asymmetric_coulomb = L.asymmetric;
  r.sample_time = log.sample_time;
  const std::vector<Mat> factors = factor_joints(log, model, o, r.samples);
  bool stacked_finite = true;
  for (const Mat& f : factors) stacked_finite = stacked_finite && f.allFinite();
  check_finite(log, stacked_finite, "stacked regression");
  const double N = static_cast<double>(r.samples);

  // Step 1: ordinary least squares; the residual variance of each joint.
  const ScaledSolution ols = solve_weighted(factors, Vec::Ones(n), o.rank_tolerance);
  r.joint_sigma.resize(n);
  const double dof = N - static_cast<double>(ols.rank) / n;
  for (int i = 0; i < n; ++i) {
    r.joint_sigma[i] = std::sqrt(joint_ssr(factors[static_cast<std::size_t>(i)], ols.x) / dof);
  }
  // A joint fitted exactly (noise-free data) keeps a weight: σ floored at 1e-12 of the largest.
  const double floor = std::max(1e-12 * r.joint_sigma.maxCoeff(), 1e-300);
  const Vec inv_sigma = r.joint_sigma.cwiseMax(floor).cwiseInverse();

  // Step 2: weighted least squares with weights 1/σ_i.
  const ScaledSolution w = solve_weighted(factors, inv_sigma, o.rank_tolerance);
  r.x = w.x;
  r.rank = w.rank;
  r.singular_values = w.singular_values;
  const double smin = w.singular_values[P - 1];
  r.condition_number =
      smin > 0.0 ? w.singular_values[0] / smin : std::numeric_limits<double>::infinity();

  // Covariance. The residuals of a filtered regression are correlated over many samples, so
  // the textbook s² H⁻¹ understates the spread; the sandwich H⁻¹ S H⁻¹ with S = Σ_b G_b G_bᵀ
  // over contiguous batches b of the scores (batch means) does not assume them independent.
  const Scores sc = score(log, model, o, r.x, inv_sigma, r.samples);
  r.residual_rms = sc.rms;
  const Mat Hinv = w.information_inverse();
  const double B = o.batches;
  const Mat S = sc.batch_sums * sc.batch_sums.transpose() * (B / (B - 1.0));
  r.covariance = Hinv * S * Hinv;
  fill_parameters(r, L, model, w);
  // The variances of what is identifiable (a rounding-negative one, whose std is NaN, is finite).
  bool spread_finite = true;
  for (std::size_t j = 0; j < r.parameters.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    spread_finite =
        spread_finite && (!r.parameters[j].excited || std::isfinite(r.covariance(i, i)));
  }
  check_finite(log,
               r.x.allFinite() && r.residual_rms.allFinite() && r.joint_sigma.allFinite() &&
                   r.singular_values.allFinite() && spread_finite,
               "estimate, residual or standard deviation");
  describe_excitation(r, w, L.names(model), o);
  r.joint_factors = factors;
  return r;
}

TorquePrediction predict(const LogData& log, const RobotModel& model,
                         const IdentificationResult& result, const IdentifyOptions& o) {
  IdentifyOptions po = o;
  po.asymmetric_coulomb = result.asymmetric_coulomb;
  po.torque_offsets = result.tau_offset.size() > 0;
  const UnknownLayout L{model.num_joints(), model.num_parameters(), po.asymmetric_coulomb,
                        po.torque_offsets};
  check_inputs(log, model, po, L.size());
  if (result.x.size() != L.size()) {
    throw std::invalid_argument(
        fmt::format("predict: {} identified values for {} unknowns", result.x.size(), L.size()));
  }
  RegressionStream stream(log, model, po);
  const long first = detail::settle_samples(po, log.sample_time);
  const long K = detail::stacked_samples(log, first);
  TorquePrediction p;
  p.t.resize(K);
  p.y.resize(L.n, K);
  p.y_hat.resize(L.n, K);
  long j = 0;
  const long N = log.num_samples();
  const Vec theta = result.x.head(L.p);
  Mat P(L.n, N), H(L.n, N);  // Y_p θ and Y_h θ
  std::vector<char> used(static_cast<std::size_t>(N), 0);
  for (long k = 0; k < N; ++k) {
    stream.step(k);
    P.col(k) = stream.momentum() * theta;
    H.col(k) = stream.remainder() * theta;
    if (!stream.stacked(k)) continue;
    used[static_cast<std::size_t>(k)] = 1;
    p.t[j] = log.t[k];
    p.y.col(j) = stream.y();
    p.y_hat.col(j) = stream.rows() * result.x;
    ++j;
  }
  // The torque itself: τ̂_k = (P_{k+1} − P_{k−1}) / 2T + H_k + friction(q̇_k), at the stacked
  // samples whose neighbours are in the same segment.
  p.torque_rms = Vec::Zero(L.n);
  long used_torque = 0;
  for (long k = 1; k + 1 < N; ++k) {
    if (!used[static_cast<std::size_t>(k)] || log.segment_start(k + 1)) continue;
    Vec tau_hat = (P.col(k + 1) - P.col(k - 1)) / (2.0 * log.sample_time) + H.col(k);
    for (int i = 0; i < L.n; ++i) {
      const double v = log.dq(i, k), c = std::tanh(po.tanh_slope * v);
      tau_hat[i] += result.x[L.viscous(i)] * v;
      if (L.offsets) tau_hat[i] += result.x[L.offset(i)];
      if (L.asymmetric) {
        const double cp = std::tanh(po.tanh_slope * std::max(v, 0.0));
        tau_hat[i] += result.x[L.coulomb(i)] * cp + result.x[L.coulomb_neg(i)] * (c - cp);
      } else {
        tau_hat[i] += result.x[L.coulomb(i)] * c;
      }
    }
    p.torque_rms += (log.tau.col(k) - tau_hat).cwiseAbs2();
    ++used_torque;
  }
  p.torque_rms = (p.torque_rms / static_cast<double>(std::max<long>(used_torque, 1))).cwiseSqrt();
  p.rms = ((p.y - p.y_hat).rowwise().squaredNorm() / static_cast<double>(K)).cwiseSqrt();
  check_finite(log, p.rms.allFinite(), "predicted filtered torque");
  return p;
}

}  // namespace cadapt
