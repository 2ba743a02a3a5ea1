// ControllerCore (lpv_tracker/node/controller_core.hpp): the decisions of lpv_tracker_controller
// without a master. The rules that tests/ros/test_input_faults.py and test_sim_lockstep.py check
// end to end on a roscore, here step by step: freshness, non-finite input, ordering (duplicated,
// replayed, late, early, frozen stamps), the reset when time goes backwards, coasting over IMU
// dropouts, odometry-triggered lockstep with sync_imu in any arrival order, the watchdog, the
// diagnostics' levels, messages, publication and counts, and no allocation per step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "lpv_tracker/node/controller_core.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using ln::DiagnosticLevel;
using ln::InputVerdict;

namespace {

constexpr double kDt = 0.01;       // [s] control and IMU period
constexpr double kTimeout = 0.1;   // [s] odom_timeout = imu_timeout
constexpr double kSpeed = 0.3;     // [m/s] of the reference line
constexpr double kPitch = 0.1;     // [rad] the IMU's slope
constexpr double kRate = 0.02;     // [rad/s] paper-sign gyro bias of the IMU
constexpr double kT0 = 100.0;      // [s] stamp of the first message

ln::ControllerCoreConfig config(ln::Trigger trigger = ln::Trigger::timer) {
  ln::ControllerCoreConfig c;
  c.controller.polytope_min = 0.2;
  c.controller.polytope_max = 0.5;
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(100.0, kSpeed)};
  ref.speed_transition_time = 0.0;
  c.reference = ref;
  c.kalman.r = 1e-4;
  c.odom_timeout = kTimeout;
  c.imu_timeout = kTimeout;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  c.trigger = trigger;
  c.diagnostic_period = 0.2;
  return c;
}

/// The IMU of a robot at rest on a slope of kPitch with a gyro bias (so that the Kalman filter's
/// bias estimate moves away from its initial 0).
lt::ImuSample<double> imu_sample(double pitch = kPitch) {
  lt::ImuSample<double> s;
  s.specific_force << 9.81 * std::sin(pitch), 0.0, 9.81 * std::cos(pitch);
  s.angular_rate << 0.0, -kRate, 0.0;  // FLU y: the paper-sign rate is +kRate
  return s;
}

/// Feeds a core the way the nodes do: stamps in seconds, the clock at `now`.
class Feed {
 public:
  explicit Feed(ln::ControllerCoreConfig c) : core(std::move(c)) {}

  /// Odometry stamped t: on the reference line (x = kSpeed * time since the first), unless bad.
  ln::Reaction odom(double t, double now, bool finite = true) {
    ln::OdometrySample m;
    m.stamp = at(t);
    m.finite = finite;
    m.pose = {kSpeed * (t - kT0), 0.0, 0.0};
    m.pitch = kPitch;
    return core.on_odometry(m, at(now));
  }
  ln::Reaction imu(double t, double now, bool finite = true) {
    ln::StampedImu m;
    m.stamp = at(t);
    m.sample = imu_sample();
    if (!finite) m.sample.angular_rate.y() = NAN;
    return core.on_imu(m, at(now));
  }
  ln::Reaction tick(double now) { return core.on_timer(at(now)); }

  /// One period of good input stamped t (IMU, odometry), then a timer tick at t: its step.
  const ln::ControlStep& period(double t) {
    imu(t, t);
    odom(t, t);
    const ln::Reaction r = tick(t);
    EXPECT_NE(r.step, nullptr);
    last = *r.step;
    if (r.step->publish_diagnostics) inputs = r.step->inputs;
    return *r.step;
  }
  /// n periods from t; returns the time after them.
  double run(double t, int n) {
    for (int k = 0; k < n; ++k) period(t + k * kDt);
    return t + n * kDt;
  }

  ln::ControllerCore core;
  ln::ControlStep last{};
  ln::InputsDiagnostic inputs{};  ///< of the last diagnostics published
};

