"""The physics campaign (tools/lpv_campaign.py --physics, physics_draws.py): the draws stay in
their documented ranges and are reproducible by seed, they reach the plant's files while the
controller side keeps the nominal robot (lpv_sim --model-wheel-radius / --model-track /
--kalman-r), the paired differences of the summary, and the same task list on a Dask local
cluster (2 workers) giving the same results as the thread pool."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from lpv_tracker_tools import campaign as lc
from lpv_tracker_tools import campaign_stats, physics_draws

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "lpv_campaign.py"
RAMPS = ROOT / "config" / "scenarios" / "paper_ramps.yaml"
SHORT = ROOT / "config" / "scenarios" / "short_test.yaml"
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))


def test_draws_stay_in_their_ranges_cover_them_and_repeat_by_seed():
    draws = [physics_draws.draw_physics(s) for s in range(1, 301)]
    for name, (lo, hi, _, _) in physics_draws.PHYSICS_RANGES.items():
        v = np.array([d[name] for d in draws])
        assert np.all((v >= lo) & (v <= hi)), name
        # 300 uniform draws: the extremes within 3 % of the range of its ends (p > 0.99)
        assert v.min() < lo + 0.03 * (hi - lo) and v.max() > hi - 0.03 * (hi - lo), name
    assert physics_draws.draw_physics(7) == physics_draws.draw_physics(7)
    assert physics_draws.draw_physics(7) != physics_draws.draw_physics(8)
    # the factors are independent of each other (no shared stream between names)
    m = np.array([d["mass_scale"] for d in draws])
    t = np.array([d["torque_scale"] for d in draws])
    assert abs(np.corrcoef(m, t)[0, 1]) < 0.2


def _ramps():
    sc = yaml.safe_load(RAMPS.read_text())
    rb = yaml.safe_load((RAMPS.parent / sc["robot"]).read_text())
    return sc, rb


def test_apply_physics_known_answers_and_the_nominal_files_untouched():
    sc, rb = _ramps()
    sc0, rb0 = json.dumps(sc), json.dumps(rb)
    d = physics_draws.draw_physics(3)
    psc, prb = physics_draws.apply_physics(sc, rb, d)
    assert json.dumps(sc) == sc0 and json.dumps(rb) == rb0
    assert prb["chassis"]["mass"] == pytest.approx(6.0 * d["mass_scale"])
    assert prb["chassis"]["com"][0] == pytest.approx(0.0623 + d["com_dx"])
    assert prb["chassis"]["com"][2] == pytest.approx(0.0603 + d["com_dz"])
    assert prb["wheels"]["radius"] == pytest.approx(0.075 * d["wheel_radius_scale"])
    assert prb["wheels"]["track"] == pytest.approx(0.34 * d["track_scale"])
    assert prb["wheels"]["max_torque"] == pytest.approx(3.0 * d["torque_scale"])
    assert prb["wheels"]["friction"] == pytest.approx(1.0 * d["friction_scale"])
    assert psc["imu"]["mounting_deg"] == pytest.approx(
        [d["mount_roll_deg"], d["mount_pitch_deg"], d["mount_yaw_deg"]]
    )
    assert psc["imu"]["gyro_bias"][1] == pytest.approx(0.015 + d["gyro_bias_y"])
    assert psc["imu"]["accel_bias"] == pytest.approx(
        [d["accel_bias_x"], d["accel_bias_y"], d["accel_bias_z"]]
    )
    assert psc["imu"]["accel_noise_std"] == pytest.approx(0.15 * d["imu_noise_scale"])
    assert psc["initial_offset"] == pytest.approx(
        {"x": d["offset_x"], "y": d["offset_y"], "psi_deg": d["offset_psi_deg"]}
    )
    climb = psc["terrain"]["strips"][0]["sections"][1]["slope_deg"]
    assert climb == pytest.approx(30.0 * d["slope_scale"])


def test_the_controller_side_keeps_the_nominal_model():
    sc, rb = _ramps()
    args = physics_draws.nominal_controller_args(sc, rb)
    opt = dict(zip(args[::2], args[1::2]))
    assert float(opt["--model-wheel-radius"]) == 0.075
    assert float(opt["--model-track"]) == 0.34
    # lpv_sim's R from the nominal accelerometer noise (metrics.json of paper_ramps: 2.338e-4)
    assert float(opt["--kalman-r"]) == pytest.approx(2.338e-4, rel=1e-3)


FAKE = textwrap.dedent("""\
    #!{python}
    # Fake lpv_sim: metrics from the options and the robot file it was given.
    import json, sys, pathlib, yaml
    a = sys.argv[1:]
    if a == ["--help"]:
        print("--scenario --out --model-wheel-radius")
        sys.exit(0)
    opt = {{a[i]: a[i + 1] for i in range(len(a) - 1) if a[i].startswith("--")}}
    if opt.get("--duration") == "0.01":  # the campaign's pre-flight run on the user's files
        sys.exit(0)
    sc_path = pathlib.Path(opt["--scenario"])
    sc = yaml.safe_load(sc_path.read_text())
    rb = yaml.safe_load(pathlib.Path(sc["robot"]).read_text())
    seed = int(opt["--seed"])
    k = {{"lpv": 1.0, "nonlinear": 2.0, "linear": 3.0}}[opt["--controller"]]
    m = {{"rms_e1": 0.001 * seed * k, "rms_e2": 0.002 * seed + 0.001 * k, "rms_e3": 0.1,
         "max_abs_e2": 0.05, "model_wheel_radius": float(opt["--model-wheel-radius"]),
         "kalman_r": float(opt["--kalman-r"]), "plant_wheel_radius": rb["wheels"]["radius"]}}
    out = pathlib.Path(opt["--out"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(m))
""")


def _campaign(*args):
    return subprocess.run(
        [sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True
    )


def test_a_physics_campaign_perturbs_the_plant_and_reports_paired_differences(tmp_path):
    fake = tmp_path / "fake_lpv_sim"
    fake.write_text(FAKE.format(python=sys.executable))
    fake.chmod(0o755)
    out = tmp_path / "out"
    r = _campaign(
        "--scenario",
        RAMPS,
        "--physics",
        "--seeds",
        1,
        6,
        "--jobs",
        2,
        "--controllers",
        "lpv",
        "linear",
        "--lpv-sim",
        fake,
        "--out",
        out,
        "--no-plot",
        "-q",
    )
    assert r.returncode == 0, r.stderr
    run = json.loads((out / "runs" / "lpv" / "seed_000002.json").read_text())
    d = physics_draws.draw_physics(2)
    assert run["perturbation"] == pytest.approx(d)
    assert run["metrics"]["model_wheel_radius"] == 0.075
    assert run["metrics"]["plant_wheel_radius"] == pytest.approx(0.075 * d["wheel_radius_scale"])
    assert run["metrics"]["kalman_r"] == pytest.approx(2.338e-4, rel=1e-3)
    summary = json.loads((out / "summary.json").read_text())
    # lpv - linear: rms_e1 differs by -0.002 * seed (median over seeds 1..6: -0.007), rms_e2
    # by exactly -0.002 on every pair
    e1 = summary["differences"]["linear"]["rms_e1"]
    assert e1["n"] == 6 and e1["median_difference"] == pytest.approx(-0.007)
    assert e1["ci_low"] <= -0.007 <= e1["ci_high"] < 0
    e2 = summary["differences"]["linear"]["rms_e2"]
    for k in ("median_difference", "ci_low", "ci_high"):
        assert e2[k] == pytest.approx(-0.002), k
    c = summary["controllers"]["lpv"]
    assert (
        c["failure_rate"] == 0.0
        and c["metrics"]["rms_e1"]["p5"] <= c["metrics"]["rms_e1"]["median"]
    )
    assert "Paired differences lpv - other" in (out / "summary.md").read_text()


def test_physics_refuses_the_factor_options(tmp_path):
    r = _campaign("--scenario", RAMPS, "--physics", "--mass-scale", 1, 2, "--out", tmp_path)
    assert r.returncode == 2 and "--physics" in r.stderr


def test_lost_runs_count_in_the_failure_rate():
    ok = {"status": "ok", "controller": "lpv"}
    rs = [
        {**ok, "seed": 1, "metrics": {"max_abs_e2": 0.1}},
        {**ok, "seed": 2, "metrics": {"max_abs_e2": campaign_stats.LOST_E2 * 2}},
        {"status": "failed", "controller": "lpv", "seed": 3, "error": "x"},
        {**ok, "seed": 4, "metrics": {"max_abs_e2": 0.2}},
    ]
    e = campaign_stats.summarise(rs)["lpv"]
    assert (e["ok"], e["failed"], e["lost"]) == (3, 1, 1)
    assert e["failure_rate"] == pytest.approx(0.5)


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_model_wheel_radius_defaults_to_the_plants_and_changes_the_run(tmp_path):
    """The plant's wheels 3 % larger: the nominal model (0.075 m) drives them 3 % too fast."""
    sc = yaml.safe_load(SHORT.read_text())
    rb = yaml.safe_load((SHORT.parent / sc["robot"]).read_text())
    rb["wheels"]["radius"] = 0.075 * 1.03
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(rb))
    sc["robot"] = str(tmp_path / "robot.yaml")
    (tmp_path / "short.yaml").write_text(yaml.safe_dump(sc))
    metrics = {}
    for name, extra in (
        ("plant", []),
        ("same", ["--model-wheel-radius", repr(0.075 * 1.03)]),
        ("nominal", ["--model-wheel-radius", "0.075"]),
    ):
        r = subprocess.run(
            [
                str(LPV_SIM),
                "--scenario",
                str(tmp_path / "short.yaml"),
                "--out",
                str(tmp_path / name),
                "--duration",
                "4",
                "-q",
                *extra,
            ],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stderr
        metrics[name] = json.loads((tmp_path / name / "metrics.json").read_text())
    assert metrics["same"]["rms_e1"] == metrics["plant"]["rms_e1"]
    assert metrics["nominal"]["rms_e1"] != metrics["plant"]["rms_e1"]
    assert np.isfinite(metrics["nominal"]["rms_e1"])


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_dask_local_cluster_runs_the_same_task_list_with_the_same_results(tmp_path):
    common = [
        "--scenario",
        SHORT,
        "--physics",
        "--seeds",
        1,
        2,
        "--jobs",
        2,
        "--controllers",
        "lpv",
        "linear",
        "--duration",
        1.5,
        "--lpv-sim",
        LPV_SIM,
        "--no-plot",
        "-q",
    ]
    r_threads = _campaign(*common, "--out", tmp_path / "threads")
    r_dask = _campaign(*common, "--dask", "--out", tmp_path / "dask")
    assert r_threads.returncode == 0, r_threads.stderr
    assert r_dask.returncode == 0, r_dask.stderr
    for label in ("lpv", "linear"):
        for seed in (1, 2):
            f = f"runs/{label}/seed_{seed:06d}.json"
            a = json.loads((tmp_path / "threads" / f).read_text())
            b = json.loads((tmp_path / "dask" / f).read_text())
            assert a["status"] == b["status"] == "ok"
            assert a["perturbation"] == b["perturbation"]
            for m in ("rms_e1", "rms_e2", "rms_e3", "max_abs_e2"):
                assert a["metrics"][m] == b["metrics"][m], (label, seed, m)


def test_dask_and_physics_options_are_parsed():
    p = lc.build_parser()
    a = p.parse_args(
        ["--scenario", "x.yaml", "--out", "o", "--physics", "--scheduler", "tcp://127.0.0.1:8786"]
    )
    assert a.physics and a.scheduler == "tcp://127.0.0.1:8786"


def test_report_section_from_a_campaign_summary(tmp_path):
    from lpv_tracker_tools.report_physics import section

    assert section(tmp_path / "none", tmp_path / "none")[-1].startswith("Not run")
    m = {"n": 3, "missing": 0, "p5": 0.001, "median": 0.002, "p95": 0.004, "worst": 0.005}
    entry = {
        "runs": 3,
        "failed": 1,
        "lost": 0,
        "failure_rate": 1 / 3,
        "metrics": {k: m for k in campaign_stats.METRICS},
    }
    d = {
        "n": 2,
        "median_difference": -0.001,
        "ci_low": -0.002,
        "ci_high": -0.0005,
        "ci_level": 0.95,
        "relative_median_difference": -0.25,
    }
    summary = {
        "meta": {"scenario": "paper_ramps", "seeds": "1..3"},
        "controllers": {"lpv": entry, "linear": entry},
        "differences": {"linear": {"rms_e2": d}},
    }
    (tmp_path / "physics").mkdir()
    (tmp_path / "physics" / "summary.json").write_text(json.dumps(summary))
    (tmp_path / "floor").mkdir()
    floor = {"differences": {"linear": {"rms_e2": {**d, "median_difference": -1e-6}}}}
    (tmp_path / "floor" / "summary.json").write_text(json.dumps(floor))
    text = "\n".join(section(tmp_path / "physics", tmp_path / "floor"))
    assert "| lpv | 3 | 1 | 0 | 33.3% |" in text
    assert "0.001 / 0.002 / 0.004" in text
    assert "| RMS e2 [m] | linear | -0.001 [-0.002, -5.000e-04] | -25.0% | -1.000e-06" in text


def test_reproduce_physics_command_is_the_campaign_with_physics():
    from types import SimpleNamespace

    from lpv_tracker_tools.physics_stage import physics_command

    args = SimpleNamespace(
        gains_lpv=None,
        gains_linear=None,
        campaign_scenario=RAMPS,
        campaign_seeds=100,
        physics_seeds=7,
        jobs=2,
        timeout=60.0,
        campaign_physics_dt=0.002,
    )
    cmd = physics_command(args, Path("/x/lpv_sim"), Path("/o/physics"))
    assert cmd[-1] == "--physics"
    assert cmd[cmd.index("--physics-dt") + 1] == "0.002"
    i = cmd.index("--seeds")
    assert cmd[i + 1 : i + 3] == ["1", "7"]
    assert cmd[cmd.index("--out") + 1] == "/o/physics"
