#!/usr/bin/env python3
"""A bad parameter stops lpv_tracker_controller / lpv_tracker_plant at start with a non-zero
exit status and a message naming the parameter."""

import subprocess
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = str(Path(ARGS.source) / "config/scenarios/short_test.yaml")
REFERENCE = str(Path(ARGS.source) / "config/references/l_turn.yaml")
NODE_TIMEOUT = 20.0  # [s] a node refusing its parameters exits long before this
SLOPE_GAINS = str(Path(ARGS.source) / "config/gains/slope_lpv.yaml")  # omega_command body-rate
BAD_CALIBRATION = str(WORK / "bad_calibration.yaml")  # mounting offsets of 2 numbers, not 3
Path(BAD_CALIBRATION).write_text("mounting:\n  offsets: [0.0, 0.01]\n  gyro_bias: [0, 0, 0]\n")


def run_node(node: str, params: dict, name: str):
    exe = Path(ARGS.devel) / "lib/lpv_tracker" / node
    cmd = [str(exe), f"__name:={name}"] + [f"_{k}:={v}" for k, v in params.items()]
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=NODE_TIMEOUT)


class BadParameters(unittest.TestCase):
    def expect_refused(self, node, params, needle):
        name = f"n{abs(hash(needle)) % 100000}"
        r = run_node(node, params, name)
        out = r.stdout + r.stderr
        self.assertNotEqual(r.returncode, 0, out)
        self.assertIn(needle, out)

    def test_controller(self):
        ok = {"scenario": SCENARIO}
        cases = [
            ({**ok, "control_rate": -5}, "~control_rate: must be in (0, 2000]"),
            ({**ok, "estimator": "magic"}, "~estimator: 'magic' is not one of kf|accel|gyro"),
            ({**ok, "controller": "pid"}, "~controller: 'pid' is not one of"),
            ({**ok, "contoller": "lpv"}, "~contoller: unknown parameter"),
            ({**ok, "max_tilt_deg": 95}, "~max_tilt_deg: must be in (0, 90)"),
            ({**ok, "imu_timeout": "soon"}, "~imu_timeout: must be a number"),
            ({**ok, "gains": "/nonexistent/gains.yaml"}, "~gains: /nonexistent/gains.yaml"),
            ({**ok, "sync_imu": "true"}, "~sync_imu: needs trigger = odom"),
            ({}, "~scenario: is required"),
            ({"scenario": "/nonexistent.yaml"}, "~scenario: /nonexistent.yaml"),
            # command limits and gate (docs/ros.md): nested names checked too
            ({**ok, "linear/x/max_velocty": 1.0}, "~linear/x/max_velocty: unknown parameter"),
            ({**ok, "linear/x/has_velocity_limits": "true", "linear/x/max_velocity": -1.0},
             "~linear/x/max_velocity: must be finite and > 0"),
            ({**ok, "angular/z/has_acceleration_limits": "true",
              "angular/z/max_acceleration": 2.0, "angular/z/min_acceleration": 1.0},
             "~angular/z/min_acceleration: must be finite and < 0"),
            ({**ok, "on_reference_end": "park"}, "~on_reference_end: 'park' is not one of"),
            ({**ok, "max_tracking_error": -1}, "~max_tracking_error: must be finite and >= 0"),
            ({**ok, "clock_tolerance": "soon"}, "~clock_tolerance: must be a number"),
            # references without a scenario, untimed paths' limits
            ({**ok, "reference_file": REFERENCE}, "~reference_file: must not be set with"),
            ({"reference_file": SCENARIO}, f"~reference_file: {SCENARIO}: robot: unknown key"),
            ({"reference_file": REFERENCE, "path_limit_fraction": 0},
             "~path_limit_fraction: must be in (0, 1]"),
            ({"reference_file": REFERENCE, "path_max_curvature": -1},
             "~path_max_curvature: must be finite and > 0"),
            # estimation and slope options (issues 15, 16)
            ({**ok, "calibration": "/nonexistent/cal.yaml"},
             "~calibration: /nonexistent/cal.yaml: cannot open the file"),
            ({**ok, "calibration": BAD_CALIBRATION},
             f"~calibration: {BAD_CALIBRATION}: mounting.offsets"),
            ({**ok, "body_rate": "maybe"}, "~body_rate: must be a boolean"),
            ({**ok, "gains": SLOPE_GAINS, "body_rate": "true"},
             f"~gains: {SLOPE_GAINS}: slope.omega_command: body-rate"),
        ]
        for params, needle in cases:
            with self.subTest(needle=needle):
                self.expect_refused("lpv_tracker_controller", params, needle)

    def test_plant(self):
        cases = [
            ({"scenario": SCENARIO, "mode": "fast"}, "~mode: 'fast' is not one of realtime|lockstep"),
            ({"scenario": SCENARIO, "rate_factor": 0}, "~rate_factor: must be finite and > 0"),
            ({}, "~scenario: is required"),
        ]
        for params, needle in cases:
            with self.subTest(needle=needle):
                self.expect_refused("lpv_tracker_plant", params, needle)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
