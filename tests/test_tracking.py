"""What a run's MLflow record shows a user: system tags, a telling name, few params, readable domains."""

from __future__ import annotations

import contextlib
import functools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import warm_python
from conftest import REPO, children_with, compose, mlflow_tracker, run_grail
from omegaconf import OmegaConf

from grail.errors import GrailError
from grail.tracking.tracker import KIND, KIND_TAG, PID_TAG, flatten

DOMAIN = "; written by the LLM\n(define (domain grail_maze)\n  (:predicates (at ?c))\n)\n"


def _record(uri: str, run_id: str):
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    return client, client.get_run(run_id)


def _artifacts(client, run_id: str, path: str = "") -> set[str]:
    found = set()
    for item in client.list_artifacts(run_id, path or None):
        found |= _artifacts(client, run_id, item.path) if item.is_dir else {item.path}
    return found


def test_record_has_system_tags_a_summary_param_and_text_copies(tmp_path: Path) -> None:
    cfg = compose()
    segments = OmegaConf.to_container(cfg.actuation.segments, resolve=True)
    params = flatten(OmegaConf.to_container(cfg, resolve=True))
    assert sum(k.startswith("actuation.segments.") for k in params) > 90  # what used to flood the params
    run_dir = tmp_path / "run"
    (run_dir / "domain_attempts").mkdir(parents=True)
    (run_dir / "problems").mkdir()
    (run_dir / "domain.pddl").write_text(DOMAIN)
    (run_dir / "domain_attempts" / "round0_domain.pddl").write_text(DOMAIN)
    (run_dir / "problems" / "maze_01.pddl").write_text("(define (problem maze_01) (:domain grail_maze))\n")
    (run_dir / "problems" / "maze_01.plan").write_text("(move_forward cell0101 cell0102)\n; cost = 1 (unit cost)\n")
    (run_dir / ".grail-owner.json").write_text('{"host": "h", "pid": 1}')  # which process holds the folder

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    tracker = mlflow_tracker(uri, "tracking.experiment=grail")
    tracker.start(params, {"run_dir": str(run_dir)})
    tracker.log_artifacts(run_dir)
    tracker.end()
    client, run = _record(uri, tracker.run_id)

    logged = run.data.params
    assert not any(k.startswith("actuation.segments.") for k in logged)
    assert logged["actuation.segments"] == f"{len(segments)} items, 75.0 s in all (params/actuation.segments.json)"
    assert "transform.k" in logged and len(logged) < len(params) - 80
    assert logged["stages"] == "[" + ", ".join(cfg.stages) + "]"  # as typed on the command line, not a Python repr
    stored = json.loads(Path(client.download_artifacts(tracker.run_id, "params/actuation.segments.json",
                                                       str(tmp_path))).read_text())
    assert stored == segments

    tags = run.data.tags
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    assert tags["mlflow.source.git.commit"] == head
    assert tags["grail.git_dirty"] in ("true", "false")
    assert tags["mlflow.source.type"] == "LOCAL" and tags["mlflow.source.name"] and tags["mlflow.user"]
    assert run.info.run_name == "defaults [run]"  # no overrides outside the app; the folder's name

    artifacts = _artifacts(client, tracker.run_id)
    assert {"domain.pddl", "domain.pddl.txt", "domain_attempts/round0_domain.pddl.txt", "problems/maze_01.pddl",
            "problems/maze_01.pddl.txt", "problems/maze_01.plan", "problems/maze_01.plan.txt"} <= artifacts
    assert ".grail-owner.json" not in artifacts
    text = Path(client.download_artifacts(tracker.run_id, "domain.pddl.txt", str(tmp_path / "dl"))).read_text()
    assert text == DOMAIN
    assert client.get_experiment_by_name("grail").tags[KIND_TAG] == KIND  # MLflow 3's UI opens on the runs


@pytest.mark.slow
def test_app_run_is_named_after_its_overrides(outputs: Path) -> None:
    result = run_grail("experiment=symbols_only", "symbols.candidates.policy=sample", "transform=identity",
                       outputs=outputs)
    assert result.returncode == 0, result.stderr[-2000:]
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    (run,) = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    (run_dir,) = (p for p in (outputs / "runs").glob("*/*") if p.is_dir())
    clock, token = run_dir.name.partition(".")[0], run_dir.name.rsplit("-", 1)[1]  # 05-32-04.342006-6964ed
    assert run.info.run_name == ("experiment=symbols_only symbols.candidates.policy=sample transform=identity "
                                 f"[{clock.replace('-', ':')} {token}]")  # two runs of one command: told apart
    assert run.data.tags["mlflow.source.name"] == "grail"
    assert (run_dir / "grail.log").is_file() and not (run_dir / "cli.log").exists()


