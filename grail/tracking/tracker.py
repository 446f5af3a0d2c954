"""MLflow tracking for a run, from the run's own process, which never imports mlflow.

Each run logs the resolved config as flat parameters (long lists as one artifact each), the
stage metrics, and the run folder's files as artifacts (PDDL files and plans also as ``.txt``, which
the UI previews), with MLflow's system tags and a name from the command's overrides and its run
folder (:mod:`grail.tracking.record`).
The default store is a SQLite file under ``outputs/``; any tracking URI (a server, a file store) is a
config value.

Importing mlflow and opening its store cost seconds of CPU, so :class:`MLflowTracker` leaves them to a
child process (:mod:`grail.tracking.worker`) that :meth:`~MLflowTracker.start` starts and returns:
the child opens the run on the other core while the pipeline computes. Only ``run_id``/``link``,
``poll(wait=True)`` and ``end`` wait for it (``end`` until it has exited); every call raises, once,
the first error it reported (a store that cannot be opened: one ConfigError line, as ever). The
run's ``grail.pid`` tag is this process's pid. (Just over 400 lines: the pipe's end, :class:`TrackingProcess`,
stays beside the API it serves; the MLflow side is the worker's.)

Sweeps: :class:`grail.commands.callbacks.MLflowSweepCallback` opens one *parent* run per Hydra multirun
(:meth:`MLflowTracker.start_sweep`) and leaves its id in the sweep folder; every job's run then
becomes a child of it (MLflow's ``mlflow.parentRunId`` tag) and carries the ``grail.sweep`` tag,
which ``grail-compare --sweep`` reads. Jobs find the parent through the sweep folder, so this
works for launchers that run jobs in other processes or on other machines (joblib, submitit).
"""

from __future__ import annotations

import json
import logging
import math
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path
from typing import IO, Any, Mapping

from grail import errors
from grail.infra.child_python import start_python_child
from grail.infra.owner import this_process
from grail.errors import ConfigError, GrailError
from grail.tracking.record import (HOST_TAG, KIND, KIND_TAG, MAX_RUN_NAME, PARENT_TAG, PID_TAG, ROLE_TAG,  # noqa: F401
                                 SWEEP_JOB_TAG, SWEEP_TAG, run_name, short_override)

log = logging.getLogger(__name__)

MAX_PARAM_LENGTH = 500  # MLflow's limit on a parameter value
PARENT_FILE = "mlflow_parent.json"  # in the sweep folder: the parent run the jobs attach to
SERVER_CHECK_TIMEOUT_S = 5.0
MIN_FREE_MB = 64  # a full run writes about 10 MB (run folder + artifact copy); this leaves room for several


