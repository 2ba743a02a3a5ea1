// Filter consistency, Monte Carlo over seeds on tilt-table recordings (the filter's model is
// exact there, calib_test_support.hpp): with the true R and q the average NEES (2 dof) and NIS
// (1 dof) lie inside their chi-square 95% bounds; a wrong R is detected as inconsistent.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/consistency.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"

namespace lc = lpv_tracker::calibration;
using lpv_tracker::KalmanPitchConfig;

namespace {

constexpr int kRuns = 40;                    // Monte Carlo runs (seeds)
constexpr double kDuration = 20.0;           // [s] per run, 2000 samples at 100 Hz
constexpr double kBiasMean = 0.02;           // prior mean of b_0 [rad/s]
constexpr double kBiasStd = 0.01;            // prior sigma of b_0 [rad/s] (the filter's p0_bias)
constexpr double kMinFractionInside = 0.90;  // of time steps with ANEES in its 95% band

struct McFigures {
  double nis_mean = 0.0;             // over all runs and steps
  lc::ChiSquareBounds nis_bounds;    // 1 dof x runs x steps
  double nees_mean = 0.0;            // over all runs and steps
  double fraction_inside = 0.0;      // time steps whose run-average NEES is in its 95% band
  double nis_fraction_inside = 0.0;  // same for the run-average NIS
};

// Runs the filter with R = r_factor x the true R on kRuns independent recordings.
McFigures monte_carlo(double r_factor) {
  lc::test::TiltTable c;
  c.duration = kDuration;
  const std::size_t n = std::size_t(std::lround(kDuration * c.rate_hz)) + 1;
  std::vector<double> nees_sum(n, 0.0), nis_sum(n, 0.0);
  double nis_total = 0.0, nees_total = 0.0;
  std::size_t nis_count = 0, nees_count = 0;
  for (int run = 0; run < kRuns; ++run) {
    c.seed = 1000 + std::uint64_t(run);
    std::mt19937_64 rng(c.seed * 7 + 3);
    c.initial_bias = kBiasMean + kBiasStd * std::normal_distribution<double>(0.0, 1.0)(rng);
    const lc::test::Synthetic s = lc::test::make_tilt_table(c);
    KalmanPitchConfig<double> cfg;
    cfg.r = r_factor * c.true_r();
    cfg.q = c.true_q();
    cfg.initial_bias = kBiasMean;
    cfg.p0_bias = kBiasStd * kBiasStd;
    const std::vector<lpv_tracker::PitchEstimate<double>> est = lc::run_filter(s.recording, cfg);
    for (std::size_t k = 0; k < n; ++k) {
      const lpv_tracker::Vector2<double> err(s.theta[k] - est[k].pitch,
                                             s.bias_next[k] - est[k].bias);
      const double e = lc::nees(err, est[k].covariance);
      nees_sum[k] += e;
      nees_total += e;
      ++nees_count;
      if (k == 0) continue;  // the first sample initialises: no innovation
      const double v = lc::nis(est[k].innovation, est[k].innovation_variance);
      nis_sum[k] += v;
      nis_total += v;
      ++nis_count;
    }
  }
  McFigures f;
  f.nis_mean = nis_total / double(nis_count);
  f.nis_bounds = lc::average_chi_square_bounds(1.0, nis_count);
  f.nees_mean = nees_total / double(nees_count);
  const lc::ChiSquareBounds nees_band = lc::average_chi_square_bounds(2.0, kRuns);
  const lc::ChiSquareBounds nis_band = lc::average_chi_square_bounds(1.0, kRuns);
  std::size_t inside = 0, nis_inside = 0;
  for (std::size_t k = 1; k < n; ++k) {
    inside += nees_band.contains(nees_sum[k] / kRuns);
    nis_inside += nis_band.contains(nis_sum[k] / kRuns);
  }
  f.fraction_inside = double(inside) / double(n - 1);
  f.nis_fraction_inside = double(nis_inside) / double(n - 1);
  std::printf(
      "R x %.2f: mean NIS %.4f in [%.4f, %.4f]?, mean NEES %.3f, steps with ANEES in "
      "band %.3f, with ANIS in band %.3f\n",
      r_factor, f.nis_mean, f.nis_bounds.lower, f.nis_bounds.upper, f.nees_mean, f.fraction_inside,
      f.nis_fraction_inside);
  return f;
}

}  // namespace

