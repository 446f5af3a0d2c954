"""``grail-server``: a resident Python with GRAIL's modules imported that forks a child per command.

A ``grail`` command spends ~1.6 s of CPU importing Hydra, pandas, scikit-learn, HDBSCAN and
PyBullet before it starts, and its MLflow and figure processes (:mod:`grail.infra.child_python`) ~2 s
more importing mlflow, SQLAlchemy and matplotlib: on two cores, most of a short run such as
``experiment=symbols_only``. One server runs per Python and GRAIL installation, and only when
asked for: ``grail-server start`` starts one (it stops after an idle hour, or with ``grail-server stop``); with ``GRAIL_SERVER=auto``
a command that finds none starts one in the background (it imports once that command has ended and
stops after 30 idle minutes); ``GRAIL_SERVER=off`` uses none. A plain command leaves nothing running.

Only this user's own processes are served: the socket lives in a folder private to the user, a
caller checks that the listening process is its user's (SO_PEERCRED) before it sends anything, and
the server checks each caller's user, network namespace and resource limits as the kernel reports
them, so a sandboxed program (its own namespace, lowered hard limits, or user ``nobody``) is refused.

While one runs, ``grail``, ``grail-compare``, ``grail-analyze`` and ``python -m grail`` hand their command
to it over a socket private to the user, with their stdin, stdout and stderr (the terminal itself, so
progress bars and colours are as usual); a forked child runs the command with its arguments,
folder, environment and ``sys.path``, and forks the run's MLflow and figure processes from the
server too. The caller passes SIGINT, SIGTERM, SIGHUP and SIGQUIT on to the command and ends with
its exit code, or by the signal that ended it; when the caller dies, the command is killed.

A resident process holds memory (~0.35 GB) and runs what it imported, so a command runs in a
fresh interpreter, as without a server, whenever the server would run it otherwise:
- before each command it checks the files of every module it imported; when one changed (an edit,
  a ``pip install``) the command runs in a fresh interpreter, one line on stderr says so, and the
  server restarts itself on the new code once its running commands have ended;
- when the command's ``sys.path`` differs from the server's (another ``PYTHONPATH``, another folder
  put first), or its :func:`~grail.server.client.identity` does: what the interpreter and the
  imported modules read from the environment as they start (``PYTHON*``, ``OMP_NUM_THREADS`` and
  the other BLAS thread counts, ``MPL*``, the locale, ``TZ``, ``TMPDIR``, ``LD_*``), its flags
  (``-O``, ``-X dev``, ``-W``) and its resource limits (``ulimit``).
What still differs: the command has no controlling terminal (it writes to the caller's, whose
stdin, stdout and stderr it has; the umask is the caller's, and Ctrl-Z stops the caller, not the
command); the modules are in ``sys.modules`` even where the command would not have imported them;
without ``PYTHONHASHSEED`` the commands share the server's random hash seed.

What a caller does (find the socket, hand over the command, pass signals on) is
:mod:`grail.server.client`. The test suite runs its commands through the same server
(``tests/warm_python.py``).
"""

from __future__ import annotations

import argparse
import fcntl
import functools
import json
import os
import select
import signal
import socket
import sys
import time
from pathlib import Path
from typing import IO, NoReturn, Sequence

from grail.server.client import (FORWARDED, MAX_MESSAGE, NotOurs, ask_server, end_as, identity, identity_difference,
                                 peer_credentials, server_log, signal_process, socket_path, spawn_server,
                                 start_child_here)
from grail.stages import stage_modules

