"""tools/bag_metrics.py on synthetic bags with analytic metrics (no ROS master or build needed:
the message classes are generated from ros/msg/*.msg with genpy, as rosbag does on reading).
The equality with lpv_sim on a real lockstep run is tests/ros/test_sim_lockstep.py."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

rosbag = pytest.importorskip("rosbag")  # Debian's python3-rosbag (the venv sees system packages)
genpy_dynamic = pytest.importorskip("genpy.dynamic")
import rospy  # noqa: E402  (rospy.Time; ships with rosbag)

from lpv_tracker_tools import bag_metrics  # noqa: E402

REPO = Path(__file__).resolve().parents[2]

HEADER = Path("/usr/share/std_msgs/msg/Header.msg")
DT = 0.01  # [s]
N = 600
T0 = 1.0  # stamp of the first row [s]
TOL = 1e-12


def message_class(name: str):
    if not HEADER.exists():
        pytest.skip("std_msgs/Header.msg not installed")
    text = (REPO / "ros/msg" / f"{name}.msg").read_text()
    full = text + "\n" + "=" * 80 + "\nMSG: std_msgs/Header\n" + HEADER.read_text()
    return genpy_dynamic.generate_dynamic(f"lpv_tracker/{name}", full)[f"lpv_tracker/{name}"]


def row_values(k: int):
    """The synthetic run: errors settle at k = 350, a push during k in [300, 305),
    a slope (theta = 0.1 rad) during k in [100, 200), outside the polytope for k < 30."""
    slope = 100 <= k < 200
    theta = 0.1 if slope else 0.0
    return dict(
        e1=0.1 if k < 350 else 0.0,
        e2=(0.2 * (-1) ** k) if k < 350 else 0.005,
        e3=0.03 if k < 250 else 0.0,
        theta=theta,
        hat=theta + 0.01,
        accel=theta + 0.02,
        gyro=theta - 0.04,
        v_r0=0.3,
        ground=0.35 if slope else 0.3,
        outside=k < 30,
        push=300 <= k < 305,
    )


@pytest.fixture(scope="module")
def bag_path(tmp_path_factory):
    Status, Truth = message_class("TrackingStatus"), message_class("PlantTruth")
    path = tmp_path_factory.mktemp("bag") / "synthetic.bag"
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(N):
            v = row_values(k)
            stamp = rospy.Time.from_sec(T0 + k * DT)
            s = Status()
            s.header.stamp = stamp
            s.e1, s.e2, s.e3 = v["e1"], v["e2"], v["e3"]
            s.pitch = s.pitch_kf = v["hat"]
            s.pitch_accel, s.pitch_gyro = v["accel"], v["gyro"]
            s.v_r0 = v["v_r0"]
            s.outside_polytope = v["outside"]
            g = Truth()
            g.header.stamp = stamp
            g.pitch = v["theta"]
            g.ground_speed = v["ground"]
            g.push_active = v["push"]
            bag.write("/tracking_status", s, stamp)
            bag.write("/plant_truth", g, stamp)
        extra = Status()  # a status without a truth row of its stamp is not a row
        extra.header.stamp = rospy.Time.from_sec(T0 + N * DT)
        extra.e1 = 100.0
        bag.write("/tracking_status", extra, extra.header.stamp)
        write_summary(bag, {"/tracking_status": N + 1, "/plant_truth": N}, extra.header.stamp)
    return path


def write_summary(bag, counts, stamp):
    """The last message lpv_tracker_plant writes into a bag it records."""
    summary = message_class("RecordingSummary")()
    summary.header.stamp = stamp
    summary.mode = "lockstep"
    summary.topics, summary.counts = list(counts), list(counts.values())
    bag.write(bag_metrics.SUMMARY_TOPIC, summary, stamp)


def copy_bag(src, dst, keep):
    """dst: the messages of src for which keep(topic, index on its topic) is true."""
    seen = {}
    with rosbag.Bag(str(src)) as a, rosbag.Bag(str(dst), "w") as b:
        for topic, msg, t, conn in a.read_messages(raw=True, return_connection_header=True):
            seen[topic] = seen.get(topic, -1) + 1
            if keep(topic, seen[topic]):
                b.write(topic, msg, t, raw=True, connection_header=conn)


def test_rows_join_on_stamps(bag_path):
    rows = bag_metrics.read_rows(str(bag_path), "/tracking_status", "/plant_truth")
    assert len(rows) == N
    assert rows[0].t == 0.0
    assert rows[-1].t == pytest.approx((N - 1) * DT, abs=1e-9)
    assert bag_metrics.control_period(rows) == pytest.approx(DT, abs=1e-9)


def test_metrics_match_the_analytic_values(bag_path):
    rows = bag_metrics.read_rows(str(bag_path), "/tracking_status", "/plant_truth")
    m = bag_metrics.compute_metrics(rows, bag_metrics.control_period(rows))
    assert m["duration_s"] == pytest.approx(N * DT, abs=TOL)
    assert m["rms_e1"] == pytest.approx(0.1 * math.sqrt(350 / N), abs=TOL)
    assert m["rms_e2"] == pytest.approx(math.sqrt((350 * 0.04 + 250 * 0.005**2) / N), abs=TOL)
    assert m["rms_e3"] == pytest.approx(0.03 * math.sqrt(250 / N), abs=TOL)
    assert m["max_abs_e2"] == pytest.approx(0.2, abs=TOL)
    assert m["pitch_rmse"] == pytest.approx(0.01, abs=1e-9)
    assert m["pitch_rmse_kf"] == pytest.approx(0.01, abs=1e-9)
    assert m["pitch_rmse_accel"] == pytest.approx(0.02, abs=1e-9)
    assert m["pitch_rmse_gyro"] == pytest.approx(0.04, abs=1e-9)
    assert m["ground_speed_rms_error"] == pytest.approx(0.05, abs=1e-9)
    assert m["time_outside_polytope"] == pytest.approx(30 * DT, abs=TOL)
    # push ends at row 305 (t = 3.05 s); errors within tolerance from row 350 (t = 3.50 s)
    assert m["recovery_time"] == pytest.approx(0.45, abs=1e-9)


def flat_row(k, **changes):
    """Row k of a quiet run on flat ground at 0.3 m/s (every error and angle 0), with `changes`."""
    fields = dict(
        t=k * DT,
        e1=0.0,
        e2=0.0,
        e3=0.0,
        theta_true=0.0,
        theta_hat=0.0,
        theta_kf=0.0,
        theta_accel=0.0,
        theta_gyro=0.0,
        v_r0=0.3,
        ground_speed=0.3,
        outside_polytope=False,
        push_active=False,
    )
    fields.update(changes)
    return bag_metrics.Row(**fields)


def test_flat_run_without_push_has_null_optional_metrics():
    rows = [flat_row(k) for k in range(10)]
    m = bag_metrics.compute_metrics(rows, DT)
    assert m["ground_speed_rms_error"] is None and m["recovery_time"] is None


def test_rows_past_the_reference_end_are_outside_the_error_span():
    """As sim::compute_metrics: the errors over the reference's span, the duration over all."""
    rows = [
        flat_row(k, e1=0.1 if k >= 6 else 0.0, outside_polytope=k >= 6, reference_finished=k >= 8)
        for k in range(10)
    ]
    m = bag_metrics.compute_metrics(rows, DT)
    assert m["duration_s"] == pytest.approx(10 * DT) and m["metric_span_s"] == pytest.approx(8 * DT)
    assert m["rms_e1"] == pytest.approx(0.1 * math.sqrt(2 / 8), abs=1e-12)
    assert m["time_outside_polytope"] == pytest.approx(2 * DT)


