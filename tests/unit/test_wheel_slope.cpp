// WheelSlopeDelay (wheel_slope.hpp): the chassis pitch half a wheelbase back along the path is
// the secant slope centred on the driven wheels.
#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kL = 0.33;  // wheel-caster distance [m]

/// Ground with a crease at x = 0: slope a before, b after (heights of the two planes).
double height(double x, double a, double b) {
  return x < 0 ? x * std::tan(a) : x * std::tan(b);
}
/// The chassis pitch over a wheelbase (point contacts), wheels at x.
double secant(double x, double a, double b) {
  const double dz = height(x + kL * std::cos(0.0), a, b) - height(x, a, b);
  return std::atan2(dz, kL);  // horizontal wheelbase, to first order
}

TEST(WheelSlopeDelay, ReturnsTheChassisPitchHalfAWheelbaseBack) {
  WheelSlopeDelay<double> d(WheelSlopeConfig<double>{0.5 * kL});
  d.reset(15 * kDeg);
  const double ds = 0.003;  // [m] per step
  double x = -1.0, worst_delayed = 0, worst_chassis = 0;
  for (int k = 0; k < 600; ++k) {
    x += ds;
    const double out = d.update(ds, secant(x, 15 * kDeg, 30 * kDeg));
    const double wheels = x < 0 ? 15 * kDeg : 30 * kDeg;
    // the same secant, centred on the wheels: the chassis pitch recorded at x - L/2 (to the
    // interpolation between samples, 0.165 / 62 = 2.7 mm apart, and the 3 mm step)
    EXPECT_NEAR(out, secant(x - 0.5 * kL, 15 * kDeg, 30 * kDeg), 0.2 * kDeg) << "x = " << x;
    worst_delayed = std::max(worst_delayed, std::abs(out - wheels));
    worst_chassis = std::max(worst_chassis, std::abs(secant(x, 15 * kDeg, 30 * kDeg) - wheels));
  }
  // the chassis pitch is off by (nearly) the whole step just before the crease; the delayed
  // pitch by at most half of it, on either side of the crease
  EXPECT_GT(worst_chassis, 14 * kDeg);
  EXPECT_LT(worst_delayed, 8.5 * kDeg);
  EXPECT_NEAR(d.distance(), 600 * ds, 1e-12);
}

TEST(WheelSlopeDelay, HoldsTheStartSlopeUntilItHasHistoryAndIgnoresNonFinite) {
  WheelSlopeDelay<double> d;
  d.reset(0.2);
  EXPECT_DOUBLE_EQ(d.update(0.05, 0.4), 0.2);  // 5 cm < 16.5 cm: still the start
  EXPECT_DOUBLE_EQ(d.update(std::nan(""), std::nan("")), 0.2);
  for (int k = 0; k < 10; ++k) d.update(0.05, 0.4);
  EXPECT_DOUBLE_EQ(d.update(0.0, 0.4), 0.4);
  // standing still: nothing moves the estimate
  for (int k = 0; k < 100; ++k) EXPECT_DOUBLE_EQ(d.update(0.0, 0.9), 0.4);
}

TEST(WheelSlopeConfig, ValidateNamesTheField) {
  EXPECT_THROW(WheelSlopeDelay<double>(WheelSlopeConfig<double>{0.0}), std::invalid_argument);
  try {
    WheelSlopeConfig<double>{std::nan("")}.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("WheelSlopeConfig.delay_distance"), std::string::npos);
  }
}

}  // namespace
}  // namespace lpv_tracker::test
