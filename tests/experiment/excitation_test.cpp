// `cadapt excite` on a configuration: the trackability check is the run `cadapt simulate CONFIG
// excitation.yaml` makes (the same metrics, bit for bit, from the written fragment read back),
// a motion the controller cannot follow is said to be so, and the check can be skipped.

#include "cadapt/experiment/excitation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"

namespace cadapt {
namespace {

namespace fs = std::filesystem;

ExciteSettings quick(const std::vector<std::string>& sets, const std::string& path = "") {
  ExciteSettings s;
  s.max_evaluations = 30;
  s.sample_time = 0.02;
  if (!path.empty()) s.config_paths = {path};
  s.overrides = sets;
  return s;
}

// The metrics of `cadapt simulate [CONFIG] excitation.yaml --set ...` for the fragment excite
// wrote, read back from a file.
Metrics simulate_fragment(const Excitation& e, const std::string& path,
                          const std::vector<std::string>& sets) {
  const fs::path yaml = fs::temp_directory_path() / "cadapt_excitation_test.yaml";
  std::ofstream(yaml) << excitation_yaml(e.result);
  std::vector<std::string> paths;
  if (!path.empty()) paths.push_back(path);
  paths.push_back(yaml.string());
  const Metrics m = simulate(load_config(paths, sets));
  fs::remove(yaml);
  return m;
}

TEST(Excitation, TheCheckIsTheRunOfTheWrittenTrajectory) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const std::vector<std::string> sets = {"simulation.duration=5"};
  const Config cfg = load_config("", sets);
  const Excitation e = excite_configured(cfg, make_robot(cfg), quick(sets));
  ASSERT_TRUE(e.check.run);
  // The fragment excite writes, read back as `cadapt simulate CONFIG excitation.yaml` reads it.
  const Metrics m = simulate_fragment(e, "", sets);
  const Metrics& c = e.check.metrics;
  EXPECT_EQ(c.status, m.status);
  EXPECT_EQ(c.steps, m.steps);
  EXPECT_EQ(c.rms_error_tail, m.rms_error_tail);
  EXPECT_EQ(c.saturation_time, m.saturation_time);
  EXPECT_EQ(c.max_abs_tau, m.max_abs_tau);
  EXPECT_EQ(c.theta_final, m.theta_final);
  // The twin tracks its excitation: completed, nothing saturated, the verdict says so.
  EXPECT_EQ(c.status, "completed");
  EXPECT_TRUE(e.check.trackable) << e.check.verdict;
  EXPECT_NE(e.check.verdict.find("trackable"), std::string::npos);
  // The torque limit was active in the search and holds for the result.
  ASSERT_EQ(e.limits.tau_max.size(), 2);
  EXPECT_EQ(e.limits.tau_max, 0.8 * cfg.robot.torque_limits);
  EXPECT_TRUE((e.result.torque_peaks_optimized.array() <= e.limits.tau_max.array()).all());
  const std::string json = excitation_json(e);
  EXPECT_NE(json.find("\"trackable\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"logdet_optimized\": "), std::string::npos) << json;
}

// On a URDF arm the gains derived along the trajectory (Γ1) are derived along the excited one
// in the check too: the same run as `cadapt simulate panda.yaml excitation.yaml`.
TEST(Excitation, ThePandasCheckDerivesItsGainsAlongTheNewTrajectory) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const std::string panda = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml";
  const std::vector<std::string> sets = {"simulation.duration=1"};
  const Config cfg = load_config(panda, sets);
  ExciteSettings s = quick(sets, panda);
  s.max_evaluations = 8;
  const Excitation e = excite_configured(cfg, make_robot(cfg), s);
  ASSERT_TRUE(e.check.run);
  const Metrics m = simulate_fragment(e, panda, sets);
  EXPECT_EQ(e.check.metrics.steps, m.steps);
  EXPECT_EQ(e.check.metrics.rms_error_tail, m.rms_error_tail);
  EXPECT_EQ(e.check.metrics.theta_final, m.theta_final);
  // The damping limit: the result keeps it, and it is a share of the configured trajectory's.
  ASSERT_EQ(e.limits.damping.rows(), 7);
  EXPECT_GE(e.result.damping_rate_optimized, e.limits.min_damping_rate * (1.0 - 1e-9));
  EXPECT_NEAR(e.limits.min_damping_rate, 0.5 * e.result.damping_rate_initial,
              1e-12 * e.limits.min_damping_rate);
}

TEST(Excitation, AMotionTheControllerCannotFollowIsSaidToBeSo) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  // A tracking-error bound no start from zero estimates keeps: the supervisor stops the check.
  const std::vector<std::string> sets = {"simulation.duration=5",
                                         "safety.max_tracking_error=[1e-4, 1e-4]"};
  const Config cfg = load_config("", sets);
  const Excitation e = excite_configured(cfg, make_robot(cfg), quick(sets));
  ASSERT_TRUE(e.check.run);
  EXPECT_EQ(e.check.metrics.status, "stopped");
  EXPECT_FALSE(e.check.trackable);
  EXPECT_NE(e.check.verdict.find("NOT trackable"), std::string::npos) << e.check.verdict;
  EXPECT_NE(excitation_json(e).find("\"trackable\": false"), std::string::npos);
  EXPECT_NE(excitation_markdown(e).find("NOT trackable"), std::string::npos);
}

TEST(Excitation, TheCheckCanBeSkippedAndTheTorqueLimitTurnedOff) {
  if (!excite_available()) GTEST_SKIP() << "built without NLopt";
  const Config cfg = load_config("", {"simulation.duration=5"});
  ExciteSettings s = quick({"simulation.duration=5"});
  s.check = false;
  s.torque_fraction = 0.0;
  s.damping_fraction = 0.0;
  const Excitation e = excite_configured(cfg, make_robot(cfg), s);
  EXPECT_FALSE(e.check.run);
  EXPECT_EQ(e.limits.tau_max.size(), 0);
  EXPECT_EQ(e.result.torque_peaks_optimized.size(), 0);
  EXPECT_EQ(e.limits.damping.size(), 0);
  EXPECT_TRUE(std::isnan(e.result.damping_rate_optimized));
  EXPECT_NE(excitation_json(e).find("\"check\": null"), std::string::npos);
  s.torque_fraction = 1.5;
  EXPECT_THROW(excite_configured(cfg, make_robot(cfg), s), std::invalid_argument);
}

}  // namespace
}  // namespace cadapt
