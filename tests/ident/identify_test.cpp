// identify() against the truth: the twin's θ* and friction (docs/theory.md §2.4) from synthetic
// and simulated logs, the standard deviations against the actual errors, rank deficiency named,
// prediction of a second log.

#include "cadapt/ident/identify.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cadapt/ident/report.hpp"
#include "ident_support.hpp"

namespace cadapt::test {
namespace {

class IdentifyTest : public TempDirTest {
 protected:
  std::shared_ptr<const RobotModel> model_ = make_robot(Config{}).controller;
  IdentifyOptions asymmetric() const {
    IdentifyOptions o;
    o.asymmetric_coulomb = true;
    return o;
  }
};

// The paper friction's levels, in the asymmetric layout: fc_pos, fc_neg, fv.
const double kFcPos[] = {7.0, 1.7}, kFcNeg[] = {6.0, 1.4}, kFv[] = {2.3, 0.18};

TEST_F(IdentifyTest, RecoversTheTruthFromAnExactSyntheticLog) {
  synthetic_log(dir_ / "log.csv", 20.0, 1e-3, 0.6);
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  EXPECT_EQ(log.position_prefix, "q");  // no qm columns
  const IdentificationResult r = identify(log, *model_, asymmetric());
  const Vec truth = twin_theta();
  EXPECT_EQ(r.rank, 10);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  for (int j = 0; j < 4; ++j) {
    // The filter's sampling error of §6.4 (first-order hold at 1 ms) is all that is left.
    EXPECT_NEAR(r.theta[j], truth[j], 3e-4 * std::abs(truth[j])) << "theta" << j + 1;
    EXPECT_LT(r.theta_std[j], 1e-4 * std::abs(truth[j]));
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(r.fc_pos[i], kFcPos[i], 1e-3 * kFcPos[i]) << i;
    EXPECT_NEAR(r.fc_neg[i], kFcNeg[i], 1e-3 * kFcNeg[i]) << i;
    EXPECT_NEAR(r.fv[i], kFv[i], 1e-3 * kFv[i]) << i;
    EXPECT_NEAR(r.fc[i], 0.5 * (kFcPos[i] + kFcNeg[i]), 1e-3 * kFcPos[i]);
  }
  EXPECT_LT(r.residual_rms.maxCoeff(), 2e-3);  // N m, against torques of tens of N m
  EXPECT_GT(r.condition_number, 1.0);
  EXPECT_TRUE(std::isfinite(r.condition_number));
}

TEST_F(IdentifyTest, NamesTheParametersOfAJointThatNeverMoves) {
  synthetic_log(dir_ / "log.csv", 10.0, 1e-3, 0.0);
  const IdentificationResult r = identify(read_log(dir_ / "log.csv", 2, 4), *model_, asymmetric());
  // q2 ≡ 0: W_C2 = W_v2 = 0; the rigid-body columns stay independent (docs/identification.md).
  EXPECT_EQ(r.rank, 7);
  ASSERT_EQ(r.unexcited.size(), 3u);
  ASSERT_FALSE(r.warnings.empty());
  const std::string& w = r.warnings.front();
  EXPECT_NE(w.find("rank deficient"), std::string::npos) << w;
  for (const char* name : {"fc_pos2", "fc_neg2", "fv2"}) {
    EXPECT_NE(w.find(name), std::string::npos) << name << ": " << w;
  }
  for (const auto& p : r.parameters) {
    const bool joint2_friction = p.name == "fc_pos2" || p.name == "fc_neg2" || p.name == "fv2";
    EXPECT_EQ(p.excited, !joint2_friction) << p.name;
    if (joint2_friction) {
      EXPECT_TRUE(std::isnan(p.std)) << p.name;
    }
  }
  for (int j = 0; j < 4; ++j) {  // still determined
    EXPECT_NEAR(r.theta[j], twin_theta()[j], 1e-3 * twin_theta()[j]) << j;
  }
}

TEST_F(IdentifyTest, SimulatedIdealSensorsRecoverTheTruth) {
  simulate_log(twin_config(30.0, true), dir_ / "log.csv");
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  EXPECT_EQ(log.position_prefix, "qm");
  ASSERT_EQ(log.theta_online.size(), 4);
  const IdentificationResult r = identify(log, *model_, asymmetric());
  const Vec truth = twin_theta();
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(r.theta[j], truth[j], 2e-3 * std::abs(truth[j])) << "theta" << j + 1;
    // Tighter than the online estimate after the same 30 s.
    EXPECT_LT(std::abs(r.theta[j] - truth[j]), std::abs(log.theta_online[j] - truth[j]))
        << "theta" << j + 1;
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(r.fc_pos[i], kFcPos[i], 0.02 * kFcPos[i]) << i;
    EXPECT_NEAR(r.fc_neg[i], kFcNeg[i], 0.02 * kFcNeg[i]) << i;
    EXPECT_NEAR(r.fv[i], kFv[i], 0.02 * kFv[i]) << i;
  }
}

// The twin's own sensors (quantized encoders, a 200 Hz causal velocity filter): with the zero-phase
// derivative of the positions the errors are within a few standard deviations; with the
// controller's lagging velocity they are not (the reason for the default of `cadapt identify`).
TEST_F(IdentifyTest, MeasuredLogHasTheTruthWithinAFewSigma) {
  simulate_log(twin_config(60.0, false), dir_ / "log.csv");
  LogData log = read_log(dir_ / "log.csv", 2, 4);
  const Vec truth = twin_theta();
  Vec all(10);
  all << truth, kFcPos[0], kFcPos[1], kFcNeg[0], kFcNeg[1], kFv[0], kFv[1];
  const IdentificationResult lagging = identify(log, *model_, asymmetric());
  differentiate_positions(log, 100.0);
  EXPECT_EQ(log.velocity_prefix, "d(qm)");
  const IdentificationResult r = identify(log, *model_, asymmetric());
  int within3 = 0;
  for (int j = 0; j < 10; ++j) {
    const ParameterEstimate& p = r.parameters[static_cast<std::size_t>(j)];
    ASSERT_TRUE(p.excited) << p.name;
    const double z = std::abs(p.value - all[j]) / p.std;
    EXPECT_LT(z, 6.0) << p.name << " = " << p.value << " +/- " << p.std;
    within3 += z < 3.0;
    EXPECT_LT(p.rel_std, 0.01) << p.name;
    EXPECT_LT(std::abs(p.value - all[j]), 5e-3 * std::abs(all[j])) << p.name;
  }
  EXPECT_GE(within3, 8);  // measured: 9 of 10 (docs/identification.md)
  // The causal velocity estimate lags by ~T/2 + 1/(2π 200 Hz): θ1 off by far more than its std.
  const ParameterEstimate& t1 = lagging.parameters[0];
  EXPECT_GT(std::abs(t1.value - truth[0]), 10.0 * t1.std) << t1.value << " +/- " << t1.std;
}

TEST_F(IdentifyTest, PredictsItsOwnLogWithTheResidualRmsAndASecondLogClosely) {
  synthetic_log(dir_ / "a.csv", 10.0, 1e-3, 0.6);
  simulate_log(twin_config(10.0, true), dir_ / "b.csv");
  const LogData a = read_log(dir_ / "a.csv", 2, 4);
  const IdentificationResult r = identify(a, *model_, asymmetric());
  const TorquePrediction self = predict(a, *model_, r, asymmetric());
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(self.rms[i], r.residual_rms[i], 1e-12);
  const TorquePrediction other = predict(read_log(dir_ / "b.csv", 2, 4), *model_, r);
  EXPECT_EQ(other.y.cols(), 10001 - 39);  // 10 s at 1 ms, the settling ⌈5/130 s⌉ left out
  // The simulated log's own fit reaches ~1e-3 N m; the synthetic log's parameters predict it to
  // within the second log's sampling error, far below its torque.
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(other.rms[i], 0.02) << i;
    EXPECT_GT(other.y.row(i).cwiseAbs().maxCoeff(), 1.0) << i;
  }
}

