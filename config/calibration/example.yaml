# Pitch-filter calibration (eqs. 23-25): lpv_sim --calibration FILE uses kalman.*.
kalman:
  q: 5.435486526e-08  # process-noise scale of eq. (25), Q = q diag(Ts^2/2, Ts)
  r: 0.0002293720286  # R = Var(eta_a) [rad^2]
  initial_bias: -0.01483246008  # gyro bias, paper sign [rad/s]
standard_errors:  # one sigma, from the inverse Hessian of -log-likelihood
  q: 2.967609187e-08
  r: 4.263399569e-06  # [rad^2]
  initial_bias: 0.0004422089285  # [rad/s]
  log_q: 0.545969376
  log_r: 0.01858726888
fit:
  log_likelihood: 16049.09961  # [nats]
  nis_mean: 1.000000001  # 1 for a consistent filter
  nis_bounds_95: [0.9639259164, 1.036727502]  # chi-square
  nis_consistent: true
  samples: 5799
  innovations: 5798
  sample_period: 0.01  # [s]
  duration: 57.98  # [s]
  iterations: 13
  converged: true
  identified: true
  hessian: "numeric: central differences of the exact AutoDiff gradient in (log R, log q, b0)"
source:
  recording: "out/rec/imu.csv"
  tool: "lpv_calibrate"
