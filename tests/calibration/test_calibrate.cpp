// Maximum-likelihood calibration on tilt-table recordings with known noise
// (calib_test_support.hpp: the filter's model is exact there, so R, q and b_0 have a truth).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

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
    EXPECT_LT(std::fabs(std::log(r.r / c.true_r())), 3.0 * r.se_log_r + 0.02);
    // q: no per-seed bound (its estimate is spread over a factor ~2, see the Monte Carlo
    // test below).
    EXPECT_GT(r.q, 0.0);
    // Standard errors are finite and the ML fit is consistent by NIS.
    EXPECT_GT(r.se_log_r, 0.0);
    EXPECT_LT(r.se_log_r, 0.1);
    EXPECT_TRUE(r.nis_consistent) << r.nis_mean;
    EXPECT_EQ(r.innovations, s.recording.samples.size() - 1);
  }
}

TEST(Calibrate, StandardErrorsMatchTheMonteCarloSpread) {
  // 16 independent 60 s recordings: the inverse-Hessian standard errors should predict the
  // seed-to-seed spread of the estimates (the sample sd of 16 values is itself uncertain by
  // ~18%), and the estimates should be centred on the truth.
  constexpr int kSeeds = 16;
  std::vector<double> log_r, bias, log_q;
  double se_log_r = 0.0, se_bias = 0.0, se_log_q = 0.0;
  for (int i = 0; i < kSeeds; ++i) {
    TiltTable c;
    c.seed = 100 + std::uint64_t(i);
    const lc::CalibrationResult r = lc::calibrate_pitch_filter(make_tilt_table(c).recording);
    ASSERT_TRUE(r.identified) << "seed " << c.seed;
    log_r.push_back(std::log(r.r / c.true_r()));
    bias.push_back(r.initial_bias - c.initial_bias);
    log_q.push_back(std::log(r.q / c.true_q()));
    se_log_r += r.se_log_r / kSeeds;
    se_bias += r.se_initial_bias / kSeeds;
    se_log_q += r.se_log_q / kSeeds;
  }
  auto mean = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m += x / double(v.size());
    return m;
  };
  auto sd = [&](const std::vector<double>& v) {
    const double m = mean(v);
    double s2 = 0.0;
    for (double x : v) s2 += (x - m) * (x - m) / double(v.size() - 1);
    return std::sqrt(s2);
  };
  std::printf(
      "Monte Carlo over %d seeds: log R sd %.4f (mean SE %.4f), b0 sd %.5f (SE %.5f) "
      "rad/s, log q sd %.3f (SE %.3f), mean log(R/R_true) %.4f, mean log(q/q_true) %.3f\n",
      kSeeds, sd(log_r), se_log_r, sd(bias), se_bias, sd(log_q), se_log_q, mean(log_r),
      mean(log_q));
  EXPECT_NEAR(sd(log_r) / se_log_r, 1.0, 0.5);
  EXPECT_NEAR(sd(bias) / se_bias, 1.0, 0.5);
  // log q is far from quadratic (a heavy tail towards small q): the SE is only its order.
  EXPECT_GT(sd(log_q) / se_log_q, 0.5);
  EXPECT_LT(sd(log_q) / se_log_q, 2.5);
  EXPECT_LT(std::fabs(mean(log_r)), 3.0 * se_log_r / std::sqrt(double(kSeeds)));
  EXPECT_LT(std::fabs(mean(bias)), 3.0 * se_bias / std::sqrt(double(kSeeds)));
  EXPECT_LT(std::fabs(mean(log_q)), 3.0 * se_log_q / std::sqrt(double(kSeeds)) + 0.1);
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
  ASSERT_FALSE(r.problems.empty());
  std::string all;
  for (const auto& w : r.problems) all += w + "\n";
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
