// ControllerCore's sensor plausibility, IMU mounting and path updates (controller_core.hpp),
// without a master; tests/ros/test_frames.py and test_imu_range.py check them end to end:
//   - an IMU sample beyond accel_range / gyro_range is rejected as if it never came (the
//     command is exactly that of a core that never saw it), counted in the status and the
//     diagnostics, WARN; only rejected samples make the IMU stale, naming why;
//   - recovery bound: after 10 in-range samples at the range limits (16 g, 2000 deg/s, 0.1 s at
//     100 Hz) the Kalman pitch (q = 0.01, R = 4e-4 rad^2, the defaults) is back within
//     kRecoveredTol of the truth within kRecoveryTime and stays there;
//   - a sample is rotated into the body axes by its mounting (a yawed or upside-down IMU gives
//     the aligned IMU's pitch); an unknown mounting rejects it, naming it;
//   - a rejected path keeps the previous one (or the robot stopped), and says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "lpv_tracker/node/controller_core.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using ln::DiagnosticLevel;
using ln::InputVerdict;

namespace {

constexpr double kDt = 0.01;     // [s] control and IMU period
constexpr double kSpeed = 0.3;   // [m/s] of the reference line
constexpr double kPitch = 0.1;   // [rad] the slope
constexpr double kRate = 0.02;   // [rad/s] paper-sign gyro bias
constexpr double kT0 = 100.0;    // [s] stamp of the first message
constexpr double kG = 9.80665;   // [m/s^2]
constexpr double kPi = 3.14159265358979323846;
constexpr double kRecoveredTol = 0.01;  // [rad]
constexpr double kRecoveryTime = 1.5;   // [s] after the last absurd sample

ln::ControllerCoreConfig config(bool scenario_reference = true) {
  ln::ControllerCoreConfig c;
  c.controller.polytope_min = 0.2;
  c.controller.polytope_max = 0.5;
  if (scenario_reference) {
    lt::ReferenceTrajectoryConfig<double> ref;
    ref.segments = {lt::Segment<double>::line(100.0, kSpeed)};
    ref.speed_transition_time = 0.0;
    c.reference = ref;
  }
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  c.diagnostic_period = 0.2;
  return c;
}

/// A robot at rest on a slope of `pitch`, in the body axes (FLU).
lt::ImuSample<double> body_sample(double pitch = kPitch) {
  lt::ImuSample<double> s;
  s.specific_force << kG * std::sin(pitch), 0.0, kG * std::cos(pitch);
  s.angular_rate << 0.0, -kRate, 0.0;
  return s;
}

struct Core {
  explicit Core(ln::ControllerCoreConfig c = config()) : core(std::move(c)) {}

  ln::Reaction imu(double t, const lt::ImuSample<double>& s, ln::ImuMounting m = {}) {
    ln::StampedImu msg;
    msg.stamp = at(t);
    msg.sample = s;
    msg.mounting = m;
    return core.on_imu(msg, at(t));
  }
  void odom(double t) {
    ln::OdometrySample m;
    m.stamp = at(t);
    m.pose = {kSpeed * (t - kT0), 0.0, 0.0};
    m.pitch = kPitch;
    core.on_odometry(m, at(t));
  }
  const ln::ControlStep& tick(double t) {
    const ln::Reaction r = core.on_timer(at(t));
    EXPECT_NE(r.step, nullptr);
    if (r.step->publish_diagnostics) inputs = r.step->inputs;
    return *r.step;
  }
  /// A good IMU sample, odometry and a tick at t.
  const ln::ControlStep& period(double t) {
    imu(t, body_sample());
    odom(t);
    return tick(t);
  }

  ln::ControllerCore core;
  ln::InputsDiagnostic inputs{};
};

lt::ImuSample<double> absurd_gyro() {
  lt::ImuSample<double> s = body_sample();
  s.angular_rate.y() = 1e308;
  return s;
}

ln::ImuMounting rotated(const Eigen::Matrix3d& r) {
  ln::ImuMounting m;
  m.aligned = false;
  m.rotation = r;
  return m;
}

}  // namespace

