#!/usr/bin/env python3
"""sim.launch headless in lockstep on config/scenarios/short_test.yaml with estimator:=inclination,
the wheel odometry and body_rate:=true (docs/ros.md): the controller node feeds the inclination
filter the odometry's speed at each IMU stamp (include/lpv_tracker/node/odometry_speed.hpp), so
its pitch beats the paper's Kalman filter of the same run and lpv_sim's filter without odometry,
and comes near lpv_sim's aided one."""

import json
import math
import subprocess
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = Path(ARGS.source) / "config/scenarios/short_test.yaml"
LAUNCH = Path(ARGS.source) / "ros/launch/sim.launch"
STEPS = 1150  # duration 11.5 s / control_dt 0.01 s
# ROS vs lpv_sim inclination pitch RMSE with odometry: the node's speed is extrapolated from the
# odometry before each IMU sample (dv/dt one period late), lpv_sim reads the encoders with it
INCL_VS_LPV_SIM = 1.5


class SimLockstepInclination(unittest.TestCase):
    """estimator:=inclination with the wheel odometry and body_rate:=true: the node feeds the
    filter the odometry's speed at each IMU stamp (odometry_speed.hpp), so its pitch beats the
    paper's Kalman filter and lpv_sim's unaided filter on the same run, and comes near lpv_sim's
    aided one (which reads the encoders with each IMU sample, without the node's one-period
    lag)."""

    @classmethod
    def setUpClass(cls):
        cls.bag = WORK / "inclination.bag"
        if cls.bag.exists():
            cls.bag.unlink()
        cls.rc = ros_harness.run_to_end(
            [
                "roslaunch",
                "-p",
                str(PORT),
                str(LAUNCH),
                f"scenario:={SCENARIO}",
                "mode:=lockstep",
                "record:=true",
                f"bag:={cls.bag}",
                "estimator:=inclination",
                "odom_source:=wheels",
                "body_rate:=true",
            ],
            ENV,
            WORK / "roslaunch_inclination.log",
            timeout=55,
        )
        cls.log = (WORK / "roslaunch_inclination.log").read_text()

    def lpv_sim_pitch_rmse(self, *extra):
        lpv_sim = Path(ARGS.devel).parent / "src/apps/lpv_sim"
        if not lpv_sim.exists():
            self.skipTest(f"{lpv_sim} not built")
        out = WORK / ("lpv_sim_incl" + "".join(extra).replace("-", "_"))
        subprocess.run(
            [
                str(lpv_sim),
                "--scenario",
                str(SCENARIO),
                "--controller",
                "lpv",
                "--estimator",
                "inclination",
                "--body-rate",
                "--pose-source",
                "odometry",
                "--out",
                str(out),
                "-q",
                *extra,
            ],
            check=True,
        )
        return json.loads((out / "metrics.json").read_text())["pitch_rmse_incl"]

    def test_01_aided_pitch(self):
        self.assertEqual(self.rc, 0, self.log[-3000:])
        sys.path.insert(0, str(Path(ARGS.source) / "tools"))
        import bag_metrics

        rows = bag_metrics.read_rows(str(self.bag), "/tracking_status", "/plant_truth")
        self.assertEqual(len(rows), STEPS)

        def rms(key):
            return math.sqrt(sum((getattr(r, key) - r.theta_true) ** 2 for r in rows) / len(rows))

        ros_incl, ros_kf = rms("theta_hat"), rms("theta_kf")
        sim_aided = self.lpv_sim_pitch_rmse()
        sim_plain = self.lpv_sim_pitch_rmse("--inclination-no-odometry")
        print(
            f"pitch RMSE [rad]: ROS inclination {ros_incl:.5f}, ROS kf {ros_kf:.5f}; "
            f"lpv_sim inclination {sim_aided:.5f}, without odometry {sim_plain:.5f}"
        )
        self.assertLess(ros_incl, ros_kf)
        self.assertLess(ros_incl, sim_plain)
        self.assertLess(ros_incl, INCL_VS_LPV_SIM * sim_aided)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore")