def flatten(node: Any, prefix: str = "") -> dict[str, str]:
    """Nested dicts/lists as ``a.b.c`` → str, the way MLflow params and comparisons want them; a list
    of plain values as Hydra's command line writes it (``[simulate, symbols]``, not a Python repr)."""
    flat: dict[str, str] = {}
    if isinstance(node, Mapping):
        for key, value in node.items():
            flat.update(flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    elif isinstance(node, list) and any(isinstance(v, (Mapping, list)) for v in node):
        for i, value in enumerate(node):
            flat.update(flatten(value, f"{prefix}.{i}"))
    elif isinstance(node, list):
        flat[prefix] = f"[{', '.join(map(str, node))}]"[:MAX_PARAM_LENGTH]
    else:
        flat[prefix] = str(node)[:MAX_PARAM_LENGTH]
    return flat


class MLflowTracker:
    """Start, log to and end one MLflow run; ``enabled=false`` makes every call a no-op (and starts no process)."""

    def __init__(self, enabled: bool, tracking_uri: str, experiment: str, run_name: str | None) -> None:
        # no defaults: conf/tracking/ states the values (run_name's null is the schema's)
        self.enabled = enabled
        self.tracking_uri = tracking_uri
        self.experiment = experiment
        self.run_name = run_name
        self._worker: TrackingProcess | None = None
        self._opening = ""  # the command that opened the run: "start", or "attach" (a sweep's parent)

    def check(self) -> None:
        """Raise ConfigError now (one line) when the run store cannot be reached or written (the
        command's pre-check, before Hydra creates a run folder)."""
        if self.enabled:
            check_store(self.tracking_uri)

    # ----------------------------------------------------------------------------- one run

    def start(self, params: Mapping[str, str], tags: Mapping[str, str] | None = None) -> None:
        """Open the run in a child process and return at once; inside a Hydra multirun the run is
        tagged with the sweep and nested under its parent."""
        if not self.enabled:
            return
        all_tags = {**dict(tags or {}), **self._job_tags()}
        if self.run_name is None:
            self.run_name = run_name(_hydra_overrides(), all_tags.get("run_dir"))[:MAX_RUN_NAME]
        self._open("start", run_name=self.run_name, params={k: str(v) for k, v in params.items()}, tags=all_tags,
                   pid=os.getpid(), entry=sys.argv[0] if sys.argv else "")

    def poll(self, wait: bool = False) -> None:
        """Raise now (one line) an error the MLflow process reported, e.g. a store that cannot be
        opened; ``wait=True`` first waits until the run is open. Never waits otherwise."""
        if self._worker is not None:
            self._worker.poll(until=self._opening if wait else None)

    def log_metrics(self, metrics: Mapping[str, float], step: int | None = None) -> None:
        if self._worker is None:
            return
        numbers = {k: float(v) for k, v in metrics.items()
                   if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))}
        self._worker.send("log_metrics", metrics=numbers, step=step or 0, time_ms=int(time.time() * 1000))

    def log_artifacts(self, folder: Path) -> None:
        """The folder's files (read by the MLflow process: keep them until :meth:`end`)."""
        if self._worker is not None:
            self._worker.send("log_artifacts", folder=str(Path(folder).resolve()))

    def end(self, status: str = "FINISHED", keep_process: bool | None = None) -> None:
        """Close the run with ``status`` and wait until the MLflow process has done everything.

        The process then exits, or, inside a multirun job (``keep_process`` None: asked of Hydra),
        stays for this process's next run (:func:`_take_idle_child`): a sweep's jobs run in turn
        in one process pay mlflow's import and the store's opening once."""
        self._finish("end", keep_process, status=status)

    def _finish(self, command: str, keep_process: bool | None, **args: Any) -> None:
        if self._worker is not None:
            keep = hydra_sweep_job() is not None if keep_process is None else keep_process
            try:
                self._worker.send(command, stay=keep, **args)
            finally:  # an error raised by the send still waits for the child: no orphan
                self._worker.close(keep=keep, until=command)

    @property
    def run_id(self) -> str | None:
        """The run's id (waits until the run is open; raises, once, why it could not be); None when
        tracking is off or opening failed."""
        return self._opened().get("run_id")

    @property
    def experiment_id(self) -> str | None:
        return self._opened().get("experiment_id")

    @property
    def link(self) -> str:
        """Where to find the run: a UI address for a server, else the store, the run id and the
        command that opens the UI on it."""
        if not self.run_id:
            return "(tracking disabled)" if not self.enabled else "(no MLflow run)"
        if self.tracking_uri.startswith(("http://", "https://")):
            return (f"{self.tracking_uri.rstrip('/')}/#/experiments/{self.experiment_id}/runs/{self.run_id}"
                    "?workflowType=machine_learning")
        if self.tracking_uri.startswith("sqlite:///"):
            return f"{self.tracking_uri} run {self.run_id}   (grail-ui --store {sqlite_path(self.tracking_uri)})"
        return f"{self.tracking_uri} run {self.run_id}"

    @property
    def child_pid(self) -> int | None:
        """The pid of this tracker's MLflow process, once started (for tools and tests that watch it)."""
        return self._worker.proc.pid if self._worker is not None else None

    def _open(self, command: str, **args: Any) -> None:
        self._worker, self._opening = TrackingProcess(self.tracking_uri), command
        self._worker.send(command, tracking_uri=self.tracking_uri, experiment=self.experiment, **args)

    def _opened(self) -> dict:
        return self._worker.answer(self._opening) if self._worker is not None else {}

    # ----------------------------------------------------------------------------- sweeps

    def start_sweep(self, sweep_dir: Path, params: Mapping[str, str], swept_keys: list[str]) -> None:
        """Open the parent run of a multirun and leave its id in the sweep folder for the jobs."""
        if not self.enabled:
            return
        sweep_dir = Path(sweep_dir).resolve()
        if self.run_name is None:
            self.run_name = f"sweep {sweep_dir.parent.name}/{sweep_dir.name}"
        self._open("start", run_name=self.run_name, params=dict(params), pid=os.getpid(),
                   tags={SWEEP_TAG: str(sweep_dir), ROLE_TAG: "sweep"}, entry=sys.argv[0] if sys.argv else "")
        run_id = self.run_id
        self._finish("leave", True)  # the run stays open for end_sweep; its process serves the jobs run here
        sweep_dir.mkdir(parents=True, exist_ok=True)
        record = {"run_id": run_id, "tracking_uri": self.tracking_uri, "experiment": self.experiment,
                  "swept_keys": list(swept_keys)}
        _atomic_write(sweep_dir / PARENT_FILE, json.dumps(record, indent=2))

    def end_sweep(self, sweep_dir: Path, sweep_metric: str, failed: bool = False) -> str | None:
        """Close the parent run: job counts, the sweep metric's range, and the sweep folder's own files.
        Returns the sweep's table as ``grail-compare --sweep`` prints it (or why there is none); None
        when nothing is recorded.

        The parent ends FINISHED only when every job run did and the sweeper did not fail (``failed``);
        otherwise FAILED, so a broken sweep shows.
        """
        record = read_parent(Path(sweep_dir))
        if not self.enabled or record is None:
            return None
        self._open("attach", run_id=record["run_id"])
        status, sweep, answer = "FAILED", str(Path(sweep_dir).resolve()), {}
        try:
            assert self._worker is not None
            self._worker.send("sweep_jobs", sweep=sweep, metric=sweep_metric)
            self._worker.send("sweep_table", sweep=sweep)  # made while the metrics below are logged
            jobs = self._worker.answer("sweep_jobs").get("jobs", [])
            finished = [job for job in jobs if job["status"] == "FINISHED"]
            values = [job["metric"] for job in finished if job["metric"] is not None]
            metrics: dict[str, float] = {"jobs": len(jobs), "jobs_finished": len(finished),
                                         "jobs_failed": sum(1 for job in jobs if job["status"] == "FAILED")}
            if values:
                metrics.update({f"{sweep_metric}_max": max(values), f"{sweep_metric}_min": min(values)})
            self.log_metrics(metrics)
            for path in sorted(Path(sweep_dir).iterdir()):
                if path.is_file():  # multirun.yaml, optimization_results.yaml; job folders belong to the children
                    self._worker.send("log_artifact", path=str(path.resolve()))
            status = "FINISHED" if jobs and len(finished) == len(jobs) and not failed else "FAILED"
            answer = self._worker.answer("sweep_table")
        finally:
            self.end(status, keep_process=False)
        return answer.get("table") or answer.get("table_error", "the MLflow process made no table")

    def _job_tags(self) -> dict[str, str]:
        """Sweep tags and the parent link of a multirun job (empty outside a multirun); an unnamed
        job run is named after its swept values (``job 3: transform.k=10``)."""
        job = hydra_sweep_job()
        if job is None:
            return {}
        sweep_dir, number, overrides = job
        tags = {SWEEP_TAG: str(sweep_dir), SWEEP_JOB_TAG: str(number)}
        record = read_parent(sweep_dir)
        if record and record["tracking_uri"] == self.tracking_uri and record["experiment"] == self.experiment:
            tags[PARENT_TAG] = record["run_id"]
        if self.run_name is None:
            swept = set(record["swept_keys"]) if record else set()
            chosen = [short_override(o) for o in overrides if o.partition("=")[0].lstrip("+~") in swept]
            self.run_name = (f"job {number}: " + " ".join(chosen) if chosen else f"job {number}")[:MAX_RUN_NAME]
        return tags


