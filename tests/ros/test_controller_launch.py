#!/usr/bin/env python3
"""controller.launch, the controller alone as on a robot (wall time, no plant), with the two
references that need no scenario: reference:=FILE (a reference-only file,
config/references/l_turn.yaml) starts and latches that reference on reference_path; with
reference_topic:= an untimed planner path (every stamp 0, identity orientations) is taken and
its time-parameterisation latched on reference_path. A reference file holding a simulation's
key stops the node naming the file and the key. Parameters an earlier launch left on the
master are not taken."""

import math
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SOURCE = Path(ARGS.source)
LAUNCH = SOURCE / "ros/launch/controller.launch"
REFERENCE = SOURCE / "config/references/l_turn.yaml"
L_TURN_END = (2.5, 1.3)  # 2 m, a quarter turn left of radius 0.5 m, 0.8 m
WAIT = 60.0  # [s] of wall time for the latched reference_path (the node waits 2 s for tf)


def launch(*args: str, log: str):
    return ros_harness.spawn(
        ["roslaunch", "-p", str(PORT), str(LAUNCH), "tf_timeout:=0.5", *args], ENV, WORK / log
    )


class ControllerLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        rospy.init_node("launch_test", anonymous=True, disable_signals=True)

    def reference_path(self):
        import rospy
        from nav_msgs.msg import Path as PathMsg

        return rospy.wait_for_message("reference_path", PathMsg, timeout=WAIT)

    def test_a_reference_only_file_starts_and_is_latched(self):
        proc = launch(f"reference:={REFERENCE}", log="file.log")
        try:
            path = self.reference_path()
        finally:
            ros_harness.stop(proc)
        log = (WORK / "file.log").read_text()
        self.assertIn(f"reference {REFERENCE}", log)
        self.assertNotIn("FATAL", log)
        end = path.poses[-1].pose.position
        self.assertAlmostEqual(end.x, L_TURN_END[0], delta=1e-9)
        self.assertAlmostEqual(end.y, L_TURN_END[1], delta=1e-9)
        self.assertEqual(path.header.frame_id, "odom")

    def test_parameters_an_earlier_launch_left_are_not_taken(self):
        """sim.launch leaves ~sync_imu true and ~scenario on the master; controller.launch on
        the same master (clear_params) starts with its own parameters, not those."""
        import rospy

        rospy.set_param("/lpv_tracker_controller/sync_imu", True)  # needs trigger = odom
        rospy.set_param("/lpv_tracker_controller/reference_topic", "/stale_plan")
        proc = launch(f"reference:={REFERENCE}", log="stale.log")
        try:
            path = self.reference_path()
        finally:
            ros_harness.stop(proc)
        log = (WORK / "stale.log").read_text()
        self.assertNotIn("FATAL", log)
        self.assertAlmostEqual(path.poses[-1].pose.position.x, L_TURN_END[0], delta=1e-9)

    def test_an_untimed_topic_path_is_time_parameterised(self):
        import rospy
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path as PathMsg

        pub = rospy.Publisher("plan", PathMsg, queue_size=1, latch=True)
        plan = PathMsg()
        plan.header.frame_id = "odom"
        for k in range(31):  # 1.5 m along y, stamps 0, identity orientations
            ps = PoseStamped()
            ps.pose.position.x, ps.pose.position.y = 1.0, 0.05 * k
            ps.pose.orientation.w = 1.0
            plan.poses.append(ps)
        pub.publish(plan)
        proc = launch("reference_topic:=/plan", log="topic.log")
        try:
            path = self.reference_path()
        finally:
            ros_harness.stop(proc)
            pub.unregister()
        log = (WORK / "topic.log").read_text()
        self.assertIn("new untimed reference path, 31 poses: 1.50 m in ", log)
        # every path_resolution (0.05 s) at most 0.3 m/s: more poses than the plan's 31
        self.assertGreater(len(path.poses), 31)
        first, last = path.poses[0].pose, path.poses[-1].pose
        self.assertAlmostEqual(last.position.y, 1.5, delta=1e-9)
        yaw = 2 * math.atan2(first.orientation.z, first.orientation.w)
        self.assertAlmostEqual(yaw, math.pi / 2, delta=1e-9)  # from the geometry

    def test_a_reference_file_with_a_simulation_key_is_refused(self):
        bad = WORK / "with_robot.yaml"
        bad.write_text("robot: ../robots/default.yaml\n" + REFERENCE.read_text())
        rc = ros_harness.run_to_end(
            ["roslaunch", "-p", str(PORT), str(LAUNCH), f"reference:={bad}"],
            ENV,
            WORK / "bad.log",
            timeout=60,
        )
        log = (WORK / "bad.log").read_text()
        self.assertIsNotNone(rc, log[-2000:])
        self.assertIn(f"~reference_file: {bad}: robot: unknown key", log)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(
            argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False
        )
    sys.exit(0 if result.result.wasSuccessful() else 1)
