"""metrics.json from a rosbag of a ROS run (ros/launch/sim.launch record:=true).

The rows are the control steps: each lpv_tracker/TrackingStatus (tracking_status) joined by
header stamp with the lpv_tracker/PlantTruth (plant_truth) of the same instant. The metrics have
the definitions of src/sim/metrics.cpp (docs/outputs.md), so a lockstep run and lpv_sim on the
same scenario and seed can be compared:

    tools/bag_metrics.py run.bag --out metrics.json [--compare lpv_sim/metrics.json --rtol 0.01]
    tools/bag_metrics.py run.bag --record SCENARIO --devel build/devel [--controller lpv] ...

Every run first checks that the bag is complete: each topic's message count against the
run's own counts, from the bag's last message /lpv_tracker/recording (written by
lpv_tracker_plant ~bag, i.e. sim.launch record:=true) or from --expect STATS_JSON (the plant's
~stats_file, for a bag recorded by something else, e.g. `rosbag record`); a missing message is
an error (exit 2) naming the topic.
--compare exits 1 when rms_e1, rms_e2 or rms_e3 differ by more than --rtol (relative).
--record first records the bag: ros/launch/sim.launch in lockstep on a private master (a free
port), the same run as `lpv_sim --scenario SCENARIO --controller C` (exit 3 if it fails).
Needs the rosbag Python module (Debian's python3-rosbag; the project venv sees it). The message
classes come from the bag itself, so the lpv_tracker package need not be built or sourced.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

from . import bounded_file
from .atomic_file import write_text_atomically
from .cli import user_errors
from .metrics_file import encoded
from .project import REPO

# Same defaults as sim::MetricsOptions (include/lpv_tracker/sim/metrics.hpp).
SLOPE_THRESHOLD = 0.0349066  # |theta_true| above this counts as a slope [rad] (2 deg)
RECOVERY_POSITION_TOL = 0.02  # [m]
RECOVERY_HEADING_TOL = 0.02  # [rad]
RECOVERY_HOLD = 2.0  # [s]
COMPARED = ("rms_e1", "rms_e2", "rms_e3")
#: The last message of a bag recorded by lpv_tracker_plant (lpv_tracker/RecordingSummary).
SUMMARY_TOPIC = "/lpv_tracker/recording"


@dataclass
class Row:
    """One control step (the fields of sim::TraceRow that the metrics use)."""

    t: float
    e1: float
    e2: float
    e3: float
    theta_true: float
    theta_hat: float
    theta_kf: float
    theta_accel: float
    theta_gyro: float
    v_r0: float
    ground_speed: float
    outside_polytope: bool
    push_active: bool
    reference_finished: bool = False  # past the reference's end: outside the metrics' span


def _rms(sum_sq: float, n: int) -> float:
    return math.sqrt(sum_sq / n) if n else 0.0


def compute_metrics(rows: Sequence[Row], control_dt: float) -> Dict[str, Optional[float]]:
    """sim::compute_metrics (src/sim/metrics.cpp), row for row: the error sums over the
    reference's span (the rows before reference_finished), duration and recovery over all."""
    if not rows:
        raise ValueError("compute_metrics: no rows")
    n_all = len(rows)
    span = [r for r in rows if not r.reference_finished]
    n = len(span)
    s1 = s2 = s3 = sp = skf = sacc = sgyr = sgs = 0.0
    n_slope = n_outside = 0
    max_abs_e2 = 0.0
    for r in span:
        s1 += r.e1 * r.e1
        s2 += r.e2 * r.e2
        s3 += r.e3 * r.e3
        max_abs_e2 = max(max_abs_e2, abs(r.e2))
        sp += (r.theta_hat - r.theta_true) ** 2
        skf += (r.theta_kf - r.theta_true) ** 2
        sacc += (r.theta_accel - r.theta_true) ** 2
        sgyr += (r.theta_gyro - r.theta_true) ** 2
        if abs(r.theta_true) > SLOPE_THRESHOLD and r.v_r0 > 0:
            sgs += (r.ground_speed - r.v_r0) ** 2
            n_slope += 1
        n_outside += 1 if r.outside_polytope else 0
    m: Dict[str, Optional[float]] = {
        "duration_s": n_all * control_dt,
        "metric_span_s": n * control_dt,
        "rms_e1": _rms(s1, n),
        "rms_e2": _rms(s2, n),
        "rms_e3": _rms(s3, n),
        "max_abs_e2": max_abs_e2,
        "ground_speed_rms_error": _rms(sgs, n_slope) if n_slope else None,
        "pitch_rmse": _rms(sp, n),
        "pitch_rmse_kf": _rms(skf, n),
        "pitch_rmse_accel": _rms(sacc, n),
        "pitch_rmse_gyro": _rms(sgyr, n),
        "time_outside_polytope": n_outside * control_dt,
        "recovery_time": None,
    }
    # Recovery: the first disturbance ends at the last row of its first push_active run.
    k = 0
    while k < n_all and not rows[k].push_active:
        k += 1
    if k < n_all:
        while k < n_all and rows[k].push_active:
            k += 1
        t_end = rows[k].t if k < n_all else rows[-1].t
        hold = int(math.ceil(RECOVERY_HOLD / control_dt))
        run = 0
        for i in range(k, n_all):
            r = rows[i]
            within = (
                abs(r.e1) < RECOVERY_POSITION_TOL
                and abs(r.e2) < RECOVERY_POSITION_TOL
                and abs(r.e3) < RECOVERY_HEADING_TOL
            )
            run = run + 1 if within else 0
            if run > hold:
                m["recovery_time"] = rows[i - hold].t - t_end
                break
    return m


