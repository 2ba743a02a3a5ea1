# Fault: IMU dropout. paper_ramps' climb, plateau corner and descent (lines 1-2, 24 s), with no
# IMU sample for 2 s from t = 2.7 s, while the robot drives onto the 15/30 deg ramp
# (x 0.95 -> 1.65 m): the pitch changes by ~30 deg during the gap.
# Expectation (tests/sim/test_faults.cpp): the estimators coast (the Kalman pitch is held, its
# variance grows by the unknown pitch rate; KalmanPitchFilter::coast()), the controller
# keeps tracking with the held pitch (finite command within the wheel limits; the along-track
# error grows only by the missing tilt compensation, |e1| < 5 cm), the first returning sample
# brings the Kalman pitch back within 2 deg without kicking the bias, and the pitch is within
# 1 deg for 1 s again within 4 s (seeds 1-20: median 0.33 s, worst 3.4 s).
robot: ../../robots/default.yaml
duration: 24.0
seed: 1
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.0, 0.0, 0.0]            # climb (as paper_ramps line 1)
      heading_deg: 0.0
      width: 1.2
      sections:
        - {length: 0.4, slope_deg: 15.0}
        - {length: 1.0, slope_deg: 30.0}
        - {length: 0.4, slope_deg: 15.0}
    - start: [2.8, 0.2, 0.79170962]      # plateau
      heading_deg: 0.0
      width: 1.8
      sections:
        - {length: 1.7, slope_deg: 0.0}
    - start: [3.9, 1.1, 0.79170962]      # descent (as paper_ramps line 2)
      heading_deg: 90.0
      width: 1.2
      sections:
        - {length: 0.4, slope_deg: -15.0}
        - {length: 1.0, slope_deg: -30.0}
        - {length: 0.4, slope_deg: -15.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 1.0
  segments:
    - {type: line, length: 3.4, v_r0: 0.35}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.25}
    - {type: line, length: 4.0, v_r0: 0.40}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
faults:
  - {type: imu_dropout, time: 2.7, duration: 2.0}
