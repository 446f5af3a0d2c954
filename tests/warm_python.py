"""A Python with GRAIL's heavy modules imported once, forking one child per ``python -m <module>`` command.

Why: ``make test`` runs ``python -m grail`` about a hundred times, and each fresh interpreter spends
~2 s of CPU importing Hydra, pandas, scikit-learn, HDBSCAN and PyBullet (and ~4 s more for litellm
on a run that asks the LLM) before it does anything: on two cores, a fifth of the suite. Each
pytest process starts this server once (``python tests/warm_python.py <socket>``); :func:`run` and
:func:`popen` send it a command, and a forked child runs the module exactly as ``python -m`` does
(``runpy``, a fresh ``__main__``), in the command's folder, with its environment, arguments and
stdio, and exits as that interpreter would (``atexit``, exit code, or the signal that killed it).
A command forked from here starts its own child Pythons (:mod:`grail.child_python`: a run's MLflow
process, ~2 s of CPU importing mlflow and SQLAlchemy, and its figure process, matplotlib) through
the server too: ``grail.child_python.start_child`` is :class:`PythonChild` in this process, so they
are forked with the command's ``sys.path``, folder, environment and pipes.

What differs from a fresh interpreter, and why these tests do not mind:
- the modules below are imported before the command's environment is set: of those that read the
  environment on import, only litellm's ``LITELLM_LOCAL_MODEL_COST_MAP`` matters, and every
  command of the suite sets it to ``True``, as the server's own environment does;
- they are in ``sys.modules`` even where the run would not have imported them (litellm on a warm
  run): the tests about what a run imports start their interpreters themselves (test_llm,
  test_figures_worker; ``make bench`` measures fresh ones);
- the command's process is the server's child, not the test's: :func:`popen` answers its real pid
  (a test may signal it, or look for its children) and its exit status, which the server reaps;
- a command's MLflow and figure processes are its siblings (the server's children), not its own:
  what the run needs of them, pipes, exit status, and its MLflow process closing the run as KILLED
  when the run dies (its stdin closes), is as before (test_warm_python); the tests that look at a
  run's own children start fresh interpreters (test_tracking);
- the children share the server's hash seed, and a warning the imports raised was shown by the
  server (once), not by each command;
- state GRAIL makes at import is per process across a fork (``grail.config.RUN_TOKEN`` is renewed in
  a forked child, as for any fork).
``GRAIL_TESTS_FRESH_PYTHON=1`` runs every command in a fresh interpreter instead, to check that
nothing depends on this server.
"""

from __future__ import annotations

import atexit
import functools
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import IO

# What any pipeline run imports, litellm (which a run imports when it asks the LLM) and mlflow (which
# a sweep's process imports for its closing table, and grail-compare and grail-analyze for their reading).
PRELOAD = ("grail.cli", "grail.pipeline", "grail.stages.simulate", "grail.stages.symbols", "grail.stages.domain",
           "grail.stages.plan", "grail.stages.analysis", "grail.stages.execution", "grail.llm.client", "litellm",
           "hydra._internal.utils", "hydra.core.utils", "mlflow.tracking",
           # and what a run's child Pythons import (grail.child_python): its MLflow process and its figure process
           "grail.tracking_worker", "mlflow.store.tracking.sqlalchemy_store", "grail.report.drawer",
           "grail.report.figures", "matplotlib.figure", "matplotlib.backends.backend_agg", "matplotlib.patches")
# (never a served module itself, nor grail.__main__: runpy warns when the module it runs was imported before)
MODULES = ("grail", "grail.compare", "grail.analyze")  # the ``python -m`` modules served; others start as usual
MAX_REQUEST = 1 << 20


# --- the server --------------------------------------------------------------------------------------------

def serve(path: str) -> None:
    """Import PRELOAD, then fork a child per request until stdin closes (the pytest process ended)."""
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    import grail.child_python

    grail.child_python.start_child = functools.partial(PythonChild, path)  # in the commands forked from here
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    listener.bind(path)
    listener.listen(64)
    wake_read, wake_write = os.pipe()
    os.set_blocking(wake_write, False)
    signal.set_wakeup_fd(wake_write)
    signal.signal(signal.SIGCHLD, lambda *_: None)  # wakes select through the pipe
    children: dict[int, socket.socket] = {}
    print("ready", flush=True)
    while True:
        readable, _, _ = select.select([listener, wake_read, sys.stdin], [], [])
        if sys.stdin in readable and not os.read(sys.stdin.fileno(), 1024):
            for pid in children:
                _signal(pid, signal.SIGKILL)
            return
        if wake_read in readable:
            os.read(wake_read, 4096)
            _reap(children)
        if listener in readable:
            connection, _ = listener.accept()
            message, fds, _, _ = socket.recv_fds(connection, MAX_REQUEST, 3)
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                # Close the sockets as objects: an fd closed under a live socket object would be closed
                # again when the object goes (as the command exits), by then someone else's file.
                for sock in (listener, connection, *children.values()):
                    sock.close()
                os.close(wake_read)
                os.close(wake_write)
                _become(json.loads(message), fds)  # raises SystemExit: the child never comes back here
            for fd in fds:
                os.close(fd)
            connection.sendall(json.dumps({"pid": pid}).encode())
            children[pid] = connection


