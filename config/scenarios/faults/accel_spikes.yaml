# Fault: accelerometer spikes, impacts as the robot goes over the ramp crest (the 15 -> 0 deg
# crease at x = 2.8 m, t ~ 9 s). Each spike adds [10, 0, 10] m/s^2 to one sample (an
# accelerometer-only pitch error of ~20-27 deg for that sample): one at t = 8.5 s, then random
# ones at 10 per second for 1.5 s from t = 9 s.
# Expectation: with the paper's tuning (no gate) each spike moves the Kalman pitch by a fraction
# of its accelerometer error (the Kalman gain); with the innovation gate (KalmanPitchConfig::
# innovation_gate = 9, lpv_sim --innovation-gate 9) the spikes are rejected and the Kalman pitch
# error stays below 2 deg over the crest.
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
  - {type: accel_spike, time: 8.5, magnitude: [10.0, 0.0, 10.0]}
  - {type: accel_spike, time: 9.0, duration: 1.5, rate_hz: 10.0, magnitude: [10.0, 0.0, 10.0]}
