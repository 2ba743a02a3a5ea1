// IMU sample timing and dropouts (imu_sample_timing.hpp) and the Kalman filter's coast over a
// dropout (KalmanPitchFilter::coast).
#include <limits>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

constexpr double kPeriod = 0.01;    // [s] 100 Hz IMU
constexpr double kTimeTol = 1e-12;  // [s] rounding of stamps
constexpr double kG = 9.81;         // [m/s^2]

template <typename S>
class ImuTimingTest : public ::testing::Test {};
TYPED_TEST_SUITE(ImuTimingTest, Scalars);

TYPED_TEST(ImuTimingTest, RegularSamplesHaveNoGap) {
  using S = TypeParam;
  ImuSampleTiming<S> timing;
  const ImuSampleInterval<S> first = timing.next(S(3));
  EXPECT_EQ(first.dt, S(0));  // 0 initialises the estimators
  EXPECT_EQ(first.gap, S(0));
  const ImuSampleInterval<S> second = timing.next(S(3.02));
  EXPECT_NEAR(second.dt, S(0.02), Tol<S>::loose * S(0.02));
  EXPECT_EQ(second.dt_rate, second.dt);
  EXPECT_EQ(second.gap, S(0));
  EXPECT_EQ(timing.gaps(), 0u);
  EXPECT_EQ(timing.period(), second.dt);  // learnt from the regular spacing
}

TEST(ImuSampleTiming, DropoutCoversOnePeriodAndReportsTheGap) {
  ImuSampleTimingConfig<double> cfg;
  cfg.gap_timeout = 0.05;
  cfg.nominal_period = 0.02;
  ImuSampleTiming<double> timing(cfg);
  timing.next(1.0);
  timing.next(1.0 + kPeriod);  // learns 0.01 s
  const ImuSampleInterval<double> back = timing.next(3.0);
  EXPECT_NEAR(back.dt, 2.0 - kPeriod, kTimeTol);
  EXPECT_NEAR(back.dt_rate, kPeriod, kTimeTol);
  EXPECT_NEAR(back.gap, 2.0 - 2 * kPeriod, kTimeTol);
  EXPECT_EQ(timing.gaps(), 1u);
  EXPECT_NEAR(timing.period(), kPeriod, kTimeTol);  // a gap does not change the period
  // Before any regular spacing the nominal period is used.
  ImuSampleTiming<double> fresh(cfg);
  fresh.next(0.0);
  EXPECT_NEAR(fresh.next(1.0).dt_rate, 0.02, kTimeTol);
}

TEST(ImuSampleTiming, BackwardsTimeIsPassedOnAndNonFiniteStampIgnored) {
  ImuSampleTiming<double> timing;
  timing.next(5.0);
  timing.next(5.01);
  const ImuSampleInterval<double> back = timing.next(4.0);  // a rosbag looping
  EXPECT_LT(back.dt, 0.0);                                  // the estimators reset on it
  EXPECT_EQ(back.gap, 0.0);
  EXPECT_EQ(timing.gaps(), 0u);
  EXPECT_EQ(timing.backwards(), 1u);  // counted: a reset the controller reports
  const ImuSampleInterval<double> bad = timing.next(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(bad.dt));
  EXPECT_TRUE(std::isnan(bad.dt_rate));
  EXPECT_NEAR(timing.next(4.01).dt, 0.01, kTimeTol);  // the NaN stamp was not kept
  EXPECT_EQ(timing.backwards(), 1u);
  timing.reset();  // keeps the count, as the gap count
  EXPECT_EQ(timing.backwards(), 1u);
}

TEST(ImuSampleTiming, ValidationNamesTheField) {
  ImuSampleTimingConfig<double> cfg;
  cfg.gap_timeout = 0.0;
  try {
    cfg.validate();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gap_timeout"), std::string::npos);
  }
  cfg = {};
  cfg.nominal_period = 0.1;  // longer than the gap timeout: every sample would be a gap
  EXPECT_THROW(ImuSampleTiming<double>{cfg}, std::invalid_argument);
}

