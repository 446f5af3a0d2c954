"""Fast Downward's two components, called directly: the translator in long-lived workers, the search binary.

The driver script (``fast-downward.py``) starts a fresh Python for the translator on every call,
which costs more than translating and searching a 10x10 maze. Here each planner thread borrows a
translator worker (:mod:`grail.pddl.translate_worker`, a separate process with the memory limit
as its address-space limit), which translates and then runs the search binary on the SAS file
(:func:`search`, with CPU-time and memory limits set on it by the operating system): one round
trip per problem, and the search is forked from the small worker, not from GRAIL's large process.
A remembered or reduced task (:func:`without_operators`) is written by GRAIL and searched by a
worker too (:meth:`TranslatorPool.search`). Exit codes are the driver's, so
:func:`grail.pddl.fast_downward._result` reads them as before.

:func:`without_operators` removes a rule's ground operators from a translated task: planning that
task is planning with the rule removed from the domain (the translator only ever drops what no
operator can reach), so the sensitivity analysis translates each problem once.
"""

from __future__ import annotations

import atexit
import json
import os
import queue
import resource
import select
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

_WORKER = Path(__file__).with_name("translate_worker.py")


@dataclass(frozen=True)
class Outcome:
    """What one component did: its exit code (the driver's numbering), its output, its wall time."""

    code: int
    stdout: str
    stderr: str = ""


@dataclass(frozen=True)
class SearchCall:
    """What the worker needs to run the search binary right after translating (one round trip per problem)."""

    binary: Path
    search_string: str
    time_limit_s: float
    memory_mb: int
    backstop_s: float


NOT_SEARCHED = Outcome(-1, "")  # the translator failed or was killed: nothing was searched


def _search_fields(call: SearchCall) -> dict:
    return {"binary": str(call.binary), "search_string": call.search_string, "time_limit_s": call.time_limit_s,
            "memory_mb": call.memory_mb, "backstop_s": call.backstop_s}


class _Worker:
    def __init__(self, bin_folder: Path, memory_mb: int) -> None:
        self.process = subprocess.Popen([sys.executable, "-I", str(_WORKER), str(bin_folder), str(memory_mb)],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                        start_new_session=True)
        # One reader for the worker's life: each answer is a line, waited for with a time-out.
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self._lines.put(line)
        self._lines.put("")  # end of output: the worker died

    def _answer(self, timeout_s: float) -> dict | None:
        """The next answer, or None when there was none in time or the worker died (it is then killed)."""
        try:
            line = self._lines.get(timeout=timeout_s)
        except queue.Empty:
            line = ""
        if not line:
            self.kill()
            return None
        return json.loads(line)

    def translate(self, domain: Path, problem: Path, sas: Path, time_limit_s: float, timeout_s: float,
                  grounder: str, grounder_bound: int, then: SearchCall | None = None
                  ) -> tuple[Outcome | None, Outcome | None]:
        """The translator's outcome (None when it did not answer in time: the worker is then dead) and,
        when ``then`` asks for it and the task was translated, the search's (None: killed by its backstop).
        ``grounder`` and ``grounder_bound`` are :class:`grail.pddl.fast_downward.FastDownward`'s."""
        request: dict = {"cwd": str(domain.parent), "domain": domain.name, "problem": problem.name, "sas": sas.name,
                         "time_limit_s": time_limit_s, "grounder": grounder, "grounder_bound": grounder_bound}
        if then is not None:
            request["search"] = _search_fields(then)
        self._send(request)
        reply = self._answer(timeout_s)
        if reply is None:
            return None, NOT_SEARCHED
        translated = Outcome(int(reply["code"]), reply["output"])
        if then is None or translated.code != 0:
            return translated, NOT_SEARCHED
        return translated, self._searched(then)

    def search(self, sas: Path, call: SearchCall) -> Outcome | None:
        """Search a translated task (the file ``sas``) from this worker; None when killed by its backstop."""
        self._send({"cwd": str(sas.parent), "sas": sas.name, "search": _search_fields(call)})
        return self._searched(call)

    def _send(self, request: dict) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()

    def _searched(self, call: SearchCall) -> Outcome | None:
        searched = self._answer(call.backstop_s + 10)  # the worker kills the search at its backstop itself
        if searched is None or searched.get("killed"):
            return None
        return Outcome(int(searched["code"]), searched["stdout"], searched["stderr"])

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()


