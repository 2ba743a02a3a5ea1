// lpv_tracker::node alone: a ControllerCore on a straight reference, fed fresh odometry and IMU
// samples on the line (a robot at rest on a 0.1 rad slope) and stepped by the timer, tracks:
// a forward command, no stale or invalid input, the Kalman pitch at the slope.
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "lpv_tracker/node/controller_core.hpp"

int main() {
  namespace lt = lpv_tracker;
  namespace ln = lpv_tracker::node;
  constexpr double kDt = 0.01, kSpeed = 0.3, kPitch = 0.1, kT0 = 100.0;  // [s], [m/s], [rad]
  ln::ControllerCoreConfig c;
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(100.0, kSpeed)};
  ref.speed_transition_time = 0.0;
  c.reference = ref;
  c.kalman.r = 1e-4;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  ln::ControllerCore core(c);

  ln::ControlStep last{};
  for (int k = 0; k < 50; ++k) {
    const double t = kT0 + k * kDt;
    const ln::Stamp now = ln::stamp_from_seconds(t);
    ln::StampedImu imu;
    imu.stamp = now;
    imu.sample.specific_force << 9.81 * std::sin(kPitch), 0.0, 9.81 * std::cos(kPitch);
    core.on_imu(imu, now);
    ln::OdometrySample odom;
    odom.stamp = now;
    odom.pose = {kSpeed * (t - kT0), 0.0, 0.0};
    odom.pitch = kPitch;
    core.on_odometry(odom, now);
    const ln::Reaction r = core.on_timer(now);
    CHECK(r.step != nullptr, "no control step at t = %g", t);
    last = *r.step;
  }
  CHECK(last.cmd.v > 0.1 && std::isfinite(last.cmd.omega), "cmd v %g omega %g", last.cmd.v,
        last.cmd.omega);
  CHECK(!last.status.odom_stale && !last.status.imu_stale && !last.status.input_invalid,
        "inputs stale or invalid");
  CHECK(last.status.step == 50, "steps %llu", (unsigned long long)last.status.step);
  CHECK(std::fabs(last.status.pitch_kf - kPitch) < 0.01, "Kalman pitch %g", last.status.pitch_kf);
  std::printf("node: 50 steps, cmd v %.3f m/s, Kalman pitch %.4f rad\n", last.cmd.v,
              last.status.pitch_kf);
  return 0;
}
