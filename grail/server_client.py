"""What a process does to have the GRAIL server (:mod:`grail.server`) run a command: find its
socket, hand it the command with this process's stdin, stdout and stderr, pass signals on, and end
as the command ended; or run the command itself when no server runs, when it runs other code
(its module files changed, another ``sys.path``), or with ``GRAIL_SERVER=off``.

The ``grail``, ``grail-compare`` and ``grail-analyze`` commands and ``python -m grail`` start here
(:func:`launch`), so this module imports nothing but the standard library: a command that finds no
server has paid a few milliseconds for looking. A run's child Pythons (its MLflow and figure
processes) are asked for through :func:`start_child_here` when the run itself was forked by the
server.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import IO, NoReturn

COMMANDS = {"grail": "grail.cli:main", "grail-compare": "grail.compare:main", "grail-analyze": "grail.analyze:main"}
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)  # from the caller to its command
MAX_MESSAGE = 1 << 20


def _disabled() -> bool:
    return os.environ.get("GRAIL_SERVER", "").strip().lower() in ("off", "0", "false", "no")


# --- where a server listens ----------------------------------------------------------------------------------

def server_folder() -> Path:
    """The user's folder of servers (mode 0700): ``$XDG_RUNTIME_DIR/grail-<uid>``, else in the temp folder."""
    base = os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    return Path(base) / f"grail-{os.getuid()}"


def socket_path() -> Path:
    """The socket of the server for this Python and this GRAIL (one per interpreter and installation)."""
    grail_folder = Path(__file__).resolve().parent
    key = hashlib.sha256(f"{sys.executable}\0{grail_folder}".encode()).hexdigest()[:12]
    return server_folder() / f"server-{key}.sock"


def signal_process(pid: int, signum: int) -> None:
    try:
        os.kill(pid, signum)
    except ProcessLookupError:
        pass


# --- a process the server forked, seen from the process that asked for it -----------------------------------

class Refused(Exception):
    """The server would not run the command (its code changed, another ``sys.path``, stopping): the
    caller runs it itself. ``stale``: because its code changed."""

    def __init__(self, reason: str, stale: bool = False) -> None:
        super().__init__(reason)
        self.stale = stale


class Forked:
    """A process the server forked for ``command``, ``fds`` its stdin, stdout and stderr (closed here
    once sent): its ``pid`` (its own process), ``returncode``, ``poll``, ``wait`` and ``kill``, as a
    Popen's. Raises :class:`Refused`, or OSError when no server answers at ``path``."""

    def __init__(self, path: str, command: dict, fds: list[int], args: list[str]) -> None:
        self.args, self.returncode, self.lost = args, None, False
        self._connection = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            self._connection.connect(path)
            socket.send_fds(self._connection, [json.dumps({"command": command}).encode()], fds)
            answer = json.loads(self._connection.recv(MAX_MESSAGE) or b'{"refused": "the GRAIL server stopped"}')
        except BaseException:
            self._connection.close()
            raise
        finally:
            for fd in fds:
                os.close(fd)
        if "refused" in answer:
            self._connection.close()
            raise Refused(answer["refused"], bool(answer.get("stale")))
        self.pid: int = answer["pid"]

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            self._connection.settimeout(timeout)
            try:
                answer = self._connection.recv(MAX_MESSAGE)
            except (TimeoutError, BlockingIOError):  # (BlockingIOError: poll's timeout of 0)
                raise subprocess.TimeoutExpired(self.args, timeout) from None
            self._connection.close()
            self.lost = not answer  # the server died: the command's end is not known
            self.returncode = json.loads(answer)["returncode"] if answer else -signal.SIGKILL
        return self.returncode

    def poll(self) -> int | None:
        try:
            return self.wait(0.0)
        except subprocess.TimeoutExpired:
            return None

    def kill(self) -> None:
        if self.returncode is None:
            signal_process(self.pid, signal.SIGKILL)


