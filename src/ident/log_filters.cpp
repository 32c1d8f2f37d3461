// The zero-phase low-pass and the positions' central difference of a log, segment by segment
// (docs/identification.md, "Signals"). Split from log_data.cpp.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cadapt/ident/log_data.hpp"

namespace cadapt {

void zero_phase_lowpass(Mat& x, const std::vector<long>& segment_starts, double T, double cutoff) {
  if (!(cutoff > 0.0)) return;
  if (!(cutoff * T < 0.5)) {
    throw std::invalid_argument(
        fmt::format("low-pass cutoff {:g} Hz: not below the Nyquist frequency {:g} Hz of the log",
                    cutoff, 0.5 / T));
  }
  // Second-order Butterworth by the bilinear transform, prewarped to `cutoff`.
  const double k = std::tan(std::numbers::pi * cutoff * T), r2 = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + r2 * k + k * k);
  const double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - r2 * k + k * k) * norm;
  const long K = x.cols();
  for (std::size_t s = 0; s < segment_starts.size(); ++s) {
    const long b = segment_starts[s];
    const long e = s + 1 < segment_starts.size() ? segment_starts[s + 1] : K;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const auto pass = [&](long from, long to, long step) {
        double x1 = x(i, from), x2 = x1, y1 = x1, y2 = x1;  // at rest at the first value
        for (long j = from; j != to; j += step) {
          const double in = x(i, j);
          const double out = b0 * in + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
          x2 = x1, x1 = in, y2 = y1, y1 = out;
          x(i, j) = out;
        }
      };
      pass(b, e, 1);
      pass(e - 1, b - 1, -1);
    }
  }
}

void differentiate_positions(LogData& log, double cutoff) {
  const Eigen::Index K = log.num_samples();
  const double T = log.sample_time;
  Mat v(log.q.rows(), K);
  // Each segment on its own (a gap between segments is not differentiated across).
  for (std::size_t s = 0; s < log.segment_starts.size(); ++s) {
    const long b = log.segment_starts[s];
    const long e = s + 1 < log.segment_starts.size() ? log.segment_starts[s + 1] : K;
    if (e - b < 2) {
      v.col(b).setZero();
      continue;
    }
    v.col(b) = (log.q.col(b + 1) - log.q.col(b)) / T;
    v.col(e - 1) = (log.q.col(e - 1) - log.q.col(e - 2)) / T;
    for (Eigen::Index k = b + 1; k + 1 < e; ++k)
      v.col(k) = (log.q.col(k + 1) - log.q.col(k - 1)) / (2 * T);
    if (cutoff > 0.0) {
      const double a = std::exp(-2.0 * std::numbers::pi * cutoff * T);
      for (Eigen::Index k = b + 1; k < e; ++k) v.col(k) = a * v.col(k - 1) + (1.0 - a) * v.col(k);
      for (Eigen::Index k = e - 1; k-- > b;) v.col(k) = a * v.col(k + 1) + (1.0 - a) * v.col(k);
    }
  }
  log.dq = v;
  log.velocity_prefix = "d(" + log.position_prefix + ")";
}

}  // namespace cadapt
