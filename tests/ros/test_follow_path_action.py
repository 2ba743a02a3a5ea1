#!/usr/bin/env python3
"""The FollowPath action of lpv_tracker_controller against the ODE plant in lockstep, recorded
(the plant's ~bag, lossless), with command limits.

The controller gets the plant's odometry through a relay in this test that can hold it: held,
the controller cannot step and the lockstep plant waits for its answer, so a goal or a cancel is
in before the next step at a chosen plant time (a handshake, not timing). One run:
  - bad goals rejected with a result message: an empty path, a NaN in a pose, a frame tf does
    not know, a bad option;
  - goal A (a line at 0.3 m/s): accepted, feedback (progress, errors, limits), then preempted
    by goal B (from the robot's pose, turning 0.5 rad away, 0.4 m/s): result PREEMPTED;
  - goal B canceled: the robot decelerates at the configured limit to a stop, result CANCELED;
  - goal C (1 m from where the robot stopped, untimed as a planner's path: every pose stamped
    alike, identity orientations): SUCCEEDED, stopped at its end.
At every recorded step |v| <= max_velocity, |omega| <= max angular velocity and their changes
are within the acceleration limits: neither the preemption nor the cancel jumps."""

import math
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])


def flat_scenario():
    """short_test.yaml on flat ground, without its push (the goals' paths leave the hump's
    strip, whose side edges would catch a wheel): written into the work directory."""
    src = Path(ARGS.source).resolve() / "config/scenarios/short_test.yaml"
    lines, skip = [], False
    for line in src.read_text().splitlines():
        if line.startswith("robot:"):
            line = f"robot: {src.parent.parent / 'robots/default.yaml'}"
        if line.startswith("  strips:") or line.startswith("disturbances:"):
            skip = True
        elif skip and not line.startswith(" "):
            skip = False
        if not skip:
            lines.append(line)
    out = WORK / "flat.yaml"
    out.write_text("\n".join(lines) + "\n")
    return str(out)


SCENARIO = flat_scenario()
START = 1.0  # [s] the plant's start_time: sim time of plant time 0
DURATION = 11.0  # [s] of plant time
CONTROL_DT = 0.01  # [s]
V_MAX, A_MAX = 0.5, 1.0  # [m/s, m/s^2] linear/x
W_MAX, W_ACC = 2.0, 4.0  # [rad/s, rad/s^2] angular/z
LIMITS = [
    "_linear/x/has_velocity_limits:=true",
    f"_linear/x/max_velocity:={V_MAX}",
    "_linear/x/has_acceleration_limits:=true",
    f"_linear/x/max_acceleration:={A_MAX}",
    "_angular/z/has_velocity_limits:=true",
    f"_angular/z/max_velocity:={W_MAX}",
    "_angular/z/has_acceleration_limits:=true",
    f"_angular/z/max_acceleration:={W_ACC}",
]
# plant times [s] at which the relay holds the odometry for the test's next action
HOLD_BAD, HOLD_A, HOLD_B, HOLD_CANCEL, HOLD_C = 0.2, 0.5, 2.5, 5.0, 6.0
RTOL = 1e-6  # rounding of the recorded float64 values and of the stamps' dt
WAIT = 20.0  # [s] of wall time for an answer of the controller (generous: a loaded machine)
FINAL_TOL = 0.05  # [m] goal C's end


class GatedRelay:
    """odom -> relay/odom; hold(t) keeps back every message from plant time t on until
    release(), which can set the next hold at once. `held` is set once a message was kept
    back; `last` is the newest odometry passed on."""

    def __init__(self):
        import rospy
        from nav_msgs.msg import Odometry

        self.lock = threading.Lock()
        self.hold_at = None
        self.queue = []
        self.held = threading.Event()
        self.last = None
        self.pub = rospy.Publisher("relay/odom", Odometry, queue_size=10000, tcp_nodelay=True)
        self.sub = rospy.Subscriber(
            "odom", Odometry, self.on_odom, queue_size=10000, tcp_nodelay=True
        )

    def on_odom(self, m):
        with self.lock:
            t = m.header.stamp.to_sec() - START
            if self.hold_at is not None and t >= self.hold_at - 1e-9:
                self.queue.append(m)
                self.held.set()
                return
            self.last = m
        self.pub.publish(m)

    def hold(self, t):
        with self.lock:
            self.hold_at = t
            self.held.clear()

    def release(self, next_hold=None):
        with self.lock:
            self.hold_at = next_hold
            self.held.clear()
            queued, self.queue = self.queue, []
            if queued:
                self.last = queued[-1]
            for m in queued:  # in order, before any newer message
                self.pub.publish(m)


