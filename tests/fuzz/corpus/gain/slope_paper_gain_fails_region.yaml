# expect: region
source: "published"
p_min: 0.2
p_max: 0.5
K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]
K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]
region:
  strip_h: -1.7
  disk_r: 5.0
  cone_deg: 25.0
omega_range: [0.0, 0.0]
design: null
certificate: null
verification:
  n_p: 101
  n_omega: 1
  worst_real_part: -1.9368837371870211
  worst_modulus: 4.43593282185382
  worst_angle_deg: 19.749754498691054
  ts: 0.02
  discrete_spectral_radius: 0.9625701987437519
solver: null
timing: {solve_s: null, verify_s: 0.0035}
slope: {theta_max_deg: 30.0, omega_command: body-rate, n_theta: 13, K2: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], Y2: null}
