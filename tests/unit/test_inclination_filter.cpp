// The odometry-aided inclination filter (inclination_filter.hpp) and the own-acceleration model
// it removes (own_acceleration.hpp), on synthetic motion with known answers.
#include "test_support.hpp"

#include <random>

namespace lpv_tracker::test {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr double kDeg = M_PI / 180.0;
constexpr double kG = 9.81;

Mat3 rot_x(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}
Mat3 rot_y(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
}
Mat3 rot_z(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}
Vec3 vee(const Mat3& S) {
  return {S(2, 1), S(0, 2), S(1, 0)};
}

TEST(OwnAcceleration, KnownAnswers) {
  const Vec3 zero = Vec3::Zero();
  // straight line, speeding up: dv/dt alone, wherever the IMU is
  EXPECT_TRUE(own_acceleration(0.5, 1.2, zero, zero, Vec3(0.1, 0.05, 0.2)).isApprox(Vec3(1.2, 0, 0)));
  // a left turn at constant speed: centripetal w_z v to the left
  EXPECT_TRUE(own_acceleration(0.4, 0.0, Vec3(0, 0, 0.8), zero, zero).isApprox(Vec3(0, 0.32, 0)));
  // driving onto an up-slope (nose-up rate, FLU w_y < 0): the path bends up, a_z = -w_y v > 0
  EXPECT_TRUE(own_acceleration(0.4, 0.0, Vec3(0, -0.5, 0), zero, zero).isApprox(Vec3(0, 0, 0.2)));
  // spinning in place with the IMU 0.1 m ahead: centripetal -w^2 r, tangential alpha x r
  EXPECT_TRUE(own_acceleration(0.0, 0.0, Vec3(0, 0, 2), Vec3(0, 0, 3), Vec3(0.1, 0, 0))
                  .isApprox(Vec3(-0.4, 0.3, 0)));
}

// A rigid motion whose reference point moves along body x at speed v(t), with an orientation
// R(t) = Rz(psi) Ry(beta) Rx(phi) that varies in all three angles: the IMU's acceleration from
// second differences of R(t) (a_P = d/dt(R e_x v), a_IMU = a_P + R'' r) against the model.
TEST(OwnAcceleration, MatchesRigidBodyKinematics) {
  auto R = [](double t) {
    return Mat3(rot_z(0.7 * t + 0.2 * std::sin(1.3 * t)) * rot_y(0.3 * std::sin(2.1 * t)) *
                rot_x(0.2 * std::cos(1.7 * t)));
  };
  auto v = [](double t) { return 0.3 + 0.2 * std::sin(0.9 * t); };
  const Vec3 r(0.10, 0.03, 0.035);
  const double h = 1e-4;
  for (double t : {0.3, 1.1, 2.4, 3.9}) {
    const Mat3 R0 = R(t), Rp = R(t + h), Rm = R(t - h);
    const Mat3 Rd = (Rp - Rm) / (2 * h);
    const Mat3 Rdd = (Rp - 2 * R0 + Rm) / (h * h);
    const double vd = (v(t + h) - v(t - h)) / (2 * h);
    const Vec3 a_world = Rd.col(0) * v(t) + R0.col(0) * vd + Rdd * r;
    const Vec3 expected = R0.transpose() * a_world;
    const Vec3 w = vee(R0.transpose() * Rd);
    auto w_at = [&](double s) {
      return Vec3(vee(R(s).transpose() * ((R(s + h) - R(s - h)) / (2 * h))));
    };
    const Vec3 alpha = (w_at(t + h) - w_at(t - h)) / (2 * h);
    const Vec3 got = own_acceleration(v(t), vd, w, alpha, r);
    EXPECT_LT((got - expected).norm(), 1e-4) << "t = " << t << ": " << got.transpose() << " vs "
                                             << expected.transpose();
  }
}

TEST(InclinationFilter, ConfigValidateNamesTheField) {
  InclinationFilterConfig<double> c;
  c.aided_residual_std = -1;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("InclinationFilterConfig.aided_residual_std"),
              std::string::npos);
  }
  c = {};
  c.imu_position.x() = NAN;
  EXPECT_THROW(InclinationFilter<double>{c}, std::invalid_argument);
}