def line_path(x0, y0, psi, speed, duration, frame="odom", t0=100.0, untimed=False):
    """A straight path, poses 0.1 s apart; stamps from t0 (only their differences count).
    untimed: as a planner sends it, every pose stamped t0 with an identity orientation."""
    import rospy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    path = PathMsg()
    path.header.frame_id = frame
    for k in range(int(round(duration / 0.1)) + 1):
        ps = PoseStamped()
        ps.header.stamp = rospy.Time.from_sec(t0 + (0.0 if untimed else 0.1 * k))
        d = speed * 0.1 * k
        ps.pose.position.x = x0 + d * math.cos(psi)
        ps.pose.position.y = y0 + d * math.sin(psi)
        ps.pose.orientation.z = 0.0 if untimed else math.sin(psi / 2)
        ps.pose.orientation.w = 1.0 if untimed else math.cos(psi / 2)
        path.poses.append(ps)
    return path


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class FollowPathAction(unittest.TestCase):
    def test_goals_feedback_preempt_cancel_and_bad_goals(self):
        import actionlib
        import rosbag
        import rospy
        from actionlib_msgs.msg import GoalStatus, GoalStatusArray
        from lpv_tracker.msg import FollowPathAction as Action
        from lpv_tracker.msg import FollowPathGoal, FollowPathResult

        rospy.init_node("follow_path_test", anonymous=True, disable_signals=True)  # wall time
        rospy.set_param("/use_sim_time", True)  # for the nodes
        relay = GatedRelay()
        statuses = {}  # goal id -> latest actionlib status
        status_lock = threading.Lock()

        def on_status(m):
            with status_lock:
                for s in m.status_list:
                    statuses[s.goal_id.id] = s.status

        rospy.Subscriber("follow_path/status", GoalStatusArray, on_status)
        bag = WORK / "action.bag"
        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        ctl = ros_harness.spawn(
            [
                str(devel / "lpv_tracker_controller"),
                "_reference_topic:=unused/path",
                "_trigger:=odom",
                "_sync_imu:=true",
                "_initial_pitch_source:=odom",
                "_queue_size:=10000",
                "_on_reference_end:=stop",
                "_feedback_period:=0.1",
                "odom:=relay/odom",
            ]
            + LIMITS,
            ENV,
            WORK / "controller.log",
        )
        client = actionlib.SimpleActionClient("follow_path", Action)
        self.assertTrue(client.wait_for_server(rospy.Duration(30)), "no follow_path server")
        deadline = time.time() + 30
        while relay.pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        relay.hold(HOLD_BAD)
        plant = ros_harness.spawn(
            [
                str(devel / "lpv_tracker_plant"),
                f"_scenario:={SCENARIO}",
                "_mode:=lockstep",
                f"_bag:={bag}",
                "_end_delay:=0.2",
                f"_duration:={DURATION}",
                "_lockstep_timeout:=60",
            ],
            ENV,
            WORK / "plant.log",
        )

        def logs():
            return (WORK / "plant.log").read_text()[-2000:] + (WORK / "controller.log").read_text()[
                -3000:
            ]

        def wait_held():
            self.assertTrue(relay.held.wait(WAIT), "the run did not reach the hold: " + logs())

        def send(goal, feedback=None):
            client.send_goal(goal, feedback_cb=feedback)
            gh = client.gh
            deadline = time.time() + WAIT
            while client.get_state() == GoalStatus.PENDING and time.time() < deadline:
                time.sleep(0.01)
            return gh

        def goal_of(path, **options):
            g = FollowPathGoal()
            g.path = path
            for k, v in options.items():
                setattr(g, k, v)
            return g

        try:
            # --- bad goals, rejected with a result message (no goal active yet)
            wait_held()
            nan_path = line_path(0, 0, 0, 0.3, 1.0)
            nan_path.poses[2].pose.position.x = float("nan")
            empty = line_path(0, 0, 0, 0.3, 1.0)
            empty.poses = []
            bad = [
                (goal_of(empty), FollowPathResult.INVALID_PATH, "path: empty"),
                (goal_of(nan_path), FollowPathResult.INVALID_PATH, "poses[2]: non-finite"),
                (
                    goal_of(line_path(0, 0, 0, 0.3, 1.0, frame="nowhere")),
                    FollowPathResult.INVALID_PATH,
                    "no transform odom <- nowhere",
                ),
                (
                    goal_of(line_path(0, 0, 0, 0.3, 1.0), speed_scale=-1.0),
                    FollowPathResult.INVALID_OPTIONS,
                    "speed_scale",
                ),
            ]
            for goal, code, needle in bad:
                client.send_goal(goal)
                self.assertTrue(client.wait_for_result(rospy.Duration(WAIT)), needle)
                self.assertEqual(client.get_state(), GoalStatus.REJECTED, needle)
                result = client.get_result()
                self.assertEqual(result.code, code, result.message)
                self.assertIn(needle, result.message)
                self.assertIn("rejected", client.get_goal_status_text())
                print(result.message)

            # --- goal A, then preempted by B at HOLD_B
            feedback_a = []
            relay.release(HOLD_A)
            wait_held()
            gh_a = send(
                goal_of(line_path(0.0, 0.0, 0.0, 0.3, 8.0)), feedback=lambda f: feedback_a.append(f)
            )
            self.assertEqual(client.get_state(), GoalStatus.ACTIVE, logs())
            relay.release(HOLD_B)
            wait_held()
            p = relay.last.pose.pose
            t_b = relay.last.header.stamp.to_sec()
            feedback_b = []
            send(
                goal_of(line_path(p.position.x, p.position.y, yaw(p.orientation) + 0.5, 0.4, 8.0)),
                feedback=lambda f: feedback_b.append(f),
            )
            self.assertEqual(client.get_state(), GoalStatus.ACTIVE, logs())
            # A's status and its result come on two topics (status, result), in either order:
            # wait for the result, which ends A's communication (DONE).
            deadline = time.time() + WAIT
            while gh_a.get_comm_state() != actionlib.CommState.DONE and time.time() < deadline:
                time.sleep(0.01)
            self.assertEqual(gh_a.get_comm_state(), actionlib.CommState.DONE, logs())
            self.assertEqual(gh_a.get_goal_status(), GoalStatus.PREEMPTED)
            result_a = gh_a.get_result()
            self.assertEqual(result_a.code, FollowPathResult.PREEMPTED, result_a.message)
            self.assertIn("preempted by a new goal", result_a.message)
            self.assertGreater(len(feedback_a), 10)
            fractions = [f.fraction for f in feedback_a]
            self.assertEqual(fractions, sorted(fractions))
            self.assertTrue(0.0 < fractions[-1] < 1.0, fractions[-1])
            f = feedback_a[-1]
            self.assertAlmostEqual(f.length, 0.3 * 8.0, delta=1e-9)
            self.assertAlmostEqual(f.duration, 8.0, delta=1e-6)
            self.assertAlmostEqual(f.s, f.fraction * f.length, delta=1e-9)
            self.assertLess(math.hypot(f.e1, f.e2), 0.1)
            self.assertAlmostEqual(f.v, 0.3, delta=0.05)
            self.assertEqual((f.max_velocity, f.max_acceleration), (V_MAX, A_MAX))
            self.assertEqual((f.max_angular_velocity, f.max_angular_acceleration), (W_MAX, W_ACC))

            # --- B canceled at HOLD_CANCEL: stops at the limit, CANCELED
            relay.release(HOLD_CANCEL)
            wait_held()
            gh_b = client.gh
            goal_id_b = gh_b.comm_state_machine.action_goal.goal_id.id
            t_cancel = relay.last.header.stamp.to_sec()
            client.cancel_goal()
            deadline = time.time() + WAIT
            while time.time() < deadline:
                with status_lock:
                    if statuses.get(goal_id_b) == GoalStatus.PREEMPTING:
                        break
                time.sleep(0.01)
            with status_lock:
                self.assertEqual(statuses.get(goal_id_b), GoalStatus.PREEMPTING, logs())
            relay.release(HOLD_C)
            self.assertTrue(client.wait_for_result(rospy.Duration(WAIT)), logs())
            self.assertEqual(client.get_state(), GoalStatus.PREEMPTED)
            result_b = client.get_result()
            self.assertEqual(result_b.code, FollowPathResult.CANCELED, result_b.message)
            self.assertTrue(any(fb.canceling for fb in feedback_b))

            # --- goal C, a planner's untimed path from where the robot stopped: SUCCEEDED at
            # its end (the core time-parameterises it within the limits)
            wait_held()
            p = relay.last.pose.pose
            psi = yaw(p.orientation)
            end = (p.position.x + math.cos(psi), p.position.y + math.sin(psi))
            send(goal_of(line_path(p.position.x, p.position.y, psi, 0.3, 1.0 / 0.3, untimed=True)))
            self.assertEqual(client.get_state(), GoalStatus.ACTIVE, logs())
            relay.release()
            self.assertTrue(client.wait_for_result(rospy.Duration(WAIT)), logs())
            self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED, logs())
            result_c = client.get_result()
            self.assertEqual(result_c.code, FollowPathResult.SUCCEEDED, result_c.message)
            self.assertIn("stopped", result_c.message)
            rc = plant.wait(timeout=120)
        finally:
            relay.release()
            alive = ctl.poll() is None
            ros_harness.stop(plant)
            ros_harness.stop(ctl)
        self.assertEqual(rc, 0, logs())
        self.assertTrue(alive, "the controller exited: " + logs())

        # --- every step within the limits (the bag is lossless); the cancel's deceleration
        status, odom = [], []
        with rosbag.Bag(str(bag)) as b:
            for topic, msg, _ in b.read_messages(topics=["/tracking_status", "/odom"]):
                (status if topic == "/tracking_status" else odom).append(msg)
        self.assertEqual(len(status), round(DURATION / CONTROL_DT))
        prev = None
        for s in status:
            t, v, w = s.header.stamp.to_sec(), s.v_cmd, s.omega_cmd
            self.assertTrue(math.isfinite(v) and math.isfinite(w), f"t {t}")
            self.assertLessEqual(abs(v), V_MAX * (1 + RTOL), f"t {t}")
            self.assertLessEqual(abs(w), W_MAX * (1 + RTOL), f"t {t}")
            if prev is not None:
                dt = t - prev[0]
                self.assertLessEqual(abs(v - prev[1]), A_MAX * dt * (1 + RTOL), f"t {t}")
                self.assertLessEqual(abs(w - prev[2]), W_ACC * dt * (1 + RTOL), f"t {t}")
            prev = (t, v, w)
        around_b = [s for s in status if abs(s.header.stamp.to_sec() - t_b) < 0.5]
        self.assertTrue(any(s.v_cmd > 0.25 for s in around_b), "not moving at the preemption")
        after = [s for s in status if s.header.stamp.to_sec() >= t_cancel]
        v0 = after[0].v_cmd
        self.assertGreater(v0, 0.3)  # B was being followed at 0.4 m/s
        stop = next(i for i, s in enumerate(after) if s.v_cmd == 0.0 and s.omega_cmd == 0.0)
        for k in range(1, stop + 1):  # braking all the way, at the limit
            self.assertLess(after[k].v_cmd, after[k - 1].v_cmd)
        self.assertLessEqual(stop * CONTROL_DT, v0 / A_MAX + 2 * CONTROL_DT)
        t_stop = after[stop].header.stamp.to_sec()
        restart = [s for s in status if t_stop <= s.header.stamp.to_sec() < START + HOLD_C]
        self.assertTrue(all(s.v_cmd == 0.0 for s in restart), "moved again before goal C")
        final = odom[-1].pose.pose.position
        self.assertLess(math.hypot(final.x - end[0], final.y - end[1]), FINAL_TOL)
        print(
            f"cancel: {v0:.3f} m/s to 0 in {stop * CONTROL_DT:.2f} s (limit {A_MAX} m/s^2); "
            f"goal C ended {math.hypot(final.x - end[0], final.y - end[1]):.3f} m from its end"
        )


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(
            argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False
        )
    sys.exit(0 if result.result.wasSuccessful() else 1)
