// The optional `command_limits` section of a scenario file (diff_drive_controller's keys under
// linear.x and angular.z): off by default, read as given, min_* default to minus max_*, bad
// values named by key.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "lpv_tracker/io/scenario_file.hpp"
#include "text_file.hpp"

namespace lt = lpv_tracker;
using lt::io::ConfigError;
using lt::io::load_scenario_file;
using lt::test::read_text;
using lt::test::replaced;

namespace {

const std::string kScenarios = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/scenarios/";

/// short_test.yaml plus `extra`, written to the build tree (the robot path made absolute).
std::string write_with(const std::string& name, const std::string& extra) {
  const std::string dir = std::string(LPV_TRACKER_BINARY_DIR) + "/test_scenario_limits/";
  std::filesystem::create_directories(dir);
  const std::string text =
      replaced(read_text(kScenarios + "short_test.yaml"), "robot: ../robots/default.yaml",
               "robot: " + std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml") +
      "\n" + extra;
  const std::string path = dir + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

ConfigError error_of(const std::string& name, const std::string& extra) {
  const std::string path = write_with(name, extra);
  try {
    load_scenario_file(path);
  } catch (const ConfigError& e) {
    std::remove(path.c_str());
    return e;
  }
  std::remove(path.c_str());
  ADD_FAILURE() << name << ": no error";
  return ConfigError("", "", "");
}

}  // namespace

TEST(ScenarioCommandLimits, OffUnlessSet) {
  for (const char* s : {"short_test", "paper_ramps", "paper_curve"})
    EXPECT_FALSE(load_scenario_file(kScenarios + s + ".yaml").command_limits.any()) << s;
}

TEST(ScenarioCommandLimits, ReadAsGivenWithDefaultMinima) {
  const std::string path = write_with("limits", R"(command_limits:
  linear:
    x: {has_velocity_limits: true, max_velocity: 0.8, min_velocity: -0.2,
        has_acceleration_limits: true, max_acceleration: 1.5,
        has_jerk_limits: true, max_jerk: 20.0}
  angular:
    z: {has_velocity_limits: true, max_velocity: 2.5}
)");
  const lt::CommandLimits<double> c = load_scenario_file(path).command_limits;
  std::remove(path.c_str());
  EXPECT_TRUE(c.linear.has_velocity_limits);
  EXPECT_EQ(c.linear.max_velocity, 0.8);
  EXPECT_EQ(c.linear.min_velocity, -0.2);
  EXPECT_TRUE(c.linear.has_acceleration_limits);
  EXPECT_EQ(c.linear.max_acceleration, 1.5);
  EXPECT_EQ(c.linear.min_acceleration, -1.5);  // default: -max_acceleration
  EXPECT_TRUE(c.linear.has_jerk_limits);
  EXPECT_EQ(c.linear.max_jerk, 20.0);
  EXPECT_TRUE(c.angular.has_velocity_limits);
  EXPECT_EQ(c.angular.min_velocity, -2.5);  // default: -max_velocity
  EXPECT_FALSE(c.angular.has_acceleration_limits);
}

TEST(ScenarioCommandLimits, BadValuesNameTheKey) {
  ConfigError e = error_of("neg", "command_limits:\n  linear:\n    x: {has_velocity_limits: "
                                  "true, max_velocity: -1.0}\n");
  EXPECT_EQ(e.key(), "command_limits.linear.x.max_velocity") << e.what();
  EXPECT_NE(e.reason().find("> 0"), std::string::npos) << e.what();
  e = error_of("bool", "command_limits:\n  angular:\n    z: {has_velocity_limits: 1}\n");
  EXPECT_EQ(e.key(), "command_limits.angular.z.has_velocity_limits") << e.what();
  EXPECT_NE(e.reason().find("true or false"), std::string::npos) << e.what();
  e = error_of("typo", "command_limits:\n  linear:\n    x: {max_velocty: 1.0}\n");
  EXPECT_EQ(e.key(), "command_limits.linear.x.max_velocty") << e.what();
  e = error_of("axis", "command_limits:\n  linear:\n    y: {max_velocity: 1.0}\n");
  EXPECT_EQ(e.key(), "command_limits.linear.y") << e.what();
}
