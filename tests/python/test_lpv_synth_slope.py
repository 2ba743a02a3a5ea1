"""Tests of the slope-aware synthesis (tools/lpv_synth.py --theta-max, docs/design.md section
3.10): a two-parameter design is feasible, its certificate holds (rechecked here on the true
(cos theta, 1 / cos theta) curve, not only at the tool's polytope vertices), its poles on the
inclined-plane model lie in the region on a dense grid (recomputed here with numpy), and the
gain file round-trips. Timing is printed by the tool, not asserted.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lpv_tracker_tools import gain_file
from lpv_tracker_tools import synth_cli as lpv_synth
from lpv_tracker_tools.model import Region

REPO = Path(__file__).resolve().parent.parent.parent
GAINS = REPO / "config" / "gains"
REGION = ["--strip", "-1.7", "--disk", "5", "--cone-deg", "25"]
PAPER = Region(-1.7, 5.0, 25.0)


def _run(capsys, *argv):
    try:
        rc = lpv_synth.main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _closed_loop(k, v, theta, omega_r, command):
    """A_s - D(theta) B K, written out from docs/design.md section 3.10."""
    c = math.cos(theta)
    g3 = 1.0 / c if command == "body-rate" else 1.0
    wg = omega_r * g3
    a = np.array([[0.0, wg, 0.0], [-wg, 0.0, v], [0.0, 0.0, 0.0]])
    db = np.array([[c, 0.0], [0.0, 0.0], [0.0, g3]])
    return a - db @ k


def _gain(gf, v, theta):
    c = min(max(math.cos(theta), math.cos(math.radians(gf.theta_max_deg))), 1.0)
    v = min(max(v, gf.p_min), gf.p_max)
    return gf.k0 + v * gf.k1 + c * gf.k2


@pytest.fixture(scope="module")
def slope_design(tmp_path_factory):
    out = tmp_path_factory.mktemp("slope") / "slope.yaml"
    rc = lpv_synth.main(
        [
            "--p-range",
            "0.2",
            "0.5",
            "--theta-max",
            "30",
            *REGION,
            "--grid",
            "21",
            "--grid-theta",
            "21",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    return out


def test_two_parameter_design_is_feasible_and_loads_verified(slope_design):
    gf = gain_file.load_verified(str(slope_design))
    assert gf.slope is not None
    assert gf.slope["theta_max_deg"] == 30.0
    assert gf.slope["omega_command"] == "body-rate"
    assert np.all(gf.k2[0] == 0.0)  # the v row is not scheduled on cos(theta)
    assert np.abs(gf.k2[1]).max() > 0.0
    # K2 W = Y2 (the certificate belongs to the gain)
    w = gf.certificate["W"]
    assert np.allclose(gf.k2 @ w, gf.slope["Y2"], rtol=1e-6, atol=1e-9 * np.abs(w).max())


def test_certificate_holds_on_the_true_slope_curve(slope_design):
    """The quadratic D-stability LMIs with one W at (v_r0, theta) on a grid of the real model
    (c = cos theta, d = 1 / cos theta), written out independently of slope_synthesis."""
    gf = gain_file.load(str(slope_design))
    c_ = gf.certificate
    w, y0, y1, y2 = c_["W"], c_["Y0"], c_["Y1"], gf.slope["Y2"]
    assert np.linalg.eigvalsh(w)[0] > 0
    phi = math.radians(25.0)
    worst = -np.inf
    for v in np.linspace(0.2, 0.5, 7):
        for th in np.radians(np.linspace(-30, 30, 25)):
            y = y0 + v * y1 + math.cos(th) * y2
            m = _closed_loop(y @ np.linalg.inv(w), v, th, 0.0, "body-rate") @ w
            s = m + m.T
            lmis = [
                s + 2 * 1.7 * w,
                np.block(
                    [
                        [math.sin(phi) * s, math.cos(phi) * (m - m.T)],
                        [math.cos(phi) * (m.T - m), math.sin(phi) * s],
                    ]
                ),
                np.block([[-5.0 * w, m.T], [m, -5.0 * w]]),
            ]
            worst = max(worst, max(np.linalg.eigvalsh((x + x.T) / 2)[-1] for x in lmis))
    assert worst < 0


def test_poles_in_the_region_on_a_dense_grid(slope_design):
    gf = gain_file.load(str(slope_design))
    worst_re, worst_mod, worst_ang = -np.inf, 0.0, 0.0
    for v in np.linspace(0.2, 0.5, 61):
        for th in np.radians(np.linspace(-30, 30, 121)):
            ev = np.linalg.eigvals(_closed_loop(_gain(gf, v, th), v, th, 0.0, "body-rate"))
            worst_re = max(worst_re, ev.real.max())
            worst_mod = max(worst_mod, np.abs(ev).max())
            worst_ang = max(worst_ang, np.degrees(np.arctan2(np.abs(ev.imag), -ev.real)).max())
    assert worst_re < -1.7
    assert worst_mod < 5.0
    assert worst_ang < 25.0


def test_shipped_slope_gain_and_the_paper_gain_on_thirty_degrees(capsys):
    rc, out, _ = _run(capsys, "--check", GAINS / "slope_lpv.yaml")
    assert rc == 0, out
    assert "|theta| <= 30 deg" in out
    for name in ("paper.yaml", "paper_lpv.yaml"):
        rc, out, _ = _run(capsys, "--check", GAINS / name, "--theta-max", "30")
        assert rc == 1 and "disk" in out, out
        # flat, as before: the file's own check still passes
        rc, out, _ = _run(capsys, "--check", GAINS / name)
        assert rc == 0, out


def test_yaw_rate_command_design(tmp_path, capsys):
    out = tmp_path / "yaw.yaml"
    rc, text, err = _run(
        capsys,
        "--p-range",
        "0.2",
        "0.5",
        "--theta-max",
        "30",
        "--omega-command",
        "yaw-rate",
        "--omega-range",
        "-0.3",
        "0.3",
        *REGION,
        "--grid",
        "11",
        "--grid-theta",
        "11",
        "--grid-omega",
        "5",
        "--out",
        out,
    )
    assert rc == 0, err
    assert "8 vertices" in text  # 2 v_r0 x 2 omega_r x 2 slope
    gf = gain_file.load_verified(str(out))
    assert gf.slope["omega_command"] == "yaw-rate"
    for v in (0.2, 0.35, 0.5):
        for th in np.radians([-30, 0, 17, 30]):
            for om in (-0.3, 0.3):
                ev = np.linalg.eigvals(_closed_loop(_gain(gf, v, th), v, th, om, "yaw-rate"))
                assert ev.real.max() < -1.7 and np.abs(ev).max() < 5.0


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--p-range", "0.2", "0.5", "--theta-max", "95", *REGION], "--theta-max"),
        (["--p-range", "0.2", "0.5", "--omega-command", "yaw-rate", *REGION], "--omega-command"),
        (["--p-range", "0.3", "0.3", "--theta-max", "30", *REGION], "--p-range"),
        (
            ["--p-range", "0.2", "0.5", "--theta-max", "30", "--grid-theta", "1", *REGION],
            "--grid-theta",
        ),
        (  # the theta grid counts: the loaders take n_p x n_omega x n_theta <= 1e5
            ["--p-range", "0.2", "0.5", "--theta-max", "30", *REGION]
            + ["--grid", "1000", "--grid-theta", "1000"],
            "N x M x T = 1000 x 1 x 1000",
        ),
        (
            ["--check", str(GAINS / "paper.yaml"), "--theta-max", "30"]
            + ["--grid", "1000", "--grid-theta", "1000"],
            "N x M x T = 1000 x 1 x 1000",
        ),
        (
            ["--p-range", "0.2", "0.5", "--theta-max", "30", "--objective", "min-gain", *REGION],
            "--objective",
        ),
    ],
)
def test_bad_slope_arguments(capsys, argv, needle):
    rc, _, err = _run(capsys, *argv)
    assert rc == 2
    assert needle in err


def test_infeasible_slope_range_is_reported(capsys, tmp_path):
    rc, _, err = _run(
        capsys,
        "--p-range",
        "0.2",
        "0.5",
        "--theta-max",
        "85",
        "--strip",
        "-1.7",
        "--disk",
        "2",
        "--out",
        tmp_path / "x.yaml",
    )
    assert rc == 3, err
    assert "|theta| <= 85 deg" in err, err  # the range that is infeasible, slope included
    assert not (tmp_path / "x.yaml").exists()


def test_old_gain_files_load_without_a_slope_section():
    for name in ("paper.yaml", "paper_lpv.yaml", "paper_lpv_omega.yaml", "linear.yaml"):
        gf = gain_file.load_verified(str(GAINS / name))
        assert gf.slope is None and gf.k2 is None
        assert "slope" not in gain_file.dumps(gf)


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("K2: [[0.0, 0.0, 0.0]", "K2: [[0.0, 0.5, 0.0]", "slope.K2"),
        ("Y2: [[0.0, 0.0, 0.0]", "Y2: [[1.0e-9, 0.0, 0.0]", "slope.Y2"),
    ],
)
def test_a_scheduled_v_row_is_refused_as_by_the_cpp_loader(tmp_path, old, new, key):
    # D(theta) B K scales the v row by cos(theta): a v row in K2 (or Y2) adds cos^2 terms the
    # affine LMIs do not cover (design.md 3.10); tests/io/test_gain_file.cpp checks the same.
    text = (GAINS / "slope_lpv.yaml").read_text()
    assert old in text
    path = tmp_path / "v_row.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(gain_file.GainFileError) as err:
        gain_file.load(str(path))
    assert f"{key}: row 0 (the v row) must be zero" in str(err.value)
