"""Many GRAIL processes at once on one outputs folder: unique run folders, one MLflow store created
whole, and every prompt paid for once (one process asks, the others wait for its answer).

The LLM is reached as a real provider: ``llm=openai_compatible`` against the loopback server of
:mod:`grail.tools.fault_server`, which records every request it receives. The response store is tested on
both backends (``disk``, and ``redis`` on a real redis-server on loopback).
"""

from __future__ import annotations

import collections
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import pytest
import yaml
from conftest import REPO, children_with, mlflow_tracker, on_warm_store
import warm_python

from grail.errors import ConfigError
from grail.tools.fault_server import FaultServer
from grail.tools.faults import drill_env, grail_command, mlflow_runs
from grail.llm.cache import answer_once, open_store
from grail.tools.local_cluster import redis_server
from grail.infra.owner import OWNER_FILE

PROMPTS = [f"Row {i}, Time {i / 20:.2f}: Given: 1) x body axis linear velocity: {0.05 * i:.3f}\n"
           "Give only a short (1-3 word) phrase that describes the action of the robot." for i in range(12)]


@pytest.fixture(scope="module")
def redis_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    with redis_server(tmp_path_factory.mktemp("redis")) as url:
        yield url


@pytest.fixture(params=["disk", "redis"])
def store_args(request: pytest.FixtureRequest, tmp_path: Path) -> dict:
    """``open_store`` keywords of a fresh store of each backend."""
    if request.param == "disk":
        return {"store": "disk", "directory": str(tmp_path / "store")}
    url = request.getfixturevalue("redis_url")
    import redis

    redis.Redis.from_url(url).flushdb()
    return {"store": "redis", "directory": "", "redis_url": url}


def _python(code: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", code, *args], cwd=REPO, env=drill_env(), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


CLIENT_SCRIPT = """
import json, os, sys, time
from pathlib import Path
sys.path.insert(0, "tests")
from conftest import server_client
url, store, cache_dir, redis_url, go, prompts, late_s = sys.argv[1:8]
client = server_client(url, cache_dir, f"llm.store={store}", "llm.concurrency=2",
                       *([f"llm.redis_url={redis_url}"] if redis_url else []))
Path(f"{go}.{os.getpid()}").touch()  # ready
while not Path(go).exists():  # all processes ask at the same moment
    time.sleep(0.01)
time.sleep(float(late_s))  # (or this much later)
replies = client.complete_many([[{"role": "user", "content": p}] for p in json.loads(prompts)])
print(json.dumps({"texts": [r.text for r in replies], "calls": client.stats()["calls"]}))
"""


def _ask_at_once(store_args: dict, tmp_path: Path, server: FaultServer, late_s: tuple[float, ...]) -> list[dict]:
    """Processes (one per entry of ``late_s``, each starting that long after the others are ready)
    asking the 12 PROMPTS with two requests in flight each: what each printed."""
    go = tmp_path / "go"
    procs = [warm_python.popen([sys.executable, "-c", CLIENT_SCRIPT, server.url, store_args["store"],
                                store_args["directory"] or str(tmp_path), store_args.get("redis_url", ""), str(go),
                                json.dumps(PROMPTS), str(late)], cwd=REPO, env=drill_env(), code=True)
             for late in late_s]
    deadline = time.monotonic() + 120
    while len(list(tmp_path.glob("go.*"))) < len(procs):  # every process waits at the start line
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.1)
    go.touch()
    outputs = [proc.communicate(timeout=120) for proc in procs]
    for proc, (_, err) in zip(procs, outputs):
        assert proc.returncode == 0, err[-2000:]
    return [json.loads(out) for out, _ in outputs]


