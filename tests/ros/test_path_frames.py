#!/usr/bin/env python3
"""A planner's path in another frame than the odometry's: sim.launch in lockstep with
reference_topic set; this test publishes the static transform map -> odom and a straight line
in `map`. The controller transforms it into odom on receipt: the reference it reports in
tracking_status is the line in odom coordinates (not the map coordinates taken as odom's), and
the robot follows it. Mid-run a second path in a frame tf does not know is rejected, naming the
frame, in the log and the diagnostics; the robot keeps following the first path."""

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
PATH_END = 5.0  # [s] after START the path ends
# map -> odom: odom's origin at (2, -1) in map, rotated by 0.5 rad; the path starts there and
# runs along odom's x axis (heading 0.5 rad in map)
MAP_ODOM = (2.0, -1.0, 0.5)
REF_TOL = 1e-9  # [m], [rad] reported reference vs the transformed pose
FINAL_X_TOL = 0.1  # [m] (the path came when the run had begun: a lag to catch up)
FINAL_CROSS_TOL = 0.03  # [m]
BAD_AFTER = 200  # tracking_status messages before the path in an unknown frame is published


def map_pose(k):
    """Pose k of the line (0.1 s apart) in map: x, y [m], yaw [rad]."""
    x0, y0, yaw = MAP_ODOM
    s = SPEED * 0.1 * k
    return x0 + s * math.cos(yaw), y0 + s * math.sin(yaw), yaw


class PathFrames(unittest.TestCase):
    def test_a_map_path_is_followed_in_odom_and_an_unknown_frame_rejected(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PoseStamped, TransformStamped
        from lpv_tracker.msg import TrackingStatus
        from nav_msgs.msg import Odometry
        from nav_msgs.msg import Path as PathMsg
        from tf2_msgs.msg import TFMessage

        rospy.init_node("planner", anonymous=True, disable_signals=True)
        tf_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "map", "odom"
        t.transform.translation.x, t.transform.translation.y = MAP_ODOM[:2]
        t.transform.rotation.z = math.sin(MAP_ODOM[2] / 2)
        t.transform.rotation.w = math.cos(MAP_ODOM[2] / 2)
        tf_pub.publish(TFMessage(transforms=[t]))

        def path_msg(frame):
            path = PathMsg()
            path.header.frame_id = frame
            for k in range(int(PATH_END / 0.1) + 1):
                ps = PoseStamped()
                ps.header.stamp = rospy.Time.from_sec(START + 0.1 * k)
                x, y, yaw = map_pose(k)
                ps.pose.position.x, ps.pose.position.y = x, y
                ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
                path.poses.append(ps)
            return path

        pub = rospy.Publisher("planner/path", PathMsg, queue_size=1, latch=True)
        lock = threading.Lock()
        status, odom, diags = [], [], []
        sent = {}

        def on_status(m):
            with lock:
                status.append(m)
                n = len(status)
            if n == 1:  # the controller is up (its tf listener too): the path in map
                pub.publish(path_msg("map"))
            if n == BAD_AFTER:
                sent["bad"] = m.header.stamp
                pub.publish(path_msg("nowhere"))

        def on_odom(m):
            with lock:
                odom.append(m)

        def on_diag(m):
            with lock:
                diags.extend(s for s in m.status if s.name.endswith("inputs"))

        rospy.Subscriber("tracking_status", TrackingStatus, on_status, queue_size=10000)
        rospy.Subscriber("odom", Odometry, on_odom, queue_size=10000)
        rospy.Subscriber("diagnostics", DiagnosticArray, on_diag, queue_size=10000)
        # max_rate_factor: the second path arrives mid-run, however fast lockstep could go
        rc = ros_harness.run_to_end(
            ["roslaunch", "-p", str(PORT), str(LAUNCH), f"scenario:={SCENARIO}",
             "mode:=lockstep", "reference_topic:=planner/path", f"duration:={DURATION}",
             "start_delay:=1.0", "max_rate_factor:=3"],
            ENV, WORK / "roslaunch.log", timeout=60)
        log = (WORK / "roslaunch.log").read_text()
        self.assertEqual(rc, 0, log[-3000:])
        self.assertIn("new reference path, 51 poses over 5.00 s", log)
        self.assertIn("planner/path rejected (following the previous one): path: poses[0]: no "
                      "transform odom <- nowhere in tf:", log)
        self.assertEqual(log.count("new reference path"), 1)
        with lock:
            last, pose = status[-1], odom[-1].pose.pose.position
            reports = list(status)
            inputs = list(diags)
        self.assertIn("bad", sent)
        self.assertEqual(last.paths_rejected, 1)
        self.assertFalse(last.no_reference)
        self.assertTrue(last.reference_finished)
        self.assertAlmostEqual(pose.x, SPEED * PATH_END, delta=FINAL_X_TOL)
        self.assertLess(abs(pose.y), FINAL_CROSS_TOL)
        # the reference reported = the line in odom: along x from the origin, heading 0
        moving = [s for s in reports if not s.no_reference and not s.reference_finished]
        self.assertGreater(len(moving), 300)
        after_bad = [s for s in moving if s.header.stamp > sent["bad"]]
        self.assertGreater(len(after_bad), 100)
        for s in moving:
            tr = s.header.stamp.to_sec() - START
            self.assertLess(abs(s.x_r - SPEED * tr), REF_TOL, (tr, s.x_r))
            self.assertLess(abs(s.y_r), REF_TOL, (tr, s.y_r))
            self.assertLess(abs(s.psi_r), REF_TOL, (tr, s.psi_r))
        rejected = [d for d in inputs if "new reference path rejected" in d.message]
        self.assertTrue(rejected, [d.message for d in inputs])
        values = {v.key: v.value for v in rejected[0].values}
        self.assertEqual(rejected[0].level, 1)  # WARN: the previous path is followed
        self.assertIn("no transform odom <- nowhere", values.get("last path rejected", ""))


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
