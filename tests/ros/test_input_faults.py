#!/usr/bin/env python3
"""Input faults, in real time: the plant runs paper_ramps.yaml, the controller (trigger timer,
as on a robot) reads odom and IMU through a relay in this test, which passes, corrupts (NaN) or
stops them. Each fault must give zero cmd_vel and an ERROR diagnostic naming it; stopping the
IMU stops the robot within the timeout (plus the motors' speed ramp); good input resumes
tracking."""

import math
import subprocess
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
# paper_ramps: its reference (47 s) outlasts the fault sequence (~12 s)
SCENARIO = str(Path(ARGS.source) / "config/scenarios/paper_ramps.yaml")
TIMEOUT = 0.1  # [s] imu_timeout = odom_timeout of the controller
REACT = 0.25  # [s] allowed for a fault to reach cmd_vel (relay + timer + loaded machine)
STOP = 0.6  # [s] after the IMU stops the robot is below STOPPED_SPEED (timeout + 3 m/s^2 ramp)
STOPPED_SPEED = 0.03  # [m/s]
MOVING_SPEED = 0.1  # [m/s]


class Relay:
    """odom -> relay/odom, imu/data_raw -> relay/imu in mode pass | nan | stop (| nan_twist)."""

    def __init__(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        self.lock = threading.Lock()
        self.imu_mode = "pass"
        self.odom_mode = "pass"
        self.cmds = []  # (wall time, v, omega)
        self.diags = []  # (wall time, level, message)
        self.speeds = []  # (wall time, plant forward speed)
        self.pub_odom = rospy.Publisher("relay/odom", Odometry, queue_size=10, tcp_nodelay=True)
        self.pub_imu = rospy.Publisher("relay/imu", Imu, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, tcp_nodelay=True)
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, tcp_nodelay=True)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, tcp_nodelay=True)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag)

    def on_odom(self, m):
        with self.lock:
            self.speeds.append((time.time(), m.twist.twist.linear.x))
            mode = self.odom_mode
        if mode == "nan":
            m.pose.pose.position.x = math.nan
        if mode == "nan_twist":
            m.twist.twist.angular.z = math.nan
        if mode != "stop":
            self.pub_odom.publish(m)

    def on_imu(self, m):
        if self.imu_mode == "nan":
            m.angular_velocity.y = math.nan
        if self.imu_mode != "stop":
            self.pub_imu.publish(m)

    def on_cmd(self, m):
        with self.lock:
            self.cmds.append((time.time(), m.linear.x, m.angular.z))

    def on_diag(self, m):
        for s in m.status:
            if s.name.endswith("inputs"):
                with self.lock:
                    self.diags.append((time.time(), s.level, s.message))

    def window(self, series, t0, t1):
        with self.lock:
            return [x for x in series if t0 <= x[0] <= t1]


class InputFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.plant = ros_harness.spawn(
            [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=realtime",
             "_duration:=40"], ENV, WORK / "plant.log")
        cls.controller = ros_harness.spawn(
            [str(devel / "lpv_tracker_controller"), f"_scenario:={SCENARIO}",
             "_trigger:=timer", f"_imu_timeout:={TIMEOUT}", f"_odom_timeout:={TIMEOUT}",
             "_diagnostic_period:=0.2", "odom:=relay/odom", "imu/data_raw:=relay/imu"],
            ENV, WORK / "controller.log")
        rospy.init_node("input_fault_relay", anonymous=True, disable_signals=True)
        cls.relay = Relay()

    @classmethod
    def tearDownClass(cls):
        ros_harness.stop(cls.controller)
        ros_harness.stop(cls.plant)

    def phase(self, imu="pass", odom="pass", seconds=1.0):
        self.relay.imu_mode, self.relay.odom_mode = imu, odom
        t0 = time.time()
        time.sleep(seconds)
        return t0, time.time()

    def assert_tracking(self, t0, t1, what):
        cmds = self.relay.window(self.relay.cmds, t0 + REACT, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(abs(v) > 1e-3 for _, v, _ in cmds), f"{what}: zero cmd_vel {cmds[:5]}")
        diags = self.relay.window(self.relay.diags, t0 + REACT, t1)
        self.assertTrue(diags and all(level == 0 for _, level, _ in diags), f"{what}: {diags}")

    def assert_stopped(self, t0, t1, needle, what):
        cmds = self.relay.window(self.relay.cmds, t0 + REACT, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"{what}: {cmds[:5]}")
        diags = self.relay.window(self.relay.diags, t0, t1 + REACT)
        errors = [m for _, level, m in diags if level == 2]
        self.assertTrue(any(needle in m for m in errors), f"{what}: diagnostics {diags}")

    def test_faults_in_sequence(self):
        deadline = time.time() + 20
        while time.time() < deadline and not any(v > 0.05 for _, v, _ in self.relay.cmds):
            time.sleep(0.05)
        self.assertTrue(any(v > 0.05 for _, v, _ in self.relay.cmds),
                        "the controller never commanded motion")
        self.assert_tracking(*self.phase(seconds=1.0), "start")

        self.assert_stopped(*self.phase(imu="nan", seconds=0.6), "non-finite IMU", "NaN IMU")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN IMU")

        t0, t1 = self.phase(imu="stop", seconds=1.0)
        self.assert_stopped(t0, t1, "IMU stale", "IMU stopped")
        speeds = self.relay.window(self.relay.speeds, t0 + STOP, t1)
        self.assertTrue(speeds and all(abs(v) < STOPPED_SPEED for _, v in speeds),
                        f"robot still moving {speeds[:3]}")
        t0, t1 = self.phase(seconds=1.5)
        self.assert_tracking(t0, t1, "after IMU stop")
        speeds = self.relay.window(self.relay.speeds, t1 - 0.3, t1)
        self.assertTrue(speeds and all(v > MOVING_SPEED for _, v in speeds), f"{speeds[:3]}")

        self.assert_stopped(*self.phase(odom="nan", seconds=0.6), "non-finite odometry",
                            "NaN odometry")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN odometry")
        self.assert_stopped(*self.phase(odom="nan_twist", seconds=0.6), "non-finite odometry",
                            "NaN odometry twist")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN odometry twist")
        self.assert_stopped(*self.phase(odom="stop", seconds=0.6), "odometry stale",
                            "odometry stopped")
        self.assert_tracking(*self.phase(seconds=1.0), "after odometry stop")


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
