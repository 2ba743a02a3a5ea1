"""lpv_sim as a user runs it: outputs, their format (docs/outputs.md) and its errors.

Needs the built binary: build/src/apps/lpv_sim, or the path in $LPV_SIM (skipped otherwise, so
that the Python tools can be tested without a C++ build).
"""

import csv
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))
SHORT = ROOT / "config" / "scenarios" / "short_test.yaml"

pytestmark = pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")


def documented_columns():
    """The trace.csv column names listed in docs/outputs.md, in order."""
    text = (ROOT / "docs" / "outputs.md").read_text()
    section = text.split("## `trace.csv`")[1].split("## ")[0]
    names = []
    for line in section.splitlines():
        if line.startswith("| `"):
            names += re.findall(r"`([a-z_0-9]+)`", line.split("|")[1])
    return names


def run(*args):
    return subprocess.run([str(LPV_SIM), *map(str, args)], capture_output=True, text=True)


def test_writes_the_documented_outputs(tmp_path):
    r = run("--scenario", SHORT, "--controller", "lpv", "--out", tmp_path, "--quiet")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "trace.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == documented_columns()
    duration = json.loads((tmp_path / "metrics.json").read_text())["duration_s"]
    assert len(rows) - 1 == pytest.approx(duration / 0.01, abs=1)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    for key in [
        "rms_e1",
        "rms_e2",
        "rms_e3",
        "max_abs_e2",
        "ground_speed_rms_error",
        "pitch_rmse",
        "time_outside_polytope",
        "recovery_time",
        "wall_time_s",
        "real_time_factor",
    ]:
        assert key in metrics, key
    imu = (tmp_path / "imu.csv").read_text().splitlines()
    assert imu[0] == "t,ax,ay,az,gx,gy,gz"
    assert len(imu) > 100
    assert not list(tmp_path.glob("*.tmp*")), "a temporary file was left behind"


def test_options_change_the_run(tmp_path):
    base = run("--scenario", SHORT, "--out", tmp_path / "a", "-q", "--duration", "3")
    other = run(
        "--scenario",
        SHORT,
        "--out",
        tmp_path / "b",
        "-q",
        "--duration",
        "3",
        "--controller",
        "nonlinear",
        "--estimator",
        "accel",
        "--no-tilt-compensation",
        "--seed",
        "99",
    )
    assert base.returncode == 0 and other.returncode == 0, base.stderr + other.stderr
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert a["duration_s"] == pytest.approx(3.0, abs=0.011)
    assert (b["controller"], b["estimator"], b["tilt_compensation"], b["seed"]) == (
        "nonlinear",
        "accel",
        False,
        99,
    )
    assert a["rms_e2"] != b["rms_e2"]


def test_metrics_name_the_friction_bound_of_the_run(tmp_path):
    law = os.fsdecode(
        scenario_copy(
            tmp_path, physics=("rates:", "physics:\n  friction_normal: contact_law\nrates:")
        )
    )
    for scenario, out, bound in ((SHORT, "default", "previous_step"), (law, "law", "contact_law")):
        r = run(
            "--scenario", scenario, "--out", tmp_path / out, "-q", "--duration", "1", "--no-trace"
        )
        assert r.returncode == 0, r.stderr
        assert json.loads((tmp_path / out / "metrics.json").read_text())["friction_normal"] == bound


OVERRIDE_RUN = ["-q", "--duration", "1.5", "--no-trace"]


def override_runs(tmp_path, variants) -> dict:
    """{name: metrics.json without timing and scenario names} of 1.5 s runs, one per
    (name, scenario file, extra options); the option tests compare a file's key with its
    override through these."""
    got = {}
    for name, scenario, option in variants:
        r = run("--scenario", scenario, "--out", tmp_path / name, *OVERRIDE_RUN, *option)
        assert r.returncode == 0, r.stderr
        got[name] = without_timing(json.loads((tmp_path / name / "metrics.json").read_text()))
        got[name].pop("scenario_file"), got[name].pop("scenario")  # a copy has its own name
    return got