bool tracking(const ln::ControlStep& s) {
  return s.cmd.v > 0.1 && std::isfinite(s.cmd.omega) && !s.status.odom_stale &&
         !s.status.imu_stale && !s.status.input_invalid;
}
bool stopped(const ln::ControlStep& s) { return s.cmd.v == 0.0 && s.cmd.omega == 0.0; }
bool has(const char* message, const char* needle) { return std::strstr(message, needle); }

}  // namespace

TEST(ControllerCoreTime, SecondsAsRosDurationToSec) {
  EXPECT_EQ(ln::to_seconds(1500000000), 1.5);
  EXPECT_EQ(ln::to_seconds(-500000000), -0.5);
  EXPECT_EQ(ln::to_seconds(-1500000001), -1.0 + 1e-9 * 499999999.0 - 1.0);
  EXPECT_EQ(ln::stamp_from_seconds(2.25), 2250000000);
}

TEST(ControllerCore, TracksOnFreshFiniteInputWithOkDiagnostics) {
  Feed f(config());
  f.run(kT0, 50);
  EXPECT_TRUE(tracking(f.last));
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::ok);
  EXPECT_STREQ(f.inputs.message, "inputs fresh and finite");
  EXPECT_EQ(f.last.control.level, DiagnosticLevel::ok);
  EXPECT_NEAR(f.last.status.pitch_kf, kPitch, 0.01);
  EXPECT_NEAR(f.last.status.reference_time, 49 * kDt, 1e-9);
  EXPECT_EQ(f.last.status.step, 50u);
  EXPECT_NEAR(f.last.status.e1, 0.0, 1e-9);
}

TEST(ControllerCore, NoInputYetGivesZeroAndSaysSo) {
  Feed f(config());
  const ln::Reaction r = f.tick(kT0);
  ASSERT_NE(r.step, nullptr);
  EXPECT_TRUE(stopped(*r.step));
  EXPECT_TRUE(r.step->status.odom_stale);
  ASSERT_TRUE(r.step->publish_diagnostics);
  EXPECT_EQ(r.step->inputs.level, DiagnosticLevel::error);
  EXPECT_STREQ(r.step->inputs.message, "no odometry received yet: cmd_vel zero");
  EXPECT_TRUE(std::isinf(r.step->inputs.odom_age));
  EXPECT_EQ(r.step->transition, ln::InputsTransition::to_error);
}

// test_faults_in_sequence: each fault gives zero cmd_vel and an ERROR naming it; good input
// resumes tracking.
TEST(ControllerCore, EachInputFaultStopsTheRobotAndIsNamed) {
  Feed f(config());
  double t = f.run(kT0, 30);
  ASSERT_TRUE(tracking(f.last));

  EXPECT_EQ(f.imu(t, t, /*finite=*/false).input, InputVerdict::invalid);  // NaN IMU
  f.odom(t, t);
  ln::Reaction r = f.tick(t);
  EXPECT_TRUE(stopped(*r.step));
  EXPECT_TRUE(r.step->status.input_invalid);
  EXPECT_STREQ(r.step->inputs.message, "non-finite IMU sample: cmd_vel zero");
  EXPECT_EQ(r.step->transition, ln::InputsTransition::to_error);
  t = f.run(t + kDt, 5);
  EXPECT_TRUE(tracking(f.last));
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::ok);
  EXPECT_EQ(f.last.transition, ln::InputsTransition::none);

  for (int k = 0; k < 20; ++k, t += kDt) {  // IMU stopped: stale after imu_timeout
    f.odom(t, t);
    r = f.tick(t);
    if (k < 8) {  // the last sample is (k + 1) periods old
      EXPECT_TRUE(tracking(*r.step)) << k;
    } else if (k > 10) {
      EXPECT_TRUE(stopped(*r.step)) << k;
    }
  }
  EXPECT_TRUE(r.step->status.imu_stale);
  EXPECT_STREQ(f.core.on_timer(at(t)).step->inputs.message,
               "IMU stale (older than imu_timeout): cmd_vel zero");
  t = f.run(t, 5);
  EXPECT_TRUE(tracking(f.last));

  f.imu(t, t);
  EXPECT_EQ(f.odom(t, t, /*finite=*/false).input, InputVerdict::invalid);  // NaN odometry
  r = f.tick(t);
  EXPECT_TRUE(stopped(*r.step));
  EXPECT_STREQ(r.step->inputs.message, "non-finite odometry: cmd_vel zero");
  EXPECT_EQ(r.step->inputs.invalid_odom, 1u);
  EXPECT_TRUE(std::isfinite(r.step->status.e1));  // from the last good pose
  t = f.run(t + kDt, 5);
  EXPECT_TRUE(tracking(f.last));

  for (int k = 0; k < 20; ++k, t += kDt) {  // odometry stopped
    f.imu(t, t);
    r = f.tick(t);
  }
  EXPECT_TRUE(stopped(*r.step));
  EXPECT_STREQ(r.step->inputs.message, "odometry stale (older than odom_timeout): cmd_vel zero");
  f.run(t, 5);
  EXPECT_TRUE(tracking(f.last));
}

