"""imu.csv (docs/outputs.md) from the sensor_msgs/Imu topic of a rosbag, for lpv_calibrate.

    tools/bag_to_imu_csv.py run.bag --out imu.csv [--topic imu/data_raw]
    build/src/apps/lpv_calibrate --imu imu.csv --out calibration.yaml

Each message becomes one row `t, ax, ay, az, gx, gy, gz`: its header stamp relative to the first
message's [s] (exact to the nanosecond: a robot's wall-clock stamps, ~1.7e9 s, would lose their
sub-second part as doubles in 9 digits), the specific force linear_acceleration [m/s^2] and the
angular_velocity [rad/s] as the message carries them
(REP-145 / sensor_msgs/Imu: FLU, specific force, (0, 0, +g) at rest). Rows keep the bag's order;
lpv_calibrate itself checks that the stamps increase regularly and names the row when not.
The file is written atomically. Needs the rosbag Python module (Debian's python3-rosbag; the
project venv sees it).

Exit status: 0 written, 2 bad arguments, an unreadable bag or an unwritable --out (one line
"bag_to_imu_csv: error: FILE: reason"), 3 the topic is missing or empty.
"""

from __future__ import annotations

import argparse
import sys

from . import bounded_file
from .atomic_file import atomic_output
from .cli import user_errors


def convert(bag_path: str, topic: str) -> tuple:
    """(first stamp [ns], rows): the rows (t_ns, ax, ay, az, gx, gy, gz) of every
    sensor_msgs/Imu message on `topic`, t_ns its header stamp minus the first one [ns]."""
    wanted = {topic, "/" + topic.lstrip("/")}
    rows = []
    with bounded_file.open_bag(bag_path) as bag:  # imports rosbag: --help works without ROS
        info = bag.get_type_and_topic_info().topics
        found = [t for t in wanted if t in info]
        if not found:
            raise LookupError(
                f"{bag_path}: no topic {topic!r} (the bag has: {', '.join(sorted(info)) or 'none'})"
            )
        kind = info[found[0]].msg_type
        if kind != "sensor_msgs/Imu":
            raise LookupError(f"{bag_path}: topic {found[0]!r} is {kind}, not sensor_msgs/Imu")
        for _, msg, _ in bag.read_messages(topics=found):
            a, w = msg.linear_acceleration, msg.angular_velocity
            rows.append((msg.header.stamp.to_nsec(), a.x, a.y, a.z, w.x, w.y, w.z))
    if not rows:
        raise LookupError(f"{bag_path}: topic {found[0]!r} holds no message")
    first_ns = rows[0][0]
    return first_ns, [(r[0] - first_ns,) + r[1:] for r in rows]


def format_seconds(ns: int) -> str:
    """ns as seconds with all nine decimals, from the integer (no rounding through a double)."""
    sign, ns = ("-", -ns) if ns < 0 else ("", ns)
    return f"{sign}{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"


def write_csv(path: str, rows: list) -> None:
    """The rows (t in ns) as imu.csv, atomically (temporary file in the same directory, then
    rename): t in seconds with nine decimals, the rest in 9 significant digits."""
    with atomic_output(path) as f:
        f.write("t,ax,ay,az,gx,gy,gz\n")
        for r in rows:
            f.write(",".join([format_seconds(r[0])] + [f"{v:.9g}" for v in r[1:]]) + "\n")


@user_errors("bag_to_imu_csv")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Then: lpv_calibrate --imu OUT --out calibration.yaml (docs/tools.md: "
        "calibrating the pitch filter).",
    )
    ap.add_argument("bag", help="the rosbag file (e.g. recorded by sim.launch record:=true)")
    ap.add_argument("--out", required=True, help="imu.csv to write")
    ap.add_argument(
        "--topic", default="imu/data_raw", help="sensor_msgs/Imu topic (default: %(default)s)"
    )
    args = ap.parse_args(argv)
    try:
        first_ns, rows = convert(args.bag, args.topic)
    except LookupError as e:
        print(f"bag_to_imu_csv: error: {e}", file=sys.stderr)
        return 3
    write_csv(args.out, rows)
    print(
        f"bag_to_imu_csv: wrote {len(rows)} samples to {args.out} "
        f"(t = 0 is the first stamp, {format_seconds(first_ns)} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
