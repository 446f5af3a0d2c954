"""Run untrusted Python (an LLM-written planner) in separate, limited processes, never in ours.

One call of :func:`run_calls` starts ``python -I -S grail/sandbox/worker.py`` (isolated mode: no
site-packages, no ``PYTHON*`` variables) with an EMPTY environment in a fresh temporary working
folder and sends it the program and the calls as JSON. The worker never runs program code: for
each call it forks a child that runs the program's top-level code and the call, and reports on
pipes made for that call alone. The worker fixes each call's deadline when it forks the child and
kills the child there; it checks what the child sent (one record, a known verdict, the value's
type and size) and sends us one line per call over a socket the program has no descriptor for
(and a socket cannot be reopened through ``/proc``). We check every line again, and we give each
call its own deadline too, fixed when the call starts (the worker's previous line), so a worker
that stops answering is killed: nothing a program prints or writes moves a deadline.

Layers of a child, outermost first (this module is over 400 lines: the parent's half of one
protocol, its checks and its redaction belong together):

- a process of its own, in the worker's session; the parent kills that process group at the end;
- no network: a new network namespace (``unshare --net``) when the machine allows it;
- an unprivileged user: when GRAIL runs as root, each child drops to ``nobody`` (65534) before
  any program code runs (and, having changed uid, it may not be traced by another child);
- descriptors: 0 is ``/dev/null`` (read only), 1 and 2 go to the worker, which keeps the first
  characters as the printed text and stops the call past the output limit; every descriptor the
  worker holds (its socket to GRAIL included) is closed; the call's result and refusal pipes are
  the only others, so a program can write only about its own call;
- resource limits: CPU time, address space, file size, processes (none: no fork), open files,
  core dumps;
- a Python audit hook that refuses, with a clear PermissionError, files opened outside the working
  folder, process creation, signals, sockets, ctypes and imports beyond a fixed list of
  standard-library modules. Each refusal goes to the worker at once, so the verdict ``blocked``
  stands even if the program later disables the hook.

What flows back (printed text, error, traceback, returned strings, hence plan steps) is bounded,
and the values of the parent's secret-named environment variables are replaced by ``[redacted]``
in every result of the batch. GRAIL never reads a file because a program named it.

What it does NOT protect against: a program that uses Python introspection to disable the audit
hook (a guard against accidents, not a security boundary); after that, reads of files the child's
user may read and writes to world-writable folders such as /tmp. When GRAIL does not run as root
the child has GRAIL's own uid: past the hook it can read the user's files (what it prints of them
is not redacted, unless it is the value of a secret-named variable), signal or trace the user's
processes (GRAIL's included, where the kernel allows tracing) and, where no network
namespace can be made, reach the network. A program can always forge its own call's result (any
list of strings): results are never trusted, every plan is checked by the plan validator. Kernel
exploits are out of scope. For code you consider hostile, run GRAIL as root in a container or VM.
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
import selectors
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from grail.infra import temp_folders
from grail.errors import ConfigError, PlanningError

log = logging.getLogger(__name__)

VERDICTS: tuple[str, ...] = ("ok", "syntax_error", "exception", "timeout", "memory", "output_limit",
                             "bad_output", "blocked", "crashed")
RETURNS: tuple[str, ...] = ("json", "list_of_str")
NOBODY = 65534
# Standard-library modules loaded before the program runs; importing anything else is refused.
ALLOWED_MODULES: tuple[str, ...] = ("abc", "bisect", "collections", "copy", "dataclasses", "enum", "functools",
                                    "heapq", "itertools", "json", "math", "operator", "random", "re", "string",
                                    "time", "typing")
WORKER = Path(__file__).with_name("worker.py")
WORK_PREFIX = "grail-sandbox-"
REDACTED = "[redacted]"
KILL_GRACE_S = 0.5  # beyond a call's limit before the worker kills the call (its own alarm stops it first)
_GRACE_S = 3.0  # beyond a call's limit before the parent kills the worker
_KEPT_CHARS = 4000  # printed text and traceback kept for the feedback
_SECRET_NAME = re.compile(r"KEY|TOKEN|SECRET|PASSW|CREDENTIAL|AUTH|COOKIE|SESSION", re.IGNORECASE)


@dataclass(frozen=True)
class SandboxLimits:
    """Limits of each sandboxed call.

    ``time_limit_s`` is the wall-clock limit of each call (the program's top-level code and the
    call together); ``memory_mb`` the address space; ``file_size_mb`` the largest file it may
    write (in its own folder); ``max_output_bytes`` bounds the text a call prints and the JSON of
    what it returns; ``max_item_chars`` each string of a ``list_of_str`` result (a plan step).
    ``python_guard=False`` turns the audit hook off: only to show, in tests, that the
    operating-system limits hold on their own.
    """

    time_limit_s: float = 5.0
    memory_mb: int = 1024
    file_size_mb: float = 1.0
    max_output_bytes: int = 1_000_000
    max_open_files: int = 64
    max_item_chars: int = 1000
    startup_s: float = 10.0
    python_guard: bool = True
    isolate_network: bool = True

    def __post_init__(self) -> None:
        for name, low in (("time_limit_s", 0.0), ("startup_s", 0.0), ("file_size_mb", 0.0)):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
                raise ConfigError(f"sandbox {name}={value!r}: must be a number > {low:g}")
        for name, low in (("memory_mb", 64), ("max_output_bytes", 1000), ("max_open_files", 16),
                          ("max_item_chars", 10)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"sandbox {name}={value!r}: must be an integer >= {low}")


@dataclass(frozen=True)
class CallResult:
    """The outcome of one call: a verdict from :data:`VERDICTS`, and the value when it is ``ok``.

    ``error`` is one line saying what happened; ``traceback`` the program's frames (for an
    exception, and for a time-out: where the program was when it was stopped); ``printed`` the
    start of what it printed; ``time_s`` the call's wall-clock time in the worker.
    """

    verdict: str
    value: Any = None
    error: str = ""
    traceback: str = ""
    printed: str = ""
    time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"


@dataclass
class _Batch:
    """What one worker process gave before it ended."""

    results: list[CallResult] = field(default_factory=list)
    failure: CallResult | None = None  # charged to the first call without a result
    load_failure: CallResult | None = None  # the program did not load (two calls in a row): the rest get this


def run_calls(code: str, function: str, calls: Sequence[Sequence[Any]], limits: SandboxLimits | None = None,
              returns: str = "json", workers: int = 1) -> list[CallResult]:
    """Call ``function(*args)`` of the program ``code`` for each ``args`` in ``calls``, sandboxed.

    Arguments travel as JSON (tuples arrive as lists); every call runs in a fresh process.
    ``returns`` is ``"json"`` (any JSON value) or ``"list_of_str"`` (anything else is
    ``bad_output``). ``workers`` > 1 splits the calls over that many worker processes run at once.
    Results come back in input order, one per call, redacted; nothing the program does raises here.
    """
    limits = limits or SandboxLimits()
    if returns not in RETURNS:
        raise ConfigError(f"returns={returns!r}: choose one of: {', '.join(RETURNS)}")
    if not function.isidentifier():
        raise ConfigError(f"function={function!r}: must be a Python identifier")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers={workers!r}: must be an integer >= 1")
    encoded = [json.dumps(list(args)) for args in calls]
    if not encoded:
        return []
    n_chunks = min(workers, len(encoded))
    bounds = [round(i * len(encoded) / n_chunks) for i in range(n_chunks + 1)]
    chunks = [encoded[bounds[i]:bounds[i + 1]] for i in range(n_chunks)]
    if n_chunks == 1:
        results = _run_chunk(code, function, chunks[0], limits, returns)
    else:
        with ThreadPoolExecutor(max_workers=n_chunks) as pool:
            parts = list(pool.map(lambda chunk: _run_chunk(code, function, chunk, limits, returns), chunks))
        results = [result for part in parts for result in part]
    secrets = secret_strings()
    return [redact(result, secrets) for result in results]


def isolation() -> dict[str, bool]:
    """Which layers are active on this machine (saved next to the results, so a reader knows)."""
    return {"separate_process": True, "process_per_call": True, "empty_environment": True,
            "fresh_working_folder": True,
            "unprivileged_user": True if os.geteuid() != 0 else _can_drop_privileges(),
            "network_namespace": _unshare_prefix() is not None, "resource_limits": True}


def secret_strings() -> list[str]:
    """What must never flow back: the values of this process's secret-named environment variables.
    Only what GRAIL itself knows to be secret: it never reads a file because a program named it (that
    would tell the program, by what comes back redacted, what a file it may not read contains)."""
    found = {value for name, value in os.environ.items() if _SECRET_NAME.search(name) and len(value) >= 8}
    return sorted(found, key=len, reverse=True)


def redact(result: CallResult, secrets: Sequence[str]) -> CallResult:
    """The result with every secret string replaced by ``[redacted]`` (in texts and returned strings)."""
    if not secrets:
        return result

    def clean(value: Any) -> Any:
        if isinstance(value, str):
            for secret in secrets:
                if secret in value:
                    value = value.replace(secret, REDACTED)
            return value
        if isinstance(value, list):
            return [clean(v) for v in value]
        if isinstance(value, dict):
            return {clean(k): clean(v) for k, v in value.items()}
        return value

    def clean_cut(text: str) -> str:
        """A text cut to a bound may end in the start of a secret: drop that too."""
        text = clean(text)
        for secret in secrets:
            start = text.rfind(secret[:4], max(0, len(text) - len(secret)))
            if start >= 0 and secret.startswith(text[start:]):
                text = text[:start] + REDACTED
        return text
    return CallResult(result.verdict, clean(result.value), clean_cut(result.error), clean_cut(result.traceback),
                      clean_cut(result.printed), result.time_s)


def _run_chunk(code: str, function: str, calls: list[str], limits: SandboxLimits, returns: str) -> list[CallResult]:
    """Run calls in one worker; after a call that killed it, go on with the rest in a new one."""
    results: list[CallResult] = []
    while len(results) < len(calls):
        pending = calls[len(results):]
        batch = _run_process(code, function, pending, limits, returns)
        if batch.load_failure is not None:  # the calls not answered yet get it
            results += batch.results[:len(pending)]
            return results + [batch.load_failure] * (len(calls) - len(results))
        results += batch.results[:len(pending)]
        if len(results) < len(calls):
            results.append(batch.failure or CallResult("crashed", error="the sandbox process ended without a result"))
    return results


def _run_process(code: str, function: str, calls: list[str], limits: SandboxLimits, returns: str) -> _Batch:
    workdir = temp_folders.make(WORK_PREFIX)
    try:
        dropping = os.geteuid() == 0
        if dropping:
            os.chown(workdir, NOBODY, NOBODY)
        request = json.dumps({
            "code": code, "function": function, "returns": returns, "time_limit_s": limits.time_limit_s,
            "memory_mb": limits.memory_mb, "file_size_bytes": int(limits.file_size_mb * 1024 * 1024),
            "max_output_bytes": limits.max_output_bytes, "max_open_files": limits.max_open_files,
            "max_item_chars": limits.max_item_chars, "kill_grace_s": KILL_GRACE_S,
            "cpu_s": math.ceil(limits.time_limit_s) + 1,
            "guard": limits.python_guard, "drop_to": NOBODY if dropping else None, "allowed": ALLOWED_MODULES,
        })
        payload = (request[:-1] + ', "calls": [' + ", ".join(calls) + "]}").encode("utf-8")
        prefix = (_unshare_prefix() or []) if limits.isolate_network else []
        command = [*prefix, sys.executable, "-I", "-S", str(WORKER)]
        ours, theirs = zip(socket.socketpair(), socket.socketpair())  # (stdout, stderr) pairs
        try:
            process = subprocess.Popen(command, cwd=workdir, env={}, stdin=subprocess.PIPE, stdout=theirs[0],
                                       stderr=theirs[1], start_new_session=True, close_fds=True)
        except OSError as error:
            raise PlanningError(f"cannot start the sandbox ({command[0]}): {error}") from error
        finally:
            for end in theirs:
                end.close()
        try:
            return _talk(process, payload, ours, len(calls), limits, returns)
        finally:
            _kill(process)
            for end in ours:
                end.close()
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


def _talk(process: subprocess.Popen, payload: bytes, ends: tuple[socket.socket, ...], n_calls: int,
          limits: SandboxLimits, returns: str) -> _Batch:
    """Feed the request; read one line per call, each under a deadline fixed when the call starts."""
    writer = threading.Thread(target=_feed, args=(process.stdin, payload), daemon=True)
    writer.start()
    batch = _Batch()
    selector = selectors.DefaultSelector()
    selector.register(ends[0], selectors.EVENT_READ, "out")
    selector.register(ends[1], selectors.EVENT_READ, "err")
    line_cap = limits.max_output_bytes + 3 * 64 * 1024  # the value, the printed text, traceback, error
    pending, stderr_kept = b"", b""
    deadline = time.monotonic() + limits.startup_s + limits.time_limit_s + _GRACE_S
    killed_for: CallResult | None = None
    try:
        while selector.get_map() and killed_for is None:
            timeout = deadline - time.monotonic()
            if timeout <= 0:
                killed_for = CallResult("timeout", error=f"the call did not finish within {limits.time_limit_s:g} s "
                                                         "(the sandbox worker was stopped)")
                break
            for key, _ in selector.select(timeout=timeout):
                chunk = key.fileobj.recv(1 << 16)
                if not chunk:
                    selector.unregister(key.fileobj)
                    continue
                if key.data == "err":
                    stderr_kept = (stderr_kept + chunk)[:_KEPT_CHARS]
                    continue
                pending += chunk
                *lines, pending = pending.split(b"\n")
                for line in lines:
                    record = _decode(line)
                    kind = record.get("kind")
                    if kind == "fatal":
                        raise PlanningError(f"the sandbox worker failed: {str(record.get('error'))[:300]}")
                    if kind == "load":
                        batch.load_failure = _call_result(record, returns, limits)
                        return batch
                    batch.results.append(_call_result(record, returns, limits))
                    if len(batch.results) >= n_calls:
                        return batch
                    deadline = time.monotonic() + limits.time_limit_s + _GRACE_S  # the next call starts now
                if len(pending) > line_cap:
                    killed_for = CallResult("output_limit", error=f"a result line exceeded {line_cap} bytes")
                    break
    finally:
        selector.close()
    _kill(process)
    if killed_for is None:
        tail = " ".join(stderr_kept.decode("utf-8", "replace").split())[-300:]
        killed_for = CallResult("crashed", error=f"the sandbox worker ended (exit code {process.returncode}) "
                                                 "without a result" + (f": {tail}" if tail else ""))
    batch.failure = killed_for
    return batch


def _feed(stream: Any, payload: bytes) -> None:
    try:
        stream.write(payload)
        stream.close()
    except (BrokenPipeError, ValueError, OSError):
        pass  # the worker ended early; its verdict says why


def _decode(line: bytes) -> dict:
    """A worker line as a dict; anything else is treated as a crash of that call."""
    try:
        record = json.loads(line)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return {"kind": "call", "verdict": "crashed", "error": "the sandbox sent a line that is not JSON"}
    return record if isinstance(record, dict) else {"kind": "call", "verdict": "crashed",
                                                     "error": "the sandbox sent a line that is not a JSON object"}


def _call_result(record: dict, returns: str, limits: SandboxLimits) -> CallResult:
    """A checked CallResult: known verdict, strings bounded, an ``ok`` value of the promised shape."""
    verdict = record.get("verdict")
    if verdict not in VERDICTS:
        return CallResult("crashed", error=f"the sandbox sent an unknown verdict {str(verdict)[:40]!r}")
    text = {k: record.get(k) if isinstance(record.get(k), str) else "" for k in ("error", "traceback", "printed")}
    time_s = record.get("time_s")
    time_s = float(time_s) if isinstance(time_s, (int, float)) and not isinstance(time_s, bool) else 0.0
    value = record.get("value") if verdict == "ok" else None
    if verdict == "ok" and returns == "list_of_str":
        if type(value) is not list or not all(type(v) is str and len(v) <= limits.max_item_chars for v in value):
            return CallResult("bad_output", error=f"the result is not a list of strings of at most "
                                                  f"{limits.max_item_chars} characters", time_s=time_s)
    return CallResult(verdict, value, text["error"][:2000], text["traceback"][:_KEPT_CHARS],
                      text["printed"][:_KEPT_CHARS], time_s)


def _kill(process: subprocess.Popen) -> None:
    """Kill the worker's whole process group (the worker and its children) and reap the worker."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    if process.stdin is not None:
        try:
            process.stdin.close()
        except OSError:
            pass
    process.wait()


@lru_cache(maxsize=1)
def _unshare_prefix() -> list[str] | None:
    """``unshare --net`` (as root) or ``unshare --user --net`` when it works here, else None."""
    path = shutil.which("unshare")
    if path is None:
        return None
    prefix = [path, "--net"] if os.geteuid() == 0 else [path, "--user", "--net"]
    try:
        probe = subprocess.run([*prefix, "--", sys.executable, "-I", "-S", "-c", "pass"], env={},
                               capture_output=True, timeout=20, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if probe.returncode != 0:
        log.info("sandbox: no network namespace (%s)", probe.stderr.decode("utf-8", "replace").strip()[:200])
        return None
    return [*prefix, "--"]


@lru_cache(maxsize=1)
def _can_drop_privileges() -> bool:
    results = run_calls("import os\ndef f():\n    return os.getuid()\n", "f", [[]])
    return results[0].ok and results[0].value == NOBODY
