#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class AnglesTest : public ::testing::Test {};
TYPED_TEST_SUITE(AnglesTest, Scalars);

TYPED_TEST(AnglesTest, WrapStaysInHalfOpenInterval) {
  using S = TypeParam;
  const S p = pi<S>();
  // Sweep [-20 pi, 20 pi]: result in (-pi, pi] and equal to the input modulo 2 pi.
  for (int i = -2000; i <= 2000; ++i) {
    const S a = S(i) * S(0.0314159);
    const S w = wrap_angle(a);
    ASSERT_GT(w, -p) << a;
    ASSERT_LE(w, p) << a;
    const S k = (a - w) / (S(2) * p);
    ASSERT_NEAR(k, std::round(k), S(1e-4)) << a;  // an integer number of turns
  }
}

TYPED_TEST(AnglesTest, WrapAcrossPlusMinusPi) {
  using S = TypeParam;
  const S p = pi<S>();
  const S eps = S(1e-3);                                  // [rad]
  EXPECT_EQ(wrap_angle(p), p);                            // +pi stays
  EXPECT_NEAR(wrap_angle(-p), p, Tol<S>::tight * S(10));  // -pi maps to +pi
  EXPECT_NEAR(wrap_angle(p + eps), -p + eps, Tol<S>::loose);
  EXPECT_NEAR(wrap_angle(-p - eps), p - eps, Tol<S>::loose);
  EXPECT_NEAR(wrap_angle(S(3) * p), p, Tol<S>::loose);
  EXPECT_NEAR(wrap_angle(S(0.5)), S(0.5), Tol<S>::tight);
  // A heading error across the discontinuity is small, not ~2 pi.
  EXPECT_NEAR(wrap_angle((p - eps) - (-p + eps)), -S(2) * eps, Tol<S>::loose);
}

TYPED_TEST(AnglesTest, WrapPropagatesNonFinite) {
  using S = TypeParam;
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<S>::quiet_NaN())));
}

TYPED_TEST(AnglesTest, SincMatchesDefinitionAndTaylorBranchIsContinuous) {
  using S = TypeParam;
  EXPECT_EQ(sinc(S(0)), S(1));
  for (S x : {S(0.5), S(-1.3), S(2.9), S(0.0101)})
    EXPECT_NEAR(sinc(x), std::sin(x) / x, Tol<S>::tight);
  // Just inside the Taylor branch (|x| < 1e-2) it agrees with sin(x)/x evaluated in double.
  for (double x : {0.00999999, -0.0099, 0.005}) {
    EXPECT_NEAR(static_cast<double>(sinc(S(x))), std::sin(x) / x,
                static_cast<double>(Tol<S>::tight));
  }
  EXPECT_NEAR(sinc(S(1e-3)), S(1) - S(1e-6) / S(6), Tol<S>::tight);
}

TEST(Angles, DegreeConversion) {
  EXPECT_DOUBLE_EQ(deg_to_rad(180.0), pi<double>());
  EXPECT_DOUBLE_EQ(rad_to_deg(pi<double>() / 2.0), 90.0);
}

}  // namespace
}  // namespace lpv_tracker::test