/// Specific force of a body at rest with roll phi and paper pitch theta (FLU).
Vec3 at_rest(double phi, double theta) {
  const Mat3 Rb = rot_y(-theta) * rot_x(phi);
  return Rb.transpose() * Vec3(0, 0, kG);
}

TEST(InclinationFilter, StaticTiltAndBiasConverge) {
  InclinationFilterConfig<double> c;
  c.accel_noise_std = 0.15;
  InclinationFilter<double> f(c);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const double phi = 10 * kDeg, theta = 20 * kDeg;
  const Vec3 bias(0.01, -0.02, 0.005);
  const Vec3 f0 = at_rest(phi, theta);
  PitchEstimate<double> e;
  for (int k = 0; k < 6000; ++k) {
    ImuSample<double> s;
    s.specific_force = f0 + 0.15 * Vec3(n(rng), n(rng), n(rng));
    s.angular_rate = bias + 0.002 * Vec3(n(rng), n(rng), n(rng));
    e = f.update(s, 0.01);
  }
  EXPECT_EQ(e.status, EstimatorStatus::ok);
  EXPECT_NEAR(e.roll, phi, 0.3 * kDeg);
  EXPECT_NEAR(e.pitch, theta, 0.3 * kDeg);
  EXPECT_NEAR(f.gyro_bias().x(), bias.x(), 2e-3);
  EXPECT_NEAR(f.gyro_bias().y(), bias.y(), 2e-3);
  EXPECT_NEAR(e.bias, -bias.y(), 2e-3);  // paper sign
  EXPECT_FALSE(e.slip);
}

/// Driving circles on a plane inclined by `slope` (normal tilted about world x): roll and pitch
/// change all the time with the heading on the slope. Returns the max roll and pitch errors of
/// the inclination filter with and without odometry and of the paper's Kalman filter [rad],
/// after the first 5 s.
struct SideSlopeErrors {
  double roll_aided = 0, pitch_aided = 0, pitch_plain = 0, pitch_kalman = 0;
};
SideSlopeErrors drive_circles_on_side_slope(double slope) {
  const double dt = 0.01, v = 0.4, radius = 0.8, yaw_rate = v / radius;
  const Vec3 r(0.10, 0.0, 0.035);  // IMU relative to the wheel axle
  InclinationFilterConfig<double> c;
  c.imu_position = r + Vec3(0, 0, c.axle_height);
  InclinationFilter<double> aided(c), plain(c);
  KalmanPitchConfig<double> kc;
  kc.r = std::pow(0.15 / kG, 2);
  KalmanPitchFilter<double> kalman(kc);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const Mat3 plane = rot_x(slope);  // plane frame -> world
  SideSlopeErrors err;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * dt;
    const double psi = yaw_rate * t;  // heading in the plane
    const Mat3 Rb = plane * rot_z(psi);
    const Vec3 w(0, 0, yaw_rate);  // body rate: about the plane's normal = body z
    const Vec3 a_body = own_acceleration(v, 0.0, w, Vec3::Zero().eval(), r);
    ImuSample<double> s;
    s.specific_force = a_body + Rb.transpose() * Vec3(0, 0, kG) + 0.15 * Vec3(n(rng), n(rng), n(rng));
    s.angular_rate = w + Vec3(0.004, -0.015, 0.002) + 0.002 * Vec3(n(rng), n(rng), n(rng));
    const double wheel = v / c.axle_height;  // both wheels' mean rate [rad/s]
    const double half = yaw_rate * 0.34 / 2 / c.axle_height;
    const OdometrySample<double> odo =
        odometry_from_wheel_rates(wheel - half, wheel + half, c.axle_height);
    const double dt_k = k == 0 ? 0.0 : dt;
    aided.update_with_odometry(s, odo, dt_k);
    plain.update(s, dt_k);
    kalman.update(s, dt_k);
    const double theta_true = std::asin(Rb(2, 0));
    const double roll_true = std::atan2(Rb(2, 1), Rb(2, 2));
    if (t < 5.0) continue;
    err.roll_aided = std::max(err.roll_aided, std::abs(aided.estimate().roll - roll_true));
    err.pitch_aided = std::max(err.pitch_aided, std::abs(aided.estimate().pitch - theta_true));
    err.pitch_plain = std::max(err.pitch_plain, std::abs(plain.estimate().pitch - theta_true));
    err.pitch_kalman = std::max(err.pitch_kalman, std::abs(kalman.estimate().pitch - theta_true));
  }
  return err;
}

