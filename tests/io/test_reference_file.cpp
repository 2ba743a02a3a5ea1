// Reference-only files (io/reference_file.hpp): the `reference` section of a scenario file and
// nothing else; a simulation's key or a bad reference key is named with the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "lpv_tracker/io/reference_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "text_file.hpp"

namespace lt = lpv_tracker;
using lt::io::ConfigError;
using lt::io::load_reference_file;
using lt::test::read_text;
using lt::test::replaced;

namespace {

const std::string kShipped = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/references/l_turn.yaml";

std::string write(const std::string& name, const std::string& text) {
  const std::string dir = std::string(LPV_TRACKER_BINARY_DIR) + "/test_reference_file/";
  std::filesystem::create_directories(dir);
  const std::string path = dir + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

/// The error of loading `text` as a reference file (what() and key()).
ConfigError error_of(const std::string& name, const std::string& text) {
  const std::string path = write(name, text);
  try {
    load_reference_file(path);
  } catch (const ConfigError& e) {
    std::remove(path.c_str());
    return e;
  }
  std::remove(path.c_str());
  ADD_FAILURE() << name << ": no error";
  return ConfigError("", "", "");
}

}  // namespace

TEST(ReferenceFile, ShippedFileIsShortTestsReference) {
  const lt::ReferenceTrajectoryConfig<double> r = load_reference_file(kShipped);
  const lt::io::Scenario s = lt::io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) +
                                                        "/config/scenarios/short_test.yaml");
  ASSERT_EQ(r.segments.size(), s.reference.segments.size());
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    EXPECT_EQ(r.segments[i].kind, s.reference.segments[i].kind);
    EXPECT_EQ(r.segments[i].path_length(), s.reference.segments[i].path_length());
    EXPECT_EQ(r.segments[i].v_r0, s.reference.segments[i].v_r0);
  }
  EXPECT_EQ(r.speed_transition_time, 0.5);
}

TEST(ReferenceFile, SimulationKeysAreRejectedNamingThem) {
  const std::string text = read_text(kShipped);
  const ConfigError robot = error_of("robot", "robot: ../robots/default.yaml\n" + text);
  EXPECT_EQ(robot.key(), "robot");
  EXPECT_EQ(robot.file().rfind("test_reference_file/robot.yaml"),
            robot.file().size() - std::string("test_reference_file/robot.yaml").size());
  EXPECT_NE(robot.reason().find("a reference file holds only `reference`"), std::string::npos)
      << robot.what();
  EXPECT_EQ(error_of("terrain", text + "terrain: {}\n").key(), "terrain");
}

TEST(ReferenceFile, BadReferenceKeysAreNamed) {
  const std::string text = read_text(kShipped);
  EXPECT_EQ(error_of("missing", "# nothing\nfoo_only: 1\n").key(), "foo_only");
  EXPECT_EQ(error_of("empty", "{}\n").key(), "reference");  // missing required key
  const ConfigError len =
      error_of("length", replaced(text, "length: 2.0", "length: -2.0"));
  EXPECT_EQ(len.key(), "reference.segments[0].length") << len.what();
  const ConfigError type = error_of("type", replaced(text, "type: arc", "type: spiral"));
  EXPECT_EQ(type.key(), "reference.segments[1].type") << type.what();
  const ConfigError top = error_of("list", "- 1\n- 2\n");
  EXPECT_NE(std::string(top.what()).find("the top level must be a mapping"), std::string::npos)
      << top.what();
}

TEST(ReferenceFile, MissingFileIsNamed) {
  try {
    load_reference_file("/nonexistent/reference.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/reference.yaml");
  }
}
