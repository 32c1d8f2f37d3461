// Irregular logs on the controller's grid (docs/identification.md, "Time base"): the nominal
// period, every row's slot, stale rows and groups, gaps, segments. Split from log_data.cpp.

#include "ident/log_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cadapt/ident/log_data.hpp"

namespace cadapt::detail {
namespace {

bool same(const Mat& m, Eigen::Index a, Eigen::Index b) { return m.col(a) == m.col(b); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Replaces the values of `m` at the columns flagged `stale` by the linear interpolation (in
// grid slots) of the nearest unflagged columns before and after within the same segment; a run
// of flagged columns at a segment's end keeps the last fresh value.
void repair_stale(Mat& m, const std::vector<char>& stale, const std::vector<long>& slot,
                  const std::vector<long>& segment_of) {
  const auto J = static_cast<long>(stale.size());
  long j = 0;
  while (j < J) {
    if (!stale[static_cast<std::size_t>(j)]) {
      ++j;
      continue;
    }
    long e = j;
    while (e < J && stale[static_cast<std::size_t>(e)]) ++e;
    const long a = j - 1;  // fresh before (j ≥ 1: row 0 is never stale)
    const auto sa = static_cast<std::size_t>(a);
    const bool next = e < J && segment_of[static_cast<std::size_t>(e)] == segment_of[sa];
    for (long r = j; r < e; ++r) {
      const auto sr = static_cast<std::size_t>(r);
      if (segment_of[sr] != segment_of[sa] || !next) {
        m.col(r) = m.col(a);
        continue;
      }
      const auto se = static_cast<std::size_t>(e);
      const double w =
          static_cast<double>(slot[sr] - slot[sa]) / static_cast<double>(slot[se] - slot[sa]);
      m.col(r) = (1.0 - w) * m.col(a) + w * m.col(e);
    }
    j = e;
  }
}

// Puts the rows of `log` (t, q, dq, tau as read) on the grid of their nominal period
// (docs/identification.md, "Time base").
void place_on_grid(const std::string& file, LogData& log, const TimeBaseOptions& opt) {
  const Vec& s = log.t;
  const Eigen::Index K = s.size();
  TimeBase& tb = log.time_base;
  tb = TimeBase{};
  tb.rows = K;
  tb.max_fill = opt.max_fill;
  // Stale rows: every value read equals the previous row's (a re-read of the same sample).
  std::vector<char> full(static_cast<std::size_t>(K), 0);
  for (Eigen::Index k = 1; k < K; ++k) {
    full[static_cast<std::size_t>(k)] =
        same(log.q, k, k - 1) && same(log.dq, k, k - 1) && same(log.tau, k, k - 1);
  }
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < K; ++k) {
    if (!full[static_cast<std::size_t>(k)]) kept.push_back(k);
  }
  tb.stale_rows = K - static_cast<long>(kept.size());
  if (kept.size() < 3) {  // an arm at rest all along, or a hostile file: no time base to find
    throw LogError(fmt::format(
        "{}: {} of {} rows repeat the previous row in every value; {} left, at least 3 are "
        "needed to find the sample time",
        file, tb.stale_rows, K, kept.size()));
  }
  std::vector<double> spacing;
  for (std::size_t j = 1; j < kept.size(); ++j) spacing.push_back(s[kept[j]] - s[kept[j - 1]]);
  // A first period: the mean of the spacings within half a period of their median (refined
  // below from the rows the motion places).
  const double spacing_median = median(spacing);
  double T0 = 0.0;
  long one_period = 0;
  for (const double d : spacing) {
    if (d > 0.5 * spacing_median && d < 1.5 * spacing_median) T0 += d, ++one_period;
  }
  T0 = one_period > 0 ? T0 / static_cast<double>(one_period) : spacing_median;
  tb.stamp_median = spacing_median;
  // The position resolution: the smallest nonzero step of any joint.
  double resolution = std::numeric_limits<double>::infinity();
  for (std::size_t j = 1; j < kept.size(); ++j) {
    const Vec d = (log.q.col(kept[j]) - log.q.col(kept[j - 1])).cwiseAbs();
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      if (d[i] > 0.0) resolution = std::min(resolution, d[i]);
    }
  }
  if (!std::isfinite(resolution)) resolution = 0.0;
  // A group repeated alone: positions that cannot have stayed (the velocity moves them more
  // than two resolution steps in a period), velocities or torques not all zero.
  const auto J = static_cast<long>(kept.size());
  std::vector<char> sq(static_cast<std::size_t>(J), 0), sdq = sq, stau = sq;
  for (long j = 1; j < J; ++j) {
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const auto sj = static_cast<std::size_t>(j);
    const double speed = log.dq.col(b).cwiseAbs().maxCoeff();
    sq[sj] = same(log.q, a, b) && speed * T0 > 2.0 * resolution && speed > 0.0;
    sdq[sj] = same(log.dq, a, b) && !log.dq.col(b).isZero(0.0);
    stau[sj] = same(log.tau, a, b) && !log.tau.col(b).isZero(0.0);
  }
  for (long j = 0; j < J; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    tb.stale_q += sq[sj];
    tb.stale_dq += sdq[sj];
    tb.stale_tau += stau[sj];
  }
  // The slot of each kept row: the number of periods from its predecessor as Δq / q̇ gives it
  // (trapezoidal: Δq = T m (q̇_a + q̇_b)/2, the median over the joints moving at least a quarter
  // of the fastest one's speed), when that is within 0.25 of a whole number and within 0.75 of
  // the stamps' (fractional) count; else the stamps' count, rounded.
  // The velocity's noise per joint, robustly: the median |second difference| of white noise of
  // σ is 0.6745 √6 σ.
  Vec noise = Vec::Zero(log.dq.rows());
  if (J >= 3) {
    for (Eigen::Index i = 0; i < noise.size(); ++i) {
      std::vector<double> d2;
      for (long j = 2; j < J; ++j) {
        d2.push_back(std::abs(log.dq(i, kept[static_cast<std::size_t>(j)]) -
                              2.0 * log.dq(i, kept[static_cast<std::size_t>(j - 1)]) +
                              log.dq(i, kept[static_cast<std::size_t>(j - 2)])));
      }
      noise[i] = median(d2) / (0.6745 * std::sqrt(6.0));
    }
  }
  // The periods from row j − 1 to row j as the motion gives them (0: not decisive): Δq = m T
  // (q̇_a + q̇_b)/2 (trapezoidal), the median over the joints fast enough for it to be within a
  // few % despite the velocity's noise and the positions' resolution, within 0.25 of a whole m.
  const auto motion_periods = [&](long j) -> long {
    if (sq[static_cast<std::size_t>(j)] || sq[static_cast<std::size_t>(j - 1)]) return 0;
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const Vec v = 0.5 * (log.dq.col(a) + log.dq.col(b));
    const double fastest = v.cwiseAbs().maxCoeff();
    if (!(fastest * T0 > std::max(20.0 * resolution, 1e-9))) return 0;
    std::vector<double> ratio;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) >= 0.25 * fastest && std::abs(v[i]) >= 10.0 * noise[i] &&
          std::abs(v[i]) * T0 >= 20.0 * resolution) {
        ratio.push_back((log.q(i, b) - log.q(i, a)) / (v[i] * T0));
      }
    }
    if (ratio.empty()) return 0;
    const double r = median(ratio);
    if (!(r < 1e9)) return 0;  // bounded before lround (a huge ratio is no slot count)
    const long mr = std::lround(r);
    return mr >= 1 && std::abs(r - static_cast<double>(mr)) <= 0.25 ? mr : 0;
  };
  // The period from the rows the motion places (Σ Δt / Σ m: unbiased by missed samples, which a
  // mean of the stamps' spacings is not), then the motion's m again with it.
  {
    double sum_dt = 0.0;
    long sum_m = 0;
    for (long j = 1; j < J; ++j) {
      const long mr = motion_periods(j);
      if (mr == 0) continue;
      sum_dt += s[kept[static_cast<std::size_t>(j)]] - s[kept[static_cast<std::size_t>(j - 1)]];
      sum_m += mr;
    }
    if (sum_m > J / 4) T0 = sum_dt / static_cast<double>(sum_m);
  }
  std::vector<long> slot(static_cast<std::size_t>(J), 0), segment_of(slot);
  long segment = 0;
  constexpr std::size_t kWindow = 256;
  std::vector<double> window{s[kept[0]]};  // stamp − slot · T0 of the last kWindow rows
  double window_sum = s[kept[0]];
  for (long j = 1; j < J; ++j) {
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const double dt = s[b] - s[a];
    // The stamps' slot: against the grid line of the last kWindow rows (their mean of stamp −
    // slot · T0), which averages a logger's jitter out and follows a slow drift of its clock.
    const double anchor = window_sum / static_cast<double>(window.size());
    const double stamp_periods =
        (s[b] - anchor) / T0 - static_cast<double>(slot[static_cast<std::size_t>(j - 1)]);
    // Bounded before lround (a stamp gap of 1e300 s would overflow it): any gap above 1e9
    // periods is a gap, split below like any other.
    const long m_stamp = std::max<long>(1, std::lround(std::min(stamp_periods, 1e9)));
    long m = m_stamp;
    const long mr = motion_periods(j);
    if (mr > 0 && std::abs(static_cast<double>(mr) - stamp_periods) < 0.75) {
      m = mr;
      ++tb.slots_from_motion;
      if (mr != m_stamp) ++tb.slot_disagreements;
    }
    tb.longest_gap = std::max(tb.longest_gap, dt);
    if (m - 1 > opt.max_fill) {
      ++segment;
      ++tb.gaps;
    } else {
      tb.filled += m - 1;
    }
    slot[static_cast<std::size_t>(j)] = slot[static_cast<std::size_t>(j - 1)] + m;
    segment_of[static_cast<std::size_t>(j)] = segment;
    const double offset = s[b] - T0 * static_cast<double>(slot[static_cast<std::size_t>(j)]);
    if (window.size() == kWindow) {
      window_sum -= window[static_cast<std::size_t>(j) % kWindow];
      window[static_cast<std::size_t>(j) % kWindow] = offset;
    } else {
      window.push_back(offset);
    }
    window_sum += offset;
  }
  // The period: the least-squares line of the stamps over the slots (the logger's measure of
  // the robot's clock), and the stamps' jitter about it.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (long j = 0; j < J; ++j) {
    const double x = static_cast<double>(slot[static_cast<std::size_t>(j)]);
    const double y = s[kept[static_cast<std::size_t>(j)]] - s[kept[0]];
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double Jd = static_cast<double>(J);
  const double T = (Jd * sxy - sx * sy) / (Jd * sxx - sx * sx);
  const double t0 = s[kept[0]] + (sy - T * sx) / Jd;
  tb.period = T;
  double ss = 0;
  for (long j = 0; j < J; ++j) {
    const double e = s[kept[static_cast<std::size_t>(j)]] -
                     (t0 + T * static_cast<double>(slot[static_cast<std::size_t>(j)]));
    ss += e * e;
    tb.jitter_max = std::max(tb.jitter_max, std::abs(e));
  }
  tb.jitter_rms = std::sqrt(ss / Jd);
  // The stale groups repaired on the kept rows, then the grid filled.
  Mat q(log.q.rows(), J), dq(q.rows(), J), tau(q.rows(), J);
  for (long j = 0; j < J; ++j) {
    q.col(j) = log.q.col(kept[static_cast<std::size_t>(j)]);
    dq.col(j) = log.dq.col(kept[static_cast<std::size_t>(j)]);
    tau.col(j) = log.tau.col(kept[static_cast<std::size_t>(j)]);
  }
  repair_stale(q, sq, slot, segment_of);
  repair_stale(dq, sdq, slot, segment_of);
  repair_stale(tau, stau, slot, segment_of);
  const long total = J + tb.filled;
  log.t.resize(total);
  log.q.resize(q.rows(), total);
  log.dq.resize(q.rows(), total);
  log.tau.resize(q.rows(), total);
  log.segment_starts.clear();
  long k = 0;
  for (long j = 0; j < J; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    if (j == 0 || segment_of[sj] != segment_of[sj - 1]) {
      log.segment_starts.push_back(k);
    } else {
      // Missing samples between j − 1 and j: linear in the slot.
      const long m = slot[sj] - slot[sj - 1];
      for (long f = 1; f < m; ++f, ++k) {
        const double w = static_cast<double>(f) / static_cast<double>(m);
        log.t[k] = t0 + T * static_cast<double>(slot[sj - 1] + f);
        log.q.col(k) = (1.0 - w) * q.col(j - 1) + w * q.col(j);
        log.dq.col(k) = (1.0 - w) * dq.col(j - 1) + w * dq.col(j);
        log.tau.col(k) = (1.0 - w) * tau.col(j - 1) + w * tau.col(j);
      }
    }
    log.t[k] = t0 + T * static_cast<double>(slot[sj]);
    log.q.col(k) = q.col(j);
    log.dq.col(k) = dq.col(j);
    log.tau.col(k) = tau.col(j);
    ++k;
  }
  log.sample_time = T;
}

// The regular case as before: one spacing to 1e-4 relative and nothing stale; otherwise the grid.
}  // namespace

void build_time_base(const std::string& file, LogData& log, const TimeBaseOptions& opt) {
  const Eigen::Index K = log.t.size();
  const double dt = (log.t[K - 1] - log.t[0]) / static_cast<double>(K - 1);
  bool regular = true;
  for (Eigen::Index k = 1; k < K && regular; ++k) {
    const double step = log.t[k] - log.t[k - 1];
    regular = std::abs(step - dt) <= 1e-4 * dt;
    regular =
        regular && !(same(log.q, k, k - 1) && same(log.dq, k, k - 1) && same(log.tau, k, k - 1));
  }
  if (regular) {
    log.sample_time = dt;
    log.segment_starts = {0};
    log.time_base = TimeBase{};
    log.time_base.rows = K;
    log.time_base.period = dt;
    log.time_base.stamp_median = dt;
    log.time_base.longest_gap = dt;
    log.time_base.max_fill = opt.max_fill;
    return;
  }
  place_on_grid(file, log, opt);
  log.time_base.regular = false;
}

}  // namespace cadapt::detail