/// A Kalman filter on level ground after 200 regular samples.
KalmanPitchFilter<double> settled_filter() {
  KalmanPitchFilter<double> kf;
  ImuSample<double> imu;
  imu.specific_force = {0.0, 0.0, kG};
  kf.update(imu, 0.0);
  for (int k = 0; k < 200; ++k) kf.update(imu, kPeriod);
  return kf;
}

bool positive_definite(const Matrix2<double>& P) {
  return P(0, 0) > 0.0 && P(0, 0) * P(1, 1) - P(0, 1) * P(1, 0) > 0.0 && P(0, 1) == P(1, 0);
}

TEST(KalmanCoast, HoldsThePitchAndGrowsTheVariances) {
  KalmanPitchFilter<double> kf = settled_filter();
  const Vector2<double> x = kf.state();
  const Matrix2<double> P = kf.covariance();
  const double gap = 0.1;  // [s]
  kf.coast(gap);
  EXPECT_EQ(kf.state(), x);
  const double spread = kf.config().coast_pitch_rate_std * gap;  // [rad]
  EXPECT_NEAR(kf.covariance()(0, 0), P(0, 0) + spread * spread, 1e-15);
  EXPECT_NEAR(kf.covariance()(1, 1), std::min(P(1, 1) + kf.config().q * gap, kf.config().p0_bias),
              1e-15);
  EXPECT_EQ(kf.covariance()(0, 1), P(0, 1));
  EXPECT_EQ(kf.estimate().covariance, kf.covariance());
  EXPECT_TRUE(positive_definite(kf.covariance()));
}

TEST(KalmanCoast, AnyGapLeavesAFiniteFilterThatReacquiresThePitch) {
  for (double gap : {0.5, 2.0, 1e3, 1e12, std::numeric_limits<double>::infinity()}) {
    KalmanPitchFilter<double> kf = settled_filter();
    kf.coast(gap);
    const Matrix2<double>& P = kf.covariance();
    EXPECT_TRUE(positive_definite(P)) << "gap " << gap;
    EXPECT_LE(P(0, 0), 2.4674011002723395 + 1e-12) << "gap " << gap;  // (pi/2)^2
    EXPECT_LE(P(1, 1), kf.config().p0_bias + 1e-15) << "gap " << gap;
    // The robot is now on a 0.4 rad slope: the first sample pulls the held pitch most of the
    // way, not just by the settled gain.
    ImuSample<double> imu;
    imu.specific_force = {kG * std::sin(0.4), 0.0, kG * std::cos(0.4)};
    kf.update(imu, kPeriod);
    EXPECT_TRUE(std::isfinite(kf.estimate().pitch) && std::isfinite(kf.estimate().bias));
    if (gap >= 2.0) {
      EXPECT_NEAR(kf.estimate().pitch, 0.4, 0.01) << "gap " << gap;
    }
  }
}

TEST(KalmanCoast, IgnoresInvalidGapsAndUninitialisedFilter) {
  KalmanPitchFilter<double> kf = settled_filter();
  const Matrix2<double> P = kf.covariance();
  for (double gap : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    kf.coast(gap);
    EXPECT_EQ(kf.covariance(), P) << "gap " << gap;
  }
  KalmanPitchFilter<double> fresh;
  const Matrix2<double> P0 = fresh.covariance();
  fresh.coast(1.0);
  EXPECT_EQ(fresh.covariance(), P0);
  EXPECT_FALSE(fresh.initialized());
}

TEST(KalmanCoast, ValidationNamesTheField) {
  KalmanPitchConfig<double> cfg;
  cfg.coast_pitch_rate_std = -1.0;
  try {
    cfg.validate();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coast_pitch_rate_std"), std::string::npos);
  }
}

}  // namespace
}  // namespace lpv_tracker::test