TEST(InclinationFilter, RollAndPitchWhileTurningOnASideSlope) {
  const SideSlopeErrors e = drive_circles_on_side_slope(20 * kDeg);
  EXPECT_LT(e.roll_aided, 1.0 * kDeg);
  EXPECT_LT(e.pitch_aided, 1.0 * kDeg);
  // the paper's 1-axis filter reads the centripetal acceleration and the roll as pitch
  EXPECT_GT(e.pitch_kalman, 2.0 * e.pitch_aided);
  std::printf("side slope 20 deg: max error roll %.3f, pitch %.3f deg (plain %.3f, paper KF %.3f)\n",
              e.roll_aided / kDeg, e.pitch_aided / kDeg, e.pitch_plain / kDeg,
              e.pitch_kalman / kDeg);
}

TEST(InclinationFilter, WheelSlipIsFlaggedAndBridgedByTheGyro) {
  // Level ground, robot at rest; from 5 s to 5.5 s the wheels spin up at 4 m/s^2 and back
  // (they slip: the IMU feels nothing). The odometry-aided acceleration disagrees.
  InclinationFilter<double> f;
  InclinationFilterConfig<double> no_gate;
  no_gate.innovation_gate = 0;
  InclinationFilter<double> ungated(no_gate);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  int slip_steps = 0, slip_outside = 0;
  double max_err = 0, max_err_ungated = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.01;
    ImuSample<double> s;
    s.specific_force = Vec3(0, 0, kG) + 0.15 * Vec3(n(rng), n(rng), n(rng));
    s.angular_rate = 0.002 * Vec3(n(rng), n(rng), n(rng));
    double speed = 0;  // the wheels' speed [m/s]: up at 4 m/s^2 for 0.25 s, down again
    if (t > 5.0 && t <= 5.25) speed = 4.0 * (t - 5.0);
    if (t > 5.25 && t <= 5.5) speed = 1.0 - 4.0 * (t - 5.25);
    const OdometrySample<double> odo = odometry_from_wheel_rates(speed / 0.075, speed / 0.075, 0.075);
    const PitchEstimate<double>& e = f.update_with_odometry(s, odo, k ? 0.01 : 0.0);
    ungated.update_with_odometry(s, odo, k ? 0.01 : 0.0);
    if (e.slip) {
      ++slip_steps;
      if (t < 5.0 || t > 5.6) ++slip_outside;
      EXPECT_FALSE(e.measurement_used);
      EXPECT_EQ(e.status, EstimatorStatus::measurement_rejected);
    }
    if (t < 1.0) continue;  // both start from a noisy sample
    max_err = std::max(max_err, std::abs(e.pitch));
    max_err_ungated = std::max(max_err_ungated, std::abs(ungated.estimate().pitch));
  }
  EXPECT_GE(slip_steps, 40);    // most of the 50 slipping samples
  EXPECT_LE(slip_outside, 2);   // false alarms at rest (gate at 0.999)
  EXPECT_LT(max_err, 1.0 * kDeg);
  // fusing the slipping odometry would have cost several times more
  EXPECT_GT(max_err_ungated, 3.0 * max_err);
  EXPECT_GT(max_err_ungated, 2.0 * kDeg);
  std::printf("wheel slip at rest: max pitch error %.3f deg gated, %.3f deg ungated\n",
              max_err / kDeg, max_err_ungated / kDeg);
}

