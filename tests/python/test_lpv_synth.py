"""Tests of tools/lpv_synth.py (LMI gain synthesis, verification, gain files).

Most runs call lpv_synth.main() in-process (cvxpy imports once); two run it as a real process to
pin the exit status and stderr of the command line. Independent checks recompute eigenvalues,
LMIs and the ZOH loop here with numpy/scipy instead of trusting the tool's own figures.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import yaml

from lpv_tracker_tools import gain_file
from lpv_tracker_tools import synth_cli as lpv_synth
from lpv_tracker_tools.model import B, Region, a_matrix
from lpv_tracker_tools.verification import verify

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
TOOL = REPO / "tools" / "lpv_synth.py"
GAINS = REPO / "config" / "gains"

PAPER_REGION = ["--strip", "-1.7", "--disk", "5", "--cone-deg", "25"]
PAPER_RANGE = ["--p-range", "0.2", "0.5"]
FIG_TOL = 1e-9  # [1/s or deg] agreement of eigenvalue figures computed two ways
ALL_KEYS = {
    "source",
    "p_min",
    "p_max",
    "K0",
    "K1",
    "region",
    "omega_range",
    "design",
    "certificate",
    "verification",
    "solver",
    "timing",
}


class Result:
    def __init__(self, rc, out, err):
        self.rc, self.out, self.err = rc, out, err


@pytest.fixture
def run(capsys):
    """Runs lpv_synth.main(argv) in-process; returns Result(rc, stdout, stderr)."""

    def _run(*argv):
        try:
            rc = lpv_synth.main([str(a) for a in argv])
        except SystemExit as exc:  # argparse errors
            rc = exc.code
        cap = capsys.readouterr()
        return Result(rc, cap.out, cap.err)

    return _run


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    """The paper's problem designed with both objectives, and a 4-vertex (p, omega) design."""
    d = tmp_path_factory.mktemp("designs")
    out = {}
    for name, extra in {
        "feasibility": ["--objective", "feasibility"],
        "min-gain": ["--objective", "min-gain"],
        "omega": ["--omega-range", "-0.8", "0.8"],
    }.items():
        path = d / f"{name}.yaml"
        rc = lpv_synth.main(PAPER_RANGE + PAPER_REGION + extra + ["--out", str(path)])
        assert rc == 0, name
        out[name] = path
    return out


def closed_loop_poles(k0, k1, p, omega=0.0):
    k = np.asarray(k0) + p * np.asarray(k1)
    return np.linalg.eigvals(a_matrix(p, omega) - B @ k)


def max_gain_norm(gf, n=51):
    return max(np.linalg.norm(gf.k0 + p * gf.k1, 2) for p in np.linspace(gf.p_min, gf.p_max, n))


def assert_in_region(poles, h, r, phi_deg):
    assert poles.real.max() < h
    assert np.abs(poles).max() < r
    assert np.degrees(np.arctan2(np.abs(poles.imag), -poles.real)).max() < phi_deg


# ----------------------------------------------------------------------- the paper's gain
def test_paper_gain_passes_its_region(run):
    res = run("--check", GAINS / "paper.yaml", *PAPER_RANGE, *PAPER_REGION)
    assert res.rc == 0, res.out + res.err
    assert res.out.startswith("PASS")


def test_paper_gain_fails_a_disk_of_radius_4(run):
    res = run(
        "--check",
        GAINS / "paper.yaml",
        *PAPER_RANGE,
        "--strip",
        "-1.7",
        "--disk",
        "4",
        "--cone-deg",
        "25",
    )
    assert res.rc == 1
    assert res.out.startswith("FAIL") and "disk" in res.out
    assert "strip" not in res.out.split("--")[0]


