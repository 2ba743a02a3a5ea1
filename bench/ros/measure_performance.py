#!/usr/bin/env python3
"""Performance figures of the ROS layer, each run on its own master:
  1. lockstep on a scenario without recording, then recording (record:=true): real-time factor
     and the odom/imu -> cmd_vel round-trip latency seen by the plant (median, p99);
  2. real time at 100 Hz (sim.launch mode:=realtime): CPU share of the controller and of the
     plant process (utime + stime from /proc over the run's wall time).
    /usr/bin/python3 bench/ros/measure_performance.py --devel build/devel --source . \
        --work /tmp/lpv_perf [--scenario config/scenarios/paper_ramps.yaml] [--seconds 20]
Prints one JSON document.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests/ros"))
import ros_harness  # noqa: E402

TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime, stime


def node_pid(env, name: str, timeout: float = 20.0) -> int:
    deadline = time.time() + timeout
    while time.time() < deadline:
        r = subprocess.run(["rosnode", "info", name], env=env, capture_output=True, text=True)
        for line in r.stdout.splitlines():
            if line.startswith("Pid:"):
                return int(line.split()[1])
        time.sleep(0.3)
    raise RuntimeError(f"node {name} did not come up")


def main() -> int:
    ap = ros_harness.bench_parser(__doc__)
    ap.add_argument("--seconds", type=float, default=20.0, help="real-time run length [s]")
    a = ap.parse_args()
    work, source, scenario = ros_harness.bench_dirs(a)
    out = {"scenario": scenario}

    for key, extra in (
        ("lockstep", []),
        ("lockstep_recording", ["record:=true", f"bag:={work / 'run.bag'}"]),
    ):
        port = ros_harness.free_port()
        env = ros_harness.devel_env(str(Path(a.devel).resolve()), port, str(work))
        stats = work / f"{key}_stats.json"
        stats.unlink(missing_ok=True)
        launch = str(source / "ros/launch/sim.launch")
        proc = ros_harness.spawn(
            [
                "roslaunch",
                "-p",
                str(port),
                launch,
                f"scenario:={scenario}",
                "mode:=lockstep",
                f"stats_file:={stats}",
                *extra,
            ],
            env,
            work / f"{key}.log",
        )
        if proc.wait(timeout=600) != 0 or not stats.exists():
            print(
                f"measure_performance: the {key} run failed; see {work / (key + '.log')}",
                file=sys.stderr,
            )
            return 1
        out[key] = json.loads(stats.read_text())

    port = ros_harness.free_port()
    env = ros_harness.devel_env(str(Path(a.devel).resolve()), port, str(work))
    stats = work / "realtime_stats.json"
    launch = str(source / "ros/launch/sim.launch")
    proc = ros_harness.spawn(
        [
            "roslaunch",
            "-p",
            str(port),
            launch,
            f"scenario:={scenario}",
            "mode:=realtime",
            f"stats_file:={stats}",
        ],
        env,
        work / "realtime.log",
    )
    try:
        pids = {n: node_pid(env, "/" + n) for n in ("lpv_tracker_controller", "lpv_tracker_plant")}
        time.sleep(1.0)  # past start-up
        c0 = {n: cpu_seconds(p) for n, p in pids.items()}
        t0 = time.time()
        time.sleep(a.seconds)
        c1 = {n: cpu_seconds(p) for n, p in pids.items()}
        wall = time.time() - t0
        out["realtime"] = {
            "wall_s": wall,
            **{f"{n}_cpu_share": (c1[n] - c0[n]) / wall for n in pids},
        }
    finally:
        ros_harness.stop(proc)
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