def test_friction_normal_option_overrides_the_scenario(tmp_path):
    law = os.fsdecode(
        scenario_copy(
            tmp_path, physics=("rates:", "physics:\n  friction_normal: contact_law\nrates:")
        )
    )
    lcp = os.fsdecode(
        scenario_copy(
            tmp_path, b"lcp.yaml", physics=("rates:", "physics:\n  friction_normal: lcp\nrates:")
        )
    )
    got = override_runs(
        tmp_path,
        (
            ("file_default", SHORT, []),
            ("file_lcp", lcp, []),
            ("file_law", law, []),
            ("law_by_option", SHORT, ["--friction-normal", "contact_law"]),
            ("lcp_by_option", law, ["--friction-normal", "lcp"]),
            ("previous_step_by_option", law, ["--friction-normal", "previous_step"]),
        ),
    )
    assert got["law_by_option"]["friction_normal"] == "contact_law"
    assert got["lcp_by_option"]["friction_normal"] == "lcp"
    # The option gives the run the file's key would give, and the two bounds differ.
    assert got["law_by_option"] == got["file_law"]
    assert got["lcp_by_option"] == got["file_lcp"]
    assert got["previous_step_by_option"] == got["file_default"]
    assert got["file_default"]["friction_normal"] == "previous_step"
    assert got["file_law"]["rms_e1"] != got["file_lcp"]["rms_e1"] != got["file_default"]["rms_e1"]
    r = run(
        "--scenario", SHORT, "--out", tmp_path / "bad", *OVERRIDE_RUN, "--friction-normal", "exact"
    )
    assert r.returncode >= 100 and "--friction-normal" in r.stderr


def test_friction_iterations_option_overrides_the_scenario(tmp_path):
    three = os.fsdecode(
        scenario_copy(tmp_path, physics=("rates:", "physics:\n  friction_iterations: 3\nrates:"))
    )
    got = override_runs(
        tmp_path,
        (
            ("file_default", SHORT, []),
            ("file_three", three, []),
            ("three_by_option", SHORT, ["--friction-iterations", "3"]),
            ("none_by_option", three, ["--friction-iterations", "0"]),
        ),
    )
    assert got["file_default"]["friction_iterations"] == 0
    assert got["file_default"]["friction_resolves"] == 0
    assert got["file_three"]["friction_iterations"] == 3
    assert got["three_by_option"] == got["file_three"]
    assert got["none_by_option"] == got["file_default"]
    for bad in ("21", "-1", "two"):
        r = run(
            "--scenario",
            SHORT,
            "--out",
            tmp_path / "bad",
            *OVERRIDE_RUN,
            "--friction-iterations",
            bad,
        )
        assert r.returncode >= 100 and "--friction-iterations" in r.stderr, r.stderr


def test_physics_dt_option_gives_the_run_of_the_file_with_that_step(tmp_path):
    coarse = os.fsdecode(scenario_copy(tmp_path, dt=("physics_dt: 0.001", "physics_dt: 0.002")))
    got = override_runs(
        tmp_path,
        (
            ("file_1ms", SHORT, []),
            ("file_2ms", coarse, []),
            ("option_2ms", SHORT, ["--physics-dt", "0.002"]),
        ),
    )
    assert got["option_2ms"]["physics_dt"] == 0.002
    assert got["option_2ms"] == got["file_2ms"]
    assert got["file_2ms"]["rms_e1"] != got["file_1ms"]["rms_e1"]


