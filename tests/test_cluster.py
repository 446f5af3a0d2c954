"""Beyond one machine, for real on loopback: a Ray cluster (head + one worker node) runs the sweep
through hydra-ray-launcher (``hydra/launcher=ray_cluster``), every job logs to one ``mlflow server``
(``tracking=mlflow_server``), and the response store is one redis-server (``llm.store=redis``).

The LLM is a real provider as far as GRAIL knows: ``llm=openai_compatible`` against the loopback
server of :mod:`grail.tools.fault_server`, which counts every request. Its API key reaches the jobs the way it
must on a real cluster: in the environment of ``ray start`` on every node, never in the config.
"""

from __future__ import annotations

import collections
import json
import subprocess
from pathlib import Path
from typing import Iterator

import pytest
import warm_python
import yaml
from conftest import REPO

from grail.commands.callbacks import JOB_RETURN_FILE
from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultServer
from grail.tools.faults import drill_env, grail_command
from grail.tools.local_cluster import RayCluster, free_port, mlflow_server, redis_server, wait_until
from grail.tracking.tracker import PARENT_TAG, ROLE_TAG, SWEEP_TAG

@pytest.fixture(scope="module")
def services(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict]:
    """The LLM server, Redis, an MLflow server and a two-node Ray cluster, for this module's tests."""
    base = tmp_path_factory.mktemp("services")
    with FaultServer() as llm, redis_server(base / "redis") as redis_url, mlflow_server(base / "mlflow") as mlflow_uri:
        cluster = RayCluster({API_KEY_ENV: DRILL_KEY}, workers=1, cpus=1)
        try:
            yield {"llm": llm, "redis_url": redis_url, "mlflow_uri": mlflow_uri, "ray": cluster}
        finally:
            cluster.stop(grace_s=2)  # thrown away: its nodes need not shut down in order


def _sweep_command(services: dict, outputs: Path, *extra: str, store: str | None = None) -> list[str]:
    """``grail -m`` over the Ray cluster, one MLflow server and the Redis store, as a user types it."""
    return grail_command(services["llm"].url, outputs, "hydra/launcher=ray_cluster",
                         f"hydra.launcher.ray.init.address={services['ray'].address}",
                         "tracking=mlflow_server", f"tracking.tracking_uri={services['mlflow_uri']}",
                         "llm.store=redis", f"llm.redis_url={store or services['redis_url']}", *extra, multirun=True)


def _sweep(services: dict, outputs: Path, *extra: str, store: str | None = None) -> subprocess.CompletedProcess:
    return warm_python.run(_sweep_command(services, outputs, *extra, store=store), cwd=REPO,
                           env={**drill_env(), **services["ray"].env}, timeout=1800)