TEST(InclinationFilter, FallbackGrowsTheVarianceAndTheGateReopens) {
  // At rest with odometry (speed 0); then the accelerometer says 15 deg while the gyro and the
  // wheels say nothing moved: rejected as slip, the gyro bridges, the angle variance grows until
  // the gate lets the measurement in again.
  InclinationFilter<double> f;
  ImuSample<double> s;
  s.specific_force = at_rest(0, 0);
  s.angular_rate.setZero();
  const OdometrySample<double> still = odometry_from_wheel_rates(0.0, 0.0, 0.075);
  for (int k = 0; k < 300; ++k) f.update_with_odometry(s, still, k ? 0.01 : 0.0);
  const double p_before = f.angle_covariance()(1, 1);
  s.specific_force = at_rest(0, 15 * kDeg);
  const PitchEstimate<double> first = f.update_with_odometry(s, still, 0.01);
  EXPECT_FALSE(first.measurement_used);
  EXPECT_TRUE(first.slip);
  EXPECT_DOUBLE_EQ(first.pitch, f.estimate().pitch);
  int k = 0;
  double p_max = p_before;
  while (!f.update_with_odometry(s, still, 0.01).measurement_used && k < 100000) {
    p_max = std::max(p_max, f.angle_covariance()(1, 1));
    ++k;
  }
  EXPECT_GT(p_max, 10 * p_before);
  // the gate (NIS 16.27) opens once g^2 P + R covers the 15 deg jump, or re-acquires after
  // reacquire_time (3 s), whichever comes first
  EXPECT_GT(k, 10);
  EXPECT_LT(k, 500) << "the gate never reopened";
  for (int j = 0; j < 3000; ++j) f.update_with_odometry(s, still, 0.01);
  std::printf("fallback: gate reopened after %d samples; pitch %.3f deg 30 s later\n", k,
              f.estimate().pitch / kDeg);
  EXPECT_NEAR(f.estimate().pitch, 15 * kDeg, 1.0 * kDeg);
}

/// The angle between two vectors [rad].
double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(InclinationFilter, AnyAttitudeThroughNinetyDegreesAndUpsideDown) {
  // The IMU at the centre of rotation (no own acceleration), without odometry: two whole turns
  // about y (pitch through +-90 deg and upside down), two about x, then a tumble about a skew
  // axis, at 1.5 rad/s, with noise and a gyro bias. The vertical from roll and pitch must stay
  // within 1 deg of the truth all along; the Euler-angle state it replaces lost it at 90 deg.
  InclinationFilter<double> f;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.01, rate = 1.5;
  const Vec3 bias(0.01, -0.015, 0.005);
  Mat3 R = rot_x(5 * kDeg);  // body -> world
  double max_err = 0, max_tilt = 0;
  const Vec3 axes[3] = {Vec3::UnitY(), Vec3::UnitX(), Vec3(0.3, -0.8, 0.52).normalized()};
  int k = 0;
  auto run = [&](const Vec3& w_body, double seconds) {
    for (int i = 0; i < int(seconds / dt); ++i, ++k) {
      R = R * Eigen::AngleAxisd(w_body.norm() * dt, w_body.normalized()).toRotationMatrix();
      ImuSample<double> s;
      s.specific_force = R.transpose() * Vec3(0, 0, kG) + 0.15 * Vec3(n(rng), n(rng), n(rng));
      s.angular_rate = w_body + bias + 0.002 * Vec3(n(rng), n(rng), n(rng));
      const PitchEstimate<double>& e = f.update(s, k ? dt : 0.0);
      ASSERT_TRUE(std::isfinite(e.roll) && std::isfinite(e.pitch));
      const Vec3 up_true = R.transpose() * Vec3::UnitZ();
      const Vec3 up_est(std::sin(e.pitch), std::cos(e.pitch) * std::sin(e.roll),
                        std::cos(e.pitch) * std::cos(e.roll));
      max_tilt = std::max(max_tilt, std::acos(std::clamp(up_true.z(), -1.0, 1.0)));
      if (k * dt > 2.0) max_err = std::max(max_err, angle_between(up_est, up_true));
    }
  };
  run(Vec3::Zero(), 5.0);  // at rest first: the biases settle a little
  for (const Vec3& a : axes) run(rate * a, 2 * 2 * M_PI / rate);
  run(Vec3::Zero(), 2.0);
  EXPECT_GT(max_tilt, 179 * kDeg);  // it was upside down
  EXPECT_LT(max_err, 1.0 * kDeg);
  std::printf("any attitude: max inclination error %.3f deg over tilts up to %.1f deg\n",
              max_err / kDeg, max_tilt / kDeg);
}

