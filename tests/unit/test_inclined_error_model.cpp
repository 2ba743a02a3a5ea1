// The inclined-plane error model (inclined_error_model.hpp, docs/design.md section 3.10) against
// a central finite difference of the 3D kinematics of a differential drive on a plane pitched
// by theta (zero roll), closed by the LPV controller; the two-parameter schedule; the slope
// verifier.
#include "test_support.hpp"  // first: it configures Eigen's assertions

#include <Eigen/Geometry>

namespace lpv_tracker::test {
namespace {

/// Ground-plane pose rates of a diff drive with body speed v along body x and body z rate
/// omega_z, the chassis at yaw psi, pitch theta, roll 0 (ZYX Euler angles): the world velocity
/// is R_z(psi) R_y(theta) [v, 0, 0]^T and the yaw rate follows from the Euler-rate relation
/// psi' = (q sin(phi) + r cos(phi)) / cos(theta) with the body rates (p, q, r) = (0, 0, omega_z).
Eigen::Vector3d plant_rates(double psi, double theta, double v, double omega_z) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::Vector3d world = R * Eigen::Vector3d(v, 0, 0);
  const double phi = 0.0, q = 0.0, r = omega_z;
  return {world.x(), world.y(), (q * std::sin(phi) + r * std::cos(phi)) / std::cos(theta)};
}

/// Robot pose whose error of eq. (6) against ref is e.
Pose2<double> pose_with_error(const Pose2<double>& ref, const Eigen::Vector3d& e) {
  const double psi = ref.psi - e(2);
  const double c = std::cos(psi), s = std::sin(psi);
  return {ref.x - (c * e(0) - s * e(1)), ref.y - (s * e(0) + c * e(1)), psi};
}

/// e' at error e: the controller's command (compute_body_rate, zero roll) applied to the 3D
/// plant, the reference moving with ground speed v_r0 and yaw rate omega_r, by a central
/// difference in time.
Eigen::Vector3d error_rate(const TrackingController<double>& ctrl, const Eigen::Vector3d& e,
                           double v_r0, double omega_r, double theta) {
  const ReferenceSample<double> ref{1.0, -0.5, 0.7, v_r0, omega_r};
  const Pose2<double> ref_pose{ref.x, ref.y, ref.psi};
  const Pose2<double> pose = pose_with_error(ref_pose, e);
  const ControlResult<double> u = ctrl.compute_body_rate(pose, ref, theta, 0.0);
  EXPECT_TRUE(u.ok());
  const Eigen::Vector3d rp = plant_rates(pose.psi, theta, u.command.v, u.command.omega);
  const Eigen::Vector3d rr(v_r0 * std::cos(ref.psi), v_r0 * std::sin(ref.psi), omega_r);
  const double h = 1e-6;
  auto err_at = [&](double t) {
    return tracking_error(Pose2<double>{pose.x + t * rp(0), pose.y + t * rp(1), pose.psi + t * rp(2)},
                          Pose2<double>{ref.x + t * rr(0), ref.y + t * rr(1), ref.psi + t * rr(2)});
  };
  return (err_at(h) - err_at(-h)) / (2 * h);
}

/// Jacobian of e' at e = 0 by central differences in e.
Eigen::Matrix3d error_jacobian(const TrackingController<double>& ctrl, double v_r0, double omega_r,
                               double theta) {
  Eigen::Matrix3d J;
  const double h = 1e-5;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(j);
    J.col(j) =
        (error_rate(ctrl, d, v_r0, omega_r, theta) - error_rate(ctrl, -d, v_r0, omega_r, theta)) /
        (2 * h);
  }
  return J;
}

GainSchedule<double> slope_schedule() {
  GainSchedule<double> g;
  g.K0 << 2.9, 0.0, 0.0, 0.0, -30.7, -5.7;
  g.K1 << 1.17, 0.0, 0.0, 0.0, 0.26, 7.56;
  g.K2 << 0.0, 0.0, 0.0, 0.0, 72.9, 10.5;
  g.slope_aware = true;
  g.cos_theta_min = std::cos(deg_to_rad(30.0));
  return g;
}

