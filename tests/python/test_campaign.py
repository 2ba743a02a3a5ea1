"""tools/lpv_campaign.py: perturbations, sharding, failure handling and the summary, with a fake
lpv_sim (a small script that writes metrics.json from what it was given), plus one short real run
when the built lpv_sim exists ($LPV_SIM or build/src/apps/lpv_sim).
"""

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "lpv_campaign.py"
RAMPS = ROOT / "config" / "scenarios" / "paper_ramps.yaml"
SHORT = ROOT / "config" / "scenarios" / "short_test.yaml"
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))

from lpv_tracker_tools import campaign as lc  # noqa: E402

FAKE = textwrap.dedent("""\
    #!{python}
    # Fake lpv_sim: metrics from the seed, the controller and the (perturbed) files it was given.
    import json, sys, pathlib, yaml
    a = sys.argv[1:]
    opt = {{a[i]: a[i + 1] for i in range(len(a) - 1) if a[i].startswith("--")}}
    if opt.get("--duration") == "{preflight}":  # the campaign's pre-flight run: not logged
        sys.exit(0)
    log = pathlib.Path(r"{log}")
    with open(log, "a") as f:
        f.write(opt["--controller"] + " " + opt["--seed"] + "\\n")
    seed = int(opt["--seed"])
    if seed == {fail_seed}:
        sys.stderr.write("lpv_sim: error: the fake fails on purpose\\n")
        sys.exit(1)
    sc_path = pathlib.Path(opt["--scenario"])
    sc = yaml.safe_load(sc_path.read_text())
    robot = pathlib.Path(sc["robot"])
    if not robot.is_absolute():
        robot = sc_path.parent / robot
    rb = yaml.safe_load(robot.read_text())
    k = {{"lpv": 1.0, "nonlinear": 2.0, "linear": 3.0}}[opt["--controller"]]
    m = {{"rms_e1": k * seed, "rms_e2": 0.01 * seed, "rms_e3": 0.1, "max_abs_e2": k,
         "ground_speed_rms_error": None, "pitch_rmse": 0.02, "time_outside_polytope": 0.0,
         "recovery_time": None if seed % 2 else 1.5,
         "seen_slope": sc["terrain"]["strips"][0]["sections"][1]["slope_deg"],
         "seen_mass": rb["chassis"]["mass"], "seen_gains": opt.get("--gains")}}
    out = pathlib.Path(opt["--out"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(m))
""")


@pytest.fixture
def fake(tmp_path):
    """A fake lpv_sim failing for seed 4; returns (path, invocation log)."""
    log = tmp_path / "calls.log"
    path = tmp_path / "fake_lpv_sim"
    path.write_text(
        FAKE.format(python=sys.executable, log=log, fail_seed=4, preflight=lc.PREFLIGHT_DURATION)
    )
    path.chmod(0o755)
    return path, log


