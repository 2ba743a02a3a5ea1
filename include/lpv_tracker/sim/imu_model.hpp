// IMU model on the simulated chassis. Feed it every physics step (it is a PhysicsStepObserver:
// pass it to Plant::step) and collect samples at its own rate.
//
// Truth, per physics step k at the mount point r (base_link, FLU, axes aligned with base_link):
//   v_m = v_base + w x (R r),   a_k = (v_m,k - v_m,k-1) / dt  (finite difference of the mount
//   point's world velocity; exact for ODE's semi-implicit Euler step),
//   f_k = R_k^T (a_k - g_world)  (specific force: (0, 0, +g) at rest level; a_x = +g sin(theta)
//   when nose up by theta, DESIGN.md section 2),   w_k = R_k^T w_world.
// A sample is the mean of f_k and w_k over its period (a boxcar anti-alias filter, as the
// digital low-pass of a MEMS IMU) plus errors:
//   accel = f + accel_bias + N(0, accel_noise_std^2),
//   gyro  = w + b_g + N(0, gyro_noise_std^2),  b_g <- b_g + gyro_bias_random_walk sqrt(T) N(0, 1)
// (per axis, per sample; the bias steps after each sample). Noise from std::mt19937_64(seed)
// and std::normal_distribution, drawn in a fixed order: deterministic for a given seed and
// standard library.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace sim {

struct ImuParams {
  double rate_hz = 100.0;                                ///< sample rate [Hz]
  Eigen::Vector3d position = {0.10, 0.0, 0.11};          ///< mount point in base_link [m]
  double accel_noise_std = 0.05;                         ///< white, per sample [m/s^2]
  double gyro_noise_std = 0.002;                         ///< white, per sample [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< constant [m/s^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< initial gyro bias [rad/s]
  double gyro_bias_random_walk = 0.0;                    ///< [rad/s/sqrt(s)]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("ImuParams." + field + ": " + why);
    };
    if (!std::isfinite(rate_hz) || rate_hz <= 0.0) bad("rate_hz", "must be finite and > 0 [Hz]");
    if (!position.allFinite()) bad("position", "must be finite [m]");
    if (!std::isfinite(accel_noise_std) || accel_noise_std < 0.0)
      bad("accel_noise_std", "must be finite and >= 0 [m/s^2]");
    if (!std::isfinite(gyro_noise_std) || gyro_noise_std < 0.0)
      bad("gyro_noise_std", "must be finite and >= 0 [rad/s]");
    if (!accel_bias.allFinite()) bad("accel_bias", "must be finite [m/s^2]");
    if (!gyro_bias.allFinite()) bad("gyro_bias", "must be finite [rad/s]");
    if (!std::isfinite(gyro_bias_random_walk) || gyro_bias_random_walk < 0.0)
      bad("gyro_bias_random_walk", "must be finite and >= 0 [rad/s/sqrt(s)]");
  }
};

struct StampedImuSample {
  double time = 0.0;                                    ///< end of the averaging period [s]
  ImuSample<double> measured;                           ///< what the sensor reports
  ImuSample<double> truth;                              ///< the same without noise and bias
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< true gyro bias in `measured` [rad/s]
};

class ImuModel final : public PhysicsStepObserver {
 public:
  static constexpr std::size_t kCapacity = 256;  ///< pending samples kept (oldest dropped)

  /// gravity_world [m/s^2]: the plant's (PlantConfig::gravity). Throws std::invalid_argument.
  ImuModel(const ImuParams& params, const Eigen::Vector3d& gravity_world, std::uint64_t seed);

  void on_physics_step(const PlantState& before, const PlantState& after,
                       double dt) noexcept override;

  bool has_sample() const noexcept { return count_ > 0; }
  std::size_t pending() const noexcept { return count_; }
  /// Removes and returns the oldest pending sample; std::logic_error if none.
  StampedImuSample pop();
  /// The newest sample produced so far (zero sample before the first one).
  const StampedImuSample& latest() const noexcept { return latest_; }
  std::uint64_t samples_produced() const noexcept { return produced_; }
  std::uint64_t samples_dropped() const noexcept { return dropped_; }
  /// Current true gyro bias [rad/s] (applies to the next sample).
  const Eigen::Vector3d& gyro_bias() const noexcept { return bias_; }
  const ImuParams& params() const noexcept { return params_; }
  double period() const noexcept { return period_; }

 private:
  Eigen::Vector3d mount_velocity(const PlantState& s) const noexcept;
  void emit(double time) noexcept;

  ImuParams params_;
  Eigen::Vector3d gravity_;
  double period_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d bias_;
  Eigen::Vector3d sum_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_rate_ = Eigen::Vector3d::Zero();
  double sum_time_ = 0.0;
  std::array<StampedImuSample, kCapacity> ring_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint64_t produced_ = 0;
  std::uint64_t dropped_ = 0;
  StampedImuSample latest_{};
};

}  // namespace sim
}  // namespace lpv_tracker
