#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class DiffDriveTest : public ::testing::Test {};
TYPED_TEST_SUITE(DiffDriveTest, Scalars);

TYPED_TEST(DiffDriveTest, RoundTripAndWheelFormulas) {
  using S = TypeParam;
  DiffDriveConfig<S> cfg;
  cfg.wheel_radius = S(0.05);
  cfg.track_width = S(0.3);
  const Command<S> c{S(0.4), S(1.0)};
  const auto w = to_wheel_speeds(c, cfg);
  EXPECT_NEAR(w.left, (S(0.4) - S(0.15)) / S(0.05), Tol<S>::loose);
  EXPECT_NEAR(w.right, (S(0.4) + S(0.15)) / S(0.05), Tol<S>::loose);
  EXPECT_FALSE(w.saturated);
  const Command<S> back = from_wheel_speeds(w.left, w.right, cfg);
  EXPECT_NEAR(back.v, c.v, Tol<S>::loose);
  EXPECT_NEAR(back.omega, c.omega, Tol<S>::loose);
}

TYPED_TEST(DiffDriveTest, SaturationKeepsCurvature) {
  using S = TypeParam;
  DiffDriveConfig<S> cfg;
  cfg.wheel_radius = S(0.1);
  cfg.track_width = S(0.4);
  cfg.max_wheel_speed = S(5);
  const Command<S> c{S(0.8), S(-2.0)};  // wheels 12 and 4 rad/s
  const auto w = to_wheel_speeds(c, cfg);
  EXPECT_TRUE(w.saturated);
  EXPECT_NEAR(std::max(std::abs(w.left), std::abs(w.right)), S(5), Tol<S>::loose);
  const Command<S> out = from_wheel_speeds(w.left, w.right, cfg);
  EXPECT_NEAR(out.omega / out.v, c.omega / c.v, Tol<S>::loose);  // same curvature
  EXPECT_LT(out.v, c.v);
  // Pure rotation saturates too and stays a pure rotation.
  const auto spin = to_wheel_speeds(Command<S>{S(0), S(10)}, cfg);
  EXPECT_TRUE(spin.saturated);
  EXPECT_NEAR(spin.left, -spin.right, Tol<S>::tight);
}

TEST(DiffDrive, NonFiniteAndValidation) {
  const auto w = to_wheel_speeds(Command<double>{std::nan(""), 0.0}, DiffDriveConfig<double>{});
  EXPECT_TRUE(w.invalid);
  EXPECT_EQ(w.left, 0.0);
  EXPECT_EQ(w.right, 0.0);
  DiffDriveConfig<double> cfg;
  cfg.track_width = 0;
  try {
    cfg.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("track_width"), std::string::npos);
  }
}

}  // namespace
}  // namespace lpv_tracker::test