def test_paper_gain_figures_match_the_characteristic_polynomial():
    """With omega_r = 0 the loop splits into s + k11 and s^2 + k23(p) s + p k22(p): the tool's
    grid figures must equal the roots of those polynomials on the same grid."""
    gf = gain_file.load(str(GAINS / "paper.yaml"))
    ver = verify(gf.k0, gf.k1, (0.2, 0.5), gf.region, (0.2, 0.5), (0.0, 0.0), n_p=101)
    re, mod, ang = [], [], []
    for p in 0.2 + 0.3 * np.arange(101) / 100:
        k = gf.k0 + p * gf.k1
        roots = np.concatenate([[-k[0, 0]], np.roots([1.0, k[1, 2], p * k[1, 1]])])
        re.append(roots.real.max())
        mod.append(np.abs(roots).max())
        ang.append(np.degrees(np.arctan2(np.abs(roots.imag), -roots.real)).max())
    assert ver.worst_real_part == pytest.approx(max(re), abs=FIG_TOL)
    assert ver.worst_modulus == pytest.approx(max(mod), abs=FIG_TOL)
    assert ver.worst_angle_deg == pytest.approx(max(ang), abs=FIG_TOL)
    # The published gain does satisfy its region, with these margins (reported, not tuned):
    assert ver.worst_real_part < -1.7 and ver.worst_modulus < 5 and ver.worst_angle_deg < 25


def test_shipped_files_carry_figures_that_recompute():
    for name in ("paper.yaml", "paper_lpv.yaml", "linear.yaml", *FIXED_AT_ENDS):
        gf = gain_file.load(str(GAINS / name))
        v = gf.verification
        ver = verify(
            gf.k0,
            gf.k1,
            (gf.p_min, gf.p_max),
            gf.region,
            (gf.p_min, gf.p_max),
            gf.omega_range,
            v["n_p"],
            v["n_omega"],
            v["ts"],
        )
        assert ver.passed, name
        assert ver.worst_real_part == pytest.approx(v["worst_real_part"], abs=FIG_TOL), name
        assert ver.worst_modulus == pytest.approx(v["worst_modulus"], abs=FIG_TOL), name
        assert ver.worst_angle_deg == pytest.approx(v["worst_angle_deg"], abs=FIG_TOL), name
        assert ver.discrete_spectral_radius == pytest.approx(
            v["discrete_spectral_radius"], abs=FIG_TOL
        ), name


def test_shipped_headers_survive_and_files_load():
    for name in ("paper.yaml", "paper_lpv.yaml", "linear.yaml", *FIXED_AT_ENDS):
        text = (GAINS / name).read_text()
        assert text.startswith("# "), name
        assert set(yaml.safe_load(text)) == ALL_KEYS, name
        assert len(gain_file.load(str(GAINS / name)).header) >= 3, name
    assert yaml.safe_load((GAINS / "paper.yaml").read_text())["source"] == "published"
    assert yaml.safe_load((GAINS / "paper.yaml").read_text())["certificate"] is None


def test_linear_gain_is_fixed_and_leaves_the_region_off_its_design_point(run):
    gf = gain_file.load(str(GAINS / "linear.yaml"))
    assert gf.p_min == gf.p_max
    assert np.all(gf.k1 == 0.0)
    res = run("--check", GAINS / "linear.yaml", *PAPER_RANGE)
    assert res.rc == 1 and "strip" in res.out


#: The fixed gains of the scheduling test (config/scenarios/scheduling_sweep.yaml), designed at
#: the polytope's ends: file -> (design point [m/s], the D-region bound it breaks at the far end).
FIXED_AT_ENDS = {"linear_pmin.yaml": (0.2, "cone"), "linear_pmax.yaml": (0.5, "strip")}


def test_end_point_gains_are_fixed_at_their_end_and_leave_the_region_at_the_other(run):
    for name, (p, broken) in FIXED_AT_ENDS.items():
        gf = gain_file.load(str(GAINS / name))
        assert gf.p_min == gf.p_max == p, name
        assert np.all(gf.k1 == 0.0), name
        res = run("--check", GAINS / name, *PAPER_RANGE, *PAPER_REGION)
        assert res.rc == 1 and broken in res.out, name + res.out


