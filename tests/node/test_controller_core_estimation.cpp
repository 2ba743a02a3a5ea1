// ControllerCore's estimation options (controller_core.hpp, docs/ros.md), without a master:
//   - the inclination filter gets the odometry's speed at each IMU stamp (odometry_speed.hpp):
//     known answer, a robot accelerating at 1 m/s^2 on the flat: the aided pitch stays near 0
//     while the unaided one (inclination_odometry false) tilts past atan(a / g) = 0.10 rad;
//     the speed uses only odometry stamped before the sample, so the order in which the two
//     topics arrive changes nothing;
//   - a calibrated mounting and gyro bias (imu_correction, ~calibration) correct every sample
//     exactly as sim::Estimators does for lpv_sim;
//   - body_rate: the command's omega is the yaw rate times cos(theta_hat) / cos(phi_hat), with
//     the inclination filter's roll (0 for the other estimators).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lpv_tracker/node/controller_core.hpp"
#include "lpv_tracker/node/odometry_speed.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using lt::sim::EstimatorKind;

namespace {

constexpr double kDt = 0.01;    // [s] control, odometry and IMU period
constexpr double kT0 = 100.0;   // [s] stamp of the first message
constexpr double kG = 9.81;     // [m/s^2], the filter's |g|
constexpr double kAccel = 1.0;  // [m/s^2] of the accelerating robot
constexpr double kPi = 3.14159265358979323846;

ln::ControllerCoreConfig config(EstimatorKind estimator) {
  ln::ControllerCoreConfig c;
  c.controller.polytope_min = 0.2;
  c.controller.polytope_max = 0.5;
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(100.0, 0.3)};
  ref.speed_transition_time = 0.0;
  c.reference = ref;
  c.estimator = estimator;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  return c;
}

struct Core {
  explicit Core(ln::ControllerCoreConfig c) : core(std::move(c)) {}

  ln::Reaction imu(double t, const lt::ImuSample<double>& s) {
    ln::StampedImu m;
    m.stamp = at(t);
    m.sample = s;
    return core.on_imu(m, at(t));
  }
  ln::Reaction odom(double t, double speed, lt::Pose2<double> pose = {}) {
    ln::OdometrySample m;
    m.stamp = at(t);
    m.pose = pose;
    m.speed = speed;
    return core.on_odometry(m, at(t));
  }
  double pitch() const { return core.estimators()->inclination.estimate().pitch; }

  ln::ControllerCore core;
};

/// At rest for 0.5 s, then accelerating at kAccel on the flat: speed v(t) [m/s] and the
/// specific force the IMU reads (no rotation).
double speed(double s) { return s < 0.5 ? 0.0 : kAccel * (s - 0.5); }
lt::ImuSample<double> accelerating_sample(double s) {
  lt::ImuSample<double> m;
  m.specific_force << (s < 0.5 ? 0.0 : kAccel), 0.0, kG;
  m.angular_rate.setZero();
  return m;
}

}  // namespace

TEST(OdometrySpeedHistory, TheLineThroughTheTwoNewestMessagesBeforeTheStamp) {
  ln::OdometrySpeedHistory h;
  EXPECT_FALSE(h.at(0.0, 0.1).valid);  // nothing yet
  h.add(1.00, 0.10);
  EXPECT_FALSE(h.at(1.00, 0.1).valid);  // stamped at, not before, the sample
  EXPECT_TRUE(h.at(1.01, 0.1).valid);
  EXPECT_DOUBLE_EQ(h.at(1.01, 0.1).speed, 0.10);  // one message: held
  h.add(1.01, 0.12);
  h.add(1.02, 0.16);
  // the line through the two newest before t, one period (0.01 s) late
  EXPECT_NEAR(h.at(1.025, 0.1).speed, 0.14, 1e-12);  // at 1.015, between 1.01 and 1.02
  EXPECT_NEAR(h.at(1.03, 0.1).speed, 0.16, 1e-12);   // at 1.02: held from there on
  EXPECT_NEAR(h.at(1.05, 0.1).speed, 0.16, 1e-12);
  EXPECT_NEAR(h.at(1.02, 0.1).speed, 0.12, 1e-12);   // from 1.00 and 1.01, at 1.01
  EXPECT_NEAR(h.at(1.015, 0.1).speed, 0.11, 1e-12);  // at 1.005
  EXPECT_FALSE(h.at(1.13, 0.1).valid);  // the newest is older than max_age
  h.add(1.02, 0.20);                    // the same stamp replaces
  EXPECT_NEAR(h.at(1.03, 0.1).speed, 0.20, 1e-12);
  EXPECT_NEAR(h.at(1.025, 0.1).speed, 0.16, 1e-12);
  h.add(1.04, NAN);  // ignored
  EXPECT_NEAR(h.at(1.025, 0.1).speed, 0.16, 1e-12);
  h.add(0.50, 0.30);  // time went back: from here
  EXPECT_DOUBLE_EQ(h.at(1.03, 1.0).speed, 0.30);
  h.add(0.60, 0.50);  // two farther apart than max_age: held, no slope over the gap
  EXPECT_DOUBLE_EQ(h.at(0.61, 0.05).speed, 0.50);
}

