// Maximum-likelihood calibration on tilt-table recordings with known noise
// (calib_test_support.hpp: the filter's model is exact there, so R, q and b_0 have a truth).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"

namespace lc = lpv_tracker::calibration;
using lc::test::make_tilt_table;
using lc::test::pitch_rmse;
using lc::test::TiltTable;

namespace {

constexpr double kRelTolR = 0.15;      // R within 15%
constexpr double kAbsTolBias = 0.002;  // b_0 within 0.002 rad/s ...
constexpr double kRelTolBias = 0.10;   // ... or 10%, whichever is larger
constexpr double kRmseSlack = 1.05;    // calibrated RMSE <= 1.05 x RMSE with the truth

double bias_tolerance(double truth) {
  return std::max(kAbsTolBias, kRelTolBias * std::fabs(truth));
}

}  // namespace

TEST(Calibrate, RecoversRQAndBiasOverSeeds) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    TiltTable c;
    c.seed = seed;
    c.initial_bias = 0.01 * double(seed);  // 0.01 .. 0.04 rad/s
    const lc::test::Synthetic s = make_tilt_table(c);
    // The first-order R of the support header is the empirical one (sanity of the truth).
    EXPECT_NEAR(s.empirical_r / c.true_r(), 1.0, 0.06) << "seed " << seed;

    const lc::CalibrationResult r = lc::calibrate_pitch_filter(s.recording);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": R " + std::to_string(r.r) + " q " +
                 std::to_string(r.q) + " b0 " + std::to_string(r.initial_bias));
    EXPECT_TRUE(r.identified);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.r / c.true_r(), 1.0, kRelTolR);
    EXPECT_NEAR(r.initial_bias, c.initial_bias, bias_tolerance(c.initial_bias));
    // q is looser (its information is the slow drift of the bias): within a factor 2, and
    // the truth within 3 standard errors of log q.
    EXPECT_NEAR(std::log(r.q / c.true_q()), 0.0, std::log(2.0));
    EXPECT_LT(std::fabs(std::log(r.q / c.true_q())), 3.0 * r.se_log_q + 1e-12);
    EXPECT_LT(std::fabs(std::log(r.r / c.true_r())), 3.0 * r.se_log_r + 0.02);
    // Standard errors are finite and the ML fit is consistent by NIS.
    EXPECT_GT(r.se_log_r, 0.0);
    EXPECT_LT(r.se_log_r, 0.1);
    EXPECT_TRUE(r.nis_consistent) << r.nis_mean;
    EXPECT_EQ(r.innovations, s.recording.samples.size() - 1);
  }
}

TEST(Calibrate, CalibratedRmseMatchesTruthAndBeatsWrongPaperDefaults) {
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    TiltTable c;
    c.seed = seed;
    const lc::test::Synthetic s = make_tilt_table(c);
    const lc::CalibrationResult r = lc::calibrate_pitch_filter(s.recording);
    ASSERT_TRUE(r.identified);

    lpv_tracker::KalmanPitchConfig<double> truth;  // the recording's true parameters
    truth.r = c.true_r();
    truth.q = c.true_q();
    truth.initial_bias = c.initial_bias;
    const lpv_tracker::KalmanPitchConfig<double> paper;  // q = 0.01, R = 4e-4, b_0 = 0
    const double rmse_cal = pitch_rmse(s.recording, s.theta, r.apply_to({}));
    const double rmse_true = pitch_rmse(s.recording, s.theta, truth);
    const double rmse_paper = pitch_rmse(s.recording, s.theta, paper);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": rmse calibrated " + std::to_string(rmse_cal) +
                 ", true " + std::to_string(rmse_true) + ", paper " + std::to_string(rmse_paper));
    EXPECT_LE(rmse_cal, kRmseSlack * rmse_true);
    EXPECT_LT(rmse_cal, 0.7 * rmse_paper);  // the paper's q is 2e4 x too large for this gyro
  }
}

TEST(Calibrate, PerfectGyroLeavesQUnidentified) {
  // No gyro noise and no bias drift: the true q is 0, the likelihood keeps rising as
  // log q -> -inf and is flat there, so q cannot be separated from R: flagged, not returned.
  TiltTable c;
  c.gyro_noise_std = 0.0;
  c.duration = 30.0;
  const lc::test::Synthetic s = make_tilt_table(c);
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(s.recording);
  EXPECT_FALSE(r.identified);
  ASSERT_FALSE(r.warnings.empty());
  std::string all;
  for (const auto& w : r.warnings) all += w + "\n";
  EXPECT_NE(all.find("q"), std::string::npos) << all;
  EXPECT_NE(all.find("separate"), std::string::npos) << all;
}

TEST(Calibrate, RejectsBadOptionsNamingTheField) {
  lc::CalibrationOptions o;
  o.initial_q = -1.0;
  try {
    o.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CalibrationOptions.initial_q"), std::string::npos);
  }
}
