# The paper's published LPV gain (eq. (26), section 5; docs/design.md section 3), designed
# there with YALMIP + SeDuMi for the D-region h = -1.7, r = 5, phi = 25 deg and p = v_r in
# [0.2, 0.5] m/s.
# Published numbers (2 decimals), no certificate: the paper does not give W, Y0, Y1.
# The verification figures below are ours (eigenvalues on the grid), stamped with
#   tools/lpv_synth.py --check config/gains/paper.yaml --ts 0.02 --out config/gains/paper.yaml
source: "published"
p_min: 0.2  # [m/s]
p_max: 0.5  # [m/s]
K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]
K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]  # [per m/s]
region:  # D-region; null = not imposed
  strip_h: -1.7  # [1/s] eq. (17)
  disk_r: 5.0  # [1/s] eq. (19)
  cone_deg: 25.0  # [deg] eq. (18)
omega_range: [0.0, 0.0]  # [rad/s]
design: null
certificate: null
verification:  # eigenvalues of A(p, omega_r) - B K(p) on an n_p x n_omega grid
  n_p: 101
  n_omega: 1
  worst_real_part: -1.9368837371870211  # [1/s]
  worst_modulus: 4.43593282185382  # [1/s]
  worst_angle_deg: 19.749754498691054  # [deg]
  ts: 0.02  # [s] ZOH control period
  discrete_spectral_radius: 0.9625701987437519
solver: null
timing: {solve_s: null, verify_s: 0.003466213000024254}  # [s]
