#pragma once
// Internal to the library: the persistent-excitation report of `simulate` (docs/theory.md §8.1),
// the log column and the metric `pe_min_eig`.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <memory>

#include "cadapt/control/swapping_filter.hpp"
#include "cadapt/types.hpp"

namespace cadapt::detail {

/// S_k = Σ W_jᵀ W_j T_s over the last N_w periods and its smallest eigenvalue.
///
/// λ_min is needed only every stride() periods, so S is not kept up to date period by period.
/// The periods are cut into blocks of stride() periods, aligned so that the window at an
/// evaluation period (a multiple of the stride) starts at a block boundary; each period adds
/// its term W_kᵀ W_k T_s to the current block's sum, a finished block's sum goes to a ring, and
/// an evaluation adds the ring's blocks in the window and the current block's partial sum: one
/// p × p product a period (a running sum, adding the entering term and subtracting the leaving
/// one, took two) and no subtraction, so no cancellation. The few evaluations whose window does
/// not start at a block boundary (the end of the run; a window shorter than the stride) add the
/// terms of the window's first periods from their stored W. The window keeps the filter outputs
/// W (n × p a period, 13 MB for the Panda's 48 parameters and a 5 s window, not zeroed: a slot
/// is read only after it was written). Only the lower triangle of S is formed: the eigensolver
/// reads no more. add() allocates nothing.
class ExcitationReport {
 public:
  /// `filter` null: the controller has no swapping filter and the report stays NaN. p
  /// parameters, period Ts [s], window [s], N periods in the run.
  ExcitationReport(const SwappingFilter* filter, int p, double Ts, double window, long N);
  /// The same for W of n rows given to add(k, W) (tests).
  ExcitationReport(int n, int p, double Ts, double window, long N);

  /// Period k: adds W_kᵀ W_k T_s of the filter just advanced to t_k.
  void add(long k);
  /// Period k with W_k given (n × p).
  void add(long k, const Mat& W);
  /// The log column: λ_min of the window so far (held between evaluations).
  double now() const { return now_; }
  /// The metric: the smallest now() over the periods with a full window.
  double min() const { return min_; }
  /// Periods between two evaluations of the eigenvalue (docs/theory.md §8.1).
  long stride() const { return stride_; }
  /// The lower triangle of S at the last evaluation (p × p).
  const Mat& window_sum() const { return S_; }

 private:
  void allocate();
  long block_of(long j) const { return (j + stride_ - offset_) / stride_; }
  long block_start(long b) const { return std::max(0L, b * stride_ + offset_ - stride_); }
  double* slot_of_period(long j) const {
    return ring_.get() + static_cast<std::size_t>(j % Nw_) * static_cast<std::size_t>(n_ * p_);
  }
  double* slot_of_block(long b) const {
    return blocks_.get() + static_cast<std::size_t>(b % nb_) * static_cast<std::size_t>(p_ * p_);
  }
  void add_term(const double* Wt, double* sum);  // sum (p × p, lower) += Wᵀ W T_s
  void evaluate(long k);

  const SwappingFilter* filter_;
  bool active_ = false;
  int n_ = 0, p_;
  double Ts_;
  long N_, Nw_, stride_;
  long offset_ = 0;                   // blocks start at the periods j ≡ offset_ (mod stride_)
  long nb_ = 0;                       // ring slots for finished blocks
  std::unique_ptr<double[]> ring_;    // Wᵀ (p × n, column-major) of each period of the window
  std::unique_ptr<double[]> blocks_;  // the finished blocks' sums (p × p, lower)
  Mat Wt_;                            // this period's Wᵀ
  Vec col_;                           // one column of this period's term
  Mat block_;                         // the current block's partial sum (lower)
  Mat R_;                             // Σ of the finished blocks rb0_ … rb1_ − 1 (lower)
  long rb0_ = 0, rb1_ = 0;
  Mat S_;  // lower triangle, at the last evaluation
  Eigen::SelfAdjointEigenSolver<Mat> eig_;
  double now_, min_;
};

}  // namespace cadapt::detail
