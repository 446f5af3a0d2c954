"""The MLflow process: the only code that imports mlflow, run as a child of the process it tracks.

Importing mlflow and opening its store take seconds of CPU; done in the run's process (even in a
thread) they hold the GIL against the pipeline. :class:`grail.tracking.tracker.MLflowTracker` therefore
starts ``python -I -c ... main()`` (this module) when a run starts and sends it one JSON line per
call on its stdin; this process makes the MLflow calls and answers each line on its stdout, in order:
``{"op": ..., "ok": true, ...}`` or ``{"op": ..., "error": "<one line>", "kind": "ConfigError"}``.
Warnings of its loggers travel the same way (``{"log": level, "name": ..., "message": ...}``) and
land in the run's log (MLflow's own logger writes to this process's stderr, which the parent keeps
for the one line it prints if this process dies). It ends after the ``end`` line, or after
``leave``, which keeps the run open for another process (a sweep's parent run is opened by one
tracker and closed by another); with ``"stay": true`` it waits for the next run of the same parent
instead (the jobs of a sweep that one process runs in turn: basic and Optuna launchers, a joblib or
Ray worker), its stores still open.

It tracks the process that started it, the run, named in the first line it reads (``watch``): a
``grail-server`` forks it for a run forked from the server too, and the server's end is not the
run's. The run's tags name its pid (``grail.pid``), so a run whose process died is closed as
KILLED by the next run. When the run's process dies (``kill -9``: its stdin reaches EOF, or the
process is gone) this process closes the open run as KILLED and exits; before the run is open it
exits at once, as an in-process thread would have died.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import math
import os
import queue
import shutil
import signal
import socket
import sqlite3
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import IO, Any, Iterator, Mapping

from grail.errors import ConfigError, GrailError
from grail.tracking.record import (HOST_TAG, KIND, KIND_TAG, MAX_RUN_NAME, PID_TAG, ROLE_TAG, SWEEP_JOB_TAG, SWEEP_TAG,
                                 collapse_lists, system_tags, text_copies, write_lists)
from grail.infra.owner import OWNER_FILE, is_gone, pid_alive, process_record
from grail.infra.startup import start_up_over
from grail.tracking.tracker import check_store, sqlite_path

log = logging.getLogger(__name__)

PARENT_CHECK_S = 0.5  # how often an idle worker checks that its parent still runs
METRIC_BATCH, PARAM_BATCH = 1000, 100  # MLflow's limits per log_batch call


class MLflowStore:
    """One run in one MLflow store, through ``MlflowClient``."""

    def __init__(self, tracking_uri: str, experiment: str) -> None:
        self.tracking_uri, self.experiment = tracking_uri, experiment
        self.experiment_id: str | None = None
        self.run_id: str | None = None
        self.client: Any = None

    def connect(self) -> None:
        """The client and the experiment id (created on first use; safe when processes race)."""
        import mlflow
        from mlflow.exceptions import MlflowException

        check_store(self.tracking_uri)
        with store_lock(self.tracking_uri):  # first use creates the SQLite schema: one process at a time
            if self.tracking_uri.startswith("sqlite:///"):
                _create_sqlite_store(sqlite_path(self.tracking_uri))
            mlflow.set_tracking_uri(self.tracking_uri)
            experiment = self._open_client()
            if experiment is None:
                try:
                    self.experiment_id = self.client.create_experiment(
                        self.experiment, artifact_location=artifact_location(self.tracking_uri, self.experiment))
                except MlflowException:  # another process (on a server) created it meanwhile
                    experiment = self.client.get_experiment_by_name(self.experiment)
                    if experiment is None:
                        raise
            if experiment is not None:
                self.experiment_id = experiment.experiment_id
            if experiment is None or KIND_TAG not in experiment.tags:
                self.client.set_experiment_tag(self.experiment_id, KIND_TAG, KIND)

    def _open_client(self) -> Any:
        """The client and the experiment (None if missing); a SQLite store that cannot be opened
        (not a database, a half-made schema) is one line, not a traceback.

        MLflow builds a new store's schema in place and takes no lock, so a store another program
        (``mlflow ui``) is making at this moment fails to open until it is done: while the file is an
        SQLite file that was written in the last :data:`STORE_SETTLE_S`, it is opened again, for up
        to :data:`STORE_WAIT_S`."""
        from mlflow.tracking import MlflowClient

        waited, db = 0.0, sqlite_path(self.tracking_uri) if self.tracking_uri.startswith("sqlite:///") else None
        while True:
            try:
                self.client = MlflowClient(self.tracking_uri)
                return self.client.get_experiment_by_name(self.experiment)
            except Exception as exc:  # SQLAlchemy and MLflow errors of a broken file
                if db is None:
                    raise
                first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:200]
                if waited < STORE_WAIT_S and _being_written(db):
                    if not waited:
                        log.warning("the MLflow store %s is being written by another program (%s): waiting for it",
                                    db, first)
                    time.sleep(STORE_RETRY_S)
                    waited += STORE_RETRY_S
                    continue
                raise ConfigError(f"tracking.tracking_uri={self.tracking_uri}: the MLflow store cannot be opened "
                                  f"({first}); move the file away (an older GRAIL killed while creating it leaves it "
                                  "half-made)" + (f", or stop the program that kept writing it for {waited:.0f} s"
                                                  if waited else "")) from None

    def open_run(self, run_name: str, params: Mapping[str, str], tags: Mapping[str, str], pid: int,
                 entry: str) -> None:
        """Create the run (after closing orphans) tagged with the tracked process's pid; long config
        lists become one artifact each."""
        from mlflow.entities import Param

        self.connect()
        self._close_orphans()
        params, lists = collapse_lists(params)
        tags = {**system_tags(entry), **dict(tags), HOST_TAG: socket.gethostname(), PID_TAG: str(pid)}
        run = self.client.create_run(self.experiment_id, run_name=run_name[:MAX_RUN_NAME], tags=tags)
        self.run_id = run.info.run_id
        items = [Param(k, v) for k, v in params.items()]
        for i in range(0, len(items), PARAM_BATCH):
            self.client.log_batch(self.run_id, params=items[i:i + PARAM_BATCH])
        if lists:
            with tempfile.TemporaryDirectory(prefix="grail-mlflow-") as tmp:
                write_lists(lists, Path(tmp))
                self.client.log_artifacts(self.run_id, tmp)

    def attach(self, run_id: str) -> None:
        """Log to a run that exists already (a sweep's parent, closed by the process that opened it)."""
        self.connect()
        self.run_id = run_id

    def log_metrics(self, metrics: Mapping[str, float], step: int, time_ms: int) -> None:
        from mlflow.entities import Metric

        batch = [Metric(k, float(v), time_ms, step) for k, v in metrics.items() if math.isfinite(float(v))]
        for i in range(0, len(batch), METRIC_BATCH):
            self.client.log_batch(self.run_id, metrics=batch[i:i + METRIC_BATCH])

    def log_artifacts(self, folder: str) -> None:
        """The folder's files but its owner file (which process holds the folder, not what the run
        made), and a ``.txt`` copy of each PDDL file and plan (MLflow's UI previews those)."""
        root = Path(folder)
        for path in sorted(p for p in root.rglob("*") if p.is_file() and p.name != OWNER_FILE):
            where = path.parent.relative_to(root).as_posix()
            self.client.log_artifact(self.run_id, str(path), None if where == "." else where)
        with tempfile.TemporaryDirectory(prefix="grail-mlflow-") as tmp:
            if text_copies(root, Path(tmp)):
                self.client.log_artifacts(self.run_id, tmp)

    def log_artifact(self, path: str) -> None:
        self.client.log_artifact(self.run_id, path)

    def end(self, status: str) -> None:
        self.client.set_terminated(self.run_id, status=status)

    def sweep_jobs(self, sweep: str, metric: str) -> list[dict]:
        """Status and ``metric`` (None when absent) of each job of a sweep (its parent excluded): a job
        that ran again (Ray re-ran it after its node died) counts once, by its last attempt."""
        runs = self.client.search_runs([self.experiment_id], filter_string=f"tags.`{SWEEP_TAG}` = '{sweep}'",
                                       order_by=["attributes.start_time ASC"], max_results=10000)
        last = {r.data.tags.get(SWEEP_JOB_TAG, r.info.run_id): r for r in runs if r.data.tags.get(ROLE_TAG) != "sweep"}
        return [{"status": r.info.status, "metric": r.data.metrics.get(metric)} for r in last.values()]

    def _close_orphans(self) -> None:
        """Mark KILLED the RUNNING runs of this host whose process is gone (kill -9, power loss),
        so a crash never leaves a run that looks as if it were still going."""
        host = socket.gethostname()
        running = self.client.search_runs(
            [self.experiment_id], filter_string=f"attributes.status = 'RUNNING' and tags.`{HOST_TAG}` = '{host}'",
            max_results=1000)
        for run in running:
            pid = int(run.data.tags.get(PID_TAG, "0") or 0)
            if pid > 0 and not pid_alive(pid):
                # Read again now that its process is known gone: a run that ended after the search above
                # is FINISHED by now (its end is written before its process exits), and must stay so.
                if self.client.get_run(run.info.run_id).info.status != "RUNNING":
                    continue
                log.warning("MLflow run %s (pid %d) was left RUNNING by a process that died; marking it KILLED",
                            run.info.run_id, pid)
                self.client.set_terminated(run.info.run_id, status="KILLED")


STORE_SETTLE_S = 3.0  # an SQLite store written this recently may be another program's, its schema half-made
STORE_WAIT_S = 60.0  # how long a run waits for such a store to open
STORE_RETRY_S = 0.5
SQLITE_HEADER = b"SQLite format 3\x00"


def _being_written(db: Path) -> bool:
    """Whether ``db`` is an SQLite file that it or its journal was written in the last :data:`STORE_SETTLE_S`
    (a file that is not SQLite at all is nobody's store in the making)."""
    try:
        with db.open("rb") as file:
            header = file.read(len(SQLITE_HEADER))
        journal = db.with_name(db.name + "-journal")
        written = max(path.stat().st_mtime for path in (db, journal) if path.exists())
    except (OSError, ValueError):
        return False
    return header == SQLITE_HEADER and time.time() - written < STORE_SETTLE_S


def _create_sqlite_store(db: Path) -> None:
    """Create a missing SQLite store whole, or not at all (call under :func:`store_lock`).

    MLflow builds the schema in place over dozens of migrations (~1 s of CPU); a process killed
    meanwhile would leave a half-made file that every later run fails on. The store is therefore
    made in ``<name>.partial-<pid>`` and renamed into place once complete; partial files of killed
    processes are removed. It is a copy of an empty store that MLflow built once for this MLflow
    version (:func:`empty_store_template`), its default experiment pointed at this store's artifact
    folder: the store MLflow would have built here. A store that another program made meanwhile
    (MLflow itself takes no lock: ``mlflow ui`` started at that moment) is kept, never replaced:
    its open connections would go on writing to a file that nobody reads any more.
    """
    partial = _partial(db)
    if db.exists():
        return
    template = empty_store_template()
    if template is None:  # no cache folder to keep it in: MLflow builds this store itself
        _build_empty_store(partial, db.parent / "mlartifacts")
    else:
        shutil.copyfile(template, partial)
        if not _point_default_experiment(partial, db.parent / "mlartifacts"):
            partial.unlink()
            raise GrailError(f"the empty MLflow store {template} has no default experiment: remove it and run again")
    _move_into_place_unless_there(partial, db)


def _move_into_place_unless_there(partial: Path, path: Path) -> None:
    """Rename ``partial`` to ``path`` in one step unless ``path`` exists by then (a hard link fails
    on an existing name, where a rename would replace it); filesystems without hard links rename."""
    try:
        os.link(partial, path)
    except FileExistsError:
        log.warning("%s was made by another program meanwhile: it is used as it is", path)
    except OSError:  # no hard links on this filesystem
        if not path.exists():
            os.replace(partial, path)
    partial.unlink(missing_ok=True)


def _partial(path: Path) -> Path:
    """Where this process makes ``path`` before renaming it into place; the partial files of killed
    processes are removed first (call under the path's :func:`store_lock`)."""
    for stale in path.parent.glob(f"{path.name}.partial-*"):
        stale.unlink(missing_ok=True)  # we hold the lock: whoever wrote it was killed
    return path.with_name(f"{path.name}.partial-{os.getpid()}")


def _build_empty_store(db: Path, artifact_root: Path) -> None:
    """MLflow's own empty store at ``db``: the schema by every migration, and the default experiment."""
    from mlflow.store.tracking.sqlalchemy_store import SqlAlchemyStore

    store = SqlAlchemyStore(f"sqlite:///{db}", str(artifact_root))  # runs every migration
    store.engine.dispose()
    getattr(SqlAlchemyStore, "_engine_map", {}).pop(f"sqlite:///{db}", None)  # a cached engine of that path


def _point_default_experiment(db: Path, artifact_root: Path) -> bool:
    """Give a copied store's default experiment (id 0) this store's artifact folder and the time now,
    as MLflow does when it creates a store (its artifact location is the one path a store holds);
    False when the copy has no default experiment."""
    now_ms = int(time.time() * 1000)
    with contextlib.closing(sqlite3.connect(db)) as connection, connection:
        changed = connection.execute(
            "UPDATE experiments SET artifact_location = ?, creation_time = ?, last_update_time = ? "
            "WHERE experiment_id = 0", ((artifact_root / "0").as_posix(), now_ms, now_ms)).rowcount
    return changed == 1


def empty_store_template() -> Path | None:
    """An empty SQLite store built once by this MLflow version (``<cache>/grail/mlflow-<version>-empty.db``,
    ``<cache>`` = ``$XDG_CACHE_HOME`` or ``~/.cache``), made whole or not at all under a lock; None
    when that folder cannot be written."""
    import mlflow

    folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "grail"
    template = folder / f"mlflow-{mlflow.__version__}-empty.db"
    if template.is_file():
        return template
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with store_lock(f"sqlite:///{template}"):
            partial = _partial(template)
            if not template.is_file():
                _build_empty_store(partial, folder / "mlartifacts")
                os.replace(partial, template)
    except OSError as exc:
        log.debug("no empty-store template in %s (%s): MLflow builds each store itself", folder, exc)
        return None
    return template


@contextlib.contextmanager
def store_lock(uri: str) -> Iterator[None]:
    """An exclusive lock beside a SQLite store (a no-op for other stores)."""
    if not uri.startswith("sqlite:///"):
        yield
        return
    lock_path = sqlite_path(uri).with_suffix(".lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def artifact_location(uri: str, experiment: str) -> str | None:
    """Keep a SQLite store's artifacts next to it (``outputs/mlartifacts``), not in the cwd."""
    if uri.startswith("sqlite:///"):
        return (sqlite_path(uri).parent / "mlartifacts" / experiment).resolve().as_uri()
    return None


# --------------------------------------------------------------------------------- the process


class _Replies:
    """Answer lines on the protocol stream; a parent that is gone is not an error."""

    def __init__(self, stream: IO[str]) -> None:
        self.stream, self.lock = stream, threading.Lock()

    def send(self, message: dict) -> None:
        with self.lock:
            try:
                self.stream.write(json.dumps(message) + "\n")
                self.stream.flush()
            except (OSError, ValueError):
                pass


class _ForwardLogs(logging.Handler):
    """Warnings of this process's loggers as protocol lines, for the run's own log."""

    def __init__(self, replies: _Replies) -> None:
        super().__init__(logging.WARNING)
        self.replies = replies

    def emit(self, record: logging.LogRecord) -> None:
        self.replies.send({"log": record.levelno, "name": record.name, "message": record.getMessage()})


def serve(commands: queue.Queue, replies: _Replies, parent: dict, parent_gone: threading.Event) -> None:
    """Run the commands in order and answer each; close the open run as KILLED when the tracked process
    (``parent``: an owner record, :func:`grail.infra.owner.process_record`; a ``watch`` line names another) goes.

    A run being opened when the parent dies is opened in full, then closed KILLED: it is never
    left RUNNING. A run not yet begun when the parent is known dead is not opened at all. After
    ``end``/``leave`` with ``"stay": true`` (a multirun job whose process may run another job) this
    process waits for the next run, its stores still open: a sweep pays mlflow's import and the
    store's opening once per job process, not once per job."""
    stores: dict[tuple[str, str], MLflowStore] = {}
    store: MLflowStore | None = None
    while True:
        try:
            command = commands.get(timeout=PARENT_CHECK_S)
        except queue.Empty:
            command = None if is_gone(parent) else {}
        if command is None:  # the parent died (or closed the pipe without ``end``)
            if store is not None and store.run_id is not None:
                log.warning("the run's process (pid %s) is gone; marking MLflow run %s KILLED", parent.get("pid"),
                            store.run_id)
                store.end("KILLED")
            return
        if not command:
            continue
        op = command.pop("op")
        if op == "watch":  # the process this one tracks (whoever forked it)
            parent = command["process"]
            continue
        if op in ("start", "attach") and parent_gone.is_set():
            return  # the parent died before its run was opened: there is nothing to record or close
        if op in ("start", "attach"):
            key = (command["tracking_uri"], command["experiment"])
            store = stores.setdefault(key, MLflowStore(*key))
            store.run_id = None
        try:
            replies.send({"op": op, "ok": True, **_do(op, command, store)})
        except Exception as exc:  # noqa: BLE001  # every failure goes back to the run as one line
            replies.send({"op": op, **error_reply(exc, op, store.tracking_uri if store is not None else "")})
        if op in ("start", "attach"):
            start_up_over()  # mlflow and its store's modules are imported: collect garbage from now on
        if op in ("end", "leave"):
            if not command.get("stay"):
                return
            if store is not None:
                store.run_id = None  # closed (or left to the process that opened it): not this process's to close


def _do(op: str, args: dict, store: MLflowStore | None) -> dict:
    """One command (``start`` or ``attach`` first, then ``log_*``, ``sweep_jobs``, ``sweep_table``, ``end`` or
    ``leave``); its answer."""
    if op == "start" and store is not None:
        store.open_run(args["run_name"], args["params"], args["tags"], args["pid"], args["entry"])
        return {"run_id": store.run_id, "experiment_id": store.experiment_id}
    if op == "attach" and store is not None:
        store.attach(args["run_id"])
        return {"run_id": store.run_id, "experiment_id": store.experiment_id}
    if op == "leave":
        return {}
    if store is None or store.run_id is None:
        return {"skipped": "no run is open"}  # opening failed: that error was answered already
    if op == "log_metrics":
        store.log_metrics(args["metrics"], args["step"], args["time_ms"])
    elif op == "log_artifacts":
        store.log_artifacts(args["folder"])
    elif op == "log_artifact":
        store.log_artifact(args["path"])
    elif op == "sweep_jobs":
        return {"jobs": store.sweep_jobs(args["sweep"], args["metric"])}
    elif op == "sweep_table":
        return _sweep_table(store, args["sweep"])
    elif op == "end":
        store.end(args["status"])
    else:
        raise ValueError(f"unknown command {op!r}")
    return {}


def _sweep_table(store: MLflowStore, sweep: str) -> dict:
    """The table ``grail-compare --sweep`` prints for this sweep, made here, where mlflow is imported
    already: the sweep's own process would import it for this alone (~1.5 s of CPU at a sweep's end)."""
    from grail.tracking.comparison import compare, render

    try:
        return {"table": render(compare(store.tracking_uri, store.experiment, sweep=sweep))}
    except GrailError as exc:  # e.g. no job was recorded: said in the summary's place, not a failure
        return {"table_error": str(exc)}


def error_reply(exc: BaseException, op: str, uri: str) -> dict:
    """A GRAIL error as it is; anything else as one GrailError line naming the store and the call."""
    if isinstance(exc, GrailError):
        return {"error": str(exc), "kind": type(exc).__name__}
    first = (str(exc).strip().splitlines() or [""])[0][:300]
    return {"error": f"tracking.tracking_uri={uri}: MLflow failed in {op} ({type(exc).__name__}: {first})",
            "kind": "GrailError"}


def _read_commands(commands: queue.Queue, parent_gone: threading.Event) -> None:
    """Queue each stdin line; at EOF a ``None`` command after the rest, and, when the parent closed
    the pipe with a run open (no ``end`` after its last ``start``: it died), say that it is gone."""
    ended = False
    for line in sys.stdin:
        try:
            command = json.loads(line)
        except ValueError:  # half a line: the parent was killed while writing it
            ended = False
            break
        ended = command.get("op") in ("end", "leave")
        commands.put(command)
    if not ended:
        parent_gone.set()
    commands.put(None)


def main() -> None:
    """The MLflow process's entry point (started by :class:`grail.tracking.tracker.MLflowTracker`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it ends the run KILLED
    parent = process_record(os.getppid())  # until the first line names the run's process
    replies = _Replies(os.fdopen(os.dup(1), "w"))
    os.dup2(2, 1)  # a library's print() must not corrupt the answers
    logging.basicConfig(level=logging.WARNING, handlers=[_ForwardLogs(replies)])
    commands: queue.Queue = queue.Queue()
    parent_gone = threading.Event()
    threading.Thread(target=_read_commands, args=(commands, parent_gone), daemon=True).start()
    import mlflow  # noqa: F401  # now, before the first command: a child started early has it imported when its run starts

    serve(commands, replies, parent, parent_gone)
    os._exit(0)  # all is answered and stored: skip the teardown of mlflow's modules and threads (seconds)


if __name__ == "__main__":
    main()
