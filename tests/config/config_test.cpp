// Configuration: the twin's defaults (docs/theory.md §2.4), exact YAML round trip,
// configs/paper.yaml, `--set` overrides, and every kind of rejected input (each must name the key
// and say what is wrong).

#include "cadapt/config/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/model/robot_model.hpp"
#include "test_support.hpp"

namespace cadapt {
namespace {

using test::max_abs_diff;

Mat diag(std::initializer_list<double> d) {
  Vec v(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (double x : d) v[i++] = x;
  return v.asDiagonal();
}

Vec vec(std::initializer_list<double> d) {
  Vec v(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (double x : d) v[i++] = x;
  return v;
}

// Element-wise exact equality with shape check (gtest prints both on failure).
::testing::AssertionResult same(const Mat& a, const Mat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  if (a != b) return ::testing::AssertionFailure() << "\n" << a << "\nvs\n" << b;
  return ::testing::AssertionSuccess();
}

// Runs `f`, which must throw ConfigError; checks the key and a message fragment.
template <class F>
void expect_config_error(F&& f, const std::string& key, const std::vector<std::string>& fragments,
                         const std::string& context) {
  SCOPED_TRACE(context);
  try {
    f();
    ADD_FAILURE() << "expected ConfigError for key '" << key << "', nothing was thrown";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), key) << "message: " << e.what();
    const std::string what = e.what();
    for (const auto& frag : fragments) {
      EXPECT_NE(what.find(frag), std::string::npos)
          << "message '" << what << "' lacks '" << frag << "'";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ConfigError, got another exception: " << e.what();
  }
}

void expect_yaml_error(const std::string& yaml, const std::string& key,
                       const std::vector<std::string>& fragments) {
  expect_config_error([&] { parse_config(yaml, {}, "test.yaml"); }, key, fragments, yaml);
}

void expect_set_error(const std::string& set, const std::string& key,
                      const std::vector<std::string>& fragments) {
  expect_config_error([&] { parse_config("", {set}); }, key, fragments, "--set " + set);
}

// ---------------------------------------------------------------------------------------------
// Defaults (docs/theory.md §2.4)
// ---------------------------------------------------------------------------------------------

TEST(configDefaults, MatchTheDigitalTwin) {
  const Config c = resolved(Config{});
  EXPECT_EQ(c.scenario.name, "paper");
  EXPECT_EQ(c.simulation.duration, 60.0);
  EXPECT_EQ(c.simulation.sample_time, 1e-3);
  EXPECT_EQ(c.simulation.substeps, 10);

  EXPECT_EQ(c.robot.model, Config::Robot::Model::kTwoLink);
  EXPECT_EQ(c.robot.l1, 0.313);
  EXPECT_EQ(c.robot.l2, 0.30);
  EXPECT_EQ(c.robot.lc1, 0.12);
  EXPECT_EQ(c.robot.lc2, 0.06);
  EXPECT_EQ(c.robot.m1, 12.0);
  EXPECT_EQ(c.robot.m2, 3.0);
  EXPECT_EQ(c.robot.I1, 0.35);
  EXPECT_EQ(c.robot.I2, 0.025);
  EXPECT_EQ(c.robot.gravity, 9.81);
  EXPECT_TRUE(same(c.robot.torque_limits, vec({200.0, 30.0})));

  // θ* of docs/theory.md §2.4 follows from these values (52).
  const auto& r = c.robot;
  EXPECT_NEAR(r.I1 + r.m1 * r.lc1 * r.lc1 + r.I2 + r.m2 * r.lc2 * r.lc2 + r.m2 * r.l1 * r.l1,
              0.852507, 1e-12);
  EXPECT_NEAR(r.m2 * r.lc2, 0.18, 1e-12);
  EXPECT_NEAR(r.I2 + r.m2 * r.lc2 * r.lc2, 0.0358, 1e-12);
  EXPECT_NEAR(r.m1 * r.lc1 + r.m2 * r.l1, 2.379, 1e-12);

  EXPECT_EQ(c.plant.backend, Config::Plant::Backend::kAnalytic);
  EXPECT_TRUE(same(c.plant.initial_q, Vec::Zero(2)));
  EXPECT_TRUE(same(c.plant.initial_dq, Vec::Zero(2)));
  EXPECT_EQ(c.plant.friction.model, Config::Plant::Friction::Model::kPaper);
  EXPECT_TRUE(same(c.plant.friction.coulomb_pos, vec({7.0, 1.7})));
  EXPECT_TRUE(same(c.plant.friction.coulomb_neg, vec({6.0, 1.4})));
  EXPECT_TRUE(same(c.plant.friction.viscous, vec({2.3, 0.18})));
  EXPECT_EQ(c.plant.friction.tanh_slope, 100.0);
  EXPECT_EQ(c.plant.friction.variation.type, Config::Plant::Friction::Variation::Type::kNone);

  EXPECT_TRUE(c.sensors.quantize);
  EXPECT_TRUE(same(c.sensors.encoder_counts, vec({1024000.0, 655360.0})));
  EXPECT_EQ(c.sensors.velocity, Config::Sensors::Velocity::kFiltered);
  EXPECT_EQ(c.sensors.velocity_cutoff, 200.0);

  const auto& k = c.controller;
  EXPECT_EQ(k.type, Config::Controller::Type::kCompositeFriction);
  EXPECT_EQ(k.update, Config::Controller::Update::kImplicit);
  EXPECT_EQ(k.regressor, Config::Controller::Regressor::kSlotineLi);
  EXPECT_EQ(k.friction_filter_argument, Config::Controller::FilterArgument::kMeasured);
  EXPECT_EQ(k.tanh_slope, 100.0);
  EXPECT_TRUE(same(k.gains.Lambda, diag({3.0, 3.0})));
  EXPECT_TRUE(same(k.gains.K_D, diag({100.0, 10.0})));
  EXPECT_EQ(k.gains.lambda_f, 130.0);
  EXPECT_TRUE(same(k.gains.Gamma1, diag({0.23, 0.86080155, 0.65305335, 0.3})));
  EXPECT_TRUE(same(k.gains.kappa, Mat::Identity(2, 2)));
  EXPECT_TRUE(same(k.gains.Gamma2, diag({48.0, 18.48})));
  EXPECT_TRUE(same(k.gains.Gamma3, diag({36.0, 6.15})));
  EXPECT_TRUE(same(k.initial.theta, Vec::Zero(4)));
  EXPECT_TRUE(same(k.initial.fc, Vec::Zero(2)));
  EXPECT_TRUE(same(k.initial.fv, Vec::Zero(2)));

  const double pi = std::numbers::pi;
  EXPECT_EQ(c.trajectory.type, Config::Trajectory::Type::kSmoothMultisine);
  EXPECT_LE(max_abs_diff(c.trajectory.b, vec({pi / 3, pi / 3})), 1e-15);
  EXPECT_LE(max_abs_diff(c.trajectory.c, vec({pi / 12, pi / 16})), 1e-15);
  EXPECT_TRUE(same(c.trajectory.d, vec({0.3, 0.4})));
  EXPECT_TRUE(same(c.trajectory.omega, vec({1.5, 1.0})));

  EXPECT_EQ(c.log.decimation, 1);
  EXPECT_NO_THROW(validate(c));
}

TEST(configDefaults, LoadWithoutFileGivesDefaults) {
  const std::string defaults = to_yaml(resolved(Config{}));
  EXPECT_EQ(to_yaml(load_config()), defaults);
  EXPECT_EQ(to_yaml(parse_config("")), defaults);
  // A document with only comments is an empty configuration, not an error.
  EXPECT_EQ(to_yaml(parse_config("# nothing here\n")), defaults);
}

TEST(configKeys, CompleteUniqueAndTyped) {
  const auto keys = config_keys();
  std::set<std::string> paths;
  for (const auto& k : keys) {
    EXPECT_TRUE(paths.insert(k.path).second) << "duplicate key " << k.path;
    EXPECT_FALSE(k.doc.empty()) << k.path << " has no description";
  }
  for (const char* p :
       {"scenario.name", "simulation.duration", "simulation.sample_time", "simulation.substeps",
        "robot.torque_limits", "plant.friction.model", "plant.friction.variation.type",
        "sensors.quantize", "sensors.velocity", "controller.type", "controller.update",
        "controller.gains.K_D", "controller.gains.Gamma1", "controller.initial.theta",
        "trajectory.b", "log.decimation"}) {
    EXPECT_TRUE(paths.count(p)) << "missing key " << p;
  }
  auto type_of = [&](const std::string& p) {
    for (const auto& k : keys) {
      if (k.path == p) return k.type;
    }
    return std::string("<absent>");
  };
  EXPECT_EQ(type_of("simulation.duration"), "number");
  EXPECT_EQ(type_of("simulation.substeps"), "integer");
  EXPECT_EQ(type_of("sensors.quantize"), "boolean");
  EXPECT_EQ(type_of("trajectory.b"), "vector");
  EXPECT_EQ(type_of("controller.gains.K_D"), "matrix");
  for (const auto& k : keys) {
    if (k.path == "controller.type") {
      EXPECT_EQ(k.choices,
                "composite_friction | composite | slotine_li | pd_gravity | "
                "computed_torque | composite_friction_lumped");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Round trip
// ---------------------------------------------------------------------------------------------

TEST(configRoundTrip, DefaultsReproduceExactly) {
  const Config c = resolved(Config{});
  const std::string text = to_yaml(c);
  const Config back = parse_config(text);
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.simulation.sample_time, c.simulation.sample_time);
  EXPECT_EQ(back.trajectory.b[0], c.trajectory.b[0]);  // π/3 to the last bit
  EXPECT_EQ(back.trajectory.c[1], c.trajectory.c[1]);
  EXPECT_TRUE(same(back.controller.gains.Gamma1, c.controller.gains.Gamma1));
  EXPECT_EQ(back.sensors.quantize, c.sensors.quantize);
}

TEST(configRoundTrip, OverriddenConfigReproducesExactly) {
  Config c = resolved(Config{});
  c.scenario.name = "round trip: #1";  // needs quoting in YAML
  c.simulation.duration = 0.1 + 0.2;   // 0.30000000000000004: needs all 17 digits
  c.simulation.sample_time = 1.0 / 3.0 * 1e-3;
  c.simulation.substeps = 7;
  c.robot.gravity = 0.0;
  c.robot.m2 = 1e-7;
  c.plant.initial_q = vec({-0.25, 1e-300});
  c.plant.friction.model = Config::Plant::Friction::Model::kNone;
  c.plant.friction.variation.type = Config::Plant::Friction::Variation::Type::kStep;
  c.plant.friction.variation.factor = 1.5;
  c.sensors.quantize = false;
  c.sensors.velocity = Config::Sensors::Velocity::kIdeal;
  c.sensors.encoder_counts = vec({4096.0, 1e9});
  c.controller.type = Config::Controller::Type::kSlotineLi;
  c.controller.update = Config::Controller::Update::kEuler;
  c.controller.regressor = Config::Controller::Regressor::kPaper;
  c.controller.friction_filter_argument = Config::Controller::FilterArgument::kReference;
  Mat kd(2, 2);
  kd << 100.0, 1.0, 1.0, 10.0;
  c.controller.gains.K_D = kd;
  Mat g1(4, 4);
  g1 << 2.0, 0.1, 0.0, 0.0,      //
      0.1, 1.0, 0.2, 0.0,        //
      0.0, 0.2, 1.0, 1.0 / 7.0,  //
      0.0, 0.0, 1.0 / 7.0, 0.5;
  c.controller.gains.Gamma1 = g1;
  c.controller.gains.Lambda = diag({std::numbers::pi, std::numbers::e});
  c.controller.initial.theta = vec({0.5, 0.1, 0.02, 2.0});
  // The baselines' gains and the options after the projection section (once written in a
  // second `gains:` mapping that the reader dropped).
  c.controller.gains.Kp = diag({500.0, 50.0});
  c.controller.gains.Kv = diag({90.0, 9.0});
  c.controller.gains.Lambda_ct = diag({15.0, 25.0});
  c.controller.dead_zone = 0.01;
  c.controller.projection.fc_max = vec({20.0, 5.0});
  c.trajectory.omega = vec({std::sqrt(2.0), 123456.789e-3});
  c.log.decimation = 10;
  ASSERT_NO_THROW(validate(c));

  const std::string text = to_yaml(c);
  Config back;
  ASSERT_NO_THROW(back = parse_config(text)) << text;
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.scenario.name, c.scenario.name);
  EXPECT_EQ(back.simulation.duration, 0.1 + 0.2);
  EXPECT_EQ(back.simulation.sample_time, c.simulation.sample_time);
  EXPECT_EQ(back.simulation.substeps, 7);
  EXPECT_EQ(back.robot.gravity, 0.0);
  EXPECT_TRUE(same(back.plant.initial_q, c.plant.initial_q));
  EXPECT_EQ(back.plant.friction.variation.type, Config::Plant::Friction::Variation::Type::kStep);
  EXPECT_FALSE(back.sensors.quantize);
  EXPECT_EQ(back.sensors.velocity, Config::Sensors::Velocity::kIdeal);
  EXPECT_EQ(back.controller.type, Config::Controller::Type::kSlotineLi);
  EXPECT_EQ(back.controller.update, Config::Controller::Update::kEuler);
  EXPECT_EQ(back.controller.regressor, Config::Controller::Regressor::kPaper);
  EXPECT_EQ(back.controller.friction_filter_argument,
            Config::Controller::FilterArgument::kReference);
  EXPECT_TRUE(same(back.controller.gains.K_D, kd));  // full matrix, not its diagonal
  EXPECT_TRUE(same(back.controller.gains.Gamma1, g1));
  EXPECT_TRUE(same(back.controller.gains.Lambda, c.controller.gains.Lambda));
  EXPECT_TRUE(same(back.trajectory.omega, c.trajectory.omega));
  EXPECT_EQ(back.log.decimation, 10);
  EXPECT_TRUE(same(back.controller.gains.Kp, c.controller.gains.Kp));
  EXPECT_TRUE(same(back.controller.gains.Kv, c.controller.gains.Kv));
  EXPECT_TRUE(same(back.controller.gains.Lambda_ct, c.controller.gains.Lambda_ct));
  EXPECT_EQ(back.controller.dead_zone, 0.01);
  EXPECT_TRUE(same(back.controller.projection.fc_max, c.controller.projection.fc_max));
}

// A key given twice in one mapping (two `gains:` sections, say) is an error, not a silent choice.
TEST(configErrors, DuplicateKeyInAMappingIsRejected) {
  expect_yaml_error(
      "controller:\n  gains:\n    Kp: [1, 1]\n  type: composite\n  gains:\n"
      "    Kv: [2, 2]\n",
      "controller.gains", {"test.yaml:5:3", "given twice"});
  expect_yaml_error("simulation:\n  duration: 5\n  duration: 6\n", "simulation.duration",
                    {"test.yaml:3:3", "given twice"});
}

TEST(configRoundTrip, TrickyScenarioNamesSurvive) {
  for (const std::string name : {"true",
                                 "null",
                                 "~",
                                 "123",
                                 "1e3",
                                 "",
                                 " padded ",
                                 "a: b",
                                 "# not a comment",
                                 "[x]",
                                 "it's \"quoted\"",
                                 "ünïcødé",
                                 "trailing # hash",
                                 "- dash",
                                 "&anchor",
                                 "*alias",
                                 "!tag",
                                 "{a: 1}",
                                 "%percent",
                                 "@at",
                                 "`tick`",
                                 "'single'",
                                 "$(x)",
                                 "..."}) {
    Config c;
    c.scenario.name = name;
    Config back;
    ASSERT_NO_THROW(back = parse_config(to_yaml(c))) << "name '" << name << "':\n" << to_yaml(c);
    EXPECT_EQ(back.scenario.name, name);
  }
}

// scenario.name names the folder out/<name>/: one file-name component, nothing else.
TEST(configErrors, ScenarioNameIsOneFileNameComponent) {
  const std::vector<std::string> bad{"a/b",
                                     "/abs",
                                     "../../x",
                                     ".",
                                     "..",
                                     "two\nlines",
                                     "tab\there",
                                     std::string("nul\0byte", 8),
                                     std::string(129, 'n')};
  for (const std::string& name : bad) {
    Config c;
    c.scenario.name = name;
    try {
      validate(c);
      ADD_FAILURE() << "accepted '" << name << "'";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "scenario.name") << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    }
  }
  Config longest;
  longest.scenario.name = std::string(limits::kScenarioName, 'n');
  EXPECT_NO_THROW(validate(longest));
}

TEST(configRoundTrip, WrittenYamlHasOneCommentedLinePerKey) {
  const std::string text = to_yaml(resolved(Config{}));
  // Every leaf key appears as "<indent><leaf>: <value>  # <doc>" on its own line, indented by
  // its depth.
  for (const auto& k : config_keys()) {
    const auto depth = static_cast<std::size_t>(std::count(k.path.begin(), k.path.end(), '.'));
    const std::string leaf = k.path.substr(k.path.rfind('.') + 1);
    std::string line_start(1, '\n');
    line_start.append(2 * depth, ' ').append(leaf).append(": ");
    const auto pos = text.find(line_start);
    ASSERT_NE(pos, std::string::npos) << "key " << k.path << " not written:\n" << text;
    const auto eol = text.find('\n', pos + 1);
    EXPECT_NE(text.substr(pos, eol - pos).find("  # "), std::string::npos)
        << "key " << k.path << " has no comment";
  }
  EXPECT_NE(text.find("\n    K_D: [100, 10]  # "), std::string::npos) << text;
}

// ---------------------------------------------------------------------------------------------
// configs/paper.yaml
// ---------------------------------------------------------------------------------------------

TEST(configPaperYaml, EqualsBuiltInDefaults) {
  const std::string path = std::string(CADAPT_SOURCE_DIR) + "/configs/paper.yaml";
  ASSERT_TRUE(std::filesystem::is_regular_file(path))
      << path << " is missing (generate it with: cadapt config > configs/paper.yaml)";
  Config c;
  ASSERT_NO_THROW(c = load_config(path));
  EXPECT_EQ(to_yaml(c), to_yaml(resolved(Config{})));
  // It is the generated text itself, so it documents every key.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, to_yaml(resolved(Config{})));
}

// ---------------------------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------------------------

TEST(configOverrides, SetStringsTakeEffect) {
  const Config c = load_config(
      "", {"simulation.duration=5", "controller.update=euler", "controller.gains.K_D=[50, 5]"});
  EXPECT_EQ(c.simulation.duration, 5.0);
  EXPECT_EQ(c.controller.update, Config::Controller::Update::kEuler);
  EXPECT_TRUE(same(c.controller.gains.K_D, diag({50.0, 5.0})));
  // Untouched keys keep their defaults.
  EXPECT_EQ(c.simulation.sample_time, 1e-3);
  EXPECT_EQ(c.controller.type, Config::Controller::Type::kCompositeFriction);
  EXPECT_TRUE(same(c.controller.gains.Lambda, diag({3.0, 3.0})));
}

TEST(configOverrides, MoreValueKinds) {
  const Config c = parse_config("", {"sensors.quantize=false", "simulation.substeps=4",
                                     "controller.gains.K_D=[[100, 1], [1, 10]]",
                                     "scenario.name=x=y", "plant.initial_q=[0.1, -0.2]"});
  EXPECT_FALSE(c.sensors.quantize);
  EXPECT_EQ(c.simulation.substeps, 4);
  Mat kd(2, 2);
  kd << 100, 1, 1, 10;
  EXPECT_TRUE(same(c.controller.gains.K_D, kd));
  EXPECT_EQ(c.scenario.name, "x=y");  // only the first '=' separates key and value
  EXPECT_TRUE(same(c.plant.initial_q, vec({0.1, -0.2})));
}

TEST(configOverrides, OverrideWinsOverFileText) {
  const std::string yaml =
      "simulation:\n  duration: 7\n  substeps: 3\ncontroller:\n  update: implicit\n"
      "  gains:\n    K_D: [20, 2]\n";
  const Config from_file = parse_config(yaml);
  EXPECT_EQ(from_file.simulation.duration, 7.0);
  EXPECT_EQ(from_file.simulation.substeps, 3);
  EXPECT_TRUE(same(from_file.controller.gains.K_D, diag({20.0, 2.0})));

  const Config c = parse_config(
      yaml, {"simulation.duration=5", "controller.update=euler", "controller.gains.K_D=[50, 5]"});
  EXPECT_EQ(c.simulation.duration, 5.0);
  EXPECT_EQ(c.controller.update, Config::Controller::Update::kEuler);
  EXPECT_TRUE(same(c.controller.gains.K_D, diag({50.0, 5.0})));
  EXPECT_EQ(c.simulation.substeps, 3);  // from the file, not overridden

  // The last of repeated overrides wins.
  EXPECT_EQ(
      parse_config(yaml, {"simulation.duration=5", "simulation.duration=9"}).simulation.duration,
      9.0);
}

TEST(configOverrides, LoadConfigReadsFileThenOverrides) {
  char tmpl[] = "/tmp/cadapt_config_test_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::filesystem::path dir(tmpl);
  const auto file = dir / "run.yaml";
  { std::ofstream(file) << "simulation:\n  duration: 12.5\nsensors:\n  velocity: ideal\n"; }
  const Config a = load_config(file.string());
  EXPECT_EQ(a.simulation.duration, 12.5);
  EXPECT_EQ(a.sensors.velocity, Config::Sensors::Velocity::kIdeal);
  const Config b = load_config(file.string(), {"simulation.duration=2"});
  EXPECT_EQ(b.simulation.duration, 2.0);
  EXPECT_EQ(b.sensors.velocity, Config::Sensors::Velocity::kIdeal);
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Rejected input
// ---------------------------------------------------------------------------------------------

TEST(configErrors, MalformedYamlNamesLineAndColumn) {
  // Line 2 holds the broken flow sequence.
  expect_config_error(
      [] { parse_config("simulation:\n  duration: [1, 2\nrobot: {\n", {}, "bad.yaml"); }, "",
      {"bad.yaml:", "malformed YAML"}, "unclosed list");
  try {
    parse_config("simulation:\n  duration: 5\n bad indentation: 1\n", {}, "bad.yaml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:3:"), std::string::npos) << what;
    EXPECT_NE(what.find("malformed YAML"), std::string::npos) << what;
  }
  try {
    parse_config("a: 1\nb: [1, 2]]\n", {}, "bad.yaml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:2:"), std::string::npos) << what;
  }
}

TEST(configErrors, UnknownKeySuggestsTheNearestOne) {
  expect_yaml_error("simulation:\n  duraton: 5\n", "simulation.duraton",
                    {"unknown key", "did you mean 'simulation.duration'", "test.yaml:2:"});
  expect_yaml_error("controller:\n  gains:\n    KD: [1, 2]\n", "controller.gains.KD",
                    {"did you mean 'controller.gains.K_D'"});
  expect_yaml_error("simulaton:\n  duration: 5\n", "simulaton", {"unknown key"});
}

TEST(configErrors, SectionMustBeAMapping) {
  expect_yaml_error("simulation: 5\n", "simulation", {"expected a mapping"});
  expect_config_error([] { parse_config("- 1\n- 2\n"); }, "", {"expected a mapping"},
                      "top-level list");
}

TEST(configErrors, WrongType) {
  expect_yaml_error("simulation:\n  duration: abc\n", "simulation.duration",
                    {"expected a number", "'abc'", "test.yaml:2:"});
  expect_yaml_error("simulation:\n  duration: 5abc\n", "simulation.duration",
                    {"expected a number"});
  expect_yaml_error("simulation:\n  duration: [1, 2]\n", "simulation.duration",
                    {"expected a number"});
  expect_yaml_error("sensors:\n  quantize: maybe\n", "sensors.quantize", {"true or false"});
  expect_yaml_error("trajectory:\n  b: 1.0\n", "trajectory.b", {"a list of numbers"});
  expect_yaml_error("scenario:\n  name: [a, b]\n", "scenario.name", {"a string"});
}

TEST(configErrors, NonFiniteNumbers) {
  expect_yaml_error("simulation:\n  duration: .inf\n", "simulation.duration", {"finite"});
  expect_yaml_error("robot:\n  m1: .nan\n", "robot.m1", {"finite"});
  expect_yaml_error("robot:\n  gravity: -.inf\n", "robot.gravity", {"finite"});
  expect_set_error("controller.gains.lambda_f=.nan", "controller.gains.lambda_f", {"finite"});
}

// λ_f T_s within [1e-6, 36], the range the swapping filter's discretization represents: 1e300
// once made identify's estimates NaN, 1e-300 a std::bad_alloc. The range scales with T_s.
TEST(configBounds, FilterBandwidthWithinWhatTheDiscretizationRepresents) {
  for (const char* v : {"1e300", "1e-300", "0.0009", "36001"}) {
    expect_set_error(std::string("controller.gains.lambda_f=") + v, "controller.gains.lambda_f",
                     {"expected a bandwidth in [0.001, 3.6e+04] rad/s", "sample_time 0.001 s"});
  }
  EXPECT_NO_THROW(parse_config("", {"controller.gains.lambda_f=0.0011"}));
  EXPECT_NO_THROW(parse_config("", {"controller.gains.lambda_f=35999"}));
  const std::vector<std::string> coarse = {"simulation.sample_time=0.01", "realtime.period=0.01"};
  auto at_coarse = [&](const std::string& lambda_f) {
    std::vector<std::string> sets = coarse;
    sets.push_back("controller.gains.lambda_f=" + lambda_f);
    return parse_config("", sets);
  };
  expect_config_error([&] { at_coarse("3601"); }, "controller.gains.lambda_f",
                      {"[0.0001, 3600] rad/s", "sample_time 0.01 s"}, "lambda_f 3601 at 10 ms");
  EXPECT_NO_THROW(at_coarse("3599"));
}

// The damping action's discrete loop q̇_{k+1} = (I − T_s M⁻¹ D) q̇_k: D is refused when
// ρ(T_s M⁻¹ D) > 1 somewhere the arm may be ([20, 300] banged ±30 N·m on joint 2 in a 5 ms
// limit cycle); the twin's D = (20, 2) and the URDF arms' derived D keep ρ below 1 at
// poses beyond those validation samples, hence D_i ≤ J_i / T_s for every joint's effective
// inertia J_i = 1/(M⁻¹)_ii: a damping torque D_i |q̇_i| never exceeds what stops J_i from the read
// speed within one period.
// The two-link arm's masses and inertias in the range a URDF link's are held to (urdf.hpp).
TEST(configBounds, TwoLinkMassesAndInertiasArePhysical) {
  expect_set_error("robot.m1=1e150", "robot.m1", {"expected a mass in [1e-09, 1e+06] kg"});
  expect_set_error("robot.m2=1e-300", "robot.m2", {"expected a mass in [1e-09, 1e+06] kg"});
  expect_set_error("robot.I2=1e300", "robot.I2", {"at most 1e+06 kg m^2"});
}

TEST(configBounds, SafetyDampingWithinTheDiscreteLoop) {
  expect_set_error("safety.damping=[20, 300]", "safety.damping",
                   {"eigenvalues of T_s M(q)^-1 D at most 1",
                    "joint 2 (joint2) alone may have at "
                    "most 27"});
  expect_set_error("safety.damping=[1500, 0]", "safety.damping",
                   {"joint 1 (joint1) alone may have at most 728"});
  EXPECT_NO_THROW(parse_config("", {"safety.damping=[700, 0]"}));
  for (const std::string file : {"", "/configs/panda.yaml", "/configs/ur5.yaml"}) {
    const Config c =
        resolved(file.empty() ? Config{} : load_config(std::string(CADAPT_SOURCE_DIR) + file, {}));
    const Robot robot = make_robot(c);
    const RobotModel& m = *robot.truth;
    const auto n = c.safety.damping.size();
    const Vec root = c.safety.damping.cwiseSqrt();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {
      Vec q(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        q[i] = std::clamp(angle(rng), c.safety.position_min[i], c.safety.position_max[i]);
      }
      const Mat Minv = mass_matrix(m, q).inverse();
      const Mat S = c.simulation.sample_time * root.asDiagonal() * Minv * root.asDiagonal();
      worst = std::max(worst, Eigen::SelfAdjointEigenSolver<Mat>(S).eigenvalues().maxCoeff());
      for (Eigen::Index i = 0; i < n; ++i) {
        EXPECT_LE(c.simulation.sample_time * c.safety.damping[i] * Minv(i, i), 1.0) << file;
      }
    }
    EXPECT_LT(worst, 1.0) << file;  // 0.083 (twin), 0.59 (UR5) at these poses
  }
}

TEST(configErrors, NonPositiveSampleTime) {
  expect_yaml_error("simulation:\n  sample_time: 0\n", "simulation.sample_time", {"> 0"});
  expect_yaml_error("simulation:\n  sample_time: -1e-3\n", "simulation.sample_time", {"> 0"});
  expect_yaml_error("simulation:\n  duration: 0\n", "simulation.duration", {"> 0"});
  expect_yaml_error("simulation:\n  duration: 1\n  sample_time: 2\n", "simulation.sample_time",
                    {"at most"});
}

TEST(configErrors, Substeps) {
  expect_yaml_error("simulation:\n  substeps: 0\n", "simulation.substeps", {">= 1"});
  expect_yaml_error("simulation:\n  substeps: -3\n", "simulation.substeps", {">= 1"});
  expect_yaml_error("simulation:\n  substeps: 2.5\n", "simulation.substeps", {"an integer"});
  expect_yaml_error("log:\n  decimation: 0\n", "log.decimation", {">= 1"});
  expect_set_error("controller.dead_zone=-0.01", "controller.dead_zone", {">= 0", "-0.01"});
  // The adaptation laws' keys (docs/theory.md §6.8): bounded, finite, named.
  expect_set_error("controller.adaptation=kalman", "controller.adaptation",
                   {"gradient | least_squares | memory"});
  expect_set_error("controller.least_squares.forgetting=101", "controller.least_squares.forgetting",
                   {"<= 100", "sample_time", "101"});
  expect_set_error("controller.least_squares.gain_bound=-2", "controller.least_squares.gain_bound",
                   {"> 0", "-2"});
  expect_set_error("controller.least_squares.initial_gain=.inf",
                   "controller.least_squares.initial_gain", {"finite"});
  expect_set_error("controller.least_squares.initial_gain=0",
                   "controller.least_squares.initial_gain", {"> 0"});
  expect_set_error("controller.least_squares.prediction_weight=0",
                   "controller.least_squares.prediction_weight", {"> 0"});
  expect_set_error("controller.least_squares.prediction_weight=2e6",
                   "controller.least_squares.prediction_weight", {"<= 1e+06"});
  expect_set_error("controller.memory.forgetting=-0.1", "controller.memory.forgetting", {"> 0"});
  expect_set_error("controller.memory.weight=2e6", "controller.memory.weight", {"<= 1e+06"});
  expect_config_error(
      [] {
        parse_config("", {"controller.adaptation=least_squares", "controller.update=euler"});
      },
      "controller.update", {"gradient only"}, "least_squares with euler");
  // Other types keep the gradient law: the key is no error there (compare's rows share it).
  EXPECT_NO_THROW(
      parse_config("", {"controller.adaptation=least_squares", "controller.type=slotine_li"}));
  // Bounds in the wrong order would make the supervisor trip at once, or never.
  expect_set_error("safety.position_max=[3, -4]", "safety.position_max",
                   {"safety.position_max[1]", "> the lower bound -3.14159", "found -4"});
  expect_set_error("safety.theta_max=[1, 1, 1, -2e3]", "safety.theta_max",
                   {"safety.theta_max[3]", ">= the lower bound -1000"});
  expect_set_error("safety.fv_min=[0, 5e3]", "safety.fv_max", {"safety.fv_max[1]"});
}

TEST(configErrors, NonSymmetricGamma1) {
  expect_yaml_error(
      "controller:\n  gains:\n    Gamma1: [[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, "
      "1]]\n",
      "controller.gains.Gamma1", {"symmetric"});
}

TEST(configErrors, NonPositiveDefiniteKD) {
  expect_yaml_error("controller:\n  gains:\n    K_D: [[1, 2], [2, 1]]\n", "controller.gains.K_D",
                    {"positive definite"});
  expect_yaml_error("controller:\n  gains:\n    K_D: [100, -10]\n", "controller.gains.K_D",
                    {"positive definite"});
  expect_set_error("controller.gains.K_D=[100, 0]", "controller.gains.K_D", {"positive definite"});
  expect_set_error("controller.gains.kappa=[[1, 0], [0, 0]]", "controller.gains.kappa",
                   {"positive definite"});
}

TEST(configErrors, WrongSizeMatricesAndVectors) {
  expect_yaml_error("controller:\n  gains:\n    Lambda: [3, 3, 3]\n", "controller.gains.Lambda",
                    {"2x2"});
  expect_yaml_error("controller:\n  gains:\n    Gamma1: [1, 1]\n", "controller.gains.Gamma1",
                    {"4x4"});
  expect_yaml_error("controller:\n  gains:\n    K_D: [[1, 0], [0]]\n", "controller.gains.K_D[1]",
                    {"a row of 2 numbers"});
  expect_yaml_error("robot:\n  torque_limits: [200]\n", "robot.torque_limits", {"2 values"});
  expect_yaml_error("controller:\n  initial:\n    theta: [0, 0]\n", "controller.initial.theta",
                    {"4 values"});
}

TEST(configErrors, TorqueLimitsMustBePositive) {
  expect_yaml_error("robot:\n  torque_limits: [200, 0]\n", "robot.torque_limits",
                    {"robot.torque_limits[1]", "> 0"});
  expect_yaml_error("robot:\n  torque_limits: [-1, 30]\n", "robot.torque_limits",
                    {"robot.torque_limits[0]", "> 0"});
}

TEST(configErrors, UnknownChoiceValue) {
  expect_yaml_error("controller:\n  type: pid\n", "controller.type",
                    {"'pid'", "composite_friction | composite | slotine_li"});
  expect_set_error("controller.update=rk4", "controller.update", {"implicit | euler"});
  expect_set_error("plant.friction.model=lugre_typo", "plant.friction.model", {"none | paper"});
}

TEST(configErrors, BadSetSyntax) {
  expect_set_error("simulation.duration", "", {"expected key=value", "simulation.duration"});
  expect_set_error("=5", "", {"expected key=value"});
  expect_set_error("simulation.duration=[1,", "simulation.duration", {"not valid YAML"});
  expect_set_error("simulation.duration=", "simulation.duration", {"expected a number"});
}

TEST(configErrors, SetUnknownKey) {
  expect_set_error("simulation.duraton=5", "simulation.duraton",
                   {"unknown key", "did you mean 'simulation.duration'"});
  // A section is not a key.
  expect_set_error("simulation=5", "simulation", {"unknown key"});
}

TEST(configErrors, ValuesFromSetAreValidated) {
  expect_set_error("simulation.sample_time=0", "simulation.sample_time", {"> 0"});
  expect_set_error("simulation.substeps=2.5", "simulation.substeps", {"an integer"});
  expect_set_error("simulation.duration=abc", "simulation.duration",
                   {"--set simulation.duration", "'abc'"});
}

TEST(configErrors, MissingFile) {
  const std::string path = "/nonexistent/cadapt/no_such_config.yaml";
  expect_config_error([&] { load_config(path); }, "", {path, "cannot open"}, "missing file");
}

TEST(configErrors, FileNamedInMessages) {
  char tmpl[] = "/tmp/cadapt_config_test_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::filesystem::path dir(tmpl);
  const auto file = dir / "broken.yaml";
  { std::ofstream(file) << "# comment\nsimulation:\n  substeps: 0.5\n"; }
  expect_config_error([&] { load_config(file.string()); }, "simulation.substeps",
                      {file.string() + ":3:", "an integer"}, "file origin");
  // Range checks name the file position of the offending value, or the --set that gave it.
  { std::ofstream(file) << "sensors:\n  encoder_counts: [0, 100]\n"; }
  expect_config_error([&] { load_config(file.string()); }, "sensors.encoder_counts",
                      {file.string() + ":2:19: sensors.encoder_counts[0]", "> 0", "found 0"},
                      "validation, file origin");
  expect_config_error([&] { load_config(file.string(), {"sensors.encoder_counts=[0, 1]"}); },
                      "sensors.encoder_counts", {"--set sensors.encoder_counts[0]"},
                      "validation, --set origin");
  { std::ofstream(file) << "controller:\n  gains:\n    K_D: [[1, 2], [2, 1]]\n"; }
  expect_config_error(
      [&] { load_config(file.string()); }, "controller.gains.K_D",
      {file.string() + ":3:10:", "positive definite", "[[1, 2], [2, 1]]", "smallest eigenvalue -1"},
      "SPD, file origin");
  std::filesystem::remove_all(dir);
}

// A relative plant.model_file follows the file that names it; one from --set (or from text) the
// working directory; both come back absolute, so a written config.yaml works from anywhere.
TEST(ConfigFile, RelativeModelFileIsResolvedAgainstTheConfigFile) {
  char tmpl[] = "/tmp/cadapt_config_test_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::filesystem::path dir(tmpl);
  const auto file = dir / "arm.yaml";
  { std::ofstream(file) << "plant:\n  backend: mujoco\n  model_file: models/../arm.xml\n"; }
  const auto cwd = std::filesystem::current_path();
  EXPECT_EQ(load_config(file.string()).plant.model_file, (dir / "arm.xml").string());
  EXPECT_EQ(load_config(file.string(), {"plant.model_file=other.xml"}).plant.model_file,
            (cwd / "other.xml").string());
  EXPECT_EQ(load_config(file.string(), {"plant.model_file=/abs/arm.xml"}).plant.model_file,
            "/abs/arm.xml");
  EXPECT_EQ(parse_config("plant:\n  backend: mujoco\n  model_file: a.xml\n").plant.model_file,
            (cwd / "a.xml").string());
  // From the folder of the file, a relative path to the file itself.
  std::filesystem::current_path(dir.parent_path());
  EXPECT_EQ(load_config(dir.filename() / "arm.yaml").plant.model_file, (dir / "arm.xml").string());
  std::filesystem::current_path(cwd);
  std::filesystem::remove_all(dir);
}

// --- Known defects of src/config/config.cpp (described in the test report); enable once fixed.
// ------

// "simulation.duration: 5" at the top level passes the unknown-key check (the name is a leaf
// path) but the reader only follows nested mappings, so the value is dropped without a word.
TEST(configErrors, FlatDottedKeyInFileIsRejected) {
  expect_yaml_error("simulation.duration: 5\n", "simulation.duration", {"test.yaml:1:"});
}

// std::ifstream opens a directory on Linux and reads nothing: load_config returns the defaults.
TEST(configErrors, DirectoryIsNotAConfigFile) {
  char tmpl[] = "/tmp/cadapt_config_test_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  expect_config_error([&] { load_config(dir); }, "", {dir}, "directory as config file");
  std::filesystem::remove_all(dir);
}

// A non-scalar mapping key makes it->first.as<std::string>() throw YAML::TypedBadConversion,
// which is not a ConfigError (the CLI then reports an internal error, exit 1, instead of 2).
TEST(configErrors, NonScalarKeyIsAConfigError) {
  expect_yaml_error("? [a, b]\n: 1\n", "", {"test.yaml:1:"});
}

// yaml-cpp's Load reads the first document of a text and drops the others: a second one is
// refused, naming the line of its '---'.
TEST(configErrors, ASecondYamlDocumentIsRefused) {
  expect_yaml_error("scenario:\n  name: a\n---\nscenario:\n  name: b\n", "",
                    {"test.yaml:3: a second YAML document", "one document"});
  expect_yaml_error("scenario:\n  name: a\n---\n", "", {"test.yaml:3: a second YAML document"});
  expect_yaml_error("---\nscenario: {name: a}\n--- # b\nsimulation: {duration: 1}\n", "",
                    {"test.yaml:3: a second"});
  expect_set_error("scenario.name=a\n---\nb", "scenario.name",
                   {"--set scenario.name: the value has a second YAML document (line 2"});
  // Text after the end of the first document that yaml-cpp reads as endless empty documents
  // (its LoadAll never returned on it: found by the fuzzer) is malformed YAML, not a hang.
  expect_yaml_error(" [a, b], b]\n", "", {"test.yaml:1: malformed YAML: text after the end"});
  expect_set_error("scenario.name=[a], b]", "scenario.name",
                   {"--set scenario.name: malformed YAML: text after the end of the value"});
  // One document, with or without its markers, reads as before.
  EXPECT_EQ(parse_config("---\nscenario:\n  name: a\n...\n").scenario.name, "a");
  EXPECT_EQ(parse_config("scenario:\n  name: a\n...\n# the end\n").scenario.name, "a");
  EXPECT_EQ(parse_config("").scenario.name, "paper");
  EXPECT_EQ(parse_config("# nothing\n").scenario.name, "paper");
  EXPECT_EQ(parse_config("", {"scenario.name=\"a---b\""}).scenario.name, "a---b");
}

// Each file and --set value within its own bound, but together over the bounds of one reading:
// refused before more is read (1000 files of a configuration once took 4 GB).
TEST(configErrors, TheTotalInputOfOneReadingIsBounded) {
  char tmpl[] = "/tmp/cadapt_config_total_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::filesystem::path dir = tmpl;
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  // The number of files.
  const std::string small = write("small.yaml", "simulation:\n  duration: 1\n");
  EXPECT_EQ(load_config(std::vector<std::string>(limits::kConfigFiles, small)).simulation.duration,
            1.0);
  expect_config_error(
      [&] { load_config(std::vector<std::string>(limits::kConfigFiles + 1, small)); }, "",
      {"65 configuration files; at most 64 together"}, "65 files");
  // The bytes: five files of 250 KB of comments (each under 256 KiB), and --set values.
  const std::string comments = write("comments.yaml", "# " + std::string(250000, 'x') + "\n");
  expect_config_error(
      [&] { load_config(std::vector<std::string>(5, comments)); }, "",
      {"comments.yaml: the configuration files and --set values given together reach 1250015 "
       "bytes with this one; at most 1048576 bytes (1 MiB) in all"},
      "5 x 250 KB");
  expect_config_error(
      [&] {
        load_config(
            std::vector<std::string>(3, comments),
            std::vector<std::string>(2, "scenario.name=\"" + std::string(200000, 'n') + "\""));
      },
      "", {"at most 1048576 bytes"}, "3 files and 2 --set");
  expect_config_error(
      [&] {
        parse_config(
            "", std::vector<std::string>(5, "scenario.name=\"" + std::string(250000, 'n') + "\""));
      },
      "", {"--set scenario.name: the configuration files and --set values given together"},
      "5 --set");
  // The YAML values: two files of 70 000 values each (each under 131 072), a file and a --set.
  std::string list = "[";
  for (int i = 0; i < 70000; ++i) list += i ? ",1" : "1";
  list += "]";
  const std::string values = write("values.yaml", "controller:\n  gains:\n    Lambda: " + list);
  expect_config_error([&] { load_config(std::vector<std::string>(2, values)); }, "",
                      {"values.yaml: the configuration files and --set values given together "
                       "reach 140014 YAML values with this one; at most 131072"},
                      "2 x 70 000 values");
  expect_config_error([&] { load_config(values, {"faults=" + list}); }, "",
                      {"--set faults: the configuration files and --set values given together"},
                      "a file and a --set of 70 000 values");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cadapt