class TrackingProcess:
    """This end of the pipe to :mod:`grail.tracking.worker`: commands out, answers read when asked.

    The child answers every command in order. Answers are read without waiting on every call,
    and waited for only by :meth:`answer` and :meth:`close`. The first error (the child's, or its
    death) is raised once, by whichever call reads it.
    """

    def __init__(self, tracking_uri: str) -> None:
        self.tracking_uri = tracking_uri
        self.proc, self._stderr = _take_idle_child() or _start_child()  # stderr: the child's last words
        self.answers: dict[str, dict] = {}  # command -> its last answer
        self._buffer = b""
        self._error: GrailError | None = None
        self._raised = False
        self._gone = False  # the child closed its end: it ended or died

    def send(self, command: str, **args: Any) -> None:
        """Send one command without waiting (a full pipe aside); raise an error that came back meanwhile."""
        if not self._gone:
            assert self.proc.stdin is not None
            try:
                self.proc.stdin.write((json.dumps({"op": command, **args}) + "\n").encode())
            except (BrokenPipeError, ValueError):  # the child is gone (or this end is closed)
                self._read(block=True)
        self.poll()

    def poll(self, until: str | None = None) -> None:
        """Read the answers there are (and, with ``until``, wait for that command's); raise a new error."""
        while self._read(block=False) or (until is not None and until not in self.answers and self._read(block=True)):
            pass
        if self._error is not None and not self._raised:
            self._raised = True
            raise self._error

    def answer(self, command: str) -> dict:
        """The answer to ``command`` (waited for); {} when it failed or the child is gone."""
        self.poll(until=command)
        answer = self.answers.get(command, {})
        return answer if answer.get("ok") else {}

    def close(self, keep: bool = False, until: str = "end") -> None:
        """Wait for every answer and for the child to exit (it exits after ``end``/``leave``); with
        ``keep`` (the child was told to stay), wait for the answer to ``until`` and leave the child,
        healthy and idle, to this process's next run."""
        if keep and not self._gone:
            self.poll(until=until)
            if self._error is None and self.answers.get(until, {}).get("ok") and not self._buffer:
                _IDLE.append((self.proc, self._stderr))
                self._gone = True  # this end is done with it
                return
        try:
            assert self.proc.stdin is not None
            if not self.proc.stdin.closed:
                self.proc.stdin.close()
            while self._read(block=True):
                pass
            self.proc.wait()
        finally:
            if self.proc.poll() is None:  # interrupted while waiting: no orphan is left behind
                self.proc.kill()
                self.proc.wait()
            self._stderr.close()
        self.poll()

    def _read(self, block: bool) -> bool:
        """Read one chunk of answers (waiting for it when ``block``); False when nothing was read."""
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        if self._gone or not (block or select.select([fd], [], [], 0)[0]):
            return False
        chunk = os.read(fd, 1 << 16)
        if not chunk:
            self._gone = True
            if "end" not in self.answers and "leave" not in self.answers:
                self._fail(GrailError(self._death()))
            return False
        *lines, self._buffer = (self._buffer + chunk).split(b"\n")
        for line in lines:
            self._take(json.loads(line))
        return True

    def _take(self, message: dict) -> None:
        if "log" in message:  # a warning of the child, for this run's log
            logging.getLogger(message["name"]).log(int(message["log"]), "%s", message["message"])
            return
        self.answers[message["op"]] = message
        if "error" in message:
            self._fail(getattr(errors, message.get("kind", ""), GrailError)(message["error"]))

    def _fail(self, error: GrailError) -> None:
        if self._error is None:
            self._error = error

    def _death(self) -> str:
        """One line: how the child ended, and its last stderr line."""
        code = self.proc.wait()
        how = f"was killed by signal {-code}" if code < 0 else f"exited with code {code}"
        self._stderr.seek(0)
        last = [line for line in self._stderr.read().decode(errors="replace").splitlines() if line.strip()]
        said = f" ({last[-1].strip()[:200]})" if last else ""
        return (f"tracking.tracking_uri={self.tracking_uri}: the MLflow process (pid {self.proc.pid}) {how}{said} "
                "before the run was recorded in full")


