"""Run untrusted Python (an LLM-written planner) in a separate, limited process, never in ours.

One call of :func:`run_calls` starts ``python -I -S`` (isolated mode: no site-packages, no
``PYTHON*`` variables, no script folder on the path) with an EMPTY environment in a fresh
temporary working folder, sends the program and the calls as JSON on its stdin and reads one
JSON line per call back from a pipe. Many calls share one process (1,000 mazes cost one
start-up); each call gets its own wall-clock limit and its own verdict, and a call that kills
the process is charged to that call while the remaining calls go on in a fresh process.

Layers, outermost first:

- a separate process in its own session; the parent kills its process group on a time-out;
- no network: a new network namespace (``unshare --net``) when the machine allows it;
- an unprivileged user: when GRAIL runs as root, the worker drops to ``nobody`` (65534) after
  loading the standard-library modules a program may use and before any program code runs;
- resource limits set by the worker on itself before any program code runs: CPU time
  (RLIMIT_CPU), address space (RLIMIT_AS), file size (RLIMIT_FSIZE), processes (RLIMIT_NPROC = 0:
  no fork), open files and core dumps;
- a Python audit hook (``sys.addaudithook``) that refuses, with a clear PermissionError, files
  opened outside the working folder, process creation, signals to other processes, sockets,
  ctypes and imports beyond a fixed list of standard-library modules;
- bounded output: printed text per call, the JSON of each result and anything written to the
  raw stdout/stderr descriptors are capped; past the cap the call's verdict is ``output_limit``.

What it does NOT protect against: a program that uses Python introspection to disable the audit
hook (it is a guard against accidents, not a security boundary); then, reads of world-readable
files and writes to world-writable folders such as /tmp (the other layers still hold); kernel
exploits; a program that forges result lines on the result pipe (results are never trusted:
every plan is checked by the plan validator); and network access where no network namespace
can be made once the hook is bypassed.
"""

from __future__ import annotations

import json
import logging
import math
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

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
_GRACE_S = 1.0  # beyond a call's own limit before the parent kills the process
_KEPT_CHARS = 4000  # printed text and stderr kept for the feedback


@dataclass(frozen=True)
class SandboxLimits:
    """Limits of one sandboxed process and of each call in it.

    ``time_limit_s`` is the wall-clock limit of each call (and of running the program's top-level
    code); ``memory_mb`` the address space of the process; ``file_size_mb`` the largest file it
    may write (in its own folder); ``max_output_bytes`` bounds the text a call prints and the
    JSON of what it returns. ``python_guard=False`` turns the audit hook off: only to show, in
    tests, that the operating-system limits hold on their own.
    """

    time_limit_s: float = 5.0
    memory_mb: int = 1024
    file_size_mb: float = 1.0
    max_output_bytes: int = 1_000_000
    max_open_files: int = 64
    startup_s: float = 10.0
    python_guard: bool = True
    isolate_network: bool = True

    def __post_init__(self) -> None:
        for name, low in (("time_limit_s", 0.0), ("startup_s", 0.0), ("file_size_mb", 0.0)):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
                raise ConfigError(f"sandbox {name}={value!r}: must be a number > {low:g}")
        for name, low in (("memory_mb", 64), ("max_output_bytes", 1000), ("max_open_files", 16)):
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
    load_failure: CallResult | None = None  # the program did not load: every call gets this