def test_cli_writes_json_and_compares(bag_path, tmp_path):
    out = tmp_path / "metrics.json"
    cmd = [sys.executable, str(REPO / "tools/bag_metrics.py"), str(bag_path), "--out", str(out)]
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    m = json.loads(out.read_text())
    assert m["rows"] == N and m["rms_e1"] == pytest.approx(0.1 * math.sqrt(350 / N), abs=TOL)

    ref = tmp_path / "ref.json"
    ref.write_text(json.dumps({**m, "rms_e2": m["rms_e2"] * 1.005}))  # 0.5 % off: within 1 %
    r = subprocess.run(cmd + ["--compare", str(ref), "--rtol", "0.01"], capture_output=True)
    assert r.returncode == 0, r.stdout
    ref.write_text(json.dumps({**m, "rms_e3": m["rms_e3"] * 1.02}))  # 2 % off: fails
    r = subprocess.run(
        cmd + ["--compare", str(ref), "--rtol", "0.01"], capture_output=True, text=True
    )
    assert r.returncode == 1 and "FAIL rms_e3" in r.stdout


def test_missing_rows_are_counted():
    rows = [flat_row(k) for k in range(10) if k not in (3, 4, 7)]
    assert bag_metrics.missing_rows(rows, DT) == 3
    assert bag_metrics.missing_rows(rows[:3], DT) == 0


def test_bag_without_status_topic_is_an_error(bag_path):
    r = subprocess.run(
        [
            sys.executable,
            str(REPO / "tools/bag_metrics.py"),
            str(bag_path),
            "--status-topic",
            "/nothing",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "no /nothing messages" in r.stderr


def test_complete_bag_has_no_recording_problems(bag_path):
    assert bag_metrics.recording_problems(str(bag_path)) == []


def test_a_dropped_message_is_a_recording_problem(bag_path, tmp_path):
    cut = tmp_path / "cut.bag"
    copy_bag(bag_path, cut, lambda topic, k: not (topic == "/plant_truth" and k == 17))
    assert bag_metrics.recording_problems(str(cut)) == [
        f"{cut}: /plant_truth: {N - 1} messages, the run produced {N} (1 lost)"
    ]
    r = subprocess.run(
        [sys.executable, str(REPO / "tools/bag_metrics.py"), str(cut)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "the recording is incomplete" in r.stderr
    assert "/plant_truth: 599 messages, the run produced 600 (1 lost)" in r.stderr


def test_a_bag_without_summary_is_incomplete(bag_path, tmp_path):
    cut = tmp_path / "nosummary.bag"
    copy_bag(bag_path, cut, lambda topic, k: topic != bag_metrics.SUMMARY_TOPIC)
    (problem,) = bag_metrics.recording_problems(str(cut))
    assert f"no {bag_metrics.SUMMARY_TOPIC} summary" in problem


def test_expected_counts_from_a_stats_file(bag_path, tmp_path):
    """--expect: another recorder's bag against the plant's counts; more is fine, less is not."""
    stats = tmp_path / "stats.json"
    stats.write_text(
        json.dumps({"recorded": {"/plant_truth": N - 5, "/tracking_status": N + 3, "/odom": 2}})
    )
    expected = bag_metrics.expected_counts(str(stats))
    problems = bag_metrics.recording_problems(str(bag_path), expected)
    assert problems == [
        f"{bag_path}: /odom: 0 messages, the run produced 2 (2 lost)",
        f"{bag_path}: /tracking_status: {N + 1} messages, the run produced {N + 3} (2 lost)",
    ]
    stats.write_text(json.dumps({"recorded": {}}))
    with pytest.raises(ValueError, match="recorded: expected a non-empty mapping"):
        bag_metrics.expected_counts(str(stats))