# --------------------------------------------------------------------------------- sweeps


_IDLE: list[tuple[subprocess.Popen, IO[bytes]]] = []  # MLflow processes waiting for this process's next run


def _start_child() -> tuple[subprocess.Popen, IO[bytes]]:
    """The MLflow process, told first which process it tracks: this one (a grail-server may be the one that forks it)."""
    stderr = tempfile.TemporaryFile()
    proc = start_python_child("grail.tracking.worker:main", stderr, bufsize=0)
    assert proc.stdin is not None
    proc.stdin.write((json.dumps({"op": "watch", "process": this_process()}) + "\n").encode())
    return proc, stderr


def start_child_early() -> None:
    """Start the MLflow process of the run this process is about to make: it imports mlflow (~2 s of
    CPU) on the other core while the run starts up, and the run's tracker takes it over. A run that
    stops before it tracks anything calls :func:`drop_early_child` (the child also ends with this process)."""
    if not _IDLE:
        _IDLE.append(_start_child())


def drop_early_child() -> None:
    """Stop an MLflow process started early (or kept by a run) that no run took over."""
    while _IDLE:
        proc, stderr = _IDLE.pop()
        proc.kill()
        proc.wait()
        stderr.close()


def _take_idle_child() -> tuple[subprocess.Popen, IO[bytes]] | None:
    """An MLflow process started early, or kept by this process's last run (a multirun job), if alive."""
    while _IDLE:
        proc, stderr = _IDLE.pop()
        if proc.poll() is None:
            return proc, stderr
        stderr.close()  # it died before it was needed: a fresh one is started
    return None


