#pragma once
// The stacked regression of offline identification (docs/identification.md): the log through
// the controller's SwappingFilter, sample by sample, and the per-joint triangular factors the
// least-squares steps work on.

#include <memory>

#include "cadapt/control/swapping_filter.hpp"
#include "cadapt/ident/identify.hpp"

namespace cadapt::detail {

/// Where each unknown sits: θ (p), then Coulomb (n; or n for q̇ ≥ 0 and n for q̇ < 0), then
/// viscous (n).
struct UnknownLayout {
  int n = 0, p = 0;
  bool asymmetric = false;
  bool offsets = false;  ///< Per-joint torque offsets (sensor bias) after the viscous ones.
  int size() const { return p + (asymmetric ? 3 : 2) * n + (offsets ? n : 0); }
  int coulomb(int i) const { return p + i; }          ///< θ_C,i (or θ_C+,i).
  int coulomb_neg(int i) const { return p + n + i; }  ///< θ_C−,i (asymmetric only).
  int viscous(int i) const { return p + (asymmetric ? 2 : 1) * n + i; }
  int offset(int i) const { return p + (asymmetric ? 3 : 2) * n + i; }  ///< offsets only.
  /// Names: the model's parameter names, then fc1…, (fc_pos1…, fc_neg1…), fv1…
  /// (tau_offset1…).
  std::vector<std::string> names(const RobotModel& model) const;
};

/// The settling time of IdentifyOptions [s]: `settle`, or 5/λ_f when it is < 0.
double settle_time(const IdentifyOptions& options);

/// settle_samples() never exceeds this (or a NaN settling gives it): more than any log has.
inline constexpr double kSettleSamplesCap = 1e15;

/// The settling time of IdentifyOptions in samples of `dt`, at most kSettleSamplesCap.
long settle_samples(const IdentifyOptions& options, double dt);

/// Samples of `log` stacked with a settling of `first` samples at the start of each segment.
long stacked_samples(const LogData& log, long first);

/// Runs the log through the swapping filter and gives the n regression rows of each sample:
/// row i is [W(i,:), W_C(i) or (W_C+(i), W_C−(i)) at the joint's Coulomb columns, W_v(i) at its
/// viscous column] and y(i).
class RegressionStream {
 public:
  RegressionStream(const LogData& log, const RobotModel& model, const IdentifyOptions& options);
  /// Advances the filters to sample k (call with k = 0, 1, … in order). Afterwards rows()
  /// and y() hold sample k.
  void step(long k);
  /// Whether sample k (the last one stepped) is stacked: not in the settling time of its
  /// segment (each segment's filters start afresh at its first sample).
  bool stacked(long k) const { return k - segment_begin_ >= first_; }
  /// The regression rows of the current sample (n × P).
  const Mat& rows() const { return A_; }
  /// The filtered torque of the current sample (n) [N·m].
  const Vec& y() const { return filter_.y(); }
  const UnknownLayout& layout() const { return layout_; }
  /// Y_p and Y_h of the current sample (n × p).
  const Mat& momentum() const { return Yp_; }
  const Mat& remainder() const { return Yh_; }

 private:
  const LogData& log_;
  const RobotModel& model_;
  std::unique_ptr<ModelData> data_;
  UnknownLayout layout_;
  SwappingFilter filter_;
  std::unique_ptr<SwappingFilter> positive_;  // fed max(q̇, 0): W_C+ (asymmetric only)
  long first_ = 0;
  long segment_begin_ = 0;                           // first sample of the segment of the last step
  const std::atomic<bool>* stop_request_ = nullptr;  // IdentifyOptions::stop_request
  Mat Yp_, Yh_, A_;
  Vec x_pos_, zero_;
  double offset_column_ = 0.0;  // F[1] since the segment's start (offsets)
};

/// The upper-triangular factor R of a tall matrix given row by row, by blocks of Householder
/// QR: R is (c × c) with c the row length, and RᵀR equals the sum of the rows' outer products.
class TriangularAccumulator {
 public:
  explicit TriangularAccumulator(int columns, int block_rows = 512);
  /// Appends one row (c values).
  void add(const double* row);
  /// R (c × c) of every row so far.
  Mat factor();

 private:
  void flush();
  int c_;
  Mat block_, R_;
  int used_ = 0;
};

/// A least-squares solution in column-scaled coordinates, truncated at a relative singular
/// value tolerance.
struct ScaledSolution {
  Vec x;                ///< Minimum-norm (in scaled coordinates) solution (P).
  Vec scale;            ///< D: column j multiplied by scale[j] has unit norm (P).
  Vec singular_values;  ///< Of R D, largest first.
  Mat V;                ///< Right singular vectors of R D (P × P), columns in that order.
  int rank = 0;         ///< Singular values above tolerance × the largest.
  /// H⁺ = D V_r Σ_r⁻² V_rᵀ D, the pseudo-inverse of RᵀR on its well-determined part (P × P).
  Mat information_inverse() const;
};

/// Solves min ‖R x − z‖ (R: P × P upper triangular, z: P).
ScaledSolution solve_scaled(const Mat& R, const Vec& z, double rank_tolerance);

/// Stacks the n factors [R_i | z_i; 0 | ρ_i] ((P+1) × (P+1)) with row weights 1/σ_i and returns
/// the combined (P+1) × (P+1) factor.
Mat combine(const std::vector<Mat>& factors, const Vec& inv_sigma);

}  // namespace cadapt::detail
