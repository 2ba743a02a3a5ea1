// The likelihood evaluation (the core's KalmanPitchFilter with ceres::Jet over a recording)
// allocates nothing: a count of global operator new calls (replaced for this test binary;
// it only counts) stays unchanged across a Jet evaluation.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/innovation_likelihood.hpp"

namespace lc = lpv_tracker::calibration;

TEST(NoAllocation, JetLikelihoodEvaluationAllocatesNothing) {
  lc::test::TiltTable c;
  c.duration = 5.0;
  const lc::test::Synthetic s = lc::test::make_tilt_table(c);
  const lc::ImuSequence seq{s.recording.samples.data(), s.recording.samples.size(),
                            s.recording.period};
  const lc::InnovationNegLogLikelihood nll(seq, lpv_tracker::KalmanPitchConfig<double>{});
  using Jet = ceres::Jet<double, 3>;
  Jet p[3] = {Jet(std::log(1e-4), 0), Jet(std::log(1e-6), 1), Jet(0.02, 2)};
  Jet cost;
  bool ok = false;
  EXPECT_EQ(lpv_tracker::test::count_allocations([&] { ok = nll(p, &cost); }), 0);
  EXPECT_TRUE(ok);
  // The counter works: an allocation is seen.
  EXPECT_EQ(lpv_tracker::test::count_allocations([] { delete new int(3); }), 1);
}
