// Strict robot-file loader: the shipped file, and one test per kind of malformed file.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "lpv_tracker/io/robot_file.hpp"
#include "text_file.hpp"

namespace lpv_tracker {
namespace io {
namespace {

using test::read_text;
using test::replaced;

const std::string kDefault = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(LPV_TRACKER_BINARY_DIR) + "/test_robot_" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

/// Loads `text` and expects a ConfigError whose key() is `key` and whose reason contains `why`.
void expect_error(const std::string& name, const std::string& text, const std::string& key,
                  const std::string& why) {
  const std::string path = write_temp(name, text);
  try {
    load_robot_file(path);
    ADD_FAILURE() << name << ": no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::remove(path.c_str());
}

TEST(RobotFile, ShippedDefaultMatchesTheBuiltInDefaults) {
  const sim::RobotParams p = load_robot_file(kDefault);
  const sim::RobotParams d;
  EXPECT_EQ(p.name, "default");
  EXPECT_DOUBLE_EQ(p.chassis_mass, d.chassis_mass);
  EXPECT_EQ(p.chassis_size, d.chassis_size);
  EXPECT_EQ(p.chassis_center, d.chassis_center);
  EXPECT_EQ(p.chassis_com, d.chassis_com);
  EXPECT_DOUBLE_EQ(p.wheel_radius, d.wheel_radius);
  EXPECT_DOUBLE_EQ(p.wheel_width, d.wheel_width);
  EXPECT_DOUBLE_EQ(p.wheel_mass, d.wheel_mass);
  EXPECT_DOUBLE_EQ(p.track, d.track);
  EXPECT_DOUBLE_EQ(p.wheel_max_torque, d.wheel_max_torque);
  EXPECT_DOUBLE_EQ(p.wheel_max_speed, d.wheel_max_speed);
  EXPECT_DOUBLE_EQ(p.wheel_max_acceleration, d.wheel_max_acceleration);
  EXPECT_DOUBLE_EQ(p.tyre_friction, d.tyre_friction);
  EXPECT_DOUBLE_EQ(p.caster_radius, d.caster_radius);
  EXPECT_EQ(p.caster_position, d.caster_position);
  EXPECT_DOUBLE_EQ(p.caster_friction, d.caster_friction);
  EXPECT_DOUBLE_EQ(p.contact_stiffness, d.contact_stiffness);
  EXPECT_DOUBLE_EQ(p.contact_damping, d.contact_damping);
}

const std::string kText = read_text(kDefault);

TEST(RobotFile, MissingKey) {
  expect_error("missing", replaced(kText, "  max_torque: 3.0\n", ""), "wheels.max_torque",
               "missing required key");
}

TEST(RobotFile, UnknownKey) {
  expect_error("unknown", replaced(kText, "  track: 0.34\n", "  track: 0.34\n  trak: 0.3\n"),
               "wheels.trak", "unknown key");
}

TEST(RobotFile, WrongType) {
  expect_error("type", replaced(kText, "mass: 6.0", "mass: heavy"), "chassis.mass",
               "must be a number");
}

TEST(RobotFile, QuotedNumberIsNotANumber) {
  expect_error("quoted", replaced(kText, "mass: 6.0", "mass: \"6.0\""), "chassis.mass",
               "must be a number");
}

TEST(RobotFile, NonFiniteNumber) {
  expect_error("nan", replaced(kText, "radius: 0.075", "radius: .nan"), "wheels.radius", "finite");
  expect_error("inf", replaced(kText, "stiffness: 2.0e5", "stiffness: .inf"), "contact.stiffness",
               "finite");
}

TEST(RobotFile, WrongListLength) {
  expect_error("list", replaced(kText, "size: [0.42, 0.18, 0.07]", "size: [0.42, 0.18]"),
               "chassis.size", "list of 3 numbers");
  expect_error("list_elem", replaced(kText, "position: [0.33, 0.0]", "position: [0.33, x]"),
               "caster.position[1]", "must be a number");
}

TEST(RobotFile, NotAMapping) {
  expect_error(
      "section",
      replaced(kText, "caster:\n  radius: 0.03\n  position: [0.33, 0.0]\n  friction: 0.0\n",
               "caster: 3\n"),
      "caster", "mapping");
  expect_error("top", "- 1\n- 2\n", "", "top level must be a mapping");
}

TEST(RobotFile, DuplicateKey) {
  expect_error("dup", replaced(kText, "  mass: 0.4\n", "  mass: 0.4\n  mass: 0.5\n"), "wheels.mass",
               "duplicate key");
}

TEST(RobotFile, OutOfRangeValue) {
  expect_error("negative", replaced(kText, "  mass: 0.4\n", "  mass: -0.4\n"), "wheels.mass",
               "must be in [0.001, 1000] [kg] (what ODE handles), got -0.4");
  // Cross-field rule from RobotParams::validate(), mapped back to the YAML key.
  expect_error("com", replaced(kText, "com: [0.0623, 0.0, 0.0603]", "com: [-0.05, 0.0, 0.0603]"),
               "chassis.com", "between the axle and the caster");
}

TEST(RobotFile, UnreadableAndInvalidYaml) {
  try {
    load_robot_file("/nonexistent/robot.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "");
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
  expect_error("syntax", "name: [unclosed\n", "", "YAML syntax error");
}

}  // namespace
}  // namespace io
}  // namespace lpv_tracker
