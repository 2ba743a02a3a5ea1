# Fault: gyro bias step. paper_ramps' lines 1-2 (24 s); at t = 10 s, on the flat plateau, the
# pitch-axis gyro bias jumps by 0.1 rad/s (5.7 deg/s, FLU y; paper sign -0.1 rad/s), a large
# MEMS bias shift (the paper's tuning q = 0.01 has a steady-state bias sigma of ~0.04 rad/s).
# Expectation: the Kalman filter re-estimates the bias: its pitch is within 1 deg of the truth
# again (and stays so for 1 s) within 2 s of the step (metrics.json: pitch_reconvergence_time)
# and its mean bias over the 3 s that follow is within 0.02 rad/s of the new true bias; the
# gyro-only pitch drifts away (it cannot).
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
  - {type: gyro_bias_step, time: 10.0, delta_y: 0.1}
