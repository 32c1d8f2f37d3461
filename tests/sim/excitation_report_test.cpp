// The persistent-excitation report's window sum S_k = Σ W_jᵀ W_j T_s (blocks of stride periods,
// src/sim/excitation_report.hpp) against the sum formed directly from every period of the window,
// for windows that are and are not a multiple of the stride, shorter than it, longer than the run.

#include "../../src/sim/excitation_report.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>
#include <vector>

namespace cadapt {
namespace {

struct Case {
  int n, p;
  double window;  // [s]
  long N;
};

void check(const Case& c) {
  const double Ts = 1e-3;
  detail::ExcitationReport report(c.n, c.p, Ts, c.window, c.N);
  const long Nw = std::clamp(std::lround(c.window / Ts), 1L, c.N + 1);
  const long stride = report.stride();
  std::mt19937_64 rng(static_cast<unsigned>(c.p * 1000 + c.N));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Mat> Ws;
  double min_direct = std::numeric_limits<double>::quiet_NaN();
  int evaluations = 0;
  for (long k = 0; k < c.N; ++k) {
    // Slowly varying W with a random walk, as a filter output would be.
    Mat W = Ws.empty() ? Mat(Mat::Zero(c.n, c.p)) : Ws.back();
    for (int i = 0; i < W.size(); ++i) W.data()[i] += 0.1 * normal(rng);
    Ws.push_back(W);
    report.add(k, W);
    if (k % stride == 0 || k + 1 == Nw || k + 1 == c.N) {
      Mat S = Mat::Zero(c.p, c.p);
      for (long j = std::max(0L, k - Nw + 1); j <= k; ++j) S += Ws[j].transpose() * Ws[j] * Ts;
      const Mat got = report.window_sum().triangularView<Eigen::Lower>();
      const Mat want = S.triangularView<Eigen::Lower>();
      ASSERT_LE((got - want).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + want.cwiseAbs().maxCoeff()))
          << "p " << c.p << " window " << Nw << " stride " << stride << " period " << k;
      const double lmin =
          Eigen::SelfAdjointEigenSolver<Mat>(S, Eigen::EigenvaluesOnly).eigenvalues()[0];
      EXPECT_NEAR(report.now(), lmin, 1e-10 * (1.0 + S.norm()));
      if (k + 1 >= Nw) min_direct = std::isnan(min_direct) ? lmin : std::min(min_direct, lmin);
      ++evaluations;
    }
  }
  EXPECT_GT(evaluations, 1);
  if (std::isnan(min_direct)) {
    EXPECT_TRUE(std::isnan(report.min()));
  } else {
    EXPECT_NEAR(report.min(), min_direct, 1e-10 * (1.0 + std::abs(min_direct)));
  }
}

TEST(ExcitationReport, WindowSumEqualsTheDirectSum) {
  // p ≤ 24: stride 10; p = 30: stride 20; p = 48: stride 80.
  for (const Case& c : {Case{2, 4, 0.095, 400}, Case{2, 4, 0.1, 401}, Case{2, 4, 0.003, 57},
                        Case{2, 4, 1.0, 300}, Case{3, 30, 0.137, 523}, Case{7, 48, 0.3, 1003},
                        Case{7, 48, 0.05, 409}, Case{7, 48, 0.4, 400}}) {
    check(c);
  }
}

}  // namespace
}  // namespace cadapt
