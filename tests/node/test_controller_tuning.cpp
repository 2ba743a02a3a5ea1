// ControllerCore::retune (runtime tuning, the adapter's dynamic_reconfigure server): a valid
// tuning applies from the next step on (all of it), an invalid one is refused naming the field
// and nothing changes. End to end on a roscore: tests/ros/test_reconfigure.py.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lpv_tracker/node/controller_core.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using ln::test::limits;

namespace {

constexpr double kDt = 0.01;     // [s]
constexpr double kSpeed = 0.3;   // [m/s] of the reference
constexpr double kT0 = 100.0;    // [s] first stamp

ln::ControllerCoreConfig config() {
  ln::ControllerCoreConfig c;
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(100.0, kSpeed)};
  ref.speed_transition_time = 0.0;
  c.reference = ref;
  c.kalman.r = 1e-4;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  c.control_period = kDt;
  c.safety.limits.linear = limits(0.5, 1.0);
  c.safety.limits.angular = limits(2.0, 4.0);
  return c;
}

/// A kinematic robot on level ground driven by the core (IMU, odometry, timer at t).
struct Loop {
  explicit Loop(ln::ControllerCoreConfig c) : core(std::move(c)) {}
  const ln::ControlStep& step() {
    ln::StampedImu m;
    m.stamp = at(t);
    m.sample.specific_force << 0.0, 0.0, 9.81;
    core.on_imu(m, at(t));
    ln::OdometrySample o;
    o.stamp = at(t);
    o.pose = {x, 0.0, 0.0};
    core.on_odometry(o, at(t));
    const ln::Reaction r = core.on_timer(at(t));
    EXPECT_NE(r.step, nullptr);
    last = *r.step;
    x += last.cmd.v * kDt;
    t += kDt;
    return last;
  }
  ln::ControllerCore core;
  ln::ControlStep last{};
  double t = kT0, x = 0.0;
};

}  // namespace

TEST(ControllerTuning, ALowerMaxVelocityBindsFromTheNextStep) {
  Loop f(config());
  for (int k = 0; k < 100; ++k) f.step();
  EXPECT_GT(f.last.cmd.v, 0.25);  // tracking at about the reference's 0.3 m/s
  ln::RuntimeTuning t = f.core.tuning();
  t.limits.linear.max_velocity = 0.1;
  ASSERT_EQ(f.core.retune(t), "");
  EXPECT_DOUBLE_EQ(f.core.command_safety().limits.linear.max_velocity, 0.1);
  // The velocity limit wins over the acceleration limit (command_limiter.hpp, step 3): the
  // very next command is within it, and every one after.
  for (int k = 0; k < 50; ++k) {
    f.step();
    EXPECT_NEAR(f.last.cmd.v, 0.1, 1e-12) << k;
    EXPECT_TRUE(f.last.status.command_limited) << k;
  }
}

TEST(ControllerTuning, KalmanNoiseAndTiltModeApply) {
  Loop f(config());
  for (int k = 0; k < 10; ++k) f.step();
  ln::RuntimeTuning t = f.core.tuning();
  EXPECT_EQ(t.tilt_mode, lt::TiltCompensationMode::feedforward_only);
  t.kalman_q = 0.5;
  t.kalman_r = 2e-3;
  t.tilt_mode = lt::TiltCompensationMode::off;
  ASSERT_EQ(f.core.retune(t), "");
  ASSERT_NE(f.core.estimators(), nullptr);
  EXPECT_DOUBLE_EQ(f.core.estimators()->kalman.config().q, 0.5);
  EXPECT_DOUBLE_EQ(f.core.estimators()->kalman.config().r, 2e-3);
  EXPECT_EQ(f.core.controller().tilt_config().mode, lt::TiltCompensationMode::off);
  EXPECT_EQ(f.core.config().kalman.r, 2e-3);  // estimators built later use it too
  f.step();
  EXPECT_TRUE(std::isfinite(f.last.cmd.v));
}

TEST(ControllerTuning, AnInvalidTuningIsRefusedNamingTheFieldAndNothingChanges) {
  Loop f(config());
  for (int k = 0; k < 10; ++k) f.step();
  const ln::RuntimeTuning good = f.core.tuning();
  struct Case {
    const char* field;
    void (*spoil)(ln::RuntimeTuning&);
  };
  const Case cases[] = {
      {"linear_min_velocity: ", [](ln::RuntimeTuning& t) { t.limits.linear.min_velocity = 0.2; }},
      {"linear_max_velocity: ", [](ln::RuntimeTuning& t) { t.limits.linear.max_velocity = NAN; }},
      {"angular_max_acceleration: ",
       [](ln::RuntimeTuning& t) { t.limits.angular.max_acceleration = 0.0; }},
      {"angular_min_acceleration: ",
       [](ln::RuntimeTuning& t) { t.limits.angular.min_acceleration = 1.0; }},
      {"kalman_q: ", [](ln::RuntimeTuning& t) { t.kalman_q = 0.0; }},
      {"kalman_r: ", [](ln::RuntimeTuning& t) { t.kalman_r = -1.0; }},
  };
  for (const Case& c : cases) {
    ln::RuntimeTuning bad = good;
    bad.kalman_q = 0.7;  // a valid change in the same request: not applied either
    bad.tilt_mode = lt::TiltCompensationMode::whole_command;
    c.spoil(bad);
    const std::string why = f.core.retune(bad);
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << why;
    const ln::RuntimeTuning now = f.core.tuning();
    EXPECT_EQ(now.limits.linear.max_velocity, good.limits.linear.max_velocity) << c.field;
    EXPECT_EQ(now.limits.linear.min_velocity, good.limits.linear.min_velocity) << c.field;
    EXPECT_EQ(now.limits.angular.max_acceleration, good.limits.angular.max_acceleration);
    EXPECT_EQ(now.kalman_q, good.kalman_q) << c.field;
    EXPECT_EQ(f.core.estimators()->kalman.config().q, good.kalman_q) << c.field;
    EXPECT_EQ(now.tilt_mode, good.tilt_mode) << c.field;
  }
  f.step();
  EXPECT_LE(f.last.cmd.v, 0.5);
}
