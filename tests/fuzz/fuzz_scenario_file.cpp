// libFuzzer harness of the scenario-file loader (load_scenario_file). The input is written to
// SCRATCH/tests/fuzz/corpus/scenario/input.yaml next to a copy of config/robots/default.yaml at
// SCRATCH/config/robots/default.yaml, so the corpus's "robot:
// ../../../../config/robots/default.yaml" resolves as it does in the source tree. Accepted
// outcomes: a Scenario whose parts pass their validate(), or a ConfigError naming the scenario
// file.
#include <cstdint>
#include <filesystem>

#include "fuzz_support.hpp"
#include "lpv_tracker/io/scenario_file.hpp"

namespace fs = std::filesystem;

namespace {

const std::string& input_path() {
  static const std::string path = [] {
    const fs::path root = lpv_fuzz::scratch_dir();
    fs::create_directories(root / "config" / "robots");
    fs::copy_file(fs::path(LPV_TRACKER_SOURCE_DIR) / "config" / "robots" / "default.yaml",
                  root / "config" / "robots" / "default.yaml",
                  fs::copy_options::overwrite_existing);
    return (root / "tests" / "fuzz" / "corpus" / "scenario" / "input.yaml").string();
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = input_path();
  lpv_fuzz::write_file(path, data, size);
  try {
    const lpv_tracker::io::Scenario s = lpv_tracker::io::load_scenario_file(path);
    s.robot.validate();
    s.terrain.validate();
    s.imu.validate();
    s.plant_config().validate();
    const lpv_tracker::ReferenceTrajectory<double> ref(s.reference);
    LPV_FUZZ_CHECK(s.duration > 0.0 && s.control_dt >= s.physics_dt);
    for (const auto& d : s.disturbances) d.validate();
  } catch (const lpv_tracker::io::ConfigError& e) {
    LPV_FUZZ_CHECK(e.file() == path);
    LPV_FUZZ_CHECK(!e.reason().empty());
  }
  return 0;
}
