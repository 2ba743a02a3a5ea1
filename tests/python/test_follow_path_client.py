"""ros/scripts/follow_path_client.py on a user's options, without a ROS master: every bad
numeric option ends with exit status 2 and one line naming the option and its value (before
any ROS import), the README's `--square 0.8` is accepted (the default corner radius fits any
square), and the square's poses are a bounded list for every accepted option. With Debian's
ROS and this checkout's build (build/devel), the waits end the same way: no master, no
odometry, no action server, each one line and exit status 2 within --timeout."""

import importlib.util
import math
import os
import resource
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "ros" / "scripts" / "follow_path_client.py"
DEVEL = ROOT / "build" / "devel"
_spec = importlib.util.spec_from_file_location("follow_path_client", SCRIPT)
fpc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fpc)

STEP, MAX_DURATION = 0.1, 3600.0  # [s] between --square's poses, of all (the script's help)
HANG_GUARD = 10  # [s] for a square's poses (milliseconds when bounded)
MEMORY_LIMIT = 2 << 30  # [B] of a child run: an unbounded list ends in MemoryError, not the OOM


@contextmanager
def hang_guard(seconds=HANG_GUARD):
    def expired(signum, frame):
        raise AssertionError(f"did not return within {seconds} s")

    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_script(args, env=None, python=sys.executable, timeout=60):
    """The script as a user runs it; a master is looked for on a free port (none there)."""
    if env is None:
        env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{free_port()}"}
    return subprocess.run(
        [python, str(SCRIPT), *args],
        env=env,
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=timeout,
        preexec_fn=limit_memory,
    )


# (argv, the option and value its error names)
BAD = [
    (["--square", "2.0", "--speed", "-0.3"], "--speed -0.3"),  # looped until the OOM killer
    (["--square", "1.0", "--speed", "0"], "--speed 0.0"),  # ZeroDivisionError
    (["--square", "1.0", "--speed", "nan"], "--speed nan"),
    (["--square", "1.0", "--speed", "inf"], "--speed inf"),
    (["--square", "-1"], "--square -1.0"),  # was "--corner-radius must be at most half"
    (["--square", "0"], "--square 0.0"),
    (["--square", "nan"], "--square nan"),
    (["--square", "inf"], "--square inf"),
    (["--square", "1e-320"], "--square 1e-320"),  # 1 / its default corner radius: inf
    (["--square", "0.0009"], "--square 0.0009"),
    (["--square", "1.0", "--corner-radius", "0"], "--corner-radius 0.0"),
    (["--square", "1.0", "--corner-radius", "-0.2"], "--corner-radius -0.2"),
    (["--square", "1.0", "--corner-radius", "nan"], "--corner-radius nan"),
    (["--square", "1.0", "--corner-radius", "1e-320"], "--corner-radius 1e-320"),
    (["--square", "0.8", "--corner-radius", "0.5"], "--corner-radius 0.5"),
    (["--square", "1000", "--speed", "0.01"], "--square 1000.0 at --speed 0.01"),
    (["--square", "1e300", "--speed", "1e-300"], "--square 1e+300 at --speed 1e-300"),
    (["--square", "1.0", "--timeout", "0"], "--timeout 0.0"),
    (["--square", "1.0", "--timeout", "-5"], "--timeout -5.0"),
    (["--square", "1.0", "--timeout", "inf"], "--timeout inf"),
    (["--square", "1.0", "--cancel-after", "-1"], "--cancel-after -1.0"),
    (["--square", "1.0", "--cancel-after", "nan"], "--cancel-after nan"),
    (["--square", "1.0", "--speed-scale", "-0.5"], "--speed-scale -0.5"),
    (["--square", "1.0", "--speed-scale", "11"], "--speed-scale 11.0"),
    (["--square", "1.0", "--speed-scale", "nan"], "--speed-scale nan"),
    (["--square", "1.0", "--max-speed", "-1"], "--max-speed -1.0"),
    (["--square", "1.0", "--max-speed", "inf"], "--max-speed inf"),
    (["--square", "1.0", "--start", "0", "nan", "0"], "--start 0.0 nan 0.0"),
    (["--square", "1.0", "--start", "0", "0", "inf"], "--start 0.0 0.0 inf"),
    (["--path", "p.yaml", "--speed", "0"], "--speed 0.0"),
    (["--path", "p.yaml", "--corner-radius", "-1"], "--corner-radius -1.0"),
    (["--path", "p.yaml", "--timeout", "nan"], "--timeout nan"),
]


