"""Faults: a real OpenAI-compatible HTTP server on loopback that misbehaves on request.

The fast tests drive the LLM client against the server (litellm → HTTP → offline responder);
the slow ones run the ``grail`` command with ``llm=openai_compatible`` as a user would, through
the drills of :mod:`grail.tools.faults` (the same drills ``make faults`` prints).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import warm_python
from conftest import REPO, check_sweep_record, run_grail, server_client

from grail.errors import ConfigError, LLMError
from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FAULTS, FaultPlan, FaultServer
from grail.tools.faults import (bad_stored_replies, drill_fault, drill_kill, drill_missing_key, drill_parallel,
                                 drill_unreachable_tracking, mlflow_runs, stored_replies)
from grail.llm.client import LLMClient
from grail.offline.responder import OfflineResponder
from grail.tools.compose import offline_settings
from grail.tracking.tracker import check_writable

PROMPT = ("Row 7, Time 0.30: Given: 1) x body axis linear velocity: 0.151\n2) z body axis angular velocity: 0.002\n"
          "Orient with a standard right-handed body-fixed coordinate system with an up-pointing z-axis. "
          "Give only a short (1-3 word) phrase that describes the action of the robot.")
# What the one line must say about each fault, as litellm reports it.
CAUSE = {"429": "429", "500": "500", "503": "503", "reset": "Connection error", "slow": "Timeout",
         "malformed": "HTTP 500", "empty": "no text", "cut": "Connection error"}


@pytest.fixture
def key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(API_KEY_ENV, DRILL_KEY)


def _client(server: FaultServer, cache_dir: Path, timeout_s: float = 2.0) -> LLMClient:
    """timeout_s: below the server's slow_s=3.0, so a "slow" fault is a timeout."""
    return server_client(server.url, cache_dir, f"llm.timeout_s={timeout_s}", "llm.max_retries=2", "llm.backoff_s=0.05",
                         "llm.embedding_model=openai/hash-embed")


@pytest.mark.parametrize("fault", FAULTS)
def test_a_fault_once_is_retried_and_only_real_replies_are_stored(fault: str, tmp_path: Path, key: None) -> None:
    expected = OfflineResponder().respond([{"role": "user", "content": PROMPT}], offline_settings(), 0)
    with FaultServer(FaultPlan(first_attempts=(fault,)), slow_s=3.0) as server:
        client = _client(server, tmp_path)
        if fault == "empty":  # an empty reply is not retried by the client: it fails at once, in one line
            with pytest.raises(LLMError) as failed:
                client.complete_many([[{"role": "user", "content": PROMPT}]])
            assert "openai/local-model" in str(failed.value) and "no text" in str(failed.value)
            assert server.count() == 1
        else:
            (reply,) = client.complete_many([[{"role": "user", "content": PROMPT}]])
            assert reply.text == expected  # the offline responder's answer, over HTTP
            assert server.count() == 2 and client.stats()["retries"] == 1
        assert bad_stored_replies(tmp_path, server) == []
        assert len(stored_replies(tmp_path)) == (0 if fault == "empty" else 1)


@pytest.mark.parametrize("fault", FAULTS)
def test_a_fault_for_good_fails_in_one_line_naming_provider_and_cause(fault: str, tmp_path: Path, key: None) -> None:
    with FaultServer(FaultPlan(always=fault), slow_s=3.0) as server:
        client = _client(server, tmp_path)
        with pytest.raises(LLMError) as failed:
            client.complete_many([[{"role": "user", "content": PROMPT}]])
        message = str(failed.value)
        assert "\n" not in message and "openai/local-model" in message and CAUSE[fault] in message
        assert server.count() == (1 if fault == "empty" else 3)  # max_retries=2: three attempts
        assert stored_replies(tmp_path) == []


