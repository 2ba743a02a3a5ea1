"""Atomic output files for every tool: the data goes to a temporary file in the target's
directory, which then replaces the target (os.replace), so that a reader never sees a partial
file and a failure leaves the old one in place. New files get the usual mode (0666 & ~umask),
not mkstemp's 0600."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import IO, Iterator, Optional, Union

from .cli import file_error

PathLike = Union[str, os.PathLike]


def _file_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()  # read once: os.umask is process-wide and not thread-safe


@contextlib.contextmanager
def atomic_output(path: PathLike, binary: bool = False, durable: bool = False) -> Iterator[IO]:
    """An open file (UTF-8 text, or bytes) that replaces `path` when the block ends without an
    exception; its directory is created. durable: fsync before the rename (a gain file).
    A target that cannot be written (its directory cannot be made, is not writable, the target is
    a directory) is a UserError "PATH: cannot write: reason"."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise file_error(path, f"cannot write: {exc.strerror}") from None
    try:
        os.fchmod(fd, _FILE_MODE)
        with os.fdopen(
            fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})
        ) as f:
            yield f
            if durable:
                f.flush()
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text_atomically(path: PathLike, text: str, durable: bool = False) -> None:
    with atomic_output(path, durable=durable) as f:
        f.write(text)


def write_bytes_atomically(path: PathLike, data: bytes) -> None:
    with atomic_output(path, binary=True) as f:
        f.write(data)


def output_dir_problem(path: PathLike) -> Optional[str]:
    """Why `path` cannot be (made into) a writable directory, as "PATH: cannot write: reason",
    without creating anything; None when it can."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        return f"{p}: cannot write: not a directory"
    probe = p
    while not probe.exists():  # the nearest existing ancestor must be a writable directory
        probe = probe.parent
    if not probe.is_dir():
        return f"{p}: cannot write: {probe} is not a directory"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"{p}: cannot write: {probe} is not writable"
    return None