class PythonChild(Forked):
    """A run's child Python (:func:`grail.child_python.start_python_child`) forked from the server:
    ``stdin`` and ``stdout`` are pipes to it (buffered as Popen's ``bufsize`` says), stderr is the
    caller's file; it runs in this process's folder, with its environment and ``sys.path``."""

    def __init__(self, path: str, entry: str, stderr: IO[bytes], bufsize: int) -> None:
        from grail.child_python import _BOOT

        child_stdin, self_stdin = os.pipe()
        self_stdout, child_stdout = os.pipe()
        args = [json.dumps(sys.path), entry]  # the child runs what a fresh one runs: python -I -c _BOOT *args
        command = {"code": _BOOT, "args": args, "cwd": os.getcwd(), "env": dict(os.environ), "umask": _umask(),
                   "child": True}
        try:
            super().__init__(path, command, [child_stdin, child_stdout, os.dup(stderr.fileno())],
                             ["python-child", entry])
        except BaseException:
            os.close(self_stdin)
            os.close(self_stdout)
            raise
        self.stdin, self.stdout = open(self_stdin, "wb", buffering=bufsize), open(self_stdout, "rb", buffering=bufsize)


def _umask() -> int:
    """This process's umask (reading it means setting it: set back at once)."""
    mask = os.umask(0o22)
    os.umask(mask)
    return mask


def start_child_here(path: str, entry: str, stderr: IO[bytes], bufsize: int) -> PythonChild | subprocess.Popen:
    """``grail.child_python.start_child`` in a command this server forked: the child forked from the
    server too, or a fresh interpreter when the server cannot (it stopped, or its code changed)."""
    from grail.child_python import _start_fresh

    try:
        return PythonChild(path, entry, stderr, bufsize)
    except (Refused, OSError):
        return _start_fresh(entry, stderr, bufsize)


# --- the callers: grail, grail-compare, grail-analyze, python -m grail ---------------------------------------

def launch(command: str) -> None:
    """Run ``command`` (a key of :data:`COMMANDS`) through this user's GRAIL server when one runs for
    this Python and GRAIL, else in this process, as without a server."""
    entry = COMMANDS[command]
    if not _disabled():
        code = _through_server(entry)
        if code is not None:
            end_as(code)
    module, function = entry.split(":")
    getattr(__import__(module, fromlist=[function]), function)()


def grail() -> None:
    """The ``grail`` command."""
    launch("grail")


def grail_compare() -> None:
    """The ``grail-compare`` command."""
    launch("grail-compare")


def grail_analyze() -> None:
    """The ``grail-analyze`` command."""
    launch("grail-analyze")


def _through_server(entry: str) -> int | None:
    """The command's exit code (negative: the signal that ended it) when the server ran it, else None."""
    path = socket_path()
    if not path.exists():
        return None
    command = {"entry": entry, "argv0": sys.argv[0], "args": sys.argv[1:], "cwd": os.getcwd(), "umask": _umask(),
               "env": dict(os.environ), "sys_path": sys.path, "bound": True}
    try:
        process = Forked(str(path), command, [os.dup(fd) for fd in (0, 1, 2)], sys.argv)
    except Refused as refused:
        if refused.stale:
            print(f"grail-server: {refused}: this command runs in a fresh Python; the server restarts on the "
                  f"new code", file=sys.stderr)
        return None
    except OSError:  # no server answers there (it died), or this process has no stdin, stdout or stderr
        return None
    for signum in FORWARDED:
        signal.signal(signum, lambda received, _frame: signal_process(process.pid, received))
    code = process.wait()
    if process.lost:
        print("grail-server: the GRAIL server stopped while it ran this command; its exit code is lost",
              file=sys.stderr)
        while Path(f"/proc/{process.pid}").exists():  # still running, adopted by the system: wait for its end
            time.sleep(0.2)
        return 1
    return code


def end_as(code: int) -> NoReturn:
    """End this process, streams flushed, with exit code ``code``, or (negative) killed by signal ``-code``."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # closed, or its reader has gone
            pass
    if code < 0:
        signal.signal(-code, signal.SIG_DFL)
        os.kill(os.getpid(), -code)
        time.sleep(1)
        os._exit(128 - code)
    os._exit(code)


def ask_server(control: dict) -> dict | None:
    """A control request's answer from the running server, or None when none runs."""
    path = socket_path()
    connection = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    try:
        connection.connect(str(path))
        connection.sendall(json.dumps(control).encode())
        answer = connection.recv(MAX_MESSAGE)
    except OSError:
        return None
    finally:
        connection.close()
    return json.loads(answer) if answer else None
