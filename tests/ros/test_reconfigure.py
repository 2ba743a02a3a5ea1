#!/usr/bin/env python3
"""Runtime tuning of the controller node through dynamic_reconfigure (~tuning, docs/ros.md
"Runtime tuning"), with dynamic_reconfigure's Python client.

The test is the robot: a kinematic one (it moves exactly as commanded) driving the controller
in handshake, one IMU sample and one odometry message per step (trigger odom), the next only
after the step's cmd_vel came back. The server starts at the node's ~ parameters; a lower
linear_max_velocity is applied (cmd_vel comes down to it and stays within it, tracking_status says
command_limited); invalid changes (kalman_r = 0, min_velocity > 0, an unknown tilt mode) are
refused naming the field in last_rejection, the client gets the values in force back, and the
limit stays in force."""

import math
import sys
import threading
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = str(Path(ARGS.source) / "config/scenarios/short_test.yaml")  # v_r0 0.4 m/s first
V_MAX, A_MAX = 1.0, 2.0  # [m/s, m/s^2] ~linear/x limits at start
V_TUNED = 0.15  # [m/s] the tuned linear_max_velocity
REPLY = 10.0  # [s] at most for a step's cmd_vel (a loaded machine)
EPS = 1e-9


class KinematicRobot:
    """Publishes imu/data_raw and odom stamped now, waits for the cmd_vel, moves by it."""

    def __init__(self):
        import rospy
        from geometry_msgs.msg import Twist
        from lpv_tracker.msg import TrackingStatus
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        self.rospy, self.Imu, self.Odometry, self.Twist = rospy, Imu, Odometry, Twist
        self.x = self.y = self.psi = 0.0
        self.last_t = None
        self.cmd = None
        self.status = None
        self.got = threading.Event()  # this step's tracking_status
        self.got_cmd = threading.Event()  # this step's cmd_vel (another topic: any order)
        self.imu_pub = rospy.Publisher("imu/data_raw", Imu, queue_size=10, tcp_nodelay=True)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, tcp_nodelay=True)
        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status, tcp_nodelay=True)

    def on_cmd(self, m):
        self.cmd = m
        self.got_cmd.set()

    def on_status(self, m):
        self.status = m
        self.got.set()

    def wait_connected(self):
        deadline = self.rospy.get_time() + 30
        while self.rospy.get_time() < deadline:
            if self.imu_pub.get_num_connections() and self.odom_pub.get_num_connections():
                return True
            self.rospy.sleep(0.05)
        return False

    def step(self):
        """One control step: (v, omega, tracking_status), or None without an answer."""
        now = self.rospy.Time.now()
        t = now.to_sec()
        if self.last_t is not None and self.cmd is not None:
            dt = t - self.last_t
            self.x += self.cmd.linear.x * math.cos(self.psi) * dt
            self.y += self.cmd.linear.x * math.sin(self.psi) * dt
            self.psi += self.cmd.angular.z * dt
        self.last_t = t
        imu = self.Imu()
        imu.header.stamp, imu.header.frame_id = now, "base_link"
        imu.orientation_covariance[0] = -1.0
        imu.linear_acceleration.z = 9.81
        odom = self.Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = now, "odom", "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y = self.x, self.y
        odom.pose.pose.orientation.z = math.sin(self.psi / 2)
        odom.pose.pose.orientation.w = math.cos(self.psi / 2)
        odom.twist.twist = self.Twist() if self.cmd is None else self.cmd
        self.got.clear()
        self.got_cmd.clear()
        self.imu_pub.publish(imu)
        self.odom_pub.publish(odom)
        # Both answers of this step (published cmd_vel first, but two topics arrive in any
        # order): its status, and its cmd_vel unless the status says none was published.
        if not self.got.wait(REPLY):
            return None
        if self.status.cmd_published and not self.got_cmd.wait(REPLY):
            return None
        if self.cmd is None:
            return None
        return self.cmd.linear.x, self.cmd.angular.z, self.status

    def run(self, seconds):
        """Steps for `seconds` of clock time: [(v, omega, status)]."""
        out, t_end = [], self.rospy.get_time() + seconds
        while self.rospy.get_time() < t_end:
            r = self.step()
            if r is None:
                raise AssertionError("no cmd_vel / tracking_status within %.0f s" % REPLY)
            out.append(r)
        return out


