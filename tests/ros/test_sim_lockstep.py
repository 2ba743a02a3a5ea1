#!/usr/bin/env python3
"""sim.launch headless in lockstep on config/scenarios/short_test.yaml, recording a bag:
the run ends by itself, every topic is published with the expected message counts and fields,
the robot tracks within bounds, and the bag's metrics equal lpv_sim's (same scenario and seed)
within 1 % on the RMS errors. Then the IMU-dropout fault scenario: the controller node coasts
over the 2 s gap by the same core rule as lpv_sim (ImuSampleTiming, KalmanPitchFilter::coast),
so its Kalman pitch equals lpv_sim's at every step."""

import json
import math
import subprocess
import sys
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = Path(ARGS.source) / "config/scenarios/short_test.yaml"
# By path: `roslaunch lpv_tracker sim.launch` searches the whole package directory.
LAUNCH = Path(ARGS.source) / "ros/launch/sim.launch"
STEPS = 1150  # duration 11.5 s / control_dt 0.01 s
IMU_SAMPLES = STEPS - 1  # 100 Hz: one sample per period, the first at t = 0.01 s
MAX_ABS_E2 = 0.06  # [m]: the robot starts 3 cm off and gets a 2 N s side push (lpv_sim: 0.032)
MAX_RMS_E2 = 0.02  # [m]
RTOL = 0.01  # ROS lockstep vs lpv_sim, relative, on rms_e1..e3
DROPOUT = Path(ARGS.source) / "config/scenarios/faults/imu_dropout.yaml"  # no IMU 2.7-4.7 s
DROPOUT_DURATION = 6.0  # [s]: the gap and 1.3 s after it
DROPOUT_STEPS = 600
# [rad] ROS vs lpv_sim Kalman pitch: the same arithmetic but for stamp rounding (ns) in the
# node's dt (measured 5e-10 rad); the node's former rule (a prediction across the gap) was
# 0.083 rad off.
PITCH_TOL = 1e-6


class SimLockstep(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.bag = WORK / "short.bag"
        cls.stats = WORK / "stats.json"
        for f in (cls.bag, cls.stats):
            if f.exists():
                f.unlink()
        t0 = time.time()
        cls.rc = ros_harness.run_to_end(
            [
                "roslaunch", "-p", str(PORT), str(LAUNCH),
                f"scenario:={SCENARIO}", "mode:=lockstep", "record:=true",
                f"bag:={cls.bag}", f"stats_file:={cls.stats}",
            ],
            ENV, WORK / "roslaunch.log", timeout=55)
        cls.wall = time.time() - t0
        cls.log = (WORK / "roslaunch.log").read_text()

    def test_01_run_finishes(self):
        self.assertEqual(self.rc, 0, self.log[-3000:])
        stats = json.loads(self.stats.read_text())
        self.assertEqual(stats["steps"], STEPS)
        self.assertEqual(stats["latency_samples"], STEPS)
        print(f"lockstep: {stats['real_time_factor']:.1f}x real time while recording, odom->"
              f"cmd_vel latency median {stats['latency_median_us']:.0f} us, p99 "
              f"{stats['latency_p99_us']:.0f} us; launch to end {self.wall:.1f} s")

    def test_02_bag_topics_and_counts(self):
        import rosbag

        with rosbag.Bag(str(self.bag)) as bag:
            info = bag.get_type_and_topic_info().topics
            counts = {t: i.message_count for t, i in info.items()}
            types = {t: i.msg_type for t, i in info.items()}
            first = {}
            for topic, msg, _ in bag.read_messages():
                first.setdefault(topic, msg)
        exact = {
            "/odom": STEPS, "/cmd_vel": STEPS, "/tracking_status": STEPS, "/plant_truth": STEPS,
            "/joint_states": STEPS, "/tf": STEPS, "/imu/data_raw": IMU_SAMPLES,
            "/reference_path": 1, "/tf_static": 1, "/clock": STEPS, "/lpv_tracker/recording": 1,
        }
        for topic, n in exact.items():
            self.assertEqual(counts.get(topic), n, f"{topic}: {counts}")
        self.assertGreaterEqual(counts.get("/diagnostics", 0), 1)
        self.assertEqual(types["/tracking_status"], "lpv_tracker/TrackingStatus")
        self.assertEqual(types["/imu/data_raw"], "sensor_msgs/Imu")

        imu = first["/imu/data_raw"]
        self.assertEqual(imu.header.frame_id, "imu_link")
        self.assertEqual(imu.orientation_covariance[0], -1.0)
        self.assertAlmostEqual(imu.linear_acceleration_covariance[0], 0.15**2, places=12)
        self.assertAlmostEqual(imu.angular_velocity_covariance[8], 0.002**2, places=12)
        self.assertAlmostEqual(imu.linear_acceleration.z, 9.81, delta=1.0)  # specific force
        odom = first["/odom"]
        self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("odom", "base_link"))
        self.assertTrue(all(odom.pose.covariance[i * 7] > 0 for i in range(6)))
        self.assertTrue(all(odom.twist.covariance[i * 7] > 0 for i in range(6)))
        tf_static = first["/tf_static"].transforms[0]
        self.assertEqual((tf_static.header.frame_id, tf_static.child_frame_id),
                         ("base_link", "imu_link"))
        self.assertAlmostEqual(tf_static.transform.translation.z, 0.11, places=9)
        self.assertEqual(list(first["/joint_states"].name), ["left_wheel_joint", "right_wheel_joint"])

    def test_03_tracking_within_bounds(self):
        sys.path.insert(0, str(Path(ARGS.source) / "tools"))
        import bag_metrics

        rows = bag_metrics.read_rows(str(self.bag), "/tracking_status", "/plant_truth")
        self.assertEqual(len(rows), STEPS)
        m = bag_metrics.compute_metrics(rows, bag_metrics.control_period(rows))
        self.assertLess(m["max_abs_e2"], MAX_ABS_E2)
        self.assertLess(m["rms_e2"], MAX_RMS_E2)
        self.assertTrue(all(math.isfinite(r.e1) for r in rows))
        # the robot went the whole way: the last reference rows are finished and errors small
        self.assertLess(abs(rows[-1].e1), 0.05)

    def test_04_no_input_errors_in_lockstep(self):
        import rosbag

        with rosbag.Bag(str(self.bag)) as bag:
            for _, msg, _ in bag.read_messages(topics=["/diagnostics"]):
                for inputs in [s for s in msg.status if s.name.endswith("inputs")]:
                    self.assertEqual(inputs.level, 0, inputs.message)  # the controller's

    def test_05_same_metrics_as_lpv_sim(self):
        lpv_sim = Path(ARGS.devel).parent / "src/apps/lpv_sim"
        if not lpv_sim.exists():
            self.skipTest(f"{lpv_sim} not built")
        out = WORK / "lpv_sim"
        subprocess.run([str(lpv_sim), "--scenario", str(SCENARIO), "--controller", "lpv",
                        "--out", str(out), "-q"], check=True)
        r = subprocess.run(
            [sys.executable, str(Path(ARGS.source) / "tools/bag_metrics.py"), str(self.bag),
             "--out", str(WORK / "bag_metrics.json"), "--compare", str(out / "metrics.json"),
             "--rtol", str(RTOL)],
            capture_output=True, text=True)
        print(r.stdout)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)


