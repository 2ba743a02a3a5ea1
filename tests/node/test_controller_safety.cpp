// ControllerCore's last stage (command_safety.hpp) and its time rules: command limits on every
// step (stops included), the pose-jump and tracking-error gate, the end of the reference
// (stop, quiet, hold; never quiet in lockstep), zero stamps, stamps far away, the clock
// tolerance and the reference start. End to end on a roscore: tests/ros/test_command_safety.py.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "lpv_tracker/node/controller_core.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using ln::test::limits;
using ln::DiagnosticLevel;

namespace {

constexpr double kDt = 0.01;      // [s]
constexpr double kTimeout = 0.1;  // [s]
constexpr double kSpeed = 0.3;    // [m/s]
constexpr double kT0 = 100.0;     // [s] first stamp
constexpr double kVMax = 0.5;     // [m/s]
constexpr double kAMax = 1.0;     // [m/s^2]

ln::ControllerCoreConfig config(double length = 100.0) {
  ln::ControllerCoreConfig c;
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(length, kSpeed)};
  ref.speed_transition_time = 0.0;
  c.reference = ref;
  c.kalman.r = 1e-4;
  c.odom_timeout = kTimeout;
  c.imu_timeout = kTimeout;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  c.diagnostic_period = 0.2;
  c.control_period = kDt;
  return c;
}

ln::ControllerCoreConfig limited(double length = 100.0) {
  ln::ControllerCoreConfig c = config(length);
  c.safety.limits.linear = limits(kVMax, kAMax);
  c.safety.limits.angular = limits(2.0, 4.0);
  return c;
}

/// An IMU at rest on level ground, stamped t.
ln::StampedImu level_imu(double t) {
  ln::StampedImu m;
  m.stamp = at(t);
  m.sample.specific_force << 0.0, 0.0, 9.81;
  return m;
}

/// A robot that follows its commands exactly (a kinematic plant), fed to the core as the node
/// does: IMU, odometry, then a timer tick, all stamped t with the clock at t.
class Loop {
 public:
  explicit Loop(ln::ControllerCoreConfig c) : core(std::move(c)) {}

  const ln::ControlStep& step(double t, double clock) {
    core.on_imu(level_imu(t), at(clock));
    ln::OdometrySample o;
    o.stamp = at(t);
    o.pose = {x + offset_x, y, psi};
    core.on_odometry(o, at(clock));
    const ln::Reaction r = core.on_timer(at(clock));
    EXPECT_NE(r.step, nullptr);
    last = *r.step;
    if (last.publish_diagnostics) control = last.control, inputs = last.inputs;
    // the robot moves by the command (if published; none: it keeps the last one)
    if (last.publish_cmd) cmd = last.cmd;
    x += cmd.v * std::cos(psi) * kDt;
    y += cmd.v * std::sin(psi) * kDt;
    psi += cmd.omega * kDt;
    return last;
  }
  const ln::ControlStep& step(double t) { return step(t, t); }

  ln::ControllerCore core;
  ln::ControlStep last{};
  ln::ControlDiagnostic control{};
  ln::InputsDiagnostic inputs{};
  lt::Command<double> cmd{};
  double x = 0, y = 0, psi = 0;
  double offset_x = 0;  ///< added to the odometry (a jump, a far path)
};

/// A planner's straight path along x from x0 at t1 [s of stamp time since the first stamp].
struct LineFrom final : ln::TimedReference {
  LineFrom(double x0, double t1) : x0(x0), t1(t1) {}
  lt::ReferenceSample<double> evaluate(double t) const noexcept override {
    lt::ReferenceSample<double> s;
    s.x = x0 + kSpeed * (t - t1);
    s.v_r0 = kSpeed;
    return s;
  }
  double start_time() const noexcept override { return t1; }
  double x0, t1;
};

bool has(const char* message, const char* needle) { return std::strstr(message, needle); }

