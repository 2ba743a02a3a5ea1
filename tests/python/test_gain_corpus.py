"""The Python gain-file loader against the C++ loader's corpus: tests/fuzz/corpus/gain/ (written
by tests/fuzz/make_corpus.py, read by tests/io/test_malformed_corpus.cpp). Each file's first line
names the outcome: "# expect: ok" loads, "# expect: KEY" is a GainFileError on KEY (its message
starts with "FILE: KEY: "), "# expect: (file)" (or a zero-byte file) one about the whole file.
gain_file.load_verified is the Python side of load_gain_file (parse, then re-verification)."""

from pathlib import Path

import pytest

from lpv_tracker_tools import gain_file

CORPUS = Path(__file__).resolve().parents[2] / "tests" / "fuzz" / "corpus" / "gain"
FILES = sorted(p for p in CORPUS.iterdir() if p.is_file())


def expected(path: Path) -> str:
    first = path.read_bytes().split(b"\n", 1)[0].decode("latin-1")
    tag = "# expect: "
    if first.startswith(tag):
        return first[len(tag) :]
    assert path.stat().st_size == 0, f"{path}: no '# expect: ' first line"
    return "(file)"


def test_the_corpus_is_there():
    names = {p.stem for p in FILES}
    assert len(FILES) > 40
    assert {
        "ok_paper",
        "duplicate_region_key",
        "ok_tag_str_number",
        "ok_exponent_without_dot",
    } <= names


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_python_loader_agrees_with_the_corpus(path):
    expect = expected(path)
    if expect == "ok":
        gain_file.load_verified(str(path))
        return
    with pytest.raises(gain_file.GainFileError) as err:
        gain_file.load_verified(str(path))
    key = "" if expect == "(file)" else expect
    assert err.value.path == str(path)
    assert err.value.key == key, str(err.value)
    assert err.value.reason
    assert str(err.value).startswith(f"{path}: {key + ': ' if key else ''}")


def test_yaml_cpp_scalar_rules(tmp_path):
    """What differs from PyYAML's YAML 1.1 constructors: a quoted number is a string, an explicit
    !!str still converts, 1e300 needs no dot, a non-string scalar is a string's text, 010 is an
    octal integer, a later duplicate is an error rather than a silent override."""
    base = (CORPUS / "ok_paper.yaml").read_text()

    def load(old, new):
        assert old in base
        f = tmp_path / "g.yaml"
        f.write_text(base.replace(old, new, 1))
        return gain_file.load(str(f))

    assert load("p_max: 0.5", "p_max: !!str 0.5").p_max == 0.5
    assert load("p_max: 0.5", "p_max: 5e-1").p_max == 0.5
    assert load('source: "published"', "source: 12").source == "12"
    assert load("n_p: 101", "n_p: 0145").verification["n_p"] == 101
    assert load("n_p: 101", "n_p: 0x65").verification["n_p"] == 101
    for old, new, key in (
        ("p_max: 0.5", "p_max: '0.5'", "p_max"),
        ("p_max: 0.5", "p_max: 1_000", "p_max"),
        ("p_max: 0.5", "p_max: 0.5\np_max: 0.6", "p_max"),
        ("n_p: 101", "n_p: 1e2", "verification.n_p"),
        ("n_p: 101", "n_p: 08", "verification.n_p"),
    ):
        with pytest.raises(gain_file.GainFileError) as err:
            load(old, new)
        assert err.value.key == key, (new, str(err.value))


def test_refuses_what_cannot_be_read_naming_the_file(tmp_path):
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:
        f.truncate(2 << 20)  # sparse: 2 MiB of nothing, over the 1 MiB limit
    for path, reason in (
        (big, "more than the 1048576-byte limit"),
        (tmp_path, "is a directory"),
        ("/dev/zero", "is a character device"),
    ):
        with pytest.raises(gain_file.GainFileError) as err:
            gain_file.load(str(path))
        assert str(err.value).startswith(f"{path}: ") and reason in str(err.value)
