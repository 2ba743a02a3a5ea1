"""Renders the report's figures in parallel processes (issue 18: a fast report).

A job is (path, make): `make()` draws one figure from data already in memory (the runs' traces,
loaded once by the parent) and returns it, or None when there is nothing to draw. The workers are
forked after the jobs are registered, so they share the parent's traces and its imported
matplotlib (Agg) without copying or re-importing them; each worker draws and writes its figures
(atomically: figures.save_figure) and answers only whether it wrote one. Without the fork start
method (not Linux), or with one job, the figures are drawn here, in order.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import gc
import multiprocessing
import os
from pathlib import Path
from typing import Callable, Optional

#: The jobs of the batch being rendered, read by the forked workers (set before they fork).
_JOBS: list = []
_DPI = 110
#: Garbage-collector thresholds while figures are drawn (Python's default: 700, 10, 10). A figure
#: is tens of thousands of small objects, so the default runs a collection every few hundred of
#: them: 350 collections, 0.4 s of CPU (8 %) for the 19 figures of the issue's scope. A young
#: generation of 50000 takes 4 collections and about half that CPU, and the same peak memory
#: (a closed figure is freed at the next collection; issue 18, docs/performance.md).
DRAWING_GC_THRESHOLDS = (50000, 10, 10)


def default_jobs() -> int:
    """The cores this process may run on (os.sched_getaffinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _init_worker() -> None:
    """A figure worker's set-up: the drawing GC thresholds for its whole life."""
    gc.set_threshold(*DRAWING_GC_THRESHOLDS)


@contextlib.contextmanager
def _drawing_gc():
    """The drawing GC thresholds in this process for the block, then the previous ones."""
    before = gc.get_threshold()
    gc.set_threshold(*DRAWING_GC_THRESHOLDS)
    try:
        yield
    finally:
        gc.set_threshold(*before)


def _render(index: int) -> bool:
    """Draws and writes job `index`; whether a figure was written."""
    from .figures import save_figure

    path, make = _JOBS[index]
    fig = make()
    if fig is None:
        return False
    save_figure(fig, path, _DPI)
    return True


class FigureBatch:
    """Figures rendered while the caller goes on: add() every job, start(), do other work,
    then results(). With jobs <= 1 (or no fork) start() draws them all, in the order added."""

    def __init__(self, dpi: int, jobs: int):
        self.dpi = dpi
        self.jobs = jobs
        self._items: list = []
        self._futures: Optional[list] = None
        self._done: Optional[list] = None
        self._pool: Optional[concurrent.futures.ProcessPoolExecutor] = None

    def add(self, path: Path, make: Callable) -> int:
        """Registers a job; its index into results()."""
        self._items.append((Path(path), make))
        return len(self._items) - 1

    def start(self) -> None:
        """Starts the jobs: in `jobs` forked workers, else here and now."""
        global _JOBS, _DPI
        _JOBS, _DPI = self._items, self.dpi
        n = min(self.jobs, len(self._items))
        if n <= 1 or "fork" not in multiprocessing.get_all_start_methods():
            with _drawing_gc():
                self._done = [_render(i) for i in range(len(self._items))]
            return
        # Every worker forks at the first submit (the fork start method launches them all),
        # so they see the data as it is now, whatever the caller changes afterwards.
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=n, mp_context=multiprocessing.get_context("fork"), initializer=_init_worker
        )
        self._futures = [self._pool.submit(_render, i) for i in range(len(self._items))]

    def results(self) -> list:
        """Whether each job wrote its figure, in the order added; a worker's exception is
        raised here."""
        if self._done is None:
            try:
                self._done = [f.result() for f in self._futures]
            finally:
                self.close()
        return self._done

    def close(self) -> None:
        """Stops the workers (the jobs not yet started are cancelled); idempotent."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None