def read_rows(bag_path: str, status_topic: str, truth_topic: str) -> List[Row]:
    """The joined rows of a bag, in stamp order. Raises ValueError naming what is missing."""
    status: Dict[int, object] = {}
    truth: Dict[int, object] = {}
    with bounded_file.open_bag(bag_path) as bag:  # Debian's python3-rosbag
        for topic, msg, _ in bag.read_messages(topics=[status_topic, truth_topic]):
            key = msg.header.stamp.to_nsec()
            (status if topic == status_topic else truth)[key] = msg
    if not status:
        raise ValueError(f"{bag_path}: no {status_topic} messages")
    if not truth:
        raise ValueError(f"{bag_path}: no {truth_topic} messages")
    stamps = sorted(set(status) & set(truth))
    if not stamps:
        raise ValueError(f"{bag_path}: no {status_topic} stamp matches a {truth_topic} stamp")
    t0 = stamps[0]
    rows = []
    for k in stamps:
        s, g = status[k], truth[k]
        rows.append(
            Row(
                t=(k - t0) * 1e-9,
                e1=s.e1,
                e2=s.e2,
                e3=s.e3,
                theta_true=g.pitch,
                theta_hat=s.pitch,
                theta_kf=s.pitch_kf,
                theta_accel=s.pitch_accel,
                theta_gyro=s.pitch_gyro,
                v_r0=s.v_r0,
                ground_speed=g.ground_speed,
                outside_polytope=bool(s.outside_polytope),
                push_active=bool(g.push_active),
                reference_finished=bool(s.reference_finished),
            )
        )
    return rows


def recording_problems(bag_path: str, expected: Optional[Dict[str, int]] = None) -> List[str]:
    """Topics of the run missing messages in the bag. Against the bag's own summary
    (SUMMARY_TOPIC) the counts must be equal; against `expected` (topic -> count from the
    plant's stats_file, for a bag recorded by something else) a topic may have more (a
    recorder also gets the /clock published while the plant waits, and other publishers).
    Topics the run does not count (e.g. /rosout) are not checked. [] when nothing is lost."""
    exact = expected is None
    with bounded_file.open_bag(bag_path) as bag:  # Debian's python3-rosbag
        info = bag.get_type_and_topic_info().topics
        counts = {t: i.message_count for t, i in info.items()}
        if expected is None:
            summary = None
            for _, msg, _ in bag.read_messages(topics=[SUMMARY_TOPIC]):
                summary = msg
            if summary is None:
                return [
                    f"{bag_path}: no {SUMMARY_TOPIC} summary: not recorded by "
                    "lpv_tracker_plant ~bag (sim.launch record:=true), or cut short; "
                    "--expect STATS_JSON checks a bag recorded otherwise"
                ]
            expected = dict(zip(summary.topics, summary.counts))
    problems = []
    for topic, n in sorted(expected.items()):
        got = counts.get(topic, 0)
        if got < n or (exact and got != n):
            problems.append(
                f"{bag_path}: {topic}: {got} messages, the run produced {n}"
                + (f" ({n - got} lost)" if got < n else "")
            )
    return problems