TEST(InclinedErrorModel, MatchesAFiniteDifferenceOfThe3DKinematics) {
  for (const bool slope_aware : {false, true}) {
    const GainSchedule<double> g = slope_aware ? slope_schedule() : GainSchedule<double>{};
    for (const OmegaCommand cmd : {OmegaCommand::body_rate, OmegaCommand::yaw_rate}) {
      // yaw-rate: the controller's omega is converted to the body rate (body_rate.hpp).
      TiltCompensationConfig<double> tilt;
      tilt.body_rate = cmd == OmegaCommand::yaw_rate;
      const LpvController<double> ctrl(g, tilt);
      for (const double theta_deg : {0.0, 12.0, -20.0, 30.0}) {
        for (const double omega_r : {0.0, 0.4}) {
          const double theta = deg_to_rad(theta_deg), v_r0 = 0.3;
          SCOPED_TRACE(::testing::Message() << "slope_aware " << slope_aware << " theta "
                                            << theta_deg << " omega_r " << omega_r << " cmd "
                                            << static_cast<int>(cmd));
          const Matrix3<double> model = inclined_closed_loop_matrix(
              v_r0, omega_r, theta, applied_gain(g, v_r0, theta), cmd);
          const Eigen::Matrix3d fd = error_jacobian(ctrl, v_r0, omega_r, theta);
          EXPECT_LT((model - fd).cwiseAbs().maxCoeff(), 1e-4) << "model\n"
                                                              << model << "\nfd\n"
                                                              << fd;
        }
      }
    }
  }
}

TEST(InclinedErrorModel, FlatGroundIsEquationTen) {
  const Matrix23<double> K = GainSchedule<double>{}.at(0.3).K;
  for (const OmegaCommand cmd : {OmegaCommand::body_rate, OmegaCommand::yaw_rate})
    EXPECT_EQ(inclined_closed_loop_matrix(0.3, 0.2, 0.0, K, cmd), closed_loop_matrix(0.3, 0.2, K));
}

TEST(InclinedErrorModel, RowScalesAreCosAndInverseCos) {
  // With A_s known, the input matrix D(theta) B is recovered column by column.
  const double theta = deg_to_rad(30.0), c = std::cos(theta);
  Matrix23<double> K = Matrix23<double>::Zero();
  K(0, 0) = 1.0;  // v row on e1
  K(1, 2) = 1.0;  // omega row on e3
  const Matrix3<double> m = inclined_closed_loop_matrix(0.4, 0.0, theta, K, OmegaCommand::body_rate);
  EXPECT_NEAR(m(0, 0), -c, 1e-15);
  EXPECT_NEAR(m(2, 2), -1.0 / c, 1e-15);
  EXPECT_NEAR(m(1, 2), 0.4, 1e-15);  // ground speed v_r0, not v_r0 / cos(theta)
  const Matrix3<double> y = inclined_closed_loop_matrix(0.4, 0.0, theta, K, OmegaCommand::yaw_rate);
  EXPECT_NEAR(y(2, 2), -1.0, 1e-15);
}