# ----------------------------------------------------------------------- synthesis
def test_synthesised_gain_passes_check(run, designs):
    for name in ("feasibility", "min-gain"):
        res = run("--check", designs[name], *PAPER_RANGE, *PAPER_REGION, "--grid", "401")
        assert res.rc == 0, name + res.out


def test_synthesised_gain_holds_between_grid_points(designs):
    """Independent eigenvalues at random p (not on the tool's grid)."""
    gf = gain_file.load(str(designs["feasibility"]))
    rng = np.random.default_rng(3)
    for p in rng.uniform(0.2, 0.5, 500):
        assert_in_region(closed_loop_poles(gf.k0, gf.k1, p), -1.7, 5.0, 25.0)


def lmi_blocks(region, w, m):
    s = m + m.T
    phi = math.radians(region.cone_deg)
    return {
        "strip": s - 2 * region.strip_h * w,  # eq. (17)
        "cone": np.block(
            [
                [math.sin(phi) * s, math.cos(phi) * (m - m.T)],
                [math.cos(phi) * (m.T - m), math.sin(phi) * s],
            ]
        ),  # eq. (18)
        "disk": np.block([[-region.disk_r * w, m.T], [m, -region.disk_r * w]]),  # eq. (19)
    }


def test_certificate_satisfies_the_lmis_and_reproduces_the_gain(designs):
    for name, path in designs.items():
        gf = gain_file.load(str(path))
        c = gf.certificate
        w, y0, y1 = c["W"], c["Y0"], c["Y1"]
        assert np.allclose(w, w.T, atol=1e-12)
        assert np.linalg.eigvalsh(w)[0] >= 1 - 1e-6, name  # normalisation W >= I
        np.testing.assert_allclose(gf.k0 @ w, y0, rtol=1e-9, atol=1e-7 * np.abs(y0).max())
        np.testing.assert_allclose(gf.k1 @ w, y1, rtol=1e-9, atol=1e-7 * np.abs(y1).max())
        for p in (gf.p_min, gf.p_max):
            for om in sorted(set(gf.omega_range)):
                m = a_matrix(p, om) @ w - B @ (y0 + p * y1)
                for lmi_name, lmi in lmi_blocks(gf.region, w, m).items():
                    assert np.linalg.eigvalsh(lmi)[-1] < 0, (name, lmi_name, p, om)


def test_fixed_gain_when_pmin_equals_pmax(run, tmp_path):
    out = tmp_path / "fixed.yaml"
    res = run("--p-range", "0.3", "0.3", *PAPER_REGION, "--out", out)
    assert res.rc == 0, res.err
    gf = gain_file.load(str(out))
    assert np.all(gf.k1 == 0.0) and np.all(gf.certificate["Y1"] == 0.0)
    assert gf.verification["n_p"] == 1
    assert_in_region(closed_loop_poles(gf.k0, gf.k1, 0.3), -1.7, 5.0, 25.0)


def test_omega_range_design_holds_over_the_omega_grid(designs):
    gf = gain_file.load(str(designs["omega"]))
    assert gf.omega_range == (-0.8, 0.8)
    assert gf.verification["n_omega"] == 21
    for p in np.linspace(0.2, 0.5, 31):
        for om in np.linspace(-0.8, 0.8, 41):
            assert_in_region(closed_loop_poles(gf.k0, gf.k1, p, om), -1.7, 5.0, 25.0)


def test_grid_limit_counts_a_single_omega_once(run, tmp_path):
    """With omega_r = 0 (no --omega-range) the grid is N x 1: 5000 p values are within the
    loaders' 1e5 points, and the file written records (and loads with) that grid."""
    out = tmp_path / "fine.yaml"
    res = run(*PAPER_RANGE, *PAPER_REGION, "--grid", "5000", "--out", out)
    assert res.rc == 0, res.err
    gf = gain_file.load(str(out))
    assert (gf.verification["n_p"], gf.verification["n_omega"]) == (5000, 1)


