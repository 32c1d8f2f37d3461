#include "sim/excitation_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cadapt::detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Periods between two evaluations of λ_min: 10 (10 ms at 1 kHz, far finer than any window of
// interest) up to p = 24 parameters; beyond, the eigensolver's cost grows as p³ and so does the
// stride, 10 ⌈(p/24)³⌉ (the Panda's 48: every 80 periods), keeping its share of a period at
// that of p = 24. Without the stride the eigensolver would be a third of the twin's run time.
long evaluation_stride(int p) {
  constexpr int kCheap = 24;
  if (p <= kCheap) return 10;
  const double r = static_cast<double>(p) / kCheap;
  return 10 * static_cast<long>(std::ceil(r * r * r));
}

// One block of kRows entries of column j of Wᵀ W: out[b] = Σ_r Wt(i+b, r) Wt(j, r), the sum over
// r in increasing order from 0 (the order of Eigen's product that computed the term before, so
// that the twin's numbers did not move), kept in registers across r.
template <int kRows>
inline void column_block(const double* __restrict Wt, int p, int n, int i, int j,
                         double* __restrict out) {
  double acc[kRows] = {};
  for (int r = 0; r < n; ++r) {
    const double c = Wt[j + r * p];
    const double* w = Wt + i + r * p;
    for (int b = 0; b < kRows; ++b) acc[b] += w[b] * c;
  }
  for (int b = 0; b < kRows; ++b) out[b] = acc[b];
}

// Rows j..p−1 of column j of Wᵀ W (p × n Wᵀ, column-major) into out[j..p−1].
void lower_column(const double* Wt, int p, int n, int j, double* out) {
  int i = j;
  for (; i + 8 <= p; i += 8) column_block<8>(Wt, p, n, i, j, out + i);
  for (; i < p; ++i) column_block<1>(Wt, p, n, i, j, out + i);
}

}  // namespace

ExcitationReport::ExcitationReport(const SwappingFilter* filter, int p, double Ts, double window,
                                   long N)
    : filter_(filter),
      p_(p),
      Ts_(Ts),
      N_(N),
      // A window longer than the run needs no more slots than the run has periods.
      Nw_(std::clamp(std::lround(window / Ts), 1L, N + 1)),
      stride_(evaluation_stride(p)),
      now_(kNaN),
      min_(kNaN) {
  if (!filter_) return;
  n_ = static_cast<int>(filter_->W().rows());
  allocate();
}

ExcitationReport::ExcitationReport(int n, int p, double Ts, double window, long N)
    : filter_(nullptr),
      n_(n),
      p_(p),
      Ts_(Ts),
      N_(N),
      Nw_(std::clamp(std::lround(window / Ts), 1L, N + 1)),
      stride_(evaluation_stride(p)),
      now_(kNaN),
      min_(kNaN) {
  allocate();
}

void ExcitationReport::allocate() {
  active_ = true;
  // The window of an evaluation period k = m·stride starts at k − N_w + 1: blocks start there.
  offset_ = ((1 - Nw_) % stride_ + stride_) % stride_;
  nb_ = Nw_ / stride_ + 3;  // a window spans at most ⌈N_w / stride⌉ + 1 blocks
  // Not zeroed: the pages are touched as the window fills, and a slot is read only once written.
  ring_.reset(new double[static_cast<std::size_t>(Nw_) * static_cast<std::size_t>(n_ * p_)]);
  blocks_.reset(new double[static_cast<std::size_t>(nb_) * static_cast<std::size_t>(p_ * p_)]);
  Wt_ = Mat::Zero(p_, n_);
  col_ = Vec::Zero(p_);
  block_ = S_ = R_ = Mat::Zero(p_, p_);
  rb0_ = rb1_ = block_of(0);
  eig_ = Eigen::SelfAdjointEigenSolver<Mat>(p_);
}

void ExcitationReport::add_term(const double* Wt, double* sum) {
  // Column by column, each sum over r in increasing order (lower_column).
  for (int j = 0; j < p_; ++j) {
    lower_column(Wt, p_, n_, j, col_.data());
    double* s = sum + static_cast<std::ptrdiff_t>(j) * p_;
    for (int i = j; i < p_; ++i) s[i] += col_[i] * Ts_;
  }
}

void ExcitationReport::evaluate(long k) {
  // S = the terms of the periods w0 … k: the finished blocks from the first one starting at or
  // after w0 (kept as the running sum R over the range [rb0_, rb1_) of blocks: each block
  // enters and leaves it once), the current block's partial sum, and, when w0 is inside a
  // block, that block's periods from w0 on from their stored W.
  const long w0 = std::max(0L, k - Nw_ + 1);
  const long b0 = block_of(w0), bk = block_of(k);
  const long first_whole = w0 == block_start(b0) ? b0 : b0 + 1;
  double* R = R_.data();
  const auto add_lower = [&](double* dst, const double* src, double sign) {
    for (int j = 0; j < p_; ++j) {
      for (int i = j; i < p_; ++i) dst[i + j * p_] += sign * src[i + j * p_];
    }
  };
  for (; rb0_ < std::min(first_whole, rb1_); ++rb0_) add_lower(R, slot_of_block(rb0_), -1.0);
  if (rb0_ == rb1_) {  // empty: restart it at the window's first whole block, exactly zero
    R_.setZero();
    rb0_ = rb1_ = std::max(rb1_, first_whole);
  }
  for (; rb1_ < bk; ++rb1_) add_lower(R, slot_of_block(rb1_), 1.0);
  S_ = R_;
  double* S = S_.data();
  if (first_whole != b0) {
    const long last = b0 == bk ? k : block_start(b0 + 1) - 1;
    for (long j = w0; j <= last; ++j) add_term(slot_of_period(j), S);
  }
  if (first_whole <= bk) add_lower(S, block_.data(), 1.0);
  eig_.compute(S_, Eigen::EigenvaluesOnly);
  now_ = eig_.eigenvalues()[0];
}

void ExcitationReport::add(long k) {
  if (!active_ || !filter_) return;
  add(k, filter_->W());
}

void ExcitationReport::add(long k, const Mat& W) {
  if (!active_ || k >= N_) return;
  Wt_ = W.transpose();
  const long b = block_of(k);
  if (k == block_start(b)) block_.setZero();
  add_term(Wt_.data(), block_.data());
  std::copy(Wt_.data(), Wt_.data() + n_ * p_, slot_of_period(k));
  // Logged over [max(0, t − T_w), t]; the metric counts full windows only. λ_min is evaluated
  // every stride_ periods, at the first full window and at the end, and held in between.
  if (k % stride_ == 0 || k + 1 == Nw_ || k + 1 == N_) {
    evaluate(k);
    if (k + 1 >= Nw_) min_ = std::isnan(min_) ? now_ : std::min(min_, now_);
  }
  if (k + 1 == block_start(b + 1)) {  // the block is complete
    std::copy(block_.data(), block_.data() + p_ * p_, slot_of_block(b));
  }
}

}  // namespace cadapt::detail
