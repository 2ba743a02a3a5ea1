"""Tests of the report's section "Estimators" (lpv_tracker_tools.report_estimators): known-answer
error figures and table cells on synthetic traces, runs without the newer columns, missing runs,
the figure, and the section in a whole report."""

from __future__ import annotations

import math

import numpy as np
import pytest
import report_fixtures as rf
from report_checks import png_size

from lpv_tracker_tools import report as lt_report
from lpv_tracker_tools import report_estimators as est
from lpv_tracker_tools.runs import BASELINE, Collection, ReportError

DT = 0.05
N = 201  # t = 0 .. 10 s


def _errors(base_deg: float, spike_deg: float, spike_t: float) -> np.ndarray:
    """An error of base_deg everywhere but spike_deg at spike_t [rad]."""
    e = np.full(N, math.radians(base_deg))
    e[int(round(spike_t / DT))] = math.radians(spike_deg)
    return e


def known_columns() -> dict:
    """True pitch 0 and roll 20 deg; each estimate errs by a constant plus one spike, so the
    RMSE, the max and its time are known: kf 0.5 (1.5 at 2 s), accel 1 (-4 at 5 s), gyro 3 (6
    at 9 s), inclination 0.1 (0.3 at 1 s), its roll 0.2 (0.6 at 7.5 s) [deg]."""
    t = np.arange(N) * DT
    roll = np.full(N, math.radians(20.0))
    return {
        "t": t,
        "theta_true": np.zeros(N),
        "theta_kf": _errors(0.5, 1.5, 2.0),
        "theta_accel": _errors(1.0, -4.0, 5.0),
        "theta_gyro": _errors(3.0, 6.0, 9.0),
        "theta_incl": _errors(0.1, 0.3, 1.0),
        "roll_true": roll,
        "roll_incl": roll + _errors(0.2, 0.6, 7.5),
    }


def test_error_figures_known_answer():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    truth = np.array([0.1, 0.2, 0.3, 0.4])
    f = est.error_figures(t, truth + np.radians([0.0, 1.0, -2.0, 1.0]), truth)
    assert math.isclose(f.rmse_deg, math.sqrt(1.5), rel_tol=1e-9)
    assert math.isclose(f.max_abs_deg, 2.0, rel_tol=1e-9)
    assert f.t_at_max == 2.0 and f.nonfinite == 0


def test_a_nonfinite_estimate_is_named_not_left_out():
    cols = known_columns()
    cols["theta_incl"][[3, 4]] = np.nan
    f = est.error_figures(cols["t"], cols["theta_incl"], cols["theta_true"])
    assert f.nonfinite == 2 and math.isnan(f.rmse_deg) and math.isnan(f.max_abs_deg)
    row = est.estimator_row(est.Source("s", "r", cols, {}))
    assert row[5] == "NON-FINITE in 2 sample(s)" and row[-1] == "**NOT met**"


def test_table_row_known_answers():
    # RMSE: kf sqrt((200*0.25+2.25)/201) = 0.50985, accel sqrt(216/201) = 1.0366,
    # gyro sqrt(1836/201) = 3.0223, incl sqrt(2.09/201) = 0.10197, roll sqrt(8.36/201) = 0.20394.
    row = est.estimator_row(est.Source("side_slope_20", "slopes/lpv", known_columns(), {}))
    assert row == [
        "side_slope_20",
        "slopes/lpv",
        "0.51 / 1.5 (2.0 s)",
        "1.04 / 4 (5.0 s)",
        "3.02 / 6 (9.0 s)",
        "0.102 / 0.3 (1.0 s)",
        "0.204 / 0.6 (7.5 s)",
        "20.00",
        "met",
    ]


def test_the_inclination_target_bounds():
    cols = known_columns()  # RMSE 0.102, max 0.3 deg
    assert est.incl_target(cols) is True
    cols["theta_incl"] = _errors(0.1, 3.01, 1.0)  # max beyond 3 deg
    assert est.incl_target(cols) is False
    cols["theta_incl"] = _errors(0.41, 0.41, 1.0)  # RMSE beyond 0.4 deg
    assert est.incl_target(cols) is False
    del cols["theta_incl"]
    assert est.incl_target(cols) is None


def test_a_run_from_before_the_inclination_filter_says_not_logged():
    cols = known_columns()
    for c in ("theta_incl", "roll_incl", "roll_true"):
        del cols[c]
    row = est.estimator_row(est.Source("paper_ramps", BASELINE, cols, {}))
    assert row[2] == "0.51 / 1.5 (2.0 s)"
    assert row[5:] == ["not logged", "not logged (no `roll_true`)", "–", "–"]


