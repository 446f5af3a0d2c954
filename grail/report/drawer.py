"""Where a run's figures are drawn: in one worker process beside the run, or in the caller's process.

A run's figures cost seconds of matplotlib work (laying out, rasterizing, PNG encoding) that no
stage waits for: only the report and the tracker read the files, at the end. The pipeline
therefore hands each figure to a :class:`FigureDrawer` with ``background=True``: a child Python
process (:mod:`grail.infra.child_python`, running this module's :func:`serve`; two where children are
forked from a server) draws it on the other core while the stages go on, and
:meth:`FigureDrawer.finish` waits for all of them before the report is written. The run's own
process never imports matplotlib.

Jobs travel as length-prefixed pickles of ``(function, args, kwargs)`` on the child's stdin; a
sender thread writes them, so a large argument never blocks the stage that draws. The child
answers each with ``("ok", path)`` or ``("error", exception)`` on its stdout, in order. Library
code that calls a stage function directly gets :data:`INLINE`, which draws at once.

A figure function takes its output file as the keyword ``path`` and returns it; it must be a
module-level function (or a method of a picklable object) so that it can be sent to the child.
"""

from __future__ import annotations

import os
import pickle
import queue
import struct
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import IO, Any, Callable

from grail.infra.child_python import start_python_child
from grail.errors import GrailError

FigureFunction = Callable[..., Path]
_LENGTH = struct.Struct(">I")
_IDLE: list["_Worker"] = []  # children kept by a run for the next run of its process
MAX_WORKERS = min(2, os.cpu_count() or 1)


def _write_frame(stream: IO[bytes], payload: bytes) -> None:
    stream.write(_LENGTH.pack(len(payload)) + payload)
    stream.flush()


def _read_frame(stream: IO[bytes]) -> bytes | None:
    """One frame, or None at the end of the stream."""
    head = stream.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (length,) = _LENGTH.unpack(head)
    body = stream.read(length)
    return body if len(body) == length else None


def _children_are_forked() -> bool:
    """Whether a child Python is forked from a server that has matplotlib imported (milliseconds),
    not started fresh (an import of matplotlib: about a second of CPU, on a core the run needs)."""
    from grail.infra import child_python

    return child_python.start_child is not child_python._start_fresh


class _Worker:
    """One figure process: its job queue with the thread that sends it, and how many answers it owes."""

    def __init__(self) -> None:
        self.stderr = tempfile.TemporaryFile()  # the child's last words, if it dies
        self.child = start_python_child("grail.report.drawer:serve", self.stderr)
        self.jobs: queue.SimpleQueue[bytes | None] = queue.SimpleQueue()
        self.owed = 0
        threading.Thread(target=_send, args=(self.jobs, self.child.stdin), name="figures", daemon=True).start()

    def stop(self, kill: bool) -> None:
        self.jobs.put(None)  # the sender closes the child's stdin: the child ends when it has read everything
        if kill:
            self.child.kill()  # figures not yet drawn are dropped; a file is never half written (save_figure renames)
        try:
            self.child.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.child.kill()
            self.child.wait()
        assert self.child.stdout is not None
        self.child.stdout.close()
        self.stderr.close()

    def last_words(self) -> str:
        self.stderr.seek(0)
        lines = self.stderr.read().decode(errors="replace").strip().splitlines()
        return lines[-1] if lines else "no output"


