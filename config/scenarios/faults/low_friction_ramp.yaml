# Fault: low-friction patches on the ramps (wheel slip). paper_ramps' lines 1-2 (24 s) with a
# 0.2 m patch of friction 0.6 in the middle of the 30 deg climb (0.613 is needed to hold there,
# by the statics of config/robots/default.yaml: the wheels slip and the robot loses speed) and
# the whole 30 deg descent at friction 0.5 (0.796 needed to brake: the robot slides down).
# Expectation: no NaN, no wind-up (the wheel targets stay within their limit while the wheels
# slip and the command falls back once the error does), the errors stay bounded (|e1| < 1.0 m: the robot overtakes the reference while sliding;
# |e2| < 0.05 m) and the robot recovers on the flat after the descent (|e1|, |e2| < 0.02 m
# from t = 20 s to the end of the reference).
# With the slope speed governor on (lpv_sim --governor on; docs/design.md 3.12) told the worst
# surface, friction 0.5: no slide (ground speed above the wheel rim speed) faster than 0.1 m/s.
# At 0.5 x 0.9 neither 30 deg ramp is feasible (0.613 / 0.796 needed), so the robot stops on the
# first 15 deg transition and holds; tested by tests/sim/test_slope_governor.cpp.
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
        - {length: 0.4, slope_deg: 30.0}
        - {length: 0.2, slope_deg: 30.0, friction: 0.6}   # patch: 0.613 needed
        - {length: 0.4, slope_deg: 30.0}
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
        - {length: 1.0, slope_deg: -30.0, friction: 0.5}   # 0.796 needed to brake
        - {length: 0.4, slope_deg: -15.0}
governor:
  enabled: false          # the fault run; --governor on for the bound above
  friction: 0.5           # the descent's surface, the worst on the path
  torque_margin: 0.9
  friction_margin: 0.9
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