# --------------------------------------------------------------------------------- the MLflow process

RUN_SCRIPT = """
import json, os, sys
popens = []
sys.addaudithook(lambda event, args: popens.append(" ".join(map(str, args[1]))) if event == "subprocess.Popen" else None)
sys.path.insert(0, "tests")
from conftest import compose
from test_tracking import tracking_children
from grail.pipeline import run
result = run(compose(*sys.argv[2:]), sys.argv[1])
print(json.dumps({"mlflow_imported": "mlflow" in sys.modules, "link": result.tracking_link, "pid": os.getpid(),
                  "tracking_processes": sum("grail.tracking.worker" in p for p in popens),
                  "children_left": tracking_children(os.getpid())}))
"""
SMALL = ("experiment=symbols_only", "symbols.candidates.policy=sample", "progress=false")


def _pipeline_run(outputs: Path, *overrides: str) -> dict:
    """``pipeline.run`` in a fresh interpreter: what it returned, and what its process imported and started."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-c", RUN_SCRIPT, str(outputs / "run"), f"paths.outputs={outputs}", *SMALL,
                           *overrides], cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def tracking_children(pid: int) -> list[int]:
    """The MLflow processes (grail.tracking.worker) among the children of ``pid``."""
    return children_with(pid, b"grail.tracking.worker")


def _running(pid: int) -> bool:
    """Whether the process runs (a zombie does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.slow
def test_a_run_is_recorded_in_full_by_a_child_and_its_own_process_never_imports_mlflow(warm_outputs: Path) -> None:
    outputs = warm_outputs  # the answers from the warm store: the test is about the record
    seen = _pipeline_run(outputs)
    assert seen["mlflow_imported"] is False
    assert seen["tracking_processes"] == 1 and seen["children_left"] == []
    store = outputs / "mlflow.db"
    assert seen["link"].endswith(f"   (grail-ui --store {store})")  # how to open it
    client, run = _record(f"sqlite:///{store}", seen["link"].split(" run ")[-1].split()[0])
    assert run.info.status == "FINISHED"
    assert run.data.tags[PID_TAG] == str(seen["pid"])  # the run's process, not the MLflow process
    assert run.data.tags["run_dir"] == str(outputs / "run")
    assert run.data.params["stages"] == "[simulate, symbols]" and "transform.k" in run.data.params
    assert {"ari", "llm_calls", "time_symbols_s"} <= set(run.data.metrics)
    artifacts = _artifacts(client, run.info.run_id)
    assert {"config.yaml", "symbols.json", "report.html", "params/actuation.segments.json"} <= artifacts


@pytest.mark.slow
def test_tracking_disabled_starts_no_mlflow_process(warm_outputs: Path) -> None:
    outputs = warm_outputs
    seen = _pipeline_run(outputs, "tracking.enabled=false", "figures=false")  # (no figure process either)
    assert seen["tracking_processes"] == 0 and seen["mlflow_imported"] is False
    assert seen["link"] == "(tracking disabled)" and not (outputs / "mlflow.db").exists()


@pytest.mark.slow
def test_a_store_that_cannot_be_opened_stops_the_run_in_one_line(outputs: Path) -> None:
    db = outputs / "mlflow.db"
    db.write_bytes(b"this is not an SQLite file\n" * 40)
    result = run_grail(*SMALL, outputs=outputs)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    (line,) = [line for line in result.stderr.splitlines() if line.startswith("grail: error:")]
    assert line.startswith(f"grail: error: tracking.tracking_uri=sqlite:///{db}: the MLflow store cannot be opened")
    assert db.read_bytes() == b"this is not an SQLite file\n" * 40  # left as it was, nothing added
    assert sorted(p.name for p in outputs.glob("mlflow*")) == ["mlflow.db", "mlflow.lock"]
    assert not list((outputs / "runs").rglob("report.html"))  # the run stopped


@pytest.mark.slow
def test_a_run_killed_with_sigkill_is_closed_as_killed_by_its_mlflow_process(outputs: Path) -> None:
    """kill -9 of the run's process: its MLflow process sees the pipe close, marks the run KILLED and exits."""

    from grail.tools.fault_server import FaultPlan, FaultServer
    from grail.tools.faults import drill_env, grail_command

    with FaultServer(FaultPlan(always="slow"), slow_s=600) as server:  # every LLM request is held: the run waits
        proc = subprocess.Popen(grail_command(server.url, outputs), cwd=REPO, env=drill_env(),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            runs = _wait_for(lambda: _runs(outputs, "RUNNING"), proc)
            assert runs[0].data.tags[PID_TAG] == str(proc.pid)
            (worker,) = tracking_children(proc.pid)
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
            (killed,) = _wait_for(lambda: _runs(outputs, "KILLED"))
        finally:
            if proc.poll() is None:
                proc.kill()
    assert killed.info.run_id == runs[0].info.run_id and killed.info.end_time
    _wait_for(lambda: not _running(worker))  # and the MLflow process is gone


@pytest.mark.slow
def test_ctrl_c_ends_the_run_as_interrupted_and_killed_even_when_its_mlflow_process_had_died(tmp_path: Path) -> None:
    """SIGINT (what Ctrl-C sends) while the run waits for the LLM: the command ends as Python ends on
    Ctrl-C (by SIGINT, KeyboardInterrupt), not with an error line and exit 2, and its MLflow run is KILLED,
    as MLflow's own runs are. When the run's MLflow process had died meanwhile, that is a warning: the
    interrupt is still what ends the command (a cleanup's error used to replace it)."""
    from mlflow.tracking import MlflowClient

    from grail.tools.fault_server import FaultPlan, FaultServer
    from grail.tools.faults import drill_env, grail_command

    ended = {}
    for case in ("mlflow alive", "mlflow died"):
        outputs = tmp_path / case.replace(" ", "_")
        with FaultServer(FaultPlan(always="slow"), slow_s=600) as server:  # every LLM request is held: the run waits
            command = grail_command(server.url, outputs, "llm.timeout_s=600")
            if case == "mlflow died":  # a fresh interpreter: its MLflow process is its own child, to be found and killed
                env = {**drill_env(), "PYTHONFAULTHANDLER": "1"}  # its threads' stacks on SIGABRT, should it hang
                proc = subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True)
            else:
                proc = warm_python.popen(command, cwd=REPO, env=drill_env())
            try:
                if case == "mlflow died":  # working: it has opened the store and the run
                    _wait_for(lambda: _runs(outputs, "RUNNING"), proc)
                _wait_for(lambda: server.requests, proc)  # asking the LLM
                if case == "mlflow died":
                    (worker,) = tracking_children(proc.pid)
                    os.kill(worker, signal.SIGKILL)
                    _wait_for(lambda: not _running(worker))
                os.kill(proc.pid, signal.SIGINT)  # (the warm process is no Popen: no send_signal)
                try:
                    stdout, stderr = proc.communicate(timeout=120)
                except subprocess.TimeoutExpired:
                    os.kill(proc.pid, signal.SIGABRT)
                    stdout, stderr = proc.communicate(timeout=60)
                    threads = stderr.split("\nExtension modules:")[0]  # (faulthandler's list of them follows)
                    pytest.fail(f"{case}: the run went on for 120 s after SIGINT; its threads:\n{threads[-8000:]}")
            finally:
                if proc.poll() is None:
                    proc.kill()
        ended[case] = (proc.returncode, [line for line in stderr.splitlines() if line.strip()], stdout)
    for case, (code, lines, _) in ended.items():
        assert code == -signal.SIGINT and lines[-1] == "KeyboardInterrupt", (case, lines[-20:])
        assert not any(line.startswith("grail: error") for line in lines), (case, lines)
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow_alive/mlflow.db")
    assert [r.info.status for r in client.search_runs([client.get_experiment_by_name("grail").experiment_id])] == ["KILLED"]
    warned = [line for line in ended["mlflow died"][2].splitlines() if "[WARNING]" in line]  # the run's log, on stdout
    assert any("the MLflow process" in line and "was killed by signal 9" in line for line in warned), warned


def test_an_mlflow_process_that_dies_is_one_line_in_the_run(tmp_path: Path) -> None:
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    tracker = mlflow_tracker(uri)
    tracker.start({"a": "1"})
    worker = tracker.child_pid
    assert worker in tracking_children(os.getpid()) or _running(worker)  # /proc's children list can miss one
    os.kill(worker, signal.SIGKILL)
    with pytest.raises(GrailError) as died:
        tracker.end()
    assert str(died.value) == (f"tracking.tracking_uri={uri}: the MLflow process (pid {worker}) was killed by signal 9 "
                               "before the run was recorded in full")
    assert not _running(worker)
    tracker.end()  # said once: the run is over


SERVER = """
import sys
from grail.server.daemon import serve
serve(sys.argv[1], watch_stdin=True, idle_s=None, preload=())
"""


def _parent_of(pid: int) -> int | None:
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def test_an_mlflow_process_forked_from_a_server_tracks_its_run_not_the_server(tmp_path: Path,
                                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """A run forked from a grail-server has its MLflow process forked from the server too; the server
    killed (kill -9) while the run goes on must not end the run's record (it was marked KILLED, and the
    run failed with "the MLflow process ... before the run was recorded in full")."""
    import tempfile

    from grail.infra import child_python
    from grail.server.client import start_child_here

    folder = Path(tempfile.mkdtemp(prefix="grail-t-"))  # a socket path short enough for AF_UNIX
    server = subprocess.Popen([sys.executable, "-c", SERVER, str(folder / "socket")], cwd=REPO, stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert server.stdout.readline().strip() == "ready"
        monkeypatch.setattr(child_python, "start_child", functools.partial(start_child_here, str(folder / "socket")))
        uri = f"sqlite:///{tmp_path}/mlflow.db"
        tracker = mlflow_tracker(uri)
        tracker.start({"a": "1"})
        assert tracker.run_id and _parent_of(tracker.child_pid) == server.pid  # forked from the server
        server.kill()
        server.wait(timeout=30)
        _wait_for(lambda: _parent_of(tracker.child_pid) != server.pid)  # re-parented
        time.sleep(1.5)  # a few of the MLflow process's checks of the process it tracks
        tracker.log_metrics({"ari": 0.5})
        tracker.end()
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()
    _, run = _record(uri, tracker.run_id)
    assert run.info.status == "FINISHED" and run.data.metrics["ari"] == 0.5


@functools.cache
def _client_of(db: Path):
    from mlflow.tracking import MlflowClient

    return MlflowClient(f"sqlite:///{db}")


def _runs(outputs: Path, status: str) -> list:
    """The runs with that status; none before the run has made its store (it appears whole). The
    client is made only then: MLflow's client creates a missing store itself, in place."""
    if not (outputs / "mlflow.db").exists():
        return []
    client = _client_of(outputs / "mlflow.db")
    experiment = client.get_experiment_by_name("grail")
    return client.search_runs([experiment.experiment_id], f"attributes.status = '{status}'") if experiment else []


def _wait_for(found, proc: subprocess.Popen | None = None, timeout_s: float = 300):
    deadline = time.monotonic() + timeout_s
    while not (value := found()):
        assert proc is None or proc.poll() is None, f"the run ended early (exit {proc.returncode})"
        assert time.monotonic() < deadline, "gave up waiting"
        time.sleep(0.2)
    return value


def test_runs_made_in_turn_by_one_sweep_process_share_its_mlflow_process(tmp_path: Path) -> None:
    """A multirun job's tracker keeps its MLflow process for the next job of the same process; both
    records are whole, and the last tracker's process exits."""
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    first = mlflow_tracker(uri)
    first.start({"job": "0"})
    first.log_metrics({"ari": 0.5})
    worker = first.child_pid
    first.end(keep_process=True)
    assert _running(worker)
    second = mlflow_tracker(uri)
    second.start({"job": "1"})
    assert second.child_pid == worker
    second.log_metrics({"ari": 0.25})
    second.end("FAILED")  # outside a multirun: the process is not kept
    assert not _running(worker)
    for tracker, status, ari in ((first, "FINISHED", 0.5), (second, "FAILED", 0.25)):
        _, run = _record(uri, tracker.run_id)
        assert run.info.status == status and run.data.metrics["ari"] == ari
        assert run.data.params["job"] == ("0" if tracker is first else "1")


KEEP_THEN_WAIT = """
import sys, time
sys.path.insert(0, "tests")
from conftest import mlflow_tracker
first = mlflow_tracker(sys.argv[1])
first.start({"job": "0"})
first.end(keep_process=True)
second = mlflow_tracker(sys.argv[1])
second.start({"job": "1"})
print(first.run_id, second.run_id, second.child_pid, flush=True)
time.sleep(600)
"""


@pytest.mark.slow
def test_a_kept_mlflow_process_closes_the_open_run_killed_when_its_process_is_killed(tmp_path: Path) -> None:
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    proc = subprocess.Popen([sys.executable, "-c", KEEP_THEN_WAIT, uri], cwd=REPO, stdout=subprocess.PIPE, text=True)
    try:
        first_id, second_id, worker = proc.stdout.readline().split()
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        _wait_for(lambda: not _running(int(worker)))
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _record(uri, first_id)[1].info.status == "FINISHED"  # ended before: left as it was
    assert _record(uri, second_id)[1].info.status == "KILLED"  # open when its process died


def _store_facts(db: Path) -> tuple:
    """A SQLite store's schema (each statement's lines sorted: MLflow's migrations write a table's
    constraints in no fixed order), migration revision and experiments, as sqlite3 reads them."""
    import sqlite3

    with sqlite3.connect(db) as connection:
        schema = sorted((kind, name, tuple(sorted(line.strip().rstrip(",") for line in (sql or "").splitlines())))
                        for kind, name, sql in connection.execute("SELECT type, name, sql FROM sqlite_master"))
        revision = connection.execute("SELECT version_num FROM alembic_version").fetchall()
        experiments = connection.execute("SELECT experiment_id, name, artifact_location, lifecycle_stage "
                                         "FROM experiments").fetchall()
    return schema, revision, experiments


def test_a_new_store_is_the_empty_store_mlflow_builds_copied_from_one_built_once(tmp_path: Path,
                                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    from mlflow.tracking import MlflowClient

    from grail.tracking.worker import _build_empty_store, _create_sqlite_store, empty_store_template

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    built = tmp_path / "built"
    built.mkdir()
    _build_empty_store(built / "mlflow.db", built / "mlartifacts")  # what MLflow makes in a folder of its own
    schema, revision, experiments = _store_facts(built / "mlflow.db")
    assert experiments == [(0, "Default", f"{built}/mlartifacts/0", "active")]

    made = []
    for name in ("first", "second"):
        folder = tmp_path / name
        folder.mkdir()
        _create_sqlite_store(folder / "mlflow.db")
        made.append(_store_facts(folder / "mlflow.db"))
        assert made[-1] == (schema, revision, [(0, "Default", f"{folder}/mlartifacts/0", "active")])
        if name == "first":
            template = empty_store_template()
            assert template is not None and template.parent == tmp_path / "cache" / "grail"
            first_build = template.stat().st_mtime_ns
    assert empty_store_template().stat().st_mtime_ns == first_build  # built once, copied since

    client = MlflowClient(f"sqlite:///{tmp_path / 'second'}/mlflow.db")  # MLflow uses the copy as its own
    experiment = client.create_experiment("grail")
    run = client.create_run(experiment)
    client.log_metric(run.info.run_id, "ari", 0.9)
    assert client.get_run(run.info.run_id).data.metrics == {"ari": 0.9}


def test_a_store_another_program_made_meanwhile_is_kept_not_replaced(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """MLflow creates a SQLite store in place and takes no lock: a store that appears while GRAIL makes
    its copy (``mlflow ui`` started at that moment) stays, with what was written in it; replacing it
    would leave that program writing to a file that nobody reads (the test suite's own client did)."""
    import sqlite3

    import grail.tracking.worker as worker

    db = tmp_path / "mlflow.db"
    copy_its_template = worker._point_default_experiment

    def another_program_makes_it_meanwhile(partial: Path, artifact_root: Path) -> bool:
        with contextlib.closing(sqlite3.connect(db)) as connection, connection:
            connection.execute("CREATE TABLE theirs (note TEXT)")
            connection.execute("INSERT INTO theirs VALUES ('written by the other program')")
        return copy_its_template(partial, artifact_root)

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(worker, "_point_default_experiment", another_program_makes_it_meanwhile)
    worker._create_sqlite_store(db)
    with contextlib.closing(sqlite3.connect(db)) as connection:
        assert connection.execute("SELECT note FROM theirs").fetchall() == [("written by the other program",)]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("mlflow.db")] == ["mlflow.db"]  # no partial left


def _half_made_store(db: Path) -> Path:
    """An MLflow store whose schema has no version yet, as one looks while a program migrates it in place;
    and the whole empty store that program ends with."""
    import shutil
    import sqlite3

    from grail.tracking.worker import empty_store_template

    template = empty_store_template()
    shutil.copyfile(template, db)
    with contextlib.closing(sqlite3.connect(db)) as connection, connection:
        connection.execute("DELETE FROM alembic_version")
    return template


def test_a_store_another_program_is_still_making_is_waited_for_then_used(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """A run that opens a store while another program (``mlflow ui``) builds its schema in place waits
    while that program goes on writing it, then uses the finished store (it used to stop with one line)."""
    import logging
    import shutil
    import threading

    import grail.tracking.worker as worker

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    db = tmp_path / "mlflow.db"
    finished = _half_made_store(db)
    refused = threading.Event()

    class Refusals(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            if "is being written by another program" in record.getMessage():
                refused.set()

    def another_program() -> None:
        while not refused.wait(0.2):  # it goes on migrating until the run has been refused once
            os.utime(db)
        shutil.copyfile(finished, db)  # its last migration: the whole schema, in the same file

    handler = Refusals()
    logging.getLogger(worker.__name__).addHandler(handler)
    program = threading.Thread(target=another_program, daemon=True)
    program.start()
    try:
        store = worker.MLflowStore(f"sqlite:///{db}", "grail")
        store.connect()
    finally:
        refused.set()
        program.join()
        logging.getLogger(worker.__name__).removeHandler(handler)
    assert store.experiment_id is not None
    assert store.client.get_experiment(store.experiment_id).name == "grail"


def test_a_half_made_store_nobody_is_writing_stops_the_run_at_once(tmp_path: Path,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    import grail.tracking.worker as worker

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    db = tmp_path / "mlflow.db"
    _half_made_store(db)
    long_ago = time.time() - 3600
    os.utime(db, (long_ago, long_ago))  # left by an older GRAIL killed while it made the store
    with pytest.raises(GrailError, match="the MLflow store cannot be opened") as raised:
        worker.MLflowStore(f"sqlite:///{db}", "grail").connect()
    assert "half-made" in str(raised.value) and "kept writing" not in str(raised.value)  # refused, not waited for


def test_without_a_writable_cache_folder_mlflow_builds_each_new_store(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    from grail.tracking.worker import _create_sqlite_store, empty_store_template

    (tmp_path / "not_a_folder").write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "not_a_folder"))
    assert empty_store_template() is None
    _create_sqlite_store(tmp_path / "mlflow.db")
    assert _store_facts(tmp_path / "mlflow.db")[2] == [(0, "Default", f"{tmp_path}/mlartifacts/0", "active")]


def test_a_run_that_ends_while_another_run_looks_for_orphans_stays_finished(tmp_path: Path,
                                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """A new run closes the RUNNING runs whose process is gone as KILLED. One that ended between that
    search and the look at its process (eight runs at once did it) ended before its process exited:
    it stays FINISHED. A run whose process died without an end is still closed KILLED."""
    import socket

    from mlflow.tracking import MlflowClient

    from grail.tracking import worker as tracking_worker
    from grail.tracking.record import HOST_TAG

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    store = tracking_worker.MLflowStore(uri, "grail")
    store.connect()
    client = MlflowClient(uri)
    gone = subprocess.Popen(["true"])
    gone.wait()  # a process that has exited: its pid is not alive
    tags = {PID_TAG: str(gone.pid), HOST_TAG: socket.gethostname()}
    ending, orphan = (client.create_run(store.experiment_id, tags=tags).info.run_id for _ in range(2))

    def ends_meanwhile(pid: int) -> bool:  # the run ends just before its process is found gone
        if client.get_run(ending).info.status == "RUNNING":
            client.set_terminated(ending, status="FINISHED")
        return False

    monkeypatch.setattr(tracking_worker, "pid_alive", ends_meanwhile)
    store._close_orphans()
    assert client.get_run(ending).info.status == "FINISHED"  # before the fix: KILLED
    assert client.get_run(orphan).info.status == "KILLED"