TEST(ControllerCoreInclination, OdometryKeepsTheAcceleratingRobotLevel) {
  // Known answer: on the flat the true pitch is 0 throughout. Without odometry the filter
  // reads the robot's acceleration as a slope of atan(a / g) = 0.1015 rad.
  ln::ControllerCoreConfig aided_cfg = config(EstimatorKind::inclination);
  ln::ControllerCoreConfig plain_cfg = aided_cfg;
  plain_cfg.inclination_odometry = false;
  Core aided(aided_cfg), plain(plain_cfg);
  double aided_max = 0.0, settled_max = 0.0;
  const int n = 300;  // 0.5 s at rest, 2.5 s accelerating to 2.5 m/s
  for (int k = 0; k <= n; ++k) {
    const double s = k * kDt, t = kT0 + s;
    for (Core* c : {&aided, &plain}) {  // as the plant publishes: IMU, then odometry
      c->imu(t, accelerating_sample(s));
      c->odom(t, speed(s));
    }
    aided_max = std::max(aided_max, std::abs(aided.pitch()));
    if (s >= 1.5) settled_max = std::max(settled_max, std::abs(aided.pitch()));
  }
  // The step in acceleration at 0.5 s: the odometry's dv/dt is up to one odometry period late
  // (odometry_speed.hpp), so for one sample 1 m/s^2 is unexplained (measured 0.0130 rad).
  EXPECT_LT(aided_max, 0.015) << "aided pitch [rad]";
  EXPECT_LT(settled_max, 0.001) << "aided pitch after 1 s of acceleration [rad]";  // 0.00036
  EXPECT_GT(plain.pitch(), 0.09) << "unaided pitch at the end [rad]";  // 0.1255
  // The controller is fed the selected estimator's pitch.
  const ln::Reaction r = aided.odom(kT0 + (n + 1) * kDt, speed((n + 1) * kDt));
  ASSERT_EQ(r.step, nullptr);  // trigger timer
  const ln::ControlStep& step = *aided.core.on_timer(at(kT0 + (n + 1) * kDt)).step;
  EXPECT_EQ(step.status.pitch, aided.pitch());
  EXPECT_FALSE(aided.core.estimators()->inclination.estimate().slip);
}

TEST(ControllerCoreInclination, TheOrderOfOdometryAndImuOfOneInstantChangesNothing) {
  Core imu_first(config(EstimatorKind::inclination));
  Core odom_first(config(EstimatorKind::inclination));
  for (int k = 0; k <= 150; ++k) {
    const double s = k * kDt, t = kT0 + s;
    imu_first.imu(t, accelerating_sample(s));
    imu_first.odom(t, speed(s));
    odom_first.odom(t, speed(s));
    odom_first.imu(t, accelerating_sample(s));
  }
  EXPECT_EQ(imu_first.pitch(), odom_first.pitch());
  EXPECT_EQ(imu_first.core.estimators()->inclination.estimate().roll,
            odom_first.core.estimators()->inclination.estimate().roll);
  EXPECT_NE(imu_first.pitch(), 0.0);  // the filter did run on these samples
}

