#!/usr/bin/python3
"""The package as a ROS user installs it (docs/ros.md "Install"), run with its source gone.

    /usr/bin/python3 tests/packaging/test_install_space.py --source . --work /tmp/lpv_ws

1. Copies the source tree (without build trees, .git, .venv) to WORK/src/lpv_tracker and builds
   it with `catkin_make_isolated --install` (tests, benchmarks, examples and the calibration
   off, -j2) into WORK/install_isolated. WORK/build_isolated is kept between runs, so a rerun
   only recompiles what changed; the install space is made anew each time.
2. Deletes WORK/src, then in a clean environment holding only install_isolated/setup.bash:
   - `rospack find lpv_tracker` is the install space's share/lpv_tracker;
   - the installed lpv_sim runs short_test.yaml from the installed share/lpv_tracker/config
     (it finds its default gain files there);
   - `roslaunch lpv_tracker sim.launch` runs the same scenario in lockstep, recorded, on a
     private master: the bag and the plant's stats file are written;
   - the installed bag_metrics.py (rosrun lpv_tracker bag_metrics.py) checks the bag against its
     RecordingSummary and its metrics against lpv_sim's (1 %), and bag_to_imu_csv.py writes
     imu.csv; both have Debian's /usr/bin/python3 as their shebang;
   - bag_metrics.py --record --devel install_isolated records a run itself with the installed
     package's sim.launch and compares it with lpv_sim's.
Exit 0 when every check passed, else 1 naming the first failed one. ctest: packaging_install_space
(tests/CMakeLists.txt, labels ros and packaging).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List

SCENARIO = "config/scenarios/short_test.yaml"
#: Not copied: at the top of the source tree its build trees, venv, VCS and outputs; anywhere
#: Python's caches.
TOP_IGNORED = shutil.ignore_patterns("build*", ".venv", ".git", "out")
IGNORED = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", ".ruff_cache")
CMAKE_ARGS = [
    "-DCMAKE_BUILD_TYPE=Release",
    "-DLPV_TRACKER_TESTS=OFF",
    "-DLPV_TRACKER_BENCH=OFF",
    "-DLPV_TRACKER_EXAMPLES=OFF",
    "-DLPV_TRACKER_CALIB=OFF",
]
PROGRAMS = ("bag_metrics.py", "bag_to_imu_csv.py", "terrain_markers.py", "follow_path_client.py")


class Failed(Exception):
    pass


def check(condition: bool, what: str) -> None:
    if not condition:
        raise Failed(what)
    print(f"ok: {what}", flush=True)


def run(cmd: List[str], env: Dict[str, str], log: Path, timeout: float, cwd: Path) -> int:
    """Runs cmd with its output into log; returns its exit status (124 on timeout)."""
    with open(log, "w") as out:
        try:
            return subprocess.run(
                cmd,
                env=env,
                cwd=cwd,
                stdout=out,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                timeout=timeout,
            ).returncode
        except subprocess.TimeoutExpired:
            return 124


def tail(log: Path, lines: int = 40) -> str:
    return "\n".join(log.read_text(errors="replace").splitlines()[-lines:])


def base_env(home: Path) -> Dict[str, str]:
    """A shell environment without the caller's ROS setup (no devel space on any path)."""
    return {"PATH": "/usr/bin:/bin", "HOME": str(home), "LANG": "C.UTF-8"}


def sourced(setup: Path, env: Dict[str, str]) -> Dict[str, str]:
    out = subprocess.run(
        ["bash", "-c", f"source '{setup}' && env -0"], env=env, capture_output=True, check=True
    ).stdout.decode()
    return dict(kv.split("=", 1) for kv in out.split("\0") if "=" in kv)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def build(source: Path, work: Path, jobs: int) -> float:
    """Steps 1: the source copy, catkin_make_isolated --install; returns its wall time [s]."""
    src = work / "src"
    shutil.rmtree(src, ignore_errors=True)

    def ignored(directory: str, names: List[str]) -> set:
        top = TOP_IGNORED(directory, names) if Path(directory) == source else set()
        return set(top) | set(IGNORED(directory, names))

    shutil.copytree(source, src / "lpv_tracker", symlinks=True, ignore=ignored)
    for space in ("install_isolated", "devel_isolated"):
        shutil.rmtree(work / space, ignore_errors=True)
    home = work / "home"
    home.mkdir(exist_ok=True)
    log = work / "build.log"
    start = time.monotonic()
    status = run(
        ["catkin_make_isolated", "--install", *CMAKE_ARGS, f"-j{jobs}"],
        base_env(home),
        log,
        timeout=3000,
        cwd=work,
    )
    seconds = time.monotonic() - start
    check(
        status == 0,
        f"catkin_make_isolated --install built ({seconds:.0f} s; {log})"
        + ("" if status == 0 else f":\n{tail(log)}"),
    )
    return seconds


