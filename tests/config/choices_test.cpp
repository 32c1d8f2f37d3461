// The choice keys as enums (include/cadapt/config/config.hpp): one table per enum, the same
// names in the reader, the writer, `config --keys` and the error messages.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "cadapt/config/config.hpp"

namespace cadapt {
namespace {

// Every name of E maps to its value and back; names and values are unique.
template <class E>
void expect_table_is_a_bijection(const std::string& what) {
  SCOPED_TRACE(what);
  std::set<std::string> names;
  std::set<E> values;
  for (const auto& c : Choices<E>::table) {
    EXPECT_TRUE(names.insert(c.name).second) << "name given twice: " << c.name;
    EXPECT_TRUE(values.insert(c.value).second) << "value named twice: " << c.name;
    E back{};
    ASSERT_TRUE(from_string(c.name, back)) << c.name;
    EXPECT_EQ(back, c.value) << c.name;
    EXPECT_EQ(to_string(c.value), c.name);
  }
  E untouched = Choices<E>::table[0].value;
  EXPECT_FALSE(from_string("no_such_value", untouched));
  EXPECT_EQ(untouched, Choices<E>::table[0].value);
  EXPECT_EQ(to_string(static_cast<E>(1000)), "?");
}

// The key's `config --keys` choices, by path.
std::string choices_of(const std::string& path) {
  for (const auto& k : config_keys()) {
    if (k.path == path) return k.choices;
  }
  return "<absent>";
}

TEST(Choices, EveryTableIsABijectionListedByConfigKeys) {
  expect_table_is_a_bijection<Config::Robot::Model>("robot.model");
  expect_table_is_a_bijection<Config::Robot::InertiaCheck>("robot.inertia_check");
  expect_table_is_a_bijection<Config::Plant::Backend>("plant.backend");
  expect_table_is_a_bijection<Config::Plant::Integrator>("plant.mujoco_integrator");
  expect_table_is_a_bijection<Config::Plant::Friction::Model>("plant.friction.model");
  expect_table_is_a_bijection<Config::Plant::Friction::Variation::Type>("variation.type");
  expect_table_is_a_bijection<Config::Sensors::Velocity>("sensors.velocity");
  expect_table_is_a_bijection<Config::Controller::Type>("controller.type");
  expect_table_is_a_bijection<Config::Controller::Update>("controller.update");
  expect_table_is_a_bijection<Config::Controller::Regressor>("controller.regressor");
  expect_table_is_a_bijection<Config::Controller::Adaptation>("controller.adaptation");
  expect_table_is_a_bijection<Config::Controller::FilterArgument>("friction_filter_argument");
  expect_table_is_a_bijection<Config::Controller::Initial::Theta>("controller.initial.theta_from");
  expect_table_is_a_bijection<Config::Trajectory::Type>("trajectory.type");
  expect_table_is_a_bijection<Config::Safety::Action>("safety.action");
  expect_table_is_a_bijection<Config::Fault::Type>("faults[].type");

  const std::map<std::string, std::string> expected{
      {"robot.model", choice_list<Config::Robot::Model>()},
      {"robot.inertia_check", choice_list<Config::Robot::InertiaCheck>()},
      {"plant.backend", choice_list<Config::Plant::Backend>()},
      {"plant.mujoco_integrator", choice_list<Config::Plant::Integrator>()},
      {"plant.friction.model", choice_list<Config::Plant::Friction::Model>()},
      {"plant.friction.variation.type", choice_list<Config::Plant::Friction::Variation::Type>()},
      {"sensors.velocity", choice_list<Config::Sensors::Velocity>()},
      {"controller.type", choice_list<Config::Controller::Type>()},
      {"controller.update", choice_list<Config::Controller::Update>()},
      {"controller.regressor", choice_list<Config::Controller::Regressor>()},
      {"controller.adaptation", choice_list<Config::Controller::Adaptation>()},
      {"controller.friction_filter_argument", choice_list<Config::Controller::FilterArgument>()},
      {"controller.initial.theta_from", choice_list<Config::Controller::Initial::Theta>()},
      {"trajectory.type", choice_list<Config::Trajectory::Type>()},
      {"safety.action", choice_list<Config::Safety::Action>()},
  };
  for (const auto& [path, list] : expected) EXPECT_EQ(choices_of(path), list) << path;
  EXPECT_EQ(choice_list<Config::Fault::Type>(), "nan | glitch | dropout | torque_loss | noise");
  // Every key with choices is one of the above (a new choice key gets a line here).
  for (const auto& k : config_keys()) {
    if (!k.choices.empty()) {
      EXPECT_TRUE(expected.count(k.path)) << k.path;
    }
  }
}

// Each name read is the enum value; each value is written by its name.
TEST(Choices, ReadAndWrittenByName) {
  for (const auto& c : Choices<Config::Controller::Type>::table) {
    const Config cfg = parse_config("", {std::string("controller.type=") + c.name});
    EXPECT_EQ(cfg.controller.type, c.value) << c.name;
    EXPECT_NE(to_yaml(cfg).find(std::string("\n  type: ") + c.name + "  # "), std::string::npos)
        << c.name;
  }
  const Config f = parse_config("faults: [{type: torque_loss, joint: 2, at: 1}]");
  ASSERT_EQ(f.faults.size(), 1u);
  EXPECT_EQ(f.faults[0].type, Config::Fault::Type::kTorqueLoss);
  EXPECT_NE(to_yaml(f).find("[{type: torque_loss, joint: 2, at: 1, "), std::string::npos);
  const Config s = parse_config("safety:\n  action: zero_torque\n");
  EXPECT_EQ(s.safety.action, Config::Safety::Action::kZeroTorque);
}

// An unknown name is refused where it was written, with the table's names.
TEST(Choices, UnknownNamesAreRefusedWithTheirOrigin) {
  try {
    parse_config("sensors:\n  velocity: smooth\n", {}, "test.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sensors.velocity");
    EXPECT_EQ(std::string(e.what()),
              "test.yaml:2:13: sensors.velocity: expected one of filtered "
              "| ideal, found 'smooth'");
  }
  // A fault's position is its list's.
  try {
    parse_config("faults: [{type: melt, at: 1}]", {}, "test.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "faults[0].type");
    EXPECT_EQ(std::string(e.what()),
              "test.yaml:1:9: faults[0].type: expected nan | glitch | "
              "dropout | torque_loss | noise, found 'melt'");
  }
}

}  // namespace
}  // namespace cadapt
