// IMU model on the simulated chassis. Feed it every physics step (it is a PhysicsStepObserver:
// pass it to Plant::step) and collect samples at its own rate.
//
// Truth, per physics step k at the mount point r (base_link, FLU, axes aligned with base_link):
//   v_m = v_base + w x (R r),   a_k = (v_m,k - v_m,k-1) / dt  (finite difference of the mount
//   point's world velocity; exact for ODE's semi-implicit Euler step),
//   f_k = R_k^T (a_k - g_world)  (specific force: (0, 0, +g) at rest level; a_x = +g sin(theta)
//   when nose up by theta, docs/design.md section 2),   w_k = R_k^T w_world.
// A sample is the mean of f_k and w_k over its period (a boxcar anti-alias filter, as the
// digital low-pass of a MEMS IMU) plus errors:
// The sensor's axes are those of base_link turned by the mounting offsets (roll, pitch, yaw;
// imu_mounting.hpp, R_bs): f and w above are taken into them, f_s = R_bs^T f, w_s = R_bs^T w
// (identity by default; `truth` is in the sensor's axes too). Then
//   accel = f_s + accel_bias + N(0, accel_noise_std^2),
//   gyro  = w_s + b_g + N(0, gyro_noise_std^2),  b_g <- b_g + gyro_bias_random_walk sqrt(T) N(0, 1)
// (per axis, per sample; the bias steps after each sample). Noise from std::mt19937_64(seed)
// and std::normal_distribution, drawn in a fixed order: deterministic for a given seed and
// standard library.
//
// Faults (ImuParams::faults, each with a time window; scenario key `faults`):
//  - dropout: samples whose time lies in [start, start + duration) are never delivered (the
//    averaging and the noise draws go on, so the samples after it are those of a fault-free run);
//  - gyro_bias_step: at `start` the true gyro bias jumps by `vector` [rad/s] (it stays);
//  - accel_spike: `vector` [m/s^2] is added to the measured specific force of one sample: the
//    first sample at or after `start` when rate_hz = 0, else each sample in
//    [start, start + duration) with probability rate_hz * period (a Bernoulli approximation of a
//    Poisson process of rate_hz [1/s]) drawn from a separate generator, so the noise sequence
//    does not change.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace sim {

/// One injected IMU fault (see the header comment).
struct ImuFault {
  enum class Kind { dropout, gyro_bias_step, accel_spike };
  Kind kind = Kind::dropout;
  double start = 0.0;     ///< [s]
  double duration = 0.0;  ///< window [s]: dropout (> 0), accel_spike with rate_hz > 0 (> 0)
  /// gyro_bias_step: bias jump, FLU [rad/s] (y = pitch axis; paper sign = -y);
  /// accel_spike: added specific force, FLU [m/s^2].
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();
  double rate_hz = 0.0;  ///< accel_spike: spikes per second in the window; 0 = one spike [1/s]

  double end() const noexcept { return start + duration; }  ///< [s]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("ImuFault." + field + ": " + why);
    };
    if (!std::isfinite(start) || start < 0.0) bad("start", "must be finite and >= 0 [s]");
    if (!std::isfinite(duration) || duration < 0.0) bad("duration", "must be finite and >= 0 [s]");
    if (!vector.allFinite()) bad("vector", "must be finite");
    if (!std::isfinite(rate_hz) || rate_hz < 0.0) bad("rate_hz", "must be finite and >= 0 [1/s]");
    if (kind == Kind::dropout && !(duration > 0.0)) bad("duration", "a dropout needs > 0 [s]");
    if (kind == Kind::accel_spike && rate_hz > 0.0 && !(duration > 0.0))
      bad("duration", "spikes at a rate need a window > 0 [s]");
  }
};

