// fast_atan2 against the exact atan2 (long double) over the whole plane: every direction on a
// fine circle at radii from subnormal to huge, the axes, signed zeros, infinities and NaN.
#include <cmath>
#include <limits>
#include <vector>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class FastAtan2Test : public ::testing::Test {};
TYPED_TEST_SUITE(FastAtan2Test, Scalars);

template <typename S>
long double exact(S y, S x) {
  return std::atan2(static_cast<long double>(y), static_cast<long double>(x));
}

TYPED_TEST(FastAtan2Test, ErrorIsWithinTheDocumentedBoundOverThePlane) {
  using S = TypeParam;
  const std::vector<S> radii = {std::numeric_limits<S>::denorm_min() * S(1e3),
                                std::numeric_limits<S>::min(),
                                S(1e-20),
                                S(1e-3),
                                S(1),
                                S(9.81),
                                S(1e5),
                                S(1e20),
                                std::numeric_limits<S>::max() / S(4)};
  long double worst = 0;
  int n = 0;
  for (const S r : radii) {
    for (int i = 0; i < 100000; ++i) {  // directions all around, t = min/max over all of [0, 1]
      const double a = -3.14159265358979 + 6.28318530717958 * (i + 0.5) / 100000;
      const S y = S(r * std::sin(a)), x = S(r * std::cos(a));
      const long double e = std::fabs(static_cast<long double>(fast_atan2(y, x)) - exact(y, x));
      if (e > worst) worst = e;
      ++n;
    }
  }
  // Dense t near the octant boundary |y| = |x| and near the axes (t -> 0).
  for (int i = 0; i <= 20000; ++i) {
    const S t = S(i) / S(20000);
    for (const S sx : {S(1), S(-1)})
      for (const S sy : {S(1), S(-1)}) {
        for (const auto& yx : {std::pair<S, S>{sy * t, sx}, std::pair<S, S>{sy, sx * t}}) {
          const S f = fast_atan2(yx.first, yx.second);
          const long double e = std::fabs(static_cast<long double>(f) - exact(yx.first, yx.second));
          if (e > worst) worst = e;
          ++n;
        }
      }
  }
  std::printf("fast_atan2<%s>: max |error| %.3Lg rad over %d points (bound %.3g)\n",
              sizeof(S) == 4 ? "float" : "double", worst, n, double(kFastAtan2MaxError<S>));
  EXPECT_LE(worst, static_cast<long double>(kFastAtan2MaxError<S>));
}

TYPED_TEST(FastAtan2Test, AxesZerosInfinitiesAndNanAreThoseOfStdAtan2) {
  using S = TypeParam;
  const S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  const std::vector<S> values = {S(0),   -S(0),  S(1),     S(-1),    S(2.5),
                                 S(-2.5), inf,    -inf,     S(1e-30), S(-1e30),
                                 std::numeric_limits<S>::denorm_min()};
  for (const S y : values)
    for (const S x : values) {
      const S f = fast_atan2(y, x), s = std::atan2(y, x);
      SCOPED_TRACE(::testing::Message() << "atan2(" << y << ", " << x << ")");
      EXPECT_NEAR(f, s, kFastAtan2MaxError<S>);
      EXPECT_EQ(std::signbit(f), std::signbit(s));  // also the sign of a zero result
      if (y == S(0) || std::isinf(x) || std::isinf(y) || x == S(0)) {
        EXPECT_EQ(f, s);  // exact on the axes and at infinity
      }
    }
  for (const S v : {S(0), S(1), -inf, nan}) {
    EXPECT_TRUE(std::isnan(fast_atan2(nan, v)));
    EXPECT_TRUE(std::isnan(fast_atan2(v, nan)));
  }
}

}  // namespace
}  // namespace lpv_tracker::test
