"""What a process does to have the GRAIL server (:mod:`grail.server.daemon`) run a command: find its
socket, hand it the command with this process's stdin, stdout and stderr, pass signals on, and end
as the command ended; or run the command itself when no server runs, when the server would run it
otherwise than a fresh interpreter (its module files changed, another ``sys.path``, another
:func:`identity`), or with ``GRAIL_SERVER=off``. ``GRAIL_SERVER`` (:func:`server_mode`) also says
whether a command that finds no server starts one in the background for the commands after it.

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
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import IO, NoReturn

COMMANDS = {"grail": "grail.commands.cli:main", "grail-compare": "grail.commands.compare:main", "grail-analyze": "grail.commands.analyze:main"}
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)  # from the caller to its command
MAX_MESSAGE = 1 << 20
AUTO_IDLE_MINUTES = 30.0  # a server a command started (GRAIL_SERVER=auto)
MODES = ("auto", "manual", "off")
OFF = ("off", "0", "false", "no")
# A command asks for what it prints and goes: it starts no server (a tab completion, --help, --cfg).
INFORMATIONAL = ("-h", "--help", "--hydra-help", "-i", "--info", "-c", "--cfg", "-sc", "--shell-completion",
                 "--version")
# What an interpreter and the modules a server imported read from the environment as they start or
# are imported (thread pools of numpy's BLAS, matplotlib's folder, the locale of stdio, the time
# zone, the temp folder, the dynamic loader, the interpreter's own PYTHON* settings): a server
# started under other values would run the command otherwise than a fresh interpreter.
IMPORT_TIME_ENV = ("PYTHON", "OMP_", "OPENBLAS_", "MKL_", "NUMEXPR_", "VECLIB_", "BLIS_", "GOTO_", "KMP_", "MPL",
                   "LD_", "LANG", "LC_", "TZ", "TMPDIR", "TEMP", "TMP", "MALLOC_", "CUDA_")
# Of those, what a server need not share with its callers: PYTHONPATH is sys.path (compared on its
# own); PYTHONDONTWRITEBYTECODE is the caller's per command (sys.dont_write_bytecode, as is -B:
# `make` unsets it, a shell may not); MPLBACKEND is only what pyplot would open, and GRAIL draws
# on matplotlib's Agg canvas, never through pyplot (`make` sets it, a shell may not).
NOT_IDENTITY = ("PYTHONPATH", "PYTHONDONTWRITEBYTECODE", "MPLBACKEND")


def server_mode(command: str = "grail") -> str:
    """``GRAIL_SERVER``: ``manual`` (unset) uses a server only when ``grail-server start`` started
    one, so a plain command leaves nothing running; ``auto`` (opt-in) also starts one in the
    background when none runs; ``off`` never uses one."""
    value = os.environ.get("GRAIL_SERVER", "").strip().lower()
    if value in OFF:
        return "off"
    if value in MODES:
        return value
    if value:
        print(f"{command}: error: GRAIL_SERVER={os.environ['GRAIL_SERVER']}: choose one of: {', '.join(MODES)}",
              file=sys.stderr)
        raise SystemExit(2)
    return "manual"


def identity(environment: dict[str, str] | None = None) -> dict:
    """What makes a Python run a command as it does beyond its code and ``sys.path``: the
    environment it started and imported under (:data:`IMPORT_TIME_ENV` of ``environment``, else of
    ``os.environ``, but :data:`NOT_IDENTITY`), its interpreter flags and warning
    options, its resource limits (``ulimit``). A server runs a command only when the caller's
    identity is the server's, as JSON reads it."""
    import resource

    environment = os.environ if environment is None else environment
    env = {k: v for k, v in environment.items() if k.startswith(IMPORT_TIME_ENV) and k not in NOT_IDENTITY}
    flags = {name: getattr(sys.flags, name) for name in sys.flags.__match_args__ if name != "dont_write_bytecode"}
    limits = {name: resource.getrlimit(getattr(resource, name)) for name in dir(resource) if name.startswith("RLIMIT_")}
    return json.loads(json.dumps({"env": env, "flags": flags, "warnoptions": sys.warnoptions,
                                  "xoptions": sys._xoptions, "limits": limits}))


def identity_difference(caller: dict, server: dict) -> str | None:
    """What differs between a caller's :func:`identity` and the server's, in words, or None."""
    for name in sorted(set(caller["env"]) | set(server["env"])):
        if caller["env"].get(name) != server["env"].get(name):
            return f"{name} (read as modules are imported)"
    for key, what in (("flags", "interpreter flags"), ("warnoptions", "warning options (-W)"),
                      ("xoptions", "-X options"), ("limits", "resource limits (ulimit)")):
        if caller[key] != server[key]:
            return what
    return None


