"""The robustness stage of the reproduction (after the paper matrix, timed separately): every
fault scenario with the three controllers, a Monte Carlo campaign (tools/lpv_campaign.py), the
malformed-file corpus test of lpv_io_tests, and where the latest fuzz summary is; all recorded
in OUT/robustness/manifest.json."""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional

from . import bounded_file
from .atomic_file import write_text_atomically
from .cli import UserError
from .project import CONTROLLERS, LOADERS, REPO
from .robustness import scan_run_outputs
from .runs import ReportError
from .simulation import (
    DEFAULT_GAINS_LINEAR,
    DEFAULT_GAINS_LPV,
    STDERR_TAIL_LINES,
    RunResult,
    RunSpec,
    command,
    error_text,
    execute,
)

#: Seed of every fault-scenario run.
FAULT_SEED = 1


#: The malformed-corpus tests (tests/io/test_malformed_corpus.cpp) in lpv_io_tests.
MALFORMED_FILTER = "Loaders/MalformedCorpus.*:MalformedCorpus.*"


#: Wall-time limit of the malformed-corpus test binary [s].
MALFORMED_TIMEOUT_S = 300.0


#: lpv_campaign progress lines printed every this many runs.
CAMPAIGN_PROGRESS_EVERY = 50


def fault_specs(faults: list, gains_lpv: Path, gains_linear: Path) -> list:
    """Every fault scenario with every controller (Kalman pitch, tilt compensation)."""
    return [
        RunSpec(sc, c, c, c, True, "kf", {"lpv": gains_lpv, "linear": gains_linear}.get(c))
        for sc in faults
        for c in CONTROLLERS
    ]


def campaign_command(args: argparse.Namespace, lpv_sim: Path, out: Path) -> list:
    """tools/lpv_campaign.py over seeds 1..--campaign-seeds for the three controllers; a gain
    file other than lpv_sim's default is passed as NAME:GAINFILE."""
    ctrls = []
    for c in CONTROLLERS:
        gains = {"lpv": args.gains_lpv, "linear": args.gains_linear}.get(c)
        default = {"lpv": DEFAULT_GAINS_LPV, "linear": DEFAULT_GAINS_LINEAR}.get(c)
        same = gains is None or gains.resolve() == default.resolve()
        ctrls.append(c if same else f"{c}:{gains.resolve()}")
    return [
        sys.executable,
        str(REPO / "tools" / "lpv_campaign.py"),
        "--scenario",
        str(args.campaign_scenario.resolve()),
        "--controllers",
        *ctrls,
        "--seeds",
        "1",
        str(args.campaign_seeds),
        "--jobs",
        str(args.jobs),
        "--out",
        str(out),
        "--lpv-sim",
        str(lpv_sim),
        "--timeout",
        repr(args.timeout),
        "--physics-dt",
        repr(args.campaign_physics_dt),
    ]


def run_campaign(cmd: list, out: Path, log: Path) -> dict:
    """Runs lpv_campaign, streaming its progress (every CAMPAIGN_PROGRESS_EVERY runs and every
    failure) and its whole output to `log`. Never raises for a failing tool."""
    if out.exists():
        shutil.rmtree(out)  # the summary globs every run file: no stale seeds may survive
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    lines, rc, error = [], None, None
    try:
        with subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        ) as proc:
            for line in proc.stdout:
                lines.append(line)
                head = line.split("]", 1)[0]
                if "run failed" in line:
                    print(f"[camp ] FAILED {line.strip()}", flush=True)
                elif head.startswith("[") and "/" in head:
                    n = head[1:].split("/")[0]
                    if n.isdigit() and int(n) % CAMPAIGN_PROGRESS_EVERY == 0:
                        print(f"[camp ] {line.strip()}", flush=True)
            rc = proc.wait()
        if rc != 0:
            error = f"lpv_campaign exited with status {rc}"
            if not (out / "summary.json").is_file():
                error += " and wrote no summary.json"
    except OSError as exc:
        error = f"cannot start lpv_campaign: {exc}"
    wall = time.monotonic() - start
    write_text_atomically(
        log, f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n" + "".join(lines)
    )
    failed = None
    try:
        ctrls = bounded_file.read_json(out / "summary.json")["controllers"]
        failed = sum(int(e["failed"]) for e in ctrls.values())
        runs = sum(int(e["runs"]) for e in ctrls.values())
    except (UserError, ValueError, KeyError, TypeError, AttributeError):
        runs = None
        if error is None:
            error = f"lpv_campaign exited 0 but {out / 'summary.json'} is unreadable"
    return {
        "command": cmd,
        "returncode": rc,
        "wall_time_s": wall,
        "out": str(out),
        "log": str(log),
        "runs": runs,
        "failed": failed,
        "ok": error is None,
        "error": error,
        "tail": [ln.rstrip() for ln in lines[-STDERR_TAIL_LINES:]],
    }


