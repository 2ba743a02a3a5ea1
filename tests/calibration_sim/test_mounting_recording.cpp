// IMU mounting calibration end to end (issue 15, target: a 2 deg mounting pitch error
// recovered within 0.2 deg): config/calibration/record_mounting.yaml runs in closed loop (LPV,
// Kalman pitch) with an IMU mounted (roll 0.5, pitch 2, yaw -1) deg off the body; its imu.csv
// samples are calibrated over four quasi-static windows (level, up the fall line, down it,
// level). Then:
//  - the offsets are recovered within 0.2 deg and within 4 of their standard errors of the truth
//    (the truth relative to the chassis, which sits 0.014 deg nose up on its contacts), and the
//    chi-square check passes;
//  - a recording whose mounting pitch moves by 0.3 deg before the last window (an IMU knocked
//    in the turn) fails the chi-square check;
//  - on paper_ramps with the same mounted IMU, the Kalman pitch's mean error (+2 deg without the
//    calibration) is back to that of an aligned IMU with the calibration applied.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/mounting_calibration.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

namespace lc = lpv_tracker::calibration;
namespace sim = lpv_tracker::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTarget = 0.2 * kPi / 180.0;  // issue 15: within 0.2 deg [rad]
double deg(double rad) { return rad * 180.0 / kPi; }

lpv_tracker::io::Scenario load(const std::string& file) {
  return lpv_tracker::io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) + "/" + file);
}

struct LoopRun {
  lc::ImuRecording recording;  // every measured sample
  double mean_error = 0.0;     // mean(theta_kf - theta_true) over the run [rad]
  double rmse = 0.0;           // RMS of it [rad]
};

LoopRun run(const lpv_tracker::io::Scenario& sc, const lpv_tracker::ImuCorrection<double>& c = {}) {
  sim::ClosedLoopOptions opt;  // LPV, the paper's gain, Kalman pitch
  opt.kalman.r = std::pow(sc.imu.accel_noise_std / 9.81, 2);  // lpv_sim's default R
  opt.imu_correction = c;
  sim::ClosedLoop loop(sc, opt);
  LoopRun out;
  out.recording.file = sc.file;
  double s = 0.0, s2 = 0.0;
  std::size_t n = 0;
  while (!loop.finished()) {
    const sim::TraceRow& row = loop.step();
    const double e = row.theta_kf - row.theta_true;
    s += e, s2 += e * e, ++n;
    for (const sim::StampedImuSample& m : loop.last_imu_samples()) {
      out.recording.time.push_back(m.time);
      out.recording.samples.push_back(m.measured);
    }
  }
  out.mean_error = s / double(n);
  out.rmse = std::sqrt(s2 / double(n));
  lc::check_recording(out.recording);
  return out;
}

/// The windows of config/calibration/record_mounting.yaml's comment.
std::vector<lc::RestWindow> windows() {
  return {lc::parse_rest_window("3:13:level"), lc::parse_rest_window("18:34:fall-line"),
          lc::parse_rest_window("46:60:reverse:2"), lc::parse_rest_window("66:78:same:1")};
}

lc::MountingOptions options() {
  lc::MountingOptions o;
  o.gyro_bias_random_walk = 2e-4;  // the scenario's
  return o;
}

// The chassis' own pitch on level ground (contact compliance), measured in record_mounting's
// trace: the body's axes are the chassis', so the fitted mounting pitch includes it.
constexpr double kChassisPitch = 0.014 * kPi / 180.0;

