"""Shared set-up of the real-roscore tests (ctest label ros): the environment of
<build>/devel/setup.bash, a private master on a free port, processes that are always stopped.

Every test script takes --devel DIR --source DIR --work DIR (ros/CMakeLists.txt passes them).
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Dict, Iterator, List, Optional


def add_dir_args(ap: argparse.ArgumentParser, work_help: str = "scratch directory of this test"):
    """--devel, --source and --work, which every test and bench/ros script takes."""
    ap.add_argument("--devel", required=True, help="<build>/devel of the plain CMake build")
    ap.add_argument("--source", required=True, help="the project's source directory")
    ap.add_argument("--work", required=True, help=work_help)


def parse_args(argv: Optional[List[str]] = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser()
    add_dir_args(ap)
    ap.add_argument("unittest_args", nargs="*")
    return ap.parse_args(argv)


def bench_parser(doc: str) -> argparse.ArgumentParser:
    """The parser of a bench/ros script (its docstring as the help): add_dir_args and
    --scenario (default config/scenarios/paper_ramps.yaml)."""
    ap = argparse.ArgumentParser(
        description=doc, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_dir_args(ap, "scratch directory (bags, logs, stats files)")
    ap.add_argument("--scenario", default=None, help="default: config/scenarios/paper_ramps.yaml")
    return ap


def bench_dirs(a: argparse.Namespace) -> tuple:
    """(work, source, scenario) of bench_parser's arguments, absolute (the nodes run in
    ROS_HOME, not here); the work directory is created."""
    work = Path(a.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    source = Path(a.source).resolve()
    scenario = source / "config/scenarios/paper_ramps.yaml"
    if a.scenario:
        scenario = Path(a.scenario).resolve()
    return work, source, str(scenario)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def devel_env(devel: str, port: int, work: str) -> Dict[str, str]:
    """os.environ plus what devel/setup.bash exports, pointed at a master on `port`."""
    out = subprocess.run(
        ["bash", "-c", f"source '{devel}/setup.bash' && env -0"],
        check=True,
        capture_output=True,
        env={**os.environ, "PATH": "/usr/bin:" + os.environ.get("PATH", "")},
    ).stdout.decode()
    env = dict(kv.split("=", 1) for kv in out.split("\0") if "=" in kv)
    env["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env["ROS_HOME"] = str(Path(work) / "ros_home")
    env["ROS_LOG_DIR"] = str(Path(work) / "ros_log")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def use_env_here(env: Dict[str, str]) -> None:
    """Makes this interpreter a ROS client of that master (rospy, rosbag, generated messages)."""
    os.environ.update(env)
    for p in reversed(env.get("PYTHONPATH", "").split(":")):
        if p and p not in sys.path:
            sys.path.insert(0, p)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> None:
    """SIGINT (roslaunch/rosbag shut down cleanly), then SIGKILL; only our own process group."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=timeout)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def spawn(cmd: List[str], env: Dict[str, str], log: Path) -> subprocess.Popen:
    with open(log, "w") as f:  # the child keeps its own descriptor
        return subprocess.Popen(
            cmd, env=env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True
        )


def run_to_end(cmd: List[str], env: Dict[str, str], log: Path, timeout: float) -> Optional[int]:
    """Runs cmd (e.g. a roslaunch that ends by itself); its exit status, or None when it had to
    be stopped after timeout [s]."""
    proc = spawn(cmd, env, log)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    finally:
        stop(proc)


@contextmanager
def roscore(env: Dict[str, str], port: int, work: Path) -> Iterator[subprocess.Popen]:
    """A private master (roscore -p PORT); stopped on exit."""
    proc = spawn(["roscore", "-p", str(port)], env, work / "roscore.log")
    try:
        deadline = time.time() + 30
        while time.time() < deadline:
            r = subprocess.run(["rosparam", "get", "/rosdistro"], env=env, capture_output=True)
            if r.returncode == 0:
                break
            if proc.poll() is not None:
                raise RuntimeError("roscore exited: see " + str(work / "roscore.log"))
            time.sleep(0.2)
        else:
            raise RuntimeError("roscore did not come up within 30 s")
        yield proc
    finally:
        stop(proc)


def setup(argv: Optional[List[str]] = None):
    """(args, env, port, work dir) for a test script."""
    a = parse_args(argv)
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    port = free_port()
    env = devel_env(a.devel, port, str(work))
    return a, env, port, work