TEST(ImuRange, DefaultsAreAMemsFullScaleAndValidated) {
  const ln::ControllerCoreConfig c;
  EXPECT_DOUBLE_EQ(c.accel_range, 16 * kG);
  EXPECT_DOUBLE_EQ(c.gyro_range, 2000 * kPi / 180);
  auto error_of = [](const ln::ControllerCoreConfig& cfg) -> std::string {
    try {
      ln::ControllerCore core(cfg);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  for (double bad : {0.0, -1.0, double(NAN)}) {
    ln::ControllerCoreConfig a = config(), g = config();
    a.accel_range = bad;
    g.gyro_range = bad;
    EXPECT_EQ(error_of(a),
              "ControllerCoreConfig.accel_range: must be > 0 [m/s^2] (+infinity disables)");
    EXPECT_EQ(error_of(g),
              "ControllerCoreConfig.gyro_range: must be > 0 [rad/s] (+infinity disables)");
  }
  ln::ControllerCoreConfig off = config();
  off.accel_range = off.gyro_range = INFINITY;
  EXPECT_EQ(error_of(off), "");
}

// Ten 1e308 gyro samples among good ones: rejected, counted, and the command is exactly that of
// a core that never received them (they are missing samples); without the gate the Kalman pitch
// goes to ~1e306 and the tilt clamp doubles the speed.
TEST(ImuRange, SamplesBeyondTheRangeAreRejectedCountedAndLeaveTheCommand) {
  Core gated, twin;
  double t = kT0;
  for (int k = 0; k < 50; ++k, t += kDt) {
    gated.period(t);
    twin.period(t);
  }
  int rejected = 0;
  for (int k = 0; k < 60; ++k, t += kDt) {
    if (k % 3 == 0 && rejected < 10) {
      EXPECT_EQ(gated.imu(t, absurd_gyro()).input, InputVerdict::out_of_range);
      ++rejected;
    } else {
      gated.imu(t, body_sample());
      twin.imu(t, body_sample());
    }
    gated.odom(t);
    twin.odom(t);
    const ln::ControlStep& g = gated.tick(t);
    const ln::ControlStep& w = twin.tick(t);
    EXPECT_EQ(g.cmd.v, w.cmd.v) << k;
    EXPECT_EQ(g.cmd.omega, w.cmd.omega) << k;
    EXPECT_EQ(g.status.pitch_kf, w.status.pitch_kf) << k;
    EXPECT_FALSE(g.status.tilt_clamped) << k;
    EXPECT_GT(g.cmd.v, 0.1) << k;
    if (rejected == 1 && k == 0) {  // the first rejection: WARN at once
      ASSERT_TRUE(g.publish_diagnostics);
      EXPECT_EQ(g.inputs.level, DiagnosticLevel::warn);
      EXPECT_STREQ(g.inputs.message, "IMU sample beyond accel_range / gyro_range: rejected");
    }
  }
  EXPECT_EQ(gated.core.on_timer(at(t)).step->status.imu_out_of_range, 10u);
  EXPECT_EQ(gated.inputs.imu_out_of_range, 10u);
  EXPECT_EQ(twin.inputs.imu_out_of_range, 0u);
  EXPECT_NEAR(gated.core.estimators()->kalman.estimate().pitch, kPitch, 0.01);
}

TEST(ImuRange, EachAxisAndBothSensorsAreChecked) {
  const ln::ControllerCoreConfig c = config();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      Core f;
      f.period(kT0);
      lt::ImuSample<double> s = body_sample();
      s.specific_force(axis) = sign * c.accel_range;  // at the limit: taken
      EXPECT_EQ(f.imu(kT0 + kDt, s).input, InputVerdict::used);
      s.specific_force(axis) = sign * std::nextafter(c.accel_range, 1e9);
      EXPECT_EQ(f.imu(kT0 + 2 * kDt, s).input, InputVerdict::out_of_range) << axis;
      s = body_sample();
      s.angular_rate(axis) = sign * c.gyro_range;
      EXPECT_EQ(f.imu(kT0 + 3 * kDt, s).input, InputVerdict::used);
      s.angular_rate(axis) = sign * std::nextafter(c.gyro_range, 1e9);
      EXPECT_EQ(f.imu(kT0 + 4 * kDt, s).input, InputVerdict::out_of_range) << axis;
      EXPECT_EQ(f.tick(kT0 + 4 * kDt).status.imu_out_of_range, 2u);
    }
  }
}

