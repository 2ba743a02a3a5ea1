"""Reading a user-given file with bounded work, as the C++ loaders do
(include/lpv_tracker/io/bounded_file.hpp): only a regular file (never a FIFO, a device such as
/dev/zero, or a directory, which would block or never end) of at most a documented size. The
file is opened without blocking (O_NONBLOCK, then its descriptor's type is checked), so a FIFO
is refused, not waited on. Every refusal is a UserError "FILE: reason" (cli.py).

Limits [bytes] (docs/tools.md):
  MAX_CONFIG_BYTES     1 MiB    YAML configs: gain, scenario, robot, calibration files (the C++
                                kMaxConfigFileBytes)
  MAX_RECORDING_BYTES  256 MiB  imu.csv and trace.csv (the C++ kMaxRecordingFileBytes: about 9 h
                                of imu.csv at 100 Hz, 1.5 h of trace.csv at 100 Hz)
  MAX_JSON_BYTES       16 MiB   metrics.json, summaries, manifests, stats files (a run's
                                metrics.json is about 2 KB)
Rosbags are read by rosbag through its index, in pieces: check_regular() only refuses what is
not a regular file.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import struct
from typing import Any, Iterator

from .cli import UserError, file_error

MAX_CONFIG_BYTES = 1 << 20
MAX_RECORDING_BYTES = 256 << 20
MAX_JSON_BYTES = 16 << 20


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _refuse_non_regular(path, mode: int) -> None:
    if not stat.S_ISREG(mode):
        raise file_error(path, f"is {_kind(mode)}, not a regular file")


def check_regular(path) -> None:
    """Refuses (UserError) a path that is missing or not a regular file, without opening it."""
    try:
        st = os.stat(path)
    except OSError as exc:
        raise file_error(path, f"cannot open the file: {exc.strerror}") from None
    _refuse_non_regular(path, st.st_mode)


def _over(path, size: int, limit: int) -> UserError:
    return file_error(path, f"is {size} bytes, more than the {limit}-byte limit")


def read_bytes(path, limit: int) -> bytes:
    """The whole content of `path`, a regular file of at most `limit` bytes."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise file_error(path, f"cannot open the file: {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        _refuse_non_regular(path, st.st_mode)
        if st.st_size > limit:
            raise _over(path, st.st_size, limit)
        chunks, got = [], 0
        while True:  # until end of file; a file that grows while being read stops at the limit
            chunk = os.read(fd, min(1 << 20, limit + 1 - got))
            if not chunk:
                break
            chunks.append(chunk)
            got += len(chunk)
            if got > limit:
                raise _over(path, got, limit)
        return b"".join(chunks)
    except OSError as exc:
        raise file_error(path, f"cannot read the file: {exc.strerror}") from None
    finally:
        os.close(fd)


def read_text(path, limit: int) -> str:
    """read_bytes() as UTF-8 text; a binary file is refused naming the first bad byte."""
    data = read_bytes(path, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        byte = f"byte {exc.start}: {data[exc.start]:#04x}"
        raise file_error(path, f"not UTF-8 text ({byte})") from None


def read_json(path, limit: int = MAX_JSON_BYTES) -> Any:
    """The JSON document in `path` (at most `limit` bytes)."""
    text = read_text(path, limit)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise file_error(path, f"not valid JSON: line {exc.lineno}, column {exc.colno}: {exc.msg}")


def read_yaml(path, limit: int = MAX_CONFIG_BYTES) -> Any:
    """The YAML document in `path` (at most `limit` bytes), by yaml.safe_load."""
    import yaml

    text = read_text(path, limit)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise file_error(path, describe_yaml_error(exc)) from None


def describe_yaml_error(exc) -> str:
    """ "not valid YAML: line L, column C: problem" of a yaml.YAMLError."""
    mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None)
    if mark is None or problem is None:
        return f"not valid YAML: {str(exc).splitlines()[0]}"
    return f"not valid YAML: line {mark.line + 1}, column {mark.column + 1}: {problem}"


@contextlib.contextmanager
def open_bag(path) -> Iterator:
    """rosbag.Bag(path) for reading, after check_regular(path); what rosbag raises on a file that
    is not a bag, a truncated or unindexed bag, inside the block too, is a UserError
    "PATH: cannot read the bag: reason". Needs the rosbag module (Debian's python3-rosbag)."""
    import rosbag

    check_regular(path)
    try:
        with rosbag.Bag(str(path), "r") as bag:
            yield bag
    except (rosbag.ROSBagException, UnicodeDecodeError, struct.error, EOFError) as exc:
        raise file_error(path, f"cannot read the bag: {exc}") from None
    except OSError as exc:
        raise file_error(path, f"cannot read the bag: {exc.strerror or exc}") from None