def _sweep_runs(mlflow_uri: str, sweep: Path) -> tuple:
    """(the parent run, its job runs by job number) of one sweep on the MLflow server."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(mlflow_uri)
    experiment = client.get_experiment_by_name("grail")
    runs = client.search_runs([experiment.experiment_id], filter_string=f"tags.`{SWEEP_TAG}` = '{sweep}'")
    (parent,) = [r for r in runs if r.data.tags.get(ROLE_TAG) == "sweep"]
    jobs = sorted((r for r in runs if r is not parent), key=lambda r: int(r.data.tags["grail.sweep_job"]))
    return client, parent, jobs


def test_redis_unreachable_at_start_is_one_line_and_exit_2(tmp_path: Path) -> None:
    port = free_port()  # free a moment ago: nothing listens there
    outputs = tmp_path / "outputs"
    cmd = grail_command("http://127.0.0.1:9/v1", outputs, "llm.store=redis", f"llm.redis_url=redis://127.0.0.1:{port}/0")
    run = subprocess.run(cmd, cwd=REPO, env=drill_env(), capture_output=True, text=True, timeout=300)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    (line,) = [x for x in run.stderr.splitlines() if x.strip()]
    assert line.startswith(f"grail: error: llm.redis_url=redis://127.0.0.1:{port}/0: no Redis server answers there")
    assert not outputs.exists()  # nothing written


def _lease_holders(redis_url: str) -> collections.Counter:
    """How many prompts each process (by pid) holds a lease on in the store: the prompts it is asking now."""
    import redis

    client = redis.Redis.from_url(redis_url)
    records = [client.get(key) for key in client.scan_iter(match="grail:lease:*")]
    return collections.Counter(json.loads(r)["pid"] for r in records if r)


def _open_jobs(mlflow_uri: str, pids: set[int]) -> set[int]:
    """The sweep job numbers of these processes' open MLflow runs (its MLflow child opens a run beside
    the first stages: a kill before that leaves no attempt to close)."""
    from mlflow.tracking import MlflowClient

    from grail.tracking.record import PID_TAG

    client = MlflowClient(mlflow_uri)
    experiment = client.get_experiment_by_name("grail")
    running = client.search_runs([experiment.experiment_id], "attributes.status = 'RUNNING'") if experiment else []
    return {int(run.data.tags["grail.sweep_job"]) for run in running if run.data.tags.get(PID_TAG) in set(map(str, pids))}


# Jobs 0 and 1 start on the two nodes. After the first finishes, the provider stalls: the worker node's job
# then waits for answers, be it its first (still labelling) or the next it takes (its first had labelled);
# a job is left for it either way, as the head's next job waits too.
JOBS = 4
SEEDS = (f"seed={','.join(map(str, range(JOBS)))}",)  # each job asks prompts of its own


@pytest.mark.slow
def test_a_ray_sweep_records_every_job_and_a_worker_node_killed_mid_sweep_loses_nothing_paid(services: dict,
                                                                                           tmp_path: Path) -> None:
    """Four jobs on the two nodes, two at a time, each logging to the MLflow server and sharing the Redis
    store. Once a job has finished, the provider stalls; the worker node dies (SIGKILL of its raylet and
    its jobs) while its job waits for answers: Ray runs that job again on the head (``max_retries: 2``),
    every job ends recorded in full, and the only prompts paid twice are the ones the dead job was asking
    at that moment. A rerun on the cluster pays nothing. (That processes asking the same prompts at once
    pay for each once, on Redis too, is tests/test_concurrency.py's.)"""
    cluster = services["ray"]
    store = services["redis_url"].rsplit("/", 1)[0] + "/1"  # a store of its own, empty
    outputs = tmp_path / "outputs"
    log = tmp_path / "sweep.stderr"
    with FaultServer() as llm, open(log, "w") as stderr:
        command = _sweep_command({**services, "llm": llm}, outputs, *SEEDS, "llm.timeout_s=600", store=store)
        sweep = subprocess.Popen(command, cwd=REPO, env={**drill_env(), **cluster.env}, stdout=subprocess.DEVNULL,
                                 stderr=stderr)
        try:
            def ended() -> None:
                if sweep.poll() is not None:
                    raise AssertionError(f"the sweep ended before the kill:\n{log.read_text()[-3000:]}")

            def a_job_finished() -> bool:
                ended()
                return bool(list(outputs.glob(f"multirun/*/*/*/{JOB_RETURN_FILE}")))

            def worker_job_waiting() -> bool:  # its MLflow run open, its leases in the store
                ended()
                workers = set(cluster.worker_tasks())
                return bool(_open_jobs(services["mlflow_uri"], workers)) and bool(workers & set(_lease_holders(store)))

            wait_until(a_job_finished, 1500, "a finished job")
            llm.hold()  # the worker node's job, whichever it runs now, waits for answers from here on
            wait_until(worker_job_waiting, 600, "the worker node's job waiting for the LLM, its MLflow run open")
            cluster.freeze_worker()  # what it holds now is what it was asking when it died
            killed = cluster.worker_tasks()
            in_flight = sum(n for pid, n in _lease_holders(store).items() if pid in killed)
            finished_before = sorted(p.parent.name for p in outputs.glob(f"multirun/*/*/*/{JOB_RETURN_FILE}"))
            cluster.kill_worker()
            llm.release()
            sweep.wait(timeout=1800)
        finally:
            llm.release()
            if sweep.poll() is None:
                sweep.kill()
        first_requests = collections.Counter(r.digest for r in llm.requests if r.endpoint == "chat")
        stderr_text = log.read_text()
        assert in_flight >= 1 and finished_before  # the kill hit a job mid-way, after a job had finished
        assert sweep.returncode == 0 and "Traceback" not in stderr_text, stderr_text[-3000:]
        (folder,) = (outputs / "multirun").glob("*/*")
        client, parent, runs = _sweep_runs(services["mlflow_uri"], folder)
        attempts = collections.defaultdict(list)  # job number -> its MLflow runs, oldest first
        for run in sorted(runs, key=lambda r: r.info.start_time):
            attempts[int(run.data.tags["grail.sweep_job"])].append(run)
        (killed_job,) = [n for n, tries in attempts.items() if len(tries) > 1]
        assert [r.info.status for r in attempts[killed_job]] == ["KILLED", "FINISHED"]  # the dead attempt closed
        assert str(killed_job) not in finished_before
        assert sorted(attempts) == list(range(JOBS))
        assert parent.info.status == "FINISHED"  # a job Ray ran again counts once, by its last attempt
        assert parent.data.metrics["jobs"] == JOBS and parent.data.metrics["jobs_finished"] == JOBS
        assert parent.data.params["launcher"] == "ray_cluster"
        jobs = [attempts[number][-1] for number in range(JOBS)]  # the killed job's from its second attempt
        for number, job in enumerate(jobs):  # each job recorded in full, with its own config and result
            job_folder = folder / str(number)
            assert job.info.status == "FINISHED" and job.data.tags[PARENT_TAG] == parent.info.run_id
            assert job.data.tags["run_dir"] == str(job_folder) and job.data.params["seed"] == str(number)
            assert yaml.safe_load((job_folder / "config.yaml").read_text())["seed"] == number
            returned = json.loads((job_folder / JOB_RETURN_FILE).read_text())
            assert returned["status"] == "COMPLETED" and returned["return_value"] == pytest.approx(job.data.metrics["ari"])
            logged = {a.path for a in client.list_artifacts(job.info.run_id)}
            assert {"config.yaml", "symbols.json", "report.html"} <= logged  # artifacts served by the MLflow server
        # 1 CPU per node and per job: two runs at once (the killed attempt among them) means both nodes ran jobs
        spans = [(r.info.start_time, r.info.end_time) for r in runs]
        assert any(a[0] < b[1] and b[0] < a[1] for i, a in enumerate(spans) for b in spans[i + 1:])

        # the store: every answer the server delivered is in it, and only the dead job's open requests were paid twice
        import redis

        stored = sum(1 for _ in redis.Redis.from_url(store).scan_iter(match="grail:answer:*"))
        assert stored == len(llm.answered("chat"))
        assert sum(n - 1 for n in first_requests.values()) <= in_flight
        # the killed job run again as a sweep of its own, on the head (the worker node is gone): every answer
        # its dead attempt and its second attempt were paid for is in the store
        rerun = _sweep({**services, "llm": llm}, tmp_path / "rerun", f"seed={killed_job}", store=store)
        assert rerun.returncode == 0, rerun.stderr[-3000:]
        assert sum(1 for r in llm.requests if r.endpoint == "chat") == sum(first_requests.values())  # it paid nothing
        (folder2,) = (tmp_path / "rerun" / "multirun").glob("*/*")
        _, parent2, runs2 = _sweep_runs(services["mlflow_uri"], folder2)
        assert parent2.info.status == "FINISHED" and len(runs2) == 1
        assert runs2[0].data.metrics["llm_calls"] == 0  # the rerun did not ask the provider


def test_a_job_ray_gave_up_on_is_one_line_and_a_jobs_own_error_is_not_mistaken_for_it() -> None:
    """What ``grail -m`` prints when a node died more often than ``max_retries`` (the sweep above
    shows the retried case): Ray's own exception class, turned into the command's one line."""
    from ray.exceptions import NodeDiedError, RayTaskError

    from grail.commands.cli import lost_on_ray

    line = lost_on_ray(NodeDiedError("node 7f3a died\nmore lines"))
    assert line is not None and line.startswith("a sweep job was lost on the Ray cluster after "
                                                "hydra.launcher.ray.remote.max_retries retries (NodeDiedError: node 7f3a died)")
    assert "rerun the same sweep" in line and "\n" not in line
    assert lost_on_ray(RayTaskError("grail_job", "Traceback ...", ValueError("bad"))) is None
    assert lost_on_ray(ValueError("no")) is None
