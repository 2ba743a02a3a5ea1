#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class KinematicsTest : public ::testing::Test {};
TYPED_TEST_SUITE(KinematicsTest, Scalars);

TYPED_TEST(KinematicsTest, PlanarRatesAreEquationOne) {
  using S = TypeParam;
  const Pose2<S> p{S(1), S(2), S(0.7)};
  const Command<S> c{S(0.4), S(-0.3)};
  const Vector3<S> r = planar_rates(p, c);
  EXPECT_NEAR(r(0), S(0.4) * std::cos(S(0.7)), Tol<S>::tight);
  EXPECT_NEAR(r(1), S(0.4) * std::sin(S(0.7)), Tol<S>::tight);
  EXPECT_EQ(r(2), S(-0.3));
}

TYPED_TEST(KinematicsTest, TiltedRatesAreEquationFive) {
  using S = TypeParam;
  const TiltedPose<S> p{S(0), S(0), S(0), S(0.3)};
  const S theta = pi<S>() / S(6);
  const auto r = tilted_rates(p, Command<S>{S(0.5), S(0.1)}, theta);
  EXPECT_NEAR(r.x_dot, S(0.5) * std::cos(S(0.3)) * std::cos(theta), Tol<S>::tight);
  EXPECT_NEAR(r.y_dot, S(0.5) * std::sin(S(0.3)) * std::cos(theta), Tol<S>::tight);
  EXPECT_NEAR(r.z_dot, S(0.25), Tol<S>::tight);  // 0.5 sin(30 deg)
  EXPECT_EQ(r.psi_dot, S(0.1));
  // Ground speed v cos(theta) is what eq. (11) compensates.
  EXPECT_NEAR(std::hypot(r.x_dot, r.y_dot), S(0.5) * std::cos(theta), Tol<S>::tight);
}

TYPED_TEST(KinematicsTest, StepPlanarIsExactOnACircle) {
  using S = TypeParam;
  // Constant v, omega: circle of radius v/omega centred left of the start.
  const S v = S(0.5), w = S(0.8), R = v / w;
  Pose2<S> p{S(0), S(0), S(0)};
  const S dt = S(0.05);
  for (int k = 0; k < 200; ++k) p = step_planar(p, Command<S>{v, w}, dt);
  const S t = S(200) * dt;
  EXPECT_NEAR(p.x, R * std::sin(w * t), Tol<S>::loose * S(10));
  EXPECT_NEAR(p.y, R * (S(1) - std::cos(w * t)), Tol<S>::loose * S(10));
  EXPECT_NEAR(p.psi, wrap_angle(w * t), Tol<S>::loose * S(10));
  // One big step equals many small ones (exact integration, not Euler).
  const Pose2<S> q = step_planar(Pose2<S>{}, Command<S>{v, w}, S(2));
  Pose2<S> r{};
  for (int k = 0; k < 1000; ++k) r = step_planar(r, Command<S>{v, w}, S(0.002));
  EXPECT_NEAR(q.x, r.x, Tol<S>::loose * S(10));
  EXPECT_NEAR(q.y, r.y, Tol<S>::loose * S(10));
}

TYPED_TEST(KinematicsTest, StepPlanarStraightAndTinyOmegaBranch) {
  using S = TypeParam;
  const Pose2<S> p{S(1), S(-1), S(0.4)};
  const Pose2<S> q = step_planar(p, Command<S>{S(2), S(0)}, S(0.5));
  EXPECT_NEAR(q.x, S(1) + std::cos(S(0.4)), Tol<S>::tight * S(10));
  EXPECT_NEAR(q.y, S(-1) + std::sin(S(0.4)), Tol<S>::tight * S(10));
  // Tiny omega: the result is continuous with omega = 0 (no 0/0).
  const Pose2<S> r = step_planar(p, Command<S>{S(2), S(1e-9)}, S(0.5));
  EXPECT_NEAR(r.x, q.x, Tol<S>::loose);
  EXPECT_NEAR(r.y, q.y, Tol<S>::loose);
  EXPECT_TRUE(std::isfinite(r.x) && std::isfinite(r.y));
}

TYPED_TEST(KinematicsTest, StepTiltedClimbsAndShortensGroundTrack) {
  using S = TypeParam;
  const S theta = pi<S>() / S(6);
  TiltedPose<S> p{};
  for (int k = 0; k < 100; ++k) p = step_tilted(p, Command<S>{S(0.4), S(0)}, theta, S(0.1));
  EXPECT_NEAR(p.x, S(4) * std::cos(theta), Tol<S>::loose);  // 10 s at 0.4 m/s
  EXPECT_NEAR(p.y, S(0), Tol<S>::loose);
  EXPECT_NEAR(p.z, S(2), Tol<S>::loose);  // 4 m * sin(30 deg)
  // Theta = 0 reduces to the planar step.
  const TiltedPose<S> a =
      step_tilted(TiltedPose<S>{S(0), S(0), S(0), S(1)}, Command<S>{S(0.3), S(0.6)}, S(0), S(0.7));
  const Pose2<S> b = step_planar(Pose2<S>{S(0), S(0), S(1)}, Command<S>{S(0.3), S(0.6)}, S(0.7));
  EXPECT_NEAR(a.x, b.x, Tol<S>::tight);
  EXPECT_NEAR(a.y, b.y, Tol<S>::tight);
  EXPECT_NEAR(a.psi, b.psi, Tol<S>::tight);
  EXPECT_EQ(a.z, S(0));
}

}  // namespace
}  // namespace lpv_tracker::test
