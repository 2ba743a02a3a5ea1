// libFuzzer harness of the robot-file loader (load_robot_file). Accepted outcomes: RobotParams
// that pass their own validate(), or a ConfigError naming the file.
#include <cstdint>

#include "fuzz_support.hpp"
#include "lpv_tracker/io/robot_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = (lpv_fuzz::scratch_dir() / "robot.yaml").string();
  lpv_fuzz::write_file(path, data, size);
  try {
    const lpv_tracker::sim::RobotParams p = lpv_tracker::io::load_robot_file(path);
    p.validate();  // throws std::invalid_argument (a crash here) if the loader let bad values in
  } catch (const lpv_tracker::io::ConfigError& e) {
    LPV_FUZZ_CHECK(e.file() == path);
    LPV_FUZZ_CHECK(!e.reason().empty());
  }
  return 0;
}