TEST(ControllerCoreCalibration, TheMountingCorrectionIsLpvSimsOnEveryEstimator) {
  // An IMU pitched 2 deg nose up and rolled 1 deg on its mount, gyro bias 0.01 rad/s about its
  // y axis, on a robot at rest on a 0.1 rad slope.
  const lt::ImuCorrection<double> cal = lt::ImuCorrection<double>::from_offsets(
      {1.0 * kPi / 180, 2.0 * kPi / 180, 0.0}, {0.0, 0.01, 0.0});
  lt::ImuSample<double> body;
  body.specific_force << kG * std::sin(0.1), 0.0, kG * std::cos(0.1);
  body.angular_rate.setZero();
  lt::ImuSample<double> raw;  // what the mounted sensor reads
  raw.specific_force = cal.rotation.transpose() * body.specific_force;
  raw.angular_rate = cal.rotation.transpose() * body.angular_rate + cal.gyro_bias;

  for (EstimatorKind kind : {EstimatorKind::kalman, EstimatorKind::inclination}) {
    ln::ControllerCoreConfig c = config(kind);
    c.inclination_odometry = false;
    ln::ControllerCoreConfig calibrated = c;
    calibrated.imu_correction = cal;
    Core plain_core(c), cal_core(calibrated);
    lt::sim::EstimatorSpec spec;  // lpv_sim's path (sim::ClosedLoop): the same estimators
    spec.kalman = c.kalman;
    spec.kalman.init_pitch_from_accel = true;
    spec.kalman.initial_pitch = 0.0;
    spec.imu_correction = cal;
    lt::sim::Estimators sim = lt::sim::make_estimators(spec);
    lt::ImuSampleTiming<double> timing(c.imu_timing);
    for (int k = 0; k < 200; ++k) {
      const double t = kT0 + k * kDt;
      plain_core.imu(t, raw);
      cal_core.imu(t, raw);
      sim.update(raw, timing.next(t));
    }
    const double calibrated_pitch = cal_core.core.estimators()->selected(kind)->pitch;
    const double plain_pitch = plain_core.core.estimators()->selected(kind)->pitch;
    EXPECT_NEAR(calibrated_pitch, 0.1, 2e-3) << lt::sim::to_string(kind);
    // Uncalibrated: off by the 2 deg (0.035 rad) of the mount, less what the uncorrected gyro
    // bias (0.01 rad/s) drifted it back in the 2 s (up to 0.02 rad: the unaided inclination
    // filter trusts its gyro for tens of seconds).
    EXPECT_GT(plain_pitch - calibrated_pitch, 0.015) << lt::sim::to_string(kind);
    EXPECT_EQ(calibrated_pitch, sim.selected(kind)->pitch) << lt::sim::to_string(kind);
  }
  ln::ControllerCoreConfig bad = config(EstimatorKind::kalman);
  bad.imu_correction.gyro_bias.x() = NAN;
  EXPECT_THROW(ln::ControllerCore{bad}, std::invalid_argument);
}

TEST(ControllerCoreBodyRate, OmegaIsTheYawRateTimesCosPitchOverCosRoll) {
  // At rest across a side slope of roll 0.3 rad, 5 cm left of the reference line: the
  // controller turns, and with body_rate its omega is psi' cos(theta_hat) / cos(phi_hat).
  const double roll = 0.3;
  lt::ImuSample<double> side;
  side.specific_force << 0.0, kG * std::sin(roll), kG * std::cos(roll);
  side.angular_rate.setZero();
  for (EstimatorKind kind : {EstimatorKind::inclination, EstimatorKind::kalman}) {
    ln::ControllerCoreConfig c = config(kind);
    ln::ControllerCoreConfig converted = c;
    converted.controller.tilt.body_rate = true;
    Core yaw(c), body(converted);
    const ln::ControlStep* steps[2] = {nullptr, nullptr};
    for (int k = 0; k < 100; ++k) {
      const double t = kT0 + k * kDt;
      int i = 0;
      for (Core* core : {&yaw, &body}) {
        core->imu(t, side);
        core->odom(t, 0.0, {0.0, 0.05, 0.0});
        steps[i++] = core->core.on_timer(at(t)).step;
      }
    }
    ASSERT_TRUE(steps[0] && steps[1]);
    const lt::PitchEstimate<double>& est = *body.core.estimators()->selected(kind);
    const double expected_roll = kind == EstimatorKind::inclination ? roll : 0.0;
    EXPECT_NEAR(est.roll, expected_roll, 0.02) << lt::sim::to_string(kind);
    ASSERT_GT(std::abs(steps[0]->cmd.omega), 0.1);
    EXPECT_NEAR(steps[1]->cmd.omega,
                steps[0]->cmd.omega * std::cos(est.pitch) / std::cos(est.roll), 1e-12)
        << lt::sim::to_string(kind);
    EXPECT_EQ(steps[1]->cmd.v, steps[0]->cmd.v);
  }
}