def run_calls(code: str, function: str, calls: Sequence[Sequence[Any]], limits: SandboxLimits | None = None,
              returns: str = "json", workers: int = 1) -> list[CallResult]:
    """Call ``function(*args)`` of the program ``code`` for each ``args`` in ``calls``, sandboxed.

    Arguments travel as JSON (tuples arrive as lists); every call gets fresh copies. ``returns``
    is ``"json"`` (any JSON value) or ``"list_of_str"`` (anything else is ``bad_output``).
    ``workers`` > 1 splits the calls over that many processes run at once. Results come back in
    input order, one per call; nothing the program does raises here.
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
        return _run_chunk(code, function, chunks[0], limits, returns)
    with ThreadPoolExecutor(max_workers=n_chunks) as pool:
        parts = list(pool.map(lambda chunk: _run_chunk(code, function, chunk, limits, returns), chunks))
    return [result for part in parts for result in part]


def isolation() -> dict[str, bool]:
    """Which layers are active on this machine (saved next to the results, so a reader knows)."""
    return {"separate_process": True, "empty_environment": True, "fresh_working_folder": True,
            "unprivileged_user": True if os.geteuid() != 0 else _can_drop_privileges(),
            "network_namespace": _unshare_prefix() is not None, "resource_limits": True}


def _run_chunk(code: str, function: str, calls: list[str], limits: SandboxLimits, returns: str) -> list[CallResult]:
    """Run calls in one process; after a call that killed it, go on with the rest in a new one."""
    results: list[CallResult] = []
    while len(results) < len(calls):
        pending = calls[len(results):]
        batch = _run_process(code, function, pending, limits, returns)
        if batch.load_failure is not None:
            return results + [batch.load_failure] * len(pending)
        results += batch.results[:len(pending)]
        if len(results) < len(calls):
            results.append(batch.failure or CallResult("crashed", error="the sandbox process ended without a result"))
    return results


def _run_process(code: str, function: str, calls: list[str], limits: SandboxLimits, returns: str) -> _Batch:
    workdir = tempfile.mkdtemp(prefix="grail-sandbox-")
    try:
        dropping = os.geteuid() == 0
        if dropping:
            os.chown(workdir, NOBODY, NOBODY)
        request = json.dumps({
            "code": code, "function": function, "returns": returns, "time_limit_s": limits.time_limit_s,
            "memory_mb": limits.memory_mb, "file_size_bytes": int(limits.file_size_mb * 1024 * 1024),
            "max_output_bytes": limits.max_output_bytes, "max_open_files": limits.max_open_files,
            "cpu_s": math.ceil(limits.startup_s + limits.time_limit_s * (len(calls) + 1)),
            "guard": limits.python_guard, "drop_to": NOBODY if dropping else None, "allowed": ALLOWED_MODULES,
        })
        payload = (request[:-1] + ', "calls": [' + ", ".join(calls) + "]}").encode("utf-8")
        prefix = (_unshare_prefix() or []) if limits.isolate_network else []
        command = [*prefix, sys.executable, "-I", "-S", "-c", _WORKER]
        try:
            process = subprocess.Popen(command, cwd=workdir, env={}, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       stderr=subprocess.PIPE, start_new_session=True, close_fds=True)
        except OSError as error:
            raise PlanningError(f"cannot start the sandbox ({command[0]}): {error}") from error
        try:
            return _talk(process, payload, len(calls), limits)
        finally:
            _kill(process)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


def _talk(process: subprocess.Popen, payload: bytes, n_calls: int, limits: SandboxLimits) -> _Batch:
    """Feed the request, read result lines with a per-call watchdog, bound every output."""
    writer = threading.Thread(target=_feed, args=(process.stdin, payload), daemon=True)
    writer.start()
    batch = _Batch()
    selector = selectors.DefaultSelector()
    selector.register(process.stdout, selectors.EVENT_READ, "out")
    selector.register(process.stderr, selectors.EVENT_READ, "err")
    line_cap = limits.max_output_bytes + 64 * 1024  # the worker caps results; more is not the worker
    pending, stderr_kept, stderr_total = b"", b"", 0
    started = time.perf_counter()
    deadline = started + limits.startup_s + limits.time_limit_s + _GRACE_S
    loaded = False
    killed_for: CallResult | None = None
    try:
        while selector.get_map():
            timeout = deadline - time.perf_counter()
            if timeout <= 0:
                what = "the call" if loaded else "loading the program"
                killed_for = CallResult("timeout", error=f"{what} did not finish within {limits.time_limit_s:g} s "
                                                         "(the process was stopped)")
                break
            for key, _ in selector.select(timeout=min(timeout, 1.0)):
                chunk = os.read(key.fileobj.fileno(), 1 << 16)
                if not chunk:
                    selector.unregister(key.fileobj)
                    continue
                if key.data == "err":
                    stderr_total += len(chunk)
                    stderr_kept = (stderr_kept + chunk)[:_KEPT_CHARS]
                    if stderr_total > limits.max_output_bytes:
                        killed_for = CallResult("output_limit", error=f"the program wrote more than "
                                                f"{limits.max_output_bytes} bytes to the raw stdout/stderr")
                        break
                    continue
                pending += chunk
                *lines, pending = pending.split(b"\n")
                for line in lines:
                    record = _decode(line)
                    kind = record.get("kind")
                    if kind == "fatal":
                        raise PlanningError(f"the sandbox worker failed: {record.get('error')}")
                    if kind == "load":
                        loaded = True
                        if record.get("verdict") != "ok":
                            batch.load_failure = _call_result(record)
                            return batch
                    elif kind == "call":
                        batch.results.append(_call_result(record))
                    deadline = time.perf_counter() + limits.time_limit_s + _GRACE_S
                if len(pending) > line_cap:
                    killed_for = CallResult("output_limit", error=f"a result line exceeded {line_cap} bytes")
                    break
                if len(batch.results) >= n_calls:
                    return batch
            if killed_for is not None:
                break
    finally:
        selector.close()
    _kill(process)
    code = process.wait()
    if killed_for is None:
        killed_for = _death_verdict(code, stderr_kept.decode("utf-8", "replace"), limits)
    if not loaded:
        batch.load_failure = killed_for
    else:
        batch.failure = killed_for
    return batch


def _feed(stream: Any, payload: bytes) -> None:
    try:
        stream.write(payload)
        stream.close()
    except (BrokenPipeError, ValueError, OSError):
        pass  # the worker ended early; its verdict says why


def _decode(line: bytes) -> dict:
    """A result line as a dict; anything else is treated as a crash of that call."""
    try:
        record = json.loads(line)
    except (ValueError, UnicodeDecodeError):
        return {"kind": "call", "verdict": "crashed", "error": "the sandbox sent a line that is not JSON"}
    return record if isinstance(record, dict) else {"kind": "call", "verdict": "crashed",
                                                     "error": "the sandbox sent a line that is not a JSON object"}


def _call_result(record: dict) -> CallResult:
    verdict = record.get("verdict")
    if verdict not in VERDICTS:
        return CallResult("crashed", error=f"the sandbox sent an unknown verdict {verdict!r}")
    text = {k: str(record.get(k) or "") for k in ("error", "traceback", "printed")}
    time_s = record.get("time_s")
    return CallResult(verdict, record.get("value") if verdict == "ok" else None, text["error"][:2000],
                      text["traceback"][:_KEPT_CHARS], text["printed"][:_KEPT_CHARS],
                      float(time_s) if isinstance(time_s, (int, float)) else 0.0)


def _death_verdict(code: int, stderr: str, limits: SandboxLimits) -> CallResult:
    """Why the process ended without a result: a signal, a limit or a crash."""
    tail = " ".join(stderr.split())[-300:]
    if code < 0:
        name = signal.Signals(-code).name if -code in signal.valid_signals() else str(-code)
        if -code == signal.SIGXCPU:
            return CallResult("timeout", error="the process used up its CPU-time limit (SIGXCPU)")
        if -code == signal.SIGKILL:
            return CallResult("memory", error=f"the process was killed (SIGKILL), most likely out of memory "
                                              f"(limit {limits.memory_mb} MB)")
        return CallResult("crashed", error=f"the process was killed by {name}" + (f": {tail}" if tail else ""))
    if "MemoryError" in stderr:
        return CallResult("memory", error=f"the process ran out of memory (limit {limits.memory_mb} MB)")
    return CallResult("crashed", error=f"the process exited with code {code} without a result"
                                       + (f": {tail}" if tail else ""))


def _kill(process: subprocess.Popen) -> None:
    """Kill the worker's whole process group if it still runs, and reap it."""
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    for stream in (process.stdin, process.stdout, process.stderr):
        try:
            if stream is not None:
                stream.close()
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


