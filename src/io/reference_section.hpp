// The `reference` section of a scenario file (start, speed_transition_time, segments), shared by
// the scenario loader and the reference-only file's (reference_file.cpp). Internal to src/io.
#pragma once

#include <yaml-cpp/yaml.h>

#include "lpv_tracker/reference_trajectory.hpp"
#include "strict_yaml_reader.hpp"

namespace lpv_tracker {
namespace io {
namespace detail {

/// Reads and validates a `reference` mapping (keys and ranges as in scenario files); throws
/// ConfigError "FILE: reference.<key>: why".
ReferenceTrajectoryConfig<double> read_reference_section(const StrictReader& rd,
                                                         const YAML::Node& n);

}  // namespace detail
}  // namespace io
}  // namespace lpv_tracker
