# expect: kalman.q
kalman:
  q: 1e999
  r: 0.00041
  initial_bias: -0.0149
standard_errors:
  q: 0.002
  r: 1.5e-5
  initial_bias: 0.0004
  log_q: 0.16
  log_r: 0.037
fit:
  log_likelihood: 2510.25
  nis_mean: 1.02
  nis_bounds_95: [0.91, 1.09]
  nis_consistent: true
  samples: 1200
  innovations: 1199
  sample_period: 0.01
  duration: 12.0
  iterations: 23
  converged: true
  identified: true
  hessian: "central differences of the gradient"
source:
  recording: "out/ramps/imu.csv"
  tool: "lpv_calibrate 0.1.0"
