#!/usr/bin/env python3
"""Writes the malformed-input corpus tests/fuzz/corpus/<loader>/*.yaml.

Each file starts with a YAML comment naming the outcome tests/io/test_malformed_corpus.cpp
expects:  "# expect: KEY" (a ConfigError whose key() is KEY), "# expect: (file)" (a ConfigError
about the whole file, key() empty) or "# expect: ok" (loads). A zero-byte file expects "(file)".
The same files seed the libFuzzer harnesses (scripts/fuzz.sh). Inputs that once crashed a loader
are added by hand as regression_*.yaml and are not touched here.
    python3 tests/fuzz/make_corpus.py
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))

GAIN = """\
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
"""

# A certificate-carrying gain: K0 = Y0 W^-1 with W = I, K1 = 0 (single operating point).
# A certificate-carrying gain for one operating point (p = 0.35 m/s, K1 = 0): W solves
# (A - B K + 0.5 I) W + W (...)^T = -I, so the strip LMI (17) holds with h = -0.5; Y0 = K0 W.
GAIN_CERT = """\
p_min: 0.35
p_max: 0.35
K0: [[2.0, 0.0, 0.0], [0.0, 4.0, 3.0]]
K1: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
region: {strip_h: -0.5, disk_r: null, cone_deg: null}
omega_range: [0.0, 0.0]
design: {objective: feasibility, margin: 0.0}
certificate:
  W: [[0.3333333333333333, 0.0, 0.0], [0.0, 10.870833333333333, -16.958333333333333], [0.0, -16.958333333333333, 27.333333333333333]]
  Y0: [[0.6666666666666666, 0.0, 0.0], [0.0, -7.391666666666667, 14.166666666666667]]
  Y1: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
solver: {name: CLARABEL, version: "0.9.0"}
"""

# A slope-aware gain (config/gains/slope_lpv.yaml rounded, no certificate): K = K0 + v_r0 K1 +
# cos(theta) K2 on the inclined-plane model, |theta| <= 30 deg.
GAIN_SLOPE = """\
p_min: 0.2
p_max: 0.5
K0: [[2.916, 0.0, 0.0], [0.0, -30.73, -5.699]]
K1: [[1.173, 0.0, 0.0], [0.0, 0.2585, 7.555]]
region: {strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}
certificate: null
slope:
  theta_max_deg: 30.0
  omega_command: body-rate
  n_theta: 13
  K2: [[0.0, 0.0, 0.0], [0.0, 72.89, 10.54]]
  Y2: null
"""

ROBOT = """\
name: default
chassis:
  mass: 6.0
  size: [0.42, 0.18, 0.07]
  center: [0.15, 0.0, 0.075]
  com: [0.0623, 0.0, 0.0603]
wheels:
  radius: 0.075
  width: 0.03
  mass: 0.4
  track: 0.34
  max_torque: 3.0
  max_speed: 15.0
  max_acceleration: 40.0
  friction: 1.0
caster:
  radius: 0.03
  position: [0.33, 0.0]
  friction: 0.0
contact:
  stiffness: 2.0e5
  damping: 1.0e3