def check_outputs(r: RunResult, run_dir: Path) -> dict:
    """Non-finite values in a finished fault run's trace.csv (every column) and metrics.json;
    the trace's rows, and the cells and non-finite cells of its command and estimate columns
    (robustness.OUTPUT_COLUMNS present in it): the same scan as the report's."""
    try:
        scan = scan_run_outputs(run_dir)
    except ReportError as exc:
        return {"error": str(exc)}
    return {
        "nonfinite_trace": scan.nonfinite_trace,
        "nonfinite_metrics": scan.nonfinite_metrics,
        "rows": scan.rows,
        "output_cells": scan.output_cells,
        "nonfinite_outputs": scan.nonfinite_outputs,
    }


def find_io_tests(lpv_sim: Path) -> Path:
    """lpv_io_tests of lpv_sim's build tree (BUILD/src/apps/lpv_sim -> BUILD/tests/)."""
    return lpv_sim.parent.parent.parent / "tests" / "lpv_io_tests"


def corpus_dir_of(binary: Path) -> Path:
    """tests/fuzz/corpus of the source tree `binary` was built from (CMAKE_HOME_DIRECTORY in its
    build tree's CMakeCache.txt; the test reads the corpus from there), else of REPO."""
    for d in list(binary.resolve().parents)[:4]:
        cache = d / "CMakeCache.txt"
        if cache.is_file():
            text = bounded_file.read_bytes(cache, bounded_file.MAX_CONFIG_BYTES)
            for line in text.decode("utf-8", errors="replace").splitlines():
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return Path(line.split("=", 1)[1].strip()) / "tests/fuzz/corpus"
            break
    return REPO / "tests/fuzz/corpus"


def count_corpus(corpus: Path) -> dict:
    """{loader: {files, malformed, valid}} of the corpus, read as the test reads it: every
    regular file directly in corpus/<loader>/; its first line '# expect: ok' marks a valid file
    (it must load), anything else a malformed one (it must give a ConfigError)."""
    out = {}
    for loader in LOADERS:
        d = corpus / loader
        files = sorted(f for f in d.iterdir() if f.is_file()) if d.is_dir() else []
        valid = 0
        for f in files:
            try:
                first = bounded_file.read_bytes(f, bounded_file.MAX_CONFIG_BYTES).split(b"\n")[0]
            except UserError:  # too large for the loaders: a malformed file
                continue
            valid += first.rstrip(b"\r") == b"# expect: ok"
        out[loader] = {"files": len(files), "malformed": len(files) - valid, "valid": valid}
    return out