def test_omega_range_matters(run, designs):
    """The omega-robust design passes a finer omega grid; the omega-free design (omega_r = 0 as
    in the paper) leaves the cone on the same range, which an independent recomputation confirms.
    """
    res = run("--check", designs["omega"], "--grid-omega", "41")
    assert res.rc == 0 and "(101 x 41 grid)" in res.out
    res = run("--check", designs["feasibility"], "--omega-range", "-0.8", "0.8")
    assert res.rc == 1 and "cone" in res.out
    gf = gain_file.load(str(designs["feasibility"]))
    worst_angle = max(
        np.degrees(np.arctan2(np.abs(ev.imag), -ev.real)).max()
        for ev in (
            closed_loop_poles(gf.k0, gf.k1, p, om)
            for p in np.linspace(0.2, 0.5, 101)
            for om in np.linspace(-0.8, 0.8, 21)
        )
    )
    assert worst_angle >= 25.0


def test_too_wide_omega_range_is_infeasible(run):
    res = run(*PAPER_RANGE, *PAPER_REGION, "--omega-range", "-1", "1")
    assert res.rc == 3 and "infeasible" in res.err


def test_min_gain_gives_a_smaller_gain_than_feasibility(run, designs):
    feas = gain_file.load(str(designs["feasibility"]))
    ming = gain_file.load(str(designs["min-gain"]))
    assert ming.design["objective"] == "min-gain"
    assert max_gain_norm(ming) < 0.75 * max_gain_norm(feas)
    # The printed norm is the maximum over the whole range (convex in p: at a vertex).
    res = run(*PAPER_RANGE, *PAPER_REGION, "--objective", "min-gain")
    printed = float(res.out.split("max over p of ||K(p)||_2 = ")[1].split()[0])
    assert printed == pytest.approx(max_gain_norm(ming, 201), rel=1e-5)


def test_written_yaml_is_complete(designs):
    doc = yaml.safe_load(designs["feasibility"].read_text())
    assert set(doc) == ALL_KEYS
    assert doc["source"] == "lpv_synth"
    assert (doc["p_min"], doc["p_max"]) == (0.2, 0.5)
    assert np.shape(doc["K0"]) == (2, 3) and np.shape(doc["K1"]) == (2, 3)
    assert doc["region"] == {"strip_h": -1.7, "disk_r": 5.0, "cone_deg": 25.0}
    assert doc["omega_range"] == [0.0, 0.0]
    assert doc["design"] == {"objective": "feasibility", "margin": 1e-4}
    assert {k: np.shape(v) for k, v in doc["certificate"].items()} == {
        "W": (3, 3),
        "Y0": (2, 3),
        "Y1": (2, 3),
    }
    v = doc["verification"]
    assert set(v) == {
        "n_p",
        "n_omega",
        "worst_real_part",
        "worst_modulus",
        "worst_angle_deg",
        "ts",
        "discrete_spectral_radius",
    }
    assert (v["n_p"], v["n_omega"], v["ts"], v["discrete_spectral_radius"]) == (101, 1, None, None)
    import clarabel

    assert doc["solver"] == {"name": "CLARABEL", "version": clarabel.__version__}
    assert 0 < doc["timing"]["solve_s"] < 60 and 0 < doc["timing"]["verify_s"] < 60
    assert designs["feasibility"].read_text().startswith("# Generated by: tools/lpv_synth.py ")


def test_only_the_given_region_parts_are_written_and_absent_ones_are_null(run, tmp_path):
    out = tmp_path / "strip_only.yaml"
    assert run(*PAPER_RANGE, "--strip", "-1", "--out", out).rc == 0
    assert yaml.safe_load(out.read_text())["region"] == {
        "strip_h": -1.0,
        "disk_r": None,
        "cone_deg": None,
    }


def test_disk_alone_still_gives_a_stable_loop(run, tmp_path):
    """The disk |lambda| < r contains unstable poles; the tool adds eq. (16)."""
    out = tmp_path / "disk.yaml"
    assert run(*PAPER_RANGE, "--disk", "3", "--out", out).rc == 0
    gf = gain_file.load(str(out))
    for p in np.linspace(0.2, 0.5, 31):
        poles = closed_loop_poles(gf.k0, gf.k1, p)
        assert poles.real.max() < 0 and np.abs(poles).max() < 3


