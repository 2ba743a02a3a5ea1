#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class TiltTest : public ::testing::Test {};
TYPED_TEST_SUITE(TiltTest, Scalars);

TYPED_TEST(TiltTest, EquationElevenKeepsGroundSpeed) {
  using S = TypeParam;
  const TiltCompensationConfig<S> cfg;
  for (S theta : {S(-0.9), S(-pi<S>() / S(6)), S(0), S(0.2), S(pi<S>() / S(6))}) {
    const auto c = compensate_tilt(S(0.3), theta, cfg);
    EXPECT_NEAR(c.v_r, S(0.3) / std::cos(theta), Tol<S>::tight * S(10));
    // eq. (5): ground speed = v_r cos(theta) = v_r0.
    EXPECT_NEAR(c.v_r * std::cos(theta), S(0.3), Tol<S>::tight * S(10));
    EXPECT_FALSE(c.clamped);
  }
  // Ramp of the paper: pi/6 -> factor 2 / sqrt(3).
  EXPECT_NEAR(compensate_tilt(S(0.3), pi<S>() / S(6), cfg).scale, S(2) / std::sqrt(S(3)),
              Tol<S>::tight * S(10));
}

TYPED_TEST(TiltTest, MaxTiltClampIsReported) {
  using S = TypeParam;
  TiltCompensationConfig<S> cfg;
  cfg.max_tilt = deg_to_rad(S(40));
  const auto c = compensate_tilt(S(0.3), deg_to_rad(S(85)), cfg);
  EXPECT_TRUE(c.clamped);
  EXPECT_NEAR(c.theta_used, cfg.max_tilt, Tol<S>::tight);
  EXPECT_NEAR(c.v_r, S(0.3) / std::cos(cfg.max_tilt), Tol<S>::tight * S(10));
  const auto d = compensate_tilt(S(0.3), -deg_to_rad(S(85)), cfg);
  EXPECT_TRUE(d.clamped);
  EXPECT_NEAR(d.theta_used, -cfg.max_tilt, Tol<S>::tight);
}

TYPED_TEST(TiltTest, OffModeIgnoresTheta) {
  using S = TypeParam;
  TiltCompensationConfig<S> cfg;
  cfg.mode = TiltCompensationMode::off;
  const auto c = compensate_tilt(S(0.3), S(1.4), cfg);
  EXPECT_EQ(c.v_r, S(0.3));
  EXPECT_EQ(c.scale, S(1));
  EXPECT_FALSE(c.clamped);
}

TEST(Tilt, ValidationNamesTheField) {
  TiltCompensationConfig<double> cfg;
  cfg.max_tilt = 1.6;  // > pi/2
  try {
    cfg.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_tilt"), std::string::npos);
  }
}

}  // namespace
}  // namespace lpv_tracker::test
