"""The exit codes of every lpv-* command and the one way a user's mistake ends a command.

Exit codes (docs/tools.md):
  0  done (and, where the tool checks something, it passed)
  1  a check failed: verification, a run, a comparison (the command ran as asked)
  2  the user's mistake: bad arguments, or an input or output file that cannot be used (missing,
     a directory, a FIFO or device, too large, not the expected format, not writable)
  3, 4  tool-specific (lpv-synth: infeasible / solver failure; lpv-bag-to-imu-csv: no such topic)

A user's mistake is one line on stderr, `PROG: error: FILE: reason`, never a traceback: the
reading and writing helpers raise UserError (or let an OSError naming its file through), and
`user_errors(PROG)` around a main turns either into that line and exit 2. Other exceptions are
bugs and keep their traceback.
"""

from __future__ import annotations

import functools
import sys
from typing import Callable, Optional, Sequence

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


class UserError(Exception):
    """A mistake in the user's input or output; str() is "FILE: reason" (or "FILE: KEY:
    reason")."""


def file_error(path, reason: str) -> UserError:
    return UserError(f"{path}: {reason}")


def describe_os_error(exc: OSError) -> str:
    """ "FILE: reason" of an OSError (its strerror, e.g. "Permission denied")."""
    reason = exc.strerror or str(exc)
    return f"{exc.filename}: {reason}" if exc.filename is not None else reason


def user_errors(prog: str) -> Callable:
    """Decorator of a `main(argv=None) -> int`: a UserError, or an OSError that names a file,
    becomes `PROG: error: FILE: reason` on stderr and exit status 2."""

    def wrap(main: Callable[[Optional[Sequence[str]]], int]) -> Callable:
        @functools.wraps(main)
        def run(argv: Optional[Sequence[str]] = None) -> int:
            try:
                return main(argv)
            except UserError as exc:
                message = str(exc)
            except OSError as exc:
                if exc.filename is None:
                    raise
                message = describe_os_error(exc)
            print(f"{prog}: error: {message}", file=sys.stderr)
            return EXIT_USAGE

        return run

    return wrap
