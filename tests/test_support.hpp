#pragma once
// Helpers shared by the tests: seeded random states and matrix comparison with a clear message.

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>

#include "cadapt/types.hpp"

namespace cadapt::test {

/// Seed of every random generator in the tests; override with CADAPT_TEST_SEED.
inline unsigned seed() {
  const char* s = std::getenv("CADAPT_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20250237u;
}

/// Number of random cases of property tests; override with CADAPT_TEST_CASES.
inline int cases(int fallback = 200) {
  const char* s = std::getenv("CADAPT_TEST_CASES");
  return s ? std::atoi(s) : fallback;
}

/// Uniform random vector in [lo, hi]^n.
inline Vec uniform(std::mt19937_64& rng, Eigen::Index n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vec v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

/// Max-norm of the difference, for EXPECT_LE(max_abs_diff(a, b), tol).
inline double max_abs_diff(const Mat& a, const Mat& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace cadapt::test
