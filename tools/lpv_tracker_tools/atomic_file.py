"""Atomic output files for every tool: the data goes to a temporary file in the target's
directory, which then replaces the target (os.replace), so that a reader never sees a partial
file and a failure leaves the old one in place. New files get the usual mode (0666 & ~umask),
not mkstemp's 0600."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import IO, Iterator, Union

PathLike = Union[str, os.PathLike]


def _file_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()  # read once: os.umask is process-wide and not thread-safe


@contextlib.contextmanager
def atomic_output(path: PathLike, binary: bool = False, durable: bool = False) -> Iterator[IO]:
    """An open file (UTF-8 text, or bytes) that replaces `path` when the block ends without an
    exception; its directory is created. durable: fsync before the rename (a gain file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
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
