"""Comparing runs: ``grail-compare`` over a real MLflow store, and a run recorded by a real ``mlflow server``."""

from __future__ import annotations

import csv
import os
import signal
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from conftest import REPO, mlflow_tracker, run_grail, run_main
import warm_python

from grail.errors import ConfigError
from grail.tracking.tracker import PARENT_TAG, SWEEP_TAG

SERVER_START_S = 400  # a loaded 2-core machine needs minutes to import and start mlflow server


def _compare(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return warm_python.run([sys.executable, "-m", "grail.commands.compare", *args], cwd=REPO, env=env,
                          timeout=120)


def _compare_here(*args: str) -> subprocess.CompletedProcess:
    """The same ``grail.commands.compare.main`` in this process (conftest.run_main): no interpreter and mlflow import a call."""
    from grail.commands.compare import main

    return run_main(main, list(args))


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, str]:
    """A SQLite store with two plain runs and a sweep (parent + three jobs), written by GRAIL's tracker
    (made once, the tests only read it). Each run hands its MLflow process on to the next, as the jobs a
    sweep's process runs in turn do (``keep_process``): two processes in all, not six."""
    tmp_path = tmp_path_factory.mktemp("store")
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    for k, ari in (("10.0", 0.95), ("30.0", 0.90)):
        tracker = mlflow_tracker(uri, "tracking.experiment=cmp", f"tracking.run_name='plain k={k}'")
        tracker.start({"transform.k": k, "seed": "0"})
        tracker.log_metrics({"ari": ari, "n_clusters": 4})
        tracker.end(keep_process=True)
    parent = mlflow_tracker(uri, "tracking.experiment=cmp")
    parent.start_sweep(tmp_path / "sweep", {"swept": "clustering.min_cluster_size"}, ["clustering.min_cluster_size"])
    for job, (mcs, dbcv) in enumerate((("10", 0.21), ("30", 0.35), ("60", 0.28))):
        tracker = mlflow_tracker(uri, "tracking.experiment=cmp", f"tracking.run_name='job {job}'")
        tracker.start({"transform.k": "10.0", "clustering.min_cluster_size": mcs, "seed": "0"},
                      tags={SWEEP_TAG: str((tmp_path / "sweep").resolve()), PARENT_TAG: parent.run_id})
        tracker.log_metrics({"ari": 0.9, "dbcv": dbcv, "n_clusters": 4})
        tracker.end("FINISHED" if job < 2 else "FAILED", keep_process=job < 2)
    return uri, "cmp"


def test_latest_sweep_table_shows_the_varied_parameter_and_writes_csv(store: tuple[str, str], tmp_path: Path) -> None:
    uri, experiment = store
    out = tmp_path / "table.csv"
    result = _compare("--tracking-uri", uri, "--experiment", experiment, "--sweep", "latest",
                      "--metrics", "dbcv,ari", "--sort", "dbcv", "--csv", str(out))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split() == ["run", "run_id", "status", "clustering.min_cluster_size", "dbcv", "ari"]
    assert [line.split()[:2] for line in lines[1:4]] == [["job", "1"], ["job", "2"], ["job", "0"]]  # by dbcv
    assert "FAILED" in lines[2] and "transform.k" not in lines[0]  # the same in every job: not shown
    rows = list(csv.DictReader(out.open()))
    assert [(r["clustering.min_cluster_size"], float(r["dbcv"])) for r in rows] == [("30", 0.35), ("60", 0.28), ("10", 0.21)]
    assert all(len(r["run_id"]) == 32 for r in rows)


def test_experiment_table_leaves_sweep_parents_out(store: tuple[str, str]) -> None:
    uri, experiment = store
    result = _compare_here("--tracking-uri", uri, "--experiment", experiment, "--metrics", "ari")
    assert result.returncode == 0, result.stderr
    body = result.stdout.splitlines()[1:]
    assert len(body) == 5 and not any(line.startswith("sweep") for line in body)
    assert "transform.k" in result.stdout and "clustering.min_cluster_size" in result.stdout


