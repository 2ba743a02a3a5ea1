# Mounting-calibration recording (a scenario for lpv_sim): the IMU is mounted 2 deg nose up,
# 0.5 deg left side up and yawed -1 deg on the body (imu.mounting_deg), which passes 1:1 into
# the pitch estimate. The robot drives straight at a constant 0.25 m/s on level ground, up the
# fall line of a 10 deg slope, turns round on it (radius 0.6 m), comes down the same fall line
# and drives on level ground again: four quasi-static windows (no acceleration, no turn), which
# determine the roll, pitch and yaw offsets and the 3-axis gyro bias (docs/design.md section
# 12.2). Record, calibrate, use:
#   lpv_sim --scenario config/calibration/record_mounting.yaml --out out/mount
#   lpv_calibrate --fit mounting --imu out/mount/imu.csv --gyro-bias-random-walk 2e-4 \
#       --window 3:13:level --window 18:34:fall-line --window 46:60:reverse:2 \
#       --window 67:78:same:1 --out out/mount/mounting.yaml
#   lpv_sim --scenario ... (the same IMU) --calibration out/mount/mounting.yaml --out out/cal
# Times (reference time; the robot follows within ~0.1 s): level 0-14 s (x 0 -> 3.5 m), crease
# at x = 4 m (t = 16 s), up the slope 16-36 s, the turn 36-43.5 s, down 43.5-63.5 s, level
# 63.5-79.5 s, then the robot stops.
# Keys: the comment block of config/scenarios/paper_ramps.yaml.
robot: ../robots/default.yaml
duration: 80.0
seed: 33
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [4.0, 0.6, 0.0]
      heading_deg: 0.0
      width: 3.0
      sections:
        - {length: 7.0, slope_deg: 10.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: line, length: 9.0, v_r0: 0.25}
    - {type: arc, radius: 0.6, angle_deg: 180.0, v_r0: 0.25}
    - {type: line, length: 9.0, v_r0: 0.25}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  mounting_deg: [0.5, 2.0, -1.0]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.003, 0.015, -0.002]
  gyro_bias_random_walk: 2.0e-4
