"""The suite's GRAIL server (:mod:`grail.server.daemon`, the product's ``grail-server``), one per pytest process.

Why: ``make test`` runs ``python -m grail`` about a hundred times, and each fresh interpreter spends
~2 s of CPU importing Hydra, pandas, scikit-learn, HDBSCAN and PyBullet (and ~4 s more for litellm
on a run that asks the LLM) before it does anything: on two cores, a fifth of the suite. Each
pytest process starts a server once (``python tests/warm_python.py <socket>``: it stops when the
pytest process's pipe to it closes); :func:`run` and :func:`popen` send it a command, and a forked
child runs the module exactly as ``python -m`` does (``runpy``, a fresh ``__main__``), in the
command's folder, with its environment, arguments and stdio, and exits as that interpreter would
(``atexit``, exit code, or the signal that killed it). A command forked from here starts its own
child Pythons (its MLflow and figure processes) through the server too, as under ``grail-server``.

What differs from a fresh interpreter is what differs under ``grail-server`` (:mod:`grail.server.daemon`),
and these tests do not mind. This server imports litellm too (most runs of the suite ask the
offline responder, through litellm), and what litellm imports on its first request
(:func:`first_request_modules`): of the modules that read the environment on import, only
litellm's ``LITELLM_LOCAL_MODEL_COST_MAP`` matters, and every command of the suite sets it to
``True``, as the server's own environment does; the tests about what a run imports, or which children it
starts, start their interpreters themselves (test_llm, test_figures_worker, test_tracking);
``popen`` answers the command's own pid (a test may signal it) and its exit status.
``GRAIL_TESTS_FRESH_PYTHON=1`` runs every command in a fresh interpreter instead, to check that
nothing depends on this server.
"""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from grail.server.daemon import PRELOAD, serve
from grail.server.client import Forked, Refused

MODULES = ("grail", "grail.commands.compare", "grail.commands.analyze")  # the ``python -m`` modules served; others start as usual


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


class WarmProcess(Forked):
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


def popen(command: list[str], *, cwd: Path | str, env: dict[str, str] | None = None, capture: bool = True,
          new_session: bool = False, code: bool = False) -> subprocess.Popen | WarmProcess:
    """``subprocess.Popen(command, cwd=..., env=..., stdin=DEVNULL, text=True)`` with stdout and stderr
    as pipes (``capture``) or /dev/null; a ``python -m grail`` command is forked from the server, and
    with ``code`` a ``python -c`` one too (a test that looks at what its code imports starts it itself)."""
    module = _served(command, code)
    path = _server_path() if module else None
    if path is not None:
        try:
            return WarmProcess(command, module, path, cwd, env, capture, new_session)
        except (Refused, OSError):  # the server stopped (its code changed): as usual
            pass
    where = subprocess.PIPE if capture else subprocess.DEVNULL
    return subprocess.Popen(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=where, stderr=where,
                            text=True, start_new_session=new_session)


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


# --- the server ----------------------------------------------------------------------------------------------

# A request the offline responder answers (its candidate skill): the warm-up of the first request below.
FIRST_PROMPT = ("Row 1, Time 0.0 s: Given:\n1) x body axis linear velocity: 0.5 m/s\n"
                "2) Give only a short (1-3 word) phrase that describes the action of the robot.")


def first_request_modules() -> list[str]:
    """The modules litellm imports on its first request, not when it is imported (about 30 of its own and
    tiktoken's: ~0.4 s of CPU in every run forked from here that asks the LLM), named by a forked child
    that makes one offline request. The child's threads and litellm's state end with it; only the names
    come back, for this process to import."""
    import litellm

    from grail.offline.provider import register
    from grail.offline.settings import DEFAULT_MODEL

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: one request, the names of what it imported, gone
        os.close(read)
        try:
            register()
            before = set(sys.modules)
            litellm.completion(model=DEFAULT_MODEL, messages=[{"role": "user", "content": FIRST_PROMPT}])
            with os.fdopen(write, "w") as pipe:
                pipe.write(" ".join(sorted(set(sys.modules) - before)))
        except Exception as exc:  # noqa: BLE001  # the runs still work, each importing these itself
            print(f"warm_python: the first offline request failed, its modules are not preloaded: {exc}",
                  file=sys.stderr)
        finally:
            os._exit(0)
    os.close(write)
    with os.fdopen(read) as pipe:
        names = pipe.read().split()
    os.waitpid(pid, 0)
    return names


if __name__ == "__main__":
    import importlib

    sys.path[0] = str(Path(__file__).resolve().parents[1])  # the repository (not tests/), as ``python -m`` there
    preload = (*PRELOAD, "litellm")  # most test runs ask the LLM
    for name in preload:
        importlib.import_module(name)
    serve(sys.argv[1], watch_stdin=True, idle_s=None, preload=(*preload, *first_request_modules()))