// test_stamps_in_sequence, IMU: duplicates change nothing; a replayed old sample is dropped (WARN,
// no reset, no zero command) and the WARN ends after out_of_order_warn_hold.
TEST(ControllerCore, DuplicatedAndReplayedImuSamples) {
  Feed f(config());
  double t = f.run(kT0, 100);
  const double bias = f.last.status.bias;
  for (int k = 0; k < 10; ++k, t += kDt) {
    f.imu(t, t);
    f.imu(t, t);  // dt = 0
    f.odom(t, t);
    EXPECT_TRUE(tracking(*f.tick(t).step));
  }
  EXPECT_NEAR(f.last.status.bias, bias, 0.01);

  f.imu(t, t);
  const ln::Reaction r = f.imu(t - 1.0, t);  // the sample of 1 s ago, after the current one
  EXPECT_EQ(r.input, InputVerdict::out_of_order);
  EXPECT_NEAR(r.behind, 1.0, 1e-9);
  f.odom(t, t);
  const ln::ControlStep& s = *f.tick(t).step;
  EXPECT_TRUE(tracking(s));
  ASSERT_TRUE(s.publish_diagnostics);  // the level changed: published at once
  EXPECT_EQ(s.inputs.level, DiagnosticLevel::warn);
  EXPECT_TRUE(has(s.inputs.message, "IMU out of order")) << s.inputs.message;
  EXPECT_EQ(s.inputs.imu_out_of_order, 1u);
  EXPECT_NEAR(s.status.pitch_kf, kPitch, 0.01);
  EXPECT_GT(std::abs(s.status.bias), 1e-6);  // no reset
  EXPECT_EQ(s.status.imu_time_resets, 0u);
  t = f.run(t + kDt, 90);  // within the hold: still WARN
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::warn);
  t = f.run(t, 20);  // past it
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::ok);
  EXPECT_TRUE(tracking(f.last));
}

// Late IMU stamps (1 s back, a looping bag without its clock): dropped, then stale.
TEST(ControllerCore, LateImuStampsAreDroppedThenStale) {
  Feed f(config());
  double t = f.run(kT0, 50);
  for (int k = 0; k < 20; ++k, t += kDt) {
    EXPECT_EQ(f.imu(t - 1.0, t).input, InputVerdict::out_of_order);
    f.odom(t, t);
    f.tick(t);
  }
  const ln::ControlStep& s = *f.core.on_timer(at(t)).step;
  EXPECT_TRUE(stopped(s));
  EXPECT_TRUE(has(s.inputs.message, "IMU stale")) << s.inputs.message;
  EXPECT_GE(s.inputs.imu_out_of_order, 10u);  // as of the last diagnostics published
  f.run(t, 5);
  EXPECT_TRUE(tracking(f.last));
}