# What any pipeline run imports (every stage module of grail/stages/), mlflow's client (a sweep's closing
# table, grail-compare, grail-analyze), and what a run's child Pythons import: its MLflow process and its
# figure process.
# Not litellm: a run whose answers are cached never imports it, it is most of a server's start
# (~4 s) and memory, and it reads dozens of environment variables as it is imported. Never
# grail.__main__, grail.commands.compare or grail.commands.analyze: runpy warns when the module it runs as
# ``python -m`` was imported before (what they import is here).
PRELOAD = ("grail.commands.cli", "grail.pipeline", *stage_modules(), "grail.llm.client",
           "hydra.core.utils", "mlflow.tracking",
           "grail.tracking.worker", "mlflow.store.tracking.sqlalchemy_store", "grail.report.drawer",
           "grail.report.figures", "matplotlib.figure", "matplotlib.backends.backend_agg", "matplotlib.patches")
IDLE_MINUTES = 60.0  # a server ``grail-server start`` started
EXIT_BAD_INPUT = 2
EXIT_ANOTHER = 3  # a server that found another one starting or running for its socket


# --- the server ----------------------------------------------------------------------------------------------

def _process_facts(pid: int | str) -> tuple[int, str]:
    """What a process cannot change about itself without privileges: its network namespace and its
    resource limits (a sandboxed program has its own namespace, or hard limits it cannot raise)."""
    return os.stat(f"/proc/{pid}/ns/net").st_ino, Path(f"/proc/{pid}/limits").read_text()


def peer_refusal(pid: int) -> str | None:
    """Why the process ``pid`` (a caller of this user's, as SO_PEERCRED says) may not have a command
    run or stop the server: it is not where this server is (another network namespace, other
    resource limits: what a sandboxed program has), or None. Read from the kernel, never from the request."""
    try:
        network, limits = _process_facts(pid)
    except OSError:
        return f"process {pid} cannot be inspected"
    own_network, own_limits = _process_facts("self")
    if network != own_network:
        return "the caller runs in another network namespace"
    if limits != own_limits:
        return "this command's resource limits (ulimit) differ from the GRAIL server's"
    return None


def _module_files() -> dict[str, tuple[int, int]]:
    """Every imported module's file with its modification time and size: what the server runs."""
    files: dict[str, tuple[int, int]] = {}
    for module in list(sys.modules.values()):
        path = getattr(module, "__file__", None)
        if isinstance(path, str) and path not in files:
            try:
                info = os.stat(path)
            except OSError:
                continue
            files[path] = (info.st_mtime_ns, info.st_size)
    return files


def _first_change(files: dict[str, tuple[int, int]]) -> str | None:
    for path, seen in files.items():
        try:
            info = os.stat(path)
        except OSError:
            return path
        if (info.st_mtime_ns, info.st_size) != seen:
            return path
    return None


