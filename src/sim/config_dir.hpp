// Where lpv_tracker::wiring finds the shipped config files (gains/, robots/, scenarios/,
// calibration/), for the default gain files (docs/design.md section 1, "Installed package").
#pragma once

#include <string>

namespace lpv_tracker {
namespace sim {
namespace detail {

/// The first of: the environment variable LPV_TRACKER_CONFIG_DIR (when set and not empty); the
/// installed config/ relative to the installed file holding this code (the shared library, or
/// the app or ROS node it is linked into: PREFIX/share/lpv_tracker/config, whichever --prefix
/// it was installed to); the source tree's config/ (the build tree: apps, tests, ROS nodes);
/// the configured prefix's config/. Only a directory with a gains/ subdirectory counts, but for
/// the environment variable and the last one.
std::string config_dir();

}  // namespace detail
}  // namespace sim
}  // namespace lpv_tracker