TEST(TwoParameterSchedule, EvaluatesK0PlusPK1PlusCK2AndClamps) {
  const GainSchedule<double> g = slope_schedule();
  EXPECT_NO_THROW(g.validate());
  const auto in = g.at(0.3, 0.9);
  EXPECT_FALSE(in.clamped);
  EXPECT_LT((in.K - (g.K0 + 0.3 * g.K1 + 0.9 * g.K2)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(in.cos_used, 0.9);
  const auto low = g.at(0.3, 0.5);  // steeper than theta_max
  EXPECT_TRUE(low.clamped);
  EXPECT_EQ(low.cos_used, g.cos_theta_min);
  const auto high_p = g.at(0.9, 1.0);
  EXPECT_TRUE(high_p.clamped);
  EXPECT_LT((high_p.K - (g.K0 + g.p_max * g.K1 + g.K2)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_TRUE(g.at(0.3, std::nan("")).clamped);
  // A one-parameter schedule ignores the second parameter.
  const GainSchedule<double> flat;
  EXPECT_EQ(flat.at(0.3, 0.5).K, flat.at(0.3).K);
  EXPECT_FALSE(flat.at(0.3, 0.5).clamped);
  GainSchedule<double> bad = slope_schedule();
  bad.cos_theta_min = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = slope_schedule();
  bad.K2(1, 1) = std::nan("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(TwoParameterSchedule, ControllerPassesCosThetaHat) {
  const GainSchedule<double> g = slope_schedule();
  const LpvController<double> ctrl(g);
  const ReferenceSample<double> ref{0.0, 0.0, 0.0, 0.3, 0.0};
  const Pose2<double> pose{-0.01, -0.02, 0.03};
  const double theta = deg_to_rad(20.0);
  const ControlResult<double> r = ctrl.compute(pose, ref, theta);
  ASSERT_TRUE(r.ok());
  const Matrix23<double> K = g.at(0.3, std::cos(theta)).K;
  EXPECT_NEAR(r.command.omega, K.row(1).dot(r.error), 1e-12);
  EXPECT_NEAR(r.command.v, 0.3 / std::cos(theta) * std::cos(r.error(2)) + K.row(0).dot(r.error),
              1e-12);
  EXPECT_EQ(r.p, 0.3);  // scheduled on the ground speed v_r0
}

TEST(SlopeVerifier, PaperGainLeavesTheDiskOnThirtyDegreesAndHoldsItFlat) {
  const GainSchedule<double> paper;
  const DRegion<double> region = DRegion<double>::paper();
  VerificationGrid<double> grid;
  grid.n_p = 31;
  SlopeRange<double> slope;
  slope.theta_max = deg_to_rad(30.0);
  slope.n_theta = 13;
  const RegionReport<double> r = verify_slope_region(paper, region, grid, slope);
  EXPECT_EQ(r.points, 31 * 13);
  EXPECT_FALSE(r.disk_ok);
  EXPECT_GT(r.max_modulus, 6.0);
  EXPECT_NEAR(std::abs(r.worst_modulus_at.theta), slope.theta_max, 1e-12);
  // Independent: the eigenvalues at the reported worst point.
  const OperatingPoint<double> at = r.worst_modulus_at;
  Eigen::EigenSolver<Matrix3<double>> es(
      inclined_closed_loop_matrix(at.p, at.omega_r, at.theta, paper.at(at.p / std::cos(at.theta)).K,
                                  OmegaCommand::body_rate),
      false);
  EXPECT_NEAR(es.eigenvalues().cwiseAbs().maxCoeff(), r.max_modulus, 1e-12);
  // A nearly flat range reproduces the flat verifier.
  slope.theta_max = 1e-9;
  const RegionReport<double> flat = verify_slope_region(paper, region, grid, slope);
  const RegionReport<double> ref = verify_region(paper, region, grid);
  EXPECT_NEAR(flat.max_modulus, ref.max_modulus, 1e-6);
  EXPECT_NEAR(flat.max_real, ref.max_real, 1e-6);
  EXPECT_TRUE(flat.ok());
}

TEST(SlopeVerifier, SlopeAwareGainIsCheckedWithItsSecondParameter) {
  const GainSchedule<double> g = slope_schedule();
  VerificationGrid<double> grid;
  grid.n_p = 11;
  SlopeRange<double> slope;
  slope.theta_max = deg_to_rad(30.0);
  slope.n_theta = 7;
  const RegionReport<double> r = verify_slope_region(g, DRegion<double>::paper(), grid, slope);
  double worst = -1e9;
  for (int i = 0; i < 11; ++i)
    for (int k = 0; k < 7; ++k) {
      const double v = 0.2 + 0.03 * i, th = slope.theta_max * (-1.0 + k / 3.0);
      Eigen::EigenSolver<Matrix3<double>> es(
          inclined_closed_loop_matrix(v, 0.0, th, g.at(v, std::cos(th)).K,
                                      OmegaCommand::body_rate),
          false);
      worst = std::max(worst, es.eigenvalues().real().maxCoeff());
    }
  EXPECT_NEAR(r.max_real, worst, 1e-9);
  SlopeRange<double> bad = slope;
  bad.n_theta = 1;
  EXPECT_THROW(verify_slope_region(g, DRegion<double>::paper(), grid, bad), std::invalid_argument);
}

}  // namespace
}  // namespace lpv_tracker::test
