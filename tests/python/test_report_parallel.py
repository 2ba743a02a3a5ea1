"""Tests of the report's parallel figures (lpv_tracker_tools.figure_pool, report --jobs; issue 18):
the same report.md and the same PNG bytes whether the figures are drawn in one process or in
forked workers, and a worker's failure reaches the caller."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import report_fixtures as rf
from test_report_slopes import write_slope_runs

from lpv_tracker_tools import figure_pool
from lpv_tracker_tools import report as lt_report

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent


def _files(directory: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


def test_parallel_report_is_byte_identical_to_serial(tmp_path):
    rf.write_matrix(tmp_path / "runs", rf.HOLDS, extra_ours=True, calibrated=rf.CALIBRATED_BETTER)
    rf.write_robustness(tmp_path)  # the campaign: the spread figure
    write_slope_runs(tmp_path / "slopes")  # the estimators and arc figures
    for jobs in (1, 3):
        lt_report.build_report(tmp_path / "runs", tmp_path / f"report_{jobs}", dpi=40, jobs=jobs)
    serial, parallel = _files(tmp_path / "report_1"), _files(tmp_path / "report_3")
    assert sorted(serial) == sorted(parallel)
    pngs = [n for n in serial if n.endswith(".png")]
    # Every kind of job is there: the scenarios' figures, the campaign's, the sections'.
    for name in ("robustness_campaign_spread.png", "estimators.png", "slopes_arc_e2.png"):
        assert name in pngs
    assert len(pngs) >= 19
    for name in serial:
        assert serial[name] == parallel[name], name
    text = serial["report.md"].decode()
    for name in pngs:
        assert f"]({name})" in text, name


def _raises():
    raise ValueError("drawing failed in the worker")


def _nothing():
    return None


def test_worker_failure_and_empty_figure_reach_the_caller(tmp_path):
    batch = figure_pool.FigureBatch(40, 2)
    batch.add(tmp_path / "none.png", _nothing)
    batch.add(tmp_path / "bad.png", _raises)
    batch.start()
    with pytest.raises(ValueError, match="drawing failed in the worker"):
        batch.results()
    ok = figure_pool.FigureBatch(40, 2)
    ok.add(tmp_path / "none.png", _nothing)
    ok.add(tmp_path / "none2.png", _nothing)
    ok.start()
    assert ok.results() == [False, False]
    assert not list(tmp_path.iterdir())


def test_jobs_must_be_positive():
    r = subprocess.run(
        [sys.executable, str(REPO / "tools/plot_report.py"), "--jobs", "0"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "--jobs must be >= 1" in r.stderr


def test_fixed_layout_keeps_every_text_inside_the_figure(tmp_path):
    """The fixed margins (figures.fixed_layout) leave room for every title, label, tick label
    and legend entry: none is cut by the figure's edge."""
    import matplotlib.pyplot as plt

    from lpv_tracker_tools import figures, report_slopes, runs, slope_runs

    rf.write_matrix(tmp_path / "runs", rf.HOLDS, extra_ours=True, calibrated=rf.CALIBRATED_BETTER)
    write_slope_runs(tmp_path / "slopes")
    coll = runs.collect_runs(tmp_path / "runs", False)
    sr = slope_runs.load_slope_runs(tmp_path / "slopes")
    makes = [make for *_, make in figures.figure_jobs(coll, tmp_path, (0.2, 0.5))]
    makes += [
        lambda: lt_report._estimators_figure(coll, sr),
        lambda: report_slopes.fig_arc_errors(sr),
    ]
    checked = 0
    for make in makes:
        fig = make()
        if fig is None:
            continue
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        w, h = fig.canvas.get_width_height()
        # What tight_layout measured: each panel with its drawn tick labels, labels and title;
        # the figure's legend and texts.
        boxes = [(ax.get_title() or ax.get_ylabel(), ax.get_tightbbox(renderer)) for ax in fig.axes]
        boxes += [("legend", leg.get_window_extent(renderer)) for leg in fig.legends]
        boxes += [(t.get_text(), t.get_window_extent(renderer)) for t in fig.texts if t.get_text()]
        for what, box in boxes:
            assert box.x0 >= -1 and box.y0 >= -1, (fig.axes[0].get_title(), what, box)
            assert box.x1 <= w + 1 and box.y1 <= h + 1, (fig.axes[0].get_title(), what, box)
            checked += 1
        plt.close(fig)
    assert checked >= 40


def test_saved_png_holds_exactly_the_pixels_drawn(tmp_path):
    """save_figure packs with a fast zlib level (figures.PNG_COMPRESS_LEVEL): the file is a
    lossless PNG of the drawn RGBA canvas, pixel for pixel, and smaller than the raw pixels."""
    import matplotlib.image
    import matplotlib.pyplot as plt
    import numpy as np

    from lpv_tracker_tools import figures, runs

    rf.write_matrix(tmp_path / "runs", rf.HOLDS)
    coll = runs.collect_runs(tmp_path / "runs", False)
    (_, kind, _, make), *_ = figures.figure_jobs(coll, tmp_path, (0.2, 0.5))
    fig = make()
    fig.set_dpi(40)
    fig.canvas.draw()
    drawn = np.asarray(fig.canvas.buffer_rgba()).copy()
    number = fig.number
    figures.save_figure(fig, tmp_path / "f.png", 40)  # draws again at the same dpi, closes
    assert number not in plt.get_fignums()
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", kind
    saved = matplotlib.image.imread(tmp_path / "f.png")  # RGBA floats: 8-bit value / 255
    assert saved.shape == drawn.shape, kind
    assert np.array_equal(np.rint(saved * 255.0).astype(np.uint8), drawn), kind
    assert (tmp_path / "f.png").stat().st_size < drawn.nbytes / 4


def _record_gc_threshold(path: Path):
    """A figure job that draws nothing and writes the GC thresholds it ran with."""
    import gc

    path.write_text(repr(gc.get_threshold()))
    return None


def test_figures_are_drawn_with_the_drawing_gc_thresholds(tmp_path):
    """Forked workers and the serial path draw with figure_pool.DRAWING_GC_THRESHOLDS; the
    serial path gives the caller its own thresholds back."""
    import functools
    import gc

    want = repr(figure_pool.DRAWING_GC_THRESHOLDS)
    assert figure_pool.DRAWING_GC_THRESHOLDS != gc.get_threshold()
    before = gc.get_threshold()
    for jobs in (1, 2):
        batch = figure_pool.FigureBatch(40, jobs)
        for i in range(2):
            path = tmp_path / f"gc_{jobs}_{i}.txt"
            batch.add(tmp_path / f"f{i}.png", functools.partial(_record_gc_threshold, path))
        batch.start()
        assert batch.results() == [False, False]
        for i in range(2):
            assert (tmp_path / f"gc_{jobs}_{i}.txt").read_text() == want, jobs
        assert gc.get_threshold() == before