# ---------------------------------------------------------------------------------------------
# The worker: run by ``python -I -S -c`` in the child. Standard library only; it trusts nothing
# the program does. Protocol: request JSON on stdin; one JSON line per event on the result pipe
# (the original stdout): {"kind": "load", ...} once, then {"kind": "call", ...} per call.

_WORKER = r'''
import builtins, io, json, linecache, os, resource, signal, sys, time, traceback

def main():
    request = json.loads(sys.stdin.buffer.read().decode("utf-8"))
    os.close(0)
    out = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)  # raw writes to stdout land on stderr, which the parent bounds
    try:
        for name in request["allowed"]:
            __import__(name)
        if request["drop_to"] is not None:
            os.setgroups([])
            os.setgid(request["drop_to"])
            os.setuid(request["drop_to"])
        limit = lambda what, soft, hard=None: resource.setrlimit(what, (soft, soft if hard is None else hard))
        limit(resource.RLIMIT_CPU, request["cpu_s"], request["cpu_s"] + 1)
        limit(resource.RLIMIT_AS, request["memory_mb"] * 1024 * 1024)
        limit(resource.RLIMIT_FSIZE, request["file_size_bytes"])
        limit(resource.RLIMIT_NPROC, 0)
        limit(resource.RLIMIT_NOFILE, request["max_open_files"])
        limit(resource.RLIMIT_CORE, 0)
    except Exception as exc:
        out.write(json.dumps({"kind": "fatal", "error": f"{type(exc).__name__}: {exc}"}) + "\n")
        out.flush()
        os._exit(3)
    run(request, out)
    out.flush()
    os._exit(0)


class Stop(BaseException):
    """Raised in the program when its time is up (BaseException: 'except Exception' does not stop it)."""


class OutputLimit(BaseException):
    pass


class Sink(io.TextIOBase):
    """What the program prints: the start is kept, past the limit every write raises."""

    def __init__(self, limit):
        self.limit, self.size, self.kept, self.exceeded = limit, 0, [], False

    def writable(self):
        return True

    def write(self, text):
        text = str(text)
        self.size += len(text)
        if self.size > self.limit:
            self.exceeded = True
            raise OutputLimit(f"the program printed more than {self.limit} characters")
        if sum(map(len, self.kept)) < 4000:
            self.kept.append(text)
        return len(text)

    def text(self):
        return "".join(self.kept)[:4000]


def make_guard(workdir, allowed, violations):
    root = os.path.realpath(workdir)
    readable = ("/dev/null", "/dev/urandom")
    deny = {"os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty", "os.kill", "os.killpg",
            "subprocess.Popen", "pty.spawn", "os.startfile", "webbrowser.open", "resource.setrlimit",
            "resource.prlimit", "os.setuid", "os.setgid", "os.setreuid", "os.setregid", "os.setresuid",
            "sys.remote_exec", "cpython.remote_debugger_script"}
    deny_prefix = ("socket.", "ctypes.", "_ctypes.", "mmap.", "winreg.", "msvcrt.", "_winapi.")
    path_events = {"os.remove", "os.rename", "os.rmdir", "os.mkdir", "os.chmod", "os.chown", "os.link", "os.symlink",
                   "os.truncate", "os.utime", "os.chdir", "os.listdir", "os.scandir", "os.chflags", "os.lchflags",
                   "os.mkfifo", "os.mknod", "os.setxattr", "os.removexattr", "os.listxattr", "os.getxattr",
                   "os.walk", "os.fwalk", "glob.glob", "glob.glob/2", "shutil.copyfile", "shutil.copymode",
                   "shutil.copystat", "shutil.copytree", "shutil.rmtree", "shutil.move", "shutil.chown",
                   "shutil.make_archive", "shutil.unpack_archive", "tempfile.mkstemp", "tempfile.mkdtemp"}

    def inside(path):
        if path is None or isinstance(path, int):
            return True  # the current folder, or an already open descriptor
        try:
            text = os.fsdecode(path)
        except TypeError:
            return True  # not a path (e.g. a flag)
        full = os.path.realpath(os.path.join(os.getcwd(), text))
        return full == root or full.startswith(root + os.sep)

    def refuse(what):
        violations.append(what)
        raise PermissionError(f"sandbox: {what} is not allowed")

    def guard(event, args):
        if event == "open":
            path = args[0]
            if isinstance(path, (str, bytes)) and os.fsdecode(path) in readable:
                return
            if not inside(path):
                refuse(f"opening {os.fsdecode(path)!r} (outside the working folder)")
        elif event == "import":
            name = str(args[0])
            if name.split(".")[0] not in allowed and name not in sys.modules:
                refuse(f"importing {name} (available modules: {', '.join(sorted(allowed))})")
        elif event in deny or event.startswith(deny_prefix):
            refuse(f"{event}")
        elif event in path_events:
            for arg in args:
                if isinstance(arg, (str, bytes, os.PathLike)) and not inside(arg):
                    refuse(f"{event} on {os.fsdecode(arg)!r} (outside the working folder)")
    return guard


def program_traceback(tb):
    frames = [f for f in traceback.StackSummary.extract(traceback.walk_tb(tb), lookup_lines=False)
              if f.filename == "program.py"]
    return "".join(traceback.StackSummary.from_list(frames).format()[-20:])


def describe(exc):
    """The exception in one line."""
    if isinstance(exc, SyntaxError):
        return f"{type(exc).__name__}: {exc.msg} (program.py, line {exc.lineno})"
    lines = traceback.format_exception_only(type(exc), exc)
    return " ".join(lines[-1].split()) if lines else type(exc).__name__


def strict_json(value, depth=0):
    """A copy of value made of exact JSON types only (no program code runs while it is encoded)."""
    if depth > 100:
        raise ValueError("nested more than 100 levels deep")
    kind = type(value)
    if value is None or kind in (bool, int, str):
        return value
    if kind is float:
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError("contains a NaN or infinite number")
        return value
    if kind in (list, tuple):
        return [strict_json(v, depth + 1) for v in value]
    if kind is dict:
        if any(type(k) is not str for k in value):
            raise ValueError("has a dict key that is not a string")
        return {k: strict_json(v, depth + 1) for k, v in value.items()}
    raise ValueError(f"contains a {kind.__name__}, which is not JSON data")


def check_return(value, returns, function):
    if returns == "list_of_str":
        if type(value) is not list:
            raise ValueError(f"{function} returned a {type(value).__name__}, not a list of strings")
        for i, item in enumerate(value):
            if type(item) is not str:
                raise ValueError(f"item {i} of the list {function} returned is {repr(item)[:60]} "
                                 f"(of type {type(item).__name__}), not a string")
        return list(value)
    return strict_json(value)


def run(request, out):
    code, function, returns = request["code"], request["function"], request["returns"]
    time_limit, max_output = float(request["time_limit_s"]), int(request["max_output_bytes"])
    violations = []
    in_call = [False]

    def on_alarm(signum, frame):
        if in_call[0]:
            raise Stop()
    signal.signal(signal.SIGALRM, on_alarm)

    def emit(record):
        line = json.dumps(record)
        if len(line) > max_output:
            line = json.dumps({"kind": record["kind"], "verdict": "output_limit", "time_s": record.get("time_s", 0),
                               "error": f"the returned value is {len(line)} bytes of JSON; the limit is {max_output}"})
        out.write(line + "\n")
        out.flush()

    def guarded(call, sink):
        """Run call() under the time limit; the verdict and value or error."""
        del violations[:]
        sys.stdout = sys.stderr = sys.__stdout__ = sys.__stderr__ = sink
        started = time.perf_counter()
        record = {"verdict": "ok"}
        try:
            try:
                in_call[0] = True
                signal.setitimer(signal.ITIMER_REAL, time_limit, 0.05)
                record["value"] = call()
            finally:
                in_call[0] = False
                signal.setitimer(signal.ITIMER_REAL, 0)
        except Stop as exc:
            record = {"verdict": "timeout", "error": f"did not return within {time_limit:g} s",
                      "traceback": program_traceback(exc.__traceback__)}
        except MemoryError as exc:
            record = {"verdict": "memory", "error": f"MemoryError (the memory limit is {request['memory_mb']} MB)",
                      "traceback": program_traceback(exc.__traceback__)}
        except OutputLimit as exc:
            record = {"verdict": "output_limit", "error": str(exc)}
        except BaseException as exc:
            record = {"verdict": "exception", "error": describe(exc), "traceback": program_traceback(exc.__traceback__)}
        record["time_s"] = time.perf_counter() - started
        if sink.exceeded:
            record = {"verdict": "output_limit", "error": f"the program printed more than {max_output} characters",
                      "time_s": record["time_s"]}
        if violations:
            record = {"verdict": "blocked", "error": "; ".join(violations[:3]), "time_s": record["time_s"],
                      "traceback": record.get("traceback", "")}
        record["printed"] = sink.text()
        return record

    linecache.cache["program.py"] = (len(code), None, code.splitlines(True), "program.py")
    try:
        compiled = compile(code, "program.py", "exec")
    except (SyntaxError, ValueError) as exc:
        emit({"kind": "load", "verdict": "syntax_error", "error": describe(exc),
              "traceback": "".join(traceback.format_exception_only(type(exc), exc))})
        return
    if request["guard"]:
        sys.addaudithook(make_guard(os.getcwd(), frozenset(request["allowed"]), violations))
    namespace = {"__name__": "program", "__builtins__": builtins}
    loaded = guarded(lambda: exec(compiled, namespace), Sink(max_output))
    loaded.pop("value", None)
    if loaded["verdict"] == "ok" and not callable(namespace.get(function)):
        loaded = {"verdict": "exception", "error": f"the program defines no function {function}()"}
    emit({"kind": "load", **loaded})
    if loaded["verdict"] != "ok":
        return
    target = namespace[function]
    calls = request.pop("calls")
    for index, args in enumerate(calls):
        calls[index] = None  # free each input once it is used
        record = guarded(lambda: target(*args), Sink(max_output))
        if record["verdict"] == "ok":
            try:
                record["value"] = check_return(record["value"], returns, function)
            except (ValueError, RecursionError) as exc:
                record = {"verdict": "bad_output", "error": str(exc), "time_s": record["time_s"],
                          "printed": record["printed"]}
        emit({"kind": "call", **record})

main()
'''