def _reap(children: dict[int, socket.socket]) -> None:
    while children:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        connection = children.pop(pid, None)
        if connection is not None:
            try:
                connection.sendall(json.dumps({"returncode": os.waitstatus_to_exitcode(status)}).encode())
            except OSError:  # the client went away
                pass
            connection.close()


def _signal(pid: int, signum: int) -> None:
    try:
        os.kill(pid, signum)
    except ProcessLookupError:
        pass


def _become(request: dict, fds: list[int]) -> None:
    """Turn this forked child into ``python -m <module> <args>`` run in ``cwd`` with ``env`` (never returns)."""
    import runpy
    import types

    signal.set_wakeup_fd(-1)
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    if request.get("new_session"):
        os.setsid()
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    sys.modules["__main__"] = types.ModuleType("__main__")
    if "code" in request:  # ``python -c``: the code in a fresh __main__, the current folder first on sys.path
        sys.path[0] = ""
        sys.argv = ["-c", *request["args"]]
        exec(compile(request["code"], "<string>", "exec"), sys.modules["__main__"].__dict__)
        sys.exit(0)
    sys.path[0] = os.getcwd()  # as ``python -m`` puts it
    sys.argv = ["-m", *request["args"]]
    runpy._run_module_as_main(request["module"], alter_argv=True)  # what ``python -m`` runs
    sys.exit(0)


# --- the client --------------------------------------------------------------------------------------------

_SERVER: dict[str, object] = {}
_LOCK = threading.Lock()


def _server_path() -> str | None:
    """The socket of this process's server, started on first use; None when it cannot start."""
    with _LOCK:
        if "path" not in _SERVER:
            folder = tempfile.mkdtemp(prefix="grail-warm-")
            path = os.path.join(folder, "socket")
            env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
            process = subprocess.Popen([sys.executable, __file__, path], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       env=env, cwd=folder, text=True)
            ready = process.stdout.readline().strip() == "ready"
            _SERVER.update(path=path if ready else None, process=process, folder=folder)
            atexit.register(_stop_server)
        return _SERVER["path"]  # type: ignore[return-value]


def _stop_server() -> None:
    process = _SERVER.get("process")
    if isinstance(process, subprocess.Popen) and process.poll() is None:
        process.stdin.close()
        process.wait(timeout=30)
    if isinstance(_SERVER.get("folder"), str):
        shutil.rmtree(_SERVER["folder"], ignore_errors=True)


def _served(command: list[str], code: bool) -> str | None:
    """The module of a ``python -m <module> ...`` command the server runs (``-c`` for ``python -c``
    code, when the caller asks for that), else None."""
    if os.environ.get("GRAIL_TESTS_FRESH_PYTHON") or len(command) < 3 or command[0] != sys.executable:
        return None
    if command[1] == "-c" and code:
        return "-c"
    return command[2] if command[1] == "-m" and command[2] in MODULES else None


class _Forked:
    """A process the server forked for ``request``, ``fds`` its stdin, stdout and stderr (closed here
    once sent): its ``pid`` (its own process), ``returncode``, ``poll``, ``wait`` and ``kill``, as a Popen's."""

    def __init__(self, path: str, request: dict, fds: list[int], args: list[str]) -> None:
        self.args, self.returncode = args, None
        self._connection = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            self._connection.connect(path)
            socket.send_fds(self._connection, [json.dumps(request).encode()], fds)
        finally:
            for fd in fds:
                os.close(fd)
        self.pid = json.loads(self._connection.recv(MAX_REQUEST))["pid"]

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            self._connection.settimeout(timeout)
            try:
                answer = self._connection.recv(MAX_REQUEST)
            except (TimeoutError, BlockingIOError):  # (BlockingIOError: poll's timeout of 0)
                raise subprocess.TimeoutExpired(self.args, timeout) from None
            self._connection.close()
            self.returncode = json.loads(answer)["returncode"] if answer else -signal.SIGKILL  # the server died
        return self.returncode

    def poll(self) -> int | None:
        try:
            return self.wait(0.0)
        except subprocess.TimeoutExpired:
            return None

    def kill(self) -> None:
        if self.returncode is None:
            _signal(self.pid, signal.SIGKILL)