// Early IMU stamps (a clock 1 s ahead): not fresh; back in order, the newest stamp is ahead of the
// clock, which is time going backwards: taken, and the Kalman filter resets (bias = initial,
// pitch = the accelerometer's).
TEST(ControllerCore, EarlyImuStampsThenTimeGoingBackResetsTheFilter) {
  Feed f(config());
  double t = f.run(kT0, 100);
  for (int k = 0; k < 10; ++k, t += kDt) {
    f.imu(t + 1.0, t);
    f.odom(t, t);
    f.tick(t);
  }
  ln::ControlStep s = *f.core.on_timer(at(t)).step;
  EXPECT_TRUE(stopped(s));
  EXPECT_TRUE(has(s.inputs.message, "IMU stamped ahead of the clock")) << s.inputs.message;
  ASSERT_GT(std::abs(s.status.bias), 1e-6);
  EXPECT_EQ(s.status.imu_time_resets, 0u);
  EXPECT_EQ(f.imu(t, t).input, InputVerdict::used);  // older than the newest, yet taken
  f.odom(t, t);
  s = *f.tick(t).step;
  EXPECT_EQ(s.status.imu_time_resets, 1u);  // counted, in the status and the diagnostics
  ASSERT_TRUE(s.publish_diagnostics);        // back to OK: published at once
  EXPECT_EQ(s.inputs.imu_time_resets, 1u);
  EXPECT_EQ(s.status.bias, 0.0);  // kalman.initial_bias
  EXPECT_NEAR(s.status.pitch_kf, s.status.pitch_accel, 1e-12);
  EXPECT_TRUE(tracking(s));
}

// A frozen stamp (dt = 0 every time): the estimate is kept, and the IMU is stale after the timeout.
TEST(ControllerCore, FrozenImuStampIsStaleAfterTheTimeout) {
  Feed f(config());
  double t = f.run(kT0, 50);
  const double frozen = t;
  for (int k = 0; k < 20; ++k, t += kDt) {
    f.imu(frozen, t);
    f.odom(t, t);
    f.tick(t);
  }
  const ln::ControlStep& s = *f.core.on_timer(at(t)).step;
  EXPECT_TRUE(stopped(s));
  EXPECT_TRUE(s.status.imu_stale);
  EXPECT_TRUE(has(s.inputs.message, "IMU stale")) << s.inputs.message;
}

// Odometry: a replayed old message is dropped (never used as the newest pose, WARN); early stamps
// are not fresh, also one message far ahead and then none.
TEST(ControllerCore, OdometryOutOfOrderAndAheadOfTheClock) {
  Feed f(config());
  double t = f.run(kT0, 50);
  f.imu(t, t);
  f.odom(t, t);
  const ln::Reaction r = f.odom(t - 1.0, t);
  EXPECT_EQ(r.input, InputVerdict::out_of_order);
  const ln::ControlStep& s = *f.tick(t).step;
  EXPECT_TRUE(tracking(s));
  EXPECT_NEAR(s.status.e1, 0.0, 1e-9);  // the newest pose
  EXPECT_EQ(s.inputs.level, DiagnosticLevel::warn);
  EXPECT_TRUE(has(s.inputs.message, "odometry out of order")) << s.inputs.message;
  t = f.run(t + kDt, 120);
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::ok);

  f.imu(t, t);
  f.odom(t + 5.0, t);  // one message 5 s ahead, then none: not fresh for 5 s
  for (int k = 0; k < 10; ++k, t += kDt) {
    f.imu(t, t);
    const ln::ControlStep& a = *f.tick(t).step;
    EXPECT_TRUE(stopped(a));
    EXPECT_TRUE(has(f.core.on_timer(at(t)).step->inputs.message,
                    "odometry stamped ahead of the clock"));
  }
  f.run(t, 5);  // in order again: the newest was ahead of the clock, so these are taken
  EXPECT_TRUE(tracking(f.last));
}

