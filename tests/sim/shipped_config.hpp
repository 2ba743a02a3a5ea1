// The shipped configuration files (config/) as the closed-loop sim tests load them: scenarios by
// name, the paper's gains per controller, and a run to its end.
#pragma once

#include <string>
#include <vector>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

namespace lpv_tracker {
namespace sim {
namespace test {

/// config/RELATIVE in this source tree.
inline std::string config_file(const std::string& relative) {
  return std::string(LPV_TRACKER_SOURCE_DIR) + "/config/" + relative;
}

/// config/scenarios/NAME.yaml (NAME may hold a folder: "faults/low_friction_ramp").
inline io::Scenario shipped_scenario(const std::string& name) {
  return io::load_scenario_file(config_file("scenarios/" + name + ".yaml"));
}

/// The gains lpv_sim gives the controller by default: config/gains/linear.yaml for the linear
/// controller, the paper's LPV gain (config/gains/paper.yaml) for the others.
inline GainSchedule<double> shipped_gains(ControllerKind kind) {
  return io::load_gain_file(config_file(kind == ControllerKind::linear ? "gains/linear.yaml"
                                                                       : "gains/paper.yaml"))
      .schedule;
}

/// Every row of a closed-loop run of `scenario` with `options`, to its end.
inline std::vector<TraceRow> run_rows(const io::Scenario& scenario,
                                      const ClosedLoopOptions& options) {
  ClosedLoop loop(scenario, options);
  std::vector<TraceRow> rows;
  while (!loop.finished()) rows.push_back(loop.step());
  return rows;
}

}  // namespace test
}  // namespace sim
}  // namespace lpv_tracker