// The same code path on a URDF arm: the Panda's 48 base parameters and 14 friction coefficients
// from a 10 s run of configs/panda.yaml with the paper model as friction truth (§7.4: the model
// the fit assumes; the scenario's own sigmoid truth is not in it).
TEST_F(IdentifyTest, IdentifiesThePandaThroughTheSameInterface) {
  const Config cfg = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml",
                                 {"simulation.duration=10", "plant.friction.model=paper"});
  simulate_log(cfg, dir_ / "log.csv");
  const Robot robot = make_robot(cfg);
  const RobotModel& m = *robot.controller;
  LogData log = read_log(dir_ / "log.csv", m.num_joints(), m.num_parameters());
  differentiate_positions(log, 100.0);
  IdentifyOptions o = asymmetric();
  o.lambda_f = cfg.controller.gains.lambda_f;
  const IdentificationResult r = identify(log, m, o);
  EXPECT_EQ(r.rank, m.num_parameters() + 21);
  const auto& f = cfg.plant.friction;
  for (int i = 0; i < m.num_joints(); ++i) {
    EXPECT_NEAR(r.fc_pos[i], f.coulomb_pos[i], 0.03 * f.coulomb_pos[i]) << i;
    EXPECT_NEAR(r.fc_neg[i], f.coulomb_neg[i], 0.03 * f.coulomb_neg[i]) << i;
    EXPECT_NEAR(r.fv[i], f.viscous[i], 0.05 * f.viscous[i]) << i;
  }
  // The rigid-body parameters the motion determines well agree with the truth.
  const Vec truth = robot.truth->parameters();
  int good = 0;
  for (int j = 0; j < m.num_parameters(); ++j) {
    const ParameterEstimate& p = r.parameters[static_cast<std::size_t>(j)];
    if (p.excited && p.rel_std < 0.01) {
      ++good;
      EXPECT_NEAR(p.value, truth[j], 0.02 * std::abs(truth[j])) << p.name;
    }
  }
  EXPECT_GE(good, 5);
}

