// Calibration on ODE-plant recordings (src/sim/plant.cpp): the default robot on a uniform slope with
// the ImuModel, noise known. The truth is well-defined because the robot does not accelerate:
// it stands still, or drives at constant wheel speed along the slope (the first seconds, the
// speed-up, are cut). R's truth is the empirical Var(theta_a - theta_true) from the plant's
// pitch at each sample time (it also holds the chassis' small vibrations), the bias's is the
// ImuModel's, and the gyro is matched (walk = sqrt(2) sigma_g) so q = 2 sigma_g^2 exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/io/robot_file.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"

namespace lc = lpv_tracker::calibration;
namespace sim = lpv_tracker::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRelTolR = 0.15;      // R within 15% of the empirical truth
constexpr double kAbsTolBias = 0.002;  // b_0 within 0.002 rad/s or 10%
constexpr double kRmseSlack = 1.05;    // calibrated RMSE <= 1.05 x RMSE with the true values

struct SimRecording {
  lc::ImuRecording recording;
  std::vector<double> theta;  // plant pitch at each sample [rad]
  double empirical_r = 0.0;   // Var(theta_a - theta) [rad^2]
  double bias0 = 0.0;         // paper-sign gyro bias of the first kept sample [rad/s]
  sim::ImuParams imu;
};

// The robot on a `slope_deg` plane along +x, wheel speed targets `wheel_speed` [rad/s], for
// `duration` [s]; samples before `skip` [s] are dropped.
SimRecording record(double slope_deg, double wheel_speed, double duration, double skip,
                    std::uint64_t seed) {
  const sim::RobotParams robot = lpv_tracker::io::load_robot_file(
      std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml");
  sim::Terrain terrain;
  sim::TerrainStrip strip;
  strip.start = {-1.0, 0.0, 0.0};
  strip.width = 2.0;
  strip.sections = {{12.0, slope_deg * kPi / 180.0, 1.0}};
  terrain.strips.push_back(strip);
  sim::PlantConfig pc;
  sim::Plant plant(robot, terrain, pc, {0.0, 0.0, 0.0}, seed);

  SimRecording out;
  out.imu.rate_hz = 100.0;
  out.imu.accel_noise_std = 0.1;  // [m/s^2] -> R ~ 1.04e-4 rad^2
  out.imu.gyro_noise_std = 5e-4;  // [rad/s] -> q = 5e-7
  out.imu.gyro_bias_random_walk = std::sqrt(2.0) * out.imu.gyro_noise_std;
  out.imu.gyro_bias = {0.0, -0.02, 0.0};  // paper sign +0.02 rad/s
  sim::ImuModel imu(out.imu, pc.gravity, seed + 17);
  plant.set_wheel_speed_targets(wheel_speed, wheel_speed);
  out.recording.file = "plant(seed " + std::to_string(seed) + ")";
  double sum = 0.0, sum2 = 0.0;
  bool first = true;
  while (plant.time() < duration - 1e-9) {
    plant.step(0.01, &imu);  // one IMU period: the sample ends at the plant's time
    while (imu.has_sample()) {
      const sim::StampedImuSample s = imu.pop();
      if (s.time < skip) continue;
      if (first) out.bias0 = -s.gyro_bias.y();
      first = false;
      out.recording.time.push_back(s.time);
      out.recording.samples.push_back(s.measured);
      const double th = plant.state().pitch;
      out.theta.push_back(th);
      const double e = lpv_tracker::accelerometer_pitch(s.measured.specific_force) - th;
      sum += e;
      sum2 += e * e;
    }
  }
  const double n = double(out.theta.size());
  out.empirical_r = sum2 / n - (sum / n) * (sum / n);
  lc::check_recording(out.recording);
  return out;
}

double rmse(const SimRecording& s, const lpv_tracker::KalmanPitchConfig<double>& cfg) {
  const auto est = lc::run_filter(s.recording, cfg);
  double acc = 0.0;
  for (std::size_t k = 1; k < est.size(); ++k) acc += std::pow(est[k].pitch - s.theta[k], 2);
  return std::sqrt(acc / double(est.size() - 1));
}

void check_calibration(const SimRecording& s, const char* what) {
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(s.recording);
  const double true_q = 2.0 * s.imu.gyro_noise_std * s.imu.gyro_noise_std;
  SCOPED_TRACE(std::string(what) + ": R " + std::to_string(r.r) + " (truth " +
               std::to_string(s.empirical_r) + "), q " + std::to_string(r.q) + " (truth " +
               std::to_string(true_q) + "), b0 " + std::to_string(r.initial_bias) + " (truth " +
               std::to_string(s.bias0) + ")");
  std::printf(
      "%s: R %.4g (empirical %.4g, (sigma_a/g)^2 %.4g), q %.4g (2 sigma_g^2 %.4g), "
      "b0 %.5f (truth %.5f) rad/s, NIS %.4f, Ljung-Box %.1f (bound %.1f), %.0f ms\n",
      what, r.r, s.empirical_r, std::pow(s.imu.accel_noise_std / 9.81, 2), r.q, true_q,
      r.initial_bias, s.bias0, r.nis_mean, r.ljung_box, r.ljung_box_bound, 1e3 * r.wall_time_s);
  EXPECT_TRUE(r.identified);
  EXPECT_NEAR(r.r / s.empirical_r, 1.0, kRelTolR);
  EXPECT_NEAR(r.initial_bias, s.bias0, std::max(kAbsTolBias, 0.1 * std::fabs(s.bias0)));

  lpv_tracker::KalmanPitchConfig<double> truth;
  truth.r = s.empirical_r;
  truth.q = true_q;
  truth.initial_bias = s.bias0;
  const lpv_tracker::KalmanPitchConfig<double> paper;  // q = 0.01, R = 4e-4, b_0 = 0
  const double cal = rmse(s, r.apply_to({}));
  const double tru = rmse(s, truth);
  const double pap = rmse(s, paper);
  std::printf("%s: pitch RMSE calibrated %.5f, true %.5f, paper defaults %.5f rad\n", what, cal,
              tru, pap);
  EXPECT_LE(cal, kRmseSlack * tru);
  EXPECT_LT(cal, pap);
}

}  // namespace

TEST(SimRecording, RobotAtRestOnASlope) {
  for (std::uint64_t seed : {3u, 4u}) {
    const SimRecording s = record(20.0, 0.0, 40.0, 1.0, seed);
    check_calibration(s, ("at rest on 20 deg, seed " + std::to_string(seed)).c_str());
  }
}

TEST(SimRecording, ConstantSpeedUpASlope) {
  // 0.2 m/s up a 10 deg slope for 30 s (6 m); the first 3 s (start-up) are cut.
  const sim::RobotParams robot = lpv_tracker::io::load_robot_file(
      std::string(LPV_TRACKER_SOURCE_DIR) + "/config/robots/default.yaml");
  const SimRecording s = record(10.0, 0.2 / robot.wheel_radius, 30.0, 3.0, 5);
  check_calibration(s, "0.2 m/s up 10 deg");
}
