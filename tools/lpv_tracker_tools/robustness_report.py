"""The report section "Robustness" (lines of markdown): the table "Faults, bad input and
fuzzing", the totals, the fault-scenario table, the Monte Carlo campaign and the bad-input
tests."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

from . import campaign_stats
from .markdown import cell, count, esc, md_table, number
from .project import REPO
from .robustness import (
    END_WINDOW_S,
    OUTPUT_COLUMNS,
    FaultRun,
    Robustness,
    campaign_spread,
    fault_expectation,
)
from .runs import DEG

#: The bad-input tests, and what they are.
BAD_INPUT_TESTS = (
    (
        "tests/io/test_malformed_corpus.cpp",
        "every loader against the malformed-file corpus (ctest label unit)",
    ),
    ("tests/fuzz", "libFuzzer harnesses of the loaders"),
    ("scripts/fuzz.sh", "builds the harnesses with clang and runs each for a bounded time"),
    (
        "tests/unit/test_robustness.cpp",
        "controller and estimator steps fed random, NaN, inf, huge and zero-dt inputs",
    ),
)


def _fault_cells(r: FaultRun) -> list:
    """finished, non-finite, max |e1|, max |e2|, max Kalman pitch err, re-convergence, push
    recovery, end error."""
    if not r.finished:
        return [f"**no**: {esc(str(r.error))}"] + ["–"] * 7
    bad = []
    if r.scan is not None:
        bad = [f"{c} ({n})" for c, n in r.scan.nonfinite_trace.items()]
        bad += [f"metrics.json {k}" for k in r.scan.nonfinite_metrics]
    m, d = r.metrics, r.derived
    pitch = number(m.get("max_abs_pitch_error_kf"))
    imu_faults = m.get("imu_faults") or 0
    reconv = number(m.get("pitch_reconvergence_time"))
    recovery = number(m.get("recovery_time"))
    return [
        "yes",
        "**" + ", ".join(bad) + "**" if bad else "0",
        cell(d.get("max_abs_e1"), "{:.3g}")
        + (f" (t = {d['max_abs_e1_t']:.1f} s)" if d.get("max_abs_e1") is not None else ""),
        cell(number(m.get("max_abs_e2")), "{:.3g}"),
        "–" if pitch is None else f"{pitch * DEG:.1f}",
        ("never" if reconv is None else f"{reconv:.2f}") if imu_faults else "–",
        ("**not recovered**" if recovery is None else f"{recovery:.2f}")
        if d.get("has_push")
        else "–",
        cell(d.get("end_error"), "{:.3g}"),
    ]


def _bad_input_sentence(rob: Optional[Robustness] = None) -> str:
    found = [(p, what) for p, what in BAD_INPUT_TESTS if (REPO / p).exists()]
    if not found:
        return (
            "Malformed inputs and fuzzing: no corpus test or fuzz harness was found in this "
            "checkout."
        )
    parts = [f"`{p}` ({what})" for p, what in found]
    if rob is not None and rob.malformed_state() in ("ok", "failed"):
        return (
            'This job ran the malformed-file corpus test (table "Faults, bad input and '
            'fuzzing" above), not the fuzzers; the whole test suite (`scripts/test.sh`) '
            "runs all of: " + "; ".join(parts) + "."
        )
    return (
        "Malformed inputs and fuzzing are covered by the test suite (`scripts/test.sh`), "
        "not run by this job: " + "; ".join(parts) + "."
    )


def _malformed_row(rob: Robustness) -> list:
    """[check, measured, verdict] of the malformed-file corpus."""
    name = "malformed files tried / rejected with a named ConfigError"
    state, m = rob.malformed_state(), rob.malformed_info or {}
    if state == "not run":
        return [name, "not run (reproduce.py recorded no malformed-corpus test)", "not run"]
    if state == "skipped":
        return [name, f"skipped: {esc(str(m['skipped']))}", "skipped"]
    loaders = m.get("loaders") or {}
    cells, total, rejected = [], 0, 0
    for lo, e in loaders.items():
        total += int(e.get("malformed") or 0)
        if e.get("expected_outcomes"):
            rejected += int(e.get("malformed") or 0)
            cells.append(f"{lo} {e['malformed']} / {e['malformed']}")
        else:
            why = "; ".join(e.get("failures") or [])[:200] or "its test did not pass"
            cells.append(f"{lo} {e.get('malformed', '?')} / **?** (**failed**: {esc(why)})")
    text = ", ".join(cells) if cells else "no loader"
    text += f": {rejected} / {total}"
    valid = sum(int(e.get("valid") or 0) for e in loaders.values())
    if valid:
        text += f" (plus {valid} valid file(s) that loaded as required)"
    cross = [e for e in loaders.values() if e.get("cross_fed") is not None]
    if cross:
        n_cross = sum(int(e["cross_fed"]) for e in cross)
        ok_cross = all(e.get("cross_fed_rejected") for e in cross)
        text += f"; every file also fed to the other loaders: {n_cross} loads, " + (
            "all ConfigErrors" if ok_cross else "**not all ConfigErrors**"
        )
    binary = Path(m.get("binary") or "?").name
    text += f". `{binary} --gtest_filter={m.get('filter', '?')}`, {m.get('wall_time_s', 0):.1f} s"
    if state == "failed" and m.get("error"):
        text += f"; **{esc(str(m['error']))}**"
    return [name, text, "pass" if state == "ok" else "**FAIL**"]


#: Check column of the fuzzing rows: quoted, not run by this job.
FUZZ_ROW = "fuzzing (scripts/test.sh; not run by this job)"


def _fuzz_rows(rob: Robustness) -> list:
    """[check, measured, verdict]: the latest scripts/fuzz.sh summary, quoted with its file and
    time, then one row per loader; one row when there is none."""
    state = rob.fuzz_state()
    where = f"`{rob.fuzz_file}`" if rob.fuzz_file else "(no path in reproduce.py's manifest)"
    if state == "not run":
        return [
            [
                FUZZ_ROW,
                "not run: fuzzing is part of the test suite (`scripts/test.sh` runs "
                f"`scripts/fuzz.sh`), and there is no fuzz summary {where}",
                "not run",
            ]
        ]
    if state == "unreadable":
        return [
            [
                FUZZ_ROW,
                f"the latest fuzz summary {where} is unreadable: {esc(str(rob.fuzz_error))}",
                "not run",
            ]
        ]
    doc = rob.fuzz
    loaders = doc.get("loaders") or []
    total = sum(int(e.get("executions") or 0) for e in loaders)
    rows = [
        [
            FUZZ_ROW,
            f"quoted from the latest fuzz summary {where} ({rob.fuzz_made}): {count(total)} "
            f"executions, {doc.get('seconds_per_harness', '?')} s per harness, seed "
            f"{doc.get('seed', '?')}, -fsanitize={doc.get('sanitizers', '?')}; status "
            f"{esc(str(doc.get('status', '?')))}",
            "pass" if state == "ok" else "**FAIL**",
        ]
    ]
    for e in loaders:
        ok = e.get("status") == "ok" and not int(e.get("crashes") or 0)
        secs = e.get("seconds")
        took = (
            f"{secs:g} s"
            if isinstance(secs, (int, float))
            else f"{e.get('wall_time_s', 0):.1f} s wall"
        )
        rate = e.get("exec_per_s")
        text = (
            f"{took}, {count(e.get('executions'))} executions"
            + (f" ({count(rate)}/s)" if rate is not None else "")
            + f"; corpus {e.get('seed_corpus_files', '?')} seed files, "
            f"{e.get('new_corpus_files', '?')} new"
        )
        if not ok:
            arts = ", ".join(f"`{a}`" for a in e.get("artifacts") or []) or "none"
            text += f"; **{e.get('status')}** (exit status {e.get('exit_code')}; inputs: {arts})"
        rows.append(
            [f"fuzzing `{e.get('loader')}` loader (quoted)", text, "pass" if ok else "**FAIL**"]
        )
    return rows


def bad_input_table(rob: Robustness) -> list:
    """The table "Faults, bad input and fuzzing" (lines of markdown), from measured figures
    only: what did not run says so."""
    t = rob.totals()
    n_scen = len({r.scenario for r in rob.faults})
    rows = [
        [
            "fault scenarios survived",
            f"{t['survived']} of {t['runs']} runs ({n_scen} scenarios x the controllers)",
            "pass" if t["runs"] and t["survived"] == t["runs"] else "**FAIL**",
        ]
    ]
    rows.append(_malformed_row(rob))
    rows += _fuzz_rows(rob)
    camp_crashes = t["campaign_failed"] - t["campaign_nonfinite"]
    parts = [f"fault runs {t['crashes']}", f"campaign runs {camp_crashes}"]
    crashes = t["crashes"] + camp_crashes
    if t["malformed_crashed"] is None:
        skipped = rob.malformed_state() == "skipped"
        parts.append(f"malformed corpus {'skipped' if skipped else 'not run'}")
    else:
        parts.append(f"malformed-corpus test {int(t['malformed_crashed'])}")
        crashes += int(t["malformed_crashed"])
    parts.append(
        "fuzzing not run by this job"
        + (
            ""
            if t["fuzz_crashes"] is None
            else f" (the quoted summary: {t['fuzz_crashes']} crashing inputs)"
        )
    )
    rows.append(
        [
            "crashes (must be 0)",
            f"{crashes} ({', '.join(parts)})",
            "pass" if crashes == 0 else "**FAIL**",
        ]
    )
    nan_ok = t["nonfinite_outputs"] == 0 and t["nonfinite"] == 0 and t["campaign_nonfinite"] == 0
    rows.append(
        [
            "NaN outputs (must be 0)",
            f"{t['nonfinite_outputs']} non-finite values in the commands and estimates ("
            + ", ".join(OUTPUT_COLUMNS)
            + f") of {t['traces']} fault-run trace.csv files "
            f"({count(t['output_cells'])} cells); fault runs with a non-finite value in any "
            f"column or in metrics.json: {t['nonfinite']}; campaign runs with non-finite metrics: "
            f"{t['campaign_nonfinite']}",
            "pass" if nan_ok else "**FAIL**",
        ]
    )
    return [
        "### Faults, bad input and fuzzing",
        "",
        md_table(["check", "measured", "verdict"], rows),
    ]


def robustness_section(
    rob: Optional[Robustness],
    error: Optional[str],
    figure: Optional[str],
    spread_figure: Optional[str] = None,
) -> list:
    """The report section "Robustness" (lines of markdown)."""
    out = ["", "## Robustness", ""]
    if rob is None:
        out.append(f"Not run ({error})." if error else "Not run (`reproduce.py --no-robustness`).")
        out += ["", _bad_input_sentence()]
        return out
    m = rob.manifest
    if m.get("wall_time_s") is not None:
        extra = "".join(
            f", {label} {m[k]:.1f} s"
            for k, label in (("malformed_wall_time_s", "malformed-file corpus"),)
            if m.get(k) is not None
        )
        out.append(
            f"Wall time of the robustness stage: {m['wall_time_s']:.1f} s (fault scenarios "
            f"{m.get('faults_wall_time_s', math.nan):.1f} s, campaign "
            f"{m.get('campaign_wall_time_s', math.nan):.1f} s{extra}; {m.get('jobs', '?')} in "
            "parallel), apart from the paper simulations above."
        )
        out.append("")
    out += bad_input_table(rob) + [""]
    t = rob.totals()
    verdict = "PASS" if rob.ok else "FAIL"
    out.append(
        f"**Totals ({verdict})**: fault runs survived {t['survived']}/{t['runs']}, crashes "
        f"{t['crashes']}, NaN outputs {t['nonfinite']}; campaign runs ok "
        f"{t['campaign_ok']}/{t['campaign_runs']} (failed {t['campaign_failed']}, of which "
        f"non-finite metrics {t['campaign_nonfinite']})"
        + (f"; **campaign error**: {rob.campaign_error}" if rob.campaign_error else "")
        + "."
    )
    out += [
        "",
        "A run *survived* when lpv_sim finished (exit status 0, `trace.csv` and `metrics.json` "
        "written) and no value in any column of `trace.csv` or in `metrics.json` is NaN or "
        "infinite; a *crash* is a run that did not finish (non-zero exit, signal, timeout or "
        "missing output); a *NaN output* is a finished run with a non-finite value.",
    ]
    out += _fault_scenarios(rob)
    out += ["", "### Monte Carlo campaign", ""]
    out += _campaign(rob, figure, spread_figure)
    out += ["", "### Bad input", "", _bad_input_sentence(rob)]
    return out


def _fault_scenarios(rob: Robustness) -> list:
    """The subsection "Fault scenarios": every fault run's outcome and key metrics."""
    out = [
        "",
        "### Fault scenarios",
        "",
        f"Each `config/scenarios/faults/*.yaml` with each controller (seed "
        f"{rob.manifest.get('fault_seed', 1)}, Kalman pitch, tilt compensation). The expectation "
        "is quoted from the scenario file's comment; `tests/sim/test_faults.cpp` checks it "
        "(against the same run without the fault where it says so). Here: the run's own "
        "metrics. max \\|e1\\| and 'end error' = max(\\|e1\\|, \\|e2\\|) over the last "
        f"{END_WINDOW_S:g} s are taken while the reference runs (v_r0 > 0); 'pitch "
        "re-convergence' (IMU faults) and 'push recovery' (pushes) as in docs/outputs.md; "
        "'non-finite' lists the columns with NaN/inf cells (count). The max Kalman pitch error "
        "is over the whole run: with the paper's q = 0.01 it is dominated by the ramp creases "
        "(about 0.3 rad = 17 deg without any fault), not by the fault itself.",
        "",
    ]
    stops = [r.derived["stop_overshoot_e1"] for r in rob.faults if "stop_overshoot_e1" in r.derived]
    if stops:
        out += [
            f"(After the reference ends, {len(stops)} run(s) go on with v_r0 = 0; the robot "
            f"stops with \\|e1\\| up to {max(stops):.3g} m, not counted in the table.)",
            "",
        ]
    header = [
        "scenario",
        "expectation (quoted from the YAML)",
        "controller",
        "finished",
        "non-finite values",
        "max \\|e1\\| [m] (when)",
        "max \\|e2\\| [m]",
        "max Kalman pitch error [deg]",
        "pitch re-convergence [s]",
        "push recovery [s]",
        "end error [m]",
    ]
    rows, last = [], None
    for r in rob.faults:
        first = r.scenario != last
        last = r.scenario
        expect = ""
        if first:
            _, e = fault_expectation(r.scenario_file) if r.scenario_file else (None, None)
            expect = esc(e) if e else "(no expectation stated in the file)"
        rows.append([f"`{r.scenario}`" if first else "", expect, r.controller] + _fault_cells(r))
    out.append(md_table(header, rows) if rows else "No fault run found.")
    failed = [r for r in rob.faults if not r.survived]
    if failed:
        out += ["", "Did not survive:", ""]
        for r in failed:
            why = (
                r.error
                if not r.finished
                else (
                    "non-finite values: "
                    + ", ".join(f"{c} ({n})" for c, n in r.scan.nonfinite_trace.items())
                    + (
                        " metrics.json " + ", ".join(r.scan.nonfinite_metrics)
                        if r.scan.nonfinite_metrics
                        else ""
                    )
                )
            )
            out.append(f"* **{r.scenario}/{r.controller}**: {esc(str(why))}")
    return out


