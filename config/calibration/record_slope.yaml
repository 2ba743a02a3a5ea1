# Calibration recording (a scenario for lpv_sim): the robot drives straight up a uniform 10 deg
# slope at a constant 0.25 m/s for 60 s, so the accelerometer sees gravity and noise only
# (no accelerations to colour theta_a, which the filter's model of eq. 24 does not have).
# The IMU is the one of the paper scenarios. Record, calibrate, use:
#   lpv_sim --scenario config/calibration/record_slope.yaml --out out/rec
#   lpv_calibrate --imu out/rec/imu.csv --skip 2 --out config/calibration/example.yaml
#   lpv_sim --scenario config/scenarios/paper_ramps.yaml --calibration config/calibration/example.yaml --out out/cal
# Keys: the comment block of config/scenarios/paper_ramps.yaml.
robot: ../robots/default.yaml
duration: 60.0
seed: 21
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [-1.0, 0.0, 0.0]
      heading_deg: 0.0
      width: 2.0
      sections:
        - {length: 18.0, slope_deg: 10.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: line, length: 15.5, v_r0: 0.25}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