def expected_counts(stats_path: str) -> Dict[str, int]:
    """topic -> count from the plant's ~stats_file ("recorded"). Raises ValueError (UserError
    when the file cannot be read)."""
    doc = bounded_file.read_json(stats_path)
    rec = doc.get("recorded") if isinstance(doc, dict) else None
    if (
        not isinstance(rec, dict)
        or not rec
        or not all(isinstance(v, int) and v >= 0 for v in rec.values())
    ):
        raise ValueError(
            f"{stats_path}: recorded: expected a non-empty mapping topic -> count "
            "(the stats_file of a run recorded with ~bag)"
        )
    return {str(k): int(v) for k, v in rec.items()}


def control_period(rows: Sequence[Row]) -> float:
    """Median stamp spacing [s], rounded to 1 us."""
    if len(rows) < 2:
        raise ValueError("need at least two rows to find the control period")
    gaps = sorted(b.t - a.t for a, b in zip(rows, rows[1:]))
    return round(gaps[len(gaps) // 2], 6)


def missing_rows(rows: Sequence[Row], control_dt: float) -> int:
    """Control steps absent between the first and last row (a recorder that dropped messages,
    or status/truth messages without a partner)."""
    if len(rows) < 2:
        return 0
    return max(0, int(round((rows[-1].t - rows[0].t) / control_dt)) + 1 - len(rows))


def record(
    bag: str,
    scenario: str,
    devel: str,
    controller: str,
    timeout: float,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
) -> int:
    """Records `bag` with sim.launch in lockstep (record:=true) on its own master."""
    import socket
    import subprocess

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    # The checkout's launch file; an installed copy (rosrun lpv_tracker bag_metrics.py) has
    # none beside it and launches the package's, found through the sourced ROS_PACKAGE_PATH.
    checkout_launch = REPO / "ros/launch/sim.launch"
    launch = [str(checkout_launch)] if checkout_launch.is_file() else ["lpv_tracker", "sim.launch"]
    env = {**os.environ, "PATH": "/usr/bin:" + os.environ.get("PATH", "")}
    out = subprocess.run(
        ["bash", "-c", f"source '{devel}/setup.bash' && env -0"],
        env=env,
        capture_output=True,
        check=True,
    ).stdout.decode()
    env = dict(kv.split("=", 1) for kv in out.split("\0") if "=" in kv)
    env["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    if os.path.exists(bag):  # the plant leaves no bag when the run fails: never read an old one
        os.remove(bag)
    cmd = [
        "roslaunch",
        "-p",
        str(port),
        *launch,
        f"scenario:={os.path.abspath(scenario)}",
        f"controller:={controller}",
        "mode:=lockstep",
        "record:=true",
        f"bag:={os.path.abspath(bag)}",
    ]
    if seed is not None:
        cmd.append(f"seed:={seed}")
    if duration is not None:
        cmd.append(f"duration:={duration!r}")
    try:
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        print(f"bag_metrics: error: {' '.join(cmd)}: no end within {timeout} s", file=sys.stderr)
        return 3
    if r.returncode != 0 or not os.path.exists(bag):
        print(f"bag_metrics: error: {' '.join(cmd)} failed:\n{r.stdout[-2000:]}", file=sys.stderr)
        return 3
    return 0


def reproduce_check(
    out_dir, devel, scenarios, runs_dir, seed=None, duration=None, run_name="lpv-comp-kf", rtol=0.01
) -> int:
    """tools/reproduce.py --ros: each scenario's baseline run again through ROS (sim.launch in
    lockstep, a real roscore), its bag's metrics against lpv_sim's. Writes OUT/ros/<stem>/
    (run.bag, metrics.json, compare.txt). Returns 1 if any run fails or differs, else 0."""
    bad = 0
    for sc in scenarios:
        stem = os.path.splitext(os.path.basename(str(sc)))[0]
        d = os.path.join(str(out_dir), stem)
        os.makedirs(d, exist_ok=True)
        bag = os.path.join(d, "run.bag")
        ref = os.path.join(str(runs_dir), stem, run_name, "metrics.json")
        argv = [
            bag,
            "--record",
            str(sc),
            "--devel",
            str(devel),
            "--out",
            os.path.join(d, "metrics.json"),
            "--compare",
            ref,
            "--rtol",
            str(rtol),
        ]
        if seed is not None:
            argv += ["--seed", str(seed)]
        if duration is not None:
            argv += ["--duration", repr(duration)]
        if not os.path.exists(ref):
            print(f"reproduce --ros: {stem}: no {ref} to compare with", file=sys.stderr)
            bad = 1
            continue
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = main(argv)
        with open(os.path.join(d, "compare.txt"), "w") as f:
            f.write(buf.getvalue())
        verdict = "ok    " if rc == 0 else "FAILED"
        print(f"[ros  ] {verdict} {stem}/{run_name} through ROS vs lpv_sim (rtol {rtol}):")
        print(
            "".join(f"    {line}\n" for line in buf.getvalue().splitlines() if ": bag " in line),
            end="",
        )
        bad |= rc != 0
    return 1 if bad else 0


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def compare(ours: Dict, ref: Dict, rtol: float) -> List[str]:
    """Lines describing each compared key; those out of tolerance start with 'FAIL'."""
    out = []
    for key in COMPARED:
        a, b = ours.get(key), ref.get(key)
        if a is None or b is None:
            out.append(f"FAIL {key}: missing ({a} vs {b})")
            continue
        if not all(_finite(x) for x in (a, b)):  # lpv_sim writes "nan", "inf", "-inf"
            out.append(f"FAIL {key}: not a finite number (bag {a!r} vs reference {b!r})")
            continue
        rel = abs(a - b) / max(abs(b), 1e-12)
        tag = "ok  " if rel <= rtol else "FAIL"
        out.append(f"{tag} {key}: bag {a:.6g} vs reference {b:.6g} (relative difference {rel:.2e})")
    return out


@user_errors("bag_metrics")
def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("bag", help="rosbag with tracking_status and plant_truth")
    ap.add_argument("--out", help="metrics.json to write (atomically); default: print only")
    ap.add_argument("--status-topic", default="/tracking_status")
    ap.add_argument("--truth-topic", default="/plant_truth")
    ap.add_argument("--control-dt", type=float, help="row spacing [s] (default: from the stamps)")
    ap.add_argument(
        "--compare", help="metrics.json (e.g. lpv_sim's) to compare the RMS errors with"
    )
    ap.add_argument("--rtol", type=float, default=0.01, help="relative tolerance of --compare")
    ap.add_argument(
        "--expect",
        metavar="STATS_JSON",
        help="the run's counts per topic from the plant's ~stats_file (default: the "
        "bag's own /lpv_tracker/recording summary)",
    )
    ap.add_argument("--record", metavar="SCENARIO", help="first record BAG with sim.launch")
    ap.add_argument(
        "--devel", help="<build>/devel of the ROS build, or an install space (with --record)"
    )
    ap.add_argument("--controller", default="lpv", help="controller of --record")
    ap.add_argument("--timeout", type=float, default=600.0, help="wall-time limit of --record [s]")
    ap.add_argument("--seed", type=int, help="--record: override the scenario's seed")
    ap.add_argument("--duration", type=float, help="--record: override its duration [s]")
    a = ap.parse_args(argv)
    ref = None
    if a.compare:  # read first: a bad --compare fails before the bag is read (or recorded)
        ref = bounded_file.read_json(a.compare)
        if not isinstance(ref, dict):
            raise bounded_file.file_error(a.compare, "expected a JSON object (a metrics.json)")
    if a.record:
        if not a.devel:
            ap.error("--record needs --devel")
        rc = record(a.bag, a.record, a.devel, a.controller, a.timeout, a.seed, a.duration)
        if rc:
            return rc
    try:
        problems = recording_problems(a.bag, expected_counts(a.expect) if a.expect else None)
        if problems:
            raise ValueError("the recording is incomplete:\n  " + "\n  ".join(problems))
        rows = read_rows(a.bag, a.status_topic, a.truth_topic)
        dt = a.control_dt if a.control_dt else control_period(rows)
        gaps = missing_rows(rows, dt)
        if gaps:
            raise ValueError(
                f"{a.bag}: {gaps} control steps missing between the first and the "
                f"last {a.status_topic}"
            )
        m = compute_metrics(rows, dt)
    except (ValueError, OSError) as e:
        print(f"bag_metrics: error: {e}", file=sys.stderr)
        return 2
    doc = encoded({"source": "rosbag", "bag": a.bag, "rows": len(rows), "control_dt": dt, **m})
    text = json.dumps(doc, indent=2) + "\n"
    if a.out:
        write_text_atomically(a.out, text)
    else:
        sys.stdout.write(text)
    if a.compare:
        lines = compare(m, ref, a.rtol)
        print("\n".join(lines))
        if any(line.startswith("FAIL") for line in lines):
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
