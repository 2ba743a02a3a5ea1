"""bounded_file: the one reader of a user-given file in lpv_tracker_tools (regular files only,
at most a limit; a FIFO is refused without blocking)."""

import os

import pytest

from lpv_tracker_tools import bounded_file
from lpv_tracker_tools.cli import UserError


def refused(fn, path, *args) -> str:
    with pytest.raises(UserError) as err:
        fn(path, *args)
    assert str(err.value).startswith(f"{path}: "), str(err.value)
    return str(err.value)


def test_refuses_what_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # no writer: an open without O_NONBLOCK would block forever
    assert "is a FIFO, not a regular file" in refused(bounded_file.read_text, fifo, 100)
    assert "is a character device" in refused(bounded_file.read_bytes, "/dev/zero", 100)
    assert "is a directory" in refused(bounded_file.read_json, tmp_path)
    assert "No such file" in refused(bounded_file.read_yaml, tmp_path / "missing.yaml")
    assert "is a FIFO" in refused(bounded_file.check_regular, fifo)


def test_the_size_limit_and_the_content(tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as f:
        f.truncate(bounded_file.MAX_RECORDING_BYTES + 1)  # sparse
    msg = refused(bounded_file.read_text, big, bounded_file.MAX_RECORDING_BYTES)
    assert f"more than the {bounded_file.MAX_RECORDING_BYTES}-byte limit" in msg
    ok = tmp_path / "ok.json"
    ok.write_text('{"a": [1, 2]}')
    assert bounded_file.read_json(ok) == {"a": [1, 2]}
    assert bounded_file.read_bytes(ok, len('{"a": [1, 2]}')) == b'{"a": [1, 2]}'
    assert "more than the 5-byte limit" in refused(bounded_file.read_bytes, ok, 5)
    (tmp_path / "bin").write_bytes(b"ab\xff\xfe")
    assert "not UTF-8 text (byte 2: 0xff)" in refused(bounded_file.read_text, tmp_path / "bin", 99)
    (tmp_path / "bad.json").write_text("{")
    assert "not valid JSON: line 1" in refused(bounded_file.read_json, tmp_path / "bad.json")
    (tmp_path / "bad.yaml").write_text("a: [1\n")
    assert "not valid YAML: line" in refused(bounded_file.read_yaml, tmp_path / "bad.yaml")