# --- where a server listens ----------------------------------------------------------------------------------

def server_folder() -> Path:
    """The user's folder of servers (mode 0700): ``$XDG_RUNTIME_DIR/grail-<uid>``, else in the temp folder."""
    base = os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    return Path(base) / f"grail-{os.getuid()}"


def socket_path() -> Path:
    """The socket of the server for this Python and this GRAIL (one per interpreter and installation)."""
    grail_folder = Path(__file__).resolve().parents[1]
    key = hashlib.sha256(f"{sys.executable}\0{grail_folder}".encode()).hexdigest()[:12]
    return server_folder() / f"server-{key}.sock"


def server_log(socket: str | Path) -> Path:
    """The log of the server that listens (or listened) on ``socket``: its start, or why it could not start."""
    return Path(socket).with_suffix(".log")


def signal_process(pid: int, signum: int) -> None:
    try:
        os.kill(pid, signum)
    except ProcessLookupError:
        pass


class NotOurs(OSError):
    """A server socket this user cannot prove is its own: its folder is another user's or open to
    others, or another user listens on it. Nothing is sent to it."""


def folder_problem(folder: Path) -> str | None:
    """Why ``folder`` is not private to this user (owned by it, mode 0700 or stricter), or None."""
    info = folder.stat()
    if info.st_uid != os.getuid():
        return f"{folder} belongs to uid {info.st_uid}, not to you (uid {os.getuid()})"
    if info.st_mode & 0o077:
        return f"{folder} has mode {info.st_mode & 0o777:o}, open to others; it must be 700"
    return None


def peer_credentials(connection: socket.socket) -> tuple[int, int, int]:
    """The (pid, uid, gid) of the process at the other end of a Unix socket, as the kernel says (SO_PEERCRED)."""
    size = struct.calcsize("3i")
    pid, uid, gid = struct.unpack("3i", connection.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, size))
    return pid, uid, gid


def connect_to_own(path: str | Path) -> socket.socket:
    """A connection to the server at ``path``, made only when it is this user's own: its folder is
    private to this user and the listening process runs as this user (checked before anything is
    sent). Raises :class:`NotOurs` otherwise, OSError when nothing answers there."""
    path = Path(path)
    problem = folder_problem(path.parent)
    if problem:
        raise NotOurs(problem)
    connection = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    try:
        connection.connect(str(path))
        _, uid, _ = peer_credentials(connection)
        if uid != os.getuid():
            raise NotOurs(f"{path} is served by uid {uid}, not by you (uid {os.getuid()})")
    except BaseException:
        connection.close()
        raise
    return connection


def private_server_folder() -> Path:
    """:func:`server_folder`, made if need be; refused (SystemExit, one line) unless it is the user's, mode 0700."""
    folder = server_folder()
    folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    if problem := folder_problem(folder):
        raise SystemExit(f"grail-server: error: the server folder is not private to this user: {problem}")
    return folder


def spawn_server(idle_minutes: float, after: int | None = None) -> tuple[subprocess.Popen, Path]:
    """Start a server process for :func:`socket_path` in its own session (it outlives its starter)
    and return it with its log. It runs this Python with no options (no ``-I``: the
    ``PYTHON*`` settings apply to it as to its callers) with this process's ``sys.path``, in the
    private server folder (so no ``grail`` folder of the current one comes first), in this
    process's environment: its :func:`~grail.server.client.identity` is its starter's. With
    ``after`` (a pid) it imports nothing until that process has ended."""
    from grail.infra.child_python import _BOOT

    folder = private_server_folder()
    # the server's own words (its start, or why it could not start) go to a log of this starter's; the
    # server that wins the lock renames it to the socket's log, so a losing starter never overwrites that
    log = server_log(socket_path()).with_suffix(f".{os.getpid()}.log")
    with open(log, "wb") as out:
        server = subprocess.Popen([sys.executable, "-c", _BOOT, json.dumps(sys.path), "grail.server.daemon:_serve_main",
                                   str(socket_path()), str(idle_minutes), str(after or 0), str(log)],
                                  stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT, cwd=folder,
                                  start_new_session=True)
    return server, log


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
    Popen's. Raises :class:`Refused`, :class:`NotOurs` when the server at ``path`` is not this
    user's own (nothing is sent), or OSError when no server answers there."""

    def __init__(self, path: str, command: dict, fds: list[int], args: list[str]) -> None:
        self.args, self.returncode, self.lost = args, None, False
        try:
            self._connection = connect_to_own(path)
        except BaseException:
            for fd in fds:
                os.close(fd)
            raise
        try:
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
    """A run's child Python (:func:`grail.infra.child_python.start_python_child`) forked from the server:
    ``stdin`` and ``stdout`` are pipes to it (buffered as Popen's ``bufsize`` says), stderr is the
    caller's file; it runs in this process's folder, with its environment and ``sys.path``."""

    def __init__(self, path: str, entry: str, stderr: IO[bytes], bufsize: int) -> None:
        from grail.infra.child_python import _BOOT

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
    """``grail.infra.child_python.start_child`` in a command this server forked: the child forked from the
    server too, or a fresh interpreter when the server cannot (it stopped, or its code changed)."""
    from grail.infra.child_python import _start_fresh

    try:
        return PythonChild(path, entry, stderr, bufsize)
    except (Refused, OSError):
        return _start_fresh(entry, stderr, bufsize)