@pytest.mark.parametrize("args, message", [
    (("--metrics", "nope"), "--metrics: 'nope' is in none of the runs; metrics there: ari, dbcv, "),
    (("--experiment", "missing"), "--experiment=missing: no such experiment in sqlite:///"),
    (("--sweep", "/no/such/sweep"), "--sweep=/no/such/sweep: no job runs tagged grail.sweep=/no/such/sweep"),
    (("--sort", "speed"), "--sort=speed: not a column of the table; columns: run, run_id, status"),
])
def test_bad_arguments_are_one_line(store: tuple[str, str], args: tuple[str, ...], message: str) -> None:
    uri, experiment = store
    command = _compare if args[0] == "--metrics" else _compare_here  # one case as the command itself
    result = command("--tracking-uri", uri, "--experiment", experiment, *args)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("grail-compare: error: " + message)


def test_missing_store_is_one_line_and_creates_nothing(tmp_path: Path) -> None:
    result = _compare(f"paths.outputs={tmp_path}/none")
    assert result.returncode == 2
    assert result.stderr.strip() == (f"grail-compare: error: no MLflow store at {tmp_path}/none/mlflow.db; "
                                     "run grail first, or pass --tracking-uri")
    assert not (tmp_path / "none").exists()


def test_unreachable_tracking_server_is_one_line() -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    tracker = mlflow_tracker(f"http://127.0.0.1:{port}")
    expected = rf"^tracking.tracking_uri=http://127.0.0.1:{port}: no MLflow server answers there"
    with pytest.raises(ConfigError, match=expected):
        tracker.check()


# --------------------------------------------------------------------------------- a real server


def _wait_healthy(uri: str, proc: subprocess.Popen, log: Path, what: str) -> None:
    """Wait until the server answers its health check; if it never does, fail with its log's tail."""
    from grail.tools.local_cluster import answers_health, wait_until

    try:
        wait_until(lambda: answers_health(uri), SERVER_START_S, what, proc)
    except (RuntimeError, TimeoutError) as error:
        raise RuntimeError(f"{error}: {log.read_text()[-2000:]}") from None


@pytest.fixture(scope="module")
def mlflow_server(tmp_path_factory: pytest.TempPathFactory):
    """``mlflow server`` on loopback with its own SQLite backend and artifact root (the cluster tests'
    server, :func:`grail.tools.local_cluster.mlflow_server`); yields (uri, root)."""
    from grail.tools.local_cluster import mlflow_server as serve

    root = tmp_path_factory.mktemp("mlflow_server")
    with serve(root) as uri:
        yield uri, root


@pytest.mark.slow
@pytest.mark.mlflow_server
def test_run_recorded_by_a_real_tracking_server(mlflow_server: tuple[str, Path], warm_outputs: Path) -> None:
    from mlflow.tracking import MlflowClient

    uri, root = mlflow_server
    outputs = warm_outputs  # the answers from the warm store: the test is about the record, not the LLM
    result = run_grail(f"tracking.tracking_uri={uri}", "task.n=3", "execution.mazes=1",
                       "symbols.candidates.policy=sample", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    client = MlflowClient(uri)
    (run,) = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    assert run.info.status == "FINISHED"
    assert run.data.params["transform.k"] == "3.0" and run.data.params["task.n"] == "3"
    assert run.data.metrics["n_clusters"] == 4 and run.data.metrics["tasks"] == 3
    local = Path(client.download_artifacts(run.info.run_id, "domain.pddl", str(outputs)))
    domain = local.read_text()
    assert domain.lstrip().startswith("(define (domain")
    assert list(root.glob(f"artifacts/*/{run.info.run_id}/artifacts/domain.pddl"))  # stored by the server
    assert f"{uri}/#/experiments/{run.info.experiment_id}/runs/{run.info.run_id}" in result.stdout
    table = _compare("--tracking-uri", uri, "--experiment", "grail", "--metrics", "n_clusters,tasks")
    assert table.returncode == 0 and run.info.run_id[:8] in table.stdout


def _page_text(url: str, profile: Path) -> str:
    """What headless Chromium shows of a page of the MLflow UI (a JavaScript app) once it has rendered."""
    import html
    import re
    import shutil

    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: `make test` installs it (apt-get install chromium)")
    dom = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                          "--disable-background-networking", "--disable-component-update", f"--user-data-dir={profile}",
                          "--virtual-time-budget=20000", "--dump-dom", url], capture_output=True, text=True,
                         timeout=180).stdout
    text = re.sub(r"<[^>]+>", " ", re.sub(r"<(script|style)\b.*?</\1>", " ", dom, flags=re.DOTALL))
    return re.sub(r"\s+", " ", html.unescape(text))


