// The scenario's terrain.heightfield: inline rows, a CSV file and a PGM file next to the
// scenario, and one test per kind of bad grid (the error names the scenario file, the key and,
// for a grid file, that file and where in it).
#include <gtest/gtest.h>

#include <cmath>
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

std::string dir() {
  const std::string d = std::string(LPV_TRACKER_BINARY_DIR) + "/test_heightfield_files/";
  std::filesystem::create_directories(d);
  return d;
}

void write(const std::string& name, const std::string& bytes) {
  std::ofstream(dir() + name, std::ios::binary) << bytes;
}

/// short_test.yaml (its robot line made absolute) with a heightfield whose keys are `body`.
std::string scenario(const std::string& name, const std::string& body) {
  std::string text = read_text(kScenarios + "short_test.yaml");
  text = replaced(text, "robot: ../robots/default.yaml",
                  "robot: " + std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml");
  text = replaced(text, "  ground_friction: 1.0\n",
                  "  ground_friction: 1.0\n  heightfield:\n    origin: [2.0, -0.5]\n"
                  "    cell: 0.1\n" +
                      body);
  const std::string path = dir() + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

ConfigError load_error(const std::string& path) {
  try {
    load_scenario_file(path);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    return e;
  }
  ADD_FAILURE() << path << ": no error";
  return ConfigError("", "", "");
}

void expect_error(const std::string& name, const std::string& body, const std::string& key,
                  const std::string& why) {
  const ConfigError e = load_error(scenario(name, body));
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
}

const char* kSlope = "    max_slope_deg: 20\n";

TEST(HeightfieldFile, InlineRowsLoadWithTheFirstRowAtTheOrigin) {
  const Scenario s = load_scenario_file(scenario(
      "inline", std::string(kSlope) + "    friction: 0.8\n    heights: [[0, 0.01, 0.02], [0.01, "
                                      "0.02, 0.03]]\n"));
  const sim::TerrainHeightfield& h = s.terrain.heightfield;
  ASSERT_EQ(h.rows, 2u);
  ASSERT_EQ(h.cols, 3u);
  EXPECT_DOUBLE_EQ(h.at(2, 0), 0.02);  // column 2 of the first row
  EXPECT_DOUBLE_EQ(h.at(0, 1), 0.01);
  EXPECT_DOUBLE_EQ(h.origin.x(), 2.0);
  EXPECT_DOUBLE_EQ(h.origin.y(), -0.5);
  EXPECT_DOUBLE_EQ(h.cell, 0.1);
  EXPECT_DOUBLE_EQ(h.friction, 0.8);
  EXPECT_NEAR(h.max_slope, 20.0 * kPi / 180.0, 1e-15);
  // The map: 0.1 m/m rise along x and y from (2, -0.5).
  const sim::SurfacePoint p = sim::TerrainMap(s.terrain).surface_at(2.15, -0.47);
  EXPECT_NEAR(p.height, 0.015 + 0.003, 1e-12);
  EXPECT_NEAR(p.gradient.x(), 0.1, 1e-12);
  EXPECT_NEAR(p.gradient.y(), 0.1, 1e-12);
}

TEST(HeightfieldFile, CsvAndPgmFilesLoadRelativeToTheScenario) {
  write("grid.csv", "# heights [m], first row at origin.y\n0, 0.01, 0.02\n\n0.01, 0.02, 0.03\n");
  const Scenario c =
      load_scenario_file(scenario("csv", std::string(kSlope) + "    file: grid.csv\n"));
  EXPECT_EQ(c.terrain.heightfield.heights, (std::vector<double>{0, 0.01, 0.02, 0.01, 0.02, 0.03}));
  write("grid.pgm", "P2\n# comment\n3 2\n255\n0 1 2\n1 2 3\n");
  const Scenario p = load_scenario_file(
      scenario("pgm", std::string(kSlope) + "    file: grid.pgm\n    height_scale: 0.01\n"));
  EXPECT_EQ(p.terrain.heightfield.heights, c.terrain.heightfield.heights);
  write("grid5.pgm", std::string("P5 3 2 255\n") + std::string("\x00\x01\x02\x01\x02\x03", 6));
  const Scenario b = load_scenario_file(
      scenario("pgm5", std::string(kSlope) + "    file: grid5.pgm\n    height_scale: 0.01\n"));
  EXPECT_EQ(b.terrain.heightfield.heights, c.terrain.heightfield.heights);
  write("grid16.pgm", std::string("P5 3 2 1000\n") +
                          std::string("\x00\x00\x00\x0a\x00\x14\x00\x0a\x00\x14\x00\x1e", 12));
  const Scenario w = load_scenario_file(
      scenario("pgm16", std::string(kSlope) + "    file: grid16.pgm\n    height_scale: 0.001\n"));
  EXPECT_EQ(w.terrain.heightfield.heights, c.terrain.heightfield.heights);
}

TEST(HeightfieldFile, TheShippedTerrainsLoadWithinTheirStatedSlope) {
  const Scenario s = load_scenario_file(kScenarios + "rolling_hills_heightfield.yaml");
  ASSERT_FALSE(s.terrain.heightfield.empty());
  EXPECT_LE(s.terrain.heightfield.steepest_slope(), s.terrain.heightfield.max_slope);
  const Scenario t = load_scenario_file(kScenarios + "heightfield_test.yaml");
  ASSERT_FALSE(t.terrain.heightfield.empty());
}

TEST(HeightfieldFile, KeysAreChecked) {
  const std::string key = "terrain.heightfield";
  expect_error("none", kSlope, key, "exactly one of 'heights'");
  write("ok.csv", "0, 0\n0, 0\n");
  expect_error("both", std::string(kSlope) + "    heights: [[0, 0], [0, 0]]\n    file: ok.csv\n",
               key, "exactly one of 'heights'");
  expect_error("no_slope", "    heights: [[0, 0], [0, 0]]\n", key + ".max_slope_deg",
               "missing required key");
  expect_error("slope60", "    max_slope_deg: 60\n    heights: [[0, 0], [0, 0]]\n",
               key + ".max_slope_deg", "must be in [0.1, 59.9]");
  expect_error("pgm_scale", std::string(kSlope) + "    file: grid.pgm\n", key + ".height_scale",
               "required with a .pgm file");
  expect_error("extension", std::string(kSlope) + "    file: grid.txt\n", key + ".file",
               "must end in .csv or .pgm");
}

TEST(HeightfieldFile, BadInlineRows) {
  const std::string key = "terrain.heightfield.heights";
  expect_error("ragged", std::string(kSlope) + "    heights: [[0, 0, 0], [0, 0]]\n", key + "[1]",
               "2 values, row 0 has 3");
  expect_error("one_row", std::string(kSlope) + "    heights: [[0, 0, 0]]\n", key,
               "at least 2 rows and 2 columns");
  expect_error("nan", std::string(kSlope) + "    heights: [[0, 0], [0, .nan]]\n", key + "[1][1]",
               "finite");
  expect_error("word", std::string(kSlope) + "    heights: [[0, 0], [0, x]]\n", key + "[1][1]",
               "must be a number");
  expect_error("negative", std::string(kSlope) + "    heights: [[0, 0], [0, -0.01]]\n", key,
               "row 1, column 1: height -0.01");
  // 0.05 m over a 0.1 m cell: 26.6 deg, more than the stated 20.
  expect_error("steep", std::string(kSlope) + "    heights: [[0, 0.05], [0, 0.05]]\n", key,
               "a triangle is inclined 26.56");
}

TEST(HeightfieldFile, BadGridFilesNameTheFileAndWhere) {
  const std::string key = "terrain.heightfield.file";
  const auto bad_file = [&](const std::string& name, const std::string& bytes,
                            const std::string& why) {
    write(name, bytes);
    const std::string extra = name.size() > 4 && name.substr(name.size() - 4) == ".pgm"
                                  ? "    height_scale: 0.01\n"
                                  : "";
    const ConfigError e = load_error(
        scenario("bad_" + name, std::string(kSlope) + "    file: " + name + "\n" + extra));
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.reason().find("terrain file " + dir() + name + ": "), std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
  };
  bad_file("word.csv", "0, 0\n0, abc\n", "line 2, column 2: not a number: 'abc'");
  bad_file("empty_field.csv", "0, 0\n0,\n", "line 2, column 2: not a number");
  bad_file("inf.csv", "0, 0\n0, inf\n", "line 2, column 2: must be a finite number");
  bad_file("ragged.csv", "0, 0, 0\n# c\n0, 0\n", "line 3: 2 values, the first row has 3");
  bad_file("one_col.csv", "0\n0\n", "at least 2 rows and 2 columns, got 2 x 1");
  bad_file("magic.pgm", "P6 2 2 255\n", "not a PGM grey map");
  bad_file("short.pgm", std::string("P5 2 2 255\n") + std::string("\x00\x01\x02", 3),
           "binary data is 3 bytes, not width * height * 1 = 4");
  bad_file("level.pgm", "P2 2 2 9\n0 1 2 10\n", "sample 3: '10' is not a grey level");
  bad_file("few.pgm", "P2 2 2 9\n0 1 2\n", "holds 3 samples, not width * height = 4");
  bad_file("huge.pgm", "P2 1000 1000 9\n", "1000 x 1000 samples, more than the 250000 allowed");
  bad_file("empty.csv", "# nothing\n", "at least 2 rows and 2 columns, got 0 x 0");
  std::filesystem::remove(dir() + "missing.csv");
  const ConfigError m =
      load_error(scenario("missing", std::string(kSlope) + "    file: missing.csv\n"));
  EXPECT_EQ(m.key(), key);
  EXPECT_NE(m.reason().find("cannot open"), std::string::npos) << m.what();
  // A negative height from a file: the file key, and the sample's row and column.
  write("neg.csv", "0, 0\n0, -1\n");
  expect_error("neg", std::string(kSlope) + "    file: neg.csv\n", key, "row 1, column 1");
}

}  // namespace
}  // namespace io
}  // namespace lpv_tracker
