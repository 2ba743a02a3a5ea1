# expect: terrain
robot: ../../../../config/robots/default.yaml
duration: 11.5
seed: 7
rates:
  physics_dt: 0.001
  control_dt: 0.01
initial_offset: {x: 0.0, y: 0.03, psi_deg: 3.0}
