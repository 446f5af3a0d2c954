"""``llm.store=redis`` when the Redis server fails a user: killed mid-run, or keeping answers in memory only.

A real redis-server on loopback (:func:`grail.tools.local_cluster.redis_server`, with an append-only
file) and the loopback OpenAI-compatible server of :mod:`grail.tools.fault_server` as the provider.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest

from grail.tools.fault_server import FaultServer
from grail.tools.faults import DrillRun, drill_env, grail_command, start_grail
from grail.tools.local_cluster import redis_server
from conftest import REPO

pytestmark = pytest.mark.slow
SMALL = ("experiment=symbols_only", "llm.concurrency=2")  # 60 prompts, two in flight: the kill lands mid-labelling


def _answers(url: str) -> set[bytes]:
    import redis

    return set(redis.Redis.from_url(url).scan_iter("grail:answer:*", count=1000))


def test_a_redis_server_killed_mid_run_ends_it_in_one_line_and_keeps_every_stored_answer(tmp_path: Path) -> None:
    import redis

    with FaultServer(latency_s=0.2) as llm:
        with redis_server(tmp_path / "redis") as url:
            proc = start_grail(grail_command(llm.url, tmp_path / "outputs", *SMALL, "llm.store=redis",
                                             f"llm.redis_url={url}"), cwd=REPO, env=drill_env(), capture=True)
            try:
                deadline = time.monotonic() + 300
                while len(_answers(url)) < 5:  # some answers are in, most are not
                    assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
                    time.sleep(0.05)
                server_pid = int(redis.Redis.from_url(url).info()["process_id"])
                stored = _answers(url)
                os.kill(server_pid, signal.SIGKILL)
                stdout, stderr = proc.communicate(timeout=300)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.communicate()
        run = DrillRun(proc.returncode, stdout, stderr, tmp_path / "outputs", 0.0)
        assert run.returncode == 2 and not run.traceback, stderr[-3000:]
        assert [line for line in stderr.splitlines() if line.strip()] == [run.error_line]
        assert run.error_line.startswith(f"grail: error: llm.redis_url={url}: the Redis server stopped answering (")
        with redis_server(tmp_path / "redis") as again:  # started again on its append-only file
            kept = _answers(again)
    assert stored <= kept and len(kept) < 60  # what was stored before the kill is there; the rest was never stored


def test_a_redis_server_without_persistence_is_warned_about_in_the_runs_log(tmp_path: Path) -> None:
    import redis

    with FaultServer() as llm, redis_server(tmp_path / "redis") as url:
        redis.Redis.from_url(url).config_set("appendonly", "no")  # and no save points: memory only
        proc = start_grail(grail_command(llm.url, tmp_path / "outputs", *SMALL, "symbols.candidates.policy=sample",
                                         "tracking.enabled=false", "llm.store=redis", f"llm.redis_url={url}"),
                           cwd=REPO, env=drill_env(), capture=True)
        stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr[-3000:]
    warned = [line for line in stdout.splitlines() if "[WARNING]" in line and "llm.redis_url" in line]
    assert len(warned) == 1 and warned[0].endswith(
        f"llm.redis_url={url}: the Redis server keeps the answers in memory only (appendonly no, no save points): "
        "if it stops, every paid answer is lost; start it with --appendonly yes")
    (log,) = (tmp_path / "outputs").glob("runs/*/*/grail.log")
    assert "keeps the answers in memory only" in log.read_text()