class Reconfigure(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.controller = ros_harness.spawn(
            [
                str(devel / "lpv_tracker_controller"),
                f"_scenario:={SCENARIO}",
                "_trigger:=odom",
                "_odom_timeout:=1.0",
                "_imu_timeout:=1.0",
                "_imu_frame:=base_link",
                "_tf_timeout:=0",
                "_kalman_r:=0.0004",
                "_linear/x/has_velocity_limits:=true",
                f"_linear/x/max_velocity:={V_MAX}",
                "_linear/x/has_acceleration_limits:=true",
                f"_linear/x/max_acceleration:={A_MAX}",
            ],
            ENV,
            WORK / "controller.log",
        )
        rospy.init_node("reconfigure_test", anonymous=True, disable_signals=True)
        cls.robot = KinematicRobot()

    @classmethod
    def tearDownClass(cls):
        ros_harness.stop(cls.controller)

    def test_valid_change_applies_and_invalid_ones_are_refused(self):
        import dynamic_reconfigure.client

        client = dynamic_reconfigure.client.Client("lpv_tracker_controller/tuning", timeout=60)
        start = client.get_configuration(timeout=30)
        self.assertEqual(start["linear_max_velocity"], V_MAX)
        self.assertEqual(start["linear_min_velocity"], -V_MAX)
        self.assertEqual(start["linear_max_acceleration"], A_MAX)
        self.assertTrue(start["linear_has_velocity_limits"])
        self.assertFalse(start["angular_has_velocity_limits"])
        self.assertEqual(start["kalman_r"], 0.0004)
        self.assertEqual(start["tilt_mode"], "feedforward")
        self.assertEqual(start["last_rejection"], "")
        self.assertTrue(self.robot.wait_connected(), "the controller did not subscribe")

        before = self.robot.run(2.0)
        v_before = max(v for v, _, _ in before[len(before) // 2 :])
        self.assertGreater(v_before, V_TUNED + 0.1, "tracking the 0.4 m/s line before")

        answer = client.update_configuration({"linear_max_velocity": V_TUNED})
        self.assertEqual(answer["linear_max_velocity"], V_TUNED)
        self.assertEqual(answer["last_rejection"], "")
        # within V_TUNED from the next step on (the velocity limit wins over A_MAX): the
        # answer came after the change was applied, the next step after the answer
        steady = self.robot.run(2.0)
        self.assertLessEqual(max(abs(v) for v, _, _ in steady), V_TUNED + EPS)
        self.assertGreater(max(v for v, _, _ in steady), V_TUNED - 0.01, "the limit binds")
        self.assertTrue(any(s.command_limited for _, _, s in steady))

        for change, field in (
            ({"kalman_r": 0.0, "linear_max_velocity": 0.5}, "kalman_r: "),
            ({"linear_min_velocity": 0.2}, "linear_min_velocity: "),
            ({"tilt_mode": "sideways"}, "tilt_mode: "),
        ):
            answer = client.update_configuration(change)
            self.assertTrue(answer["last_rejection"].startswith(field), answer["last_rejection"])
            self.assertEqual(answer["linear_max_velocity"], V_TUNED, field)
            self.assertEqual(answer["linear_min_velocity"], -V_MAX, field)
            self.assertEqual(answer["kalman_r"], 0.0004, field)
            self.assertEqual(answer["tilt_mode"], "feedforward", field)
        refused = self.robot.run(1.0)
        self.assertLessEqual(max(abs(v) for v, _, _ in refused), V_TUNED + EPS)
        print(
            f"v before {v_before:.3f} m/s; after linear_max_velocity {V_TUNED}: max "
            f"{max(abs(v) for v, _, _ in steady):.4f} m/s over {len(steady)} steps; refused: "
            f"{answer['last_rejection']}"
        )


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(
            argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False
        )
    sys.exit(0 if result.result.wasSuccessful() else 1)