TEST(Consistency, TrueParametersAreConsistent) {
  const McFigures f = monte_carlo(1.0);
  SCOPED_TRACE("NIS " + std::to_string(f.nis_mean) + " NEES " + std::to_string(f.nees_mean) +
               " inside " + std::to_string(f.fraction_inside));
  // NIS is white under the right model: the mean over runs and time is chi-square(N)/N.
  EXPECT_TRUE(f.nis_bounds.contains(f.nis_mean))
      << f.nis_mean << " not in [" << f.nis_bounds.lower << ", " << f.nis_bounds.upper << "]";
  // NEES is correlated over time, so the test is per time step across the runs (Bar-Shalom
  // 5.4.2): the run-average is chi-square(2 M)/M; ~95% of the steps must fall in the band.
  EXPECT_GE(f.fraction_inside, kMinFractionInside);
  EXPECT_GE(f.nis_fraction_inside, kMinFractionInside);
  const lc::ChiSquareBounds overall = lc::average_chi_square_bounds(2.0, kRuns);
  EXPECT_TRUE(overall.contains(f.nees_mean)) << f.nees_mean;
}

TEST(Consistency, TooSmallRIsDetected) {
  const McFigures f = monte_carlo(0.25);  // the filter trusts the accelerometer 4x too much
  EXPECT_GT(f.nis_mean, f.nis_bounds.upper);
  EXPECT_LT(f.fraction_inside, 0.5);
}

TEST(Consistency, TooLargeRIsDetected) {
  const McFigures f = monte_carlo(4.0);
  EXPECT_LT(f.nis_mean, f.nis_bounds.lower);
  EXPECT_LT(f.nis_fraction_inside, 0.5);
}

TEST(ChiSquare, QuantilesMatchTables) {
  // Tables (e.g. NIST/SEMATECH): chi2_{0.975}(1) = 5.02389, chi2_{0.025}(1) = 0.000982069,
  // chi2_{0.95}(10) = 18.3070, chi2_{0.025}(40) = 24.4330, chi2_{0.975}(40) = 59.3417.
  EXPECT_NEAR(lc::chi_square_quantile(0.975, 1), 5.02389, 1e-4);
  EXPECT_NEAR(lc::chi_square_quantile(0.025, 1), 0.000982069, 1e-8);
  EXPECT_NEAR(lc::chi_square_quantile(0.95, 10), 18.3070, 1e-3);
  EXPECT_NEAR(lc::chi_square_quantile(0.025, 40), 24.4330, 1e-3);
  EXPECT_NEAR(lc::chi_square_quantile(0.975, 40), 59.3417, 1e-3);
  // Large dof: the mean of N chi-square(1) is ~ N(1, 2/N); 95% bounds ~ 1 -+ 1.96 sqrt(2/N).
  const lc::ChiSquareBounds b = lc::average_chi_square_bounds(1.0, 100000);
  EXPECT_NEAR(b.lower, 1.0 - 1.96 * std::sqrt(2e-5), 2e-4);
  EXPECT_NEAR(b.upper, 1.0 + 1.96 * std::sqrt(2e-5), 2e-4);
  // The CDF inverts the quantile.
  for (double dof : {0.5, 2.0, 7.0, 300.0})
    for (double p : {0.01, 0.5, 0.99})
      EXPECT_NEAR(lc::chi_square_cdf(lc::chi_square_quantile(p, dof), dof), p, 1e-9);
}

TEST(ChiSquare, NeesOfKnownCovariance) {
  lpv_tracker::Matrix2<double> P;
  P << 4.0, 1.0, 1.0, 2.0;
  const lpv_tracker::Vector2<double> e(1.0, -2.0);
  EXPECT_NEAR(lc::nees(e, P), e.dot(P.inverse() * e), 1e-12);
  EXPECT_NEAR(lc::nis(0.3, 0.09), 1.0, 1e-12);
}