struct ImuParams {
  double rate_hz = 100.0;                                ///< sample rate [Hz]
  Eigen::Vector3d position = {0.10, 0.0, 0.11};          ///< mount point in base_link [m]
  /// Mounting offsets (roll, pitch, yaw) of the sensor's axes relative to base_link [rad]
  /// (imu_mounting.hpp); zero: aligned.
  Eigen::Vector3d mounting = Eigen::Vector3d::Zero();
  double accel_noise_std = 0.05;                         ///< white, per sample [m/s^2]
  double gyro_noise_std = 0.002;                         ///< white, per sample [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< constant [m/s^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< initial gyro bias [rad/s]
  double gyro_bias_random_walk = 0.0;                    ///< [rad/s/sqrt(s)]
  std::vector<ImuFault> faults;                          ///< injected faults (none by default)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("ImuParams." + field + ": " + why);
    };
    if (!std::isfinite(rate_hz) || rate_hz <= 0.0) bad("rate_hz", "must be finite and > 0 [Hz]");
    if (!position.allFinite()) bad("position", "must be finite [m]");
    if (!mounting.allFinite() || mounting.cwiseAbs().maxCoeff() > 3.14159265358979323846)
      bad("mounting", "must be finite, each offset in [-pi, pi] [rad]");
    if (!std::isfinite(accel_noise_std) || accel_noise_std < 0.0)
      bad("accel_noise_std", "must be finite and >= 0 [m/s^2]");
    if (!std::isfinite(gyro_noise_std) || gyro_noise_std < 0.0)
      bad("gyro_noise_std", "must be finite and >= 0 [rad/s]");
    if (!accel_bias.allFinite()) bad("accel_bias", "must be finite [m/s^2]");
    if (!gyro_bias.allFinite()) bad("gyro_bias", "must be finite [rad/s]");
    if (!std::isfinite(gyro_bias_random_walk) || gyro_bias_random_walk < 0.0)
      bad("gyro_bias_random_walk", "must be finite and >= 0 [rad/s/sqrt(s)]");
    for (std::size_t i = 0; i < faults.size(); ++i) {
      try {
        faults[i].validate();
      } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();  // "ImuFault.field: why"
        throw std::invalid_argument("ImuParams.faults[" + std::to_string(i) + "]." + msg.substr(9));
      }
    }
  }
};

struct StampedImuSample {
  double time = 0.0;                                    ///< end of the averaging period [s]
  ImuSample<double> measured;                           ///< what the sensor reports
  ImuSample<double> truth;                              ///< the same without noise and bias
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< true gyro bias in `measured` [rad/s]
  /// The wheel encoders read with the sample (a robot's driver stamps both): hinge rates
  /// relative to the chassis at `time`, + = forward [rad/s] (odometry for the estimators).
  double wheel_left_rate = 0.0;
  double wheel_right_rate = 0.0;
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
  /// Samples withheld by a dropout fault (not counted in samples_produced()).
  std::uint64_t samples_withheld() const noexcept { return withheld_; }
  /// Accelerometer spikes injected so far.
  std::uint64_t spikes_injected() const noexcept { return spikes_; }
  /// Current true gyro bias [rad/s] (applies to the next sample).
  const Eigen::Vector3d& gyro_bias() const noexcept { return bias_; }
  const ImuParams& params() const noexcept { return params_; }
  double period() const noexcept { return period_; }

 private:
  Eigen::Vector3d mount_velocity(const PlantState& s) const noexcept;
  void emit(const PlantState& after) noexcept;
  /// Applies the faults to the sample s about to be emitted; false when it is withheld.
  bool apply_faults(StampedImuSample& s) noexcept;

  ImuParams params_;
  Eigen::Vector3d gravity_;
  Eigen::Matrix3d sensor_from_body_;  ///< R_bs^T of the mounting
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
  std::uint64_t withheld_ = 0;
  std::uint64_t spikes_ = 0;
  std::mt19937_64 fault_rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<bool> fault_done_;  ///< one-shot faults already applied (sized at construction)
  StampedImuSample latest_{};
};

}  // namespace sim
}  // namespace lpv_tracker
