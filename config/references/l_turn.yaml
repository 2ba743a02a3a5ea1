# A reference-only file (docs/outputs.md): the `reference` section of a scenario file and
# nothing of the simulation, for `roslaunch lpv_tracker controller.launch reference:=FILE` on a
# robot. 2 m straight on, a quarter turn left of radius 0.5 m, 0.8 m on (short_test.yaml's path).
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.5
  segments:
    - {type: line, length: 2.0, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.30}
    - {type: line, length: 0.8, v_r0: 0.25}