@pytest.mark.parametrize("argv, named", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_option_exits_2_naming_it(argv, named, capsys):
    with hang_guard(), pytest.raises(SystemExit) as e:
        fpc.parse_args(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"follow_path_client.py: error: {named}"), err[-1]


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--square", "2.0", "--speed", "-0.3", "--start", "0", "0", "0"], "--speed -0.3"),
        (["--square", "1.0", "--speed", "0", "--start", "0", "0", "0"], "--speed 0.0"),
        (["--square", "-1"], "--square -1.0"),
    ],
)
def test_reported_options_from_the_command_line(argv, named):
    """The review's commands as run: exit 2, one error line, no traceback, no ROS needed."""
    r = run_script(argv)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith(f"follow_path_client.py: error: {named}")


@pytest.mark.parametrize(
    "side, radius",
    [(0.8, 0.2), (2.0, 0.5), (10.0, 0.5), (1.0, 0.25), (1e-3, 2.5e-4)],
)
def test_default_corner_radius_fits_the_square(side, radius):
    a = fpc.parse_args(["--square", str(side)])
    assert a.corner_radius == pytest.approx(radius, rel=1e-12)
    assert a.corner_radius <= side / 2


def test_readme_square_0_8_is_accepted():
    a = fpc.parse_args(["--square", "0.8"])  # README.md's example
    assert (a.square, a.corner_radius, a.speed) == (0.8, 0.2, 0.3)
    with hang_guard():
        poses = fpc.square(a.square, a.corner_radius, a.speed, 1.0, 2.0, 0.5)
    perimeter = 4 * (0.8 - 0.4) + 2 * math.pi * 0.2
    assert poses[-1][0] == pytest.approx(perimeter / 0.3)
    assert len(poses) == math.ceil(perimeter / 0.3 / STEP) + 1


@pytest.mark.parametrize(
    "argv",
    [
        ["--square", "0.8", "--corner-radius", "0.4"],  # a circle: at most half is allowed
        ["--square", "2.0", "--corner-radius", "0.5", "--speed", "0.3"],  # docs/ros.md
        ["--path", "path.yaml", "--speed-scale", "0.5", "--cancel-after", "3"],  # docs/ros.md
        ["--square", "1.0", "--speed-scale", "10", "--max-speed", "0", "--cancel-after", "0"],
        ["--square", "1.0", "--start", "1", "-2", "3.14", "--timeout", "0.5"],
    ],
)
def test_good_options_are_accepted(argv):
    a = fpc.parse_args(argv)
    assert a.path or a.corner_radius <= a.square / 2


# (side, --corner-radius or None for the default, speed): the edges of the accepted ranges
ACCEPTED = [
    (0.8, None, 0.3),
    (2.0, 0.5, 0.3),
    (2.0, 1.0, 0.3),  # straights of length 0
    (2.0, 1e-6, 0.3),  # sharp corners
    (1e-3, None, 0.3),  # one interval
    (1e-3, 1e-6, 2e-6),
    (0.5, None, 1e6),
    (1e6, 0.5, 1e4),
    (10.0, 0.5, 40.0 / MAX_DURATION),  # just under the duration bound
    (100.0, 0.5, 0.3 * (1 + 1e-12)),
]