def test_comment_header_survives_check_and_restamp(run, tmp_path):
    out = tmp_path / "c.yaml"
    assert (
        run(
            *PAPER_RANGE,
            *PAPER_REGION,
            "--comment",
            "first line",
            "--comment",
            "second",
            "--out",
            out,
        ).rc
        == 0
    )
    lines = out.read_text().splitlines()
    assert lines[:2] == ["# first line", "# second"]
    restamped = tmp_path / "r.yaml"
    assert run("--check", out, "--ts", "0.01", "--out", restamped).rc == 0
    assert restamped.read_text().splitlines()[:3] == lines[:3]
    gf = gain_file.load(str(restamped))
    assert gf.verification["ts"] == 0.01 and gf.verification["discrete_spectral_radius"] < 1
    np.testing.assert_array_equal(gf.k0, gain_file.load(str(out)).k0)  # exact round trip


# ----------------------------------------------------------------------- sampled data (ZOH)
def test_zoh_radius_tends_to_the_continuous_bound():
    """For small ts, rho(Ad - Bd K) = max |exp(lambda ts)| + O(ts^2) = exp(ts max Re) + O(ts^2)."""
    gf = gain_file.load(str(GAINS / "paper.yaml"))
    ts = 1e-4
    ver = verify(gf.k0, gf.k1, (0.2, 0.5), gf.region, (0.2, 0.5), (0, 0), 11, 1, ts)
    assert ver.discrete_spectral_radius == pytest.approx(
        math.exp(ts * ver.worst_real_part), abs=1e-6
    )


def sampled_loop_growth(k, p, ts, steps):
    """Integrates the continuous error model with the input held over each period (solve_ivp),
    independently of the tool's expm, and returns |x_N| / |x_0|."""
    a = a_matrix(p, 0.0)
    x = np.array([0.1, 0.1, 0.1])
    x0 = np.linalg.norm(x)
    for _ in range(steps):
        u = -k @ x
        sol = scipy.integrate.solve_ivp(
            lambda t, s: a @ s + B @ u, (0, ts), x, rtol=1e-10, atol=1e-12
        )
        x = sol.y[:, -1]
    return np.linalg.norm(x) / x0


def test_zoh_check_flags_a_too_long_period(run):
    gf = gain_file.load(str(GAINS / "paper.yaml"))
    res = run("--check", GAINS / "paper.yaml", "--ts", "0.3")
    assert res.rc == 1 and "sampled loop" in res.out
    ver = verify(gf.k0, gf.k1, (0.2, 0.5), gf.region, (0.2, 0.5), (0, 0), 101, 1, 0.3)
    assert ver.discrete_spectral_radius > 1
    worst_p = ver.discrete_at[0]
    assert sampled_loop_growth(gf.k0 + worst_p * gf.k1, worst_p, 0.3, 60) > 1.0
    res = run("--check", GAINS / "paper.yaml", "--ts", "0.02")
    assert res.rc == 0
    assert sampled_loop_growth(gf.k0 + 0.2 * gf.k1, 0.2, 0.02, 200) < 1.0


