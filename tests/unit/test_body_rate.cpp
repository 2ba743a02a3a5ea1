// body_rate.hpp: psi' = omega_z cos(phi) / cos(theta) and its inverse; its use in the
// controllers (compute_body_rate), the tilted kinematics, the wheel odometry and the error model.
#include "test_support.hpp"

#include <Eigen/Geometry>

namespace lpv_tracker::test {
namespace {

// Heading, paper pitch (+ = nose up, asin(x_b . z)) and roll (ZYX) of a body rotation [rad].
struct Attitude {
  double psi, theta, phi;
};
Attitude attitude(const Eigen::Matrix3d& R) {
  return {std::atan2(R(1, 0), R(0, 0)), std::asin(R(2, 0)), std::atan2(R(2, 1), R(2, 2))};
}

// A body on a plane inclined `slope` [rad] (rising along +x), its x axis at angle gamma [rad]
// from the plane's uphill direction about the plane normal.
Eigen::Matrix3d on_plane(double slope, double gamma) {
  const Eigen::Matrix3d plane(Eigen::AngleAxisd(-slope, Eigen::Vector3d::UnitY()));
  return plane * Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(BodyRate, ConversionAndInverse) {
  const double theta = deg_to_rad(30.0), phi = deg_to_rad(-20.0);
  const double wz = body_rate_from_yaw_rate(0.6, theta, phi);
  EXPECT_NEAR(wz, 0.6 * std::cos(theta) / std::cos(phi), 1e-15);
  EXPECT_NEAR(yaw_rate_from_body_rate(wz, theta, phi), 0.6, 1e-15);
  // Climbing 30 deg with no roll: the body turns slower than the heading (cos 30 = 0.866).
  EXPECT_NEAR(body_rate_from_yaw_rate(1.0, theta, 0.0), 0.8660254037844386, 1e-15);
  // Across the slope (roll only): faster.
  EXPECT_NEAR(body_rate_from_yaw_rate(1.0, 0.0, phi), 1.0 / std::cos(phi), 1e-15);
}

TEST(BodyRate, FlatGroundIsTheIdentityBitForBit) {
  for (const double w : {0.0, -0.0, 1e-300, 0.3, -1.7, 123.456}) {
    EXPECT_EQ(body_rate_from_yaw_rate(w, 0.0, 0.0), w);
    EXPECT_EQ(yaw_rate_from_body_rate(w, 0.0, 0.0), w);
  }
}

TEST(BodyRate, ClampTilt) {
  EXPECT_EQ(clamp_tilt(0.5, 1.0), 0.5);
  EXPECT_EQ(clamp_tilt(1.5, 1.0), 1.0);
  EXPECT_EQ(clamp_tilt(-1.5, 1.0), -1.0);
  EXPECT_EQ(clamp_tilt(std::nan(""), 1.0), 0.0);
}

// The 3D rigid body: turning about its z axis (the plane normal) at omega_z, its ZYX heading
// changes at the rate the conversion gives, at every heading on 20 and 30 deg planes.
TEST(BodyRate, MatchesAFiniteDifferenceOfThe3dRotation) {
  const double omega_z = 0.7, h = 1e-6;
  for (const double slope_deg : {20.0, 30.0}) {
    for (int k = 0; k < 24; ++k) {
      const double gamma = 2.0 * M_PI * k / 24.0 + 0.01;
      const Eigen::Matrix3d R = on_plane(deg_to_rad(slope_deg), gamma);
      const Eigen::Matrix3d Rp =
          R * Eigen::AngleAxisd(omega_z * h, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d Rm =
          R * Eigen::AngleAxisd(-omega_z * h, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Attitude a = attitude(R);
      const double psi_dot = wrap_angle(attitude(Rp).psi - attitude(Rm).psi) / (2.0 * h);
      EXPECT_NEAR(yaw_rate_from_body_rate(omega_z, a.theta, a.phi), psi_dot, 1e-7)
          << slope_deg << " deg, gamma " << gamma;
      // and the paper's psi' = omega is off by up to 1 - cos(slope)
      if (k == 0) {
        EXPECT_GT(std::abs(psi_dot - omega_z), 0.05 * omega_z);
      }
    }
  }
}

TEST(BodyRate, TiltedKinematicsTurnAtTheConvertedRate) {
  const TiltedPose<double> p{1.0, 2.0, 0.0, 0.4};
  const Command<double> c{0.3, 0.5};
  const double theta = deg_to_rad(25.0), phi = deg_to_rad(10.0);
  const auto r = tilted_rates_body_rate(p, c, theta, phi);
  EXPECT_NEAR(r.psi_dot, 0.5 * std::cos(phi) / std::cos(theta), 1e-15);
  EXPECT_NEAR(std::hypot(r.x_dot, r.y_dot), 0.3 * std::cos(theta), 1e-15);
  const auto s = step_tilted_body_rate(p, c, theta, phi, 0.1);
  EXPECT_NEAR(s.psi, 0.4 + 0.1 * r.psi_dot, 1e-15);
  // flat: the paper's model, bit for bit
  const auto f = step_tilted_body_rate(p, c, 0.0, 0.0, 0.1);
  const auto g = step_tilted(p, c, 0.0, 0.1);
  EXPECT_EQ(f.x, g.x);
  EXPECT_EQ(f.y, g.y);
  EXPECT_EQ(f.psi, g.psi);
}

// The error model against a finite difference of eq. (6) along the tilted kinematics driven by
// the body command, with the reference moving at (v_r0, omega_r) on the ground plane.
TEST(BodyRate, ErrorModelMatchesAFiniteDifference) {
  const double theta = deg_to_rad(30.0), phi = deg_to_rad(-15.0), h = 1e-6;
  const Command<double> c{0.4, 0.6};
  const double v_r0 = 0.3, omega_r = 0.5;
  const TiltedPose<double> robot{0.1, -0.05, 0.0, 0.2};
  const Pose2<double> ref{0.15, 0.0, 0.35};
  auto error_at = [&](double t) {
    const TiltedPose<double> q = step_tilted_body_rate(robot, c, theta, phi, t);
    const Pose2<double> r = step_planar(ref, Command<double>{v_r0, omega_r}, t);
    return tracking_error(planar(q), r);
  };
  const Vector3<double> e = error_at(0.0);
  const Vector3<double> fd = (error_at(h) - error_at(-h)) / (2.0 * h);
  const Vector3<double> model = error_dynamics_body_rate(e, c, v_r0, omega_r, theta, phi);
  EXPECT_LT((fd - model).norm(), 1e-8) << fd.transpose() << " vs " << model.transpose();
  const Vector3<double> flat = error_dynamics_body_rate(e, c, v_r0, omega_r, 0.0, 0.0);
  EXPECT_EQ(flat, error_dynamics(e, c, v_r0, omega_r));
}

TEST(BodyRate, ControllersSendTheBodyRate) {
  const GainSchedule<double> gs;  // the paper's, eq. (26)
  TiltCompensationConfig<double> convert;
  convert.body_rate = true;
  const LpvController<double> lpv(gs, convert);
  const NonlinearController<double> nl({}, convert);
  const LinearController<double> lin(paper_K0<double>(), convert);
  const Pose2<double> pose{0.0, 0.01, 0.05};
  ReferenceSample<double> ref;
  ref.v_r0 = 0.3;
  ref.omega_r = 0.6;
  const double theta = deg_to_rad(30.0), phi = deg_to_rad(20.0);
  for (const TrackingController<double>* c :
       std::initializer_list<const TrackingController<double>*>{&lpv, &nl, &lin}) {
    const ControlResult<double> yaw = c->compute(pose, ref, theta);
    const ControlResult<double> body = c->compute_body_rate(pose, ref, theta, phi);
    ASSERT_TRUE(body.valid()) << c->name();
    EXPECT_EQ(body.command.v, yaw.command.v) << c->name();
    EXPECT_EQ(body.yaw_rate, yaw.command.omega) << c->name();
    EXPECT_NEAR(body.command.omega, yaw.command.omega * std::cos(theta) / std::cos(phi), 1e-15);
    // flat: bit-identical to compute()
    const ControlResult<double> flat = c->compute_body_rate(pose, ref, 0.0, 0.0);
    const ControlResult<double> plain = c->compute(pose, ref, 0.0);
    EXPECT_EQ(flat.command.omega, plain.command.omega) << c->name();
    EXPECT_EQ(flat.command.v, plain.command.v) << c->name();
    // a non-finite roll is bad input
    const ControlResult<double> bad = c->compute_body_rate(pose, ref, theta, std::nan(""));
    EXPECT_TRUE(bad.has(ControlFlag::invalid_input)) << c->name();
    EXPECT_EQ(bad.command.omega, 0.0);
  }
  // body_rate = false (the default), or the tilt mode off: the paper's psi' = omega
  const TiltCompensationConfig<double> paper;
  EXPECT_FALSE(paper.body_rate);
  TiltCompensationConfig<double> off = convert;
  off.mode = TiltCompensationMode::off;
  for (const auto& cfg : {paper, off}) {
    const LpvController<double> c(gs, cfg);
    EXPECT_EQ(c.compute_body_rate(pose, ref, theta, phi).command.omega,
              c.compute(pose, ref, theta).command.omega);
  }
}

TEST(BodyRate, OdometryTurnsByTheConvertedAngle) {
  WheelOdometryConfig<double> cfg;
  const double theta = deg_to_rad(20.0), phi = deg_to_rad(25.0);
  WheelOdometry<double> with_roll(cfg), no_roll(cfg), default_roll(cfg);
  const double dl = 0.1, dr = 0.3;
  ASSERT_TRUE(with_roll.update_increments(dl, dr, theta, phi));
  ASSERT_TRUE(no_roll.update_increments(dl, dr, theta, 0.0));
  ASSERT_TRUE(default_roll.update_increments(dl, dr, theta));
  const double dg = cfg.wheel_radius * (dr - dl) / cfg.track_width;
  EXPECT_NEAR(with_roll.pose().psi, dg * std::cos(phi) / std::cos(theta), 1e-15);
  EXPECT_NEAR(no_roll.pose().psi, dg / std::cos(theta), 1e-15);
  EXPECT_EQ(default_roll.pose().psi, no_roll.pose().psi);
  EXPECT_EQ(default_roll.pose().x, no_roll.pose().x);
  EXPECT_FALSE(with_roll.update_increments(dl, dr, theta, std::nan("")));
}

}  // namespace
}  // namespace lpv_tracker::test