def test_processes_asking_the_same_prompts_at_once_pay_for_each_once(store_args: dict, tmp_path: Path) -> None:
    with FaultServer() as server:
        printed = _ask_at_once(store_args, tmp_path, server, (0, 0, 0, 0))
        digests = collections.Counter(r.digest for r in server.requests if r.endpoint == "chat")
    assert all(p["texts"] == printed[0]["texts"] for p in printed)  # every process got the same 12 answers
    assert len(digests) == len(PROMPTS) and set(digests.values()) == {1}  # 12 requests for 4 x 12 asks
    assert sum(p["calls"] for p in printed) == len(PROMPTS)


def test_a_process_asking_the_same_prompts_a_moment_later_asks_those_nobody_has_taken(store_args: dict,
                                                                                   tmp_path: Path) -> None:
    """A process leases only what it is asking now (two prompts at a time here), not its whole batch:
    one that starts 0.5 s later on the same 12 prompts (each answer takes 0.6 s: alone, the first would
    need 3.6 s) takes the ones not yet asked, instead of waiting for the first process to ask all 12 (it
    used to claim them all at once)."""
    with FaultServer(latency_s=0.6) as server:
        first, later = _ask_at_once(store_args, tmp_path, server, (0, 0.5))
        digests = collections.Counter(r.digest for r in server.requests if r.endpoint == "chat")
    assert first["texts"] == later["texts"]
    assert len(digests) == len(PROMPTS) and set(digests.values()) == {1}  # still each paid for once
    assert first["calls"] + later["calls"] == len(PROMPTS)
    assert later["calls"] >= 3, (first["calls"], later["calls"])  # by then the first has had no answer yet


HOLD_SCRIPT = """
import sys, time
from grail.llm.cache import open_store
store = open_store(sys.argv[1], sys.argv[2], sys.argv[3] or None, lease_s=float(sys.argv[4]))
print("leased" if store.claim("k").leased else "not leased", flush=True)
time.sleep(600)
"""


def _holder(store_args: dict, lease_s: float) -> subprocess.Popen:
    proc = _python(HOLD_SCRIPT, store_args["store"], store_args["directory"], store_args.get("redis_url", ""),
                   str(lease_s))
    assert proc.stdout.readline().strip() == "leased"
    return proc


def test_the_lease_of_a_killed_process_is_taken_over_at_once(store_args: dict) -> None:
    holder = _holder(store_args, lease_s=600)
    store = open_store(**store_args)
    assert not store.claim("k").leased  # the holder is asking: wait for it
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait()
    assert store.claim("k").leased  # its pid is gone: no need to wait 600 s for the expiry
    store.close()


def test_a_lease_no_longer_renewed_expires(store_args: dict) -> None:
    holder = _holder(store_args, lease_s=1.0)
    os.kill(holder.pid, signal.SIGSTOP)  # alive but frozen, like a machine cut off: it renews nothing
    try:
        store = open_store(**store_args)
        assert not store.claim("k").leased
        time.sleep(1.5)
        assert store.claim("k").leased
        store.close()
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait()


def test_a_lease_is_renewed_while_its_holder_works(store_args: dict) -> None:
    holder = _holder(store_args, lease_s=1.0)
    try:
        time.sleep(2.5)  # over twice the lease: only renewal keeps it
        store = open_store(**store_args)
        assert not store.claim("k").leased
        store.close()
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait()


def test_a_failed_request_is_not_stored_and_frees_its_lease(store_args: dict) -> None:
    import asyncio

    store = open_store(**store_args)

    async def fails() -> dict:
        raise TimeoutError("no answer")

    with pytest.raises(TimeoutError):
        asyncio.run(answer_once(store, "k", fails))
    assert store.get("k") is None and len(store) == 0
    assert store.claim("k").leased  # the next process asks itself
    store.close()


def test_a_redis_server_that_evicts_keys_is_refused(redis_url: str) -> None:
    import redis

    server = redis.Redis.from_url(redis_url)
    server.config_set("maxmemory-policy", "allkeys-lru")
    try:
        with pytest.raises(ConfigError, match="maxmemory-policy allkeys-lru"):
            open_store("redis", "", redis_url)
    finally:
        server.config_set("maxmemory-policy", "noeviction")