TEST(InclinationFilter, TheGateReacquiresAfterALongDisturbance) {
  // Converged at rest with odometry (speed 0), then the accelerometer says 60 deg for 30 s while
  // the gyro and the wheels say nothing moved (a filter that drifted far, seen from the other
  // side). Without variance growth the gate alone would reject it for ever; after
  // reacquire_time the filter takes it again.
  InclinationFilterConfig<double> c;
  c.fallback_rate_std = 0;
  c.reacquire_time = 3.0;
  InclinationFilterConfig<double> never = c;
  never.reacquire_time = INFINITY;
  InclinationFilter<double> f(c), stuck(never);
  const OdometrySample<double> still = odometry_from_wheel_rates(0.0, 0.0, 0.075);
  ImuSample<double> s;
  s.specific_force = at_rest(0, 0);
  s.angular_rate.setZero();
  for (int k = 0; k < 1000; ++k) {
    f.update_with_odometry(s, still, k ? 0.01 : 0.0);
    stuck.update_with_odometry(s, still, k ? 0.01 : 0.0);
  }
  s.specific_force = at_rest(20 * kDeg, 60 * kDeg);
  int first_used = -1;
  for (int k = 0; k < 3000; ++k) {
    if (f.update_with_odometry(s, still, 0.01).measurement_used && first_used < 0) first_used = k;
    stuck.update_with_odometry(s, still, 0.01);
  }
  EXPECT_GE(first_used, 290);  // 3 s of rejection first
  EXPECT_LE(first_used, 310);
  EXPECT_NEAR(f.estimate().pitch, 60 * kDeg, 0.5 * kDeg);
  EXPECT_NEAR(f.estimate().roll, 20 * kDeg, 0.5 * kDeg);
  EXPECT_FALSE(f.estimate().slip);
  EXPECT_FALSE(stuck.estimate().measurement_used);
  EXPECT_TRUE(stuck.estimate().slip);
  EXPECT_NEAR(stuck.estimate().pitch, 0.0, 0.5 * kDeg);
  std::printf("re-acquired after %d samples: pitch %.3f deg, roll %.3f deg\n", first_used,
              f.estimate().pitch / kDeg, f.estimate().roll / kDeg);
}

TEST(InclinationFilter, WithoutOdometryTheGateIsOffByDefault) {
  // Without odometry a 30 m/s^2 shove sideways: fused (unaided_innovation_gate 0), as the
  // residual allowance's noise, and gated when a gate is configured.
  InclinationFilterConfig<double> gated_cfg;
  gated_cfg.unaided_innovation_gate = 16.27;
  InclinationFilter<double> f, gated(gated_cfg);
  ImuSample<double> s;
  s.specific_force = at_rest(0, 0);
  s.angular_rate.setZero();
  for (int k = 0; k < 300; ++k) {
    f.update(s, k ? 0.01 : 0.0);
    gated.update(s, k ? 0.01 : 0.0);
  }
  s.specific_force = at_rest(0, 0) + Vec3(30, 0, 0);
  EXPECT_TRUE(f.update(s, 0.01).measurement_used);
  const PitchEstimate<double> e = gated.update(s, 0.01);
  EXPECT_FALSE(e.measurement_used);
  EXPECT_FALSE(e.slip);  // no odometry: nothing to slip
}

