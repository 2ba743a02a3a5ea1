# expect: (file)
robot: ../../../../config/robots/default.yaml
duration: 11.5
seed: 7
rates:
  physics_dt: 0.001
  control_dt: 0.01
initial_offset: {x: 0.0, y: 0.03, psi_deg: 3.0}
terrain:
  ground_friction: 1.0
  strips:
    - start: [0.4, 0.0, 0.0]
      heading_deg: 0.0
      width: 1.0
      sections:
        - {length: 0.4, 