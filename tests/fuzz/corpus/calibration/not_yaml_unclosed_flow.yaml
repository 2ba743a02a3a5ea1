# expect: (file)
kalman:
  q: 0.0123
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
  nis_bounds_95: [0.91, 