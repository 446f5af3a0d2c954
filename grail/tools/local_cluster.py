"""Real servers on loopback, for the cluster tests and ``make bench``: Redis, an MLflow tracking
server, and a Ray cluster of a head node plus worker nodes. Each is started as its own process
group and stopped by that group's id (never by name). A missing binary raises
:class:`MissingServer` naming the command that installs it (``make test`` does): a test that
needs it fails, it is never skipped.
"""

from __future__ import annotations

import contextlib
import os
import queue
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path
from typing import IO, Callable, Iterator

VENV_BIN = Path(sys.executable).parent


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class MissingServer(RuntimeError):
    """A server binary is not installed."""


def binary(name: str, install: str) -> str:
    """The path of a server binary (the venv's first)."""
    path = VENV_BIN / name if (VENV_BIN / name).exists() else shutil.which(name)
    if not path:
        raise MissingServer(f"{name} is not installed; {install} (make test does this)")
    return str(path)


def wait_until(ready: Callable[[], bool], timeout_s: float, what: str, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + timeout_s
    while not ready():
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"{what} exited with {proc.returncode} before it was ready")
        if time.monotonic() > deadline:
            raise TimeoutError(f"{what} not ready within {timeout_s:.0f} s")
        time.sleep(0.3)


def answers_health(uri: str) -> bool:
    """Whether an MLflow server (``mlflow server``, ``mlflow ui``) at ``uri`` answers its health check."""
    try:
        with urllib.request.urlopen(f"{uri}/health", timeout=2) as reply:
            return reply.status == 200
    except OSError:
        return False


def stop_group(proc: subprocess.Popen, grace_s: float = 30) -> None:
    """SIGTERM the process group started for ``proc`` (its own session), SIGKILL what is left."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=grace_s)
            break
        except subprocess.TimeoutExpired:
            continue
    with contextlib.suppress(ProcessLookupError):  # children that outlived their leader
        os.killpg(proc.pid, signal.SIGKILL)


def session_pids(session: int) -> list[int]:
    """The processes of one session (``start_new_session=True`` makes the child's pid its id)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError):
                if os.getsid(int(entry.name)) == session:
                    pids.append(int(entry.name))
    return pids


def signal_session(session: int, sig: int) -> None:
    """Send ``sig`` to every process of a session, whatever process group each one made for itself."""
    for pid in session_pids(session):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, sig)


