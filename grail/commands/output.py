"""Standard output that outlives its reader: ``grail ... | head`` ends without a BrokenPipeError.

Python ignores SIGPIPE, so a write after the reader has gone raises, from a ``print`` or from a
log handler, in the middle of a run. Here the first such write points the descriptor at
``/dev/null`` instead: the command goes on to its end (a run still writes its folder and its
MLflow record) and says nothing more on the closed pipe.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any, TextIO


class PipeSafe:
    """A text stream whose writes to a pipe nobody reads any more go nowhere instead of raising."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._reader_gone()
            return len(text)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._reader_gone()

    def _reader_gone(self) -> None:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, self._stream.fileno())
        finally:
            os.close(devnull)
        with contextlib.suppress(OSError):
            self._stream.flush()  # what was buffered goes to /dev/null now

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextlib.contextmanager
def pipe_safe_stdout() -> Iterator[None]:
    """``sys.stdout`` and ``sys.stderr`` guarded while a command runs (``2>&1 | head`` too); log
    handlers made meanwhile write through the guards."""
    real = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = (_guarded(real[0]), _guarded(real[1]))  # type: ignore[assignment]
    try:
        yield
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):
                stream.flush()
        sys.stdout, sys.stderr = real


def _guarded(stream: TextIO | None) -> Any:
    if stream is None or isinstance(stream, PipeSafe):
        return stream
    try:
        stream.fileno()
    except (AttributeError, OSError, ValueError):  # not a file (a test's StringIO): nothing to guard
        return stream
    return PipeSafe(stream)