/// Every step's |v| <= kVMax and |dv| <= kAMax kDt (stamps kDt apart).
void expect_within_limits(const std::vector<double>& v) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_LE(std::abs(v[k]), kVMax) << k;
    const double prev = k == 0 ? 0.0 : v[k - 1];
    EXPECT_LE(std::abs(v[k] - prev), kAMax * kDt * (1 + 1e-9)) << k;
  }
}

}  // namespace

TEST(ControllerSafety, PoseJumpStopsWithinTheLimitsAndLatchesUntilANewReference) {
  Loop f(limited());
  std::vector<double> v;
  double t = kT0;
  for (int k = 0; k < 100; ++k, t += kDt) v.push_back(f.step(t).cmd.v);
  ASSERT_GT(v.back(), 0.2);  // tracking
  f.offset_x = 50.0;         // the odometry jumps 50 m
  for (int k = 0; k < 100; ++k, t += kDt) {
    v.push_back(f.step(t).cmd.v);
    EXPECT_TRUE(f.last.status.pose_jump) << k;
  }
  expect_within_limits(v);
  EXPECT_EQ(v.back(), 0.0);
  EXPECT_EQ(f.control.level, DiagnosticLevel::error);
  EXPECT_TRUE(has(f.control.message, "pose jump")) << f.control.message;
  EXPECT_NEAR(f.control.jump_distance, 50.0, 0.1);
  f.offset_x = 0.0;  // back: still latched (only a new reference clears it)
  for (int k = 0; k < 20; ++k, t += kDt) EXPECT_EQ(f.step(t).cmd.v, 0.0);
  EXPECT_TRUE(f.last.status.pose_jump);
  f.core.set_timed_reference(std::make_shared<LineFrom>(0.0, 0.0));
  f.step(t);
  EXPECT_FALSE(f.last.status.pose_jump);
}

TEST(ControllerSafety, WithoutLimitsAJumpIsChased) {
  // the behaviour the limits and the gate replace: a 50 m jump gives a huge command
  Loop f(config());
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) f.step(t);
  f.offset_x = 50.0;
  EXPECT_GT(std::abs(f.step(t).cmd.v), 10.0);
}

TEST(ControllerSafety, UnreachableReferenceStopsAndResumesWhenBackInRange) {
  ln::ControllerCoreConfig c = limited();
  c.reference.reset();
  c.safety.max_tracking_error = 1.0;
  Loop f(c);
  f.core.set_timed_reference(std::make_shared<LineFrom>(-5.0, 0.0));  // 5 m behind the robot
  std::vector<double> v;
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) {
    v.push_back(f.step(t).cmd.v);
    EXPECT_TRUE(f.last.status.tracking_error_exceeded) << k;
    EXPECT_FALSE(f.last.status.pose_jump) << k;
  }
  expect_within_limits(v);
  EXPECT_EQ(v.back(), 0.0);
  EXPECT_EQ(f.control.level, DiagnosticLevel::error);
  EXPECT_TRUE(has(f.control.message, "max_tracking_error")) << f.control.message;
  // not latched: a new path from where the robot is, and it tracks again
  f.core.set_timed_reference(std::make_shared<LineFrom>(f.x, t - kT0));
  for (int k = 0; k < 100; ++k, t += kDt) f.step(t);
  EXPECT_FALSE(f.last.status.tracking_error_exceeded);
  EXPECT_GT(f.last.cmd.v, 0.2);
  EXPECT_EQ(f.control.level, DiagnosticLevel::ok);
}

TEST(ControllerSafety, LimitedStepsAreFlaggedInStatusAndDiagnostics) {
  ln::ControllerCoreConfig c = limited();
  c.safety.limits.linear.max_acceleration = 0.5;  // the start (0 -> 0.3 m/s) binds
  Loop f(c);
  const ln::ControlStep& s = f.step(kT0);
  EXPECT_TRUE(s.status.command_limited);
  EXPECT_NE(s.status.status & 16u, 0u);  // acceleration_limited
  EXPECT_NEAR(s.cmd.v, 0.5 * kDt, 1e-12);
  EXPECT_EQ(f.control.level, DiagnosticLevel::warn);
  EXPECT_TRUE(has(f.control.message, "acceleration limit")) << f.control.message;
  EXPECT_EQ(f.control.limited, 1u);
}