TEST(ImuRange, OnlyRejectedSamplesMakeTheImuStaleNamingWhy) {
  Core f;
  double t = kT0;
  for (int k = 0; k < 20; ++k, t += kDt) f.period(t);
  const ln::ControlStep* s = nullptr;
  for (int k = 0; k < 20; ++k, t += kDt) {
    f.imu(t, absurd_gyro());
    f.odom(t);
    s = &f.tick(t);
  }
  EXPECT_TRUE(s->status.imu_stale);
  EXPECT_EQ(s->cmd.v, 0.0);
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::error);
  EXPECT_STREQ(f.inputs.message,
               "IMU stale: samples beyond accel_range / gyro_range rejected: cmd_vel zero");
  Core first;  // none in range yet
  first.imu(kT0, absurd_gyro());
  first.odom(kT0);
  first.tick(kT0);
  EXPECT_STREQ(first.inputs.message,
               "no IMU sample within accel_range / gyro_range yet: cmd_vel zero");
}

// The recovery bound stated in docs/ros.md: absurd but in-range input passes the gate; the
// Kalman filter forgets it within kRecoveryTime.
TEST(ImuRecovery, KalmanBackWithinTheBoundAfterTenSamplesAtTheRangeLimits) {
  for (double sign : {1.0, -1.0}) {
    Core f;
    ASSERT_EQ(f.core.config().kalman.q, 0.01);
    ASSERT_EQ(f.core.config().kalman.r, 4e-4);
    double t = kT0;
    for (int k = 0; k < 500; ++k, t += kDt) f.period(t);  // converged on the slope
    for (int k = 0; k < 10; ++k, t += kDt) {
      lt::ImuSample<double> s;  // nose-up (sign 1) at full scale, gravity read as 16 g forward
      s.specific_force << sign * f.core.config().accel_range, 0.0, kG;
      s.angular_rate << 0.0, -sign * f.core.config().gyro_range, 0.0;
      ASSERT_EQ(f.imu(t, s).input, InputVerdict::used);
      f.odom(t);
      f.tick(t);
    }
    const double last_absurd = t - kDt;
    double worst_after = 0.0, peak = 0.0;
    for (int k = 0; k < 1000; ++k, t += kDt) {
      const double err = std::abs(f.period(t).status.pitch_kf - kPitch);
      peak = std::max(peak, err);
      if (t - last_absurd >= kRecoveryTime) worst_after = std::max(worst_after, err);
    }
    EXPECT_GT(peak, 1.0) << sign;  // the input did throw the filter off
    EXPECT_LT(worst_after, kRecoveredTol) << sign;
  }
}

// The same motion seen by an IMU yawed 90 deg, one upside down (rolled 180 deg) and one tilted
// arbitrarily: the mounting rotates each sample into the body axes, the pitch is the aligned
// IMU's.
TEST(ImuMounting, RotatedImuGivesTheAlignedImusPitch) {
  const Eigen::Matrix3d yaw90 = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Matrix3d flipped = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).matrix();
  const Eigen::Matrix3d tilted =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).matrix();
  for (const Eigen::Matrix3d& r : {yaw90, flipped, Eigen::Matrix3d(yaw90 * flipped), tilted}) {
    Core aligned, mounted, unrotated;  // unrotated: the sensor's axes taken as the body's
    double t = kT0, wrong = 0.0;
    for (int k = 0; k < 300; ++k, t += kDt) {
      // climbing onto the slope: a changing pitch and a pitch rate
      const double pitch = kPitch * std::min(1.0, (t - kT0) / 2.0);
      lt::ImuSample<double> body = body_sample(pitch);
      body.angular_rate.y() -= k < 200 ? kPitch / 2.0 : 0.0;
      lt::ImuSample<double> sensor;  // the same vectors in the sensor's axes
      sensor.specific_force = r.transpose() * body.specific_force;
      sensor.angular_rate = r.transpose() * body.angular_rate;
      aligned.imu(t, body);
      EXPECT_EQ(mounted.imu(t, sensor, rotated(r)).input, InputVerdict::used);
      unrotated.imu(t, sensor);
      aligned.odom(t);
      mounted.odom(t);
      unrotated.odom(t);
      const ln::ControlStep& a = aligned.tick(t);
      const ln::ControlStep& m = mounted.tick(t);
      const ln::ControlStep& u = unrotated.tick(t);
      wrong = std::max({wrong, std::abs(u.status.pitch_kf - a.status.pitch_kf),
                        std::abs(u.status.pitch_gyro - a.status.pitch_gyro)});
      EXPECT_NEAR(m.status.pitch_kf, a.status.pitch_kf, 1e-12) << k;
      EXPECT_NEAR(m.status.pitch_gyro, a.status.pitch_gyro, 1e-12) << k;
      EXPECT_NEAR(m.status.bias, a.status.bias, 1e-12) << k;
      EXPECT_NEAR(m.cmd.v, a.cmd.v, 1e-12) << k;
    }
    EXPECT_GT(wrong, 0.05);  // without the rotation another pitch (the test can fail)
  }
}

