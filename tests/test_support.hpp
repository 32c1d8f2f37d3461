#pragma once
// Helpers shared by the tests: seeded random states and matrix comparison with a clear message.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cadapt/types.hpp"

namespace cadapt::test {

/// The whole content of a file ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The names in `folder` (not recursive), sorted; `except` (a path in it) left out.
inline std::vector<std::string> folder_names(const std::filesystem::path& folder,
                                             const std::filesystem::path& except = {}) {
  std::vector<std::string> v;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    if (e.path() != except) v.push_back(e.path().filename().string());
  }
  std::sort(v.begin(), v.end());
  return v;
}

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

/// A stand-in `gnuplot` at `bin/gnuplot` (bin created) that runs `body`, a sh script: its
/// first argument ($1) is the script cadapt asks it to run, its working folder the figures'.
inline std::filesystem::path fake_gnuplot(const std::filesystem::path& bin,
                                          const std::string& body) {
  std::filesystem::create_directories(bin);
  std::ofstream(bin / "gnuplot") << "#!/bin/sh\n" << body << "\n";
  std::filesystem::permissions(bin / "gnuplot", std::filesystem::perms::owner_all);
  return bin;
}

/// sh commands that run `action` for every file the script $1 asks for (its `set output
/// '<name>'` lines), with the name in $f. Only sh's builtins: PATH may hold the stand-in alone.
inline std::string for_each_figure(const std::string& action) {
  return R"(while IFS= read -r line; do case "$line" in "set output '"*"'") )"
         R"(f=${line#"set output '"}; f=${f%"'"}; )" +
         action + ";; esac; done < \"$1\"";
}

/// The action for for_each_figure that draws the smallest complete figure: a PNG's signature
/// and IEND chunk, or an SVG's closing tag.
inline const std::string kDrawFigure =
    R"(case "$f" in *.png) printf '\211PNG\r\n\032\n\000\000\000\000IEND\256B`\202' > "$f";; )"
    R"(*) printf '<svg>\n</svg>\n' > "$f";; esac)";

}  // namespace cadapt::test
