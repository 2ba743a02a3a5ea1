"""Every lpv-* command on a user's mistake: a missing file, a directory, a binary file, a FIFO,
/dev/zero, a file over the reader's limit (a sparse one), an --out that cannot be written. Each
ends with exit status 2 and one line `PROG: error: FILE: reason` naming the file, never a
traceback, and never hangs (a FIFO is refused, not waited on: the 120 s is a hang guard only).
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import report_fixtures as rf

ROOT = Path(__file__).resolve().parents[2]
PAPER_GAINS = ROOT / "config" / "gains" / "paper.yaml"
RAMPS = ROOT / "config" / "scenarios" / "paper_ramps.yaml"
KINDS = ("missing", "directory", "binary", "fifo", "dev_zero", "oversize")
MiB = 1 << 20


def make_bad(kind: str, path: Path, limit: int) -> Path:
    """A bad input of `kind` at `path` (over `limit` bytes for "oversize")."""
    if kind == "directory":
        path.mkdir()
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 8)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "dev_zero":
        path.symlink_to("/dev/zero")
    elif kind == "oversize":
        with open(path, "wb") as f:
            f.truncate(limit + 1)  # sparse: no disk used
    return path


def bag_or_skip(path: Path) -> Path:
    """A small valid bag (one sensor_msgs/Imu message) for the --out cases."""
    rosbag = pytest.importorskip("rosbag")
    import rospy
    from sensor_msgs.msg import Imu

    with rosbag.Bag(str(path), "w") as bag:
        m = Imu()
        m.header.stamp = rospy.Time(100, 0)
        bag.write("/imu/data_raw", m, m.header.stamp)
    return path


def report_runs(tmp: Path) -> Path:
    rf.write_matrix(tmp / "runs", rf.HOLDS, scenarios=("paper_ramps",))
    return tmp / "runs"


# (command, module, kinds, argv(tmp, bad) -> list, where the bad input goes, its size limit)
# `bad(name)` makes the bad input at tmp/name; for the report it replaces one run's trace.csv.
INPUTS = [
    ("lpv-synth", "synth_cli", KINDS, lambda t, b: ["--check", b("g.yaml")], MiB),
    (
        "lpv-campaign",
        "campaign",
        KINDS,
        lambda t, b: ["--scenario", b("s.yaml"), "--out", t / "o"],
        MiB,
    ),
    ("lpv-campaign --summarize-only", "campaign", KINDS[1:], None, 16 * MiB),
    ("lpv-report", "report", KINDS, None, 256 * MiB),
    (
        "lpv-reproduce",
        "reproduce",
        ("missing", "directory", "fifo", "dev_zero"),
        lambda t, b: ["--dry-run", "--lpv-sim", sys.executable, "--scenarios", b("s.yaml")],
        MiB,
    ),
    (
        "lpv-bag-metrics",
        "bag_metrics",
        ("missing", "directory", "binary", "fifo", "dev_zero"),
        lambda t, b: [b("run.bag")],
        0,
    ),
    (
        "lpv-bag-metrics --compare",
        "bag_metrics",
        KINDS,
        lambda t, b: [t / "run.bag", "--compare", b("m.json")],
        16 * MiB,
    ),
    (
        "lpv-bag-metrics --expect",
        "bag_metrics",
        KINDS,
        lambda t, b: [t / "run.bag", "--expect", b("stats.json")],
        16 * MiB,
    ),
    (
        "lpv-bag-to-imu-csv",
        "bag_to_imu_csv",
        ("missing", "directory", "binary", "fifo", "dev_zero"),
        lambda t, b: [b("run.bag"), "--out", t / "imu.csv"],
        0,
    ),
]


def run(module: str, argv: list) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", f"lpv_tracker_tools.{module}", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )


def check_user_error(r: subprocess.CompletedProcess, bad: Path) -> None:
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode == 2, r.stderr
    assert ": error: " in r.stderr and str(bad) in r.stderr, r.stderr


@pytest.mark.parametrize(
    "command,module,kind,argv,limit",
    [(c, m, k, a, lim) for c, m, kinds, a, lim in INPUTS for k in kinds],
    ids=[f"{c}-{k}" for c, m, kinds, a, lim in INPUTS for k in kinds],
)
def test_a_bad_input_file_is_one_line_naming_it(tmp_path, command, module, kind, argv, limit):
    made = []

    def bad(name):
        made.append(make_bad(kind, tmp_path / name, limit))
        return made[-1]

    if command == "lpv-report":
        runs = report_runs(tmp_path)
        trace = runs / "paper_ramps" / "lpv-comp-kf" / "trace.csv"
        trace.unlink()
        bad_path = make_bad(kind, trace, limit)
        r = run(module, ["--runs", runs, "--out", tmp_path / "report", "--no-figures"])
    elif command == "lpv-campaign --summarize-only":
        (tmp_path / "o" / "runs" / "lpv").mkdir(parents=True)
        bad_path = bad("o/runs/lpv/seed_000001.json")
        r = run(
            module, ["--scenario", RAMPS, "--out", tmp_path / "o", "--summarize-only", "--no-plot"]
        )
        # A result file that cannot be read is a failed run (exit 1), named, not a crash.
        assert "Traceback" not in r.stderr, r.stderr
        assert r.returncode == 1 and str(bad_path) in r.stderr, r.stderr
        return
    else:
        r = run(module, argv(tmp_path, bad))
        bad_path = made[0]
    check_user_error(r, bad_path)


def _under_a_file(tmp: Path) -> Path:
    (tmp / "a_file").write_text("x")
    return tmp / "a_file" / "out"


OUTPUTS = [
    ("lpv-synth", "synth_cli", lambda t, o: ["--check", PAPER_GAINS, "--out", o]),
    (
        "lpv-campaign",
        "campaign",
        lambda t, o: ["--scenario", RAMPS, "--out", o, "--lpv-sim", sys.executable],
    ),
    ("lpv-report", "report", lambda t, o: ["--runs", report_runs(t), "--out", o, "--no-figures"]),
    (
        "lpv-reproduce",
        "reproduce",
        lambda t, o: ["--dry-run", "--lpv-sim", sys.executable, "--out", o],
    ),
    ("lpv-bag-to-imu-csv", "bag_to_imu_csv", lambda t, o: [bag_or_skip(t / "a.bag"), "--out", o]),
]


@pytest.mark.parametrize("command,module,argv", OUTPUTS, ids=[c for c, _, _ in OUTPUTS])
@pytest.mark.parametrize("where", ["under_a_file", "a_directory"])
def test_an_output_that_cannot_be_written_is_one_line_naming_it(
    tmp_path, command, module, argv, where
):
    if where == "under_a_file":
        out = _under_a_file(tmp_path)
    else:
        out = tmp_path / "a_directory"
        out.mkdir()
        if module in ("campaign", "report", "reproduce"):  # these --out are directories
            out = make_bad("binary", tmp_path / "a_binary_file", 0)
    r = run(module, argv(tmp_path, out))
    check_user_error(r, out if where == "a_directory" else out.parent)
