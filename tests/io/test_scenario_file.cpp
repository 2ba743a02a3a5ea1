// Strict scenario-file loader: the shipped files, conversions (degrees, frames, defaults), and
// one test per kind of malformed file (the error names the file and the key).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "lpv_tracker/io/scenario_file.hpp"
#include "text_file.hpp"

namespace lpv_tracker {
namespace io {
namespace {

using test::read_text;
using test::replaced;

const std::string kScenarios = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/scenarios/";
constexpr double kPi = 3.14159265358979323846;

const std::string kRobotLine = "robot: ../robots/default.yaml";

std::string temp_dir() {
  const std::string dir = std::string(LPV_TRACKER_BINARY_DIR) + "/test_scenario_files/";
  std::filesystem::create_directories(dir);
  return dir;
}

// Written to the build tree; the shipped robot line becomes an absolute path.
std::string write_temp(const std::string& name, std::string text) {
  const std::size_t at = text.find(kRobotLine);
  if (at != std::string::npos)
    text.replace(at, kRobotLine.size(),
                 "robot: " + std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml");
  const std::string path = temp_dir() + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

ConfigError load_error(const std::string& name, const std::string& text) {
  const std::string path = write_temp(name, text);
  try {
    load_scenario_file(path);
  } catch (const ConfigError& e) {
    std::remove(path.c_str());
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    return e;
  }
  std::remove(path.c_str());
  ADD_FAILURE() << name << ": no error";
  return ConfigError("", "", "");
}

void expect_error(const std::string& name, const std::string& text, const std::string& key,
                  const std::string& why) {
  const ConfigError e = load_error(name, text);
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
}

const std::string kText = read_text(kScenarios + "short_test.yaml");

TEST(ScenarioFile, ShippedScenariosLoad) {
  for (const char* name : {"paper_ramps", "paper_curve", "short_test"}) {
    const Scenario s = load_scenario_file(kScenarios + name + ".yaml");
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.robot.name, "default");
    EXPECT_FALSE(s.reference.segments.empty());
    EXPECT_NO_THROW(ReferenceTrajectory<double>{s.reference});
    EXPECT_NO_THROW(s.terrain.validate());
    EXPECT_NO_THROW(s.imu.validate());
  }
}

TEST(ScenarioFile, ConvertsUnitsFramesAndDefaults) {
  const Scenario s = load_scenario_file(kScenarios + "short_test.yaml");
  EXPECT_DOUBLE_EQ(s.duration, 11.5);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_DOUBLE_EQ(s.physics_dt, 0.001);
  EXPECT_DOUBLE_EQ(s.control_dt, 0.01);
  EXPECT_DOUBLE_EQ(s.plant_config().physics_dt, 0.001);
  ASSERT_EQ(s.terrain.strips.size(), 1u);
  EXPECT_NEAR(s.terrain.strips[0].sections[0].slope, 15.0 * kPi / 180.0, 1e-15);
  EXPECT_NEAR(s.terrain.strips[0].sections[2].slope, -15.0 * kPi / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.terrain.strips[0].sections[1].friction, 1.0);  // inherits ground_friction
  ASSERT_EQ(s.reference.segments.size(), 3u);
  EXPECT_EQ(s.reference.segments[1].kind, SegmentKind::arc);
  EXPECT_NEAR(s.reference.segments[1].turn, kPi / 2.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.reference.segments[1].radius, 0.5);
  EXPECT_DOUBLE_EQ(s.reference.speed_transition_time, 0.5);
  EXPECT_NEAR(s.initial_offset.psi, 3.0 * kPi / 180.0, 1e-15);
  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_EQ(s.disturbances[0].kind, sim::Disturbance::Kind::impulse);
  EXPECT_EQ(s.disturbances[0].frame, sim::Disturbance::Frame::body);
  EXPECT_DOUBLE_EQ(s.disturbances[0].vector.y(), 2.0);
  EXPECT_DOUBLE_EQ(s.imu.rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(s.imu.gyro_bias.y(), 0.015);
}

TEST(ScenarioFile, RobotStartComposesTheOffsetInTheReferenceFrame) {
  std::string text = replaced(kText, "start: {x: 0.0, y: 0.0, psi_deg: 0.0}",
                              "start: {x: 1.0, y: 2.0, psi_deg: 90.0}");
  const std::string path = write_temp("start", text);
  const Scenario s = load_scenario_file(path);
  std::remove(path.c_str());
  const Pose2<double> p = s.robot_start();  // offset (0, 0.03) left of a north-facing start
  EXPECT_NEAR(p.x, 1.0 - 0.03, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(p.psi, kPi / 2.0 + 3.0 * kPi / 180.0, 1e-12);
}

TEST(ScenarioFile, DefaultsForOptionalKeys) {
  std::string text = replaced(kText, "initial_offset: {x: 0.0, y: 0.03, psi_deg: 3.0}\n", "");
  text = text.substr(0, text.find("disturbances:"));
  const std::string path = write_temp("optional", text);
  const Scenario s = load_scenario_file(path);
  std::remove(path.c_str());
  EXPECT_EQ(s.initial_offset.x, 0.0);
  EXPECT_EQ(s.initial_offset.psi, 0.0);
  EXPECT_TRUE(s.disturbances.empty());
  EXPECT_EQ(s.plant_config().friction_normal, sim::PlantConfig::FrictionNormal::previous_step);
  EXPECT_EQ(s.plant_config().friction_iterations, 0);
}

TEST(ScenarioFile, PhysicsFrictionIterationsReachThePlantConfig) {
  const std::string path = write_temp("friction_iterations",
                                      kText + "physics:\n  friction_iterations: 5\n");
  const Scenario s = load_scenario_file(path);
  std::remove(path.c_str());
  EXPECT_EQ(s.friction_iterations, 5);
  EXPECT_EQ(s.plant_config().friction_iterations, 5);
  expect_error("friction_iterations_high", kText + "physics:\n  friction_iterations: 21\n",
               "physics.friction_iterations", "at most 20, got 21");
  expect_error("friction_iterations_negative", kText + "physics:\n  friction_iterations: -1\n",
               "physics.friction_iterations", "");
  expect_error("friction_iterations_real", kText + "physics:\n  friction_iterations: 2.5\n",
               "physics.friction_iterations", "");
}

TEST(ScenarioFile, PhysicsFrictionNormalReachesThePlantConfig) {
  using FrictionNormal = sim::PlantConfig::FrictionNormal;
  for (const auto mode : {FrictionNormal::contact_law, FrictionNormal::previous_step}) {
    const std::string path = write_temp(
        "friction_normal", kText + "physics:\n  friction_normal: " + sim::to_string(mode) + "\n");
    const Scenario s = load_scenario_file(path);
    std::remove(path.c_str());
    EXPECT_EQ(s.friction_normal, mode);
    EXPECT_EQ(s.plant_config().friction_normal, mode);
    EXPECT_DOUBLE_EQ(s.plant_config().physics_dt, 0.001);
  }
}

TEST(ScenarioFile, DisturbancePointDefaultsToTheCentreOfMass) {
  const std::string text = replaced(kText, ", point: [0.30, 0.0, 0.08]}", "}");
  const std::string path = write_temp("point", text);
  const Scenario s = load_scenario_file(path);
  std::remove(path.c_str());
  EXPECT_EQ(s.disturbances[0].point, s.robot.com());
}

TEST(ScenarioFile, MissingKey) {
  expect_error("missing_top", replaced(kText, "seed: 7\n", ""), "seed", "missing required key");
  expect_error("missing_nested", replaced(kText, "  control_dt: 0.01\n", ""), "rates.control_dt",
               "missing required key");
  expect_error("missing_segment",
               replaced(kText, "{type: line, length: 2.0, v_r0: 0.40}", "{type: line, v_r0: 0.40}"),
               "reference.segments[0].length", "missing required key");
}

TEST(ScenarioFile, UnknownKey) {
  expect_error("unknown_top", kText + "colour: red\n", "colour", "unknown key");
  expect_error(
      "unknown_section",
      replaced(kText, "{length: 0.3, slope_deg: 0.0}", "{length: 0.3, slope: 0.0, slope_deg: 0.0}"),
      "terrain.strips[0].sections[1].slope", "unknown key");
  // A key of the other segment type.
  expect_error("unknown_segment",
               replaced(kText, "{type: line, length: 0.8, v_r0: 0.25}",
                        "{type: line, length: 0.8, radius: 1.0, v_r0: 0.25}"),
               "reference.segments[2].radius", "unknown key");
}

TEST(ScenarioFile, WrongType) {
  expect_error("type", replaced(kText, "duration: 11.5", "duration: long"), "duration",
               "must be a number");
  expect_error("seed", replaced(kText, "seed: 7", "seed: -7"), "seed", "non-negative integer");
  expect_error("seed_float", replaced(kText, "seed: 7", "seed: 7.5"), "seed",
               "non-negative integer");
  expect_error("list", replaced(kText, "start: [0.4, 0.0, 0.0]", "start: 0.4"),
               "terrain.strips[0].start", "list of 3 numbers");
  expect_error("not_list", kText.substr(0, kText.find("disturbances:")) + "disturbances: 3\n",
               "disturbances", "must be a list");
}

TEST(ScenarioFile, NonFiniteNumber) {
  expect_error("nan", replaced(kText, "slope_deg: 15.0", "slope_deg: .nan"),
               "terrain.strips[0].sections[0].slope_deg", "finite");
  expect_error("inf", replaced(kText, "accel_noise_std: 0.15", "accel_noise_std: -.inf"),
               "imu.accel_noise_std", "finite");
}

TEST(ScenarioFile, BadEnumerations) {
  expect_error("segment_type", replaced(kText, "{type: arc,", "{type: spiral,"),
               "reference.segments[1].type", "'line' or 'arc'");
  expect_error("dist_type", replaced(kText, "{type: impulse,", "{type: kick,"),
               "disturbances[0].type", "'force' or 'impulse'");
  expect_error("frame", replaced(kText, "frame: body", "frame: robot"), "disturbances[0].frame",
               "'world' or 'body'");
  expect_error("friction_normal", kText + "physics:\n  friction_normal: exact\n",
               "physics.friction_normal", "'lcp', 'contact_law' or 'previous_step'");
  expect_error("physics_key", kText + "physics:\n  solver: exact\n", "physics.solver",
               "unknown key");
}

TEST(ScenarioFile, InvalidValues) {
  expect_error("slope", replaced(kText, "slope_deg: 15.0", "slope_deg: 75.0"),
               "terrain.strips[0].sections[0].slope_deg", "60 deg");
  expect_error("below_ground", replaced(kText, "slope_deg: -15.0}", "slope_deg: -25.0}"),
               "terrain.strips[0].sections[2]", "below the ground plane");
  expect_error("angle0", replaced(kText, "angle_deg: 90.0", "angle_deg: 0.0"),
               "reference.segments[1].angle_deg", "non-zero");
  expect_error("speed", replaced(kText, "v_r0: 0.25}", "v_r0: 0.0}"), "reference.segments[2].v_r0",
               "must be in [0.001, 10] [m/s], got 0.0");
  // Too short for its speed ramps: the reference's own check, mapped to the segment.
  const ConfigError ramps = load_error(
      "ramps", replaced(kText, "speed_transition_time: 0.5", "speed_transition_time: 9.0"));
  EXPECT_EQ(ramps.key().rfind("reference.segments[", 0), 0u) << ramps.what();
  EXPECT_NE(ramps.reason().find("too short"), std::string::npos) << ramps.what();
  expect_error("dist_time", replaced(kText, "time: 8.5", "time: 20.0"), "disturbances",
               "after 'duration'");
}

TEST(ScenarioFile, RatesMustBeCompatible) {
  expect_error("control_dt", replaced(kText, "control_dt: 0.01", "control_dt: 0.0105"),
               "rates.control_dt", "whole multiple");
  expect_error("imu_rate", replaced(kText, "rate_hz: 100.0", "rate_hz: 300.0"), "imu.rate_hz",
               "whole multiple");
  expect_error("physics_dt", replaced(kText, "physics_dt: 0.001", "physics_dt: 0.5"),
               "rates.physics_dt", "0.05");
}

// The work bounds of io/file_limits.hpp: each of these hung or threw bad_alloc before the run.
TEST(ScenarioFile, WorkBoundsAreCheckedAtLoad) {
  expect_error("duration", replaced(kText, "duration: 11.5", "duration: 1.0e300"), "duration",
               "must be in [0.001, 3600] [s], got 1.0e300");
  expect_error("tiny_dt", replaced(kText, "physics_dt: 0.001", "physics_dt: 1.0e-9"),
               "rates.physics_dt", "must be in [1e-05, 0.05] [s]");
  expect_error("steps",
               replaced(replaced(kText, "duration: 11.5", "duration: 3000"), "physics_dt: 0.001",
                        "physics_dt: 0.0001"),
               "duration", "30000000 physics steps, more than the 20000000 allowed");
  expect_error("ratio",
               replaced(replaced(kText, "physics_dt: 0.001", "physics_dt: 0.00001"),
                        "control_dt: 0.01", "control_dt: 0.5"),
               "rates.control_dt", "at most 1000 physics steps per control step");
  expect_error("long_segment", replaced(kText, "length: 2.0, v_r0", "length: 1.0e6, v_r0"),
               "reference.segments[0].length", "must be in [0.001, 10000] [m]");
}

TEST(ScenarioFile, AControlPeriodLongerThanTheRunIsAnError) {
  expect_error("control_longer",
               replaced(replaced(kText, "duration: 11.5", "duration: 0.5"), "control_dt: 0.01",
                        "control_dt: 1.0"),
               "duration", "the control period rates.control_dt = 1 s is longer than the run");
  EXPECT_EQ(run_length_problem(0.5, 0.001, 0.01, 100.0), "");
  EXPECT_NE(run_length_problem(0.005, 0.001, 0.01, 100.0).find("longer than the run (0.005 s)"),
            std::string::npos);
  EXPECT_NE(run_length_problem(std::nan(""), 0.001, 0.01, 100.0).find("must be in"),
            std::string::npos);
  EXPECT_NE(run_length_problem(1000.0, 1e-4, 0.01, 10000.0).find("IMU samples"),
            std::string::npos);
}

// lpv_sim --physics-dt: a step that every other rate of the scenario is a whole multiple of.
TEST(ScenarioFile, PhysicsDtProblemNamesTheRateItBreaks) {
  const auto why = [](double physics_dt, double imu_rate_hz, double duration) {
    return physics_dt_problem(physics_dt, 0.01, imu_rate_hz, duration);
  };
  EXPECT_EQ(why(0.002, 100.0, 10.0), "");
  EXPECT_EQ(why(0.0025, 100.0, 10.0), "");  // 4 steps per control and per IMU period
  EXPECT_NE(why(0.003, 100.0, 10.0).find("rates.control_dt = 0.01 s is not a whole multiple"),
            std::string::npos);
  EXPECT_NE(why(0.01, 200.0, 10.0).find("IMU period 1 / imu.rate_hz = 0.005 s"),
            std::string::npos);
  EXPECT_NE(physics_dt_problem(1e-5, 0.02, 100.0, 10.0).find("more than 1000 physics steps"),
            std::string::npos);
  EXPECT_NE(why(0.06, 100.0, 10.0).find("must be in"), std::string::npos);
  EXPECT_NE(why(std::nan(""), 100.0, 10.0).find("must be in"), std::string::npos);
  EXPECT_NE(why(1e-4, 100.0, 3000.0).find("physics steps, more than"), std::string::npos);
}

// The start-up analysis walks only the simulated span: a ramp that the reference reaches after
// the run has ended is not reported (it was, and a 1e6 m reference took hours to walk).
TEST(ScenarioFile, PathAnalysisCoversOnlyTheSimulatedSpan) {
  Scenario sc = load_scenario_file(kScenarios + "short_test.yaml");
  const PathTerrainReport whole = analyse_path_on_terrain(sc);
  ASSERT_GT(whole.max_abs_slope, 0.1);  // the ramp at x = 0.4 m is met
  sc.duration = 0.5;                     // the robot has not reached it yet
  const PathTerrainReport start = analyse_path_on_terrain(sc);
  EXPECT_EQ(start.max_abs_slope, 0.0);
  EXPECT_LT(start.max_compensated_speed, whole.max_compensated_speed);
}

TEST(ScenarioFile, BrokenRobotFileIsReportedThroughTheRobotKey) {
  // A relative robot path resolves against the scenario's directory.
  const std::string robot = temp_dir() + "broken_robot.yaml";
  std::ofstream(robot) << "name: x\n";
  const ConfigError e =
      load_error("robot", replaced(kText, kRobotLine, "robot: broken_robot.yaml"));
  std::remove(robot.c_str());
  EXPECT_EQ(e.key(), "robot");
  EXPECT_NE(e.reason().find("chassis"), std::string::npos) << e.what();  // the robot file's key
  EXPECT_NE(e.reason().find(robot), std::string::npos) << e.what();
  expect_error("robot_missing", replaced(kText, kRobotLine, "robot: nope.yaml"), "robot",
               "cannot open");
}

TEST(ScenarioFile, UnreadableFile) {
  try {
    load_scenario_file("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "");
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace io
}  // namespace lpv_tracker