def _campaign(rob: Robustness, figure: Optional[str], spread_figure: Optional[str]) -> list:
    """The subsection "Monte Carlo campaign" (without its heading)."""
    camp = rob.campaign
    if camp is None:
        return [f"**Not available**: {rob.campaign_error}."]
    meta = camp.get("meta") or {}
    ctrls = camp.get("controllers") or {}
    summary_md = Path(rob.manifest.get("campaign", {}).get("out") or rob.path / "campaign")
    out = [
        f"`tools/lpv_campaign.py` on `{meta.get('scenario', '?')}`, seeds "
        f"{meta.get('seeds', '?')}, controllers {', '.join(ctrls)} (default gains, Kalman "
        f"pitch, tilt compensation); perturbations: {meta.get('perturbations') or 'none'}. "
        f"The seed changes the IMU noise. ODE step: {campaign_stats.physics_step(meta)} (the "
        "paper stage keeps its scenarios' rates.physics_dt; docs/experiments.md \"The "
        f"campaigns' ODE step\"). Its full output: `{summary_md / 'summary.md'}`."
    ]
    out += [
        "",
        md_table(
            ["controller", "runs", "ok", "failed"],
            [[c, e["runs"], e["ok"], e["failed"]] for c, e in ctrls.items()],
        ),
    ]
    out += _campaign_distributions(ctrls)
    fails = [(c, f) for c, e in ctrls.items() for f in e.get("failures") or []]
    if fails:
        out += ["", "Failed campaign runs:", ""]
        out += [f"* {c} seed {f.get('seed')}: {esc(str(f.get('error')))}" for c, f in fails]
    spread = campaign_spread(camp)
    if spread:
        label = {k: campaign_stats.METRICS[k][0].replace("\\", "") for k in campaign_stats.METRICS}
        worst = max((abs(v), k, c) for k, d in spread.items() for c, vs in d.items() for v in vs)
        out += [
            "",
            "Over the seeds, each of the plotted metrics ("
            + ", ".join(label[k] for k in spread)
            + f") stays within {worst[0]:.2g} % of its controller's median (largest: "
            f"{label[worst[1]]}, {worst[2]}); the "
            "differences between the controllers are what the first figure shows.",
        ]
    if figure:
        title = f"Campaign on {meta.get('scenario', '?')}, seeds {meta.get('seeds', '?')}"
        out += [
            "",
            f"![{title}]({figure})",
            "",
            f"*{title} (lpv_campaign's summary.png): absolute values; box = quartiles, "
            "whiskers = 5th-95th percentile.*",
        ]
    if spread_figure:
        title = "Campaign: spread relative to each controller's median"
        out += ["", f"![{title}]({spread_figure})", "", f"*{title} [%].*"]
    return out


def _campaign_distributions(ctrls: dict) -> list:
    """The campaign's median / 95th percentile / worst of every metric per controller, and the
    metrics that are null in every run."""
    out = []
    rows, skipped = [], []
    fmt = campaign_stats.fmt
    for key, (label, unit) in campaign_stats.METRICS.items():
        cells = [(c, (e.get("metrics") or {}).get(key) or {}) for c, e in ctrls.items()]
        if not any(x.get("n") for _, x in cells):
            skipped.append(label)
            continue
        for c, x in cells:
            rows.append(
                [
                    f"{label} [{unit}]",
                    c,
                    x.get("n", 0),
                    x.get("missing", 0),
                    fmt(x.get("median")),
                    fmt(x.get("p95")),
                    fmt(x.get("worst")),
                ]
            )
    out += [
        "",
        "Distribution over the successful runs (lower is better; 'null' counts runs "
        "whose metric is null, e.g. no recovery within the run):",
        "",
    ]
    out.append(md_table(["metric", "controller", "n", "null", "median", "95th pct", "worst"], rows))
    if skipped:
        out += [
            "",
            "Null in every run here (no such event in the scenario): "
            + ", ".join(s.replace("\\", "") for s in skipped)
            + ".",
        ]
    return out
