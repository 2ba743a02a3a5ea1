// The closed loop of docs/design.md section 1 on the ODE plant, one control period per step():
//   reference -> tilt compensation -> error model -> controller -> wheel speeds -> plant
//   -> IMU -> pitch fusion -> back into tilt compensation.
// The accelerometer-only, gyro-only, Kalman and inclination estimators all run side by side on
// every IMU sample (so a trace can compare them); the one chosen in the options feeds the
// controller. The inclination filter gets the wheel encoder rates read with each sample.
// It is built through the wiring layer (wiring.hpp, plant_rig.hpp), as lpv_sim and the ROS nodes
// are; it has no I/O of its own.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "lpv_tracker/tilt_compensation.hpp"
#include "lpv_tracker/tracking_controller.hpp"

namespace lpv_tracker {
namespace sim {

struct ClosedLoopOptions {
  ControllerKind controller = ControllerKind::lpv;
  /// lpv: the schedule K0 + p K1; linear: K0 is the fixed gain (K1 must be zero).
  GainSchedule<double> gains{};
  NonlinearControllerConfig<double> nonlinear{};
  TiltCompensationMode tilt_mode = TiltCompensationMode::feedforward_only;
  EstimatorKind estimator = EstimatorKind::kalman;
  PoseSource pose_source = PoseSource::truth;
  /// The pitch filter, eqs. (23)-(25) (q, R, initial state).
  KalmanPitchConfig<double> kalman{};
  /// The IMU's calibrated mounting and gyro bias (lpv_sim --calibration with a mounting block):
  /// the estimators rotate every sample by it (EstimatorSpec::imu_correction).
  ImuCorrection<double> imu_correction{};
  /// The odometry-aided inclination filter (inclination_filter.hpp); its imu_position and
  /// axle_height are taken from the scenario (imu.position, the robot's wheel radius).
  InclinationFilterConfig<double> inclination{};
  /// Feed the inclination filter the plant's wheel encoder rates (read with each IMU sample);
  /// false: it runs without odometry (the plain roll/pitch filter).
  bool inclination_odometry = true;
  /// The robot starts at rest on known ground: the Kalman and gyro-only estimators start from
  /// its true initial pitch instead of the first accelerometer sample (which, taken as the
  /// robot starts to move, is off by the start-up acceleration: ~17 deg on paper_ramps).
  bool estimators_start_at_known_pitch = true;
  /// IMU dropout [s], longer than the IMU period: a longer spacing between samples is a gap
  /// (ImuSampleTiming) that the estimators coast through: the Kalman pitch is held with a
  /// growing variance (KalmanPitchFilter::coast(), kalman.coast_pitch_rate_std), the gyro-only
  /// pitch is held, and the returning sample's rate covers one IMU period only. During the gap
  /// the controller keeps the last pitch.
  double imu_gap_timeout = 0.05;
  /// Tilt-compensation clamp, eq. (11) [rad], in (0, pi/2).
  double max_tilt = 1.0471975511965976;  // 60 deg
  /// The command's omega is the body z rate psi' cos(theta_hat) / cos(phi_hat) (body_rate.hpp),
  /// and the tilt-corrected odometry turns by dg cos(phi_hat) / cos(theta_hat); phi_hat is the
  /// plant's roll with the truth estimator, the inclination filter's roll with that one, else
  /// 0 (the other estimators give pitch only). false: the
  /// paper's psi' = omega (the default, as TiltCompensationConfig).
  bool body_rate = false;
  /// The LPV polytope [m/s] against which `outside_polytope` is judged (for every controller).
  double polytope_min = 0.2;
  double polytope_max = 0.5;
  /// The controller side's model of the wheels: wheel radius and track [m] used to turn the
  /// command into wheel speeds, by the odometry and as the inclination filter's axle height;
  /// 0 = the plant's (the scenario's robot). A physics campaign sets the nominal robot's while
  /// the plant's robot is perturbed (lpv_sim --model-wheel-radius / --model-track).
  double model_wheel_radius = 0;
  double model_track = 0;
  /// The slope speed governor (slope_governor.hpp) with the scenario's `governor` config
  /// time-scales the reference from theta_hat; off by default (lpv_sim --governor).
  bool governor = false;
  /// Compensate (eq. 11), schedule and convert the body rate with the slope under the driven
  /// wheels: theta_hat recorded half the wheel-caster distance back along the wheel odometry
  /// (wheel_slope.hpp) instead of theta_hat itself (false, the paper's chassis pitch).
  bool wheel_slope = false;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;

  /// The controller part as the wiring layer takes it (make_controller), and back.
  ControllerSpec controller_spec() const;
  void set_controller(const ControllerSpec& spec);
};

/// One row of trace.csv (docs/outputs.md), SI units.
struct TraceRow {
  double t = 0;
  double x = 0, y = 0, z = 0, psi = 0;
  double theta_true = 0, theta_hat = 0, bias_hat = 0, bias_true = 0;
  double theta_kf = 0, theta_accel = 0, theta_gyro = 0;
  double roll_true = 0, theta_incl = 0, roll_incl = 0;  ///< plant roll, inclination filter [rad]
  double x_r = 0, y_r = 0, psi_r = 0;
  double v_r0 = 0, v_r = 0, omega_r = 0;
  double v_cmd = 0, omega_cmd = 0;
  double e1 = 0, e2 = 0, e3 = 0;
  double p = 0;
  double ground_speed = 0;
  double wheel_left = 0, wheel_right = 0;
  std::uint32_t status = 0;
  bool param_clamped = false, tilt_clamped = false, outside_polytope = false, push_active = false;
  bool incl_slip = false;  ///< the inclination filter flagged wheel slip in this period
};

/// The column names of TraceRow, in order, and one row as CSV text (for writers). Numbers are
/// written as printf's "%.9g" (docs/outputs.md).
const std::vector<std::string>& trace_columns();
void append_csv(const TraceRow& row, std::string& out);
/// imu.csv (docs/outputs.md): its header line, and one measured sample as a row ("%.9g").
const char* imu_csv_header();
void append_imu_csv(const StampedImuSample& sample, std::string& out);

class ClosedLoop {
 public:
  /// Validates both (std::invalid_argument) and builds the plant with the robot at the
  /// reference start plus scenario.initial_offset.
  ClosedLoop(const io::Scenario& scenario, const ClosedLoopOptions& options);
  ~ClosedLoop();
  ClosedLoop(ClosedLoop&&) noexcept;
  ClosedLoop& operator=(ClosedLoop&&) noexcept;

  /// One control period: sense, estimate, control, actuate, then advance the plant by
  /// control_dt. Returns the row describing the instant before the advance. Throws
  /// PhysicsBlowUp when the physics diverges.
  const TraceRow& step();

  /// IMU gaps longer than options().imu_gap_timeout met so far (dropouts coasted through).
  std::uint64_t imu_gaps() const noexcept;
  /// The IMU samples consumed by the last step() (the estimators saw them in this order).
  const std::vector<StampedImuSample>& last_imu_samples() const noexcept;

  double time() const noexcept;      ///< plant time [s]
  double duration() const noexcept;  ///< scenario duration (or the reference's) [s]
  bool finished() const noexcept;    ///< time() >= duration()
  std::uint64_t steps() const noexcept;
  const Plant& plant() const noexcept;
  const io::Scenario& scenario() const noexcept;
  const ClosedLoopOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace lpv_tracker