class SimLockstepImuDropout(unittest.TestCase):
    """imu_timeout above the gap, so that the node coasts as lpv_sim does instead of stopping."""

    @classmethod
    def setUpClass(cls):
        cls.bag = WORK / "dropout.bag"
        if cls.bag.exists():
            cls.bag.unlink()
        cls.rc = ros_harness.run_to_end(
            [
                "roslaunch", "-p", str(PORT), str(LAUNCH),
                f"scenario:={DROPOUT}", "mode:=lockstep", "record:=true", f"bag:={cls.bag}",
                f"duration:={DROPOUT_DURATION}", "imu_timeout:=3.0",
            ],
            ENV, WORK / "roslaunch_dropout.log", timeout=55)
        cls.log = (WORK / "roslaunch_dropout.log").read_text()

    def test_01_one_gap_coasted(self):
        import rosbag

        self.assertEqual(self.rc, 0, self.log[-3000:])
        last = None
        with rosbag.Bag(str(self.bag)) as bag:
            for _, msg, _ in bag.read_messages(topics=["/diagnostics"]):
                # the controller's (the plant's diagnostics share the topic)
                last = next((s for s in msg.status if s.name.endswith("inputs")), last)
        values = {v.key: v.value for v in last.values}
        self.assertEqual(values["imu gaps coasted"], "1")

    def test_02_kalman_pitch_equals_lpv_sim(self):
        import csv

        lpv_sim = Path(ARGS.devel).parent / "src/apps/lpv_sim"
        if not lpv_sim.exists():
            self.skipTest(f"{lpv_sim} not built")
        out = WORK / "lpv_sim_dropout"
        subprocess.run([str(lpv_sim), "--scenario", str(DROPOUT), "--controller", "lpv",
                        "--duration", str(DROPOUT_DURATION), "--out", str(out), "-q"],
                       check=True)
        sys.path.insert(0, str(Path(ARGS.source) / "tools"))
        import bag_metrics

        rows = bag_metrics.read_rows(str(self.bag), "/tracking_status", "/plant_truth")
        with open(out / "trace.csv") as f:
            trace = list(csv.DictReader(f))
        self.assertEqual(len(rows), DROPOUT_STEPS)
        self.assertEqual(len(trace), DROPOUT_STEPS)
        worst = max(abs(r.theta_kf - float(t["theta_kf"])) for r, t in zip(rows, trace))
        print(f"imu_dropout: ROS vs lpv_sim Kalman pitch, max difference {worst:.2e} rad")
        self.assertLess(worst, PITCH_TOL)
        # and the pitch did change during the gap, so that holding it was tested
        gap = [r for r in rows if 2.7 < r.t < 4.7]
        self.assertGreater(max(abs(r.theta_true - gap[0].theta_true) for r in gap), 0.3)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore")