# ----------------------------------------------------------------------- failures
def test_infeasible_region_exits_nonzero_and_writes_nothing(run, tmp_path):
    out = tmp_path / "never.yaml"
    # p = 0 is a vertex: there e2' = 0 whatever the gain, so no pole can be moved left of h.
    res = run("--p-range", "0", "0.5", "--strip", "-1.7", "--out", out)
    assert res.rc == 3 and "infeasible" in res.err and "p = 0" in res.err
    assert len(res.err.strip().splitlines()) == 1
    # An empty region: the strip Re < -6 lies outside the disk of radius 5.
    res = run(*PAPER_RANGE, "--strip", "-6", "--disk", "5", "--out", out)
    assert res.rc == 3 and "region is empty" in res.err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_failed_verification_writes_nothing(run, tmp_path):
    """A valid design whose sampled loop at ts = 0.5 s is unstable must not be written."""
    out = tmp_path / "never.yaml"
    res = run(*PAPER_RANGE, *PAPER_REGION, "--ts", "0.5", "--out", out)
    assert res.rc == 1 and "verification failed" in res.err and "sampled loop" in res.err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_solver_failure_is_reported(run, tmp_path):
    out = tmp_path / "never.yaml"
    res = run(*PAPER_RANGE, *PAPER_REGION, "--solver", "OSQP", "--out", out)  # QP solver: no SDP
    assert res.rc == 4 and "solver failure" in res.err
    assert not out.exists()


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--p-range", "0.5", "0.2", *PAPER_REGION], "--p-range"),
        (["--p-range", "0.2", "nan", *PAPER_REGION], "--p-range"),
        (["--omega-range", "1", "-1", *PAPER_RANGE, *PAPER_REGION], "--omega-range"),
        ([*PAPER_RANGE, "--strip", "0"], "--strip"),
        ([*PAPER_RANGE, "--strip", "1.7"], "--strip"),
        ([*PAPER_RANGE, "--disk", "0"], "--disk"),
        ([*PAPER_RANGE, "--disk", "-5"], "--disk"),
        ([*PAPER_RANGE, "--cone-deg", "0"], "--cone-deg"),
        ([*PAPER_RANGE, "--cone-deg", "90"], "--cone-deg"),
        ([*PAPER_RANGE, "--cone-deg", "inf"], "--cone-deg"),
        ([*PAPER_RANGE], "--strip, --disk, --cone-deg"),
        ([*PAPER_REGION], "--p-range"),
        ([*PAPER_RANGE, *PAPER_REGION, "--grid", "1"], "--grid"),
        (
            [*PAPER_RANGE, *PAPER_REGION, "--omega-range", "-0.5", "0.5"]
            + ["--grid", "10000", "--grid-omega", "11"],
            "N x M = 10000 x 11",
        ),
        ([*PAPER_RANGE, *PAPER_REGION, "--ts", "0"], "--ts"),
        ([*PAPER_RANGE, *PAPER_REGION, "--margin", "-1"], "--margin"),
        ([*PAPER_RANGE, *PAPER_REGION, "--solver", "NOSUCH"], "--solver"),
        ([*PAPER_RANGE, *PAPER_REGION, "--objective", "fastest"], "--objective"),
        ([*PAPER_RANGE, *PAPER_REGION, "--out", "/nonexistent/dir/x.yaml"], "--out"),
        (["--check", str(GAINS / "paper.yaml"), "--objective", "min-gain"], "--objective"),
    ],
)
def test_bad_arguments_exit_2_naming_the_argument(run, argv, named):
    res = run(*argv)
    assert res.rc == 2
    assert named in res.err


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d.pop("K1"), "K1: missing key"),
        (lambda d: d.update(K2=1), "K2: unknown key"),
        (lambda d: d["K0"][1].pop(), "K0[1]"),
        (lambda d: d["K0"].pop(), "K0: expected a 2x3"),
        (lambda d: d["K0"][1].__setitem__(2, float("nan")), "K0[1][2]: not a finite number"),
        (lambda d: d["K1"][0].__setitem__(0, "x"), "K1[0][0]: expected a number"),
        (lambda d: d.update(p_min=0.6), "p_max: p_min = 0.6 > p_max = 0.5"),
        (lambda d: d["region"].pop("disk_r"), "region.disk_r: missing key"),
        (lambda d: d["region"].update(radius=3), "region.radius: unknown key"),
        (lambda d: d["region"].update(strip_h=1.0), "region.strip_h: must be finite and < 0"),
        (
            lambda d: d.update(region={"strip_h": None, "disk_r": None, "cone_deg": None}),
            "region: give at least one",
        ),
        (lambda d: d.update(omega_range=[0.0]), "omega_range: expected a list of 2"),
        (lambda d: d["verification"].update(n_p=0), "verification.n_p: must be >= 1"),
    ],
)
def test_malformed_check_file_exits_2_naming_file_and_key(run, tmp_path, edit, key):
    doc = yaml.safe_load((GAINS / "paper.yaml").read_text())
    edit(doc)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc))
    res = run("--check", bad)
    assert res.rc == 2
    assert f"{bad}: {key}" in res.err
    assert len(res.err.strip().splitlines()) == 1


