#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class TrackingErrorTest : public ::testing::Test {};
TYPED_TEST_SUITE(TrackingErrorTest, Scalars);

TYPED_TEST(TrackingErrorTest, SignsOfEquationSix) {
  using S = TypeParam;
  // Robot at the origin facing +x; reference 1 m ahead and 0.5 m to the left.
  const Vector3<S> e = tracking_error(Pose2<S>{}, Pose2<S>{S(1), S(0.5), S(0.2)});
  EXPECT_NEAR(e(0), S(1), Tol<S>::tight);    // along-track: reference ahead -> e1 > 0
  EXPECT_NEAR(e(1), S(0.5), Tol<S>::tight);  // cross-track: reference left -> e2 > 0
  EXPECT_NEAR(e(2), S(0.2), Tol<S>::tight);
  // Robot facing +y: world +x offset is to its right -> e2 < 0.
  const Vector3<S> f =
      tracking_error(Pose2<S>{S(0), S(0), pi<S>() / S(2)}, Pose2<S>{S(1), S(0), pi<S>() / S(2)});
  EXPECT_NEAR(f(0), S(0), Tol<S>::loose);
  EXPECT_NEAR(f(1), S(-1), Tol<S>::loose);
  EXPECT_NEAR(f(2), S(0), Tol<S>::loose);
}

TYPED_TEST(TrackingErrorTest, HeadingErrorIsWrapped) {
  using S = TypeParam;
  const S p = pi<S>();
  const Vector3<S> e =
      tracking_error(Pose2<S>{S(0), S(0), p - S(0.05)}, Pose2<S>{S(0), S(0), -p + S(0.05)});
  EXPECT_NEAR(e(2), S(0.1), Tol<S>::loose);
}

TYPED_TEST(TrackingErrorTest, ErrorNormIsDistance) {
  using S = TypeParam;
  const Pose2<S> robot{S(0.3), S(-1.2), S(2.1)}, ref{S(1.1), S(0.4), S(-0.5)};
  const Vector3<S> e = tracking_error(robot, ref);
  EXPECT_NEAR(std::hypot(e(0), e(1)), std::hypot(S(0.8), S(1.6)), Tol<S>::loose);
}

// eq. (7) against a central finite difference of eq. (6) along both unicycle motions.
TEST(TrackingError, DynamicsMatchFiniteDifference) {
  const Command<double> robot_cmd{0.35, -0.4}, ref_cmd{0.5, 0.25};
  const Pose2<double> robot0{0.2, -0.1, 0.3}, ref0{0.9, 0.4, 0.8};
  const double t = 1.3, h = 1e-5;  // [s]
  auto error_at = [&](double tt) {
    return tracking_error(step_planar(robot0, robot_cmd, tt), step_planar(ref0, ref_cmd, tt));
  };
  const Vector3<double> fd = (error_at(t + h) - error_at(t - h)) / (2.0 * h);
  const Vector3<double> an = error_dynamics(error_at(t), robot_cmd, ref_cmd.v, ref_cmd.omega);
  EXPECT_LT((fd - an).norm(), 1e-8);
}

// eq. (10): Jacobians of eq. (7) with inputs (8) at e = 0, v_v = v_omega = 0.
TEST(TrackingError, LinearisationMatchesJacobianOfEquationSeven) {
  const double v_r = 0.37, w_r = 0.21, h = 1e-6;
  auto f = [&](const Vector3<double>& e, double v_v, double v_w) {
    const Command<double> u{v_r * std::cos(e(2)) - v_v, w_r - v_w};  // eq. (8)
    return error_dynamics(e, u, v_r, w_r);
  };
  Matrix3<double> A_fd;
  for (int j = 0; j < 3; ++j) {
    Vector3<double> d = Vector3<double>::Zero();
    d(j) = h;
    A_fd.col(j) = (f(d, 0, 0) - f(-d, 0, 0)) / (2 * h);
  }
  Matrix32<double> B_fd;
  B_fd.col(0) = (f(Vector3<double>::Zero(), h, 0) - f(Vector3<double>::Zero(), -h, 0)) / (2 * h);
  B_fd.col(1) = (f(Vector3<double>::Zero(), 0, h) - f(Vector3<double>::Zero(), 0, -h)) / (2 * h);
  EXPECT_LT((A_fd - linearised_A(v_r, w_r)).norm(), 1e-8);
  EXPECT_LT((B_fd - linearised_B<double>()).norm(), 1e-8);
  // Closed loop A - B K.
  const Matrix23<double> K = paper_K0<double>();
  EXPECT_LT((closed_loop_matrix(v_r, w_r, K) - (A_fd - B_fd * K)).norm(), 1e-7);
}

}  // namespace
}  // namespace lpv_tracker::test