@pytest.mark.parametrize(
    "value, why",
    [
        ("0.003", "the control period rates.control_dt = 0.01 s is not a whole multiple of it"),
        ("0.01", "the IMU period 1 / imu.rate_hz = 0.005 s is not a whole multiple of it"),
        ("0.1", "must be a finite number in [1e-05, 0.05], got 0.1"),
        ("nan", "must be a finite number in [1e-05, 0.05], got nan"),
    ],
)
def test_a_physics_dt_that_does_not_fit_the_rates_is_refused(tmp_path, value, why):
    imu_200_hz = os.fsdecode(scenario_copy(tmp_path, imu=("rate_hz: 100.0", "rate_hz: 200.0")))
    r = run("--scenario", imu_200_hz, "--out", tmp_path / "out", "-q", "--physics-dt", value)
    assert r.returncode != 0
    assert "--physics-dt" in r.stderr and why in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_a_malformed_scenario_names_the_key_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = SHORT.read_text().replace(
        "robot: ../robots/default.yaml", f"robot: {ROOT / 'config' / 'robots' / 'default.yaml'}"
    )
    bad.write_text(text.replace("control_dt: 0.01", "control_dt: .nan"))
    out = tmp_path / "out"
    r = run("--scenario", bad, "--out", out, "-q")
    assert r.returncode != 0
    assert "bad.yaml" in r.stderr and "control_dt" in r.stderr, r.stderr
    assert not (out / "trace.csv").exists()


def test_bad_command_line_is_refused(tmp_path):
    r = run("--scenario", SHORT, "--out", tmp_path, "--controller", "pid")
    assert r.returncode != 0 and "controller" in r.stderr


def scenario_copy(tmp_path, name=b"scenario.yaml", robot=None, **subs):
    """short_test.yaml written under tmp_path as `name` (bytes: any file name), its robot path
    absolute (or `robot`), with text substitutions old=new from `subs`."""
    text = SHORT.read_text().replace(
        "robot: ../robots/default.yaml", f"robot: {robot or ROOT / 'config/robots/default.yaml'}"
    )
    for old, new in subs.values():
        assert old in text, old
        text = text.replace(old, new)
    path = os.path.join(os.fsencode(tmp_path), name)
    with open(path, "w") as f:
        f.write(text)
    return path


def snapshot(out):
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


def litter(parent):
    """Staging directories (".NAME.lpv-out.PID") and temporary files left in or beside out."""
    return sorted(p.name for p in parent.rglob("*") if ".lpv-" in p.name or ".tmp." in p.name)


@pytest.mark.parametrize(
    "option,value",
    [
        ("--duration", "nan"),
        ("--duration", "inf"),
        ("--duration", "-1"),
        ("--duration", "1e300"),
        ("--innovation-gate", "nan"),
        ("--innovation-gate", "inf"),
        ("--kalman-q", "nan"),
        ("--kalman-r", "inf"),
        ("--max-tilt-deg", "nan"),
    ],
)
def test_non_finite_and_out_of_range_numbers_are_refused(tmp_path, option, value):
    r = run("--scenario", SHORT, "--out", tmp_path / "out", "-q", option, value)
    assert r.returncode != 0
    assert option in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_a_control_period_longer_than_the_run_is_an_error(tmp_path):
    r = run("--scenario", SHORT, "--out", tmp_path / "out", "-q", "--duration", "0.005")
    assert r.returncode == 1
    assert "--duration: the control period rates.control_dt = 0.01 s is longer than the run" in (
        r.stderr
    ), r.stderr
    assert not (tmp_path / "out").exists()


def test_a_robot_that_odes_asserts_on_is_refused_not_aborted(tmp_path):
    """ODE asserted (SIGABRT) on such robots, which the loader once accepted."""
    robot = tmp_path / "robot.yaml"
    for key, old, new in [
        ("wheels.track", "track: 0.34", "track: 1.0e9"),
        ("chassis.size[0]", "size: [0.42,", "size: [1.0e300,"),
    ]:
        robot.write_text((ROOT / "config/robots/default.yaml").read_text().replace(old, new))
        sc = scenario_copy(tmp_path, robot=robot)
        r = run("--scenario", os.fsdecode(sc), "--out", tmp_path / "out", "-q")
        assert r.returncode == 1, (r.returncode, r.stderr)
        assert key in r.stderr and "what ODE handles" in r.stderr, r.stderr


