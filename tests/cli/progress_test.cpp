// The progress of long commands (apps/cadapt/progress.cpp) on a fake clock: nothing in the first
// second, one line every five seconds when not on a terminal, a bar redrawn in place on one, and
// the time left from the rate so far.

#include "progress.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cadapt::app {
namespace {

struct Fake {
  double t = 0.0;
  std::vector<std::string> out;
  std::function<void(double)> make(bool terminal) {
    return make_progress(
        "work", terminal, [this] { return t; }, [this](const std::string& s) { out.push_back(s); });
  }
};

TEST(Progress, ACommandDoneWithinTheFirstSecondPrintsNothing) {
  Fake f;
  auto p = f.make(false);
  for (double x : {0.0, 0.3, 0.9}) {
    f.t = x;
    p(x);
  }
  f.t = 0.95;
  p(1.0);
  EXPECT_TRUE(f.out.empty());
}

TEST(Progress, NotOnATerminalOneLineEveryFiveSecondsAndOneAtTheEnd) {
  Fake f;
  auto p = f.make(false);
  // 20 s of work told 10 times a second.
  for (int k = 0; k <= 200; ++k) {
    f.t = 0.1 * k;
    p(k / 200.0);
  }
  ASSERT_EQ(f.out.size(), 5u);  // at 1, 6, 11, 16 s and the end
  EXPECT_EQ(f.out[0], "work:   5% (19 s left, 1 s so far)\n");
  EXPECT_EQ(f.out[1], "work:  30% (14 s left, 6 s so far)\n");
  EXPECT_EQ(f.out.back(), "work: 100% (done, 20 s so far)\n");
  p(1.0);  // after the end: nothing more
  EXPECT_EQ(f.out.size(), 5u);
}

TEST(Progress, AtZeroFractionNoTimeLeftIsGuessed) {
  Fake f;
  auto p = f.make(false);
  f.t = 2.0;
  p(0.0);
  ASSERT_EQ(f.out.size(), 1u);
  EXPECT_EQ(f.out[0], "work:   0% (2 s so far)\n");
}

TEST(Progress, OnATerminalABarRedrawnInPlaceEndingTheLine) {
  Fake f;
  auto p = f.make(true);
  f.t = 30.0;
  p(0.25);  // 90 s left
  f.t = 120.0;
  p(1.0);
  ASSERT_EQ(f.out.size(), 2u);
  EXPECT_EQ(f.out[0].front(), '\r');
  EXPECT_NE(f.out[0].find("[#######......................."), std::string::npos) << f.out[0];
  EXPECT_NE(f.out[0].find(" 25%  1 min 30 s left"), std::string::npos) << f.out[0];
  EXPECT_EQ(f.out[0].find('\n'), std::string::npos);
  EXPECT_EQ(f.out[1].back(), '\n');
  EXPECT_NE(f.out[1].find("100%  done"), std::string::npos) << f.out[1];
}

TEST(Progress, QuietIsNoFunctionAtAll) {
  EXPECT_FALSE(static_cast<bool>(command_progress("x", true)));
}

}  // namespace
}  // namespace cadapt::app
