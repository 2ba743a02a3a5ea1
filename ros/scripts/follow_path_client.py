#!/usr/bin/python3
"""Sends a path to lpv_tracker_controller's follow_path action and prints its feedback and
result (docs/ros.md "FollowPath action").

    rosrun lpv_tracker follow_path_client.py --square 2.0 --speed 0.3
    rosrun lpv_tracker follow_path_client.py --path path.yaml --speed-scale 0.5
    rostopic echo -n 1 /move_base/NavfnROS/plan > path.yaml    # a planner's path, as a file

--path reads a nav_msgs/Path as `rostopic echo` writes it (the YAML of rostopic pub -f; a
trailing '---' line is allowed). --square generates a square of side SIDE [m] with corners
rounded to --corner-radius, driven at --speed [m/s], in --frame, starting at the robot's pose
(one message of --odom) or at --start X Y YAW. Exit status: 0 succeeded, 1 another result, 2 a
bad argument or no server.
"""

import argparse
import math
import sys


def square(side, radius, speed, x0, y0, yaw0, step=0.1):
    """(t, x, y, yaw) every `step` seconds along a square, turning left, corners rounded."""
    straight = side - 2 * radius
    if straight < 0:
        raise ValueError("--corner-radius must be at most half of --square")
    pieces = []  # (length, curvature) of each piece
    for _ in range(4):
        pieces += [(straight, 0.0), (radius * math.pi / 2, 1.0 / radius if radius else 0.0)]
    total = sum(length for length, _ in pieces)
    out, s = [], 0.0
    x, y, yaw = x0, y0, yaw0
    piece, into = 0, 0.0
    ds = speed * step
    while True:
        out.append((s / speed, x, y, yaw))
        if s >= total - 1e-9:
            return out
        d = min(ds, total - s)
        s += d
        while d > 1e-12:  # advance d along the pieces
            length, k = pieces[piece]
            take = min(d, length - into)
            if k == 0.0:
                x += take * math.cos(yaw)
                y += take * math.sin(yaw)
            else:  # exact arc
                dyaw = take * k
                x += (math.sin(yaw + dyaw) - math.sin(yaw)) / k
                y -= (math.cos(yaw + dyaw) - math.cos(yaw)) / k
                yaw += dyaw
            into += take
            d -= take
            if into >= length - 1e-12 and piece < len(pieces) - 1:
                piece, into = piece + 1, 0.0


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--path", help="a nav_msgs/Path YAML file (rostopic echo's output)")
    src.add_argument("--square", type=float, metavar="SIDE", help="a square of SIDE [m]")
    ap.add_argument("--corner-radius", type=float, default=0.5, help="[m] (default 0.5)")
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
    ap.add_argument("--timeout", type=float, default=10.0, help="[s] to wait for the server")
    a = ap.parse_args(argv)

    import actionlib
    import rospy
    import yaml
    from actionlib_msgs.msg import GoalStatus
    from geometry_msgs.msg import PoseStamped
    from lpv_tracker.msg import FollowPathAction, FollowPathGoal
    from nav_msgs.msg import Odometry, Path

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
            print(f"follow_path_client.py: error: --path {a.path}: {e}", file=sys.stderr)
            return 2
    else:
        if a.start:
            x0, y0, yaw0 = a.start
        else:
            o = rospy.wait_for_message(a.odom, Odometry, timeout=a.timeout)
            q = o.pose.pose.orientation
            x0, y0 = o.pose.pose.position.x, o.pose.pose.position.y
            yaw0 = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        try:
            poses = square(a.square, a.corner_radius, a.speed, x0, y0, yaw0)
        except ValueError as e:
            print(f"follow_path_client.py: error: {e}", file=sys.stderr)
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
        print(f"follow_path_client.py: error: no action server {a.action}", file=sys.stderr)
        return 2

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
