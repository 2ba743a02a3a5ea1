// The innovation likelihood functor: its value is the sum the core filter's innovations give,
// and its ceres::Jet gradient (the core's KalmanPitchFilter<Jet>) matches finite differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/innovation_likelihood.hpp"

namespace lc = lpv_tracker::calibration;

namespace {

lc::test::Synthetic short_recording() {
  lc::test::TiltTable c;
  c.duration = 5.0;
  return lc::test::make_tilt_table(c);
}

}  // namespace

TEST(Likelihood, EqualsTheSumOverTheCoreFiltersInnovations) {
  const lc::test::Synthetic s = short_recording();
  const lc::ImuSequence seq{s.recording.samples.data(), s.recording.samples.size(),
                            s.recording.period};
  lpv_tracker::KalmanPitchConfig<double> base;
  const lc::InnovationNegLogLikelihood nll(seq, base);
  const double p[3] = {std::log(2e-4), std::log(3e-6), 0.015};
  double cost = 0.0;
  ASSERT_TRUE(nll(p, &cost));

  lpv_tracker::KalmanPitchConfig<double> cfg = base;
  cfg.r = 2e-4;
  cfg.q = 3e-6;
  cfg.initial_bias = 0.015;
  lpv_tracker::KalmanPitchFilter<double> f(cfg);
  double want = 0.0;
  for (std::size_t k = 0; k < seq.size; ++k) {
    const auto e = f.update(seq.samples[k], k == 0 ? 0.0 : seq.period);
    if (k == 0) continue;
    want += 0.5 * (std::log(2.0 * M_PI * e.innovation_variance) +
                   e.innovation * e.innovation / e.innovation_variance);
  }
  EXPECT_NEAR(cost, want, 1e-9 * std::fabs(want));
}

TEST(Likelihood, JetGradientMatchesCentralDifferences) {
  const lc::test::Synthetic s = short_recording();
  const lc::ImuSequence seq{s.recording.samples.data(), s.recording.samples.size(),
                            s.recording.period};
  const lc::InnovationNegLogLikelihood nll(seq, lpv_tracker::KalmanPitchConfig<double>{});
  using Jet = ceres::Jet<double, 3>;
  const double p[3] = {std::log(1.5e-4), std::log(2e-6), 0.01};
  Jet pj[3];
  for (int i = 0; i < 3; ++i) pj[i] = Jet(p[i], i);
  Jet cost;
  ASSERT_TRUE(nll(pj, &cost));
  const double steps[3] = {1e-5, 1e-5, 1e-7};  // [1, 1, rad/s]
  for (int i = 0; i < 3; ++i) {
    double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
    pp[i] += steps[i];
    pm[i] -= steps[i];
    double cp = 0.0, cm = 0.0;
    ASSERT_TRUE(nll(pp, &cp));
    ASSERT_TRUE(nll(pm, &cm));
    const double fd = (cp - cm) / (2.0 * steps[i]);
    EXPECT_NEAR(cost.v[i], fd, 1e-5 * std::max(1.0, std::fabs(fd))) << "parameter " << i;
  }
  double c = 0.0;
  ASSERT_TRUE(nll(p, &c));
  EXPECT_NEAR(cost.a, c, 1e-9 * std::fabs(c));
}

TEST(Likelihood, RejectsParametersOutsideTheDomain) {
  const lc::test::Synthetic s = short_recording();
  const lc::ImuSequence seq{s.recording.samples.data(), s.recording.samples.size(),
                            s.recording.period};
  const lc::InnovationNegLogLikelihood nll(seq, lpv_tracker::KalmanPitchConfig<double>{});
  double cost = 0.0;
  const double overflow[3] = {1000.0, 0.0, 0.0};  // R = exp(1000) = inf
  EXPECT_FALSE(nll(overflow, &cost));
  const double nan_bias[3] = {-8.0, -10.0, std::nan("")};
  EXPECT_FALSE(nll(nan_bias, &cost));
}
