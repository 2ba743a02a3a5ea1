// Strict loader of reference-only files: a YAML mapping that holds a `reference` section as a
// scenario file's (start, speed_transition_time, segments; the same keys and ranges,
// docs/outputs.md) and nothing of the simulation (robot, terrain, imu, ... are rejected naming
// the key). What `controller.launch reference:=FILE` reads for a robot that is not simulated.
#pragma once

#include <string>

#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/reference_trajectory.hpp"

namespace lpv_tracker {
namespace io {

/// Reads and validates the file (a regular file of at most 1 MiB). Throws ConfigError
/// "FILE: KEY: why".
ReferenceTrajectoryConfig<double> load_reference_file(const std::string& path);

}  // namespace io
}  // namespace lpv_tracker
