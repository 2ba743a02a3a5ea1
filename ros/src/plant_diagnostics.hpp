// The plant node's health, counted as it runs and reported on `diagnostics`
// (diagnostic_msgs/DiagnosticArray) with diagnostic_updater's DiagnosticStatusWrapper. The node
// publishes it itself, once per ~diagnostic_period of simulated time, at the end and on a
// physics failure, stamped with the plant's instant: not through diagnostic_updater::Updater,
// whose publisher queue of 1 drops messages when lockstep outruns a subscriber and whose period
// is wall time (the recording needs every message, at the same instants in every run).
//
// Three statuses, named "<node name>: <task>" (as diagnostic_updater names them):
//   cmd_vel  ERROR while the newest cmd_vel is invalid (non-finite or overflowing: wheels
//            stopped); WARN from a cmd_vel timeout (realtime, wheels stopped) until the next
//            command, or when, since the last report, a command was scaled to the wheel speed
//            limit (curvature kept); else OK (before the first command: OK "waiting for
//            cmd_vel").
//   physics  ERROR after a blow-up or a non-finite state (the node stops, exit 3); WARN when,
//            since the last report, a motor was at its torque limit (wheels.max_torque) at a
//            control instant or a wheel odometry update was rejected; else OK.
//   clock    simulated time, wall time and the real-time factor; realtime: WARN when steps
//            started late (the node could not keep up with control_dt / rate_factor).
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include <cstdint>
#include <string>

namespace lpv_tracker {
namespace ros_layer {

struct PlantHealth {
  using Level = unsigned char;
  static constexpr Level kOk = diagnostic_msgs::DiagnosticStatus::OK;
  static constexpr Level kWarn = diagnostic_msgs::DiagnosticStatus::WARN;
  static constexpr Level kError = diagnostic_msgs::DiagnosticStatus::ERROR;

  // cmd_vel, since the start
  std::uint64_t commands = 0;  ///< cmd_vel messages received during the run
  std::uint64_t invalid = 0;   ///< non-finite or overflowing (wheels stopped)
  std::uint64_t scaled = 0;    ///< beyond the wheel speed limit (scaled down)
  std::uint64_t timeouts = 0;  ///< realtime: no cmd_vel for cmd_vel_timeout (wheels stopped)
  bool cmd_invalid = false;    ///< the newest cmd_vel was invalid
  bool cmd_timed_out = false;  ///< realtime: no cmd_vel since the last timeout
  // physics
  std::uint64_t torque_limited_steps = 0;  ///< control instants with a motor at its torque limit
  std::uint64_t odometry_rejected = 0;     ///< wheel odometry updates skipped (non-finite)
  std::string failure;                     ///< a blow-up or non-finite state (empty: none)
  // clock
  std::uint64_t late_steps = 0;  ///< realtime: steps that started after their wall instant

  /// Fills out's three statuses from the counts now and those at the last report (WARNs are
  /// about what happened in between), then remembers these.
  void report(const std::string& node, const std::string& mode, double sim_time,
              double wall_time, double rate_factor, std::uint64_t physics_steps, bool push_active,
              diagnostic_msgs::DiagnosticArray& out) {
    using W = diagnostic_updater::DiagnosticStatusWrapper;
    W cmd, physics, clock;
    const std::string hw = "simulated robot";

    cmd.name = node + ": cmd_vel";
    cmd.hardware_id = hw;
    if (cmd_invalid)
      cmd.summary(kError, "invalid cmd_vel (non-finite or overflowing): wheels stopped");
    else if (cmd_timed_out || timeouts > last_.timeouts)
      cmd.summary(kWarn, "cmd_vel timed out: wheels stopped");
    else if (scaled > last_.scaled)
      cmd.summary(kWarn, "cmd_vel beyond the wheel speed limit: scaled down, curvature kept");
    else if (commands == 0)
      cmd.summary(kOk, "waiting for cmd_vel");
    else
      cmd.summary(kOk, "commands applied");
    cmd.add("commands received", commands);
    cmd.add("invalid (wheels stopped)", invalid);
    cmd.add("scaled to the wheel speed limit", scaled);
    cmd.add("timeouts", timeouts);

    physics.name = node + ": physics";
    physics.hardware_id = hw;
    if (!failure.empty())
      physics.summary(kError, failure);
    else if (torque_limited_steps > last_.torque_limited_steps)
      physics.summary(kWarn, "a wheel motor at its torque limit");
    else if (odometry_rejected > last_.odometry_rejected)
      physics.summary(kWarn, "wheel odometry update rejected (non-finite)");
    else
      physics.summary(kOk, "ok");
    physics.add("physics steps", physics_steps);
    physics.add("control instants at the torque limit", torque_limited_steps);
    physics.add("wheel odometry updates rejected", odometry_rejected);
    physics.add("push active", push_active);

    clock.name = node + ": clock";
    clock.hardware_id = hw;
    if (late_steps > last_.late_steps)
      clock.summary(kWarn, "steps started late: slower than control_dt / rate_factor");
    else
      clock.summary(kOk, mode);
    clock.add("mode", mode);
    clock.add("simulated time [s]", sim_time);
    clock.add("wall time [s]", wall_time);
    clock.add("real-time factor", wall_time > 0 ? sim_time / wall_time : 0.0);
    clock.add("rate_factor", rate_factor);
    clock.add("late steps", late_steps);

    out.status.assign({cmd, physics, clock});
    last_ = {timeouts, scaled, torque_limited_steps, odometry_rejected, late_steps};
  }

 private:
  struct Counts {
    std::uint64_t timeouts = 0, scaled = 0, torque_limited_steps = 0, odometry_rejected = 0,
                  late_steps = 0;
  };
  Counts last_;  ///< at the last report
};

}  // namespace ros_layer
}  // namespace lpv_tracker