class _Server:
    """The accept-and-fork loop; ``watch_stdin``: stop when stdin closes (a test process's server)."""

    def __init__(self, path: str, watch_stdin: bool, idle_s: float | None, started_env: dict[str, str],
                 lock: IO) -> None:
        self.path, self.watch_stdin, self.idle_s, self.lock = path, watch_stdin, idle_s, lock
        self.started_env = started_env  # what the interpreter and its imports read: the callers' must be the same
        self.identity = identity(started_env)
        self.pid = os.getpid()
        self.children: dict[int, socket.socket] = {}  # pid -> its caller's connection (answered at its end)
        self.bound: set[int] = set()  # the commands killed when their caller goes (a terminal's grail)
        self.watched: dict[socket.socket, int] = {}  # callers still there -> their command's pid
        self.served, self.children_served, self.started = 0, 0, time.time()  # commands; child Pythons (code)
        self.stopping, self.stale = False, None
        self.files = _module_files()
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        if os.path.exists(path):
            os.unlink(path)  # a server that died left it: nothing answers there
        self.listener.bind(path)
        self.listener.listen(64)
        self.wake_read, wake_write = os.pipe()
        os.set_blocking(wake_write, False)
        self.wake_write = wake_write
        signal.set_wakeup_fd(wake_write)
        signal.signal(signal.SIGCHLD, lambda *_: None)  # wakes select through the pipe
        signal.signal(signal.SIGTERM, self._stop)
        signal.signal(signal.SIGINT, self._stop)

    def _stop(self, *_: object) -> None:
        self.stopping = True

    def loop(self) -> None:
        """Serve until stopped (stdin closed, SIGTERM, ``stop``, idle, or stale code), then wait for
        the commands still running; a stale server then restarts itself on the new code."""
        idle_since = time.monotonic()
        while True:
            if self.stopping or self.stale:
                self._close_listener()
                if not self.children:
                    break
            watched = [self.wake_read, *self.watched]
            if self.listener.fileno() >= 0:
                watched.append(self.listener)
            if self.watch_stdin:
                watched.append(sys.stdin)
            timeout = None
            if self.idle_s is not None and not self.children and not self.stopping:
                timeout = max(0.0, self.idle_s - (time.monotonic() - idle_since))
            readable, _, _ = select.select(watched, [], [], timeout)
            if self.children:
                idle_since = time.monotonic()  # idle is counted from the last command's end
            if not readable and timeout is not None:
                self.stopping = True  # idle for long enough
                continue
            if self.watch_stdin and sys.stdin in readable and not os.read(sys.stdin.fileno(), 1024):
                for pid in self.children:
                    signal_process(pid, signal.SIGKILL)
                self.stopping = True
            if self.wake_read in readable:
                os.read(self.wake_read, 4096)
                self._reap()
            for caller in [c for c in readable if c in self.watched]:
                pid = self.watched.pop(caller)  # a caller says nothing after its request: it has gone
                if pid in self.bound:
                    signal_process(pid, signal.SIGKILL)  # killed, or ended without waiting: so is its command
            if self.listener.fileno() >= 0 and self.listener in readable and self._accept():
                idle_since = time.monotonic()  # (a status request is not a use)
        self._close_listener()
        if self.stale and not self.watch_stdin:
            # the new code, in the environment this server started in (imports set variables, e.g.
            # scikit-learn's KMP_DUPLICATE_LIB_OK: it would not be the callers' any more)
            os.execve(sys.executable, [sys.executable, *sys.orig_argv[1:]], self.started_env)

    def _close_listener(self) -> None:
        if self.listener.fileno() >= 0:
            self.listener.close()
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass

    def _accept(self) -> bool:
        """Answer one request: fork its command (True), or answer a control request or a refusal.

        A caller killed at any moment costs the server nothing: one gone before its request was whole
        is dropped, and a command whose caller is gone before its pid could be sent runs (and is reaped)
        as if the caller had gone just after (see :meth:`loop`: a bound command is killed)."""
        connection, _ = self.listener.accept()
        fds: list[int] = []
        try:
            caller, uid, _ = peer_credentials(connection)
            if uid != os.getuid():  # another user's: nothing read, nothing answered
                raise OSError(f"uid {uid}")
            message, fds, _, _ = socket.recv_fds(connection, MAX_MESSAGE, 3)
            request = json.loads(message)
        except (OSError, ValueError):  # nothing, or not all of it: the caller went away
            for fd in fds:
                os.close(fd)
            connection.close()
            return False
        refusal = self._refusal(request, caller)
        if refusal is not None or "command" not in request:
            for fd in fds:
                os.close(fd)
            answer = refusal or self._control(request)
            try:
                connection.sendall(json.dumps(answer).encode())
            except OSError:
                pass
            connection.close()
            return False
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            # Close the sockets as objects: an fd closed under a live socket object would be closed
            # again when the object goes (as the command exits), by then someone else's file.
            for sock in (self.listener, connection, *self.children.values()):
                sock.close()
            self.lock.close()  # (the lock stays the server's: it is its open file, not this descriptor)
            os.close(self.wake_read)
            os.close(self.wake_write)
            become(request["command"], fds)  # never returns here
        for fd in fds:
            os.close(fd)
        if request["command"].get("child"):
            self.children_served += 1
        else:
            self.served += 1
        self.children[pid] = connection
        bound = bool(request["command"].get("bound"))
        try:
            connection.sendall(json.dumps({"pid": pid}).encode())
        except OSError:  # the caller went away meanwhile
            if bound:
                signal_process(pid, signal.SIGKILL)
            return True
        self.watched[connection] = pid
        if bound:
            self.bound.add(pid)
        return True

    def _refusal(self, request: dict, caller: int) -> dict | None:
        """Why this server must not run the command or stop (the caller then runs it itself), or None."""
        if "command" not in request and not request.get("stop"):
            return None  # a status request
        if why := peer_refusal(caller):
            return {"refused": why}
        if "command" not in request:
            return None
        if request["command"].get("child"):
            return None  # a child Python of a command forked from here: the code of that command, whatever changed
        changed = self.stale or _first_change(self.files)
        if changed:
            self.stale = changed
            return {"refused": f"GRAIL's code changed since the GRAIL server started ({changed})", "stale": True}
        wanted = request["command"].get("sys_path")
        if wanted is not None and wanted[1:] != sys.path[1:]:
            return {"refused": "this command's sys.path is not the GRAIL server's"}
        caller = request["command"].get("identity")
        if caller is not None and (differs := identity_difference(caller, self.identity)):
            return {"refused": f"this command's {differs} differs from the GRAIL server's"}
        if self.stopping:
            return {"refused": "the GRAIL server is stopping"}
        return None

    def _control(self, request: dict) -> dict:
        if request.get("stop"):
            self.stopping = True
        return {"pid": self.pid, "served": self.served, "children": self.children_served,
                "running": len(self.children), "started": self.started,
                "idle_minutes": None if self.idle_s is None else self.idle_s / 60, "stopping": self.stopping,
                "python": sys.executable, "modules": len(self.files)}

    def _reap(self) -> None:
        while self.children:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            caller = self.children.pop(pid, None)
            self.bound.discard(pid)
            if caller is not None:
                self.watched.pop(caller, None)
                try:
                    caller.sendall(json.dumps({"returncode": os.waitstatus_to_exitcode(status)}).encode())
                except OSError:  # the caller went away
                    pass
                caller.close()