def campaign(*args, env_sim=None):
    env = dict(os.environ)
    if env_sim is not None:
        env["LPV_SIM"] = str(env_sim)
    return subprocess.run(
        [sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True, env=env
    )


def test_help_documents_every_option():
    r = campaign("--help")
    assert r.returncode == 0
    for action in lc.build_parser()._actions:
        for opt in action.option_strings:
            assert opt in r.stdout, opt
        if action.option_strings and action.help is None:
            pytest.fail(f"{action.option_strings} has no help")
    for word in ("slope", "friction", "noise", "mass", "GAINFILE", "shard"):
        assert word in r.stdout


def test_slope_scale_keeps_the_chained_strips_continuous():
    sc = yaml.safe_load(RAMPS.read_text())
    rb = yaml.safe_load((RAMPS.parent / sc["robot"]).read_text())
    k = 0.5
    new, _ = lc.perturb_scenario(sc, rb, {"slope_scale": k})
    climb, plateau, descent = new["terrain"]["strips"]
    assert [s["slope_deg"] for s in climb["sections"]] == [7.5, 15.0, 7.5]
    rise = sum(s["length"] * math.tan(math.radians(s["slope_deg"])) for s in climb["sections"])
    assert plateau["start"][2] == pytest.approx(rise, abs=1e-12)  # plateau at the new climb end
    assert descent["start"][2] == pytest.approx(rise, abs=1e-12)  # descent starts on it
    assert sc["terrain"]["strips"][0]["sections"][1]["slope_deg"] == 30.0  # original untouched


def test_friction_noise_and_mass_scales():
    sc = yaml.safe_load(RAMPS.read_text())
    rb = yaml.safe_load((RAMPS.parent / sc["robot"]).read_text())
    p = {"friction_scale": 0.8, "imu_noise_scale": 2.0, "mass_scale": 1.5}
    new_sc, new_rb = lc.perturb_scenario(sc, rb, p)
    assert new_sc["terrain"]["ground_friction"] == pytest.approx(0.8)
    assert new_rb["wheels"]["friction"] == pytest.approx(0.8 * rb["wheels"]["friction"])
    assert new_sc["imu"]["accel_noise_std"] == pytest.approx(2 * sc["imu"]["accel_noise_std"])
    assert new_sc["imu"]["gyro_noise_std"] == pytest.approx(2 * sc["imu"]["gyro_noise_std"])
    assert new_rb["chassis"]["mass"] == pytest.approx(1.5 * rb["chassis"]["mass"])
    assert new_rb["wheels"]["mass"] == rb["wheels"]["mass"]


def test_perturbation_draws_are_per_seed_in_range_and_independent_of_which_are_given():
    ranges = {"slope_scale": (0.9, 1.1), "mass_scale": (1.0, 2.0)}
    a = lc.draw_perturbation(5, ranges)
    assert a == lc.draw_perturbation(5, ranges)
    assert a != lc.draw_perturbation(6, ranges)
    assert 0.9 <= a["slope_scale"] <= 1.1 and 1.0 <= a["mass_scale"] <= 2.0
    # Adding another perturbation does not change the draws of the others.
    b = lc.draw_perturbation(5, {**ranges, "friction_scale": (0.5, 1.0)})
    assert b["slope_scale"] == a["slope_scale"] and b["mass_scale"] == a["mass_scale"]


def test_a_failed_run_is_counted_and_the_others_are_summarised(tmp_path, fake):
    sim, log = fake
    out = tmp_path / "out"
    r = campaign(
        "--scenario",
        RAMPS,
        "--controllers",
        "lpv",
        "nonlinear",
        "--seeds",
        1,
        6,
        "--jobs",
        3,
        "--out",
        out,
        "--mass-scale",
        2.0,
        2.0,
        "-q",
        env_sim=sim,
    )
    assert r.returncode == 1
    assert "lpv seed 4" in r.stderr and "fails on purpose" in r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert list(s["controllers"]) == ["lpv", "nonlinear"]
    lpv = s["controllers"]["lpv"]
    assert (lpv["runs"], lpv["ok"], lpv["failed"]) == (6, 5, 1)
    assert lpv["failures"][0]["seed"] == 4
    # lpv rms_e1 = seed over the 5 ok seeds {1, 2, 3, 5, 6}.
    e1 = lpv["metrics"]["rms_e1"]
    assert e1["median"] == pytest.approx(3.0)
    assert e1["p95"] == pytest.approx(np.percentile([1, 2, 3, 5, 6], 95))
    assert e1["worst"] == pytest.approx(6.0)
    assert s["controllers"]["nonlinear"]["metrics"]["rms_e1"]["worst"] == pytest.approx(12.0)
    rec = lpv["metrics"]["recovery_time"]  # null for odd seeds
    assert (rec["n"], rec["missing"]) == (2, 3)
    # The perturbed robot copy reached lpv_sim.
    one = json.loads((out / "runs" / "lpv" / "seed_000001.json").read_text())
    assert one["metrics"]["seen_mass"] == pytest.approx(12.0)
    assert one["perturbation"] == {"mass_scale": 2.0}
    md = (out / "summary.md").read_text()
    assert "| RMS e1 [m] | lpv | 5 | 0 | 1.2 | 3 | 5.8 | 6 |" in md  # 5th pct, median, 95th, worst
    assert "lpv seed 4" in md
    assert (out / "summary.png").stat().st_size > 1000
    assert not list(out.rglob("*.tmp")), "a temporary file was left behind"


def test_shards_cover_the_range_once_and_summarise_like_one_run(tmp_path, fake):
    sim, log = fake
    whole, split = tmp_path / "whole", tmp_path / "split"
    base = ["--scenario", RAMPS, "--controllers", "lpv", "--seeds", 10, 7, "--jobs", 2, "-q"]
    campaign(*base, "--out", whole, env_sim=sim)
    for i in range(3):
        r = campaign(*base, "--out", split, "--shard", f"{i}/3", "--no-summary", env_sim=sim)
        assert r.returncode == 0, r.stderr
    assert not (split / "summary.md").exists()
    seeds = sorted(int(p.stem.split("_")[1]) for p in (split / "runs" / "lpv").glob("*.json"))
    assert seeds == list(range(10, 17))
    r = campaign(*base, "--out", split, "--summarize-only", env_sim=sim)
    assert r.returncode == 0, r.stderr
    a = json.loads((whole / "summary.json").read_text())["controllers"]
    b = json.loads((split / "summary.json").read_text())["controllers"]
    assert a == b


def test_resume_skips_finished_runs_and_gain_specs_reach_lpv_sim(tmp_path, fake):
    sim, log = fake
    out = tmp_path / "out"
    gains = ROOT / "config" / "gains" / "paper_lpv.yaml"
    args = [
        "--scenario",
        RAMPS,
        "--controllers",
        f"lpv:{gains}",
        "--seeds",
        1,
        3,
        "--out",
        out,
        "-q",
    ]
    assert campaign(*args, env_sim=sim).returncode == 0
    calls = log.read_text().splitlines()
    assert len(calls) == 3
    res = json.loads((out / "runs" / "lpv-paper_lpv" / "seed_000002.json").read_text())
    assert res["metrics"]["seen_gains"] == str(gains)
    assert campaign(*args, "--resume", env_sim=sim).returncode == 0
    assert log.read_text().splitlines() == calls  # nothing ran again


@pytest.mark.parametrize(
    "bad",
    [
        ["--seeds", "1", "0"],
        ["--shard", "3/3"],
        ["--shard", "x"],
        ["--controllers", "pid"],
        ["--mass-scale", "0", "1"],
        ["--controllers", "nonlinear:config/gains/paper.yaml"],
    ],
)
def test_bad_arguments_exit_2_with_a_message(tmp_path, bad):
    r = campaign("--scenario", RAMPS, "--out", tmp_path / "o", *bad)
    assert r.returncode == 2
    assert "error" in r.stderr


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_a_short_real_campaign(tmp_path):
    out = tmp_path / "real"
    r = campaign(
        "--scenario",
        SHORT,
        "--controllers",
        "lpv",
        "linear",
        "--seeds",
        1,
        2,
        "--jobs",
        2,
        "--duration",
        2,
        "--slope-scale",
        0.8,
        1.2,
        "--physics-dt",
        0.002,
        "--out",
        out,
        "-q",
        env_sim=LPV_SIM,
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    s = summary["controllers"]
    for c in ("lpv", "linear"):
        assert s[c]["ok"] == 2
        assert 0 < s[c]["metrics"]["rms_e2"]["worst"] < 0.1
    assert summary["meta"]["physics_dt"] == 0.002
    assert "ODE step 2 ms (--physics-dt)" in (out / "summary.md").read_text()
    run = json.loads((out / "runs" / "lpv" / "seed_000001.json").read_text())
    assert run["metrics"]["duration_s"] == pytest.approx(2.0, abs=0.011)
    assert run["metrics"]["physics_dt"] == 0.002
    assert 0.8 <= run["perturbation"]["slope_scale"] <= 1.2


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_a_real_fault_campaign_reports_the_fault_metrics(tmp_path):
    out = tmp_path / "dropout"
    scenario = ROOT / "config" / "scenarios" / "faults" / "imu_dropout.yaml"
    r = campaign(
        "--scenario",
        scenario,
        "--controllers",
        "lpv",
        "--seeds",
        1,
        1,
        "--duration",
        8,
        "--out",
        out,
        "--no-plot",
        "-q",
        env_sim=LPV_SIM,
    )
    assert r.returncode == 0, r.stderr
    m = json.loads((out / "runs" / "lpv" / "seed_000001.json").read_text())["metrics"]
    assert (m["imu_faults"], m["imu_gaps"]) == (1, 1)
    assert 0 <= m["pitch_reconvergence_time"] < 4.0
    s = json.loads((out / "summary.json").read_text())["controllers"]["lpv"]
    assert s["metrics"]["pitch_reconvergence_time"]["n"] == 1


# metrics.json in lpv_sim's format: a non-finite value is the string "nan" / "inf" / "-inf" and
# is named in "non_finite_metrics"; null is "not applicable" (recovery_time: nothing happened).
FINITE = {
    "rms_e1": 0.01,
    "rms_e2": 0.02,
    "rms_e3": 0.03,
    "max_abs_e2": 0.05,
    "ground_speed_rms_error": None,
    "pitch_rmse": 0.01,
    "time_outside_polytope": 0.0,
    "recovery_time": None,
    "non_finite_metrics": [],
}
METRICS_BY_SEED = {
    1: FINITE,
    2: {
        **FINITE,
        "rms_e2": "nan",
        "max_abs_e2": "inf",
        "non_finite_metrics": ["rms_e2", "max_abs_e2"],
    },
    3: {**FINITE, "rms_e1": "-inf", "non_finite_metrics": ["rms_e1"]},
    4: {**FINITE, "pitch_rmse": "nan"},  # a string value without the list still counts
}
FIXED_SIM = textwrap.dedent("""\
    #!{python}
    # Fake lpv_sim writing the metrics.json of its seed from a fixed table.
    import json, sys, pathlib
    a = sys.argv[1:]
    opt = {{a[i]: a[i + 1] for i in range(len(a) - 1) if a[i].startswith("--")}}
    table = json.loads(r'''{table}''')
    out = pathlib.Path(opt["--out"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(table[opt["--seed"]]))
""")


def test_non_finite_metrics_fail_the_run_naming_metric_and_run(tmp_path):
    """Without -q (the progress lines print rms_e2): no crash; seeds 2-4 fail naming the metric,
    seed 1 (null recovery_time) is ok."""
    sim = tmp_path / "fixed_lpv_sim"
    sim.write_text(FIXED_SIM.format(python=sys.executable, table=json.dumps(METRICS_BY_SEED)))
    sim.chmod(0o755)
    out = tmp_path / "out"
    r = campaign(
        "--scenario",
        RAMPS,
        "--controllers",
        "lpv",
        "--seeds",
        1,
        4,
        "--out",
        out,
        "--no-plot",
        env_sim=sim,
    )
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode == 1, r.stderr
    lines = r.stderr.splitlines()
    for seed, names in ((2, ["rms_e2", "max_abs_e2"]), (3, ["rms_e1"]), (4, ["pitch_rmse"])):
        line = next(ln for ln in lines if f"lpv seed {seed}:" in ln)
        assert all(n in line for n in names), line
    assert "lpv seed 1:" not in r.stderr
    s = json.loads((out / "summary.json").read_text())["controllers"]["lpv"]
    assert (s["runs"], s["ok"], s["failed"]) == (4, 1, 3)
    assert s["metrics"]["rms_e2"]["values"] == [0.02]


def test_summarize_only_counts_stored_non_finite_results_as_failed(tmp_path):
    """Result files that say ok around non-finite metrics (hand-written, or from before the
    check): failed, and named on stderr."""
    runs = tmp_path / "out" / "runs" / "lpv"
    runs.mkdir(parents=True)
    for seed, metrics in METRICS_BY_SEED.items():
        doc = {"controller": "lpv", "seed": seed, "status": "ok", "metrics": metrics}
        (runs / f"seed_{seed:06d}.json").write_text(json.dumps(doc))
    r = campaign(
        "--scenario",
        RAMPS,
        "--controllers",
        "lpv",
        "--seeds",
        1,
        4,
        "--out",
        tmp_path / "out",
        "--summarize-only",
        "--no-plot",
    )
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode == 1
    assert "lpv seed 2: non-finite metrics: rms_e2 = 'nan', max_abs_e2 = 'inf'" in r.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())["controllers"]["lpv"]
    assert (s["ok"], s["failed"]) == (1, 3)


# Fake lpv_sim with --batch-seeds: batch.json from the seeds; seed 4 fails inside the batch, and a
# batch holding seed {crash_seed} dies without batch.json (as on a segfault), so that the
# campaign runs its seeds one by one again (seed by seed, --seed, metrics.json).
FAKE_BATCH = textwrap.dedent("""\
    #!{python}
    import json, os, sys, pathlib
    a = sys.argv[1:]
    if "--help" in a:
        print("  --no-trace  ...\\n  --batch-seeds  ...")
        sys.exit(0)
    out = pathlib.Path(a[a.index("--out") + 1])
    log = pathlib.Path(r"{log}")
    def metrics(seed):
        return {{"rms_e1": float(seed), "rms_e2": 0.01 * seed, "rms_e3": 0.1, "max_abs_e2": 1.0,
                 "ground_speed_rms_error": None, "pitch_rmse": 0.02,
                 "time_outside_polytope": 0.0, "recovery_time": 1.5, "seed": seed}}
    out.mkdir(parents=True, exist_ok=True)
    if "--batch-seeds" in a:
        seeds = [int(x) for x in a[a.index("--batch-seeds") + 1:] if x.isdigit()]
        with open(log, "a") as f:
            f.write("batch " + " ".join(map(str, seeds)) + "\\n")
        if {crash_seed} in seeds:
            os.kill(os.getpid(), 11)
        runs = [{{"seed": s, "status": "failed", "error": "diverged on purpose"}} if s == 4
                else {{"seed": s, "status": "ok", "metrics": metrics(s)}} for s in seeds]
        (out / "batch.json").write_text(json.dumps({{"runs": runs}}))
        sys.exit(1 if 4 in seeds else 0)
    if "--duration" in a and a[a.index("--duration") + 1] == "{preflight}":  # pre-flight
        sys.exit(0)
    seed = int(a[a.index("--seed") + 1])
    with open(log, "a") as f:
        f.write(f"single {{seed}}\\n")
    (out / "metrics.json").write_text(json.dumps(metrics(seed)))
""")


def test_seed_only_runs_go_in_batches_and_a_crashed_batch_runs_seed_by_seed(tmp_path):
    log = tmp_path / "calls.log"
    sim = tmp_path / "fake_batch_lpv_sim"
    sim.write_text(
        FAKE_BATCH.format(
            python=sys.executable, log=log, crash_seed=13, preflight=lc.PREFLIGHT_DURATION
        )
    )
    sim.chmod(0o755)
    out = tmp_path / "out"
    args = ["--scenario", RAMPS, "--controllers", "lpv", "--seeds", 1, 16, "--jobs", 1]
    r = campaign(*args, "--out", out, "-q", "--no-plot", env_sim=sim)
    assert r.returncode == 1  # seed 4 failed
    assert "lpv seed 4: diverged on purpose" in r.stderr
    calls = log.read_text().splitlines()
    # 16 seeds, one worker: batches of ceil(16 / 4) = 4; the one with seed 13 crashed and ran
    # again seed by seed.
    assert calls == [
        "batch 1 2 3 4",
        "batch 5 6 7 8",
        "batch 9 10 11 12",
        "batch 13 14 15 16",
        "single 13",
        "single 14",
        "single 15",
        "single 16",
    ]
    s = json.loads((out / "summary.json").read_text())["controllers"]["lpv"]
    assert (s["runs"], s["ok"], s["failed"]) == (16, 15, 1)
    one = json.loads((out / "runs" / "lpv" / "seed_000002.json").read_text())
    assert one["status"] == "ok" and one["metrics"]["seed"] == 2
    assert "--batch-seeds" in one["command"]
    again = json.loads((out / "runs" / "lpv" / "seed_000014.json").read_text())
    assert again["status"] == "ok" and "--batch-seeds" not in again["command"]
    # --no-batch: every seed its own process.
    log.unlink()
    r = campaign(*args, "--out", tmp_path / "single", "-q", "--no-plot", "--no-batch", env_sim=sim)
    assert log.read_text().splitlines() == [f"single {k}" for k in range(1, 17)]


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_a_real_batched_campaign_equals_one_process_per_run(tmp_path):
    base = ["--scenario", SHORT, "--controllers", "lpv", "linear", "--seeds", 1, 3]
    base += ["--duration", 2, "--physics-dt", 0.002, "--jobs", 2, "--no-plot", "-q"]
    r = campaign(*base, "--out", tmp_path / "batched", env_sim=LPV_SIM)
    assert r.returncode == 0, r.stderr
    r = campaign(*base, "--out", tmp_path / "single", "--no-batch", env_sim=LPV_SIM)
    assert r.returncode == 0, r.stderr
    for c in ("lpv", "linear"):
        for seed in (1, 2, 3):
            name = Path("runs") / c / f"seed_{seed:06d}.json"
            a = json.loads((tmp_path / "batched" / name).read_text())
            b = json.loads((tmp_path / "single" / name).read_text())
            assert "--batch-seeds" in a["command"] and "--batch-seeds" not in b["command"]
            assert a["metrics"]["physics_dt"] == b["metrics"]["physics_dt"] == 0.002
            for m in (a["metrics"], b["metrics"]):
                for key in ("wall_time_s", "real_time_factor"):
                    m.pop(key)
            assert a["metrics"] == b["metrics"]


def test_a_failed_runs_error_is_the_line_that_says_what_is_wrong():
    # CLI11: the reason, then a hint that says nothing; lpv_sim: warnings, then its error.
    cli11 = "--estimator: foo not in {kf,accel,gyro,truth,inclination}\n"
    cli11 += "Run with --help for more information.\n"
    assert lc.stderr_error(cli11) == "--estimator: foo not in {kf,accel,gyro,truth,inclination}"
    own = "lpv_sim: warning: outside the polytope\nlpv_sim: error: s.yaml: bad key\nstopped\n"
    assert lc.stderr_error(own) == "lpv_sim: error: s.yaml: bad key"
    assert lc.stderr_error("") == "(no stderr)"


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_a_bad_sim_arg_is_refused_before_any_run_with_cli11s_reason(tmp_path):
    """The pre-flight run: exit 2 with lpv_sim's reason (not CLI11's hint), nothing written."""
    out = tmp_path / "o"
    r = campaign(
        "--scenario",
        SHORT,
        "--controllers",
        "lpv",
        "--seeds",
        1,
        3,
        "--out",
        out,
        "-q",
        "--sim-arg=--estimator",
        "--sim-arg=foo",
        env_sim=LPV_SIM,
    )
    assert r.returncode == 2, r.stderr
    assert "lpv: lpv_sim refuses the run: --estimator: foo not in" in r.stderr, r.stderr
    assert "Run with --help" not in r.stderr
    assert not out.exists()


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
@pytest.mark.parametrize("perturb", [[], ["--slope-scale", "0.9", "1.1"], ["--physics"]])
def test_a_file_lpv_sim_refuses_is_one_error_naming_it_before_any_run(tmp_path, perturb):
    """A misspelt key (or a gain file's mistake) is exit 2 naming the user's file, key and line,
    whatever the perturbation (the runs would read perturbed copies), and nothing is written."""
    bad = tmp_path / "badkey.yaml"
    bad.write_text(
        SHORT.read_text()
        .replace("duration:", "duraton:", 1)
        .replace("../robots/", str(ROOT / "config" / "robots") + "/")
    )
    out = tmp_path / "o"
    r = campaign(
        "--scenario", bad, "--controllers", "lpv", "--seeds", 1, 4, "--out", out, "-q",
        *perturb, env_sim=LPV_SIM,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert f"{bad}: duraton: unknown key" in r.stderr, r.stderr
    assert not out.exists()
    gains = tmp_path / "gains.yaml"
    gains.write_text("K0: [[1, 2, 3]]\n")
    r = campaign(
        "--scenario", SHORT, "--controllers", f"lpv:{gains}", "--seeds", 1, 2, "--out", out,
        "-q", env_sim=LPV_SIM,
    )  # fmt: skip
    assert r.returncode == 2 and str(gains) in r.stderr, r.stderr
    assert not out.exists()
