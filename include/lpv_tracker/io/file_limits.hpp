// The documented bounds of every robot- and scenario-file value that drives work, memory or the
// ODE plant, checked by the loaders (robot_file.cpp, scenario_file.cpp) with "FILE: KEY: reason"
// and listed in docs/outputs.md ("Bounds of the robot and scenario files").
//
// Work bounds keep a run finite and its outputs below about 1 GB: at most kMaxPhysicsSteps
// physics steps (~1 min to ~3 min of CPU here), kMaxControlSteps trace rows (~400 B each) and
// kMaxImuSamples imu.csv rows (~80 B each).
//
// Robot bounds are "what ODE handles", with margin. Found by experiment on Debian's libode
// (double precision, assertions on) with the default robot, one value changed at a time and
// 2 s driven: ODE aborts (assertion "!bSafeNormalize4Fault" in dxNormalize4) for a track of
// 1e8 m, a chassis extent of 1e150 m, every length scaled by 1e-160, and a chassis or wheel
// mass of 1e300 kg or 1e-200 kg; masses below 0.01 kg already print "LCP internal error", and
// lengths scaled by 1e-6 blow up in the first step. The bounds below sit 4 to 6 decades inside
// the aborting values.
#pragma once

namespace lpv_tracker {
namespace io {
namespace limits {

/// An accepted closed interval [lo, hi] of a file value, with its unit for the messages.
struct Range {
  double lo;
  double hi;
  const char* unit;
};

// --- Scenario: run length and rates.
inline constexpr Range kDuration{1e-3, 3600.0, "[s]"};      ///< duration (and --duration)
inline constexpr Range kPhysicsDt{1e-5, 0.05, "[s]"};       ///< rates.physics_dt
inline constexpr Range kControlDt{1e-4, 1.0, "[s]"};        ///< rates.control_dt
inline constexpr double kMaxControlRatio = 1000.0;          ///< control_dt / physics_dt
inline constexpr double kMaxPhysicsSteps = 2e7;             ///< duration / physics_dt
inline constexpr double kMaxControlSteps = 2e6;             ///< duration / control_dt
inline constexpr Range kImuRate{1.0, 10000.0, "[Hz]"};      ///< imu.rate_hz
inline constexpr double kMaxImuSamples = 4e6;               ///< duration * imu.rate_hz

// --- Scenario: reference trajectory.
inline constexpr double kMaxSegments = 1000;                    ///< reference.segments
inline constexpr Range kSegmentLength{1e-3, 1e4, "[m]"};        ///< line length
inline constexpr Range kArcRadius{1e-2, 1e4, "[m]"};            ///< arc radius
inline constexpr Range kArcAngleDeg{-3600.0, 3600.0, "[deg]"};  ///< arc angle_deg
inline constexpr Range kSpeed{1e-3, 10.0, "[m/s]"};             ///< v_r0
inline constexpr Range kSpeedTransition{0.0, 60.0, "[s]"};      ///< speed_transition_time
inline constexpr Range kPosition{-1e5, 1e5, "[m]"};  ///< reference.start, terrain starts, x, y
inline constexpr Range kOffset{-100.0, 100.0, "[m]"};           ///< initial_offset.x, .y

// --- Scenario: terrain (every section is an ODE box, collided every physics step).
inline constexpr double kMaxStrips = 100;                     ///< terrain.strips
inline constexpr double kMaxSections = 200;                   ///< sections of all strips
inline constexpr Range kSectionLength{1e-3, 1e4, "[m]"};      ///< sections[].length
inline constexpr Range kStripWidth{1e-2, 1e4, "[m]"};         ///< strips[].width
inline constexpr Range kFriction{0.0, 100.0, "[-]"};          ///< every friction coefficient
// terrain.heightfield (one ODE heightfield; at most 250 000 samples, height_grid_file.hpp).
inline constexpr Range kHeightfieldCell{1e-3, 100.0, "[m]"};   ///< heightfield.cell
inline constexpr Range kTerrainHeight{0.0, 1000.0, "[m]"};     ///< every heightfield height
inline constexpr Range kHeightScale{1e-6, 1000.0, "[m]"};      ///< heightfield.height_scale
inline constexpr Range kMaxSlopeDeg{0.1, 59.9, "[deg]"};       ///< heightfield.max_slope_deg

// --- Scenario: IMU, disturbances, faults.
inline constexpr Range kImuLever{-10.0, 10.0, "[m]"};             ///< imu.position
inline constexpr Range kImuMountingDeg{-180.0, 180.0, "[deg]"};  ///< imu.mounting_deg
inline constexpr Range kAccelNoise{0.0, 100.0, "[m/s^2]"};        ///< accel noise std and bias
inline constexpr Range kGyroNoise{0.0, 10.0, "[rad/s]"};          ///< gyro noise std and bias
inline constexpr Range kGyroRandomWalk{0.0, 1.0, "[rad/s/sqrt(s)]"};
inline constexpr double kMaxDisturbances = 1000;                  ///< disturbances
inline constexpr double kMaxFaults = 1000;                        ///< faults
inline constexpr Range kForce{-1e5, 1e5, "[N]"};                  ///< force components
inline constexpr Range kImpulse{-1e4, 1e4, "[N s]"};              ///< impulse components
inline constexpr Range kBodyPoint{-100.0, 100.0, "[m]"};          ///< disturbance point
inline constexpr Range kSpikeRate{0.0, 10000.0, "[1/s]"};         ///< accel_spike rate_hz
inline constexpr Range kSpikeMagnitude{-1e4, 1e4, "[m/s^2]"};     ///< accel_spike magnitude

// --- Robot: what ODE handles (see above).
inline constexpr Range kChassisMass{0.1, 1e4, "[kg]"};
inline constexpr Range kWheelMass{1e-3, 1e3, "[kg]"};
inline constexpr Range kChassisExtent{1e-3, 100.0, "[m]"};   ///< chassis.size components
inline constexpr Range kBodyOffset{-100.0, 100.0, "[m]"};    ///< chassis.center/com, caster x, y
inline constexpr Range kWheelRadius{5e-3, 10.0, "[m]"};
inline constexpr Range kWheelWidth{1e-3, 10.0, "[m]"};
inline constexpr Range kTrack{1e-2, 100.0, "[m]"};
inline constexpr Range kCasterRadius{1e-3, 10.0, "[m]"};
inline constexpr Range kMaxTorque{1e-6, 1e5, "[N m]"};
inline constexpr Range kMaxWheelSpeed{1e-3, 1e4, "[rad/s]"};
inline constexpr Range kMaxWheelAcceleration{1e-3, 1e6, "[rad/s^2]"};
inline constexpr Range kContactStiffness{1.0, 1e10, "[N/m]"};
inline constexpr Range kContactDamping{1e-3, 1e8, "[N s/m]"};

}  // namespace limits
}  // namespace io
}  // namespace lpv_tracker