TEST(ControllerSafety, ReferenceEndStopsThenGoesQuietAndIsOkAtRest) {
  ln::ControllerCoreConfig c = limited(0.3);  // 1 s of reference
  c.safety.end_stop_duration = 0.2;
  Loop f(c);
  double t = kT0;
  int published_after_end = 0, quiet = 0;
  for (int k = 0; k < 300; ++k, t += kDt) {
    f.step(t);
    if (!f.last.status.reference_finished) continue;
    EXPECT_TRUE(f.last.status.reference_end_stop);
    if (f.last.publish_cmd) {
      EXPECT_EQ(quiet, 0) << "published again after going quiet";
      ++published_after_end;
    } else {
      ++quiet;
    }
    EXPECT_EQ(f.last.status.cmd_published, f.last.publish_cmd);
  }
  EXPECT_GE(published_after_end, 20);  // the stop, for end_stop_duration at least
  EXPECT_GT(quiet, 100);
  EXPECT_EQ(f.last.cmd.v, 0.0);
  EXPECT_EQ(f.control.level, DiagnosticLevel::ok);
  EXPECT_TRUE(has(f.control.message, "reference finished")) << f.control.message;
}

TEST(ControllerSafety, HoldKeepsPublishingAndIsOkAtRest) {
  ln::ControllerCoreConfig c = config(0.3);
  c.safety.on_reference_end = ln::ReferenceEnd::hold;
  Loop f(c);
  double t = kT0;
  for (int k = 0; k < 300; ++k, t += kDt) EXPECT_TRUE(f.step(t).publish_cmd);
  EXPECT_TRUE(f.last.status.reference_finished);
  EXPECT_FALSE(f.last.status.reference_end_stop);
  EXPECT_EQ(f.control.level, DiagnosticLevel::ok);  // was WARN: p = 0 clamped to p_min
  EXPECT_TRUE(has(f.control.message, "holding")) << f.control.message;
}

TEST(ControllerSafety, LockstepNeverGoesQuiet) {
  ln::ControllerCoreConfig c = config(0.3);
  c.trigger = ln::Trigger::odom;
  c.sync_imu = true;
  c.safety.end_stop_duration = 0.0;
  ln::ControllerCore core(c);
  int steps = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = kT0 + k * kDt;
    core.on_imu(level_imu(t), at(t));
    ln::OdometrySample o;
    o.stamp = at(t);
    o.pose = {kSpeed * std::min(t - kT0, 1.0), 0.0, 0.0};
    core.on_odometry(o, at(t));
    const ln::Reaction r = core.on_plant_truth(at(t), at(t), at(t));
    ASSERT_NE(r.step, nullptr) << k;
    EXPECT_TRUE(r.step->publish_cmd) << k;  // one answer per step for the plant
    ++steps;
  }
  EXPECT_EQ(steps, 300);
}

TEST(ControllerTime, ZeroFirstStampIsIgnoredAndTheReferenceStartsAtTheNextGoodOdometry) {
  Loop f(config());
  ln::OdometrySample o;  // stamp 0
  const ln::Reaction r = f.core.on_odometry(o, at(kT0));
  EXPECT_EQ(r.input, ln::InputVerdict::zero_stamp);
  ln::Reaction tick = f.core.on_timer(at(kT0));
  ASSERT_NE(tick.step, nullptr);
  EXPECT_EQ(tick.step->cmd.v, 0.0);
  EXPECT_TRUE(tick.step->status.stamp_zero);
  EXPECT_TRUE(has(tick.step->inputs.message, "stamped 0")) << tick.step->inputs.message;
  double t = kT0 + kDt;
  for (int k = 0; k < 50; ++k, t += kDt) f.step(t);
  // the reference began at the first good odometry, not at the epoch (it would be finished)
  EXPECT_FALSE(f.last.status.reference_finished);
  EXPECT_NEAR(f.last.status.reference_time, 49 * kDt, 1e-9);
  EXPECT_GT(f.last.cmd.v, 0.2);
  EXPECT_LT(f.last.cmd.v, 0.4);
}