TEST_F(IdentifyTest, RefusesALogTooShortForTheUnknowns) {
  synthetic_log(dir_ / "log.csv", 0.05, 1e-3, 0.6);  // 51 rows; 38 settle + 60 needed
  try {
    identify(read_log(dir_ / "log.csv", 2, 4), *model_);
    FAIL() << "no error";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("settles"), std::string::npos) << e.what();
  }
}

// A log in memory (read_log bounds a file's values) whose torques are 1e200: the squares the
// fit sums overflow, and the fit says so instead of returning NaN estimates as "not excited".
TEST_F(IdentifyTest, ANonFiniteFitIsAnErrorNotNanEstimates) {
  synthetic_log(dir_ / "log.csv", 1.0, 1e-3, 0.6);
  LogData log = read_log(dir_ / "log.csv", 2, 4);
  log.tau *= 1e200;
  try {
    identify(log, *model_);
    FAIL() << "no error";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite stacked regression"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("|tau|"), std::string::npos) << e.what();
  }
}

// A settling time the log cannot hold, or none at all, is refused before anything is sized by it
// (1e300 s once became a negative sample count and std::bad_alloc).
TEST_F(IdentifyTest, RefusesASettlingLongerThanTheLogOrNotFinite) {
  synthetic_log(dir_ / "log.csv", 1.0, 1e-3, 0.6);
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  IdentifyOptions o;
  o.settle = 1e300;
  EXPECT_THROW(identify(log, *model_, o), LogError);
  o.settle = std::nan("");
  EXPECT_THROW(identify(log, *model_, o), std::invalid_argument);
  o.settle = -1.0;    // the default, 5/lambda_f
  o.lambda_f = 1e-3;  // 5000 s
  EXPECT_THROW(identify(log, *model_, o), LogError);
  o.lambda_f = 1e9;  // lambda_f T = 1e6: beyond the filter's range
  try {
    identify(log, *model_, o);
    FAIL() << "no error";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("the discrete filter represents"), std::string::npos)
        << e.what();
  }
}

TEST_F(IdentifyTest, TheYamlFragmentReadsBackAsTheInitialEstimates) {
  synthetic_log(dir_ / "log.csv", 5.0, 1e-3, 0.6);
  IdentificationReport rep;
  rep.log_file = "log.csv";
  rep.result = identify(read_log(dir_ / "log.csv", 2, 4), *model_);
  write_text(dir_ / "identified.yaml", identification_yaml(rep));
  write_text(dir_ / "base.yaml",
             "simulation:\n  duration: 3\ncontroller:\n  initial:\n"
             "    fv: [9, 9]\n");
  const Config c = load_config(
      std::vector<std::string>{(dir_ / "base.yaml").string(), (dir_ / "identified.yaml").string()});
  EXPECT_EQ(c.simulation.duration, 3.0);  // the first file's keys stay
  for (int j = 0; j < 4; ++j) EXPECT_EQ(c.controller.initial.theta[j], rep.result.theta[j]);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(c.controller.initial.fc[i], rep.result.fc[i]);
    EXPECT_EQ(c.controller.initial.fv[i], rep.result.fv[i]);  // the later file wins
  }
  // A bad value is named with the file (and line) that set it.
  write_text(dir_ / "bad.yaml", "controller:\n  initial:\n    fv: [1, 2, 3]\n");
  try {
    load_config(
        std::vector<std::string>{(dir_ / "base.yaml").string(), (dir_ / "bad.yaml").string()});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("controller.initial.fv"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace cadapt::test
