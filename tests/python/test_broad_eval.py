"""lpv-broad-eval and lpv_estimate on the shipped BROAD excerpt (tests/data/broad/, CC-BY-4.0),
the BROAD inclination metric against known answers, and the conversion's frame convention.

The tests that run lpv_estimate need the built binary: build/src/apps/lpv_estimate, or the path
in $LPV_ESTIMATE (else beside $LPV_SIM); they are skipped otherwise.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from lpv_tracker_tools import broad_eval, broad_trials, inclination_references
from lpv_tracker_tools.inclination_metric import (
    earth_error_quaternion,
    inclination_error,
    inclination_rmse_deg,
    quat_from_vertical,
    quat_multiply,
    reference_tilt_deg,
    vertical_from_roll_pitch,
)

ROOT = Path(__file__).resolve().parents[2]
EXCERPT_DIR = ROOT / "tests" / "data" / "broad"
EXCERPT = EXCERPT_DIR / "07_undisturbed_fast_rotation_B.csv"
G = 9.81
APP = broad_eval.default_lpv_estimate()
needs_app = pytest.mark.skipif(not APP.exists(), reason=f"{APP} not built")


def axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


def rotate_to_sensor(q, v):
    """v (earth) in the sensor frame of the sensor-to-earth quaternion q: q^-1 v q."""
    qv = np.concatenate([[0.0], v])
    qc = q * np.array([1, -1, -1, -1])
    return quat_multiply(quat_multiply(qc, qv), q)[1:]


def vertical_of(quats):
    """Earth +z in the sensor frame, from the rotation matrix (independent of the metric)."""
    w, x, y, z = np.asarray(quats).T
    return np.column_stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])


# --- the metric ---------------------------------------------------------------------------


def test_inclination_error_is_the_known_tilt_whatever_the_heading():
    rng = np.random.default_rng(7)
    n = 500
    q_ref = rng.normal(size=(n, 4))
    q_ref /= np.linalg.norm(q_ref, axis=1, keepdims=True)
    tilt = rng.uniform(0.0, 0.5, n)  # [rad]: the error we put in, about a horizontal earth axis
    heading = rng.uniform(-np.pi, np.pi, n)
    az = rng.uniform(-np.pi, np.pi, n)
    q_tilt = np.array([axis_angle([np.cos(a), np.sin(a), 0.0], t) for a, t in zip(az, tilt)])
    q_head = np.array([axis_angle([0, 0, 1], h) for h in heading])
    q_est = quat_multiply(q_head, quat_multiply(q_tilt, q_ref))  # errors in the earth frame
    err = inclination_error(earth_error_quaternion(q_est, q_ref))
    np.testing.assert_allclose(err, tilt, atol=1e-9)
    movement = np.arange(n) % 3 != 0
    expected = np.rad2deg(np.sqrt(np.mean(tilt[movement] ** 2)))
    assert inclination_rmse_deg(q_est, q_ref, movement) == pytest.approx(expected, rel=1e-9)
    # a pure heading error is no inclination error
    q_head_only = quat_multiply(q_head, q_ref)
    assert inclination_rmse_deg(q_head_only, q_ref, movement) == pytest.approx(0.0, abs=1e-6)


def test_rmse_leaves_out_lost_reference_samples():
    q = np.tile([1.0, 0, 0, 0], (4, 1))
    q_est = np.array([axis_angle([1, 0, 0], a) for a in (0.1, 0.2, 0.3, 0.4)])
    q_ref = q.copy()
    q_ref[1] = np.nan
    got = inclination_rmse_deg(q_est, q_ref, np.ones(4, bool))
    assert got == pytest.approx(np.rad2deg(np.sqrt(np.mean([0.01, 0.09, 0.16]))))


def test_rmse_counts_a_failed_estimate_instead_of_leaving_it_out():
    q_ref = np.tile([1.0, 0, 0, 0], (3, 1))
    q_est = np.array([axis_angle([1, 0, 0], a) for a in (0.1, 0.2, 0.3)])
    q_est[2] = np.nan
    assert np.isnan(inclination_rmse_deg(q_est, q_ref, np.ones(3, bool)))


def test_quat_from_vertical_upside_down_is_half_a_turn():
    q = quat_from_vertical(np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -2.0]]))
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(reference_tilt_deg(q), 180.0)
    np.testing.assert_allclose(vertical_of(q), [[0, 0, -1.0]] * 2, atol=1e-12)


def test_quat_from_vertical_and_roll_pitch_conventions():
    roll, pitch = np.array([0.3, -1.0, 0.0]), np.array([-0.2, 0.5, 1.2])
    g = vertical_from_roll_pitch(roll, pitch)
    # paper sign: nose up (pitch > 0) reads a_x = +g sin(theta); left side up: a_y > 0
    np.testing.assert_allclose(g[:, 0], np.sin(pitch))
    np.testing.assert_allclose(np.arctan2(g[:, 1], g[:, 2]), roll)
    q = quat_from_vertical(g)
    np.testing.assert_allclose(vertical_of(q), g, atol=1e-12)
    assert reference_tilt_deg(q) == pytest.approx(np.rad2deg(np.arccos(g[:, 2])))


# --- the conversion ------------------------------------------------------------------------


def test_conversion_gravity_along_plus_z_at_rest_is_our_specific_force():
    # A BROAD sensor at rest reads the specific force R^T (0, 0, +g): level, (0, 0, +g).
    acc, gyr = broad_trials.to_imu_frame([[0.0, 0.0, G]], [[0.0, 0.0, 0.0]])
    np.testing.assert_allclose(acc[0], [0.0, 0.0, G])  # docs/design.md: (0, 0, +g) level
    # nose up by theta (a turn of -theta about the sensor's y axis): a_x = +g sin(theta)
    theta = 0.4
    q = axis_angle([0, 1, 0], -theta)
    reading = G * rotate_to_sensor(q, np.array([0.0, 0.0, 1.0]))
    acc, _ = broad_trials.to_imu_frame([reading], [[0.0, 0.0, 0.0]])
    np.testing.assert_allclose(acc[0], [G * np.sin(theta), 0.0, G * np.cos(theta)], atol=1e-12)


def test_excerpt_frames_agree_at_rest_and_a_sign_error_would_show():
    trial = broad_trials.load_trial(EXCERPT)
    assert trial.rate == pytest.approx(285.714, rel=1e-3)
    assert len(trial.acc) == 2857 and 1000 < trial.movement.sum() < 2000
    assert broad_trials.rest_vertical_mismatch_deg(trial) < 1.0  # measured 0.39 deg
    flipped = broad_trials.Trial(
        trial.name, trial.rate, -trial.acc, trial.gyr, trial.quat, trial.movement
    )
    assert broad_trials.rest_vertical_mismatch_deg(flipped) > 170.0


def test_complementary_filter_limits():
    trial = broad_trials.load_trial(EXCERPT)
    # tau -> 0: the accelerometer alone
    # (where |a| >= 1 m/s^2: a smaller sample is not used, as in our estimators)
    q = inclination_references.complementary(trial.gyr, trial.acc, trial.dt, 1e-12)
    norm = np.linalg.norm(trial.acc, axis=1, keepdims=True)
    used = norm[:, 0] >= 1.0
    assert 0 < np.sum(~used) < 10  # the excerpt has such samples
    np.testing.assert_allclose(vertical_of(q)[used], (trial.acc / norm)[used], atol=1e-6)
    # no accelerometer correction (huge tau): the vertical turns with the gyro, d g/dt = -w x g
    n, dt, w = 1000, 0.005, np.array([0.5, 0.0, 0.0])  # 0.5 rad/s roll for 5 s
    acc = np.tile([0.0, 0.0, G], (n, 1))
    g = inclination_references.complementary_vertical(np.tile(w, (n, 1)), acc, dt, 1e12)
    roll = np.arctan2(g[:, 1], g[:, 2])
    np.testing.assert_allclose(roll, 0.5 * dt * np.arange(1, n + 1), atol=1e-6)


# --- the app and the tool --------------------------------------------------------------------


def write_imu_csv(path, t, acc, gyr):
    with open(path, "w") as f:
        f.write("t,ax,ay,az,gx,gy,gz\n")
        np.savetxt(f, np.column_stack([t, acc, gyr]), fmt="%.12g", delimiter=",")


def run_app(*args):
    return subprocess.run([str(APP), *map(str, args)], capture_output=True, text=True)


@needs_app
@pytest.mark.parametrize("estimator", ["kf", "accel", "gyro", "inclination"])
def test_lpv_estimate_roll_and_pitch_at_rest(tmp_path, estimator):
    roll, pitch, n = 0.3, -0.2, 300
    g = G * vertical_from_roll_pitch(roll, pitch)
    write_imu_csv(tmp_path / "imu.csv", np.arange(n) * 0.01, np.tile(g, (n, 1)), np.zeros((n, 3)))
    r = run_app("--imu", tmp_path / "imu.csv", "--estimator", estimator, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    est = np.loadtxt(tmp_path / "o" / "estimate.csv", delimiter=",", skiprows=1, usecols=(1, 2))
    np.testing.assert_allclose(est[-1], [roll, pitch], atol=1e-9)
    summary = json.loads((tmp_path / "o" / "estimate.json").read_text())
    assert summary["estimator"] == estimator and summary["samples"] == n


@needs_app
def test_lpv_estimate_gyro_follows_a_roll_rate(tmp_path):
    # level start, then 0.2 rad/s about x: the y-axis instance sees it as its pitch rate
    n, dt, rate = 500, 0.01, 0.2
    t = np.arange(n) * dt
    gyr = np.tile([rate, 0.0, 0.0], (n, 1))
    acc = np.tile([0.0, 0.0, G], (n, 1))
    write_imu_csv(tmp_path / "imu.csv", t, acc, gyr)
    r = run_app("--imu", tmp_path / "imu.csv", "--estimator", "gyro", "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    est = np.loadtxt(tmp_path / "o" / "estimate.csv", delimiter=",", skiprows=1, usecols=(1, 2))
    np.testing.assert_allclose(est[:, 0], rate * t, atol=1e-9)  # roll
    np.testing.assert_allclose(est[:, 1], 0.0, atol=1e-12)  # pitch


@needs_app
def test_lpv_estimate_inclination_turns_over(tmp_path):
    # a whole turn and a half about x at 1 rad/s (upside down at t = pi): one instance of the
    # roll/pitch filter follows it; the pitch-only pair cannot (z down)
    n, dt, rate = 1000, 0.01, 1.0
    t = np.arange(n) * dt
    roll = rate * t
    acc = G * np.column_stack([np.zeros(n), np.sin(roll), np.cos(roll)])
    gyr = np.tile([rate, 0.0, 0.0], (n, 1))
    write_imu_csv(tmp_path / "imu.csv", t, acc, gyr)
    r = run_app(
        "--imu", tmp_path / "imu.csv", "--estimator", "inclination", "--out", tmp_path / "o"
    )
    assert r.returncode == 0, r.stderr
    est = np.loadtxt(tmp_path / "o" / "estimate.csv", delimiter=",", skiprows=1, usecols=(1, 2))
    err = np.angle(np.exp(1j * (est[:, 0] - roll)))  # wrapped to (-pi, pi]
    assert np.max(np.abs(err)) < np.deg2rad(0.01)
    assert np.max(np.abs(est[:, 1])) < np.deg2rad(0.01)
    summary = json.loads((tmp_path / "o" / "estimate.json").read_text())
    assert summary["status_counts"]["x:ok"] == n - 1


@needs_app
def test_lpv_estimate_errors_name_the_file_and_row(tmp_path):
    bad = tmp_path / "imu.csv"
    bad.write_text(
        "t,ax,ay,az,gx,gy,gz\n0,0,0,9.81,0,0,0\n0.01,0,zz,9.81,0,0,0\n0.02,0,0,9.81,0,0,0\n"
    )
    r = run_app("--imu", bad, "--estimator", "kf", "--out", tmp_path / "o")
    assert r.returncode == 1
    assert f"{bad}: line 3 (sample 2): ay: not a number" in r.stderr
    assert not (tmp_path / "o").exists()
    r = run_app("--imu", bad, "--estimator", "truth", "--out", tmp_path / "o")
    assert r.returncode == 1 and "--estimator: truth needs" in r.stderr


def app_accel_rule(acc):
    """lpv_estimate's accel estimator pair, recomputed: sin(pitch) = a_x / |a|, the y axis's
    tilt from a_y / |a|, z taken up, a sample with |a| < 1 m/s^2 holding the previous one."""
    out, last = np.empty_like(acc), None
    for i, a in enumerate(acc):
        n = np.linalg.norm(a)
        if n >= 1.0 or last is None:
            gx, gy = a[0] / n, a[1] / n
            last = np.array([gx, gy, np.sqrt(max(0.0, 1 - gx * gx - gy * gy))])
        out[i] = last
    return out


@needs_app
def test_broad_eval_on_the_excerpt(tmp_path):
    out = tmp_path / "eval"
    code = broad_eval.main([str(EXCERPT_DIR), "--out", str(out), "--lpv-estimate", str(APP)])
    assert code == 0
    results = json.loads((out / "results.json").read_text())
    (trial,) = results["trials"]
    assert trial["name"] == EXCERPT.stem and trial["class"] == "undisturbed fast rotation"
    rmse = trial["rmse_deg"]
    assert set(rmse) == {
        "kf",
        "accel",
        "gyro",
        "inclination",
        "accel_alone",
        "complementary",
        "vqf_6d",
    }
    # accelerometer alone, recomputed independently: the angle between a / |a| and the
    # reference's vertical, from dot products
    t = broad_trials.load_trial(EXCERPT)
    up = t.acc / np.linalg.norm(t.acc, axis=1, keepdims=True)
    ref = vertical_of(t.quat)
    ang = np.arccos(np.clip(np.sum(up * ref, axis=1), -1, 1))[t.movement]
    assert rmse["accel_alone"] == pytest.approx(np.rad2deg(np.sqrt(np.mean(ang**2))), rel=1e-6)
    ang = np.arccos(np.clip(np.sum(app_accel_rule(t.acc) * ref, axis=1), -1, 1))[t.movement]
    assert rmse["accel"] == pytest.approx(np.rad2deg(np.sqrt(np.mean(ang**2))), rel=1e-5)
    # the filters that use the gyro beat the accelerometer on this fast rotation
    assert rmse["vqf_6d"] < rmse["complementary"] < rmse["accel_alone"]
    # our roll/pitch filter (no odometry) through the upside-down part of the rotation: 1.47 deg
    # here, VQF 1.60, the complementary filter 2.36
    assert rmse["inclination"] < rmse["complementary"]
    assert rmse["inclination"] < 0.1 * rmse["kf"]
    table = (out / "table.md").read_text()
    assert "| undisturbed fast rotation | 1 |" in table
    assert (out / "trials" / EXCERPT.stem / "kf" / "estimate.csv").is_file()


def test_broad_eval_refuses_a_malformed_excerpt(tmp_path, capsys):
    lines = EXCERPT.read_text().splitlines()[:10]
    lines[5] = lines[5].replace(",", ",x", 1)
    (tmp_path / "01_bad_A.csv").write_text("\n".join(lines) + "\n")
    code = broad_eval.main([str(tmp_path), "--out", str(tmp_path / "o"), "--no-vqf"])
    assert code == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / '01_bad_A.csv'}: line 6: column ax: not a number" in err


def test_broad_eval_refuses_a_directory_without_trials(tmp_path, capsys):
    assert broad_eval.main([str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "holds no data_mat/*.mat and no *.csv trial" in capsys.readouterr().err


def test_excerpt_is_small():
    assert os.path.getsize(EXCERPT) < 300_000


@pytest.mark.parametrize(
    "bad, named",
    [
        (["--estimators", "kf,foo"], "--estimators: 'foo': not one of kf,accel,gyro,inclination"),
        (["--estimators", "truth"], "--estimators: 'truth'"),
        (["--estimators", ","], "--estimators: no estimator given"),
        (["--estimators", "kf,kf"], "--estimators: kf given twice"),
        (["--kalman-q", "-1"], "--kalman-q: must be a finite number in [1e-12, 1e+06], got -1"),
        (["--kalman-q", "nan"], "--kalman-q:"),
        (["--kalman-r", "1000"], "--kalman-r: must be a finite number in [1e-12, 100]"),
        (["--complementary-tau", "0"], "--complementary-tau:"),
    ],
)
def test_broad_eval_refuses_bad_options_before_writing_anything(tmp_path, capsys, bad, named):
    out = tmp_path / "o"
    code = broad_eval.main([str(EXCERPT_DIR), "--out", str(out), "--lpv-estimate", str(APP), *bad])
    assert code == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


@needs_app
def test_broad_eval_accepts_the_estimators_lpv_estimate_accepts(tmp_path):
    # lpv_estimate's refusal lists the names it accepts: broad_eval's list is the same
    r = run_app("--imu", EXCERPT, "--estimator", "foo", "--out", tmp_path / "o")
    assert r.returncode == 1
    listed = r.stderr.strip().rsplit("is not one of ", 1)[1]
    assert tuple(listed.split("|")) == broad_eval.ESTIMATORS
    assert set(broad_eval.DEFAULT_ESTIMATORS) <= set(broad_eval.ESTIMATORS)


def write_trial(path, n=300, movement=slice(100, None), upside_down=False):
    """A synthetic excerpt at 100 Hz, at rest: level, or upside down (half a turn about x)."""
    acc = [0.0, 0.0, -G if upside_down else G]
    quat = [0.0, 1.0, 0.0, 0.0] if upside_down else [1.0, 0.0, 0.0, 0.0]
    move = np.zeros(n, int)
    move[movement] = 1
    rows = [[k * 0.01, *acc, 0.0, 0.0, 0.0, *quat, move[k]] for k in range(n)]
    with open(path, "w") as f:
        f.write(",".join(broad_trials.EXCERPT_COLUMNS) + "\n")
        for r in rows:
            f.write(",".join(f"{v:.6g}" for v in r) + "\n")


def test_broad_eval_refuses_a_trial_without_movement_samples(tmp_path, capsys):
    data = tmp_path / "data"
    data.mkdir()
    write_trial(data / "01_level_A.csv")
    write_trial(data / "02_still_A.csv", movement=slice(0, 0))
    out = tmp_path / "o"
    code = broad_eval.main([str(data), "--out", str(out), "--lpv-estimate", str(APP)])
    assert code == 2
    err = capsys.readouterr().err
    assert f"{data / '02_still_A.csv'}: no movement samples" in err
    assert not out.exists()


@needs_app
def test_broad_eval_writes_strict_json_and_marks_a_trial_without_z_up_samples(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    write_trial(data / "01_level_A.csv")
    write_trial(data / "02_upside_down_A.csv", upside_down=True)
    out = tmp_path / "o"
    code = broad_eval.main([str(data), "--out", str(out), "--lpv-estimate", str(APP), "--no-vqf"])
    assert code == 0
    text = (out / "results.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    results = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in results.json"))
    level, upside_down = results["trials"]
    assert upside_down["z_up_movement_samples"] == 0
    assert set(upside_down["rmse_deg_z_up"].values()) == {None}
    assert level["rmse_deg_z_up"]["inclination"] == pytest.approx(0.0, abs=1e-3)
    assert upside_down["rmse_deg"]["inclination"] == pytest.approx(0.0, abs=1e-3)
    table = (out / "table.md").read_text()
    assert "| upside down | 1 | n/a | n/a |" in table
    assert "n/a: `02_upside_down_A` has no figure for kf, accel, gyro, inclination" in table
    assert "no movement sample with the IMU's z axis up" in table


@needs_app
def test_broad_eval_rerun_with_fewer_estimators_removes_the_stale_folders(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    write_trial(data / "01_level_A.csv")
    write_trial(data / "02_level_B.csv")
    out = tmp_path / "o"
    base = ["--out", str(out), "--lpv-estimate", str(APP), "--no-vqf"]
    assert broad_eval.main([str(data), *base, "--estimators", "kf,accel,gyro"]) == 0
    (out / "trials" / "01_level_A" / "notes.txt").write_text("the user's")
    (data / "02_level_B.csv").unlink()
    assert broad_eval.main([str(data), *base, "--estimators", "kf"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["estimators"] == ["kf"] and len(results["trials"]) == 1
    assert sorted(p.name for p in (out / "trials").iterdir()) == ["01_level_A"]
    kept = sorted(p.name for p in (out / "trials" / "01_level_A").iterdir())
    assert kept == ["imu.csv", "kf", "notes.txt"]
    assert "`accel`" not in (out / "table.md").read_text()


#: The `inclination` filter's per-trial inclination RMSE [deg] in results.json of
#: `lpv-broad-eval /work/shared/datasets/broad` (the five trials of scripts/fetch_broad.sh):
#: 02, 07, 10, 15, 24; mean 0.8738, printed 0.87.
BROAD_INCLINATION_RMSE = (0.42285, 1.04986, 0.53791, 1.59923, 0.75912)


def test_the_docs_quote_the_broad_means_the_tool_prints():
    """experiments.md's BROAD table: each "mean over the five trials" is the mean of the rows
    above (within their rounding); the `inclination` column and its mean are what
    lpv-broad-eval prints (to 2 decimals, the mean of the unrounded figures), and every other
    place quoting that mean says the same figure."""
    text = (ROOT / "docs" / "experiments.md").read_text()
    start = text.index("Inclination RMSE [deg], BROAD's definition (movement phases):")
    lines = text[start:].splitlines()[2:]
    rows = lines[2 : lines.index("")]  # below the header and the separator, to the blank line
    assert len(rows) == 6 and rows[5].startswith("| mean over the five trials |")
    cells = [ln.strip(" |").split("|")[1:] for ln in rows]
    *classes, mean = ([float(c) for c in r] for r in cells)
    for k, m in enumerate(mean):
        assert m == pytest.approx(np.mean([c[k] for c in classes]), abs=0.01 + 1e-9), k
    printed = [f"{v:.2f}" for v in BROAD_INCLINATION_RMSE]
    printed.append(f"{np.mean(BROAD_INCLINATION_RMSE):.2f}")
    assert [r[3].strip() for r in cells] == printed  # the `inclination` column
    incl = printed[-1]
    assert f"meets the issue's target, {incl} deg mean" in text
    assert f"{incl} deg (the default)" in text
    readme = (ROOT / "README.md").read_text()
    assert f"{incl} deg mean inclination RMSE on five BROAD trials" in readme
    assert f"ungated {incl} deg" in (ROOT / "docs" / "design.md").read_text()