def _lock(path: str) -> IO:
    """The server's lock on ``path`` (held while it lives: one server per socket), or exit
    :data:`EXIT_ANOTHER` when another server holds it."""
    lock = open(path + ".lock", "a")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"grail-server: another GRAIL server is starting or running for {path}", flush=True)
        raise SystemExit(EXIT_ANOTHER) from None
    return lock


def serve(path: str, watch_stdin: bool = False, idle_s: float | None = IDLE_MINUTES * 60,
          preload: Sequence[str] = PRELOAD, after: int = 0, log: str | None = None) -> None:
    """Import ``preload`` (once process ``after``, if given, has ended: the command that started this
    server runs on the cores meanwhile), then fork a child per command until stopped (see
    :meth:`_Server.loop`). ``log``: the starter's log this process writes to; the socket's log once
    this server holds the lock, removed when another server holds it."""
    import importlib
    import threading

    started_env = dict(os.environ)  # before any import changes it
    try:
        lock = _lock(path)
    except SystemExit:
        if log:
            Path(log).unlink(missing_ok=True)
        raise
    if log and os.path.exists(log):  # (a server restarting itself on new code renamed it already)
        os.replace(log, server_log(path))
    if after:
        print(f"waiting for the command that started this server (pid {after}) to end", flush=True)
    while after and os.path.exists(f"/proc/{after}"):
        time.sleep(0.1)
    for name in preload:
        importlib.import_module(name)
    if threading.active_count() != 1:  # a thread would not survive the fork, and could hold a lock there
        raise SystemExit(f"grail-server: error: importing {', '.join(preload)} started threads "
                         f"({', '.join(t.name for t in threading.enumerate())}); a server must fork from one thread")
    import grail.infra.child_python
    from grail.infra.startup import start_up_over

    grail.infra.child_python.start_child = functools.partial(start_child_here, path)  # in the commands forked from here
    start_up_over()
    server = _Server(path, watch_stdin, idle_s, started_env, lock)
    print("ready", flush=True)
    try:
        server.loop()
    finally:
        if os.getpid() == server.pid:  # (a forked command unwinds through here too: never its business)
            server._close_listener()


