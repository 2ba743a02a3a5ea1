# One control step of lpv_tracker_controller (SI units, angles in radians; conventions:
# docs/design.md section 2).
# header.stamp: the odometry stamp the step used; frame_id: the odom frame.
Header header

# Tracking errors of eq. (6) in the pose the controller sees [m, m, rad] (while cmd_vel is zero:
# from the last finite odometry pose).
float64 e1
float64 e2
float64 e3
# Reference at this instant: pose [m, m, rad], base feedforward speed v_r0 [m/s],
# feedforward yaw rate [rad/s], time since the reference started [s].
float64 x_r
float64 y_r
float64 psi_r
float64 v_r0
float64 omega_r
float64 reference_time
# Tilt-compensated feedforward speed, eq. (11) [m/s], and the scheduling parameter used [m/s].
float64 v_r
float64 p
# Command sent on cmd_vel [m/s, rad/s].
float64 v_cmd
float64 omega_cmd
# Pitch fed to the controller (the selected estimator) and the Kalman bias estimate
# (paper sign, eqs. 23-25) [rad, rad/s]; all three estimators, run side by side [rad].
float64 pitch
float64 bias
float64 pitch_kf
float64 pitch_accel
float64 pitch_gyro

# Control status bit mask (ControlFlag, control_status.hpp; fixed values): 1 invalid input,
# 2 parameter clamped, 4 tilt clamped (the controller); 8 velocity limited, 16 acceleration
# limited, 32 jerk limited (the command limits ~linear/x/..., ~angular/z/...). Then the node's
# flags.
uint32 status
bool param_clamped
bool tilt_clamped
bool outside_polytope      # v_r outside [p_min, p_max] of the polytope while the reference runs
bool odom_stale            # no odometry stamped within odom_timeout of now: cmd_vel is zero
bool imu_stale             # no IMU sample stamped within imu_timeout of now: cmd_vel is zero
bool input_invalid         # non-finite odometry or IMU: cmd_vel is zero
bool reference_finished
bool no_reference          # ~reference_topic set and no valid path received yet: cmd_vel is zero
bool command_limited       # a command limit bound this step (status bits 8, 16, 32)
bool pose_jump             # odometry jumped beyond the limits: stopping, latched until a new path
bool tracking_error_exceeded  # |(e1, e2)| > ~max_tracking_error or |e3| > ~max_heading_error
bool reference_end_stop    # the reference ended, ~on_reference_end stop: stopping, then quiet
bool cmd_published         # false: quiet after the end of the reference, no cmd_vel this step
bool stamp_zero            # the newest odometry or IMU message was stamped 0: ignored

# Bookkeeping for a lossless recorder (lpv_tracker_plant ~bag): control steps so far, this one
# included (1, 2, ...; a gap means a tracking_status was lost), and diagnostics messages
# published so far, those of this step included (they are published before this message).
uint64 step
uint64 diagnostics_published

# Rejected input so far (counts): IMU samples beyond ~accel_range / ~gyro_range, IMU samples
# whose mounting (tf ~base_frame <- the IMU's frame) is unknown, planner paths rejected (bad
# poses, or a frame tf cannot transform into ~odom_frame; the previous path is kept).
uint64 imu_out_of_range
uint64 imu_mounting_unknown
uint64 paths_rejected

# IMU samples stamped before the previous one, so far: time went back (a looping rosbag, a
# restarted simulation, a clock ahead that came back) and the pitch estimators reset there.
uint64 imu_time_resets
