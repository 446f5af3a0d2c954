"""MLflow tracking: the one place that talks to MLflow.

Each run logs the resolved config as flat parameters (long lists as one artifact each), the
stage metrics, and the run folder's files as artifacts (PDDL domains also as ``.txt``, which the UI
previews), with MLflow's system tags and a name from the command's overrides (:mod:`grail.mlflow_record`). The default store is a SQLite file under ``outputs/``; any tracking URI
(a server, a file store) is a config value.

Sweeps: :class:`grail.callbacks.MLflowSweepCallback` opens one *parent* run per Hydra multirun
(:meth:`MLflowTracker.start_sweep`) and leaves its id in the sweep folder; every job's run then
becomes a child of it (MLflow's ``mlflow.parentRunId`` tag) and carries the ``grail.sweep`` tag,
which ``grail-compare --sweep`` reads. Jobs find the parent through the sweep folder, so this
works for launchers that run jobs in other processes or on other machines (joblib, submitit).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import math
import os
import shutil
import socket
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path
from typing import Any, Iterator, Mapping

from grail.errors import ConfigError
from grail.mlflow_record import collapse_lists, domain_text_copies, run_name, system_tags, write_lists
from grail.owner import pid_alive

log = logging.getLogger(__name__)

MAX_PARAM_LENGTH = 500  # MLflow's limit on a parameter value
MAX_RUN_NAME = 250
SWEEP_TAG = "grail.sweep"  # the sweep folder: on the parent run and on every job's run
SWEEP_JOB_TAG = "grail.sweep_job"  # the job number within the sweep
ROLE_TAG = "grail.role"  # "sweep" on a parent run
PARENT_TAG = "mlflow.parentRunId"  # MLflow's own nesting tag (the UI shows children under the parent)
KIND_TAG, KIND = "mlflow.experimentKind", "custom_model_development"  # MLflow 3's UI: the runs table, not traces
PARENT_FILE = "mlflow_parent.json"  # in the sweep folder: the parent run the jobs attach to
HOST_TAG, PID_TAG = "grail.host", "grail.pid"  # who runs it: a run whose process died is closed as KILLED
SERVER_CHECK_TIMEOUT_S = 5.0
MIN_FREE_MB = 64  # a full run writes about 10 MB (run folder + artifact copy); this leaves room for several


def flatten(node: Any, prefix: str = "") -> dict[str, str]:
    """Nested dicts/lists as ``a.b.c`` → str, the way MLflow params and comparisons want them."""
    flat: dict[str, str] = {}
    if isinstance(node, Mapping):
        for key, value in node.items():
            flat.update(flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    elif isinstance(node, list) and any(isinstance(v, (Mapping, list)) for v in node):
        for i, value in enumerate(node):
            flat.update(flatten(value, f"{prefix}.{i}"))
    else:
        flat[prefix] = str(node)[:MAX_PARAM_LENGTH]
    return flat


class MLflowTracker:
    """Start, log to and end one MLflow run; ``enabled=false`` makes every call a no-op."""

    def __init__(self, enabled: bool = True, tracking_uri: str = "", experiment: str = "grail",
                 run_name: str | None = None):
        self.enabled = enabled
        self.tracking_uri = tracking_uri
        self.experiment = experiment
        self.run_name = run_name
        self.run_id: str | None = None
        self.experiment_id: str | None = None
        self._client = None

    # ----------------------------------------------------------------------------- checks

    def check(self) -> None:
        """Raise ConfigError now (one line) when the run store cannot be reached or written.

        Meant for the command's pre-check, before Hydra creates a run folder: a server URI must
        accept connections; a SQLite or file store's folder must be writable with room left.
        """
        if not self.enabled:
            return
        uri = self.tracking_uri
        scheme = urllib.parse.urlparse(uri).scheme
        if scheme in ("http", "https"):
            _check_server(uri)
        elif scheme == "sqlite":
            check_writable(_sqlite_path(uri).parent, "tracking.tracking_uri")
        elif scheme in ("", "file"):
            check_writable(Path(urllib.parse.urlparse(uri).path if scheme else uri), "tracking.tracking_uri")
        # other schemes (databricks, ...) are reached through their own auth: nothing cheap to check

    # ----------------------------------------------------------------------------- one run

    def start(self, params: Mapping[str, str], tags: Mapping[str, str] | None = None) -> None:
        """Open the run; inside a Hydra multirun it is tagged with the sweep and nested under its parent."""
        if not self.enabled:
            return
        all_tags = {**dict(tags or {}), **self._job_tags()}
        if self.run_name is None:
            self.run_name = run_name(_hydra_overrides())[:MAX_RUN_NAME]
        params, lists = collapse_lists(params)
        self._create_run(params, all_tags)
        if lists:
            with tempfile.TemporaryDirectory(prefix="grail-mlflow-") as tmp:
                write_lists(lists, Path(tmp))
                self._client.log_artifacts(self.run_id, tmp)

    def log_metrics(self, metrics: Mapping[str, float], step: int | None = None) -> None:
        if not self.run_id:
            return
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        batch = [Metric(k, float(v), now, step or 0) for k, v in metrics.items()
                 if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))]
        for i in range(0, len(batch), 1000):  # MLflow takes at most 1000 metrics per batch
            self._client.log_batch(self.run_id, metrics=batch[i:i + 1000])

    def log_artifacts(self, folder: Path) -> None:
        if self.run_id:
            self._client.log_artifacts(self.run_id, str(folder))
            with tempfile.TemporaryDirectory(prefix="grail-mlflow-") as tmp:
                if domain_text_copies(Path(folder), Path(tmp)):
                    self._client.log_artifacts(self.run_id, tmp)

    def end(self, status: str = "FINISHED") -> None:
        if self.run_id:
            self._client.set_terminated(self.run_id, status=status)

    @property
    def link(self) -> str:
        """Where to find the run: a UI address for a server, else the store and the run id."""
        if not self.run_id:
            return "(tracking disabled)"
        if self.tracking_uri.startswith(("http://", "https://")):
            return f"{self.tracking_uri.rstrip('/')}/#/experiments/{self.experiment_id}/runs/{self.run_id}"
        return f"{self.tracking_uri} run {self.run_id}"

    # ----------------------------------------------------------------------------- sweeps

    def start_sweep(self, sweep_dir: Path, params: Mapping[str, str], swept_keys: list[str]) -> None:
        """Open the parent run of a multirun and leave its id in the sweep folder for the jobs."""
        if not self.enabled:
            return
        sweep_dir = Path(sweep_dir).resolve()
        if self.run_name is None:
            self.run_name = f"sweep {sweep_dir.parent.name}/{sweep_dir.name}"
        self._create_run(params, {SWEEP_TAG: str(sweep_dir), ROLE_TAG: "sweep"})
        sweep_dir.mkdir(parents=True, exist_ok=True)
        record = {"run_id": self.run_id, "tracking_uri": self.tracking_uri, "experiment": self.experiment,
                  "swept_keys": list(swept_keys)}
        _atomic_write(sweep_dir / PARENT_FILE, json.dumps(record, indent=2))

    def end_sweep(self, sweep_dir: Path, sweep_metric: str) -> None:
        """Close the parent run: job counts, the sweep metric's range, and the sweep folder's own files.

        The parent ends FINISHED only when every job run did; otherwise FAILED, so a broken sweep shows.
        """
        record = read_parent(Path(sweep_dir))
        if not self.enabled or record is None:
            return
        self._connect()
        self.run_id = record["run_id"]
        children = sweep_runs(self._client, self.experiment_id, str(Path(sweep_dir).resolve()))
        finished = [r for r in children if r.info.status == "FINISHED"]
        values = [r.data.metrics[sweep_metric] for r in finished if sweep_metric in r.data.metrics]
        metrics: dict[str, float] = {"jobs": len(children), "jobs_finished": len(finished),
                                     "jobs_failed": sum(1 for r in children if r.info.status == "FAILED")}
        if values:
            metrics.update({f"{sweep_metric}_max": max(values), f"{sweep_metric}_min": min(values)})
        self.log_metrics(metrics)
        for path in sorted(Path(sweep_dir).iterdir()):
            if path.is_file():  # multirun.yaml, optimization_results.yaml; job folders belong to the children
                self._client.log_artifact(self.run_id, str(path))
        self.end("FINISHED" if children and len(finished) == len(children) else "FAILED")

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
            chosen = [o for o in overrides if o.partition("=")[0].lstrip("+~") in swept]
            self.run_name = (f"job {number}: " + " ".join(chosen) if chosen else f"job {number}")[:MAX_RUN_NAME]
        return tags

    # ----------------------------------------------------------------------------- MLflow

    def _connect(self) -> None:
        """The client and the experiment id (created on first use; safe when processes race)."""
        import mlflow
        from mlflow.exceptions import MlflowException
        from mlflow.tracking import MlflowClient

        self.check()
        with _store_lock(self.tracking_uri):  # first use creates the SQLite schema: one process at a time
            if self.tracking_uri.startswith("sqlite:///"):
                _create_sqlite_store(_sqlite_path(self.tracking_uri))
            mlflow.set_tracking_uri(self.tracking_uri)
            self._client = MlflowClient(self.tracking_uri)
            experiment = self._get_experiment()
            if experiment is None:
                try:
                    self.experiment_id = self._client.create_experiment(
                        self.experiment, artifact_location=_artifact_location(self.tracking_uri, self.experiment))
                except MlflowException:  # another process (on a server) created it meanwhile
                    experiment = self._client.get_experiment_by_name(self.experiment)
                    if experiment is None:
                        raise
            if experiment is not None:
                self.experiment_id = experiment.experiment_id
            if experiment is None or KIND_TAG not in experiment.tags:
                self._client.set_experiment_tag(self.experiment_id, KIND_TAG, KIND)

    def _get_experiment(self) -> Any:
        """The experiment, or None; a SQLite store that cannot be opened is one line, not a traceback."""
        try:
            return self._client.get_experiment_by_name(self.experiment)
        except Exception as exc:  # noqa: BLE001  # SQLAlchemy and MLflow errors of a broken file
            if not self.tracking_uri.startswith("sqlite:///"):
                raise
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:200]
            raise ConfigError(f"tracking.tracking_uri={self.tracking_uri}: the MLflow store cannot be opened ({first}); "
                              "move the file away (an older GRAIL killed while creating it leaves it half-made)") from None

    def _create_run(self, params: Mapping[str, str], tags: Mapping[str, str]) -> None:
        from mlflow.entities import Param

        self._connect()
        self._close_orphans()
        tags = {**system_tags(), **dict(tags), HOST_TAG: socket.gethostname(), PID_TAG: str(os.getpid())}
        run = self._client.create_run(self.experiment_id, run_name=self.run_name, tags=tags)
        self.run_id = run.info.run_id
        items = [Param(k, v) for k, v in params.items()]
        for i in range(0, len(items), 100):  # MLflow takes at most 100 params per batch
            self._client.log_batch(self.run_id, params=items[i:i + 100])


    def _close_orphans(self) -> None:
        """Mark KILLED the RUNNING runs of this host whose process is gone (kill -9, power loss),
        so a crash never leaves a run that looks as if it were still going."""
        host = socket.gethostname()
        running = self._client.search_runs(
            [self.experiment_id], filter_string=f"attributes.status = 'RUNNING' and tags.`{HOST_TAG}` = '{host}'",
            max_results=1000)
        for run in running:
            pid = int(run.data.tags.get(PID_TAG, "0") or 0)
            if pid > 0 and not pid_alive(pid):
                log.warning("MLflow run %s (pid %d) was left RUNNING by a process that died; marking it KILLED",
                            run.info.run_id, pid)
                self._client.set_terminated(run.info.run_id, status="KILLED")


# --------------------------------------------------------------------------------- sweeps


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


def _sqlite_path(uri: str) -> Path:
    return Path(uri[len("sqlite:///"):])


@contextlib.contextmanager
def _store_lock(uri: str) -> Iterator[None]:
    """An exclusive lock beside a SQLite store (a no-op for other stores)."""
    if not uri.startswith("sqlite:///"):
        yield
        return
    lock_path = _sqlite_path(uri).with_suffix(".lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _create_sqlite_store(db: Path) -> None:
    """Create a missing SQLite store whole, or not at all (call under :func:`_store_lock`).

    MLflow builds the schema in place over dozens of migrations; a process killed meanwhile would
    leave a half-made file that every later run fails on. Here the schema is built in
    ``<name>.partial-<pid>`` and renamed into place once complete; partial files of killed
    processes are removed.
    """
    for stale in db.parent.glob(f"{db.name}.partial-*"):
        stale.unlink(missing_ok=True)  # we hold the lock: whoever wrote it was killed
    if db.exists():
        return
    from mlflow.store.tracking.sqlalchemy_store import SqlAlchemyStore

    partial = db.with_name(f"{db.name}.partial-{os.getpid()}")
    store = SqlAlchemyStore(f"sqlite:///{partial}", str(db.parent / "mlartifacts"))  # runs every migration
    store.engine.dispose()
    getattr(SqlAlchemyStore, "_engine_map", {}).pop(f"sqlite:///{partial}", None)  # a cached engine of the old path
    os.replace(partial, db)


def _atomic_write(path: Path, text: str) -> None:
    """Write via a temporary file and rename, so a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _artifact_location(uri: str, experiment: str) -> str | None:
    """Keep a SQLite store's artifacts next to it (``outputs/mlartifacts``), not in the cwd."""
    if uri.startswith("sqlite:///"):
        return (_sqlite_path(uri).parent / "mlartifacts" / experiment).resolve().as_uri()
    return None