TEST(InclinationFilter, StepRules) {
  InclinationFilter<double> f;
  ImuSample<double> s;
  s.specific_force = at_rest(0.1, 0.2);
  s.angular_rate.setZero();
  EXPECT_EQ(f.update(s, 0.0).status, EstimatorStatus::initialized);
  EXPECT_NEAR(f.estimate().roll, 0.1, 1e-12);
  EXPECT_NEAR(f.estimate().pitch, 0.2, 1e-12);
  EXPECT_EQ(f.update(s, 0.0).status, EstimatorStatus::invalid_dt);
  EXPECT_EQ(f.update(s, NAN).status, EstimatorStatus::invalid_dt);
  ImuSample<double> bad = s;
  bad.angular_rate.z() = NAN;
  EXPECT_EQ(f.update(bad, 0.01).status, EstimatorStatus::invalid_input);
  bad = s;
  bad.specific_force.setZero();
  EXPECT_EQ(f.update(bad, 0.01).status, EstimatorStatus::measurement_rejected);
  EXPECT_EQ(f.update(s, -0.01).status, EstimatorStatus::reset);
  EXPECT_EQ(f.update(s, 5.0).status, EstimatorStatus::reset);  // > max_dt
  // odometry with a NaN speed: the plain filter, no slip
  OdometrySample<double> odo;
  odo.valid = true;
  odo.speed = NAN;
  EXPECT_EQ(f.update_with_odometry(s, odo, 0.01).status, EstimatorStatus::ok);
  // absurd rates: never NaN out
  bad = s;
  bad.angular_rate << 1e300, -1e300, 1e300;
  const PitchEstimate<double> e = f.update(bad, 0.01);
  EXPECT_TRUE(std::isfinite(e.pitch) && std::isfinite(e.roll));
  // coasting grows the angle variances, capped
  const double p = f.angle_covariance()(1, 1);
  f.coast(0.2);
  EXPECT_GT(f.angle_covariance()(1, 1), p);
  f.coast(INFINITY);
  const Eigen::Matrix3d Puu = f.covariance().topLeftCorner<3, 3>();
  const Vec3 u = f.vertical();
  EXPECT_NEAR((Puu.trace() - u.dot(Puu * u)) / 2, M_PI * M_PI / 4, 1e-9);  // across u
  EXPECT_TRUE(f.covariance().allFinite());
  // the base interface hands the odometry over; the paper's filter ignores it
  KalmanPitchFilter<double> k1, k2;
  PitchEstimator<double>& base = k2;
  odo.speed = 3.0;
  for (int i = 0; i < 10; ++i) {
    k1.update(s, i ? 0.01 : 0.0);
    base.update_with_odometry(s, odo, i ? 0.01 : 0.0);
  }
  EXPECT_EQ(k1.estimate().pitch, k2.estimate().pitch);
}

