#!/usr/bin/env python3
"""The reference from a topic (a planner's nav_msgs/Path with a stamp on every pose) instead of
the scenario's: sim.launch in lockstep with reference_topic set; this test publishes a latched
straight line at 0.3 m/s and checks the robot follows it in time."""

import math
import sys
import threading
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = Path(ARGS.source) / "config/scenarios/short_test.yaml"
LAUNCH = Path(ARGS.source) / "ros/launch/sim.launch"
START = 1.0  # [s] the plant's start_time: sim time of plant time 0
SPEED = 0.3  # [m/s]
DURATION = 6.0  # [s] of simulation
PATH_END = 5.0  # [s] after START the path ends (then the robot holds the end pose)
FINAL_X_TOL = 0.05  # [m]
FINAL_CROSS_TOL = 0.02  # [m]
SPEED_RTOL = 1e-6  # stamps are rounded to 1 ns over 0.1 s segments


class ReferenceTopic(unittest.TestCase):
    def test_follows_the_planner_path(self):
        import rospy
        from geometry_msgs.msg import PoseStamped
        from lpv_tracker.msg import TrackingStatus
        from nav_msgs.msg import Odometry, Path as PathMsg

        rospy.init_node("planner", anonymous=True, disable_signals=True)
        pub = rospy.Publisher("planner/path", PathMsg, queue_size=1, latch=True)
        path = PathMsg()
        path.header.frame_id = "odom"
        for k in range(int(PATH_END / 0.1) + 1):
            ps = PoseStamped()
            ps.header.stamp = rospy.Time.from_sec(START + 0.1 * k)
            ps.pose.position.x = SPEED * 0.1 * k
            ps.pose.orientation.w = 1.0
            path.poses.append(ps)
        pub.publish(path)
        lock = threading.Lock()
        status, odom = [], []

        def on_status(m):
            with lock:
                status.append(m)

        def on_odom(m):
            with lock:
                odom.append(m)

        rospy.Subscriber("tracking_status", TrackingStatus, on_status)
        rospy.Subscriber("odom", Odometry, on_odom)
        rc = ros_harness.run_to_end(
            ["roslaunch", "-p", str(PORT), str(LAUNCH), f"scenario:={SCENARIO}",
             "mode:=lockstep", "reference_topic:=planner/path", f"duration:={DURATION}"],
            ENV, WORK / "roslaunch.log", timeout=50)
        log = (WORK / "roslaunch.log").read_text()
        self.assertEqual(rc, 0, log[-3000:])
        self.assertIn("new reference path, 51 poses over 5.00 s", log)
        with lock:
            self.assertGreater(len(status), 500)
            last, pose = status[-1], odom[-1].pose.pose.position
        self.assertFalse(last.no_reference)
        self.assertTrue(last.reference_finished)
        self.assertAlmostEqual(pose.x, SPEED * PATH_END, delta=FINAL_X_TOL)
        self.assertLess(abs(pose.y), FINAL_CROSS_TOL)
        moving = [s for s in status if 0.5 < s.reference_time < PATH_END]
        self.assertTrue(moving and all(math.isclose(s.v_r0, SPEED, rel_tol=SPEED_RTOL) for s in moving))


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