def service_env(**extra: str) -> dict[str, str]:
    return {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg", **extra}


@contextlib.contextmanager
def redis_server(folder: Path) -> Iterator[str]:
    """A redis-server on a free loopback port with an append-only file in ``folder``; yields its URL."""
    import redis

    exe = binary("redis-server", "install Debian's redis-server (apt-get install redis-server)")
    port = free_port()
    folder.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen([exe, "--port", str(port), "--bind", "127.0.0.1", "--dir", str(folder), "--save", "",
                             "--appendonly", "yes"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    url = f"redis://127.0.0.1:{port}/0"

    def ready() -> bool:
        try:
            return bool(redis.Redis.from_url(url, socket_timeout=1).ping())
        except redis.RedisError:
            return False

    try:
        wait_until(ready, 30, "redis-server", proc)
        yield url
    finally:
        stop_group(proc)


@contextlib.contextmanager
def mlflow_server(folder: Path) -> Iterator[str]:
    """``mlflow server`` on a free loopback port (SQLite backend, artifacts served by it); yields its URI."""
    exe = binary("mlflow", "pip install -e . (MLflow is a dependency)")
    port = free_port()
    folder.mkdir(parents=True, exist_ok=True)
    log = open(folder / "server.log", "w")
    proc = subprocess.Popen([exe, "server", "--backend-store-uri", f"sqlite:///{folder}/mlflow.db",
                             "--artifacts-destination", str(folder / "artifacts"), "--host", "127.0.0.1",
                             "--port", str(port), "--workers", "1"], stdout=log, stderr=subprocess.STDOUT,
                            env=service_env(MLFLOW_SERVER_ENABLE_JOB_EXECUTION="false"),  # no job consumers
                            start_new_session=True)
    uri = f"http://127.0.0.1:{port}"
    try:
        wait_until(lambda: answers_health(uri), 240, "mlflow server", proc)
        yield uri
    finally:
        stop_group(proc)
        log.close()


# The driver behind RayCluster.alive_nodes: it connects once (retrying while the head's GCS starts) and
# answers each line on its stdin with "alive <number of alive nodes>"; it ends when its stdin closes.
_PROBE = """
import sys, time
import ray
while True:
    try:
        ray.init(address=sys.argv[1], logging_level="ERROR", log_to_driver=False)
        break
    except Exception:  # the head is not up yet
        time.sleep(0.3)
for _ in sys.stdin:
    try:
        print("alive", sum(node["Alive"] for node in ray.nodes()), flush=True)
    except Exception:  # the GCS did not answer this time
        print("alive -1", flush=True)
"""


def _lines_into(stream: IO[str], lines: queue.SimpleQueue) -> None:
    """Every line of ``stream`` into ``lines``, then "" at its end."""
    for line in stream:
        lines.put(line)
    lines.put("")


RAY_NODE_IP = "127.0.0.2"  # loopback; Ray replaces 127.0.0.1 by the machine's own address, not this one


class RayCluster:
    """A Ray head node and ``workers`` worker nodes on loopback, each with ``cpus`` CPUs.

    Every node is a ``ray start --block`` process in its own session: SIGTERM to it stops that
    node's processes, and :meth:`kill_worker` kills one worker node outright (a machine lost).
    ``env`` is what the driver (``grail -m ...``) needs: the cluster's auth token.
    """

    def __init__(self, node_env: dict[str, str], workers: int = 1, cpus: int = 1) -> None:
        self.exe = binary("ray", "pip install -e '.[cluster]'")
        self.temp = Path(tempfile.mkdtemp(prefix="grail-ray-", dir="/tmp"))  # short: Unix socket paths
        self.port = free_port()
        self.address = f"{RAY_NODE_IP}:{self.port}"
        self.env = {"RAY_AUTH_TOKEN": secrets.token_hex(32)}
        self.node_env = service_env(**node_env, **self.env)
        self.cpus = cpus
        self.nodes: list[subprocess.Popen] = []
        self._probe: subprocess.Popen | None = None
        self._answers: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._start(["--head", f"--port={self.port}", "--include-dashboard=false", f"--temp-dir={self.temp}"])
        for _ in range(workers):
            self._start([f"--address={self.address}"])
        self._wait_for_nodes(1 + workers, "Ray cluster")

    def _start(self, args: list[str]) -> None:
        log = open(self.temp / f"node{len(self.nodes)}.log", "w")
        self.nodes.append(subprocess.Popen(
            [self.exe, "start", "--block", f"--node-ip-address={RAY_NODE_IP}", f"--num-cpus={self.cpus}",
             "--disable-usage-stats", *args], stdout=log, stderr=subprocess.STDOUT, env=self.node_env,
            start_new_session=True))

    def alive_nodes(self) -> int:
        """Alive nodes as the head's GCS sees them, asked of a driver process that stays connected
        while :meth:`_wait_for_nodes` asks again and again (a fresh ``import ray`` and connection per
        question cost ~2.5 s of CPU each); -1 when it gives no answer within 120 s."""
        if self._probe is None or self._probe.poll() is not None:
            self._probe = subprocess.Popen([sys.executable, "-c", _PROBE, self.address], env=self.node_env,
                                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                           text=True, start_new_session=True)
            self._answers = queue.SimpleQueue()
            threading.Thread(target=_lines_into, args=(self._probe.stdout, self._answers), daemon=True).start()
        assert self._probe.stdin is not None
        try:
            self._probe.stdin.write("\n")
            self._probe.stdin.flush()
        except OSError:  # it died: the next question starts another
            return -1
        deadline = time.monotonic() + 120
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self._answers.get(timeout=left)
            except queue.Empty:
                break
            if not line:  # it died
                return -1
            if line.startswith("alive "):  # (anything else Ray printed is skipped)
                return int(line.split()[1])
        stop_group(self._probe, grace_s=2)
        return -1

    def _wait_for_nodes(self, count: int, what: str) -> None:
        """Until the head counts ``count`` alive nodes; then the asking driver disconnects, so that no
        driver but the tests' own is connected while they run."""
        try:
            wait_until(lambda: self.alive_nodes() == count, 120, what)
        finally:
            if self._probe is not None:
                stop_group(self._probe, grace_s=2)
                self._probe = None

    def add_worker(self) -> None:
        """Start one more worker node (e.g. in place of a killed one) and wait until the head counts it."""
        self._start([f"--address={self.address}"])
        alive = sum(node.poll() is None for node in self.nodes)
        self._wait_for_nodes(alive, "Ray worker node")

    def worker_tasks(self) -> list[int]:
        """Pids of the processes on the last worker node that run a task now (Ray titles them
        ``ray::<function>``; an idle worker process is ``ray::IDLE``)."""
        busy = []
        for pid in session_pids(self.nodes[-1].pid):
            with contextlib.suppress(OSError):
                title = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0].decode(errors="replace")
                if title.startswith("ray::") and not title.startswith(("ray::IDLE", "ray::DashboardAgent",
                                                                       "ray::RuntimeEnvAgent")):
                    busy.append(pid)
        return busy

    def freeze_worker(self) -> None:
        """SIGSTOP every process of the last worker node: it holds what it held, and does nothing more."""
        signal_session(self.nodes[-1].pid, signal.SIGSTOP)

    def kill_worker(self) -> None:
        """SIGKILL every process of the last worker node: its raylet and the jobs running there (Ray
        gives each worker process a process group of its own, so the node's session is killed)."""
        signal_session(self.nodes[-1].pid, signal.SIGKILL)
        self.nodes[-1].wait(timeout=30)

    def stop(self, grace_s: float = 10) -> None:
        """SIGTERM every node at once, give them ``grace_s`` together, then SIGKILL what is left
        (a node that a kill or a freeze left half-alive may never exit on SIGTERM)."""
        for node in self.nodes:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(node.pid, signal.SIGTERM)
        deadline = time.monotonic() + grace_s
        for node in reversed(self.nodes):
            stop_group(node, grace_s=max(0.1, deadline - time.monotonic()))
            signal_session(node.pid, signal.SIGKILL)  # worker processes in groups of their own
        shutil.rmtree(self.temp, ignore_errors=True)
