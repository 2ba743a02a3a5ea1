#!/usr/bin/env python3
"""lpv_tracker_plant's diff_drive_controller parameter names (docs/ros.md, plant parameters):
the former names (cmd_timeout, odom_frame, base_frame, pose_variance, twist_variance,
left_joint, right_joint) still work, each with a deprecation WARN naming the new one; the new
names work without one; a parameter set under both names, or publish_tf with its synonym
enable_odom_tf, stops the node naming both; bad covariance lists and odom sources are refused
naming the parameter; the wheel odometry's wheel_radius_multiplier and
wheel_separation_multiplier scale its twist against the encoder rates. The plant runs alone in
real time (no controller; this test publishes cmd_vel)."""

import subprocess
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = str(Path(ARGS.source) / "config/scenarios/short_test.yaml")
PLANT = Path(ARGS.devel) / "lib/lpv_tracker/lpv_tracker_plant"
NODE_TIMEOUT = 30.0  # [s] a node refusing its parameters exits long before this
RUN = 1.5  # [s] of simulated (= wall, realtime) time of an accepted run
WHEEL_R, TRACK = 0.075, 0.34  # config/robots/default.yaml [m]
CMD = (0.2, 0.4)  # [m/s, rad/s] this test's cmd_vel during a run
RENAMED = {  # former name -> diff_drive_controller's
    "cmd_timeout": "cmd_vel_timeout", "odom_frame": "odom_frame_id",
    "base_frame": "base_frame_id", "pose_variance": "pose_covariance_diagonal",
    "twist_variance": "twist_covariance_diagonal", "left_joint": "left_wheel",
    "right_joint": "right_wheel",
}


def command(name: str, params: dict) -> list:
    """The plant as node `name` with these private parameters, set on the master with their
    Python types (roscpp reads a command-line _name:=[1, 2] as a string). A node name of its
    own per run: private parameters stay on the master after the node exits."""
    import rospy

    for k, v in params.items():
        rospy.set_param(f"/{name}/{k}", v)
    return [str(PLANT), f"__name:={name}", f"_scenario:={SCENARIO}"]


class Capture:
    """The odom and joint_states messages of a run; publishes CMD on cmd_vel at 50 Hz."""

    def __init__(self):
        import rospy
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import JointState

        self.lock = threading.Lock()
        self.odom, self.joints = [], []
        self.subs = [rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=None),
                     rospy.Subscriber("joint_states", JointState, self.on_joints,
                                      queue_size=None)]
        self.pub = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        self.running = True
        self.thread = threading.Thread(target=self.publish_loop, daemon=True)
        self.thread.start()

    def publish_loop(self):
        from geometry_msgs.msg import Twist

        cmd = Twist()
        cmd.linear.x, cmd.angular.z = CMD
        while self.running:
            self.pub.publish(cmd)
            time.sleep(0.02)

    def on_odom(self, m):
        with self.lock:
            self.odom.append(m)

    def on_joints(self, m):
        with self.lock:
            self.joints.append(m)

    def close(self):
        self.running = False
        self.thread.join()
        for s in self.subs + [self.pub]:
            s.unregister()


