// lpv_tracker::calibration alone: the pitch-filter fit on a 30 s tilt-table recording with
// known accelerometer noise (tests/calibration/calib_test_support.hpp's model) finds its R.
#include <cmath>
#include <cstdio>
#include <random>

#include "check.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"

int main() {
  namespace lc = lpv_tracker::calibration;
  constexpr double kG = 9.81, kTs = 0.01, kAccelStd = 0.1, kGyroStd = 5e-4, kBias = 0.02;
  const double true_r = kAccelStd * kAccelStd / (kG * kG);  // [rad^2], eq. (25)
  std::mt19937_64 rng(1);
  std::normal_distribution<double> N(0.0, 1.0);
  lc::ImuRecording rec;
  rec.file = "tilt_table";
  double prev = 0.0, bias = kBias;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * kTs;
    const double th = 0.3 * std::sin(0.5 * t) + 0.15 * std::sin(1.3 * t + 0.4);  // [rad]
    lpv_tracker::ImuSample<double> m;
    m.specific_force = {kG * std::sin(th) + kAccelStd * N(rng), kAccelStd * N(rng),
                        kG * std::cos(th) + kAccelStd * N(rng)};
    const double rate = k == 0 ? 0.0 : (th - prev) / kTs;
    m.angular_rate = {0.0, -(rate + bias + kGyroStd * N(rng)), 0.0};  // FLU y, paper sign
    prev = th;
    bias += std::sqrt(2.0) * kGyroStd * std::sqrt(kTs) * N(rng);
    rec.time.push_back(t);
    rec.samples.push_back(m);
  }
  lc::check_recording(rec);
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(rec);
  CHECK(r.converged, "not converged: %s", r.solver_report.c_str());
  CHECK(std::fabs(r.r / true_r - 1.0) < 0.3, "R %g, true %g", r.r, true_r);
  CHECK(std::fabs(r.initial_bias - kBias) < 0.005, "b0 %g, true %g", r.initial_bias, kBias);
  std::printf("calibration: R %.3g (true %.3g) rad^2, q %.3g, b0 %.4f rad/s\n", r.r, true_r, r.q,
              r.initial_bias);
  return 0;
}