# --- the callers: grail, grail-compare, grail-analyze, python -m grail ---------------------------------------

def launch(command: str) -> None:
    """Run ``command`` (a key of :data:`COMMANDS`) through this user's GRAIL server when one runs for
    this Python and GRAIL, else in this process, as without a server; in ``auto`` mode, when none
    runs, start one in the background for the commands after this one."""
    entry = COMMANDS[command]
    mode = server_mode(command)
    if mode != "off":
        code = _through_server(entry)
        if code is not None:
            end_as(code)
        if mode == "auto" and not any(arg.split("=", 1)[0] in INFORMATIONAL for arg in sys.argv[1:]):
            _start_in_background()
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


def _start_in_background() -> None:
    """Start a server for the commands after this one, when none answers (this command runs here,
    now, as it would have without one); one line on stderr says so."""
    try:
        if ask_server({"status": True}) is not None:
            return  # it runs, and stepped aside for this command
    except NotOurs:
        return  # (said once already, as this command looked for a server)
    try:
        spawn_server(AUTO_IDLE_MINUTES, after=os.getpid())  # its imports wait: this command needs the cores
    except (OSError, SystemExit) as failed:  # no private folder to put it in: the command runs as without one
        print(f"grail-server: not started: {failed}", file=sys.stderr)
        return
    print(f"grail-server: starting a GRAIL server in the background: the next commands run in it, without "
          f"importing (it stops after {AUTO_IDLE_MINUTES:g} idle minutes, or with `grail-server stop`; "
          f"GRAIL_SERVER=manual or off: none is started)", file=sys.stderr)


def _through_server(entry: str) -> int | None:
    """The command's exit code (negative: the signal that ended it) when the server ran it, else None."""
    path = socket_path()
    if not path.exists():
        return None
    # a signal this process was started with ignored (SIGINT of a job started with `&` or nohup) is
    # ignored by the command too, as a fresh interpreter would ignore it, and not passed on
    ignored = [int(signum) for signum in FORWARDED if signal.getsignal(signum) == signal.SIG_IGN]
    command = {"entry": entry, "argv0": sys.argv[0], "args": sys.argv[1:], "cwd": os.getcwd(), "umask": _umask(),
               "env": dict(os.environ), "sys_path": sys.path, "identity": identity(),
               "dont_write_bytecode": sys.dont_write_bytecode, "bound": True, "ignored_signals": ignored}
    try:
        process = Forked(str(path), command, [os.dup(fd) for fd in (0, 1, 2)], sys.argv)
    except NotOurs as not_ours:
        print(f"grail-server: not using the server at {path}: {not_ours}; this command runs in this process",
              file=sys.stderr)
        return None
    except Refused as refused:
        if refused.stale:
            print(f"grail-server: {refused}: this command runs in a fresh Python; the server restarts on the "
                  f"new code", file=sys.stderr)
        return None
    except OSError:  # no server answers there (it died), or this process has no stdin, stdout or stderr
        return None
    for signum in FORWARDED:
        if signum not in ignored:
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
    try:
        connection = connect_to_own(socket_path())
    except NotOurs:
        raise
    except OSError:
        return None
    try:
        connection.sendall(json.dumps(control).encode())
        answer = connection.recv(MAX_MESSAGE)
    except OSError:
        return None
    finally:
        connection.close()
    return json.loads(answer) if answer else None