"""

SCENARIO = """\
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
        - {length: 0.4, slope_deg: 15.0}
        - {length: 0.3, slope_deg: 0.0}
        - {length: 0.4, slope_deg: -15.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.5
  segments:
    - {type: line, length: 2.0, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.30}
    - {type: line, length: 0.8, v_r0: 0.25}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
disturbances:
  - {type: impulse, time: 8.5, impulse: [0.0, 2.0, 0.0], frame: body, point: [0.30, 0.0, 0.08]}
  - {type: force, time: 2.0, force: [0.0, 10.0, 0.0], duration: 0.2}
"""

CALIBRATION = """\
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
"""


def sub(base, old, new, count=1):
    assert old in base, old
    return base.replace(old, new, count)


def cut(base, marker):
    """base truncated just before the first occurrence of marker."""
    i = base.index(marker)
    return base[:i]


def cases_gain(b):
    c = GAIN_CERT
    return {
        "ok_paper": ("ok", b),
        "ok_required_keys_only": ("ok", cut(b, "source:") + cut(b[b.index("p_min"):], "omega_range")),
        "ok_certificate": ("ok", c),
        "empty_comment_only": ("(file)", ""),
        "not_yaml_unclosed_flow": ("(file)", cut(b, "41.54")),
        "not_yaml_tab_indent": ("(file)", "region:\n\tstrip_h: -1.7\n"),
        "not_yaml_undefined_alias": ("(file)", sub(b, "p_max: 0.5", "p_max: *nowhere")),
        "not_yaml_binary": ("(file)", "\x01\x02\x7f: [\x03\n"),
        "top_level_list": ("(file)", "- 0.2\n- 0.5\n"),
        "top_level_scalar": ("(file)", "just a string\n"),
        "truncated_after_p_max": ("K0", cut(b, "K0:")),
        "truncated_in_region": ("region.cone_deg", cut(b, "  cone_deg")),
        "missing_region": ("region", sub(b, "region:\n  strip_h: -1.7\n  disk_r: 5.0\n  cone_deg: 25.0\n", "")),
        "wrong_type_p_min_quoted": ("p_min", sub(b, "p_min: 0.2", 'p_min: "0.2"')),
        "wrong_type_p_min_list": ("p_min", sub(b, "p_min: 0.2", "p_min: [0.2]")),
        "wrong_type_p_min_word": ("p_min", sub(b, "p_min: 0.2", "p_min: fast")),
        "wrong_type_K0_scalar": ("K0", sub(b, "K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]", "K0: 2.85")),
        "wrong_type_K0_bool": ("K0[0][0]", sub(b, "[[2.85,", "[[true,")),
        "wrong_type_K1_mapping": ("K1[1]", sub(b, "[0.0, -4.37, 7.38]]", "{a: 1}]")),
        "wrong_type_region_list": ("region", sub(b, "region:\n  strip_h: -1.7\n  disk_r: 5.0\n  cone_deg: 25.0\n", "region: [-1.7, 5.0, 25.0]\n")),
        "wrong_type_n_p_float": ("verification.n_p", sub(b, "n_p: 101", "n_p: 101.5")),
        "wrong_type_source_list": ("source", sub(b, 'source: "published"', "source: [a, b]")),
        "wrong_shape_K0_short_row": ("K0[0]", sub(b, "[[2.85, 0.0, 0.0],", "[[2.85, 0.0],")),
        "wrong_shape_K1_three_rows": ("K1", sub(b, "[0.0, -4.37, 7.38]]", "[0.0, -4.37, 7.38], [0, 0, 0]]")),
        "wrong_shape_omega_range": ("omega_range", sub(b, "omega_range: [0.0, 0.0]", "omega_range: [0.0]")),
        "nan_K1": ("K1[1][2]", sub(b, "7.38]]", ".nan]]")),
        "nan_plain_word": ("omega_range[0]", sub(b, "omega_range: [0.0, 0.0]", "omega_range: [nan, 0.0]")),
        "inf_p_max": ("p_max", sub(b, "p_max: 0.5", "p_max: .inf")),
        "minus_inf_strip": ("region.strip_h", sub(b, "strip_h: -1.7", "strip_h: -.inf")),
        "inf_certificate_W": ("certificate.W[1][1]", sub(c, "10.870833333333333", ".Inf")),
        "huge_overflow_p_min": ("p_min", sub(b, "p_min: 0.2", "p_min: 1e999")),
        "huge_gain_fails_region": ("region", sub(b, "[[2.85,", "[[1.0e300,")),
        "huge_n_p_overflows_int": ("verification.n_p", sub(b, "n_p: 101", "n_p: 99999999999")),
        "huge_n_p_grid": ("verification.n_p", sub(b, "n_p: 101", "n_p: 2000000000")),
        "huge_n_omega_grid": ("verification.n_omega", sub(b, "n_omega: 1", "n_omega: 100000").replace("omega_range: [0.0, 0.0]", "omega_range: [-0.5, 0.5]")),
        # Found by fuzz_gain_file (a timeout): 010000 is 4096 in YAML 1.1 octal, and 101 x 4096
        # grid points took > 10 s under ASan before the grid limit came down to 1e5 points.
        "octal_n_omega_grid": ("verification.n_omega", sub(b, "n_omega: 1", "n_omega: 010000").replace("omega_range: [0.0, 0.0]", "omega_range: [-0.5, 0.5]")),
        "negative_n_omega": ("verification.n_omega", sub(b, "n_omega: 1", "n_omega: -3")),
        "unknown_top_level_key": ("gain_margin", b + "gain_margin: 3.0\n"),
        "unknown_region_key": ("region.ellipse", sub(b, "  cone_deg: 25.0\n", "  cone_deg: 25.0\n  ellipse: 1.0\n")),
        "unknown_verification_key": ("verification.n_theta", sub(b, "  n_omega: 1\n", "  n_omega: 1\n  n_theta: 4\n")),
        "duplicate_key": ("p_min", sub(b, "p_max: 0.5\n", "p_max: 0.5\np_min: 0.3\n")),
        # yaml-cpp's scalar rules, which tools/lpv_tracker_tools/gain_file.py follows too: a
        # duplicate is an error at any depth, an explicit !!str still converts to a number, the
        # non-specific tag "!" makes a string, 1e300 needs no dot (YAML 1.1 would want one).
        "duplicate_region_key": ("region.disk_r", sub(b, "  disk_r: 5.0\n", "  disk_r: 5.0\n  disk_r: 6.0\n")),
        "ok_tag_str_number": ("ok", sub(b, "p_max: 0.5", "p_max: !!str 0.5")),
        "wrong_type_p_min_bang_tag": ("p_min", sub(b, "p_min: 0.2", "p_min: ! 0.2")),
        "ok_exponent_without_dot": ("ok", sub(b, "solve_s: null", "solve_s: 1e300")),
        "huge_p_max_exponent_without_dot": ("region", sub(b, "p_max: 0.5", "p_max: 1e300")),
        "complex_key": ("(file)", b + "? [a, b]\n: 1\n"),
        "p_min_above_p_max": ("p_max", sub(b, "p_min: 0.2", "p_min: 0.6")),
        "region_all_null": ("region", sub(b, "strip_h: -1.7\n  disk_r: 5.0\n  cone_deg: 25.0", "strip_h: null\n  disk_r: null\n  cone_deg: null")),
        "region_cone_out_of_range": ("region.cone_deg", sub(b, "cone_deg: 25.0", "cone_deg: 95.0")),
        "region_positive_strip": ("region.strip_h", sub(b, "strip_h: -1.7", "strip_h: 1.7")),
        "omega_range_reversed": ("omega_range", sub(b, "omega_range: [0.0, 0.0]", "omega_range: [0.5, -0.5]")),
        "ts_without_radius": ("verification.discrete_spectral_radius", sub(b, "discrete_spectral_radius: 0.9625701987437519", "discrete_spectral_radius: null")),
        "certificate_not_symmetric": ("certificate.W", sub(c, "[0.0, 10.870833333333333", "[0.5, 10.870833333333333")),
        "certificate_not_positive": ("certificate.W", sub(c, "[[0.3333333333333333,", "[[-0.3333333333333333,")),
        "certificate_mismatch": ("certificate.Y0", sub(c, "Y0: [[0.6666666666666666,", "Y0: [[0.7,")),
        "certificate_fails_its_lmi": ("certificate", sub(sub(c, "strip_h: -0.5", "strip_h: -0.55"), "", "")),
        "certificate_missing_Y1": ("certificate.Y1", cut(c, "  Y1:") + "solver: null\n"),
        "design_missing_margin": ("design.margin", sub(c, "margin: 0.0", "").replace("feasibility, }", "feasibility}")),
        "ok_slope": ("ok", GAIN_SLOPE),
        "slope_theta_out_of_range": ("slope.theta_max_deg", sub(GAIN_SLOPE, "theta_max_deg: 30.0", "theta_max_deg: 95.0")),
        "slope_unknown_omega_command": ("slope.omega_command", sub(GAIN_SLOPE, "body-rate", "wheel-rate")),
        "slope_n_theta_one": ("slope.n_theta", sub(GAIN_SLOPE, "n_theta: 13", "n_theta: 1")),
        "slope_unknown_key": ("slope.K3", GAIN_SLOPE + "  K3: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n"),
        "slope_Y2_without_certificate": ("slope.Y2", sub(GAIN_SLOPE, "Y2: null", "Y2: [[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]]")),
        "slope_missing_K2": ("slope.K2", sub(GAIN_SLOPE, "  K2: [[0.0, 0.0, 0.0], [0.0, 72.89, 10.54]]\n", "")),
        # The paper's gain declared slope-aware (K2 = 0) leaves the region on 30 deg.
        "slope_paper_gain_fails_region": ("region", b + "slope: {theta_max_deg: 30.0, omega_command: body-rate, n_theta: 13, K2: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], Y2: null}\n"),
        "unstable_gain": ("region", sub(b, "[[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]", "[[-2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]")),
    }


def cases_robot(b):
    return {
        "ok_default": ("ok", b),
        "empty_comment_only": ("(file)", ""),
        "not_yaml_unclosed_flow": ("(file)", cut(b, "0.18,")),
        "not_yaml_binary": ("(file)", "\x00\x01chassis: [\xff\n"),
        "top_level_list": ("(file)", "- name\n- chassis\n"),
        "truncated_after_chassis": ("wheels", cut(b, "wheels:")),
        "truncated_in_wheels": ("caster", cut(b, "  max_torque")),
        "truncated_in_contact": ("contact.damping", cut(b, "  damping")),
        "wrong_type_mass_word": ("chassis.mass", sub(b, "mass: 6.0", "mass: heavy")),
        "wrong_type_mass_quoted": ("chassis.mass", sub(b, "mass: 6.0", 'mass: "6.0"')),
        "wrong_type_chassis_scalar": ("chassis", b[:b.index("chassis:")] + "chassis: 6.0\n" + b[b.index("wheels:"):]),
        "wrong_type_name_list": ("name", sub(b, "name: default", "name: [a, b]")),
        "wrong_type_name_empty": ("name", sub(b, "name: default", 'name: ""')),
        "wrong_shape_size": ("chassis.size", sub(b, "[0.42, 0.18, 0.07]", "[0.42, 0.18]")),
        "wrong_type_size_element": ("chassis.size[2]", sub(b, "[0.42, 0.18, 0.07]", "[0.42, 0.18, [0.07]]")),
        "wrong_type_position_mapping": ("caster.position", sub(b, "position: [0.33, 0.0]", "position: {x: 0.33, y: 0.0}")),
        "nan_radius": ("wheels.radius", sub(b, "radius: 0.075", "radius: .nan")),
        "inf_stiffness": ("contact.stiffness", sub(b, "stiffness: 2.0e5", "stiffness: .inf")),
        "minus_inf_caster_y": ("caster.position[1]", sub(b, "[0.33, 0.0]", "[0.33, -.inf]")),
        "nan_com": ("chassis.com[0]", sub(b, "[0.0623,", "[.NaN,")),
        "huge_overflow_mass": ("chassis.mass", sub(b, "mass: 6.0", "mass: 1e999")),
        "huge_track_vs_com": ("chassis.com[0]", sub(b, "com: [0.0623, 0.0, 0.0603]", "com: [1.0e300, 0.0, 0.0603]")),
        "huge_width": ("wheels.width", sub(b, "width: 0.03", "width: 1.0e300")),
        # Accepted before the ODE bounds (io/file_limits.hpp), and ODE aborted (SIGABRT) on them.
        "huge_track_ode_abort": ("wheels.track", sub(sub(b, "track: 0.34", "track: 1.0e9"), "width: 0.03", "width: 0.03")),
        "huge_chassis_size_ode_abort": ("chassis.size[0]", sub(b, "size: [0.42, 0.18, 0.07]", "size: [1.0e300, 0.18, 0.07]")),
        "huge_chassis_mass_ode_abort": ("chassis.mass", sub(b, "mass: 6.0", "mass: 1.0e300")),
        "tiny_wheel_mass_ode_abort": ("wheels.mass", sub(b, "mass: 0.4", "mass: 1.0e-200")),
        "huge_caster_friction": ("caster.friction", sub(b, "  friction: 0.0", "  friction: 1.0e6")),
        "huge_stiffness": ("contact.stiffness", sub(b, "stiffness: 2.0e5", "stiffness: 1.0e12")),
        "negative_friction": ("wheels.friction", sub(b, "friction: 1.0", "friction: -1.0")),
        "zero_radius": ("wheels.radius", sub(b, "radius: 0.075", "radius: 0")),
        "unknown_top_level_key": ("colour", b + "colour: red\n"),
        "unknown_wheels_key": ("wheels.brakes", sub(b, "  friction: 1.0\n", "  friction: 1.0\n  brakes: true\n")),
        "missing_contact_damping": ("contact.damping", sub(b, "  damping: 1.0e3\n", "")),
        "duplicate_key": ("wheels.radius", sub(b, "  width: 0.03\n", "  width: 0.03\n  radius: 0.08\n")),
        "caster_too_close": ("caster.position", sub(b, "position: [0.33, 0.0]", "position: [0.01, 0.0]")),
        "chassis_in_ground": ("chassis.center", sub(b, "center: [0.15, 0.0, 0.075]", "center: [0.15, 0.0, 0.02]")),
    }


def cases_scenario(b):
    return {
        "ok_short_test": ("ok", b),
        "ok_long_duration": ("ok", sub(b, "duration: 11.5", "duration: 3600")),
        # Work bounds (io/file_limits.hpp): each of these hung or threw bad_alloc before.
        "huge_duration": ("duration", sub(b, "duration: 11.5", "duration: 1.0e300")),
        "huge_duration_steps": ("duration", sub(sub(b, "duration: 11.5", "duration: 3000"), "physics_dt: 0.001", "physics_dt: 0.0001")),
        "tiny_physics_dt": ("rates.physics_dt", sub(sub(b, "physics_dt: 0.001", "physics_dt: 1.0e-9"), "control_dt: 0.01", "control_dt: 0.00001")),
        "huge_control_ratio": ("rates.control_dt", sub(sub(b, "physics_dt: 0.001", "physics_dt: 0.00001"), "control_dt: 0.01", "control_dt: 0.5")),
        "control_dt_longer_than_run": ("duration", sub(sub(b, "duration: 11.5", "duration: 0.5"), "control_dt: 0.01", "control_dt: 1.0")),
        "huge_reference_length": ("reference.segments[0].length", sub(b, "length: 2.0, v_r0", "length: 1.0e6, v_r0")),
        "huge_reference_speed": ("reference.segments[0].v_r0", sub(b, "v_r0: 0.40", "v_r0: 400.0")),
        "huge_segment_count": ("reference.segments", sub(b, "    - {type: line, length: 0.8, v_r0: 0.25}\n", "    - {type: line, length: 0.8, v_r0: 0.25}\n" * 1001)),
        "huge_section_count": ("terrain.strips[0].sections", sub(b, "        - {length: 0.3, slope_deg: 0.0}\n", "        - {length: 0.3, slope_deg: 0.0}\n" * 201)),
        "huge_strip_width": ("terrain.strips[0].width", sub(b, "width: 1.0", "width: 1.0e9")),
        "huge_terrain_start": ("terrain.strips[0].start[0]", sub(b, "start: [0.4, 0.0, 0.0]", "start: [1.0e9, 0.0, 0.0]")),
        "huge_imu_rate": ("imu.rate_hz", sub(sub(b, "rate_hz: 100.0", "rate_hz: 100000.0"), "physics_dt: 0.001", "physics_dt: 0.00001")),
        "huge_imu_samples": ("duration", sub(sub(sub(b, "rate_hz: 100.0", "rate_hz: 10000.0"), "physics_dt: 0.001", "physics_dt: 0.0001"), "duration: 11.5", "duration: 1000")),
        "huge_disturbance_force": ("disturbances[1].force[1]", sub(b, "force: [0.0, 10.0, 0.0]", "force: [0.0, 1.0e300, 0.0]")),
        "huge_disturbance_count": ("disturbances", sub(b, "  - {type: force, time: 2.0, force: [0.0, 10.0, 0.0], duration: 0.2}\n", "  - {type: force, time: 2.0, force: [0.0, 10.0, 0.0], duration: 0.2}\n" * 1001)),
        "huge_accel_noise": ("imu.accel_noise_std", sub(b, "accel_noise_std: 0.15", "accel_noise_std: 1.0e300")),
        "huge_initial_offset": ("initial_offset.x", sub(b, "{x: 0.0, y: 0.03", "{x: 1.0e9, y: 0.03")),
        "huge_ground_friction": ("terrain.ground_friction", sub(b, "ground_friction: 1.0", "ground_friction: 1.0e300")),
        "empty_comment_only": ("(file)", ""),
        "not_yaml_unclosed_flow": ("(file)", cut(b, "slope_deg: 15.0}")),
        "not_yaml_binary": ("(file)", "\x00\x00\xfe\xffrobot: [\n"),
        "top_level_list": ("(file)", "- robot\n- duration\n"),
        "truncated_after_rates": ("terrain", cut(b, "terrain:") ),
        "truncated_in_imu": ("imu.gyro_bias", cut(b, "  gyro_bias:")),
        "robot_file_missing": ("robot", sub(b, "../../../../config/robots/default.yaml", "no_such_robot.yaml")),
        "robot_file_malformed": ("robot", sub(b, "../../../../config/robots/default.yaml", "../robot/nan_radius.yaml")),
        "robot_file_is_directory": ("robot", sub(b, "../../../../config/robots/default.yaml", "..")),
        "wrong_type_robot_list": ("robot", sub(b, "robot: ../../../../config/robots/default.yaml", "robot: [a]")),
        "wrong_type_duration_word": ("duration", sub(b, "duration: 11.5", "duration: long")),
        "wrong_type_seed_float": ("seed", sub(b, "seed: 7", "seed: 7.5")),
        "wrong_type_seed_negative": ("seed", sub(b, "seed: 7", "seed: -7")),
        "huge_seed_overflows_64_bits": ("seed", sub(b, "seed: 7", "seed: 99999999999999999999999")),
        "wrong_type_strips_mapping": ("terrain.strips", b[:b.index("  strips:")] + "  strips: {a: 1}\n" + b[b.index("reference:"):]),
        "wrong_type_segment_scalar": ("reference.segments[1]", sub(b, "    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.30}", "    - arc")),
        "wrong_type_gyro_bias_element": ("imu.gyro_bias[1]", sub(b, "gyro_bias: [0.0, 0.015, 0.0]", "gyro_bias: [0.0, .nan, 0.0]")),
        "nan_duration": ("duration", sub(b, "duration: 11.5", "duration: .nan")),
        "inf_slope": ("terrain.strips[0].sections[1].slope_deg", sub(b, "slope_deg: 0.0}", "slope_deg: .inf}")),
        "minus_inf_offset": ("initial_offset.y", sub(b, "y: 0.03", "y: -.inf")),
        "huge_overflow_v_r0": ("reference.segments[0].v_r0", sub(b, "v_r0: 0.40", "v_r0: 1e999")),
        "huge_slope": ("terrain.strips[0].sections[0].slope_deg", sub(b, "slope_deg: 15.0", "slope_deg: 1.0e300")),
        "huge_physics_dt": ("rates.physics_dt", sub(b, "physics_dt: 0.001", "physics_dt: 1.0e300")),
        "zero_physics_dt": ("rates.physics_dt", sub(b, "physics_dt: 0.001", "physics_dt: 0")),
        "control_dt_not_multiple": ("rates.control_dt", sub(b, "control_dt: 0.01", "control_dt: 0.0105")),
        "ok_friction_contact_law": ("ok", sub(b, "rates:", "physics:\n  friction_normal: contact_law\nrates:")),
        "ok_friction_previous_step": ("ok", sub(b, "rates:", "physics:\n  friction_normal: previous_step\nrates:")),
        "bad_friction_normal": ("physics.friction_normal", sub(b, "rates:", "physics:\n  friction_normal: exact\nrates:")),
        "imu_rate_not_multiple": ("imu.rate_hz", sub(b, "rate_hz: 100.0", "rate_hz: 333.0")),
        "negative_noise": ("imu.accel_noise_std", sub(b, "accel_noise_std: 0.15", "accel_noise_std: -0.15")),
        "empty_sections": ("terrain.strips[0].sections", sub(b, "      sections:\n        - {length: 0.4, slope_deg: 15.0}\n        - {length: 0.3, slope_deg: 0.0}\n        - {length: 0.4, slope_deg: -15.0}\n", "      sections: []\n")),
        "empty_segments": ("reference.segments", sub(b, "  segments:\n    - {type: line, length: 2.0, v_r0: 0.40}\n    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.30}\n    - {type: line, length: 0.8, v_r0: 0.25}\n", "  segments: []\n")),
        "unknown_segment_type": ("reference.segments[1].type", sub(b, "type: arc", "type: spiral")),
        "segment_missing_type": ("reference.segments[2].type", sub(b, "{type: line, length: 0.8", "{length: 0.8")),
        "arc_zero_angle": ("reference.segments[1].angle_deg", sub(b, "angle_deg: 90.0", "angle_deg: 0.0")),
        "surface_below_ground": ("terrain.strips[0].sections[2]", sub(b, "{length: 0.4, slope_deg: -15.0}", "{length: 0.9, slope_deg: -15.0}")),
        "unknown_disturbance_type": ("disturbances[0].type", sub(b, "type: impulse", "type: kick")),
        "unknown_disturbance_frame": ("disturbances[0].frame", sub(b, "frame: body", "frame: sideways")),
        "disturbance_after_end": ("disturbances", sub(b, "time: 8.5", "time: 80.5")),
        "force_missing_duration": ("disturbances[1].duration", sub(b, ", duration: 0.2}", "}")),
        "unknown_top_level_key": ("weather", b + "weather: rain\n"),
        "unknown_imu_key": ("imu.temperature", sub(b, "  rate_hz: 100.0\n", "  rate_hz: 100.0\n  temperature: 20.0\n")),
        "unknown_offset_key": ("initial_offset.z", sub(b, "psi_deg: 3.0}", "psi_deg: 3.0, z: 1.0}")),
        "duplicate_key": ("seed", sub(b, "seed: 7\n", "seed: 7\nseed: 8\n")),
    }


def cases_calibration(b):
    return {
        "ok_full": ("ok", b),
        "ok_kalman_only": ("ok", cut(b, "standard_errors:")),
        # Extremes the writer must reproduce (ten digits of DBL_MAX round up to an overflow; a
        # raw line break inside double quotes would read back as a space).
        "ok_extreme_values": ("ok", sub(sub(sub(sub(b, "log_likelihood: 2510.25", "log_likelihood: -1.7976931348623157e308"),
                                                "r: 0.00041", "r: 1.7976931348623157e308"), "q: 0.0123", "q: 4.9e-324"),
                                        'recording: "out/ramps/imu.csv"', 'recording: "out/\\x01ramps\\n\\timu.csv"')),
        "empty_comment_only": ("(file)", ""),
        "not_yaml_unclosed_flow": ("(file)", cut(b, "1.09]")),
        "not_yaml_binary": ("(file)", "\xff\xfekalman: {\x00\n"),
        "top_level_list": ("(file)", "- kalman\n"),
        "missing_kalman": ("kalman", b[b.index("standard_errors:"):]),
        "truncated_in_kalman": ("kalman.initial_bias", cut(b, "  initial_bias: -0.0149")),
        "truncated_in_fit": ("fit.converged", cut(b, "  converged: true")),
        "wrong_type_q_word": ("kalman.q", sub(b, "q: 0.0123", "q: small")),
        "wrong_type_q_quoted": ("kalman.q", sub(b, "q: 0.0123", "q: '0.0123'")),
        "wrong_type_kalman_list": ("kalman", sub(b, "kalman:\n  q: 0.0123\n  r: 0.00041\n  initial_bias: -0.0149\n", "kalman: [0.0123, 0.00041, -0.0149]\n")),
        "wrong_type_samples_float": ("fit.samples", sub(b, "samples: 1200", "samples: 1200.5")),
        "wrong_type_samples_negative": ("fit.samples", sub(b, "samples: 1200", "samples: -1200")),
        "huge_samples_overflows_64_bits": ("fit.samples", sub(b, "samples: 1200", "samples: 123456789012345678901234567890")),
        "wrong_type_converged_word": ("fit.converged", sub(b, "converged: true", "converged: yes")),
        "wrong_type_hessian_list": ("fit.hessian", sub(b, 'hessian: "central differences of the gradient"', "hessian: [a]")),
        "wrong_type_recording_mapping": ("source.recording", sub(b, 'recording: "out/ramps/imu.csv"', "recording: {a: 1}")),
        "nan_r": ("kalman.r", sub(b, "r: 0.00041", "r: .nan")),
        "inf_initial_bias": ("kalman.initial_bias", sub(b, "initial_bias: -0.0149", "initial_bias: .inf")),
        "minus_inf_log_likelihood": ("fit.log_likelihood", sub(b, "log_likelihood: 2510.25", "log_likelihood: -.inf")),
        "nan_nis_bound": ("fit.nis_bounds_95[1]", sub(b, "[0.91, 1.09]", "[0.91, .nan]")),
        "huge_overflow_q": ("kalman.q", sub(b, "q: 0.0123", "q: 1e999")),
        "zero_q": ("kalman.q", sub(b, "q: 0.0123", "q: 0")),
        "negative_r": ("kalman.r", sub(b, "r: 0.00041", "r: -0.00041")),
        "negative_standard_error": ("standard_errors.q", sub(b, "  q: 0.002", "  q: -0.002")),
        "nis_bounds_reversed": ("fit.nis_bounds_95", sub(b, "[0.91, 1.09]", "[1.09, 0.91]")),
        "nis_bounds_short": ("fit.nis_bounds_95", sub(b, "[0.91, 1.09]", "[0.91]")),
        "unknown_kalman_key": ("kalman.gate", sub(b, "  initial_bias: -0.0149\n", "  initial_bias: -0.0149\n  gate: 9.0\n")),
        "unknown_top_level_key": ("notes", b + "notes: hello\n"),
        "unknown_source_key": ("source.operator", b + "  operator: me\n"),
        "duplicate_key": ("kalman.q", sub(b, "  r: 0.00041\n", "  r: 0.00041\n  q: 0.5\n")),
        "empty_string_tool": ("source.tool", sub(b, 'tool: "lpv_calibrate 0.1.0"', 'tool: ""')),
    }


def main():
    sets = {
        "gain": cases_gain(GAIN),
        "robot": cases_robot(ROBOT),
        "scenario": cases_scenario(SCENARIO),
        "calibration": cases_calibration(CALIBRATION),
    }
    for loader, cases in sets.items():
        d = os.path.join(HERE, "corpus", loader)
        os.makedirs(d, exist_ok=True)
        for name, (expect, text) in cases.items():
            with open(os.path.join(d, name + ".yaml"), "w", encoding="latin-1", newline="\n") as f:
                f.write("# expect: " + expect + "\n" + text)
        # One truly empty file per loader (no header).
        open(os.path.join(d, "empty_zero_bytes.yaml"), "w").close()
        print(f"{loader}: {len(cases) + 1} files")


if __name__ == "__main__":
    main()