TEST(MountingRecording, RecoversTheMountingWithinTargetAndItsStandardErrors) {
  const lpv_tracker::io::Scenario sc = load("config/calibration/record_mounting.yaml");
  const LoopRun rec = run(sc);
  const lc::MountingResult r = lc::calibrate_mounting(rec.recording, windows(), options());
  const Eigen::Vector3d truth = sc.imu.mounting + Eigen::Vector3d(0.0, kChassisPitch, 0.0);
  std::printf(
      "record_mounting: offsets (%.4f, %.4f, %.4f) deg +- (%.4f, %.4f, %.4f), truth (%.4f, "
      "%.4f, %.4f); gyro bias (%.5f, %.5f, %.5f) +- %.5f rad/s; chi-square accel %.2f/%.2f "
      "(%d dof), gyro %.2f/%.2f (%d dof)\n",
      deg(r.offsets(0)), deg(r.offsets(1)), deg(r.offsets(2)), deg(r.se_offsets(0)),
      deg(r.se_offsets(1)), deg(r.se_offsets(2)), deg(truth(0)), deg(truth(1)), deg(truth(2)),
      r.gyro_bias(0), r.gyro_bias(1), r.gyro_bias(2), r.se_gyro_bias(1), r.accel_chi_square,
      r.accel_chi_square_bound, r.accel_dof, r.gyro_chi_square, r.gyro_chi_square_bound,
      r.gyro_dof);
  ASSERT_TRUE(r.identified) << (r.problems.empty() ? "" : r.problems[0]);
  EXPECT_TRUE(r.consistent);
  EXPECT_NEAR(r.offsets(1), sc.imu.mounting(1), kTarget);  // the target
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.offsets(k), sc.imu.mounting(k), kTarget) << "offset " << k;
    EXPECT_NEAR(r.offsets(k), truth(k), 4.0 * r.se_offsets(k)) << "offset " << k;
  }
  // The bias drifts (random walk 2e-4 rad/s/sqrt(s) over 80 s): within 4 standard errors of
  // the scenario's initial bias, which the random walk's share of the error covers.
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(r.gyro_bias(k), sc.imu.gyro_bias(k), 4.0 * r.se_gyro_bias(k)) << "bias " << k;
}

TEST(MountingRecording, ChiSquareRejectsARecordingWhoseMountingMoved) {
  lpv_tracker::io::Scenario sc = load("config/calibration/record_mounting.yaml");
  const LoopRun before = run(sc);
  sc.imu.mounting(1) += 0.3 * kPi / 180.0;  // the IMU knocked by 0.3 deg in the second turn
  const LoopRun after = run(sc);
  lc::ImuRecording spliced = before.recording;
  for (std::size_t k = 0; k < spliced.time.size(); ++k)
    if (spliced.time[k] >= 63.0) spliced.samples[k] = after.recording.samples[k];
  const lc::MountingResult r = lc::calibrate_mounting(spliced, windows(), options());
  std::printf("moved mounting: chi-square accel %.1f (bound %.2f, %d dof)\n", r.accel_chi_square,
              r.accel_chi_square_bound, r.accel_dof);
  EXPECT_FALSE(r.consistent);
  EXPECT_GT(r.accel_chi_square, r.accel_chi_square_bound);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("window 4"), std::string::npos) << r.warnings[0];
}

TEST(MountingRecording, CalibrationRemovesThePitchBiasOnPaperRamps) {
  const lpv_tracker::io::Scenario rec_sc = load("config/calibration/record_mounting.yaml");
  const lc::MountingResult r =
      lc::calibrate_mounting(run(rec_sc).recording, windows(), options());
  ASSERT_TRUE(r.identified);
  lpv_tracker::io::Scenario ramps = load("config/scenarios/paper_ramps.yaml");
  const sim::ImuParams aligned_imu = ramps.imu;
  ramps.imu.mounting = rec_sc.imu.mounting;  // the same mounted IMU on the paper's run
  ramps.imu.gyro_bias = rec_sc.imu.gyro_bias;
  const LoopRun raw = run(ramps);
  const LoopRun calibrated =
      run(ramps, lpv_tracker::ImuCorrection<double>::from_offsets(r.offsets, r.gyro_bias));
  ramps.imu = aligned_imu;
  ramps.imu.gyro_bias = rec_sc.imu.gyro_bias;
  const LoopRun aligned = run(ramps);
  std::printf(
      "paper_ramps Kalman pitch error mean / RMS [deg]: mounted %.3f / %.3f, calibrated %.3f / "
      "%.3f, aligned IMU %.3f / %.3f\n",
      deg(raw.mean_error), deg(raw.rmse), deg(calibrated.mean_error), deg(calibrated.rmse),
      deg(aligned.mean_error), deg(aligned.rmse));
  EXPECT_GT(raw.mean_error - aligned.mean_error, 1.5 * kPi / 180.0);  // ~2 deg passes through
  EXPECT_NEAR(calibrated.mean_error, aligned.mean_error, kTarget);
  EXPECT_LT(calibrated.rmse, raw.rmse);
}

}  // namespace