def test_a_run_folder_owned_by_a_live_run_is_refused(tmp_path: Path) -> None:
    folder = tmp_path / "outputs" / "runs" / "mine"
    folder.mkdir(parents=True)
    other = subprocess.Popen(["sleep", "60"])  # the other run, still going
    from grail.infra.owner import this_process

    (folder / OWNER_FILE).write_text(json.dumps({**this_process(), "pid": other.pid, "started": None}))
    try:
        env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
        run = warm_python.run([sys.executable, "-m", "grail", f"paths.outputs={tmp_path / 'outputs'}",
                              f"hydra.run.dir={folder}", "experiment=symbols_only"], cwd=REPO, env=env,
                             timeout=300)
    finally:
        other.kill()
        other.wait()
    assert run.returncode == 2 and "Traceback" not in run.stderr
    (line,) = [x for x in run.stderr.splitlines() if x.strip()]
    assert line.startswith("grail: error: run folder") and f"pid {other.pid}" in line
    assert sorted(p.name for p in folder.iterdir()) == [OWNER_FILE]  # nothing of ours written there


def _given(run_dir: Path) -> tuple[str, str]:
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    return str(float(config["transform"]["k"])), str(float(config["symbols"]["grounding"]["cell_size_m"]))


@pytest.mark.slow
def test_eight_grail_processes_at_once_on_one_fresh_outputs_folder(tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    settings = [(k, cell) for k in (3.0, 10.0, 30.0, 100.0) for cell in (1.0, 0.5)]  # pairs ask the same prompts
    with FaultServer() as server:
        procs = [warm_python.popen(grail_command(server.url, outputs, f"transform.k={k}",
                                                 f"symbols.grounding.cell_size_m={cell}"), cwd=REPO, env=drill_env())
                 for k, cell in settings]
        outs = [proc.communicate(timeout=1200) for proc in procs]
        digests = collections.Counter(r.digest for r in server.requests if r.endpoint == "chat")
    for proc, (out, err) in zip(procs, outs):
        assert proc.returncode == 0, err[-3000:]
    folders = [Path(next(line for line in out.splitlines() if "run folder:" in line).split("run folder:")[1].split()[0])
               for out, _ in outs]
    assert len(set(folders)) == 8 and all(f.parent.parent == outputs / "runs" for f in folders)
    assert [_given(f) for f in folders] == [(str(k), str(c)) for k, c in settings]  # each folder is its own run's

    runs = mlflow_runs(outputs)
    assert len(runs) == 8 and all(r.info.status == "FINISHED" for r in runs)
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    for run in runs:
        artifacts = Path(client.download_artifacts(run.info.run_id, "", str(tmp_path / run.info.run_id)))
        params = (run.data.params["transform.k"], run.data.params["symbols.grounding.cell_size_m"])
        assert _given(artifacts) == params  # the logged config.yaml is this run's own
        assert run.data.tags["run_dir"] in map(str, folders)
        assert (artifacts / "symbols.json").read_text() == (Path(run.data.tags["run_dir"]) / "symbols.json").read_text()
    assert set(digests.values()) == {1}  # each distinct prompt requested exactly once
    assert sum(r.data.metrics["llm_calls"] for r in runs) == sum(digests.values())
    shared = sum(r.data.metrics["llm_cache_hits"] + r.data.metrics["llm_answered_elsewhere"] for r in runs)
    assert shared > 0  # the runs did share prompts: from the store, or from another run while it asked


KILL_SCRIPT = """
import sys
sys.path.insert(0, "tests")
from conftest import mlflow_tracker
tracker = mlflow_tracker(sys.argv[1])
tracker.start({"a": "1"})
tracker.end()
print("created", flush=True)
"""


@pytest.mark.slow
@pytest.mark.parametrize("delay_s", [0.0, 0.3, 1.0])
def test_kill_9_while_the_mlflow_store_is_first_created_leaves_it_usable(delay_s: float, tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    outputs.mkdir()
    uri = f"sqlite:///{outputs}/mlflow.db"
    proc = _python(KILL_SCRIPT, uri)
    deadline = time.monotonic() + 120
    while not list(outputs.glob("mlflow.db*")):  # the first file of the store appears
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()[-2000:]
        time.sleep(0.005)
    time.sleep(delay_s)
    os.kill(proc.pid, signal.SIGKILL)
    out, _ = proc.communicate()
    if delay_s == 0.0:
        assert "created" not in out  # killed while the store was being made, not after
    for _ in range(2):  # later runs open (or create) the store and record runs
        tracker = mlflow_tracker(uri)
        tracker.start({"a": "2"})
        tracker.end()
    assert sorted(p.name for p in outputs.glob("mlflow.db*")) == ["mlflow.db"]
    statuses = [r.info.status for r in mlflow_runs(outputs)]
    assert statuses.count("FINISHED") >= 2


@pytest.mark.slow
def test_kill_9_while_the_empty_store_template_is_built_leaves_it_usable(tmp_path: Path,
                                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    cache = tmp_path / "cache"
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache))  # no template yet: the first store builds it
    outputs = tmp_path / "outputs"
    outputs.mkdir()
    uri = f"sqlite:///{outputs}/mlflow.db"
    proc = _python(KILL_SCRIPT, uri)
    deadline = time.monotonic() + 120
    while not list((cache / "grail").glob("mlflow-*-empty.db.partial-*")):  # MLflow is building it
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()[-2000:]
        time.sleep(0.005)
    for pid in (*children_with(proc.pid, b"grail.tracking.worker"), proc.pid):  # the builder is the MLflow child
        os.kill(pid, signal.SIGKILL)
    out, _ = proc.communicate()
    assert "created" not in out and not (outputs / "mlflow.db").exists()
    assert not (cache / "grail" / f"mlflow-{_mlflow_version()}-empty.db").exists()  # killed half-way
    tracker = mlflow_tracker(uri)  # the next run builds the template whole, and the store from it
    tracker.start({"a": "2"})
    tracker.end()
    assert [p.name for p in (cache / "grail").glob("mlflow-*-empty.db*")] == [f"mlflow-{_mlflow_version()}-empty.db"]
    assert [r.info.status for r in mlflow_runs(outputs)] == ["FINISHED"]


def _mlflow_version() -> str:
    from importlib.metadata import version

    return version("mlflow")


@pytest.mark.slow
def test_the_grail_command_runs_after_a_kill_during_store_creation(tmp_path: Path, warm_store: Path) -> None:
    outputs = on_warm_store(warm_store, tmp_path / "outputs")  # the answers from it: the test is about MLflow's store
    proc = _python(KILL_SCRIPT, f"sqlite:///{outputs}/mlflow.db")
    while not list(outputs.glob("mlflow.db*")):
        assert proc.poll() is None
        time.sleep(0.005)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    run = warm_python.run([sys.executable, "-m", "grail", f"paths.outputs={outputs}", "progress=false",
                          "experiment=symbols_only", "symbols.candidates.policy=sample"],
                         cwd=REPO, env=env, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    runs = mlflow_runs(outputs)
    assert [r.info.status for r in runs if "run_dir" in r.data.tags] == ["FINISHED"]  # the grail run
    # the killed process had sent start and end: its MLflow child may have recorded that run, never left RUNNING
    assert all(r.info.status in ("FINISHED", "KILLED") for r in runs) and len(runs) <= 2


def test_a_process_that_has_exited_but_is_not_yet_reaped_is_not_alive() -> None:
    from grail.infra.owner import pid_alive

    child = subprocess.Popen(["true"])  # exits at once; left unreaped, it stays a zombie
    deadline = time.monotonic() + 30
    while Path(f"/proc/{child.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
        assert time.monotonic() < deadline
        time.sleep(0.01)
    try:
        assert not pid_alive(child.pid)  # a run whose process was killed is closed even before it is reaped
        assert pid_alive(os.getpid())
    finally:
        child.wait()