class TranslatorPool:
    """Translator workers for one memory limit, shared by every thread of this process."""

    def __init__(self, bin_folder: Path, memory_mb: int) -> None:
        self.bin_folder, self.memory_mb = bin_folder, memory_mb
        self._idle: queue.SimpleQueue[_Worker] = queue.SimpleQueue()
        self._all: list[_Worker] = []
        self._lock = threading.Lock()

    def translate(self, domain: Path, problem: Path, sas: Path, time_limit_s: float, timeout_s: float,
                  grounder: str, grounder_bound: int, then: SearchCall | None = None
                  ) -> tuple[Outcome | None, Outcome | None]:
        """Translate with an idle worker (a new one if none is idle) within ``time_limit_s`` CPU seconds,
        then search if ``then`` says how (see :meth:`_Worker.translate`); None when it did not answer
        within ``timeout_s`` of wall clock."""
        worker = self._borrow()
        outcome, searched = worker.translate(domain, problem, sas, time_limit_s, timeout_s, grounder, grounder_bound,
                                             then)
        self._give_back(worker, outcome is None or outcome.code in (20, 21))  # timed out or out of memory
        return outcome, searched

    def search(self, sas: Path, call: SearchCall) -> Outcome | None:
        """Search a translated task with an idle worker: the search is forked from the small worker,
        not from GRAIL's large process. None when its backstop killed it."""
        worker = self._borrow()
        outcome = worker.search(sas, call)
        self._give_back(worker, False)
        return outcome

    def _borrow(self) -> _Worker:
        try:
            return self._idle.get_nowait()
        except queue.Empty:
            worker = _Worker(self.bin_folder, self.memory_mb)
            with self._lock:
                self._all.append(worker)
            return worker

    def _give_back(self, worker: _Worker, spoilt: bool) -> None:
        if spoilt or worker.process.poll() is not None:
            worker.kill()  # do not reuse it
        else:
            self._idle.put(worker)

    def close(self) -> None:
        with self._lock:
            for worker in self._all:
                worker.kill()
            self._all.clear()


_POOLS: dict[tuple[Path, int], TranslatorPool] = {}
_POOLS_LOCK = threading.Lock()


def translator_pool(bin_folder: Path, memory_mb: int) -> TranslatorPool:
    with _POOLS_LOCK:
        key = (bin_folder, memory_mb)
        if key not in _POOLS:
            _POOLS[key] = TranslatorPool(bin_folder, memory_mb)
        return _POOLS[key]


@atexit.register
def _close_pools() -> None:
    for pool in _POOLS.values():
        pool.close()


def search(binary: Path, search_string: str, sas: Path, time_limit_s: float, memory_mb: int,
           backstop_s: float) -> Outcome | None:
    """The search binary on a translated task (the file ``sas``); the plan is written next to it (``plan``).

    Run by the translator worker, right after translating (:class:`SearchCall`) or on a task
    GRAIL wrote (a remembered or reduced one).

    CPU time and address space are limited by the operating system, as the driver does; None when
    the wall-clock backstop had to kill it. The limits are set on the started process (``prlimit``),
    not in a ``preexec_fn``: that would make Python fork the whole caller instead of vfork-ing
    (~2 ms of CPU a search, measured: 9.3 -> 7.1 ms). The process inherits the address-space
    limit of its translator worker meanwhile, and its CPU time before ``prlimit`` is microseconds.
    Its output goes to files next to the task (``search.out``, ``search.err``), not pipes: the search
    writes a line at a time, and a pipe wakes the reader on each (1-3 ms of CPU a search, both sides).
    """
    cpu = max(1, int(time_limit_s + 0.999))
    memory = memory_mb * 1024 * 1024
    folder = sas.parent
    with sas.open() as sas_file, _log(folder / "search.out") as out, _log(folder / "search.err") as err:
        process = subprocess.Popen([str(binary), "--search", search_string, "--internal-plan-file", "plan"],
                                   cwd=folder, stdin=sas_file, stdout=out, stderr=err, start_new_session=True)
        try:
            _limit(process.pid, cpu, memory)
            _wait(process, backstop_s)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, 9)
            process.wait()
            return None
        except BaseException:
            os.killpg(process.pid, 9)
            raise
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    code = process.returncode
    if code < 0:  # killed by a signal: the driver reports it as 256 - signal
        code = 256 + code
    return Outcome(code, stdout, stderr)


def _log(path: Path) -> TextIO:
    """A file the search writes its output to, read back afterwards."""
    return path.open("w+", encoding="utf-8", errors="replace")


def _wait(process: subprocess.Popen, timeout_s: float) -> None:
    """Wait for the process to end, woken the moment it does (``Popen.wait`` with a time-out polls
    with sleeps of up to 50 ms, longer than a small search); TimeoutExpired after ``timeout_s``."""
    try:
        pidfd = os.pidfd_open(process.pid)
    except (AttributeError, OSError):  # not Linux >= 5.3: the polling wait
        process.wait(timeout=timeout_s)
        return
    try:
        poller = select.poll()
        poller.register(pidfd, select.POLLIN)
        if not poller.poll(timeout_s * 1000):
            raise subprocess.TimeoutExpired(process.args, timeout_s)
    finally:
        os.close(pidfd)
    process.wait()


def _limit(pid: int, cpu_s: int, memory: int) -> None:
    try:
        resource.prlimit(pid, resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))
        resource.prlimit(pid, resource.RLIMIT_AS, (memory, memory))
    except ProcessLookupError:  # it has already ended: there is nothing left to limit
        pass


def without_operators(sas_text: str, actions: set[str]) -> tuple[str, int]:
    """The translated task without the ground operators of ``actions`` (lower-case names); and how many are left."""
    lines = sas_text.split("\n")
    try:
        start = lines.index("begin_operator")
    except ValueError:  # no operator at all
        return sas_text, 0
    count_at = start - 1
    kept: list[str] = []
    i, total = start, 0
    while i < len(lines) and lines[i] == "begin_operator":
        end = lines.index("end_operator", i)
        name = lines[i + 1].split(" ", 1)[0].lower()
        if name not in actions:
            kept += lines[i:end + 1]
            total += 1
        i = end + 1
    return "\n".join([*lines[:count_at], str(total), *kept, *lines[i:]]), total
