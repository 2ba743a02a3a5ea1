// Strict loader of robot files (config/robots/*.yaml): the parameters of the simulated
// differential-drive robot. Every key is required; unknown keys, wrong types and non-finite
// numbers are errors. The key list, with units, is the comment block of
// config/robots/default.yaml.
#pragma once

#include <string>

#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/sim/robot_params.hpp"

namespace lpv_tracker {
namespace io {

/// Reads and validates a robot file. Throws ConfigError naming the file and the key.
sim::RobotParams load_robot_file(const std::string& path);

}  // namespace io
}  // namespace lpv_tracker
