// Umbrella header of the lpv_tracker core (Eigen + std only).
#pragma once

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/control_status.hpp"
#include "lpv_tracker/diff_drive.hpp"
#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/kinematics.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/region_verifier.hpp"
#include "lpv_tracker/tilt_compensation.hpp"
#include "lpv_tracker/tracking_controller.hpp"
#include "lpv_tracker/tracking_error.hpp"
#include "lpv_tracker/types.hpp"
#include "lpv_tracker/wheel_odometry.hpp"