def run_malformed(binary: Optional[Path], out: Path, log: Path) -> dict:
    """Runs the malformed-corpus tests of `binary` (lpv_io_tests) with gtest JSON output into
    OUT/gtest.json; per loader: the corpus counts and whether each test passed. Never raises for a
    failing binary; a missing one is 'skipped'."""
    entry = {
        "binary": str(binary) if binary else None,
        "filter": MALFORMED_FILTER,
        "command": None,
        "returncode": None,
        "wall_time_s": 0.0,
        "skipped": None,
        "ok": False,
        "crashed": False,
        "error": None,
        "corpus": None,
        "loaders": {},
        "tests": 0,
        "failed_tests": [],
        "log": str(log),
    }
    if binary is None or not (binary.is_file() and os.access(binary, os.X_OK)):
        entry["skipped"] = (
            f"{binary} is not built (the tests are: LPV_TRACKER_TESTS=ON, "
            "target lpv_io_tests); pass --io-tests PATH"
        )
        return entry
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    corpus = corpus_dir_of(binary)
    entry["corpus"] = str(corpus)
    gtest_json = out / "gtest.json"
    cmd = [str(binary), f"--gtest_filter={MALFORMED_FILTER}", f"--gtest_output=json:{gtest_json}"]
    entry["command"] = cmd
    start = time.monotonic()
    rc, stdout, stderr, error = None, "", "", None
    try:
        proc = subprocess.run(
            cmd,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            timeout=MALFORMED_TIMEOUT_S,
        )
        rc, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
    except subprocess.TimeoutExpired:
        error = f"{binary.name} timed out after {MALFORMED_TIMEOUT_S:g} s"
    except OSError as exc:
        error = f"cannot start {binary}: {exc}"
    entry["wall_time_s"] = wall = time.monotonic() - start
    entry["returncode"] = rc
    write_text_atomically(
        log,
        f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
        f"## stdout\n{stdout}\n## stderr\n{stderr}\n",
    )
    if rc is not None and rc < 0:
        entry["crashed"] = True
        error = f"{binary.name} killed by signal {-rc}"
    try:
        results = _gtest_results(gtest_json)
    except (UserError, ValueError, KeyError, TypeError, AttributeError) as exc:
        results = {}
        if error is None:
            error = (
                f"{binary.name} exited with status {rc} and wrote no readable {gtest_json} ({exc})"
            )
    entry["tests"] = len(results)
    entry["failed_tests"] = sorted(k for k, v in results.items() if v)
    entry["loaders"] = _loader_outcomes(results, count_corpus(corpus))
    if error is None:
        error = _malformed_error(entry, binary.name, rc, corpus)
    entry["error"] = error
    entry["ok"] = error is None
    return entry


def _gtest_results(gtest_json: Path) -> dict:
    """{"Suite.Test": [failure messages]} of the tests that ran, from gtest's JSON output."""
    results = {}
    doc = bounded_file.read_json(gtest_json)
    for suite in doc.get("testsuites") or []:
        for t in suite.get("testsuite") or []:
            if t.get("result", "COMPLETED") == "SKIPPED" or t.get("status") == "NOTRUN":
                continue
            results[f"{suite['name']}.{t['name']}"] = [
                str(x.get("failure", "")).strip().splitlines()[0][:300]
                for x in t.get("failures") or []
                if str(x.get("failure", "")).strip()
            ]
    return results


def _loader_outcomes(results: dict, counts: dict) -> dict:
    """Per loader: its corpus counts and the outcome of each of its corpus tests (None: the
    test did not run)."""
    loaders = {}
    for loader in LOADERS:
        own = results.get(f"Loaders/MalformedCorpus.EveryFileGivesTheExpectedConfigError/{loader}")
        cross = results.get(f"Loaders/MalformedCorpus.OtherLoadersGiveOnlyConfigErrors/{loader}")
        cats = results.get(f"Loaders/MalformedCorpus.CoversEveryCategory/{loader}")
        loaders[loader] = {
            **counts[loader],
            # Corpus files of the other loaders fed to this one (each must be a ConfigError).
            "cross_fed": sum(counts[o]["files"] for o in LOADERS if o != loader),
            "expected_outcomes": None if own is None else not own,
            "cross_fed_rejected": None if cross is None else not cross,
            "categories_covered": None if cats is None else not cats,
            "failures": (own or []) + (cross or []) + (cats or []),
        }
    return loaders


def _malformed_error(entry: dict, name: str, rc: Optional[int], corpus: Path) -> Optional[str]:
    """Why a corpus test run that finished is a failure, or None."""
    missing = [lo for lo, e in entry["loaders"].items() if e["expected_outcomes"] is None]
    empty = [lo for lo, e in entry["loaders"].items() if e["files"] == 0]
    if rc != 0 or entry["failed_tests"]:
        return f"{name} exited with status {rc}; failed: " + (
            ", ".join(entry["failed_tests"]) or "(none reported)"
        )
    if missing:
        return f"no malformed-corpus test ran for {', '.join(missing)} (filter {MALFORMED_FILTER})"
    if empty:
        return f"empty corpus for {', '.join(empty)} in {corpus}"
    return None


def default_fuzz_summary() -> Path:
    """Where scripts/fuzz.sh (run by scripts/test.sh) leaves its summary: BUILD/fuzz-run/ of its
    build directory, $LPV_FUZZ_BUILD or REPO/build-fuzz."""
    return Path(os.environ.get("LPV_FUZZ_BUILD") or REPO / "build-fuzz") / "fuzz-run/summary.json"