def hydra_sweep_job() -> tuple[Path, int, list[str]] | None:
    """(sweep folder, job number, the job's overrides) when called inside a Hydra multirun job."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not HydraConfig.initialized():
        return None
    hydra_cfg = HydraConfig.get()
    if hydra_cfg.mode != RunMode.MULTIRUN:
        return None
    return Path(str(hydra_cfg.sweep.dir)).resolve(), int(hydra_cfg.job.num), [str(o) for o in hydra_cfg.overrides.task]


def _hydra_overrides() -> list[str]:
    """The command's overrides (``hydra.overrides.task``); none outside a Hydra app."""
    from hydra.core.hydra_config import HydraConfig

    return [str(o) for o in HydraConfig.get().overrides.task] if HydraConfig.initialized() else []


def read_parent(sweep_dir: Path) -> dict | None:
    """The parent-run record a sweep left in its folder, if any."""
    path = Path(sweep_dir) / PARENT_FILE
    return json.loads(path.read_text()) if path.is_file() else None


def sweep_runs(client: Any, experiment_id: str, sweep: str) -> list:
    """The job runs of one sweep (its parent excluded), oldest first."""
    runs = client.search_runs([experiment_id], filter_string=f"tags.`{SWEEP_TAG}` = '{sweep}'",
                              order_by=["attributes.start_time ASC"], max_results=10000)
    return [r for r in runs if r.data.tags.get(ROLE_TAG) != "sweep"]


# --------------------------------------------------------------------------------- store checks


def check_store(uri: str) -> None:
    """Raise ConfigError (one line) unless the store can be used: a server URI must accept
    connections; a SQLite or file store's folder must be writable with room left."""
    scheme = urllib.parse.urlparse(uri).scheme
    if scheme in ("http", "https"):
        _check_server(uri)
    elif scheme == "sqlite":
        check_writable(sqlite_path(uri).parent, "tracking.tracking_uri")
    elif scheme in ("", "file"):
        check_writable(Path(urllib.parse.urlparse(uri).path if scheme else uri), "tracking.tracking_uri")
    # other schemes (databricks, ...) are reached through their own auth: nothing cheap to check


def check_writable(folder: Path, key: str, min_free_mb: float = MIN_FREE_MB) -> None:
    """Raise ConfigError (one line, naming ``key``) unless files can be written under ``folder``.

    Tries a real write in the nearest existing folder (permissions alone say nothing for root or
    a read-only mount) and checks the free space, so a full disk stops the run before any work.
    """
    folder = Path(folder).expanduser()
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ConfigError(f"{key}: {existing} is a file, not a folder; choose a folder for the outputs")
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        raise ConfigError(f"{key}: cannot write in {existing} ({exc.strerror or exc}); "
                          "choose a writable folder, e.g. paths.outputs=/tmp/grail-outputs") from None
    free_mb = shutil.disk_usage(existing).free / 2**20
    if free_mb < min_free_mb:
        raise ConfigError(f"{key}: only {free_mb:.1f} MB free in {existing}; a run needs at least {min_free_mb:.0f} MB")


def _check_server(uri: str) -> None:
    """A tracking server must accept connections (any HTTP answer will do: it may want auth)."""
    try:
        with urllib.request.urlopen(f"{uri.rstrip('/')}/health", timeout=SERVER_CHECK_TIMEOUT_S):
            pass
    except urllib.error.HTTPError:
        return
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        raise ConfigError(f"tracking.tracking_uri={uri}: no MLflow server answers there ({reason}); "
                          "start one (mlflow server ...), use a sqlite:/// URI, or set tracking.enabled=false") from None


def sqlite_path(uri: str) -> Path:
    return Path(uri[len("sqlite:///"):])


def _atomic_write(path: Path, text: str) -> None:
    """Write via a temporary file and rename, so a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
