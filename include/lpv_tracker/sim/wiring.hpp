// The wiring layer: the one place that turns the user's choices (command-line options of
// lpv_sim, parameters of the ROS controller node, ClosedLoopOptions) into a controller and
// pitch estimators. sim::ClosedLoop, lpv_sim and both ROS nodes build through it (the plant side
// is plant_rig.hpp), so they cannot drift apart.
//
// Names are parsed into enums once, when the options are read; the per-step code only sees enums.
// Library lpv_tracker_wiring (io loaders, no ODE, no ROS).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/imu_mounting.hpp"
#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/inclination_filter.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/tilt_compensation.hpp"
#include "lpv_tracker/tracking_controller.hpp"

namespace lpv_tracker {
namespace sim {

enum class ControllerKind { lpv, nonlinear, linear };
enum class EstimatorKind { kalman, accelerometer, gyro, truth, inclination };
enum class PoseSource { truth, odometry, odometry_tilt };

/// The names of the command line and the ROS parameters: lpv|nonlinear|linear,
/// kf|accel|gyro|truth|inclination, truth|odometry|odometry-tilt, feedforward|whole|off.
const char* to_string(ControllerKind k) noexcept;
const char* to_string(EstimatorKind k) noexcept;
const char* to_string(PoseSource k) noexcept;
const char* to_string(TiltCompensationMode m) noexcept;

/// A bad setting or file. option() names the setting as lpv_sim and the ROS nodes call it
/// without prefix ("gains", "polytope_gains", "controller", "imu_gap_timeout", ...); what() is
/// the reason, starting with the file name when a file is at fault.
class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string option, const std::string& reason)
      : std::invalid_argument(reason), option_(std::move(option)) {}
  const std::string& option() const noexcept { return option_; }

 private:
  std::string option_;
};

/// Inverse of to_string(); SpecError("controller" / "estimator" / "pose_source" / "tilt_mode")
/// listing the choices for any other name.
ControllerKind parse_controller_kind(const std::string& name);
EstimatorKind parse_estimator_kind(const std::string& name);
PoseSource parse_pose_source(const std::string& name);
TiltCompensationMode parse_tilt_mode(const std::string& name);

// --- controller -----------------------------------------------------------------------------

/// The shipped gain files (config/gains/): paper.yaml for lpv (and nonlinear, which has none),
/// linear.yaml for linear; the polytope of the non-LPV controllers defaults to paper.yaml's.
std::string default_gain_file(ControllerKind kind);
std::string default_polytope_gain_file();

/// What the user chose. Empty file names mean the defaults above.
struct ControllerChoice {
  ControllerKind kind = ControllerKind::lpv;
  std::string gains;           ///< gain file (lpv, linear); unused by nonlinear
  std::string polytope_gains;  ///< its [p_min, p_max] is the polytope of nonlinear and linear
  bool allow_unverified_gains = false;
  NonlinearControllerConfig<double> nonlinear{};
  TiltCompensationConfig<double> tilt{};
};

/// A controller ready to build: gains loaded, polytope looked up.
struct ControllerSpec {
  ControllerKind kind = ControllerKind::lpv;
  /// lpv: the schedule K0 + p K1; linear: K0 is the fixed gain (K1 must be zero).
  GainSchedule<double> gains{};
  NonlinearControllerConfig<double> nonlinear{};
  TiltCompensationConfig<double> tilt{};
  std::string gains_file;  ///< where gains came from (empty: nonlinear, or not from a file)
  /// The LPV polytope [m/s] against which `outside_polytope` is judged, for every controller:
  /// the LPV gain's own scheduling range, else the polytope gain file's.
  double polytope_min = 0.2;
  double polytope_max = 0.5;

  /// Throws SpecError("gains") when K1 is not zero for linear, std::invalid_argument naming the
  /// field otherwise.
  void validate() const;
};

/// Loads the files of `choice` (io::load_gain_file, re-verified unless allow_unverified_gains):
/// SpecError("gains" or "polytope_gains") with the loader's message.
ControllerSpec load_controller_spec(const ControllerChoice& choice);

/// Validates spec and builds its controller.
std::unique_ptr<TrackingController<double>> make_controller(const ControllerSpec& spec);

