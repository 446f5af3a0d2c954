"""Where a run's figures are drawn: in one worker process beside the run, or in the caller's process.

A run's figures cost seconds of matplotlib work (laying out, rasterizing, PNG encoding) that no
stage waits for: only the report and the tracker read the files, at the end. The pipeline
therefore hands each figure to a :class:`FigureDrawer` with ``background=True``: a worker
process (spawned, so it shares no threads or simulator state with the run) draws it on the other
core while the stages go on, and :meth:`FigureDrawer.finish` waits for all of them before the
report is written. The run's own process never imports matplotlib. Library code that calls a
stage function directly gets the inline drawer, which draws at once, as a plain call would.

A figure function takes its output file as the keyword ``path`` and returns it; it must be a
module-level function (or a method of a picklable object) so that it can be sent to the worker.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, Callable

from grail.errors import GrailError

FigureFunction = Callable[..., Path]


def _warm_up() -> None:
    """Run in the worker first: import matplotlib and the figure helpers while the run computes."""
    import grail.report.figures  # noqa: F401


class FigureDrawer:
    """Draws figures at once (``background=False``) or in one worker process, collected by :meth:`finish`."""

    def __init__(self, background: bool = False) -> None:
        self.background = background
        self._pool: ProcessPoolExecutor | None = None
        self._pending: list[tuple[Path, Future]] = []

    def start(self) -> None:
        """Start the worker now (it imports matplotlib meanwhile); a no-op for the inline drawer."""
        if self.background and self._pool is None:
            self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
            self._pool.submit(_warm_up)

    def draw(self, function: FigureFunction, *args: Any, path: Path, **kwargs: Any) -> Path:
        """Draw ``function(*args, path=path, **kwargs)``; returns ``path`` (written by :meth:`finish` at the latest)."""
        if not self.background:
            return Path(function(*args, path=path, **kwargs))
        self.start()
        assert self._pool is not None
        self._pending.append((Path(path), self._pool.submit(function, *args, path=path, **kwargs)))
        return Path(path)

    def finish(self) -> None:
        """Wait for every figure handed over so far; a figure that failed raises here."""
        pending, self._pending = self._pending, []
        for path, future in pending:
            try:
                future.result()
            except BrokenProcessPool:
                raise GrailError(f"the figure worker process died while drawing {path.name}") from None

    def close(self) -> None:
        """Stop the worker; figures not yet drawn are dropped (call :meth:`finish` first to keep them)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._pending = []


INLINE = FigureDrawer()
"""The drawer of code outside a pipeline run: each figure is drawn when asked for."""