def test_command_line_process_exit_codes(tmp_path):
    """The real process: exit status, one-line stderr, nothing written."""
    out = tmp_path / "x.yaml"
    bad = subprocess.run(
        [sys.executable, str(TOOL), "--p-range", "0.5", "0.2", *PAPER_REGION, "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "argument --p-range" in bad.stderr
    good = subprocess.run(
        [sys.executable, str(TOOL), *PAPER_RANGE, *PAPER_REGION, "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert good.returncode == 0 and good.stderr == "" and out.exists()
    chk = subprocess.run(
        [sys.executable, str(TOOL), "--check", str(out), "--disk", "4"],
        capture_output=True,
        text=True,
    )
    assert chk.returncode == 1 and chk.stdout.startswith("FAIL")
    help_ = subprocess.run([sys.executable, str(TOOL), "--help"], capture_output=True, text=True)
    for text in ("[m/s]", "[rad/s]", "[1/s]", "[deg]", "[s]", "exit status"):
        assert text in help_.stdout


def test_number_format_round_trips_through_pyyaml():
    for x in (1e-5, -2.5e-8, 1e20, 0.1, 41.54, 5.0, -0.0, 123456789.123456789):
        text = gain_file.fmt_number(x)
        assert yaml.safe_load(f"v: {text}")["v"] == x and isinstance(
            yaml.safe_load(f"v: {text}")["v"], float
        ), text
    with pytest.raises(ValueError):
        gain_file.fmt_number(float("inf"))


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "g.yaml"
    gain_file.write_atomic(str(target), "a: 1\n")
    gain_file.write_atomic(str(target), "a: 2\n")
    assert target.read_text() == "a: 2\n"
    assert [p.name for p in tmp_path.iterdir()] == ["g.yaml"]


def test_region_validation_names_the_field():
    assert Region().problems()[0][0] == "region"
    assert [f for f, _ in Region(strip_h=0.0, disk_r=-1.0, cone_deg=95.0).problems()] == [
        "strip_h",
        "disk_r",
        "cone_deg",
    ]


def _modules_after(argv):
    """The heavy modules a real lpv_synth.py process has imported when it exits with `argv`."""
    probe = (
        "import runpy, sys\n"
        f"sys.argv = [{str(TOOL)!r}] + {list(argv)!r}\n"
        "try:\n"
        f"    runpy.run_path({str(TOOL)!r}, run_name='__main__')\n"
        "except SystemExit:\n"
        "    pass\n"
        "print('LOADED:' + ' '.join(m for m in ('cvxpy', 'scipy', 'numpy') if m in sys.modules))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120
    ).stdout
    (line,) = [x for x in out.splitlines() if x.startswith("LOADED:")]
    return set(line[len("LOADED:") :].split())


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["--p-range", "1"], ["--strip", "x"], ["--check", "/nonexistent/gain.yaml"]],
    ids=["help", "bad-p-range", "bad-number", "check-missing-file"],
)
def test_fast_exits_import_neither_cvxpy_nor_scipy(argv):
    # --help, argument errors and a --check of a bad file must return at once: cvxpy (and
    # scipy, which it pulls in) take about a second to import (issue 18).
    loaded = _modules_after(argv)
    assert "cvxpy" not in loaded and "scipy" not in loaded, loaded


def test_the_import_probe_sees_scipy_when_a_check_runs():
    # scipy only for the sampled-data check's matrix exponential (--ts); the eigenvalue check
    # itself is numpy's (the report's pole table imports no scipy: issue 18).
    assert "scipy" in _modules_after(["--check", str(GAINS / "paper.yaml"), "--ts", "0.02"])
    assert "scipy" not in _modules_after(["--check", str(GAINS / "paper.yaml")])