def become(command: dict, fds: list[int]) -> NoReturn:
    """Turn this forked child into the command (never returns): ``entry`` (``"module:function"``, a
    console script), ``module`` (``python -m``) or ``code`` (``python -c``), with ``args``, in
    ``cwd``, with ``env``, ``fds`` as its stdin, stdout and stderr, ``sys_path`` if given, and the
    signals of ``ignored_signals`` ignored."""
    import types

    signal.set_wakeup_fd(-1)
    for signum in (signal.SIGCHLD, signal.SIGTERM, *FORWARDED[2:]):
        signal.signal(signum, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for signum in command.get("ignored_signals", ()):  # ignored by the caller: so by its interpreter
        signal.signal(signum, signal.SIG_IGN)
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    if command.get("new_session"):
        os.setsid()
    os.chdir(command["cwd"])
    if "umask" in command:  # the files it writes get the caller's permissions, not the server's
        os.umask(command["umask"])
    os.environ.clear()
    os.environ.update(command["env"])
    if "dont_write_bytecode" in command:  # as the caller's interpreter (PYTHONDONTWRITEBYTECODE, -B)
        sys.dont_write_bytecode = command["dont_write_bytecode"]
    sys.modules["__main__"] = types.ModuleType("__main__")
    try:
        _run_command(command)
        code: int | None = 0
    except SystemExit as stop:
        code = _exit_code(stop)
    except KeyboardInterrupt:
        sys.excepthook(*sys.exc_info())
        code = None  # an interpreter ends by SIGINT then, so that its caller sees the interrupt
    except BaseException:  # noqa: BLE001  # printed as the interpreter prints it; exit code 1
        sys.excepthook(*sys.exc_info())
        code = 1
    _end_as_an_interpreter(code)


def _run_command(command: dict) -> None:
    import runpy

    if "code" in command:  # ``python -c``: the code in a fresh __main__, the current folder first on sys.path
        sys.path[0] = ""
        sys.argv = ["-c", *command["args"]]
        exec(compile(command["code"], "<string>", "exec"), sys.modules["__main__"].__dict__)
    elif "module" in command:
        sys.path[0] = os.getcwd()  # as ``python -m`` puts it
        sys.argv = ["-m", *command["args"]]
        runpy._run_module_as_main(command["module"], alter_argv=True)  # what ``python -m`` runs
    else:
        sys.path[:] = command["sys_path"]
        sys.argv = [command["argv0"], *command["args"]]
        module, function = command["entry"].split(":")
        getattr(__import__(module, fromlist=[function]), function)()


def _exit_code(stop: SystemExit) -> int:
    """The exit code of an interpreter ended by ``stop``: its number, 0 for None, else 1 (its text printed)."""
    if stop.code is None:
        return 0
    if isinstance(stop.code, int):
        return stop.code
    print(stop.code, file=sys.stderr)
    return 1


def _end_as_an_interpreter(code: int | None) -> NoReturn:
    """End as an interpreter ends (its other threads joined, its exit handlers run, its streams
    flushed; None: killed by SIGINT), but without tearing down the thousands of modules the server
    imported, which takes a quarter of a second and writes nothing."""
    import atexit
    import threading

    threading._shutdown()  # what the interpreter does first: its thread pools told to stop, other threads joined
    atexit._run_exitfuncs()
    end_as(-signal.SIGINT if code is None else code & 0xFF)  # (an exit status is a byte: sys.exit(-1) is 255)


# --- grail-server start | stop | status ----------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not argparse's usage block
        print(f"grail-server: error: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def _start(idle_minutes: float) -> int:
    running = ask_server({"status": True})
    if running is not None:
        print(f"grail-server: already running (pid {running['pid']}, {socket_path()})")
        return 0
    server, log = spawn_server(idle_minutes)
    another_until = time.monotonic() + 300  # (another: one a command started is on its way, if it lives)
    while server.poll() is None or server.returncode == EXIT_ANOTHER and time.monotonic() < another_until:
        if (status := ask_server({"status": True})) is not None:
            if server.returncode == EXIT_ANOTHER:
                print(f"grail-server: already running (pid {status['pid']}, {socket_path()})")
            else:
                print(f"grail-server: ready (pid {status['pid']}, {status['modules']} modules imported, stops "
                      f"after {idle_minutes:g} idle minutes; socket {socket_path()})")
            return 0
        time.sleep(0.1)
    if not log.exists():  # it held the lock, then failed: its words are in the socket's log
        log = server_log(str(socket_path()))
    lines = log.read_text(errors="replace").strip().splitlines() if log.exists() else []
    print(f"grail-server: error: the server did not start: {lines[-1] if lines else 'no output'} (log: {log})",
          file=sys.stderr)
    return 1


def _serve_main() -> None:
    """The server process, started by :func:`~grail.server.client.spawn_server` as a child Python
    (its arguments: ``<sys.path> <entry> <socket> <idle minutes> <pid to wait for, or 0> <log>``)."""
    path, idle_minutes, after, log = sys.argv[3], float(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
    serve(path, watch_stdin=False, idle_s=idle_minutes * 60, after=after, log=log)


def _stop() -> int:
    status = ask_server({"stop": True})
    if status is None:
        print("grail-server: not running")
        return 0
    if "refused" in status:
        print(f"grail-server: error: the server would not stop for this process: {status['refused']}", file=sys.stderr)
        return 1
    while Path(f"/proc/{status['pid']}").exists() or socket_path().exists():
        time.sleep(0.05)
    print(f"grail-server: stopped (pid {status['pid']}, {_count(status['served'], 'command')} served)")
    return 0


def _status() -> int:
    status = ask_server({"status": True})
    if status is None:
        print("grail-server: not running")
        return 1
    up = time.time() - status["started"]
    print(f"grail-server: running (pid {status['pid']}, up {up / 60:.1f} min, {_count(status['served'], 'command')} "
          f"served and {_count(status['children'], 'child Python')}, {_count(status['running'], 'process')} running, "
          f"{status['modules']} modules imported; socket {socket_path()})")
    return 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 'es' if noun.endswith('s') else 's'}"


def main(argv: Sequence[str] | None = None) -> None:
    """``grail-server start [--idle-minutes M] | stop | status``."""
    parser = _Parser(prog="grail-server", description="A resident Python that runs grail commands with GRAIL's "
                     "modules already imported. Opt-in: only this command starts one (GRAIL_SERVER unset or "
                     "manual), or GRAIL_SERVER=auto lets a command start one; off: none is used.")
    actions = parser.add_subparsers(dest="action", required=True, parser_class=_Parser)
    start = actions.add_parser("start", help="start the server in the background (if none runs)")
    start.add_argument("--idle-minutes", type=float, default=IDLE_MINUTES,
                       help=f"stop after this many minutes without a command (default {IDLE_MINUTES:g})")
    actions.add_parser("stop", help="stop it once its running commands have ended")
    actions.add_parser("status", help="say whether it runs (exit code 1 when not)")
    args = parser.parse_args(argv)
    if args.action == "start" and not args.idle_minutes > 0:
        parser.error(f"--idle-minutes={args.idle_minutes:g}: give a number of minutes > 0")
    try:
        code = {"start": lambda: _start(args.idle_minutes), "stop": _stop, "status": _status}[args.action]()
    except NotOurs as not_ours:
        print(f"grail-server: error: not using the server socket: {not_ours}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    sys.exit(code)


if __name__ == "__main__":
    main()
