// IMU model: specific-force and gyro truth, sign conventions, noise and bias statistics,
// determinism, rates.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

using test::deg;

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

ImuParams ideal(double rate_hz = 100.0) {
  ImuParams p;
  p.rate_hz = rate_hz;
  p.position.setZero();
  p.accel_noise_std = 0.0;
  p.gyro_noise_std = 0.0;
  p.gyro_bias.setZero();
  p.gyro_bias_random_walk = 0.0;
  return p;
}

PlantState still(double t, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  PlantState s;
  s.time = t;
  s.rotation = R;
  s.orientation = Eigen::Quaterniond(R);
  return s;
}

/// Feeds `steps` physics steps of a stationary body at rotation R.
void feed_still(ImuModel& imu, int steps, double dt, const Eigen::Matrix3d& R, double t0 = 0.0) {
  for (int k = 0; k < steps; ++k)
    imu.on_physics_step(still(t0 + k * dt, R), still(t0 + (k + 1) * dt, R), dt);
}

TEST(ImuModel, ConstantAccelerationGivesRotatedSpecificForce) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(deg(30), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-deg(10), Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();  // yaw 30 deg, nose up 10 deg
  const Eigen::Vector3d a(1.0, -0.5, 0.2);            // world acceleration [m/s^2]
  ImuModel imu(ideal(), kGravity, 1);
  const double dt = 0.001;
  for (int k = 0; k < 10; ++k) {
    PlantState b = still(k * dt, R), c = still((k + 1) * dt, R);
    b.velocity_world = a * (k * dt);
    c.velocity_world = a * ((k + 1) * dt);
    imu.on_physics_step(b, c, dt);
  }
  ASSERT_TRUE(imu.has_sample());
  const StampedImuSample s = imu.pop();
  EXPECT_NEAR(s.time, 0.01, 1e-12);
  EXPECT_LT((s.truth.specific_force - R.transpose() * (a - kGravity)).norm(), 1e-9);
  EXPECT_LT((s.measured.specific_force - s.truth.specific_force).norm(), 1e-12);
}

TEST(ImuModel, NoseUpGivesPositiveAx) {
  // docs/design.md section 2: nose up by theta -> a_x = +g sin(theta), a_z = g cos(theta).
  const double theta = deg(20);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ImuModel imu(ideal(), kGravity, 1);
  feed_still(imu, 10, 0.001, R);
  const StampedImuSample s = imu.pop();
  EXPECT_NEAR(s.truth.specific_force.x(), 9.81 * std::sin(theta), 1e-12);
  EXPECT_NEAR(s.truth.specific_force.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.truth.specific_force.z(), 9.81 * std::cos(theta), 1e-12);
}

// A mounted IMU (imu.mounting, imu_mounting.hpp): nose up by 2 deg on the body, on level
// ground it reads eq. (21)'s pitch as 2 deg; a yawed one sees the body's x rate on its own axes.
TEST(ImuModel, MountingTurnsTheReadingsIntoTheSensorsAxes) {
  ImuParams p = ideal();
  p.mounting = {0.0, deg(2.0), 0.0};
  ImuModel imu(p, kGravity, 1);
  feed_still(imu, 10, 0.001, Eigen::Matrix3d::Identity());
  const StampedImuSample s = imu.pop();
  EXPECT_NEAR(accelerometer_pitch(s.measured.specific_force), deg(2.0), 1e-12);
  EXPECT_NEAR(s.measured.specific_force.norm(), 9.81, 1e-12);

  p.mounting = {0.0, 0.0, deg(90.0)};  // sensor x = body y
  ImuModel yawed(p, kGravity, 1);
  const double dt = 0.001;
  for (int k = 0; k < 10; ++k) {
    PlantState b = still(k * dt), c = still((k + 1) * dt);
    b.angular_velocity_body = c.angular_velocity_body = {0.3, 0.0, 0.0};  // rolling
    yawed.on_physics_step(b, c, dt);
  }
  const StampedImuSample y = yawed.pop();
  EXPECT_NEAR(y.measured.angular_rate.x(), 0.0, 1e-12);
  EXPECT_NEAR(y.measured.angular_rate.y(), -0.3, 1e-12);  // body x = -sensor y
  p.mounting = {0.0, 4.0, 0.0};
  EXPECT_THROW(ImuModel(p, kGravity, 1), std::invalid_argument);
}