class WarmProcess(_Forked):
    """What the tests use of :class:`subprocess.Popen` (``pid``, ``returncode``, ``poll``, ``wait``,
    ``communicate``, ``kill``) for a command the server forked: ``pid`` is the command's own process."""

    def __init__(self, command: list[str], module: str, path: str, cwd: Path | str, env: dict[str, str] | None,
                 capture: bool, new_session: bool) -> None:
        request = {"args": command[3:], "cwd": str(Path(cwd).resolve()), "env": dict(os.environ if env is None else env),
                   "new_session": new_session, **({"code": command[2]} if module == "-c" else {"module": module})}
        ends = [os.open(os.devnull, os.O_RDONLY)]
        self._pipes: list[int] = []
        for _ in ("stdout", "stderr"):
            if capture:
                read, write = os.pipe()
                self._pipes.append(read)
                ends.append(write)
            else:
                ends.append(os.open(os.devnull, os.O_WRONLY))
        self._outputs: dict[int, bytes] = {}
        self._readers = [threading.Thread(target=_drain, args=(fd, self._outputs), daemon=True) for fd in self._pipes]
        for reader in self._readers:
            reader.start()
        super().__init__(path, request, ends, command)

    def communicate(self, timeout: float | None = None) -> tuple[str | None, str | None]:
        self.wait(timeout)
        for reader in self._readers:
            reader.join()
        if not self._pipes:
            return None, None
        return _text(self._outputs, self._pipes[0]), _text(self._outputs, self._pipes[1])


class PythonChild(_Forked):
    """A run's child Python (:func:`grail.child_python.start_python_child`) forked from the server:
    ``stdin`` and ``stdout`` are pipes to it (buffered as Popen's ``bufsize`` says), stderr is the
    caller's file; it runs in this process's folder, with its environment and ``sys.path``."""

    def __init__(self, path: str, entry: str, stderr: IO[bytes], bufsize: int) -> None:
        from grail.child_python import _BOOT

        child_stdin, self_stdin = os.pipe()
        self_stdout, child_stdout = os.pipe()
        args = [json.dumps(sys.path), entry]  # the child runs what a fresh one runs: python -I -c _BOOT *args
        request = {"code": _BOOT, "args": args, "cwd": os.getcwd(), "env": dict(os.environ)}
        super().__init__(path, request, [child_stdin, child_stdout, os.dup(stderr.fileno())], ["python-child", entry])
        self.stdin, self.stdout = open(self_stdin, "wb", buffering=bufsize), open(self_stdout, "rb", buffering=bufsize)


def popen(command: list[str], *, cwd: Path | str, env: dict[str, str] | None = None, capture: bool = True,
          new_session: bool = False, code: bool = False) -> subprocess.Popen | WarmProcess:
    """``subprocess.Popen(command, cwd=..., env=..., stdin=DEVNULL, text=True)`` with stdout and stderr
    as pipes (``capture``) or /dev/null; a ``python -m grail`` command is forked from the server, and
    with ``code`` a ``python -c`` one too (a test that looks at what its code imports starts it itself)."""
    module = _served(command, code)
    path = _server_path() if module else None
    if path is None:
        where = subprocess.PIPE if capture else subprocess.DEVNULL
        return subprocess.Popen(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=where, stderr=where,
                                text=True, start_new_session=new_session)
    return WarmProcess(command, module, path, cwd, env, capture, new_session)


def run(command: list[str], *, cwd: Path | str, env: dict[str, str] | None = None, timeout: float | None = None,
        new_session: bool = False, code: bool = False) -> subprocess.CompletedProcess:
    """``subprocess.run(command, cwd=..., env=..., capture_output=True, text=True, timeout=...)``, with stdin
    from /dev/null; a ``python -m grail`` command is forked from the server (``code``: see :func:`popen`)."""
    process = popen(command, cwd=cwd, env=env, new_session=new_session, code=code)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        raise subprocess.TimeoutExpired(command, timeout, out, err) from None
    return subprocess.CompletedProcess(command, process.returncode, out, err)


def _drain(fd: int, into: dict[int, bytes]) -> None:
    chunks = []
    with open(fd, "rb", closefd=True) as stream:
        while chunk := stream.read1(1 << 16):
            chunks.append(chunk)
    into[fd] = b"".join(chunks)


def _text(outputs: dict[int, bytes], fd: int) -> str:
    return outputs.get(fd, b"").decode().replace("\r\n", "\n").replace("\r", "\n")  # as text=True reads it


if __name__ == "__main__":
    sys.path[0] = str(Path(__file__).resolve().parents[1])  # the repository (not tests/), as ``python -m`` there
    serve(sys.argv[1])