// IMU dropouts: a spacing over gap_timeout is coasted through by the same rule as
// sim::ClosedLoop (ImuSampleTiming + Estimators::update), counted in the diagnostics.
TEST(ControllerCore, CoastsOverAnImuGapAsTheSimulatorDoes) {
  Feed f(config());
  lt::ImuSampleTiming<double> timing(config().imu_timing);
  lt::sim::EstimatorSpec spec;
  spec.kalman = config().kalman;
  lt::sim::Estimators ref = lt::sim::make_estimators(spec);
  double t = kT0;
  auto period = [&](bool with_imu) {
    if (with_imu) {
      f.imu(t, t);
      ref.update(imu_sample(), timing.next(f.core.seconds(at(t))));
    }
    f.odom(t, t);
    f.tick(t);
    t += kDt;
  };
  for (int k = 0; k < 50; ++k) period(true);
  for (int k = 0; k < 8; ++k) period(false);  // 0.09 s without IMU: a gap, not yet stale
  EXPECT_TRUE(tracking(f.last = *f.tick(t - kDt).step));
  for (int k = 0; k < 20; ++k) period(true);
  const ln::ControlStep& s = *f.tick(t - kDt).step;
  EXPECT_EQ(s.status.pitch_kf, ref.kalman.estimate().pitch);
  EXPECT_EQ(s.status.bias, ref.kalman.estimate().bias);
  EXPECT_EQ(s.status.pitch_gyro, ref.gyro.estimate().pitch);
  f.run(t, 30);
  EXPECT_EQ(f.inputs.imu_gaps, 1u);
}

// sim.launch's lockstep: trigger odom with sync_imu; one step per odometry instant, once the
// plant's truth of that instant and the IMU sample it names are in, whatever the arrival order.
TEST(ControllerCore, LockstepStepsOncePerInstantInAnyArrivalOrder) {
  const std::vector<std::string> orders = {"ios", "iso", "ois", "osi", "sio", "soi"};
  for (const std::string& order : orders) {
    SCOPED_TRACE(order);
    ln::ControllerCoreConfig c = config(ln::Trigger::odom);
    c.sync_imu = true;
    c.initial_pitch_source = ln::InitialPitchSource::odom;
    Feed f(std::move(c));
    lt::ImuSampleTiming<double> timing(config().imu_timing);
    std::optional<lt::sim::Estimators> ref;
    for (int k = 0; k < 60; ++k) {
      const double t = kT0 + k * kDt;
      int steps = 0;
      for (char what : order) {
        ln::Reaction r;
        if (what == 'o') {
          r = f.odom(t, t);
          if (!ref) {
            lt::sim::EstimatorSpec spec;
            spec.kalman = config().kalman;
            spec.initial_pitch = kPitch;
            ref = lt::sim::make_estimators(spec);
          }
        } else if (what == 's') {
          r = f.core.on_plant_truth(at(t), k == 0 ? 0 : at(t), at(t));
        } else if (k > 0) {  // the first instant has no IMU sample yet
          r = f.imu(t, t);
          if (ref) ref->update(imu_sample(), timing.next(f.core.seconds(at(t))));
        }
        if (r.step) {
          ++steps;
          f.last = *r.step;
        }
      }
      ASSERT_EQ(steps, 1) << "instant " << k;
      EXPECT_EQ(f.last.status.stamp, at(t));
      EXPECT_EQ(f.last.status.step, std::uint64_t(k + 1));
    }
    EXPECT_TRUE(tracking(f.last));
    EXPECT_EQ(f.last.status.pitch_kf, ref->kalman.estimate().pitch);  // the same arithmetic
  }
}