/// The command limits (command_limiter.hpp) that sim::ClosedLoop and the ROS controller core
/// put on the controller's command: SpecError("command_limits") naming the bad field.
CommandLimiter<double> make_command_limiter(const CommandLimits<double>& limits);

// --- pitch estimators -----------------------------------------------------------------------

/// eq. (25): R = Var(eta_a); for white accelerometer noise sigma_a [m/s^2],
/// Var(theta_a) ~ (sigma_a / g)^2 [rad^2], with g = 9.81 m/s^2 and at least 1e-8 rad^2.
double kalman_r_from_accel_noise(double accel_noise_std) noexcept;

struct EstimatorSpec {
  /// The Kalman filter (q, R, initial bias, gate, coasting); its initial pitch is set below.
  KalmanPitchConfig<double> kalman{};
  /// A known initial pitch [rad] (the robot starts at rest on known ground): the Kalman and
  /// gyro-only estimators start from it. Without: the gyro-only estimator starts from the first
  /// accelerometer sample, the Kalman filter as `kalman` says (by default from that sample too).
  std::optional<double> initial_pitch;
  /// A calibrated IMU mounting and gyro bias (io::MountingCalibration::correction(), from
  /// lpv_calibrate --fit mounting): every sample is taken into the body's axes with it before
  /// any estimator sees it. Identity by default.
  ImuCorrection<double> imu_correction{};
  /// The odometry-aided inclination filter (inclination_filter.hpp); with initial_pitch it
  /// starts from that pitch and initial_roll (default 0) instead of the first sample.
  InclinationFilterConfig<double> inclination{};
  std::optional<double> initial_roll;
};

/// The estimators of docs/design.md sections 3.8 and 3.11, run side by side on every IMU sample.
struct Estimators {
  KalmanPitchFilter<double> kalman;
  AccelerometerPitch<double> accel;
  GyroPitch<double> gyro;
  InclinationFilter<double> inclination;
  ImuCorrection<double> correction{};  ///< applied to every sample first (EstimatorSpec)

  /// One IMU sample with its timing (ImuSampleTiming::next) and the wheel odometry of its time
  /// (OdometrySample::valid false: none): the sample is taken into the body's axes by the
  /// calibrated mounting (the one place every estimator's input goes through, the inclination
  /// filter's included), the Kalman and inclination filters coast over a gap, then all take the
  /// sample; only the inclination filter uses the odometry. noexcept, allocation-free.
  void update(const ImuSample<double>& raw, const OdometrySample<double>& odometry,
              const ImuSampleInterval<double>& in) noexcept {
    const ImuSample<double> sample = correction.to_body(raw);
    kalman.coast(in.gap);
    kalman.update(sample, in.dt_rate);  // eqs. (23)-(25)
    accel.update(sample, in.dt);        // eq. (21)
    gyro.update(sample, in.dt_rate);    // eq. (22): held over a gap
    inclination.coast(in.gap);
    inclination.update_with_odometry(sample, odometry, in.dt_rate);
  }
  /// The same without odometry.
  void update(const ImuSample<double>& sample, const ImuSampleInterval<double>& in) noexcept {
    update(sample, OdometrySample<double>{}, in);
  }

  /// The estimate that feeds the controller; nullptr for EstimatorKind::truth.
  const PitchEstimate<double>* selected(EstimatorKind kind) const noexcept {
    switch (kind) {
      case EstimatorKind::kalman:
        return &kalman.estimate();
      case EstimatorKind::accelerometer:
        return &accel.estimate();
      case EstimatorKind::gyro:
        return &gyro.estimate();
      case EstimatorKind::inclination:
        return &inclination.estimate();
      case EstimatorKind::truth:
        break;
    }
    return nullptr;
  }
};

/// Validates and builds the estimators (std::invalid_argument naming the field).
Estimators make_estimators(const EstimatorSpec& spec);

/// The IMU dropout rule (ImuSampleTiming): a spacing longer than gap_timeout [s] is a gap;
/// imu_period [s] is the nominal period until a regular spacing is seen. SpecError
/// ("imu_gap_timeout") unless imu_period < gap_timeout.
ImuSampleTimingConfig<double> imu_timing_config(double gap_timeout, double imu_period);

}  // namespace sim
}  // namespace lpv_tracker