TEST(ImuModel, OffsetMountSeesCentripetalAcceleration) {
  // Body spinning about world z at W, mount 0.1 m ahead: a = -W^2 r towards the axis.
  const double W = 2.0, dt = 0.001;
  ImuParams p = ideal();
  p.position = {0.1, 0.0, 0.0};
  ImuModel imu(p, kGravity, 1);
  auto at = [&](int k) {
    PlantState s =
        still(k * dt, Eigen::AngleAxisd(W * k * dt, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    s.angular_velocity_world = {0.0, 0.0, W};
    s.angular_velocity_body = s.rotation.transpose() * s.angular_velocity_world;
    return s;
  };
  for (int k = 0; k < 10; ++k) imu.on_physics_step(at(k), at(k + 1), dt);
  const StampedImuSample s = imu.pop();
  EXPECT_NEAR(s.truth.specific_force.x(), -W * W * 0.1, 2e-3);  // O(W dt) from the difference
  EXPECT_NEAR(s.truth.specific_force.z(), 9.81, 1e-9);
  EXPECT_NEAR(s.truth.angular_rate.z(), W, 1e-12);
}

TEST(ImuModel, PlantTurningInPlaceGivesCentripetalAtMount) {
  const RobotParams robot;
  Plant plant(robot, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  ImuParams p = ideal();
  p.position = {0.15, 0.0, 0.11};
  ImuModel imu(p, plant.config().gravity, 1);
  plant.set_wheel_speed_targets(-3.0, 3.0);
  plant.step(1.0, &imu);
  while (imu.has_sample()) imu.pop();
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  int n = 0;
  plant.step(1.0, &imu);
  while (imu.has_sample()) {
    const StampedImuSample s = imu.pop();
    f += s.truth.specific_force;
    w += s.truth.angular_rate;
    ++n;
  }
  f /= n;
  w /= n;
  const double W = plant.state().angular_velocity_body.z();
  EXPECT_NEAR(w.z(), W, 1e-3);
  EXPECT_NEAR(f.x(), -W * W * p.position.x(), 0.01);  // [m/s^2]
  EXPECT_NEAR(f.z(), 9.81, 0.01);
}

TEST(ImuModel, PitchingUpIsNegativeGyroY) {
  // Drive onto a 15 deg ramp: theta_dot = -omega_y(FLU) (docs/design.md section 2), so integrating
  // -gyro_y over the transition recovers the pitch change.
  const RobotParams robot;
  Plant plant(robot, test::strip_terrain(0.5, {{1.5, deg(15), 1.0}}), PlantConfig{},
              {0.0, 0.0, 0.0}, 1);
  ImuModel imu(ideal(), plant.config().gravity, 1);
  plant.set_wheel_speed_targets(4.0, 4.0);
  double integral = 0.0;
  const double theta0 = plant.state().pitch;
  for (int k = 0; k < 300; ++k) {
    plant.step(0.01, &imu);
    while (imu.has_sample()) integral += -imu.pop().truth.angular_rate.y() * imu.period();
  }
  const double theta1 = plant.state().pitch;
  EXPECT_NEAR(theta1, deg(15), deg(0.2));
  EXPECT_NEAR(integral, theta1 - theta0, deg(0.5));
}

TEST(ImuModel, WhiteNoiseAndConstantBiasStatistics) {
  ImuParams p = ideal();
  p.accel_noise_std = 0.2;
  p.gyro_noise_std = 0.01;
  p.accel_bias = {0.05, -0.02, 0.1};
  p.gyro_bias = {0.001, 0.02, -0.003};
  ImuModel imu(p, kGravity, 42);
  const int n = 20000;
  Eigen::Vector3d sa = Eigen::Vector3d::Zero(), sa2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sg2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    feed_still(imu, 1, 0.01, Eigen::Matrix3d::Identity(), i * 0.01);
    const StampedImuSample s = imu.pop();
    const Eigen::Vector3d ea = s.measured.specific_force - s.truth.specific_force;
    const Eigen::Vector3d eg = s.measured.angular_rate - s.truth.angular_rate;
    sa += ea;
    sa2 += ea.cwiseProduct(ea);
    sg += eg;
    sg2 += eg.cwiseProduct(eg);
  }
  const Eigen::Vector3d ma = sa / n, mg = sg / n;
  const Eigen::Vector3d va = sa2 / n - ma.cwiseProduct(ma), vg = sg2 / n - mg.cwiseProduct(mg);
  // Mean within 4 standard errors; std within 4 % (standard error of a std: 1/sqrt(2n) = 0.5 %).
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(ma[i], p.accel_bias[i], 4.0 * p.accel_noise_std / std::sqrt(n));
    EXPECT_NEAR(mg[i], p.gyro_bias[i], 4.0 * p.gyro_noise_std / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(va[i]), p.accel_noise_std, 0.04 * p.accel_noise_std);
    EXPECT_NEAR(std::sqrt(vg[i]), p.gyro_noise_std, 0.04 * p.gyro_noise_std);
  }
}

TEST(ImuModel, GyroBiasRandomWalkVarianceGrowsLinearly) {
  // Var(b(t) - b(0)) = sigma_rw^2 t, estimated over independent seeds.
  ImuParams p = ideal();
  p.gyro_bias_random_walk = 0.01;  // [rad/s/sqrt(s)]
  const int runs = 400;
  const double dt = 0.01;                                   // one sample per step
  const std::vector<int> checkpoints = {1000, 2000, 4000};  // samples: t = 10, 20, 40 s
  std::vector<double> sum2(checkpoints.size(), 0.0);
  for (int r = 0; r < runs; ++r) {
    ImuModel imu(p, kGravity, 1000 + r);
    std::size_t c = 0;
    for (int k = 1; k <= checkpoints.back(); ++k) {
      feed_still(imu, 1, dt, Eigen::Matrix3d::Identity(), (k - 1) * dt);
      imu.pop();
      if (k == checkpoints[c]) {
        sum2[c] += imu.gyro_bias().squaredNorm() / 3.0;  // three independent axes
        ++c;
      }
    }
  }
  // Each estimate pools 3 * 400 = 1200 squared Gaussians: relative std sqrt(2/1200) = 4 %;
  // the tolerance is 4 of those.
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    const double t = checkpoints[c] * dt;
    const double var = sum2[c] / runs;
    const double expected = p.gyro_bias_random_walk * p.gyro_bias_random_walk * t;
    EXPECT_NEAR(var / expected, 1.0, 0.16) << "t = " << t << " s";
  }
  EXPECT_GT(sum2[2], sum2[0]);
}