TEST(ControllerCore, LockstepHasNoWatchdogButOdomTriggerHasOne) {
  for (const bool sync : {false, true}) {
    ln::ControllerCoreConfig c = config(ln::Trigger::odom);
    c.sync_imu = sync;
    Feed f(std::move(c));
    f.imu(kT0, kT0);
    f.odom(kT0, kT0);
    EXPECT_EQ(f.tick(kT0 + 0.05).step, nullptr);  // odometry fresh: the timer does nothing
    const ln::Reaction r = f.tick(kT0 + 0.5);     // odometry stopped
    if (sync) {
      EXPECT_EQ(r.step, nullptr);  // the plant stopped the clock: no spurious zero
    } else {
      ASSERT_NE(r.step, nullptr);
      EXPECT_TRUE(stopped(*r.step));
      EXPECT_EQ(r.step->status.stamp, at(kT0 + 0.5));
      EXPECT_TRUE(has(r.step->inputs.message, "odometry stale"));
    }
  }
}

TEST(ControllerCore, InitialPitchFromOdometryWaitsForIt) {
  ln::ControllerCoreConfig c = config();
  c.initial_pitch_source = ln::InitialPitchSource::odom;
  Feed f(std::move(c));
  EXPECT_EQ(f.imu(kT0, kT0).input, InputVerdict::waiting);
  EXPECT_EQ(f.core.estimators(), nullptr);
  const ln::ControlStep& s = *f.tick(kT0).step;
  EXPECT_TRUE(std::isnan(s.status.pitch_kf));
  f.odom(kT0, kT0);
  ASSERT_NE(f.core.estimators(), nullptr);
  EXPECT_EQ(f.core.estimators()->kalman.estimate().pitch, kPitch);
  EXPECT_TRUE(tracking(*f.tick(kT0).step));  // the pitch is fresh as of the odometry
}

TEST(ControllerCore, ATimedReferenceReplacesNone) {
  struct Line final : ln::TimedReference {
    lt::ReferenceSample<double> evaluate(double t) const noexcept override {
      lt::ReferenceSample<double> r;
      r.x = kSpeed * t;  // t: seconds since the core's first stamp (kT0)
      r.v_r0 = kSpeed;
      return r;
    }
    double start_time() const noexcept override { return -0.5; }
  };
  ln::ControllerCoreConfig c = config();
  c.reference.reset();
  Feed f(std::move(c));
  f.run(kT0, 5);
  EXPECT_TRUE(stopped(f.last));
  EXPECT_TRUE(f.last.status.no_reference);
  EXPECT_STREQ(f.inputs.message, "no reference path received yet: cmd_vel zero");
  f.core.set_timed_reference(std::make_shared<Line>());
  f.period(kT0 + 5 * kDt);
  EXPECT_TRUE(tracking(f.last));
  EXPECT_NEAR(f.last.status.reference_time, 5 * kDt + 0.5, 1e-9);
  EXPECT_NEAR(f.last.status.e1, 0.0, 1e-9);
}

// Diagnostics: at most one per step, when a level or message changes or every
// diagnostic_period of stamp time (or when the stamp goes back); the status counts them.
TEST(ControllerCore, DiagnosticsPublishedOnChangeOrPeriodAndCounted) {
  Feed f(config());
  std::uint64_t published = 0;
  std::vector<int> at_steps;
  for (int k = 0; k < 60; ++k) {
    const ln::ControlStep& s = f.period(kT0 + k * kDt);
    published += s.publish_diagnostics ? 1 : 0;
    if (s.publish_diagnostics) at_steps.push_back(k);
    EXPECT_EQ(s.status.diagnostics_published, published);
    EXPECT_EQ(s.status.step, std::uint64_t(k + 1));
  }
  // the first step, then every diagnostic_period (0.2 s = 20 steps) while nothing changes
  EXPECT_EQ(at_steps, (std::vector<int>{0, 20, 40}));
  const ln::ControlStep& back = f.period(kT0);  // stamp earlier than the last diagnostics
  EXPECT_TRUE(back.publish_diagnostics);
}