def test_embeddings_endpoint_recovers_from_a_503(tmp_path: Path, key: None) -> None:
    texts = ["move forward", "turn left", "move forward"]
    with FaultServer(FaultPlan(embedding_first_attempts=("503",))) as server:
        vectors = _client(server, tmp_path, timeout_s=30.0).embed(texts)  # no slow fault: a loaded machine is no timeout
        assert server.count("embeddings") == 2
    assert vectors.shape == (3, 256)
    assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0)
    assert np.allclose(vectors[0], vectors[2]) and not np.allclose(vectors[0], vectors[1])


def test_wrong_key_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(API_KEY_ENV, "not-the-key")
    with FaultServer() as server:
        with pytest.raises(LLMError, match="401"):
            _client(server, tmp_path).complete([{"role": "user", "content": PROMPT}])
        assert server.count() == 0  # refused before any prompt is looked at


# --------------------------------------------------------------------------------- bad input


@pytest.fixture
def tiny_mount(tmp_path: Path):
    """A mount point on which tests can mount a read-only or a 1 MB tmpfs (needs root)."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    point = tmp_path / "mnt"
    point.mkdir()
    yield point
    subprocess.run(["umount", str(point)], check=False)


def test_read_only_outputs_folder_is_one_line(tiny_mount: Path) -> None:
    subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=4m", "tmpfs", str(tiny_mount)], check=True)
    with pytest.raises(ConfigError, match=r"paths.outputs: cannot write in .*mnt \(Read-only file system\)"):
        check_writable(tiny_mount / "outputs", "paths.outputs")


def test_full_disk_is_one_line(tiny_mount: Path) -> None:
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(tiny_mount)], check=True)
    with pytest.raises(ConfigError, match=r"paths.outputs: only 1.0 MB free in .*; a run needs at least 64 MB"):
        check_writable(tiny_mount, "paths.outputs")
    check_writable(tiny_mount, "paths.outputs", min_free_mb=0.5)  # enough room: no error


# --------------------------------------------------------------------------------- whole app


@pytest.mark.slow
def test_app_completes_through_a_fault_and_stores_only_delivered_replies(tmp_path: Path) -> None:
    outcome = drill_fault("reset", persistent=False, workdir=tmp_path)
    run = outcome.facts["run"]
    assert run.returncode == 0, run.stderr[-2000:]
    assert "GRAIL run finished" in run.stdout and outcome.facts["retried"] >= 1
    assert outcome.facts["bad_stored"] == []


@pytest.mark.slow
def test_app_fault_for_good_stops_with_one_line(tmp_path: Path) -> None:
    outcome = drill_fault("503", persistent=True, workdir=tmp_path)
    run = outcome.facts["run"]
    errors = [line for line in run.stderr.splitlines() if line.startswith("grail: error:")]
    assert run.returncode == 2 and len(errors) == 1 and "Traceback" not in run.stderr
    assert "openai/local-model" in errors[0] and "503" in errors[0]
    assert stored_replies(tmp_path / "503_always" / "llm_cache") == []


@pytest.mark.slow
def test_kill9_during_labelling_then_rerun_asks_nothing_already_answered(tmp_path: Path) -> None:
    outcome = drill_kill(tmp_path)
    facts = outcome.facts
    assert facts["killed_returncode"] == -signal.SIGKILL and facts["answered_before_kill"] >= 10
    assert facts["rerun"].returncode == 0, facts["rerun"].stderr[-2000:]
    assert facts["asked_again"] == 0
    assert facts["mlflow_statuses"] == ["FINISHED", "KILLED"]  # the killed run is closed by the rerun
    assert facts["rerun_requests"] == 40 - facts["answered_before_kill"]  # 4 clusters x 10 samples in all
    assert facts["bad_stored"] == []


@pytest.mark.slow
def test_a_joblib_sweep_of_four_runs_two_at_a_time_shares_one_store_and_one_mlflow_db_and_compares(
        tmp_path: Path) -> None:
    """The joblib launcher's sweep (tests/test_sweeps.py has the basic launcher's): four jobs, two at a time
    in loky worker processes, one parent run with a child per job, and the table grail-compare makes of it."""
    outcome = drill_parallel(tmp_path)
    facts = outcome.facts
    assert facts["run"].returncode == 0, facts["run"].stderr[-2000:]
    assert facts["jobs_recorded"] == 4 and facts["jobs_finished"] == 4 and facts["parents"] == 1
    assert not facts["locked"]
    assert facts["bad_stored"] == []

    outputs = tmp_path / "parallel4"
    sweep, parent, children = check_sweep_record(outputs, 4)
    assert not list(sweep.rglob("*.png"))  # a drill leaves the figures out (figures=false)
    grid = [(c.data.params["seed"], c.data.params["transform.k"]) for c in children]
    assert grid == [("0", "3.0"), ("0", "30.0"), ("1", "3.0"), ("1", "30.0")]
    assert parent.data.params["launcher"] == "joblib"
    assert parent.data.params["swept"] == "seed,transform.k"
    assert children[3].info.run_name == "job 3: seed=1 transform.k=30"
    assert parent.data.metrics["ari_max"] == max(c.data.metrics["ari"] for c in children)
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    compare = [sys.executable, "-m", "grail.commands.compare", f"paths.outputs={outputs}", "--sweep", "latest"]
    table = warm_python.run([*compare, "--metrics", "n_clusters,ari", "--csv", str(outputs / "sweep.csv")],
                            cwd=REPO, env=env, timeout=120)
    assert table.returncode == 0, table.stderr
    header, *rows = table.stdout.splitlines()[:5]
    assert header.split()[3:] == ["clustering.seed", "seed", "simulator.seed", "task.seed", "transform.k", "n_clusters",
                                  "ari"]  # (seed sets the clustering's, the simulator's and the task's seeds)
    assert len(rows) == 4 and (outputs / "sweep.csv").read_text().count("\n") == 5
    same = warm_python.run(compare, cwd=REPO, env=env, timeout=120)
    assert same.stdout.strip() in facts["run"].stdout  # the sweep ended with that very table
    assert f"sweep summary ({sweep}; grail-compare --sweep latest):" in facts["run"].stdout


@pytest.mark.slow
def test_unreachable_tracking_uri_is_one_line_and_no_llm_request(tmp_path: Path) -> None:
    outcome = drill_unreachable_tracking(tmp_path)
    run = outcome.facts["run"]
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.error_line.startswith("grail: error: tracking.tracking_uri=http://127.0.0.1:")
    assert "no MLflow server answers there" in run.error_line and outcome.requests == 0


@pytest.mark.slow
def test_missing_api_key_is_one_line_before_any_work(tmp_path: Path) -> None:
    outcome = drill_missing_key(tmp_path)
    run = outcome.facts["run"]
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.error_line.startswith("grail: error:") and API_KEY_ENV in run.error_line


@pytest.mark.slow
def test_write_error_mid_run_leaves_a_failed_run_not_a_finished_one(tmp_path: Path) -> None:
    outputs, run_dir = tmp_path / "outputs", tmp_path / "run"
    (run_dir / "trajectory.parquet").mkdir(parents=True)  # the stage's first write fails: Is a directory
    result = run_grail(f"hydra.run.dir={run_dir}", "experiment=symbols_only", outputs=outputs)
    assert result.returncode != 0
    assert [r.info.status for r in mlflow_runs(outputs)] == ["FAILED"]
    assert not (run_dir / "symbols.json").exists()


@pytest.mark.slow
def test_write_error_mid_run_is_one_line(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    (run_dir / "trajectory.parquet").mkdir(parents=True)
    result = run_grail(f"hydra.run.dir={run_dir}", "experiment=symbols_only", outputs=tmp_path / "outputs")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    (line,) = result.stderr.strip().splitlines()[-1:]
    assert line.startswith("grail: error:") and "trajectory.parquet" in line


@pytest.mark.slow
def test_read_only_outputs_stop_the_command_in_one_line(tiny_mount: Path) -> None:
    subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=4m", "tmpfs", str(tiny_mount)], check=True)
    result = run_grail("experiment=symbols_only", outputs=tiny_mount / "outputs", timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("grail: error: paths.outputs: cannot write in")
