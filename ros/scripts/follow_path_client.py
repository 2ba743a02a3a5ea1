#!/usr/bin/python3
"""Sends a path to lpv_tracker_controller's follow_path action and prints its feedback and
result (docs/ros.md "FollowPath action").

    rosrun lpv_tracker follow_path_client.py --square 2.0 --speed 0.3
    rosrun lpv_tracker follow_path_client.py --path path.yaml --speed-scale 0.5
    rostopic echo -n 1 /move_base/NavfnROS/plan > path.yaml    # a planner's path, as a file

--path reads a nav_msgs/Path as `rostopic echo` writes it (the YAML of rostopic pub -f; a
trailing '---' line is allowed). --square generates a square of side SIDE [m] (at least 1 mm)
with corners rounded to --corner-radius (default 0.5 m, or SIDE / 4 when that is less; at most
SIDE / 2), driven at --speed [m/s] (one pose every 0.1 s, at most 3600 s), in --frame, starting
at the robot's pose (one message of --odom) or at --start X Y YAW. The master, that message and
the server are each waited for up to --timeout. Exit status: 0 succeeded, 1 another result, 2 a
bad argument, or no master, odometry or server within --timeout.
"""

import argparse
import math
import socket
import sys
import time

PROG = "follow_path_client.py"
STEP = 0.1  # [s] between the poses of --square
MAX_DURATION = 3600.0  # [s] of --square: its poses (and the loop making them) are bounded
CORNER_RADIUS = 0.5  # [m], --corner-radius's default (a quarter of SIDE when that is less)
MIN_SIDE, MIN_RADIUS = 1e-3, 1e-6  # [m] of --square and --corner-radius (a curvature, finite)
MAX_SPEED_SCALE = 10.0  # the server's bound (src/node/follow_path_goals.cpp)


def square_problem(side, radius, speed, step=STEP):
    """Why square() refuses these arguments, naming the options; "" when it takes them."""
    if not (math.isfinite(side) and side >= MIN_SIDE):
        return f"--square {side}: must be finite and >= {MIN_SIDE:g} [m]"
    if not (math.isfinite(radius) and radius >= MIN_RADIUS):
        return f"--corner-radius {radius}: must be finite and >= {MIN_RADIUS:g} [m]"
    if radius > side / 2:
        return f"--corner-radius {radius}: must be at most half of --square {side}"
    if not (math.isfinite(speed) and speed > 0):
        return f"--speed {speed}: must be finite and > 0 [m/s]"
    if not (math.isfinite(step) and step > 0):
        return f"step {step}: must be finite and > 0 [s]"
    duration = (4 * (side - 2 * radius) + 2 * math.pi * radius) / speed
    if duration > MAX_DURATION:
        return (
            f"--square {side} at --speed {speed}: {duration:.0f} s, longer than "
            f"{MAX_DURATION:.0f} s (a smaller square or a higher --speed)"
        )
    return ""


def along(x, y, yaw, u, k):
    """The pose `u` [m] on from (x, y, yaw) on a piece of curvature k (0: straight)."""
    if k == 0.0:
        return x + u * math.cos(yaw), y + u * math.sin(yaw), yaw
    dyaw = u * k  # exact arc
    return (
        x + (math.sin(yaw + dyaw) - math.sin(yaw)) / k,
        y - (math.cos(yaw + dyaw) - math.cos(yaw)) / k,
        yaw + dyaw,
    )


def square(side, radius, speed, x0, y0, yaw0, step=STEP):
    """(t, x, y, yaw) every `step` seconds along a square, turning left, corners rounded; the
    last at the end (the start, yaw0 + 2 pi). ValueError on what square_problem names."""
    problem = square_problem(side, radius, speed, step)
    if problem:
        raise ValueError(problem)
    straight = side - 2 * radius
    pieces = []  # (s, x, y, yaw) at the start, length, curvature of each piece
    s, x, y, yaw = 0.0, x0, y0, yaw0
    for _ in range(4):
        for length, k in ((straight, 0.0), (radius * math.pi / 2, 1.0 / radius)):
            pieces.append((s, x, y, yaw, length, k))
            s += length
            x, y, yaw = along(x, y, yaw, length, k)
    total = s
    ds = speed * step
    n = max(1, math.ceil(total / ds - 1e-9))  # intervals, the last up to ds long
    out, piece = [], 0
    for i in range(n + 1):  # at most MAX_DURATION / step + 2 poses
        s = total if i == n else i * ds
        while piece < len(pieces) - 1 and s > pieces[piece + 1][0]:
            piece += 1
        s0, x, y, yaw, length, k = pieces[piece]
        u = length if i == n else min(s - s0, length)  # the end exactly (s - s0 rounds)
        out.append((s / speed, *along(x, y, yaw, u, k)))
    return out


