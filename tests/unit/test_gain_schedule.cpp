#include <string>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
class GainScheduleTest : public ::testing::Test {};
TYPED_TEST_SUITE(GainScheduleTest, Scalars);

TYPED_TEST(GainScheduleTest, DefaultsAreThePaperDesign) {
  using S = TypeParam;
  const GainSchedule<S> g;
  EXPECT_EQ(g.p_min, S(0.2));
  EXPECT_EQ(g.p_max, S(0.5));
  EXPECT_EQ(g.K0(0, 0), S(2.85));
  EXPECT_EQ(g.K0(1, 1), S(41.54));
  EXPECT_EQ(g.K0(1, 2), S(4.66));
  EXPECT_EQ(g.K1(1, 1), S(-4.37));
  EXPECT_EQ(g.K1(1, 2), S(7.38));
  EXPECT_EQ(g.K1.row(0).norm(), S(0));
  EXPECT_NO_THROW(g.validate());
}

TYPED_TEST(GainScheduleTest, VertexGainProperty) {
  using S = TypeParam;
  const GainSchedule<S> g;
  const auto lo = g.at(g.p_min), hi = g.at(g.p_max);
  EXPECT_FALSE(lo.clamped);
  EXPECT_FALSE(hi.clamped);
  EXPECT_LT((lo.K - g.vertex_min()).norm(), Tol<S>::tight * S(100));
  EXPECT_LT((hi.K - g.vertex_max()).norm(), Tol<S>::tight * S(100));
  // Inside the polytope K(p) is the convex combination of the vertex gains.
  for (int i = 0; i <= 10; ++i) {
    const S lambda = S(i) / S(10);
    const S p = g.p_min + lambda * (g.p_max - g.p_min);
    const Matrix23<S> expect = (S(1) - lambda) * g.vertex_min() + lambda * g.vertex_max();
    EXPECT_LT((g.at(p).K - expect).norm(), Tol<S>::loose) << "p = " << p;
  }
  // Paper numbers at the vertices: K(0.2)(1,1) = 41.54 - 0.2 * 4.37.
  EXPECT_NEAR(lo.K(1, 1), S(40.666), Tol<S>::loose * S(10));
  EXPECT_NEAR(hi.K(1, 2), S(8.35), Tol<S>::loose * S(10));
}

TYPED_TEST(GainScheduleTest, OutOfRangeIsClampedAndReported) {
  using S = TypeParam;
  const GainSchedule<S> g;
  const auto below = g.at(S(0.05));
  EXPECT_TRUE(below.clamped);
  EXPECT_EQ(below.p_used, g.p_min);
  EXPECT_LT((below.K - g.vertex_min()).norm(), Tol<S>::tight * S(100));
  const auto above = g.at(S(0.9));
  EXPECT_TRUE(above.clamped);
  EXPECT_EQ(above.p_used, g.p_max);
  const auto nan = g.at(std::numeric_limits<S>::quiet_NaN());
  EXPECT_TRUE(nan.clamped);
  EXPECT_TRUE(nan.K.allFinite());
}

TEST(GainSchedule, ValidationNamesTheField) {
  GainSchedule<double> g;
  g.p_max = 0.1;
  try {
    g.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("p_max"), std::string::npos);
  }
  g = GainSchedule<double>{};
  g.K1(1, 2) = std::numeric_limits<double>::infinity();
  try {
    g.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("K1(1,2)"), std::string::npos);
  }
}

}  // namespace
}  // namespace lpv_tracker::test
