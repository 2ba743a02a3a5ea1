// Known-noise IMU recordings for the calibration tests.
//
// "Tilt table": the IMU pitches about its own centre (no linear acceleration), so the
// accelerometer sees gravity only and every noise term is known:
//   theta(t) = A sin(0.5 t) + 0.5 A sin(1.3 t + 0.4)                     [rad]
//   specific force = (g sin theta, 0, g cos theta) + N(0, sigma_a^2 I)   [m/s^2]
//   paper-sign rate = (theta_k - theta_k-1) / Ts + b_k + N(0, sigma_g^2) (the exact mean rate
//   over the sample, as a boxcar-filtered gyro reports), FLU gyro y = -(paper-sign rate),
//   b_k+1 = b_k + w sqrt(Ts) N(0, 1).
// Then the filter's model (eqs. 23-25) is exact: Q00 = Ts^2 sigma_g^2 = q Ts^2 / 2 and
// Q11 = w^2 Ts = q Ts with w = sqrt(2) sigma_g, i.e. true q = 2 sigma_g^2, and
// R = Var(theta_a - theta) = (sigma_a / g)^2 to first order in sigma_a / g (the test also
// checks this against the empirical variance of theta_a - theta from the truth).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/pitch_calibration.hpp"

namespace lpv_tracker {
namespace calibration {
namespace test {

constexpr double kGravity = 9.81;  // [m/s^2]

struct TiltTable {
  double rate_hz = 100.0;         ///< [Hz]
  double duration = 60.0;         ///< [s]
  double amplitude = 0.3;         ///< A [rad]
  double accel_noise_std = 0.1;   ///< sigma_a [m/s^2] -> R = 1.04e-4 rad^2
  double gyro_noise_std = 5e-4;   ///< sigma_g [rad/s] -> q = 5e-7
  double initial_bias = 0.02;     ///< b_0, paper sign [rad/s]
  bool matched_bias_walk = true;  ///< w = sqrt(2) sigma_g (else w = bias_walk)
  double bias_walk = 0.0;         ///< [rad/s/sqrt(s)] when not matched
  std::uint64_t seed = 1;

  double true_r() const { return accel_noise_std * accel_noise_std / (kGravity * kGravity); }
  double true_q() const { return 2.0 * gyro_noise_std * gyro_noise_std; }
  double walk() const { return matched_bias_walk ? std::sqrt(2.0) * gyro_noise_std : bias_walk; }
};

struct Synthetic {
  ImuRecording recording;
  std::vector<double> theta;      ///< true pitch at each sample [rad]
  std::vector<double> bias_next;  ///< true bias of sample k + 1 (the filter's state) [rad/s]
  double empirical_r = 0.0;       ///< Var(theta_a - theta) from the truth [rad^2]
};

inline Synthetic make_tilt_table(const TiltTable& c) {
  Synthetic s;
  const double Ts = 1.0 / c.rate_hz;
  const std::size_t n = std::size_t(std::lround(c.duration * c.rate_hz)) + 1;
  std::mt19937_64 rng(c.seed);
  std::normal_distribution<double> N(0.0, 1.0);
  auto theta_at = [&](double t) {
    return c.amplitude * std::sin(0.5 * t) + 0.5 * c.amplitude * std::sin(1.3 * t + 0.4);
  };
  s.recording.file = "tilt_table(seed " + std::to_string(c.seed) + ")";
  s.recording.period = Ts;
  double b = c.initial_bias;
  double prev = theta_at(0.0);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = double(k) * Ts;
    const double th = theta_at(t);
    ImuSample<double> m;
    m.specific_force = {kGravity * std::sin(th) + c.accel_noise_std * N(rng),
                        c.accel_noise_std * N(rng),
                        kGravity * std::cos(th) + c.accel_noise_std * N(rng)};
    const double rate = k == 0 ? 0.0 : (th - prev) / Ts;
    m.angular_rate = {0.0, -(rate + b + c.gyro_noise_std * N(rng)), 0.0};
    prev = th;
    b += c.walk() * std::sqrt(Ts) * N(rng);
    s.recording.time.push_back(t);
    s.recording.samples.push_back(m);
    s.theta.push_back(th);
    s.bias_next.push_back(b);
    const double e = accelerometer_pitch(m.specific_force) - th;
    sum += e;
    sum2 += e * e;
  }
  s.empirical_r = sum2 / double(n) - (sum / double(n)) * (sum / double(n));
  return s;
}

/// RMS of (filter pitch - true pitch) over samples 1..n-1 [rad].
inline double pitch_rmse(const ImuRecording& rec, const std::vector<double>& theta,
                         const KalmanPitchConfig<double>& cfg) {
  const std::vector<PitchEstimate<double>> est = run_filter(rec, cfg);
  double s = 0.0;
  for (std::size_t k = 1; k < est.size(); ++k) s += std::pow(est[k].pitch - theta[k], 2);
  return std::sqrt(s / double(est.size() - 1));
}

}  // namespace test
}  // namespace calibration
}  // namespace lpv_tracker