def run_installed(work: Path) -> None:
    """Step 2: everything from the install space, the source deleted."""
    shutil.rmtree(work / "src")
    check(not (work / "src").exists(), "the source copy is deleted")
    install = work / "install_isolated"
    share = install / "share/lpv_tracker"
    env = sourced(install / "setup.bash", base_env(work / "home"))
    env["ROS_HOME"] = str(work / "home/ros")
    found = subprocess.run(
        ["rospack", "find", "lpv_tracker"], env=env, capture_output=True, text=True
    ).stdout.strip()
    check(Path(found) == share, f"rospack find lpv_tracker is {share} (got {found!r})")
    check((share / "config/gains/paper.yaml").is_file(), "share/lpv_tracker/config is installed")
    for tool in PROGRAMS:
        path = install / "lib/lpv_tracker" / tool
        first = path.read_text().splitlines()[0] if path.is_file() else ""
        check(
            first == "#!/usr/bin/python3" and os.access(path, os.X_OK),
            f"lib/lpv_tracker/{tool} is installed, executable, shebang /usr/bin/python3",
        )

    out = work / "run"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    scenario = share / SCENARIO
    status = run(
        [
            str(install / "bin/lpv_sim"),
            "--scenario",
            str(scenario),
            "--out",
            str(out / "sim"),
            "-q",
        ],
        env,
        out / "lpv_sim.log",
        600,
        out,
    )
    check(
        status == 0 and (out / "sim/metrics.json").is_file(),
        f"the installed lpv_sim ran {SCENARIO} (exit {status})"
        + ("" if status == 0 else f":\n{tail(out / 'lpv_sim.log')}"),
    )

    port = free_port()
    env["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    bag, stats = out / "run.bag", out / "stats.json"
    start = time.monotonic()
    status = run(
        [
            "roslaunch",
            "-p",
            str(port),
            "lpv_tracker",
            "sim.launch",
            f"scenario:={scenario}",
            "mode:=lockstep",
            "record:=true",
            f"bag:={bag}",
            f"stats_file:={stats}",
        ],
        env,
        out / "roslaunch.log",
        600,
        out,
    )
    seconds = time.monotonic() - start
    log = (out / "roslaunch.log").read_text(errors="replace")
    # roslaunch exits 0 even when a node fails (docs/ros.md, Limitations): judge the outputs.
    check(
        status == 0 and bag.is_file() and stats.is_file(),
        f"roslaunch lpv_tracker sim.launch ran in lockstep, recorded ({seconds:.0f} s)"
        + ("" if bag.is_file() else f":\n{tail(out / 'roslaunch.log')}"),
    )
    check("FATAL" not in log and "cannot open" not in log, "no FATAL, no unreadable file")
    stats_json = json.loads(stats.read_text())
    steps, imu_count = stats_json.get("steps", 0), stats_json.get("imu_published", -1)
    check(steps > 1000, f"the plant ran {steps} steps")

    metrics = out / "metrics.json"
    status = run(
        [
            str(install / "lib/lpv_tracker/bag_metrics.py"),
            str(bag),
            "--out",
            str(metrics),
            "--compare",
            str(out / "sim/metrics.json"),
        ],
        env,
        out / "bag_metrics.log",
        300,
        out,
    )
    check(
        status == 0,
        "the installed bag_metrics.py: the bag is complete and its metrics agree "
        f"with lpv_sim's (exit {status})"
        + ("" if status == 0 else f":\n{tail(out / 'bag_metrics.log')}"),
    )
    rms = json.loads(metrics.read_text()).get("rms_e1")
    check(
        isinstance(rms, float) and math.isfinite(rms) and 0 < rms < 0.5,
        f"metrics.json of the bag: rms_e1 = {rms} m",
    )

    imu = out / "imu.csv"
    status = run(
        [str(install / "lib/lpv_tracker/bag_to_imu_csv.py"), str(bag), "--out", str(imu)],
        env,
        out / "bag_to_imu_csv.log",
        300,
        out,
    )
    rows = list(csv.reader(imu.open())) if imu.is_file() else []
    check(
        status == 0
        and rows[:1] == [["t", "ax", "ay", "az", "gx", "gy", "gz"]]
        and len(rows) - 1 == imu_count,
        f"the installed bag_to_imu_csv.py wrote imu.csv: {max(len(rows) - 1, 0)} rows, one per "
        f"IMU message published ({imu_count})",
    )

    # --record from an install: the package's sim.launch (no checkout beside the tool).
    recorded, metrics2 = out / "recorded.bag", out / "recorded_metrics.json"
    status = run(
        [str(install / "lib/lpv_tracker/bag_metrics.py"), str(recorded), "--record",
         str(scenario), "--devel", str(install), "--out", str(metrics2), "--compare",
         str(out / "sim/metrics.json")],
        env,
        out / "bag_metrics_record.log",
        600,
        out,
    )  # fmt: skip
    check(
        status == 0 and recorded.is_file() and metrics2.is_file(),
        f"the installed bag_metrics.py --record --devel install_isolated (exit {status})"
        + ("" if status == 0 else f":\n{tail(out / 'bag_metrics_record.log')}"),
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--source", required=True, help="the project's source directory")
    ap.add_argument("--work", required=True, help="the catkin workspace to build in")
    ap.add_argument("--jobs", type=int, default=2, help="build jobs (default 2)")
    a = ap.parse_args(argv)
    source, work = Path(a.source).resolve(), Path(a.work).resolve()
    if work == source or source in work.parents:
        # In a devel space roslaunch searches the whole source tree for a package's launch
        # files: an install space in it would make `roslaunch lpv_tracker sim.launch` ambiguous.
        print("test_install_space: --work must be outside the source tree", file=sys.stderr)
        return 2
    work.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    try:
        seconds = build(source, work, a.jobs)
        run_installed(work)
    except Failed as failure:
        print(f"FAILED: {failure}", file=sys.stderr)
        return 1
    print(
        f"install space: all checks passed (build {seconds:.0f} s, "
        f"total {time.monotonic() - start:.0f} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
