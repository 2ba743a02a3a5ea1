#!/usr/bin/env python3
"""The paper reproduction's time against the code issue 18 measured, side by side.

Runs `tools/reproduce.py --no-robustness --no-scheduling --no-slopes` (the paper simulations and
the report: the scope issue 18 timed at 12.8 s, its target 7 s) alternately from this tree and
from a base commit, the order swapped every pair, and prints each pair's wall and CPU time and
the ratio this / base; then the median ratio against the target's 7 / 12.8 = 0.547. A change of
the machine's speed between minutes hits both halves of a pair alike, so the ratio is what can
be compared from day to day (docs/performance.md).

    .venv/bin/python bench/reproduction_ratio.py --pairs 16
    .venv/bin/python bench/reproduction_ratio.py --base e6d4987 --work /tmp/ratio --pairs 8

The base (default e6d4987, the parent of the first issue-18 commit) is unpacked from `git
archive` into WORK/base and its lpv_sim and lpv_calibrate built there in Release (without the ROS
layer), once; this tree needs its own build (scripts/setup.sh). Both reproductions run with this
tree's .venv. Exit status: 0 when every run succeeded, 1 when one failed (or the base could not be
unpacked or built), 2 on a usage error.
"""

from __future__ import annotations

import argparse
import io
import resource
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The parent of 76b5cd3, the first commit of issue 18: the code the issue's figures describe.
DEFAULT_BASE = "e6d4987"
#: The issue's target over its measurement: 7 s for the 12.8 s of that day.
TARGET_RATIO = 7.0 / 12.8
SCOPE = ["--no-robustness", "--no-scheduling", "--no-slopes"]


def build_base(commit: str, work: Path) -> Path:
    """WORK/base at `commit` with lpv_sim and lpv_calibrate built (Release); its path."""
    tree = work / "base"
    if not tree.is_dir():  # the commit's files, without touching this repository's worktrees
        tree.mkdir(parents=True)
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", "--format=tar", commit],
            check=True,
            stdout=subprocess.PIPE,
        ).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(tree)  # this repository's own archive
    build = tree / "build"
    if not (build / "build.ninja").is_file():
        subprocess.run(
            [
                "cmake",
                "-S",
                str(tree),
                "-B",
                str(build),
                "-G",
                "Ninja",
                "-DCMAKE_BUILD_TYPE=Release",
                "-DLPV_TRACKER_ROS=OFF",  # lpv_sim and lpv_calibrate need no catkin
                "-DPython3_EXECUTABLE=/usr/bin/python3",
                "-DPYTHON_EXECUTABLE=/usr/bin/python3",
            ],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    subprocess.run(
        ["cmake", "--build", str(build), "-j2", "--target", "lpv_sim", "lpv_calibrate"], check=True
    )
    return tree


def timed_reproduction(tree: Path, python: Path, out: Path) -> tuple:
    """(wall [s], CPU of the whole process tree [s], exit status) of one reproduction into
    `out`; its output goes to out.log."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with open(out.with_suffix(".log"), "w") as log:
        rc = subprocess.run(
            [
                str(python),
                "tools/reproduce.py",
                *SCOPE,
                "--out",
                str(out),
                "--lpv-sim",
                "build/src/apps/lpv_sim",
            ],
            cwd=tree,
            stdout=log,
            stderr=subprocess.STDOUT,
        ).returncode
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, rc


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--base", default=DEFAULT_BASE, help="commit to compare with (default: %(default)s)"
    )
    ap.add_argument("--pairs", type=int, default=8, help="alternated pairs (default: %(default)s)")
    ap.add_argument(
        "--work",
        type=Path,
        help="directory for the base tree and the outputs (default: a new temporary directory)",
    )
    args = ap.parse_args(argv)
    if args.pairs < 1:
        ap.error("--pairs must be >= 1")
    python = ROOT / ".venv" / "bin" / "python"
    if not (ROOT / "build" / "src" / "apps" / "lpv_sim").is_file() or not python.is_file():
        ap.error(f"{ROOT / 'build'} or {python} is missing: run scripts/setup.sh first")
    work = args.work or Path(tempfile.mkdtemp(prefix="reproduction_ratio_"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        base = build_base(args.base, work)
    except subprocess.CalledProcessError as e:
        print(
            f"reproduction_ratio: error: {' '.join(e.cmd)} failed ({e.returncode})", file=sys.stderr
        )
        return 1
    ratios, failed = [], False
    for i in range(args.pairs):
        order = [("base", base), ("this", ROOT)]
        if i % 2:
            order.reverse()
        res = {name: timed_reproduction(tree, python, work / f"out_{name}") for name, tree in order}
        failed |= any(r[2] != 0 for r in res.values())
        ratio = res["this"][0] / res["base"][0]
        ratios.append(ratio)
        print(
            f"pair {i + 1}: base {res['base'][0]:.2f} s ({res['base'][1]:.2f} s CPU), "
            f"this {res['this'][0]:.2f} s ({res['this'][1]:.2f} s CPU), ratio {ratio:.3f}"
            + (f"  (a run failed: {work}/out_*.log)" if any(r[2] for r in res.values()) else ""),
            flush=True,
        )
    below = sum(r <= TARGET_RATIO for r in ratios)
    print(
        f"median ratio {statistics.median(ratios):.3f} over {len(ratios)} pairs "
        f"(range {min(ratios):.3f}-{max(ratios):.3f}); target {TARGET_RATIO:.3f} (7 s / 12.8 s); "
        f"{below} of {len(ratios)} pairs at or below it"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