TEST(ImuMounting, UnknownMountingRejectsTheSampleNamingIt) {
  Core f;
  ln::ImuMounting unknown;
  unknown.known = false;
  EXPECT_EQ(f.imu(kT0, body_sample(), unknown).input, InputVerdict::no_mounting);
  f.odom(kT0);
  const ln::ControlStep& s = f.tick(kT0);
  EXPECT_EQ(s.cmd.v, 0.0);
  EXPECT_EQ(s.status.imu_mounting_unknown, 1u);
  EXPECT_STREQ(f.inputs.message,
               "IMU mounting unknown (no tf from base_frame to the IMU's frame): cmd_vel zero");
  double t = kT0 + kDt;
  for (int k = 0; k < 20; ++k, t += kDt) f.period(t);  // the mounting came: tracking
  EXPECT_GT(f.tick(t - kDt).cmd.v, 0.1);
  EXPECT_EQ(f.imu(t, body_sample(), unknown).input, InputVerdict::no_mounting);
  f.odom(t);
  const ln::ControlStep& w = f.tick(t);
  EXPECT_GT(w.cmd.v, 0.1);  // one rejected sample: still tracking, WARN
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::warn);
  EXPECT_STREQ(f.inputs.message, "IMU sample of unknown mounting (no tf to base_frame): rejected");
  EXPECT_EQ(f.inputs.imu_mounting_unknown, 2u);
}

namespace {

/// A straight path along x at kSpeed from (x0, y0), stamps kT0 + 0.1 k [s] of core time.
std::vector<ln::TimedPose> line(ln::ControllerCore& core, double y0, int n = 100) {
  std::vector<ln::TimedPose> poses;
  for (int k = 0; k < n; ++k)
    poses.push_back({core.seconds(at(kT0 + 0.1 * k)), kSpeed * 0.1 * k, y0, 0.0});
  return poses;
}

}  // namespace

constexpr const char* kNotIncreasing =
    "path: poses[3]: stamp does not increase (timed: increasing throughout; untimed: all equal "
    "or unset)";

TEST(PathUpdate, RejectedPathKeepsThePreviousOneAndSaysWhy) {
  Core f(config(/*scenario_reference=*/false));
  double t = kT0;
  f.period(t);
  EXPECT_TRUE(f.tick(t).status.no_reference);
  const ln::PathReference* first = f.core.offer_path(line(f.core, 0.5), at(t));
  ASSERT_NE(first, nullptr);
  for (int k = 0; k < 20; ++k) f.period(t += kDt);
  EXPECT_EQ(f.tick(t).status.y_r, 0.5);

  std::vector<ln::TimedPose> bad = line(f.core, -0.5);
  bad[3].t = bad[2].t;  // stamps must increase
  EXPECT_EQ(f.core.offer_path(bad, at(t)), nullptr);
  EXPECT_EQ(f.core.path_error(), kNotIncreasing);
  const ln::ControlStep& s = f.period(t += kDt);
  EXPECT_EQ(s.status.y_r, 0.5);  // the previous path
  EXPECT_NEAR(s.status.x_r, kSpeed * (t - kT0), 1e-9);
  EXPECT_FALSE(s.status.no_reference);
  EXPECT_GT(s.cmd.v, 0.1);
  EXPECT_EQ(s.status.paths_rejected, 1u);
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::warn);
  EXPECT_STREQ(f.inputs.message, "new reference path rejected: following the previous one");
  EXPECT_STREQ(f.inputs.path_error, kNotIncreasing);

  f.core.reject_path("path: poses[0]: no transform odom <- nowhere in tf: ...", at(t));
  EXPECT_EQ(f.period(t += kDt).status.y_r, 0.5);
  EXPECT_EQ(f.inputs.paths_rejected, 2u);
  EXPECT_STREQ(f.inputs.path_error, "path: poses[0]: no transform odom <- nowhere in tf: ...");
  for (int k = 0; k < 120; ++k) f.period(t += kDt);  // the WARN is held for 1 s
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::ok);

  ASSERT_NE(f.core.offer_path(line(f.core, -0.25), at(t)), nullptr);  // a good one replaces it
  EXPECT_EQ(f.period(t += kDt).status.y_r, -0.25);
}