TEST(ImuModel, SameSeedSameSamplesDifferentSeedDifferent) {
  ImuParams p;  // default noise
  p.gyro_bias_random_walk = 1e-3;
  auto run = [&](std::uint64_t seed) {
    ImuModel imu(p, kGravity, seed);
    feed_still(imu, 100, 0.001, Eigen::Matrix3d::Identity());
    std::vector<double> out;
    while (imu.has_sample()) {
      const StampedImuSample s = imu.pop();
      for (int i = 0; i < 3; ++i) {
        out.push_back(s.measured.specific_force[i]);
        out.push_back(s.measured.angular_rate[i]);
      }
    }
    return out;
  };
  const auto a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.size(), 60u);
  EXPECT_EQ(a, b);  // bitwise identical
  EXPECT_NE(a, c);
}

TEST(ImuModel, SamplesAtItsRate) {
  for (const double rate : {100.0, 200.0, 30.0}) {
    ImuModel imu(ideal(rate), kGravity, 1);
    feed_still(imu, 1000, 0.001, Eigen::Matrix3d::Identity());  // 1 s of 1 kHz physics
    EXPECT_NEAR(static_cast<double>(imu.samples_produced()), rate, 1.0) << rate << " Hz";
  }
  ImuModel imu(ideal(1000.0), kGravity, 1);
  feed_still(imu, 300, 0.001, Eigen::Matrix3d::Identity());  // more than the buffer holds
  EXPECT_EQ(imu.pending(), ImuModel::kCapacity);
  EXPECT_EQ(imu.samples_dropped(), 300u - ImuModel::kCapacity);
  EXPECT_NEAR(imu.pop().time, (300 - ImuModel::kCapacity + 1) * 0.001, 1e-12);  // oldest kept
  EXPECT_NEAR(imu.latest().time, 0.3, 1e-12);
}

TEST(ImuModel, RejectsBadParametersAndEmptyPop) {
  ImuParams p;
  p.rate_hz = 0.0;
  try {
    ImuModel imu(p, kGravity, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ImuParams.rate_hz"), std::string::npos);
  }
  p = ImuParams{};
  p.gyro_noise_std = -1.0;
  EXPECT_THROW(ImuModel(p, kGravity, 1), std::invalid_argument);
  p = ImuParams{};
  p.accel_bias.x() = NAN;
  EXPECT_THROW(ImuModel(p, kGravity, 1), std::invalid_argument);
  ImuModel imu(ImuParams{}, kGravity, 1);
  EXPECT_THROW(imu.pop(), std::logic_error);
}

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