def robustness_stage(args, lpv_sim: Path, faults: list, out: Path, logs: Path) -> dict:
    """Runs the malformed-corpus test, the fault scenarios (args.jobs in parallel), then the
    campaign; returns the robustness manifest (also written to OUT/robustness/manifest.json),
    which also says where the latest fuzz summary is (the report quotes it)."""
    start = time.monotonic()
    malformed = _malformed_stage(args, lpv_sim, out, logs)
    faults_start = time.monotonic()
    faults_out = out / "faults"
    results = _fault_runs(args, lpv_sim, faults, faults_out, logs)
    faults_wall = time.monotonic() - faults_start
    camp_out = out / "campaign"
    camp_cmd = campaign_command(args, lpv_sim, camp_out)
    print(
        f"reproduce: robustness: campaign ({len(CONTROLLERS)} x {args.campaign_seeds} runs, "
        f"{args.jobs} in parallel) -> {camp_out}",
        flush=True,
    )
    camp = run_campaign(camp_cmd, camp_out, logs / "campaign.log")
    camp.update(scenario_file=str(args.campaign_scenario.resolve()), seeds=[1, args.campaign_seeds])
    fault_entries = [_fault_entry(r, check, faults_out, logs) for r, check in results]
    fuzz_summary = args.fuzz_summary.resolve()
    fuzz = {
        "run_by_this_job": False,
        "summary_file": str(fuzz_summary),
        "exists": fuzz_summary.is_file(),
    }
    print(
        "reproduce: robustness: fuzzing is not part of this job (scripts/test.sh runs "
        "scripts/fuzz.sh); the report "
        + (
            f"quotes the latest summary {fuzz_summary}"
            if fuzz["exists"]
            else f"says so (no fuzz summary {fuzz_summary})"
        ),
        flush=True,
    )
    manifest = {
        "lpv_sim": str(lpv_sim),
        "jobs": args.jobs,
        "faults_dir": str(args.faults_dir.resolve()),
        "fault_seed": FAULT_SEED,
        "faults_wall_time_s": faults_wall,
        "campaign_wall_time_s": camp["wall_time_s"],
        "malformed_wall_time_s": malformed["wall_time_s"],
        "wall_time_s": time.monotonic() - start,
        "faults": fault_entries,
        "nonfinite_outputs": sum(e["nonfinite_outputs"] or 0 for e in fault_entries),
        "campaign": camp,
        "malformed": malformed,
        "fuzz": fuzz,
    }
    write_text_atomically(out / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return manifest


def _malformed_stage(args, lpv_sim: Path, out: Path, logs: Path) -> dict:
    """The malformed-corpus test (run_malformed), with its line on the console."""
    io_tests = args.io_tests or find_io_tests(lpv_sim)
    malformed = run_malformed(io_tests, out / "malformed", logs / "malformed_corpus.log")
    if malformed["skipped"]:
        print(
            f"reproduce: robustness: malformed-file corpus skipped: {malformed['skipped']}",
            flush=True,
        )
    else:
        files = sum(e["files"] for e in malformed["loaders"].values())
        bad = sum(e["malformed"] for e in malformed["loaders"].values())
        print(
            f"[bad  ] {'ok    ' if malformed['ok'] else 'FAILED'} malformed-file corpus: {files} "
            f"files ({bad} malformed) through {io_tests.name} ({malformed['wall_time_s']:.1f} s)"
            + (f"  {malformed['error']}" if malformed["error"] else ""),
            flush=True,
        )
    return malformed


def _fault_runs(args, lpv_sim: Path, faults: list, faults_out: Path, logs: Path) -> list:
    """Every fault scenario with every controller, args.jobs in parallel: [(RunResult, the
    check_outputs() of a finished run)] in the order of fault_specs()."""
    if faults_out.exists():
        shutil.rmtree(faults_out)
    specs = fault_specs(faults, args.gains_lpv.resolve(), args.gains_linear.resolve())
    jobs = [(s, command(lpv_sim, s, faults_out / s.stem / s.name, seed=FAULT_SEED)) for s in specs]
    print(
        f"reproduce: robustness: {len(jobs)} fault runs ({len(faults)} scenarios x "
        f"{len(CONTROLLERS)} controllers, seed {FAULT_SEED}), then a campaign of "
        f"{len(CONTROLLERS)} x {args.campaign_seeds} runs",
        flush=True,
    )
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = {
            pool.submit(
                execute,
                s,
                cmd,
                faults_out / s.stem / s.name,
                logs / s.stem / f"{s.name}.log",
                args.timeout,
            ): s
            for s, cmd in jobs
        }
        for fut in concurrent.futures.as_completed(futs):
            r = fut.result()
            run_dir = faults_out / r.spec.stem / r.spec.name
            check = check_outputs(r, run_dir) if r.ok else {}
            bad = {
                k: check[k]
                for k in ("error", "nonfinite_trace", "nonfinite_metrics")
                if check.get(k)
            }
            results.append((r, check))
            tag = "ok    " if r.ok and not bad else "FAILED"
            print(
                f"[fault] {tag} {r.spec.stem}/{r.spec.name}  ({r.wall_time_s:.1f} s)"
                + (f"  {r.error}" if r.error else "")
                + (f"  non-finite outputs: {bad}" if bad else ""),
                flush=True,
            )
    order = {id(s): i for i, s in enumerate(specs)}
    results.sort(key=lambda rc: order[id(rc[0].spec)])
    return results


def _fault_entry(r: RunResult, check: dict, faults_out: Path, logs: Path) -> dict:
    """One fault run of the robustness manifest."""
    if not r.ok:
        error = error_text(r.error, r.stderr)
    else:
        error = check.get("error")  # outputs written but unreadable
    nonfinite = {k: check.get(k) for k in ("nonfinite_trace", "nonfinite_metrics") if check.get(k)}
    return {
        "scenario": r.spec.stem,
        "scenario_file": str(r.spec.scenario),
        "controller": r.spec.name,
        "gains": str(r.spec.gains) if r.spec.gains else None,
        "seed": FAULT_SEED,
        "command": r.command,
        "returncode": r.returncode,
        "wall_time_s": r.wall_time_s,
        "finished": r.ok,
        "ok": error is None and not nonfinite,
        "error": error,
        "nonfinite_trace": check.get("nonfinite_trace", {}),
        "nonfinite_metrics": check.get("nonfinite_metrics", []),
        # Commands and estimates (robustness.OUTPUT_COLUMNS): cells, non-finite ones.
        "rows": check.get("rows"),
        "output_cells": check.get("output_cells"),
        "nonfinite_outputs": check.get("nonfinite_outputs"),
        "run_dir": str(faults_out / r.spec.stem / r.spec.name),
        "log": str(logs / r.spec.stem / f"{r.spec.name}.log"),
    }


def failures(manifest: dict) -> list:
    """One line per failure of the robustness stage (its manifest): fault runs, the campaign,
    the malformed-file corpus."""
    out = [
        f"fault run {e['scenario']}/{e['controller']}: "
        + (
            e["error"]
            or f"non-finite outputs {e['nonfinite_trace'] or ''}{e['nonfinite_metrics'] or ''}"
        )
        + f" (log: {e['log']})"
        for e in manifest["faults"]
        if not e["ok"]
    ]
    camp = manifest["campaign"]
    if not camp["ok"]:
        out.append(
            f"campaign: {camp['error']} ({camp['failed']} of {camp['runs']} "
            f"runs failed; log: {camp['log']})"
        )
    bad_in = manifest["malformed"]
    if not bad_in["skipped"] and not bad_in["ok"]:
        out.append(f"malformed-file corpus: {bad_in['error']} (log: {bad_in['log']})")
    return out


def print_summary(manifest: dict) -> None:
    """The console line of the finished robustness stage."""
    camp, bad_in = manifest["campaign"], manifest["malformed"]
    n_f = len(manifest["faults"])
    files = sum(e["files"] for e in bad_in["loaders"].values())
    print(
        f"reproduce: robustness finished: fault runs {sum(e['ok'] for e in manifest['faults'])}"
        f"/{n_f} ok, non-finite commands/estimates {manifest['nonfinite_outputs']}; "
        f"campaign {camp['runs'] if camp['runs'] is not None else '?'} runs, "
        f"{camp['failed'] if camp['failed'] is not None else '?'} failed; malformed-file "
        + (
            "corpus skipped"
            if bad_in["skipped"]
            else f"corpus {files} files, {'as expected' if bad_in['ok'] else 'FAILED'}"
        )
    )