@pytest.mark.parametrize("side, radius, speed", ACCEPTED)
def test_square_poses_are_bounded_and_close_the_square(side, radius, speed):
    argv = ["--square", repr(side), "--speed", repr(speed)]
    if radius is not None:
        argv += ["--corner-radius", repr(radius)]
    a = fpc.parse_args(argv)  # accepted
    x0, y0, yaw0 = 3.0, -1.0, 0.7
    with hang_guard():
        poses = fpc.square(a.square, a.corner_radius, a.speed, x0, y0, yaw0)
    assert 2 <= len(poses) <= MAX_DURATION / STEP + 2
    t = [p[0] for p in poses]
    assert t[0] == 0.0 and all(b > a for a, b in zip(t, t[1:]))
    assert max(b - a for a, b in zip(t, t[1:])) <= STEP * (1 + 1e-6)
    ds = max(math.hypot(q[1] - p[1], q[2] - p[2]) for p, q in zip(poses, poses[1:]))
    assert ds <= speed * STEP * (1 + 1e-6) + 1e-12 * side
    _, x, y, yaw = poses[-1]
    assert math.hypot(x - x0, y - y0) <= 1e-9 * max(side, 1.0)
    assert yaw == pytest.approx(yaw0 + 2 * math.pi, abs=1e-9)


def test_square_refuses_what_the_options_refuse():
    for args in [(2.0, 0.5, -0.3), (2.0, 0.5, 0.0), (-1.0, 0.5, 0.3), (0.8, 0.5, 0.3)]:
        with hang_guard(), pytest.raises(ValueError):
            fpc.square(*args, 0.0, 0.0, 0.0)


# --- the waits, with Debian's ROS and this checkout's devel space ------------------------------


@pytest.fixture(scope="module")
def ros_env(tmp_path_factory):
    if not (DEVEL / "setup.bash").is_file():
        pytest.skip(f"no {DEVEL}/setup.bash (the ROS layer is not built)")
    sys.path.insert(0, str(ROOT / "tests" / "ros"))
    import ros_harness

    work = tmp_path_factory.mktemp("ros")
    port = ros_harness.free_port()
    env = ros_harness.devel_env(str(DEVEL), port, str(work))
    check = "import actionlib, rospy, lpv_tracker.msg"
    if subprocess.run(["/usr/bin/python3", "-c", check], env=env).returncode != 0:
        pytest.skip("rospy, actionlib or lpv_tracker.msg not importable by /usr/bin/python3")
    return ros_harness, env, port, work


def one_error_line(r):
    assert "Traceback" not in r.stderr, r.stderr
    lines = [line for line in r.stderr.splitlines() if "error:" in line]
    assert len(lines) == 1, r.stderr
    return lines[0]


def test_no_master_is_one_line_and_exit_2(ros_env):
    _, env, port, _ = ros_env
    r = run_script(["--square", "1.0", "--timeout", "1"], env, "/usr/bin/python3", timeout=30)
    assert r.returncode == 2, r.stderr
    line = one_error_line(r)
    assert line.startswith("follow_path_client.py: error: no ROS master at") and str(port) in line


def test_no_odometry_and_no_server_are_one_line_and_exit_2(ros_env):
    harness, env, port, work = ros_env
    with harness.roscore(env, port, work):
        r = run_script(["--square", "1.0", "--timeout", "1"], env, "/usr/bin/python3", 30)
        assert r.returncode == 2, r.stderr
        assert one_error_line(r).startswith(
            "follow_path_client.py: error: no odometry on /odom (--odom): none within 1 s"
        )
        r = run_script(
            ["--square", "0.8", "--start", "0", "0", "0", "--timeout", "1"],
            env,
            "/usr/bin/python3",
            30,
        )
        assert r.returncode == 2, r.stderr
        assert one_error_line(r).startswith(
            "follow_path_client.py: error: no action server /follow_path (--action): none"
        )