TEST(PathUpdate, RejectedFirstPathLeavesTheRobotStoppedAndSaysSo) {
  Core f(config(/*scenario_reference=*/false));
  f.period(kT0);
  EXPECT_EQ(f.core.offer_path(line(f.core, 0.0, 1), at(kT0)), nullptr);
  EXPECT_EQ(f.core.path_error(), "path: needs at least two poses");
  const ln::ControlStep& s = f.period(kT0 + kDt);
  EXPECT_TRUE(s.status.no_reference);
  EXPECT_EQ(s.cmd.v, 0.0);
  EXPECT_EQ(f.inputs.level, DiagnosticLevel::error);
  EXPECT_STREQ(f.inputs.message, "reference path rejected, no earlier one: cmd_vel zero");
}

TEST(PathUpdate, UntimedPathStartsAtTheNextStepWithinItsLimitsAndTheSlopeCap) {
  ln::ControllerCoreConfig c = config(/*scenario_reference=*/false);
  c.path_timing.max_velocity = 0.4;
  c.path_timing.max_acceleration = 0.4;
  Core f(c);
  double t = kT0;
  for (int k = 0; k < 50; ++k) f.period(t += kDt);  // the Kalman pitch settles at kPitch
  std::vector<ln::TimedPose> untimed;               // planner-style: no stamps, no headings
  for (int k = 0; k <= 30; ++k) untimed.push_back({NAN, 0.1 * k, 0.2, 0.0});
  const ln::PathReference* path = f.core.offer_path(untimed, at(t));
  ASSERT_NE(path, nullptr) << f.core.path_error();
  EXPECT_FALSE(path->timed());
  // the slope hook: the speed is capped to cos(theta_hat) of max_velocity (eq. 11 within it)
  const double cap = path->timing()->config().max_velocity * path->timing()->config().speed_factor;
  EXPECT_NEAR(cap, 0.4 * std::cos(kPitch), 2e-3);
  // it starts at the next control step's odometry
  const double t_start = t + kDt, duration = path->timing()->duration();
  double v_top = 0.0, v_prev = 0.0;
  while (t < t_start + duration + 0.5) {
    const ln::ControlStep& s = f.period(t += kDt);
    EXPECT_FALSE(s.status.no_reference);
    EXPECT_NEAR(s.status.reference_time, t - t_start, 1e-6);
    EXPECT_EQ(s.status.y_r, 0.2);
    EXPECT_LE(s.status.v_r0, cap + 1e-12);
    EXPECT_LE(std::abs(s.status.v_r0 - v_prev), 0.4 * kDt + 1e-9);  // a_max
    v_top = std::max(v_top, s.status.v_r0);
    v_prev = s.status.v_r0;
  }
  EXPECT_NEAR(v_top, cap, 1e-9);
  EXPECT_NEAR(path->start_time(), f.core.seconds(at(t_start)), 1e-9);
  const ln::ControlStep& end = f.period(t += kDt);
  EXPECT_TRUE(end.status.reference_finished);
  EXPECT_NEAR(end.status.x_r, 3.0, 1e-9);
  EXPECT_EQ(end.status.v_r0, 0.0);
}