@pytest.mark.slow
@pytest.mark.mlflow_server
@pytest.mark.chromium
def test_grail_ui_opens_the_runs_table_and_previews_domains_problems_and_plans(tmp_path: Path) -> None:
    """``grail-ui`` (``make ui``) serves the store on the chosen port, one worker; the address it prints
    opens the runs table in the model-training view (not MLflow 3's GenAI screens), and a run's
    domain, problems and plans preview as text (through their .txt copies) in a browser."""
    import json

    run_dir = tmp_path / "run"
    (run_dir / "problems").mkdir(parents=True)
    (run_dir / "domain.pddl").write_text("(define (domain grail_maze)\n  (:predicates (at_cell ?c)))\n")
    (run_dir / "problems" / "maze001.pddl").write_text("(define (problem maze001) (:domain grail_maze))\n")
    (run_dir / "problems" / "maze001.plan").write_text("(move_forward cell0101 cell0102)\n; cost = 1 (unit cost)\n")
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    tracker = mlflow_tracker(uri, "tracking.experiment=grail")
    tracker.start({"transform.k": "10.0"}, {"run_dir": str(run_dir)})
    tracker.log_artifacts(run_dir)
    tracker.end()
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    dry = subprocess.run(["make", "-n", "ui", f"PORT={port}"], cwd=REPO, capture_output=True, text=True)
    assert f"-m grail.commands.ui --store {REPO}/outputs/mlflow.db --port {port}" in dry.stdout  # what make ui runs
    log = (tmp_path / "ui.log").open("w")
    proc = subprocess.Popen([sys.executable, "-m", "grail.commands.ui", "--store", str(tmp_path / "mlflow.db"), "--port", str(port)],
                            env={**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_healthy(base, proc, tmp_path / "ui.log", "grail-ui")
        cmdline = Path(f"/proc/{proc.pid}/cmdline").read_bytes().split(b"\0")
        assert b"--workers" in cmdline and cmdline[cmdline.index(b"--workers") + 1] == b"1"
        search = urllib.request.Request(f"{base}/api/2.0/mlflow/runs/search", method="POST",
                                        data=json.dumps({"experiment_ids": [tracker.experiment_id]}).encode(),
                                        headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(search, timeout=30) as answer:
            assert [r["info"]["run_id"] for r in json.load(answer)["runs"]] == [tracker.run_id]
        printed = (tmp_path / "ui.log").read_text()
        page = f"{base}/#/experiments/{tracker.experiment_id}/runs?workflowType=machine_learning"
        assert f"MLflow UI (Ctrl-C stops it): {page}" in printed
        profile = tmp_path / "chromium-profile"
        shown = _page_text(page, profile)
        assert "Run Name" in shown and "defaults [run]" in shown  # the runs table, with the run in it
        assert "Observability" not in shown and "Evaluation runs" not in shown  # not the GenAI side menu
        artifacts = f"{base}/#/experiments/{tracker.experiment_id}/runs/{tracker.run_id}/artifacts"
        for path, text in (("domain.pddl.txt", "(:predicates (at_cell ?c))"),
                           ("problems/maze001.pddl.txt", "(define (problem maze001)"),
                           ("problems/maze001.plan.txt", "(move_forward cell0101 cell0102)")):
            assert text in _page_text(f"{artifacts}/{path}", profile), path
        assert "(:predicates (at_cell ?c))" not in _page_text(f"{artifacts}/domain.pddl", profile)  # why the copies
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        log.close()