def test_the_section_names_missing_runs_and_the_slip_time():
    coll = Collection(
        {"paper_ramps": {}}, {"paper_ramps": {BASELINE: "lpv_sim exited with status 3"}}, None
    )
    sources, missing = est.estimator_sources(coll)
    assert sources == [] and missing == [f"paper_ramps/{BASELINE}: lpv_sim exited with status 3"]
    text = "\n".join(est.estimators_section(sources, None, missing))
    assert "## Estimators" in text and "* none: no run to compare on" in text
    assert f"* MISSING for this section: paper_ramps/{BASELINE}: lpv_sim exited" in text
    src = est.Source("low_friction_ramp", "x", known_columns(), {"incl_slip_time": 1.25})
    text = "\n".join(est.estimators_section([src], "estimators.png", []))
    assert "(`incl_slip_time`): low_friction_ramp 1.25 s." in text
    assert "| low_friction_ramp | x | 0.51 / 1.5 (2.0 s) |" in text
    assert "![Estimation errors of the estimators, side by side](estimators.png)" in text


def test_the_figure_has_a_panel_per_scenario_present():
    cols = known_columns()
    sources = [est.Source(s, "r", cols, {}) for s in ("paper_curve", "side_slope_20", "other")]
    fig = est.fig_estimators(sources)
    axes = [ax for ax in fig.axes if ax.get_ylabel()]
    assert [ax.get_ylabel() for ax in axes] == ["pitch error [deg]", "roll error [deg]"]
    labels = [ln.get_label() for ln in axes[0].get_lines() if not ln.get_label().startswith("_")]
    # The axis fits the Kalman and inclination errors (1.5 deg spike) and 99.5 % of the
    # accelerometer's; its -4 deg spike and the 3-6 deg gyro error are clipped, and say so.
    assert labels == [
        "kf: RMSE 0.51 deg",
        "accel: RMSE 1.04 deg, max 4.0 deg (clipped)",
        "gyro: RMSE 3.02 deg, max 6.0 deg (clipped)",
        "inclination: RMSE 0.10 deg",
    ]
    roll = [ln.get_label() for ln in axes[1].get_lines() if not ln.get_label().startswith("_")]
    # The paper's filters have no roll: their error is the true roll, 20 deg, off the axis.
    assert roll == [
        "inclination: RMSE 0.20 deg",
        "no roll (paper's filters): RMSE 20.00 deg, max 20.0 deg (clipped)",
    ]
    assert est.fig_estimators([est.Source("other", "r", cols, {})]) is None


def test_the_report_compares_the_estimators_on_the_paper_and_slope_runs(tmp_path):
    rf.write_matrix(tmp_path / "runs", rf.HOLDS)
    rf.write_plain_run(tmp_path / "slopes/side_slope_20/lpv", known_columns())
    lt_report.build_report(tmp_path / "runs", tmp_path / "report", no_robustness=True)
    text = (tmp_path / "report/report.md").read_text()
    sec = text[text.index("## Estimators") : text.index("## Slopes")]
    assert f"| paper_ramps | {BASELINE} |" in sec and f"| paper_curve | {BASELINE} |" in sec
    assert "| side_slope_20 | slopes/lpv | 0.51 / 1.5 (2.0 s) |" in sec
    # The other slope runs are absent (no manifest): named, not a crash.
    assert "* MISSING for this section: arc_flat/slopes/lpv: missing file" in sec
    width, _ = png_size(tmp_path / "report" / est.ESTIMATORS_FIGURE)
    assert width > 500


def test_the_external_dataset_is_quoted_when_given(tmp_path):
    assert "Not given (`lpv-report --broad DIR`" in "\n".join(est.broad_lines(None))
    (tmp_path / "table.md").write_text(
        "| class | trials | `kf` |\n|---|---|---|\n| x | 1 | 2.5 |\n"
    )
    source, text, error = est.broad_part(tmp_path)
    lines = "\n".join(est.estimators_section([], None, [], (source, text, error)))
    assert f"From `{tmp_path / 'table.md'}` (`lpv-broad-eval`), as written:" in lines
    assert lines.endswith("| x | 1 | 2.5 |")


def test_a_wrong_broad_directory_is_refused_as_a_wrong_calibration(tmp_path, capsys):
    rf.write_matrix(tmp_path / "runs", rf.HOLDS, scenarios=("paper_ramps",))
    base = ["--runs", str(tmp_path / "runs"), "--out", str(tmp_path / "report"), "--no-figures"]
    (tmp_path / "empty").mkdir()
    for broad, reason in (
        (tmp_path / "absent", f"{tmp_path / 'absent'}: --broad: not a directory"),
        (tmp_path / "empty", f"{tmp_path / 'empty' / 'table.md'}: --broad: no table.md"),
    ):
        assert lt_report.main([*base, "--no-robustness", "--broad", str(broad)]) == 2
        assert reason in capsys.readouterr().err
        assert not (tmp_path / "report" / "report.md").exists()
    with pytest.raises(ReportError, match="not a directory"):
        est.broad_part(tmp_path / "absent")
