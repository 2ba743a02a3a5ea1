// Every loader of lpv_tracker_io (gain, robot, scenario, calibration) against the corpus of
// malformed files tests/fuzz/corpus/<loader>/ (written by tests/fuzz/make_corpus.py, plus the
// inputs that once crashed a loader under libFuzzer). Each file's first line names the expected
// outcome: "# expect: KEY" -> a ConfigError whose key() is KEY, "# expect: (file)" -> a
// ConfigError about the whole file (empty key), "# expect: ok" -> it loads; a zero-byte file
// expects "(file)". A ConfigError must name the file: what() = "FILE: KEY: reason". Any other
// exception type, or none where one is due, fails. The same corpora also seed the fuzzers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "lpv_tracker/io/calibration_file.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/robot_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"

namespace lpv_tracker {
namespace io {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(LPV_TRACKER_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
const std::vector<std::string> kLoaders = {"gain", "robot", "scenario", "calibration"};

/// Loads `path` with the loader of `kind` and checks the result's own invariants; throws what
/// the loader throws.
void load(const std::string& kind, const std::string& path) {
  if (kind == "gain") {
    const GainFile g = load_gain_file(path);
    EXPECT_TRUE(g.verified()) << path;
    EXPECT_NO_THROW(g.schedule.validate()) << path;
  } else if (kind == "robot") {
    const sim::RobotParams p = load_robot_file(path);
    EXPECT_NO_THROW(p.validate()) << path;
  } else if (kind == "scenario") {
    const Scenario s = load_scenario_file(path);
    EXPECT_NO_THROW(s.robot.validate()) << path;
    EXPECT_NO_THROW(s.terrain.validate()) << path;
    EXPECT_NO_THROW(s.imu.validate()) << path;
    EXPECT_TRUE(std::isfinite(s.duration) && s.duration > 0.0) << path;
  } else if (kind == "calibration") {
    const CalibrationFile c = load_calibration_file(path);
    EXPECT_NO_THROW(c.apply_to(KalmanPitchConfig<double>{}).validate()) << path;
    // What the writer makes of an accepted file reads back to the same values.
    const fs::path again = fs::path(LPV_TRACKER_BINARY_DIR) / "malformed_corpus_roundtrip.yaml";
    std::ofstream(again) << format_calibration_yaml(c);
    const CalibrationFile back = load_calibration_file(again.string());
    EXPECT_EQ(back.recording, c.recording) << path;
    EXPECT_EQ(back.tool, c.tool) << path;
    EXPECT_DOUBLE_EQ(back.q, c.q) << path;
    EXPECT_DOUBLE_EQ(back.r, c.r) << path;
    EXPECT_EQ(back.fit.has_value(), c.fit.has_value()) << path;
  } else {
    FAIL() << "no loader " << kind;
  }
}

struct Case {
  std::string path;
  std::string expect;  ///< "ok", "(file)" or a key
};

std::vector<Case> corpus(const std::string& kind) {
  std::vector<Case> out;
  for (const auto& entry : fs::directory_iterator(kCorpus / kind)) {
    if (!entry.is_regular_file()) continue;
    Case c{entry.path().string(), "(file)"};
    std::ifstream in(c.path, std::ios::binary);
    std::string first;
    std::getline(in, first);
    const std::string tag = "# expect: ";
    if (first.rfind(tag, 0) == 0)
      c.expect = first.substr(tag.size());
    else
      EXPECT_EQ(fs::file_size(entry.path()), 0u) << c.path << ": no '# expect: ' first line";
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.path < b.path; });
  return out;
}

/// One corpus file: the expected outcome, or a failure message (empty when as expected).
std::string check(const std::string& kind, const Case& c) {
  try {
    load(kind, c.path);
  } catch (const ConfigError& e) {
    const std::string key = c.expect == "(file)" ? std::string() : c.expect;
    if (c.expect == "ok") return std::string("unexpected ConfigError: ") + e.what();
    if (e.file() != c.path) return "ConfigError names file '" + e.file() + "'";
    if (e.key() != key)
      return "ConfigError key '" + e.key() + "', expected '" + key + "' (" + e.what() + ")";
    if (e.reason().empty()) return "ConfigError without a reason";
    const std::string prefix = c.path + ": " + (key.empty() ? "" : key + ": ");
    if (std::string(e.what()).rfind(prefix, 0) != 0)
      return std::string("what() does not start with 'FILE: KEY: ': ") + e.what();
    return "";
  } catch (const std::exception& e) {
    return std::string("wrong exception type (not ConfigError): ") + e.what();
  } catch (...) {
    return "non-std exception";
  }
  if (c.expect != "ok") return "loaded, expected a ConfigError on '" + c.expect + "'";
  return "";
}

class MalformedCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(MalformedCorpus, EveryFileGivesTheExpectedConfigError) {
  const std::string kind = GetParam();
  const std::vector<Case> cases = corpus(kind);
  ASSERT_FALSE(cases.empty()) << (kCorpus / kind);
  for (const Case& c : cases) {
    const std::string failure = check(kind, c);
    EXPECT_TRUE(failure.empty()) << fs::path(c.path).filename().string() << ": " << failure;
  }
}

// The corpus covers every kind of malformed input docs/design.md section 10 lists, and some valid
// files (the fuzzers' best seeds). Categories are file-name prefixes.
TEST_P(MalformedCorpus, CoversEveryCategory) {
  const std::string kind = GetParam();
  std::map<std::string, int> count;
  const std::vector<std::string> categories = {
      "ok_",  "empty_", "truncated_", "wrong_type_", "nan_",
      "inf_", "huge_",  "unknown_",   "not_yaml_",   "duplicate_key"};
  for (const Case& c : corpus(kind)) {
    const std::string name = fs::path(c.path).filename().string();
    for (const auto& cat : categories)
      if (name.rfind(cat, 0) == 0) ++count[cat];
  }
  for (const auto& cat : categories) EXPECT_GE(count[cat], 1) << kind << ": no '" << cat << "*'";
}

// Cross-feeding: every loader against every other loader's corpus. Nothing may escape but a
// ConfigError naming the file (a file of another type is at best an unknown-key error).
TEST_P(MalformedCorpus, OtherLoadersGiveOnlyConfigErrors) {
  const std::string kind = GetParam();
  for (const std::string& other : kLoaders) {
    if (other == kind) continue;
    for (const Case& c : corpus(other)) {
      try {
        load(kind, c.path);
        ADD_FAILURE() << kind << " loader accepted " << c.path;
      } catch (const ConfigError& e) {
        EXPECT_EQ(e.file(), c.path);
        EXPECT_FALSE(e.reason().empty()) << c.path;
      } catch (const std::exception& e) {
        ADD_FAILURE() << kind << " loader on " << c.path << ": wrong exception type: " << e.what();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Loaders, MalformedCorpus, ::testing::ValuesIn(kLoaders),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// Files that cannot be read at all.
TEST(MalformedCorpus, MissingFileAndDirectoryAreConfigErrors) {
  const std::string missing = (kCorpus / "no_such_file.yaml").string();
  const std::string dir = (kCorpus / "gain").string();
  for (const std::string& kind : kLoaders) {
    for (const std::string& path : {missing, dir}) {
      try {
        load(kind, path);
        ADD_FAILURE() << kind << " loaded " << path;
      } catch (const ConfigError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.key(), "") << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << kind << " on " << path << ": wrong exception type: " << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace io
}  // namespace lpv_tracker
