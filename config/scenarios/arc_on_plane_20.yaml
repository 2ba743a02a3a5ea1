# A full circle (radius 0.5 m, left, v_r0 = 0.3 m/s) on a plane inclined 20 deg (rising along
# +x): the robot starts on the plane at (1.5, -0.5) heading uphill, so its pitch runs through
# +-20 deg and its roll through -+20 deg during the turn. The heading's rate psi' differs from
# the body z rate by cos(phi) / cos(theta) (body_rate.hpp). arc_flat.yaml is the same circle on
# flat ground. The circle stays >= 0.75 m inside every edge of the plane (robot: 0.5 m long).
#
# Keys: see the comment block of paper_ramps.yaml (same schema).
robot: ../robots/default.yaml
duration: 11.0
seed: 3
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [0.0, 0.0, 0.0]            # one plane rising along +x, x 0..3, y -1.5..1.5
      heading_deg: 0.0
      width: 3.0
      sections:
        - {length: 3.0, slope_deg: 20.0}
reference:
  start: {x: 1.5, y: -0.5, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: arc, radius: 0.5, angle_deg: 360.0, v_r0: 0.30}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
