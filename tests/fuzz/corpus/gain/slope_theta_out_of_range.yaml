# expect: slope.theta_max_deg
p_min: 0.2
p_max: 0.5
K0: [[2.916, 0.0, 0.0], [0.0, -30.73, -5.699]]
K1: [[1.173, 0.0, 0.0], [0.0, 0.2585, 7.555]]
region: {strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}
certificate: null
slope:
  theta_max_deg: 95.0
  omega_command: body-rate
  n_theta: 13
  K2: [[0.0, 0.0, 0.0], [0.0, 72.89, 10.54]]
  Y2: null
