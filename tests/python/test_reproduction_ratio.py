"""bench/reproduction_ratio.py: the alternation, the ratio it reports and its errors, with the
reproductions and the base's build faked (the real ones take minutes)."""

import importlib.util
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def load_script():
    spec = importlib.util.spec_from_file_location(
        "reproduction_ratio", REPO / "bench" / "reproduction_ratio.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def rr(tmp_path, monkeypatch):
    """The script with ROOT a tree that looks built, the base's build faked."""
    mod = load_script()
    root = tmp_path / "tree"
    for f in ("build/src/apps/lpv_sim", ".venv/bin/python"):
        (root / f).parent.mkdir(parents=True, exist_ok=True)
        (root / f).write_text("")
    monkeypatch.setattr(mod, "ROOT", root)
    monkeypatch.setattr(mod, "build_base", lambda commit, work: tmp_path / "base")
    return mod, root, tmp_path


def test_pairs_alternate_and_the_median_ratio_is_reported(rr, monkeypatch, capsys):
    mod, root, tmp = rr
    calls = []
    walls = iter([10.0, 5.0, 6.0, 10.0, 10.0, 7.0])  # ratios 0.5, 0.6, 0.7

    def fake(tree, python, out):
        calls.append("this" if tree == root else "base")
        return next(walls), 1.0, 0

    monkeypatch.setattr(mod, "timed_reproduction", fake)
    assert mod.main(["--pairs", "3", "--work", str(tmp / "w")]) == 0
    assert calls == ["base", "this", "this", "base", "base", "this"]
    out = capsys.readouterr().out
    assert "ratio 0.500" in out and "ratio 0.600" in out and "ratio 0.700" in out
    assert "median ratio 0.600 over 3 pairs" in out
    assert "1 of 3 pairs at or below it" in out  # only 0.5 <= 7 / 12.8


def test_a_failed_run_is_exit_1_and_named(rr, monkeypatch, capsys):
    mod, root, tmp = rr
    monkeypatch.setattr(
        mod, "timed_reproduction", lambda t, p, o: (1.0, 1.0, 1 if t == root else 0)
    )
    assert mod.main(["--pairs", "1", "--work", str(tmp / "w")]) == 1
    assert "a run failed" in capsys.readouterr().out


def test_a_base_that_does_not_build_is_one_error_line(rr, monkeypatch, capsys):
    mod, root, tmp = rr

    def no_base(commit, work):
        raise subprocess.CalledProcessError(128, ["git", "archive", commit])

    monkeypatch.setattr(mod, "build_base", no_base)
    assert mod.main(["--base", "nosuchcommit", "--work", str(tmp / "w")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("reproduction_ratio: error: git archive nosuchcommit failed (128)")


def test_usage_errors_exit_2(tmp_path, monkeypatch, capsys):
    mod = load_script()
    monkeypatch.setattr(mod, "ROOT", tmp_path)  # nothing built there
    with pytest.raises(SystemExit) as e:
        mod.main(["--pairs", "1"])
    assert e.value.code == 2
    assert "run scripts/setup.sh first" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        mod.main(["--pairs", "0"])
    assert e.value.code == 2
    assert "--pairs must be >= 1" in capsys.readouterr().err
