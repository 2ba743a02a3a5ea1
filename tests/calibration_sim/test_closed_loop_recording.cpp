// Calibration on closed-loop recordings (the LPV controller on the ODE plant, as lpv_sim runs
// it). The truth of R here is the empirical Var(theta_a - theta_true) over the samples used,
// with theta_true the plant's pitch at each sample time (the IMU sample ends at the control
// step's sensing instant). Two cases:
//  - config/calibration/record_slope.yaml (constant speed up 10 deg, start-up cut): the
//    model holds, the calibration is identified and R matches the truth; the calibrated filter
//    then tracks the pitch on paper_ramps better than the defaults (after the start-up);
//  - paper_ramps itself (speed changes, ramps, a push): accelerations colour theta_a, and the
//    calibration must say the recording does not fit the model instead of returning numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

namespace lc = lpv_tracker::calibration;
namespace sim = lpv_tracker::sim;

namespace {

constexpr double kRelTolR = 0.15;  // R within 15% of the empirical truth
constexpr double kStartUp = 2.0;   // [s] cut from the calibration recording
constexpr double kSettled = 5.0;   // [s] pitch RMSE compared from here on

struct LoopRun {
  lc::ImuRecording recording;    // samples from kStartUp on
  double empirical_r = 0.0;      // Var(theta_a - theta_true) of those samples [rad^2]
  double kf_rmse_settled = 0.0;  // RMS(theta_kf - theta_true) for t >= kSettled [rad]
  double accel_noise_r = 0.0;    // (accel_noise_std / g)^2 [rad^2]
};

LoopRun run(const std::string& scenario, const lpv_tracker::KalmanPitchConfig<double>* kalman) {
  const lpv_tracker::io::Scenario sc =
      lpv_tracker::io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) + "/" + scenario);
  sim::ClosedLoopOptions opt;  // LPV, the paper's gain (eq. 26), Kalman pitch
  LoopRun out;
  out.accel_noise_r = std::pow(sc.imu.accel_noise_std / 9.81, 2);
  opt.kalman.r = out.accel_noise_r;  // lpv_sim's default R
  if (kalman) opt.kalman = *kalman;
  sim::ClosedLoop loop(sc, opt);
  out.recording.file = scenario;
  double s1 = 0.0, s2 = 0.0, se = 0.0;
  std::size_t n_settled = 0;
  while (!loop.finished()) {
    const sim::TraceRow& row = loop.step();
    if (row.t >= kSettled) {
      se += std::pow(row.theta_kf - row.theta_true, 2);
      ++n_settled;
    }
    for (const sim::StampedImuSample& s : loop.last_imu_samples()) {
      if (s.time < kStartUp || std::fabs(s.time - row.t) > 1e-9) continue;
      out.recording.time.push_back(s.time);
      out.recording.samples.push_back(s.measured);
      const double e = lpv_tracker::accelerometer_pitch(s.measured.specific_force) - row.theta_true;
      s1 += e;
      s2 += e * e;
    }
  }
  const double n = double(out.recording.samples.size());
  out.empirical_r = s2 / n - (s1 / n) * (s1 / n);
  out.kf_rmse_settled = std::sqrt(se / double(n_settled));
  lc::check_recording(out.recording);
  return out;
}

}  // namespace

TEST(ClosedLoopRecording, ConstantSpeedRecordingCalibratesAndHelpsOnPaperRamps) {
  const LoopRun rec = run("config/calibration/record_slope.yaml", nullptr);
  ASSERT_GT(rec.recording.samples.size(), 5000u);
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(rec.recording);
  std::printf(
      "record_slope: R %.4g (empirical %.4g, (sigma_a/g)^2 %.4g), q %.4g, b0 %.5f rad/s, "
      "Ljung-Box %.1f (bound %.1f), %.0f ms\n",
      r.r, rec.empirical_r, rec.accel_noise_r, r.q, r.initial_bias, r.ljung_box, r.ljung_box_bound,
      1e3 * r.wall_time_s);
  ASSERT_TRUE(r.identified);
  EXPECT_NEAR(r.r / rec.empirical_r, 1.0, kRelTolR);
  EXPECT_NEAR(r.initial_bias, -0.015, 0.002);  // the scenario's gyro_bias.y = 0.015 (FLU)

  const LoopRun def = run("config/scenarios/paper_ramps.yaml", nullptr);
  const lpv_tracker::KalmanPitchConfig<double> cal = r.apply_to({});
  const LoopRun calibrated = run("config/scenarios/paper_ramps.yaml", &cal);
  std::printf("paper_ramps pitch RMSE from t = %.0f s: defaults %.4f, calibrated %.4f rad\n",
              kSettled, def.kf_rmse_settled, calibrated.kf_rmse_settled);
  EXPECT_LT(calibrated.kf_rmse_settled, def.kf_rmse_settled);
}

TEST(ClosedLoopRecording, PaperRampsRecordingIsFlaggedAsNotFittingTheModel) {
  const LoopRun ramps = run("config/scenarios/paper_ramps.yaml", nullptr);
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(ramps.recording);
  std::printf(
      "paper_ramps as a recording: R %.4g (empirical %.4g), q %.4g, b0 %.4g +- %.3g, "
      "Ljung-Box %.1f (bound %.1f), identified %d\n",
      r.r, ramps.empirical_r, r.q, r.initial_bias, r.se_initial_bias, r.ljung_box,
      r.ljung_box_bound, int(r.identified));
  EXPECT_FALSE(r.innovations_white);
  EXPECT_FALSE(r.identified);  // b_0 is left free by the huge fitted q
  EXPECT_FALSE(r.warnings.empty());
}
