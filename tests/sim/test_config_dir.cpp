// Where lpv_tracker::wiring finds its default gain files (src/sim/config_dir.cpp): in the build
// tree the source tree's config/ (tests and apps never read an installed copy), or the directory
// the environment variable LPV_TRACKER_CONFIG_DIR names. The installed lookup (PREFIX/share/
// lpv_tracker/config next to an installed program) is checked by tests/install_consumer.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "lpv_tracker/sim/wiring.hpp"

namespace fs = std::filesystem;
namespace ls = lpv_tracker::sim;

namespace {

const fs::path kSourceGains = fs::path(LPV_TRACKER_SOURCE_DIR) / "config/gains";

/// Sets LPV_TRACKER_CONFIG_DIR for one scope (each test runs in its own process).
struct ConfigDirVariable {
  explicit ConfigDirVariable(const char* value) { setenv("LPV_TRACKER_CONFIG_DIR", value, 1); }
  ~ConfigDirVariable() { unsetenv("LPV_TRACKER_CONFIG_DIR"); }
};

}  // namespace

TEST(DefaultConfigDir, BuildTreeUsesTheSourceTree) {
  unsetenv("LPV_TRACKER_CONFIG_DIR");
  EXPECT_TRUE(fs::equivalent(ls::default_gain_file(ls::ControllerKind::lpv),
                             kSourceGains / "paper.yaml"));
  EXPECT_TRUE(fs::equivalent(ls::default_gain_file(ls::ControllerKind::linear),
                             kSourceGains / "linear.yaml"));
  EXPECT_TRUE(fs::equivalent(ls::default_polytope_gain_file(), kSourceGains / "paper.yaml"));
}

TEST(DefaultConfigDir, EnvironmentVariableNamesTheDirectory) {
  const ConfigDirVariable dir("/elsewhere/config");
  EXPECT_EQ(ls::default_gain_file(ls::ControllerKind::lpv), "/elsewhere/config/gains/paper.yaml");
  EXPECT_EQ(ls::default_gain_file(ls::ControllerKind::linear),
            "/elsewhere/config/gains/linear.yaml");
  EXPECT_EQ(ls::default_polytope_gain_file(), "/elsewhere/config/gains/paper.yaml");
  // A missing directory is the loader's error, naming the file.
  ls::ControllerChoice choice;
  try {
    ls::load_controller_spec(choice);
    FAIL() << "loaded a gain file from a missing directory";
  } catch (const ls::SpecError& e) {
    EXPECT_EQ(e.option(), "gains");
    EXPECT_NE(std::string(e.what()).find("/elsewhere/config/gains/paper.yaml"), std::string::npos)
        << e.what();
  }
}

TEST(DefaultConfigDir, EmptyEnvironmentVariableIsIgnored) {
  const ConfigDirVariable dir("");
  EXPECT_TRUE(fs::equivalent(ls::default_gain_file(ls::ControllerKind::lpv),
                             kSourceGains / "paper.yaml"));
}