class FigureDrawer:
    """Draws figures at once (``background=False``) or in child processes, collected by :meth:`finish`.

    One child, or, where children are forked from a server (:mod:`grail.server.daemon`), a second one as
    soon as a figure is handed over while the first still owes one: the figures that come at the
    end of a stage are then drawn side by side on the two cores, not one after the other while the
    run waits for them."""

    def __init__(self, background: bool = False, enabled: bool = True) -> None:
        self.background = background
        self.enabled = enabled  # False (``figures=false``): nothing is drawn, no child is started
        self._workers: list[_Worker] = []
        self._pending: list[tuple[Path, _Worker]] = []

    def start(self) -> None:
        """Start a child now (it imports matplotlib meanwhile), or take those the last run of this
        process kept (:meth:`close` with ``keep``); a no-op for the inline drawer."""
        if not self.background or not self.enabled or self._workers:
            return
        while _IDLE:
            worker = _IDLE.pop()
            if worker.child.poll() is None:
                self._workers.append(worker)
            else:
                worker.stderr.close()
        if not self._workers:
            self._workers.append(_Worker())

    @property
    def child_pid(self) -> int | None:
        """The pid of the (first) process drawing this drawer's figures, once started (for tools and tests)."""
        return self._workers[0].child.pid if self._workers else None

    def draw(self, function: FigureFunction, *args: Any, path: Path, **kwargs: Any) -> Path | None:
        """Draw ``function(*args, path=path, **kwargs)``; returns ``path`` (written by :meth:`finish` at the
        latest), or None from a drawer that draws nothing."""
        if not self.enabled:
            return None
        if not self.background:
            return Path(function(*args, path=path, **kwargs))
        self.start()
        worker = min(self._workers, key=lambda w: w.owed)
        if worker.owed and len(self._workers) < MAX_WORKERS and _children_are_forked():
            worker = _Worker()
            self._workers.append(worker)
        worker.jobs.put(pickle.dumps((function, args, {**kwargs, "path": path}), protocol=pickle.HIGHEST_PROTOCOL))
        worker.owed += 1
        self._pending.append((Path(path), worker))
        return Path(path)

    def draw_into(self, files: dict[str, Path], key: str, function: FigureFunction, *args: Any, path: Path,
                  **kwargs: Any) -> None:
        """:meth:`draw`, and ``files[key] = path`` for a figure that is drawn: a stage's ``files`` then
        lists only files that exist (none for its figures under ``figures=false``)."""
        drawn = self.draw(function, *args, path=path, **kwargs)
        if drawn is not None:
            files[key] = drawn

    def finish(self) -> None:
        """Wait for every figure handed over so far; a figure that failed raises its error here."""
        pending, self._pending = self._pending, []
        for path, worker in pending:
            assert worker.child.stdout is not None
            reply = _read_frame(worker.child.stdout)
            if reply is None:
                raise GrailError(f"the figure process died while drawing {path.name}: {worker.last_words()}")
            worker.owed -= 1
            status, value = pickle.loads(reply)
            if status == "error":
                raise value

    def close(self, keep: bool = False) -> None:
        """Stop the children: after the figures handed over (:meth:`finish` called), or at once (a
        run that failed). With ``keep`` (a multirun job: this process may run another) children
        with nothing pending are left for this process's next drawer, their matplotlib imported."""
        workers, self._workers = self._workers, []
        if keep and not self._pending and all(w.child.poll() is None for w in workers):
            _IDLE.extend(workers)
            return
        for worker in workers:
            worker.stop(kill=bool(self._pending))
        self._pending = []


def _send(jobs: "queue.SimpleQueue[bytes | None]", stdin: IO[bytes]) -> None:
    """The sender thread of one child: write each job to it, close its stdin at the end (or when it died)."""
    try:
        while (job := jobs.get()) is not None:
            _write_frame(stdin, job)
    except (BrokenPipeError, OSError):
        pass  # the child died: finish() says so, with its last words
    finally:
        try:
            stdin.close()
        except OSError:
            pass


def serve() -> None:
    """The child: draw each job read from stdin, answer each on stdout, end at the end of stdin."""
    import grail.report.figures  # noqa: F401  # matplotlib, while the first job is on its way
    from grail.infra.startup import start_up_over

    start_up_over()

    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    while (job := _read_frame(stdin)) is not None:
        try:
            function, args, kwargs = pickle.loads(job)
            reply = ("ok", function(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001  # any figure's error goes back to the run, which raises it
            reply = ("error", exc)
        try:
            payload = pickle.dumps(reply)
        except Exception:  # noqa: BLE001  # an exception that cannot be pickled: its text still travels
            payload = pickle.dumps(("error", RuntimeError(f"{type(reply[1]).__name__}: {reply[1]}")))
        _write_frame(stdout, payload)
    stdout.flush()
    os._exit(0)  # every figure is written and answered: skip the teardown of matplotlib (most of a second)


INLINE = FigureDrawer()
"""The drawer of code outside a pipeline run: each figure is drawn when asked for."""
