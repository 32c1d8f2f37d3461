#include "ident/regression.hpp"

#include <fmt/format.h>

#include <Eigen/Householder>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace cadapt::detail {

std::vector<std::string> UnknownLayout::names(const RobotModel& model) const {
  std::vector<std::string> out = model.parameter_names();
  for (int i = 1; i <= n; ++i) out.push_back(fmt::format("{}{}", asymmetric ? "fc_pos" : "fc", i));
  if (asymmetric) {
    for (int i = 1; i <= n; ++i) out.push_back(fmt::format("fc_neg{}", i));
  }
  for (int i = 1; i <= n; ++i) out.push_back(fmt::format("fv{}", i));
  if (offsets) {
    for (int i = 1; i <= n; ++i) out.push_back(fmt::format("tau_offset{}", i));
  }
  return out;
}

double settle_time(const IdentifyOptions& options) {
  return options.settle >= 0.0 ? options.settle : 5.0 / options.lambda_f;
}

long settle_samples(const IdentifyOptions& options, double dt) {
  // Capped before the cast (a settling of 1e300 s is no long); identify() refuses a settling
  // longer than its log before anything is sized by it.
  const double k = std::ceil(settle_time(options) / dt - 1e-9);
  return k < kSettleSamplesCap ? static_cast<long>(std::max(k, 0.0))
                               : static_cast<long>(kSettleSamplesCap);
}

long stacked_samples(const LogData& log, long first) {
  long n = 0;
  const long K = log.num_samples();
  for (std::size_t s = 0; s < log.segment_starts.size(); ++s) {
    const long b = log.segment_starts[s];
    const long e = s + 1 < log.segment_starts.size() ? log.segment_starts[s + 1] : K;
    n += std::max<long>(0, e - b - first);
  }
  return n;
}

RegressionStream::RegressionStream(const LogData& log, const RobotModel& model,
                                   const IdentifyOptions& options)
    : log_(log),
      model_(model),
      data_(model.make_data()),
      layout_{model.num_joints(), model.num_parameters(), options.asymmetric_coulomb,
              options.torque_offsets},
      // The controller's filter, with the log's own spacing (docs/theory.md §4, §6.4).
      filter_(layout_.n, layout_.p, options.lambda_f, options.tanh_slope, log.sample_time),
      first_(settle_samples(options, log.sample_time)),
      stop_request_(options.stop_request) {
  if (options.asymmetric_coulomb) {
    positive_ = std::make_unique<SwappingFilter>(layout_.n, layout_.p, options.lambda_f,
                                                 options.tanh_slope, log.sample_time);
  }
  Yp_ = Yh_ = Mat::Zero(layout_.n, layout_.p);
  A_ = Mat::Zero(layout_.n, layout_.size());
  x_pos_ = zero_ = Vec::Zero(layout_.n);
}

void RegressionStream::step(long k) {
  // Every pass over a log steps this stream: here a stop request ends any of them.
  if (k % 1024 == 0) throw_if_stop_requested(stop_request_, "identification");
  const int n = layout_.n, p = layout_.p;
  const auto q = log_.q.col(k);
  const auto dq = log_.dq.col(k);
  model_.momentum_regressor(*data_, q, dq, Yp_);
  model_.remainder_regressor(*data_, q, dq, Yh_);
  if (k > 0 && log_.segment_starts.size() > 1 && log_.segment_start(k)) {
    // A gap before k: the filters start afresh (and settle again).
    filter_.reset();
    if (positive_) positive_->reset();
    segment_begin_ = k;
  }
  if (k == 0) segment_begin_ = 0;
  // The torque applied over [t_{k−1}, t_k) is the log's τ of row k − 1.
  const Vec tau_prev = k > segment_begin_ ? Vec(log_.tau.col(k - 1)) : zero_;
  // The friction filters take the measured velocity (controller.friction_filter_argument:
  // measured, the choice that keeps the identity exact, docs/theory.md §4.4).
  filter_.update_with_regressors(Yp_, Yh_, dq, tau_prev);
  A_.leftCols(p) = filter_.W();
  for (int i = 0; i < n; ++i) A_(i, layout_.viscous(i)) = filter_.W_v()[i];
  if (layout_.offsets) {
    // A constant torque offset b_i, held like τ: F[b] = b (1 − a^j) after j periods.
    const double a = filter_.pole();
    offset_column_ = k > segment_begin_ ? a * offset_column_ + (1.0 - a) : 0.0;
    for (int i = 0; i < n; ++i) A_(i, layout_.offset(i)) = offset_column_;
  }
  if (!positive_) {
    for (int i = 0; i < n; ++i) A_(i, layout_.coulomb(i)) = filter_.W_C()[i];
    return;
  }
  // tanh(k max(x, 0)) = tanh(k x) for x ≥ 0 and 0 below: the same filter fed max(q̇, 0) gives
  // W_C+ = F[tanh(k q̇) 1(q̇ ≥ 0)], and W_C− = W_C − W_C+ since F is linear.
  x_pos_ = dq.cwiseMax(0.0);
  positive_->update_with_regressors(Yp_, Yh_, x_pos_, tau_prev);
  for (int i = 0; i < n; ++i) {
    A_(i, layout_.coulomb(i)) = positive_->W_C()[i];
    A_(i, layout_.coulomb_neg(i)) = filter_.W_C()[i] - positive_->W_C()[i];
  }
}