TEST(InclinationFilter, ErrorStateKeepsItsBasisAndCovarianceInShape) {
  // The error-state form (docs/design.md 3.11): u and the basis E = [e1, e2] across it stay
  // orthonormal and right-handed (to 1e-10) through 60 s of tumbling at up to 4 rad/s, the error
  // covariance stays symmetric positive definite, and the 6x6 covariance it stands for has u
  // as an eigenvector of variance along_variance(), uncorrelated with the biases.
  InclinationFilter<double> f;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.01;
  Mat3 R = rot_x(0.3);  // body -> world
  double worst_basis = 0, worst_along = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * dt;
    const Vec3 w(4.0 * std::sin(0.7 * t), 2.5 * std::cos(0.4 * t), 1.0);
    R = R * Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix();
    ImuSample<double> s;
    s.specific_force = R.transpose() * Vec3(0, 0, kG) + 0.5 * Vec3(n(rng), n(rng), n(rng));
    s.angular_rate = w + 0.002 * Vec3(n(rng), n(rng), n(rng));
    ASSERT_NE(f.update(s, k ? dt : 0.0).status, EstimatorStatus::reset) << "k = " << k;
    const Vec3 u = f.vertical();
    const Eigen::Matrix<double, 3, 2> E = f.tangent_basis();
    Mat3 B;
    B << E, u;
    const double off = (B.transpose() * B - Mat3::Identity()).cwiseAbs().maxCoeff();
    worst_basis = std::max(worst_basis, off);
    worst_basis = std::max(worst_basis, std::abs(B.determinant() - 1));
    const Eigen::Matrix<double, 6, 6> C = f.covariance();
    const Vec3 Cu = C.topLeftCorner<3, 3>() * u;
    const double along = InclinationFilter<double>::along_variance();
    worst_along = std::max(worst_along, (Cu - along * u).norm());
    worst_along = std::max(worst_along, (C.bottomLeftCorner<3, 3>() * u).norm());
    const Eigen::Matrix<double, 5, 5> P = f.error_covariance();
    ASSERT_EQ(P, P.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> eig(P);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "k = " << k;
  }
  EXPECT_LT(worst_basis, 1e-10);  // rounding and the 1/sqrt series (0.27 d^4)
  EXPECT_LT(worst_along, 1e-12);
}

TEST(InclinationFilter, NisIsTheThreeAxisMeasurements) {
  // The NIS is computed from the tangent part and the part along u separately, before the
  // update; it must equal nu^T S^-1 nu of the 3-axis measurement y = g u + eta with
  // S = g^2 P_uu + r I from the 6x6 covariance at the predicted state. The predicted state is
  // a copy stepped with the same gyro and odometry but an unusable (zero) specific force.
  InclinationFilterConfig<double> c;
  InclinationFilter<double> f(c);
  const double r = c.accel_noise_std * c.accel_noise_std +
                   c.aided_residual_std * c.aided_residual_std;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const OdometrySample<double> odo = odometry_from_wheel_rates(4.0, 4.4, 0.075);
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    ImuSample<double> s;
    s.specific_force = rot_y(0.2) * Vec3(0.3, 0, kG) + 0.4 * Vec3(n(rng), n(rng), n(rng));
    s.angular_rate = Vec3(0.3, -0.2, 0.5) + 0.01 * Vec3(n(rng), n(rng), n(rng));
    if (k == 0) {
      f.update_with_odometry(s, odo, 0.0);
      continue;
    }
    InclinationFilter<double> predicted = f;
    ImuSample<double> no_force = s;
    no_force.specific_force.setZero();
    predicted.update_with_odometry(no_force, odo, 0.01);
    f.update_with_odometry(s, odo, 0.01);
    const Vec3 nu = s.specific_force - f.own_acceleration_estimate() - kG * predicted.vertical();
    const Mat3 S = kG * kG * predicted.covariance().topLeftCorner<3, 3>() + r * Mat3::Identity();
    const double expected = nu.dot(S.inverse() * nu);
    ASSERT_NEAR(f.nis(), expected, 1e-9 * (1 + expected)) << "k = " << k;
    EXPECT_LT((f.innovation() - nu).norm(), 1e-10);  // [m/s^2]
    ++checked;
  }
  EXPECT_EQ(checked, 399);
}

TEST(InclinationFilter, FloatInstantiates) {
  InclinationFilter<float> f;
  ImuSample<float> s;
  s.specific_force << 1.0f, 0.5f, 9.7f;
  s.angular_rate << 0.01f, -0.02f, 0.1f;
  const OdometrySample<float> odo = odometry_from_wheel_rates(4.0f, 4.2f, 0.075f);
  for (int k = 0; k < 100; ++k) f.update_with_odometry(s, odo, k ? 0.01f : 0.0f);
  EXPECT_TRUE(std::isfinite(f.estimate().pitch));
}

}  // namespace
}  // namespace lpv_tracker::test