TEST(ControllerTime, StampFarAwayGivesANamedErrorAndAZeroCommandThenTrackingResumes) {
  Loop f(config());
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) f.step(t);
  ASSERT_GT(f.last.cmd.v, 0.2);
  const double far = t + 2147483648.0 + 5.0;  // 2^31 s ahead
  ln::OdometrySample o;
  o.stamp = at(far);
  o.pose = {f.x, f.y, f.psi};
  f.core.on_odometry(o, at(t));
  const ln::Reaction tick = f.core.on_timer(at(t));
  ASSERT_NE(tick.step, nullptr);
  EXPECT_EQ(tick.step->cmd.v, 0.0);
  EXPECT_TRUE(tick.step->status.odom_stale);
  EXPECT_TRUE(has(tick.step->inputs.message, "ahead of the clock")) << tick.step->inputs.message;
  t += kDt;
  for (int k = 0; k < 30; ++k, t += kDt) f.step(t);  // in order again: time went back
  EXPECT_GT(f.last.cmd.v, 0.2);
  EXPECT_FALSE(f.last.status.reference_finished);
}

TEST(ControllerTime, OdomTriggerChecksTheClockOutsideLockstep) {
  ln::ControllerCoreConfig c = config();
  c.trigger = ln::Trigger::odom;
  ln::ControllerCore core(c);
  for (int k = 0; k < 20; ++k) {
    const double t = kT0 + k * kDt;
    core.on_imu(level_imu(t), at(t));
    ln::OdometrySample o;
    o.stamp = at(t);
    o.pose = {kSpeed * (t - kT0), 0.0, 0.0};
    core.on_odometry(o, at(t));
  }
  ln::OdometrySample o;  // far ahead: would put the reference at its end
  o.stamp = at(kT0 + 1e6);
  const ln::Reaction r = core.on_odometry(o, at(kT0 + 0.2));
  ASSERT_NE(r.step, nullptr);
  EXPECT_EQ(r.step->cmd.v, 0.0);
  EXPECT_TRUE(r.step->status.odom_stale);
}

TEST(ControllerTime, StampsAheadWithinTheClockToleranceAreFresh) {
  // jitter: odometry 0.15 s ahead of the node's clock (beyond odom_timeout, within the
  // tolerance) keeps tracking; 1 s ahead is an ERROR
  Loop f(config());
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) f.step(t, t - 0.15);
  EXPECT_FALSE(f.last.status.odom_stale);
  EXPECT_GT(f.last.cmd.v, 0.2);
  for (int k = 0; k < 5; ++k, t += kDt) f.step(t, t - 1.0);
  EXPECT_TRUE(f.last.status.odom_stale);
  EXPECT_EQ(f.last.cmd.v, 0.0);
}

TEST(ControllerTime, StampGoingBackwardsIsDroppedWithAWarning) {
  Loop f(config());
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) f.step(t);
  const double v = f.last.cmd.v;
  ln::OdometrySample o;
  o.stamp = at(t - 0.5);
  o.pose = {0.0, 0.0, 0.0};  // an old pose
  EXPECT_EQ(f.core.on_odometry(o, at(t)).input, ln::InputVerdict::out_of_order);
  const ln::Reaction tick = f.core.on_timer(at(t));
  ASSERT_NE(tick.step, nullptr);
  EXPECT_NEAR(tick.step->cmd.v, v, 0.05);  // still the newest pose: tracking
  EXPECT_EQ(tick.step->inputs.level, DiagnosticLevel::warn);
  EXPECT_TRUE(has(tick.step->inputs.message, "out of order")) << tick.step->inputs.message;
}
