// The stop flag of identify() and excite() (what SIGINT/SIGTERM set in `cadapt identify` and
// `cadapt excite`): set, the computation ends with StopRequested; present but never set, the
// result is the one without a flag, bit for bit.

#include <gtest/gtest.h>

#include <atomic>

#include "cadapt/ident/excite.hpp"
#include "cadapt/ident/identify.hpp"
#include "ident_support.hpp"

namespace cadapt::test {
namespace {

class StopRequest : public TempDirTest {
 protected:
  std::shared_ptr<const RobotModel> model_ = make_robot(Config{}).controller;
};

TEST_F(StopRequest, IdentifyEndsWithStopRequestedAndIsUnchangedWithoutOne) {
  synthetic_log(dir_ / "log.csv", 5.0, 1e-3, 0.6);
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  const IdentificationResult plain = identify(log, *model_);
  std::atomic<bool> stop{false};
  IdentifyOptions o;
  o.stop_request = &stop;
  const IdentificationResult flagged = identify(log, *model_, o);
  EXPECT_EQ(flagged.x, plain.x);
  EXPECT_EQ(predict(log, *model_, flagged, o).rms, predict(log, *model_, plain).rms);
  stop = true;
  EXPECT_THROW(identify(log, *model_, o), StopRequested);
  EXPECT_THROW(predict(log, *model_, plain, o), StopRequested);
}

TEST_F(StopRequest, ExciteEndsWithStopRequestedAndIsUnchangedWithoutOne) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const SmoothMultisineParameters start = paper_trajectory_parameters();
  ExcitationLimits l;
  l.q_min = Vec::Constant(2, -3.0);
  l.q_max = Vec::Constant(2, 3.0);
  l.dq_max = Vec::Constant(2, 10.0);
  l.ddq_max = trajectory_bounds(as_multisine(start)).ddq_max;
  ExciteOptions o;
  o.duration = 5.0;
  o.sample_time = 0.02;
  o.max_evaluations = 30;
  const ExciteResult plain = excite(*model_, start, l, o);
  std::atomic<bool> stop{false};
  o.stop_request = &stop;
  const ExciteResult flagged = excite(*model_, start, l, o);
  EXPECT_EQ(flagged.condition_optimized, plain.condition_optimized);
  EXPECT_EQ(flagged.optimized.harmonic_amplitude, plain.optimized.harmonic_amplitude);
  EXPECT_EQ(flagged.evaluations, plain.evaluations);
  stop = true;
  EXPECT_THROW(excite(*model_, start, l, o), StopRequested);
}

}  // namespace
}  // namespace cadapt::test