def parse_args(argv=None):
    """The options, checked (argparse's error: one line naming the option, exit status 2);
    --corner-radius's default filled in for --square."""
    ap = argparse.ArgumentParser(
        prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--path", help="a nav_msgs/Path YAML file (rostopic echo's output)")
    src.add_argument("--square", type=float, metavar="SIDE", help="a square of SIDE [m]")
    ap.add_argument(
        "--corner-radius",
        type=float,
        help=f"[m] (default {CORNER_RADIUS:g}, or SIDE / 4 when that is less)",
    )
    ap.add_argument("--speed", type=float, default=0.3, help="[m/s] of --square (default 0.3)")
    ap.add_argument("--frame", default="odom", help="frame of --square (default odom)")
    ap.add_argument(
        "--odom", default="odom", help="odometry topic whose first message gives --square's start"
    )
    ap.add_argument(
        "--start",
        type=float,
        nargs=3,
        metavar=("X", "Y", "YAW"),
        help="--square's start [m, m, rad] instead of the robot's pose",
    )
    ap.add_argument(
        "--on-reference-end",
        choices=["", "stop", "hold"],
        default="",
        help="the goal's option (default: the node's ~on_reference_end)",
    )
    ap.add_argument("--speed-scale", type=float, default=0.0, help="the goal's option (0: 1)")
    ap.add_argument("--max-speed", type=float, default=0.0, help="[m/s] the goal's option")
    ap.add_argument("--action", default="follow_path", help="action name (default follow_path)")
    ap.add_argument(
        "--cancel-after",
        type=float,
        default=0.0,
        help="[s] cancel the goal after this long (0: never)",
    )
    ap.add_argument(
        "--timeout", type=float, default=10.0, help="[s] to wait for the master, odometry, server"
    )
    a = ap.parse_args(argv)

    if not (math.isfinite(a.timeout) and a.timeout > 0):
        ap.error(f"--timeout {a.timeout}: must be finite and > 0 [s]")
    if not (math.isfinite(a.cancel_after) and a.cancel_after >= 0):
        ap.error(f"--cancel-after {a.cancel_after}: must be finite and >= 0 [s] (0: never)")
    if not (math.isfinite(a.speed_scale) and 0 <= a.speed_scale <= MAX_SPEED_SCALE):
        ap.error(f"--speed-scale {a.speed_scale}: must be in [0, {MAX_SPEED_SCALE:g}] (0: 1)")
    if not (math.isfinite(a.max_speed) and a.max_speed >= 0):
        ap.error(f"--max-speed {a.max_speed}: must be finite and >= 0 [m/s] (0: none)")
    if a.start and not all(math.isfinite(v) for v in a.start):
        ap.error(f"--start {' '.join(map(str, a.start))}: must be finite [m, m, rad]")
    r = a.corner_radius
    if r is not None and not (math.isfinite(r) and r >= MIN_RADIUS):
        ap.error(f"--corner-radius {r}: must be finite and >= {MIN_RADIUS:g} [m]")
    if not (math.isfinite(a.speed) and a.speed > 0):
        ap.error(f"--speed {a.speed}: must be finite and > 0 [m/s]")
    if a.square is not None:
        if a.corner_radius is None:
            a.corner_radius = min(CORNER_RADIUS, a.square / 4)
        problem = square_problem(a.square, a.corner_radius, a.speed)
        if problem:
            ap.error(problem)
    return a


def wait_for_master(timeout):
    """Why the ROS master did not answer within `timeout` [s]; "" once it does (rospy.init_node
    would wait for it forever)."""
    import rosgraph

    deadline = time.monotonic() + timeout
    previous = socket.getdefaulttimeout()
    try:
        while True:
            left = deadline - time.monotonic()
            socket.setdefaulttimeout(max(0.1, min(1.0, left)))  # an unreachable host's connect
            if rosgraph.is_master_online():
                return ""
            if left <= 0:
                return f"none within {timeout:g} s"
            time.sleep(min(0.2, left))
    except KeyboardInterrupt:
        return "interrupted"
    finally:
        socket.setdefaulttimeout(previous)


def wait_failed(what, timeout, hint):
    """The one error line of a wait that ended without its answer (the timeout, or Ctrl-C);
    the exit status 2."""
    import rospy

    why = "interrupted" if rospy.is_shutdown() else f"none within {timeout:g} s"
    print(f"{PROG}: error: {what}: {why} ({hint})", file=sys.stderr)
    return 2


def main(argv=None):
    a = parse_args(argv)

    import actionlib
    import rosgraph
    import rospy
    import yaml
    from actionlib_msgs.msg import GoalStatus
    from geometry_msgs.msg import PoseStamped
    from lpv_tracker.msg import FollowPathAction, FollowPathGoal
    from nav_msgs.msg import Odometry, Path

    why = wait_for_master(a.timeout)
    if why:
        print(
            f"{PROG}: error: no ROS master at {rosgraph.get_master_uri()}: {why}"
            " (is roscore or a launch file running? ROS_MASTER_URI?)",
            file=sys.stderr,
        )
        return 2
    rospy.init_node("follow_path_client", anonymous=True)
    goal = FollowPathGoal()
    if a.path:
        try:
            with open(a.path) as f:
                docs = [d for d in yaml.safe_load_all(f) if d]
            if not docs:
                raise ValueError("no document")
            from genpy.message import fill_message_args

            fill_message_args(goal.path, [docs[0]])
        except Exception as e:  # the file's own error, named
            print(f"{PROG}: error: --path {a.path}: {e}", file=sys.stderr)
            return 2
    else:
        if a.start:
            x0, y0, yaw0 = a.start
        else:
            try:
                o = rospy.wait_for_message(a.odom, Odometry, timeout=a.timeout)
            except rospy.ROSException:  # the timeout, or a shutdown (Ctrl-C) while waiting
                return wait_failed(
                    f"no odometry on {rospy.resolve_name(a.odom)} (--odom)",
                    a.timeout,
                    "is the robot or lpv_tracker_plant running? or give --start X Y YAW",
                )
            q = o.pose.pose.orientation
            x0, y0 = o.pose.pose.position.x, o.pose.pose.position.y
            yaw0 = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        try:
            poses = square(a.square, a.corner_radius, a.speed, x0, y0, yaw0)
        except ValueError as e:
            print(f"{PROG}: error: {e}", file=sys.stderr)
            return 2
        goal.path = Path()
        goal.path.header.frame_id = a.frame
        for t, x, y, yaw in poses:
            ps = PoseStamped()
            ps.header.stamp = rospy.Time.from_sec(1.0 + t)  # differences count; 0 = unset
            ps.pose.position.x, ps.pose.position.y = x, y
            ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            goal.path.poses.append(ps)
    goal.on_reference_end = a.on_reference_end
    goal.speed_scale = a.speed_scale
    goal.max_speed = a.max_speed

    client = actionlib.SimpleActionClient(a.action, FollowPathAction)
    if not client.wait_for_server(rospy.Duration(a.timeout)):
        return wait_failed(
            f"no action server {rospy.resolve_name(a.action)} (--action)",
            a.timeout,
            "is lpv_tracker_controller running?",
        )

    def on_feedback(f):
        print(
            f"{f.time:6.2f}/{f.duration:.2f} s  s {f.s:6.2f}/{f.length:.2f} m "
            f"({100 * f.fraction:5.1f} %)  e ({f.e1:+.3f}, {f.e2:+.3f}, {f.e3:+.3f})  "
            f"v {f.v:+.2f} m/s  omega {f.omega:+.2f} rad/s"
            f"{'  limited' if f.command_limited else ''}{'  canceling' if f.canceling else ''}"
        )

    print(f"sending {len(goal.path.poses)} poses to {a.action}")
    client.send_goal(goal, feedback_cb=on_feedback)
    if a.cancel_after > 0 and not client.wait_for_result(rospy.Duration(a.cancel_after)):
        print("canceling")
        client.cancel_goal()
    client.wait_for_result()
    state = client.get_state()
    result = client.get_result()
    names = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}
    print(
        f"{names.get(state, state)}: code {result.code if result else '-'}: "
        f"{result.message if result else client.get_goal_status_text()}"
    )
    return 0 if state == GoalStatus.SUCCEEDED else 1


if __name__ == "__main__":
    sys.exit(main())