def test_metrics_list_the_non_finite_ones(tmp_path):
    r = run("--scenario", SHORT, "--out", tmp_path, "-q", "--duration", "1")
    assert r.returncode == 0, r.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["non_finite_metrics"] == []
    assert metrics["recovery_time"] is None  # null: not applicable (no push in the first 1 s)


def test_a_failure_while_writing_leaves_the_previous_set(tmp_path):
    """A scenario name that is not UTF-8 cannot go into metrics.json: trace.csv and imu.csv
    were renamed into place before that failed, beside the old metrics.json."""
    out = tmp_path / "out"
    assert run("--scenario", SHORT, "--out", out, "-q", "--duration", "1").returncode == 0
    before = snapshot(out)
    bad = scenario_copy(tmp_path, name=b"\xff\xfe.yaml")
    r = run("--scenario", os.fsdecode(bad), "--out", out, "-q", "--duration", "2")
    assert r.returncode == 1, r.stderr
    assert snapshot(out) == before
    assert litter(tmp_path) == []


def test_a_full_disk_while_writing_leaves_the_previous_set(tmp_path):
    """A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored) makes a write fail with EFBIG, as a full
    disk would: the new set is incomplete and must not replace the old one."""
    import resource
    import signal

    out = tmp_path / "out"
    assert run("--scenario", SHORT, "--out", out, "-q", "--duration", "1").returncode == 0
    before = snapshot(out)

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (100000, 100000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    r = subprocess.run(
        [str(LPV_SIM), "--scenario", str(SHORT), "--out", str(out), "-q"],
        capture_output=True,
        text=True,
        preexec_fn=small_files,
    )
    assert r.returncode == 1, r.stderr
    assert "trace.csv: cannot write" in r.stderr, r.stderr
    assert snapshot(out) == before
    assert litter(tmp_path) == []


@pytest.mark.parametrize("sig,code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_during_a_run_leaves_the_previous_set_and_no_temporaries(tmp_path, sig, code):
    import signal
    import time

    out = tmp_path / "out"
    assert run("--scenario", SHORT, "--out", out, "-q", "--duration", "1").returncode == 0
    before = snapshot(out)
    proc = subprocess.Popen(
        [str(LPV_SIM), "--scenario", str(SHORT), "--out", str(out), "-q", "--duration", "3600"],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        staging = tmp_path / f".out.lpv-out.{proc.pid}"
        deadline = time.monotonic() + 120  # a bound on the wait, not a timing assertion
        while not staging.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert staging.exists(), "the run never staged its outputs"
        proc.send_signal(getattr(signal, sig))
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, err
    assert f"interrupted by {sig}" in err, err
    assert snapshot(out) == before
    assert litter(tmp_path) == []


def test_stale_staging_of_a_dead_process_is_removed(tmp_path):
    """What SIGKILL leaves (a staging directory named after its PID) goes with the next run; a
    live process's is kept."""
    child = os.fork()
    if child == 0:
        os._exit(0)
    os.waitpid(child, 0)  # now a PID of no live process
    dead = tmp_path / f".out.lpv-out.{child}"
    alive = tmp_path / f".out.lpv-out.{os.getpid()}"
    for d in (dead, alive):
        d.mkdir()
        (d / "trace.csv").write_text("half a trace")
    assert (
        run("--scenario", SHORT, "--out", tmp_path / "out", "-q", "--duration", "1").returncode == 0
    )
    assert not dead.exists()
    assert alive.exists()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "imu.csv",
        "metrics.json",
        "trace.csv",
    ]


def test_an_out_directory_with_other_files_is_refused(tmp_path):
    """The whole --out directory is replaced by the new set, so it must hold nothing else."""
    (tmp_path / "notes.txt").write_text("keep me")
    r = run("--scenario", SHORT, "--out", tmp_path, "-q", "--duration", "1")
    assert r.returncode == 1
    assert "'notes.txt'" in r.stderr, r.stderr
    assert (tmp_path / "notes.txt").read_text() == "keep me"
    assert not (tmp_path / "trace.csv").exists()


def test_no_trace_writes_the_same_metrics_alone(tmp_path):
    out = tmp_path / "run"
    full = run("--scenario", SHORT, "--out", out, "-q", "--duration", "3")
    assert full.returncode == 0, full.stderr
    assert sorted(p.name for p in out.iterdir()) == ["imu.csv", "metrics.json", "trace.csv"]
    traced = json.loads((out / "metrics.json").read_text())
    # The same directory: the earlier full set is replaced by metrics.json alone.
    bare = run("--scenario", SHORT, "--out", out, "-q", "--duration", "3", "--no-trace")
    assert bare.returncode == 0, bare.stderr
    assert [p.name for p in out.iterdir()] == ["metrics.json"]
    alone = json.loads((out / "metrics.json").read_text())
    for key in ("wall_time_s", "real_time_factor"):  # the machine's, not the run's
        traced.pop(key), alone.pop(key)
    assert alone == traced
    # A foreign file is still refused, before the run.
    (out / "notes.txt").write_text("mine")
    r = run("--scenario", SHORT, "--out", out, "-q", "--duration", "3", "--no-trace")
    assert r.returncode == 1 and "notes.txt" in r.stderr


def without_timing(metrics):
    """metrics.json without the machine's figures (the loop's wall time and real-time factor)."""
    return {k: v for k, v in metrics.items() if k not in ("wall_time_s", "real_time_factor")}


def test_batch_seeds_give_each_seed_its_single_run_metrics(tmp_path):
    out = tmp_path / "batch"
    r = run("--scenario", SHORT, "--out", out, "-q", "--duration", "2", "--no-trace",
            "--batch-seeds", 7, 3, 5)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert [p.name for p in out.iterdir()] == ["batch.json"]
    batch = json.loads((out / "batch.json").read_text())
    assert batch["scenario_file"] == str(SHORT)
    assert [(x["seed"], x["status"]) for x in batch["runs"]] == [(7, "ok"), (3, "ok"), (5, "ok")]
    singles = {}
    for seed in (3, 5, 7):
        one = tmp_path / f"seed_{seed}"
        r = run("--scenario", SHORT, "--out", one, "-q", "--duration", "2", "--no-trace",
                "--seed", seed)  # fmt: skip
        assert r.returncode == 0, r.stderr
        singles[seed] = json.loads((one / "metrics.json").read_text())
    for x in batch["runs"]:
        assert x["metrics"]["seed"] == x["seed"]
        assert without_timing(x["metrics"]) == without_timing(singles[x["seed"]])
    # The seeds give different runs (the IMU noise), so the equality above compares something.
    assert singles[3]["pitch_rmse_kf"] != singles[5]["pitch_rmse_kf"]
    # A single run into the batch's directory replaces batch.json by its own set.
    r = run("--scenario", SHORT, "--out", out, "-q", "--duration", "2", "--no-trace")
    assert r.returncode == 0, r.stderr
    assert [p.name for p in out.iterdir()] == ["metrics.json"]


@pytest.mark.parametrize(
    "args, why",
    [
        (["--batch-seeds", "1", "2"], "--no-trace"),  # a batch writes no traces
        (["--no-trace", "--batch-seeds", "1", "--seed", "4"], "--seed"),
        (["--no-trace", "--batch-seeds", "1", "2", "1"], "1 given twice"),
        (["--no-trace", "--batch-seeds", "x"], "--batch-seeds"),
    ],
)
def test_a_bad_batch_is_refused_before_any_run(tmp_path, args, why):
    out = tmp_path / "batch"
    r = run("--scenario", SHORT, "--out", out, "-q", *args)
    assert r.returncode >= 100 and why in r.stderr, (r.returncode, r.stderr)
    assert not out.exists()