TEST(ControllerCore, ClampsAreWarnedInTheControlDiagnostic) {
  ln::ControllerCoreConfig c = config();
  c.controller.polytope_max = 0.25;  // v_r = 0.3 / cos(0.1) is outside
  Feed f(std::move(c));
  const ln::ControlStep& s = f.period(kT0);
  EXPECT_TRUE(s.status.outside_polytope);
  EXPECT_EQ(s.control.level, DiagnosticLevel::warn);
  EXPECT_STREQ(s.control.message, "compensated speed v_r outside the polytope");
  EXPECT_EQ(s.control.outside_polytope, 1u);
}

TEST(ControllerCore, RejectsABadConfiguration) {
  ln::ControllerCoreConfig c = config();
  c.estimator = lt::sim::EstimatorKind::truth;
  EXPECT_THROW(ln::ControllerCore{c}, std::invalid_argument);
  c = config();
  c.sync_imu = true;  // needs trigger odom
  EXPECT_THROW(ln::ControllerCore{c}, std::invalid_argument);
  c = config();
  c.controller.kind = lt::sim::ControllerKind::linear;  // the default schedule has K1 != 0
  EXPECT_THROW(ln::ControllerCore{c}, std::invalid_argument);
}

TEST(ControllerCore, StepsAllocateNothing) {
  Feed f(config());
  double t = f.run(kT0, 50);
  const long news = lt::test::count_allocations([&] { t = f.run(t, 300); });
  EXPECT_EQ(news, 0);
  EXPECT_TRUE(tracking(f.last));
}

// With every command limit, the gate and the end of the reference on (command_safety.hpp),
// and zero-stamped messages among the good ones, a step allocates nothing either
// (test_controller_safety.cpp checks what they do).
TEST(ControllerCore, StepsWithLimitsGateAndZeroStampsAllocateNothing) {
  ln::ControllerCoreConfig c = config();
  for (lt::AxisLimits<double>* a : {&c.safety.limits.linear, &c.safety.limits.angular}) {
    a->has_velocity_limits = a->has_acceleration_limits = a->has_jerk_limits = true;
    a->max_velocity = 1.0, a->min_velocity = -1.0;
    a->max_acceleration = 2.0, a->min_acceleration = -2.0;
    a->max_jerk = 50.0;
  }
  c.safety.max_tracking_error = 1.0;
  c.safety.max_heading_error = 1.0;
  Feed f(c);
  double t = f.run(kT0, 50);
  const long news = lt::test::count_allocations([&] {
    for (int k = 0; k < 300; ++k, t += kDt) {
      f.period(t);
      if (k % 13 == 0) f.core.on_odometry(ln::OdometrySample{}, at(t));  // stamped 0
    }
  });
  EXPECT_EQ(news, 0);
  EXPECT_TRUE(tracking(f.last));
}

// The IMU path with a rotated mounting, and rejected samples (beyond the range, mounting
// unknown), allocate nothing either (test_controller_core_sensors.cpp checks what they do).
TEST(ControllerCore, RotatedAndRejectedImuSamplesAllocateNothing) {
  Feed f(config());
  double t = f.run(kT0, 50);
  ln::StampedImu m;
  m.sample = imu_sample();
  m.mounting.aligned = false;
  m.mounting.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // yawed 90 deg
  m.sample.specific_force = m.mounting.rotation.transpose() * m.sample.specific_force;
  m.sample.angular_rate = m.mounting.rotation.transpose() * m.sample.angular_rate;
  const long news = lt::test::count_allocations([&] {
    for (int k = 0; k < 300; ++k, t += kDt) {
      ln::StampedImu s = m;
      s.stamp = at(t);
      if (k % 7 == 3) s.sample.angular_rate.y() = 1e308;
      if (k % 11 == 5) s.mounting.known = false;
      f.core.on_imu(s, at(t));
      f.odom(t, t);
      f.last = *f.tick(t).step;
    }
  });
  EXPECT_EQ(news, 0);
  EXPECT_TRUE(tracking(f.last));
  EXPECT_NEAR(f.last.status.pitch_kf, kPitch, 0.01);
}
