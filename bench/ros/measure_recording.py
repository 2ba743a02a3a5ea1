#!/usr/bin/env python3
"""Recorded lockstep runs back to back, optionally beside CPU burners: how many messages each
bag lost (against the plant's own counts and against the bag's summary) and the real-time factor.

    /usr/bin/python3 bench/ros/measure_recording.py --devel build/devel --source . \\
        --work /tmp/lpv_rec [--runs 20] [--burners 2] [--scenario config/scenarios/paper_ramps.yaml]

--burners N runs N `yes > /dev/null` processes during the runs. Prints one JSON document; exits
1 if any run failed or any bag lost a message.
"""

import json
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests/ros"))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import bag_metrics  # noqa: E402
import ros_harness  # noqa: E402


def main() -> int:
    ap = ros_harness.bench_parser(__doc__)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--burners", type=int, default=0, help="CPU-burning processes beside")
    a = ap.parse_args()
    work, source, scenario = ros_harness.bench_dirs(a)
    burners = [subprocess.Popen(["yes"], stdout=subprocess.DEVNULL) for _ in range(a.burners)]
    runs = []
    try:
        for k in range(a.runs):
            port = ros_harness.free_port()
            env = ros_harness.devel_env(str(Path(a.devel).resolve()), port, str(work))
            bag, stats = work / "run.bag", work / "stats.json"
            for f in (bag, stats):
                f.unlink(missing_ok=True)
            with open("/proc/loadavg") as f:
                load = float(f.read().split()[0])
            rc = ros_harness.run_to_end(
                [
                    "roslaunch",
                    "-p",
                    str(port),
                    str(source / "ros/launch/sim.launch"),
                    f"scenario:={scenario}",
                    "mode:=lockstep",
                    "record:=true",
                    f"bag:={bag}",
                    f"stats_file:={stats}",
                ],
                env,
                work / f"run{k}.log",
                timeout=600,
            )
            run = {"run": k, "roslaunch_exit": rc, "load_1min": load}
            if rc != 0 or not bag.exists() or not stats.exists():
                run["error"] = f"no complete bag: see {work / f'run{k}.log'}"
            else:
                s = json.loads(stats.read_text())
                expected = s["recorded"]
                run["real_time_factor"] = s["real_time_factor"]
                run["steps"] = s["steps"]
                run["messages"] = sum(expected.values())
                run["problems"] = bag_metrics.recording_problems(
                    str(bag)
                ) + bag_metrics.recording_problems(str(bag), expected)
            runs.append(run)
            print(json.dumps(run), file=sys.stderr)
    finally:
        for b in burners:
            b.kill()
            b.wait()
    rtf = [r["real_time_factor"] for r in runs if "real_time_factor" in r]
    out = {
        "scenario": scenario,
        "runs": a.runs,
        "burners": a.burners,
        "failed_runs": sum(1 for r in runs if "error" in r),
        "runs_with_lost_messages": sum(1 for r in runs if r.get("problems")),
        "messages_per_run": runs[0].get("messages") if runs else None,
        "real_time_factor": {"median": statistics.median(rtf), "min": min(rtf), "max": max(rtf)}
        if rtf
        else None,
        "load_1min": {
            "min": min(r["load_1min"] for r in runs),
            "max": max(r["load_1min"] for r in runs),
        }
        if runs
        else None,
        "details": runs,
    }
    print(json.dumps(out, indent=2))
    return 1 if out["failed_runs"] or out["runs_with_lost_messages"] else 0


if __name__ == "__main__":
    sys.exit(main())
