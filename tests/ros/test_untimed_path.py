#!/usr/bin/env python3
"""An untimed planner path (navfn / global_planner style: every pose stamped with the same time,
identity orientations) on the reference topic: sim.launch in lockstep on short_test.yaml
without its push (its start offset of 3 cm and 3 deg, its 15 deg ramps kept). The path runs
2 m along x over the ramps, turns left at (2, 0) and ends at (2, 0.8), a pose every 5 cm. The
controller time-parameterises it (default ~path_*: 0.3 m/s, 0.3 m/s^2, 1 rad/s, fillet radius
0.5 m; no command limits in sim.launch) and the robot follows it.

Stated bounds (lockstep): |e2| <= E2_MAX everywhere (the start offset is 3 cm) and
<= E2_MAX_AFTER_START once the start offset has decayed; the final position within END_TOL of
(2, 0.8); the reference speed never above 0.3 m/s and |omega_r| never above 1 rad/s; the
reference starts at rest and ends finished at rest."""

import math
import sys
import threading
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SOURCE = Path(ARGS.source)
LAUNCH = SOURCE / "ros/launch/sim.launch"
CORNER, END = (2.0, 0.0), (2.0, 0.8)
STEP = 0.05  # [m] between poses
PLAN_STAMP = 42.0  # [s] every pose's stamp (a planner's planning time)
V_MAX, OMEGA_MAX = 0.3, 1.0  # [m/s], [rad/s] the node's default ~path_* limits
DURATION = 11.5  # [s] of simulation: the path takes about 9.6 s from the first odometry
E2_MAX = 0.035  # [m] over the whole run (the start offset is 0.03 m; measured 0.030)
E2_MAX_AFTER_START = 0.005  # [m] from AFTER_START on (measured 0.0004)
AFTER_START = 3.0  # [s] of reference time
END_TOL = 0.01  # [m] final position (measured 0.0001)


def scenario_without_push() -> Path:
    """short_test.yaml with its robot path absolute and no disturbances."""
    text = (SOURCE / "config/scenarios/short_test.yaml").read_text()
    robot = SOURCE / "config/robots/default.yaml"
    text = text.replace("robot: ../robots/default.yaml", f"robot: {robot}")
    head, sep, _ = text.partition("\ndisturbances:")
    assert sep, "short_test.yaml has no disturbances section any more: update this test"
    path = WORK / "short_test_no_push.yaml"
    path.write_text(head + "\n")
    return path


def planner_poses():
    """(x, y) every STEP along (0, 0) -> CORNER -> END."""
    n1 = round(CORNER[0] / STEP)
    pts = [(STEP * k, 0.0) for k in range(n1 + 1)]
    n2 = round((END[1] - CORNER[1]) / STEP)
    pts += [(CORNER[0], STEP * k) for k in range(1, n2 + 1)]
    return pts


class UntimedPath(unittest.TestCase):
    def test_a_planner_path_is_time_parameterised_and_followed(self):
        import rospy
        from geometry_msgs.msg import PoseStamped
        from lpv_tracker.msg import TrackingStatus
        from nav_msgs.msg import Odometry
        from nav_msgs.msg import Path as PathMsg

        rospy.init_node("planner", anonymous=True, disable_signals=True)
        pub = rospy.Publisher("planner/path", PathMsg, queue_size=1, latch=True)
        path = PathMsg()
        path.header.frame_id = "odom"
        path.header.stamp = rospy.Time.from_sec(PLAN_STAMP)
        for x, y in planner_poses():
            ps = PoseStamped()
            ps.header.frame_id = "odom"
            ps.header.stamp = rospy.Time.from_sec(PLAN_STAMP)
            ps.pose.position.x, ps.pose.position.y = x, y
            ps.pose.orientation.w = 1.0  # identity: the planner gives no heading
            path.poses.append(ps)
        pub.publish(path)
        lock = threading.Lock()
        status, odom, ref_paths = [], [], []

        def on_status(m):
            with lock:
                status.append(m)

        def on_odom(m):
            with lock:
                odom.append(m)

        def on_ref(m):
            with lock:
                ref_paths.append(m)

        rospy.Subscriber("tracking_status", TrackingStatus, on_status)
        rospy.Subscriber("odom", Odometry, on_odom)
        rospy.Subscriber("reference_path", PathMsg, on_ref)
        rc = ros_harness.run_to_end(
            [
                "roslaunch",
                "-p",
                str(PORT),
                str(LAUNCH),
                f"scenario:={scenario_without_push()}",
                "mode:=lockstep",
                "reference_topic:=planner/path",
                f"duration:={DURATION}",
            ],
            ENV,
            WORK / "roslaunch.log",
            timeout=120,
        )
        log = (WORK / "roslaunch.log").read_text()
        self.assertEqual(rc, 0, log[-3000:])
        n = len(planner_poses())
        self.assertIn(f"new untimed reference path, {n} poses: ", log)
        self.assertIn("(1 corners, 0 tightened)", log)
        with lock:
            self.assertGreater(len(status), 1000)
            last, pose = status[-1], odom[-1].pose.pose.position
            ref = ref_paths[-1] if ref_paths else None
        self.assertFalse(last.no_reference)
        self.assertTrue(last.reference_finished)
        self.assertEqual(last.v_r0, 0.0)
        end_error = math.hypot(pose.x - END[0], pose.y - END[1])
        moving = [s for s in status if not s.reference_finished and not s.no_reference]
        e2_max = max(abs(s.e2) for s in moving)
        e2_late = max(abs(s.e2) for s in moving if s.reference_time > AFTER_START)
        print(
            f"untimed path: max |e2| {e2_max:.4f} m, after {AFTER_START} s {e2_late:.4f} m, "
            f"end position error {end_error:.4f} m, {len(moving)} steps",
            file=sys.stderr,
        )
        self.assertLess(end_error, END_TOL)
        self.assertLess(e2_max, E2_MAX)
        self.assertLess(e2_late, E2_MAX_AFTER_START)
        self.assertEqual(moving[0].v_r0, 0.0)  # from rest
        self.assertLess(moving[0].reference_time, 0.02)  # started at the first odometry step
        self.assertTrue(all(s.v_r0 <= V_MAX + 1e-9 for s in moving))
        self.assertTrue(all(abs(s.omega_r) <= OMEGA_MAX + 1e-9 for s in moving))
        # cruising at v_max, times the slope hook's cos(theta_hat) when the estimators exist as
        # the path comes (before or after the first odometry: level ground, 0.999 bounds it)
        self.assertGreater(max(s.v_r0 for s in moving), 0.999 * V_MAX)
        # headings from the geometry: +y after the corner, though every orientation is identity
        self.assertAlmostEqual(moving[-1].psi_r, math.pi / 2, delta=1e-6)
        # reference_path: the time-parameterised path, the fillet and the end
        self.assertIsNotNone(ref)
        self.assertAlmostEqual(ref.poses[-1].pose.position.x, END[0], delta=1e-9)
        self.assertAlmostEqual(ref.poses[-1].pose.position.y, END[1], delta=1e-9)
        corner_gap = min(
            math.hypot(p.pose.position.x - CORNER[0], p.pose.position.y - CORNER[1])
            for p in ref.poses
        )
        fillet_gap = 0.5 * (math.sqrt(2) - 1)  # R (sqrt 2 - 1): corner to the fillet's middle
        self.assertAlmostEqual(corner_gap, fillet_gap, delta=0.01)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(
            argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False
        )
    sys.exit(0 if result.result.wasSuccessful() else 1)