TriangularAccumulator::TriangularAccumulator(int columns, int block_rows)
    : c_(columns), block_(Mat::Zero(block_rows, columns)), R_(Mat::Zero(columns, columns)) {}

void TriangularAccumulator::add(const double* row) {
  block_.row(used_) = Eigen::Map<const Eigen::RowVectorXd>(row, c_);
  if (++used_ == block_.rows()) flush();
}

void TriangularAccumulator::flush() {
  if (used_ == 0) return;
  Mat stacked(c_ + used_, c_);
  stacked.topRows(c_) = R_;
  stacked.bottomRows(used_) = block_.topRows(used_);
  Eigen::HouseholderQR<Mat> qr(stacked);
  R_ = qr.matrixQR().topRows(c_).triangularView<Eigen::Upper>();
  used_ = 0;
}

Mat TriangularAccumulator::factor() {
  flush();
  return R_;
}

ScaledSolution solve_scaled(const Mat& R, const Vec& z, double rank_tolerance) {
  ScaledSolution s;
  const Eigen::Index P = R.cols();
  s.scale = Vec::Ones(P);
  for (Eigen::Index j = 0; j < P; ++j) {
    const double norm = R.col(j).norm();  // = the stacked column's norm
    if (norm > 0.0) s.scale[j] = 1.0 / norm;
  }
  const Mat RD = R * s.scale.asDiagonal();
  Eigen::JacobiSVD<Mat> svd(RD, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.singular_values = svd.singularValues();
  s.V = svd.matrixV();
  const double top = s.singular_values.size() ? s.singular_values[0] : 0.0;
  s.rank = 0;
  for (Eigen::Index k = 0; k < P; ++k) {
    if (s.singular_values[k] > rank_tolerance * top && s.singular_values[k] > 0.0) ++s.rank;
  }
  const Vec uz = svd.matrixU().transpose() * z;
  Vec u = Vec::Zero(P);
  for (int k = 0; k < s.rank; ++k) u += s.V.col(k) * (uz[k] / s.singular_values[k]);
  s.x = s.scale.asDiagonal() * u;
  return s;
}

Mat ScaledSolution::information_inverse() const {
  const Eigen::Index P = scale.size();
  Mat Vs = V.leftCols(rank);
  for (int k = 0; k < rank; ++k) Vs.col(k) /= singular_values[k];
  const Mat DV = scale.asDiagonal() * Vs;
  return rank > 0 ? Mat(DV * DV.transpose()) : Mat(Mat::Zero(P, P));
}

Mat combine(const std::vector<Mat>& factors, const Vec& inv_sigma) {
  const Eigen::Index c = factors.front().cols();
  TriangularAccumulator acc(static_cast<int>(c), static_cast<int>(c));
  for (std::size_t i = 0; i < factors.size(); ++i) {
    for (Eigen::Index r = 0; r < c; ++r) {
      const Eigen::RowVectorXd row = factors[i].row(r) * inv_sigma[static_cast<Eigen::Index>(i)];
      acc.add(row.data());
    }
  }
  return acc.factor();
}

}  // namespace cadapt::detail