class PlantParameters(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        rospy.init_node("plant_parameters", anonymous=True, disable_signals=True)

    def accepted_run(self, name, params):
        """Runs the plant for RUN s; (exit status, log, odom messages, joint_states
        messages)."""
        cap = Capture()
        log = WORK / f"{name}.log"
        try:
            rc = ros_harness.run_to_end(
                command(name, {"mode": "realtime", "duration": RUN, "end_delay": 0, **params}),
                ENV, log, timeout=NODE_TIMEOUT)
            deadline = time.time() + 5  # the last messages in flight
            while time.time() < deadline and not (cap.odom and cap.joints):
                time.sleep(0.05)
        finally:
            cap.close()
        self.assertTrue(cap.odom and cap.joints, "no odom / joint_states: " + log.read_text())
        return rc, log.read_text(), cap.odom, cap.joints

    def test_former_names_warn_and_apply(self):
        params = {"cmd_timeout": 0.3, "odom_frame": "odom_old", "base_frame": "base_old",
                  "pose_variance": 0.0025, "twist_variance": 4, "left_joint": "lj",
                  "right_joint": "rj"}  # an integer variance is a number too
        rc, log, odoms, joints = self.accepted_run("former_names", params)
        self.assertEqual(rc, 0, log[-2000:])
        for old, new in RENAMED.items():
            self.assertIn(f"~{old} is deprecated: use ~{new}", log)
        odom, joints = odoms[0], joints[0]
        self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("odom_old", "base_old"))
        self.assertEqual([odom.pose.covariance[i * 7] for i in range(6)], [0.0025] * 6)
        self.assertEqual([odom.twist.covariance[i * 7] for i in range(6)], [4.0] * 6)
        self.assertEqual(list(joints.name), ["lj", "rj"])

    def test_new_names_without_warning(self):
        pose = [0.001, 0.002, 1000000.0, 1000000.0, 1000000.0, 0.03]  # diff_drive's usual form
        twist = [0.004, 0.005, 1000000, 1000000, 1000000, 0.06]  # integers are numbers
        params = {"cmd_vel_timeout": 0.3, "odom_frame_id": "odom_new",
                  "base_frame_id": "base_new", "left_wheel": "lw", "right_wheel": "rw",
                  "pose_covariance_diagonal": pose, "twist_covariance_diagonal": twist,
                  "enable_odom_tf": False, "odom_source": "wheels",
                  "wheel_radius_multiplier": 1.1, "wheel_separation_multiplier": 0.8}
        rc, log, odoms, joints = self.accepted_run("new_names", params)
        self.assertEqual(rc, 0, log[-2000:])
        # the odometry's twist: its wheel radius and track (the true ones times the
        # multipliers) on the encoder rates of the same instant
        rates = {j.header.stamp: j.velocity for j in joints}
        pairs = [(o.twist.twist, rates[o.header.stamp]) for o in odoms
                 if o.header.stamp in rates]
        self.assertGreater(len(pairs), 10)
        self.assertGreater(max(w[0] + w[1] for _, w in pairs), 2.0, "the robot did not move")
        for tw, (wl, wr) in pairs:
            self.assertAlmostEqual(tw.linear.x, 1.1 * WHEEL_R * (wl + wr) / 2, delta=1e-12)
            self.assertAlmostEqual(tw.angular.z, 1.1 * WHEEL_R * (wr - wl) / (0.8 * TRACK),
                                   delta=1e-12)
        odom, joints = odoms[0], joints[0]
        self.assertNotIn("deprecated", log)
        self.assertIn("no odom tf", log)  # enable_odom_tf = publish_tf
        self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("odom_new", "base_new"))
        self.assertEqual([odom.pose.covariance[i * 7] for i in range(6)], pose)
        self.assertEqual([odom.twist.covariance[i * 7] for i in range(6)],
                         [float(x) for x in twist])
        self.assertEqual(list(joints.name), ["lw", "rw"])

    def expect_refused(self, name, params, needle):
        r = subprocess.run(command(name, params), env=ENV, capture_output=True, text=True,
                           timeout=NODE_TIMEOUT)
        out = r.stdout + r.stderr
        self.assertEqual(r.returncode, 2, out)
        self.assertIn(needle, out)

    def test_both_names_refused(self):
        cases = [({"cmd_timeout": 0.3, "cmd_vel_timeout": 0.3},
                  "~cmd_vel_timeout: set together with ~cmd_timeout, its former name: set only "
                  "~cmd_vel_timeout"),
                 ({"pose_variance": 0.1, "pose_covariance_diagonal": [1, 1, 1, 1, 1, 1]},
                  "~pose_covariance_diagonal: set together with ~pose_variance, its former name"),
                 ({"odom_frame": "a", "odom_frame_id": "a"},
                  "~odom_frame_id: set together with ~odom_frame, its former name"),
                 ({"publish_tf": False, "enable_odom_tf": False},
                  "~publish_tf: set together with ~enable_odom_tf: set only ~publish_tf")]
        for i, (params, needle) in enumerate(cases):
            with self.subTest(needle=needle):
                self.expect_refused(f"both{i}", params, needle)

    def test_bad_values_refused(self):
        cases = [({"pose_covariance_diagonal": [1, 1, 1, 1, 1]},
                  "~pose_covariance_diagonal: must be a list of 6 numbers, not 5"),
                 ({"twist_covariance_diagonal": [1, 1, 1, 1, 1, -1]},
                  "~twist_covariance_diagonal: every value must be finite and >= 0"),
                 ({"twist_covariance_diagonal": [1, 1, 1, 1, 1, float("nan")]},
                  "~twist_covariance_diagonal: every value must be finite and >= 0"),
                 ({"pose_covariance_diagonal": [1, 1, "a", 1, 1, 1]},
                  "~pose_covariance_diagonal: [2] must be a number"),
                 ({"pose_covariance_diagonal": 0.1},
                  "~pose_covariance_diagonal: must be a list of 6 numbers"),
                 ({"odom_source": "gps"},
                  "~odom_source: 'gps' is not one of truth|wheels|wheels_tilt"),
                 ({"publish_tf": "maybe"}, "~publish_tf: must be a boolean"),
                 ({"diagnostic_period": 0}, "~diagnostic_period: must be finite and > 0"),
                 ({"wheel_radius_multiplier": -1},
                  "~wheel_radius_multiplier: must be finite and > 0"),
                 ({"left_wheel_frame": "w", "right_wheel_frame": "w"},
                  "~left_wheel_frame: must not be empty nor right_wheel_frame")]
        for i, (params, needle) in enumerate(cases):
            with self.subTest(needle=needle):
                self.expect_refused(f"bad{i}", params, needle)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
