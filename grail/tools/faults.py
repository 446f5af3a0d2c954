"""Fault drills: the real ``grail`` command against a loopback OpenAI-compatible server that misbehaves.

``python -m grail.tools.faults`` (``make faults``) runs every drill against the server of
:mod:`grail.tools.fault_server` and prints a table of outcomes: each fault once (the run must
complete through retries) and for good (the run must stop with one line naming the provider and
the cause); kill -9 during the candidate labelling, then a rerun (no prompt answered before the
kill may be asked again); four runs at once sharing one response store and one MLflow SQLite
store; and the bad-input cases. In every drill the response store must hold only replies the
server really delivered. The ``sandbox`` drills (:mod:`grail.sandbox.drills`) run hostile
programs against the sandbox itself.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from grail.config import REPO_ROOT
from grail.sandbox.drills import Drill, drills as sandbox_drills, run_drill as run_sandbox_drill
from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FAULT_TEXT, FAULTS, FaultPlan, FaultServer


# --------------------------------------------------------------------------------- drills

# One observation per request (rows_per_request=1): every fault meets 20 requests, not one.
DRILL_OVERRIDES = (
    "experiment=symbols_only", "llm=openai_compatible", "llm.timeout_s=4", "llm.max_retries=2", "llm.backoff_s=0.2",
    "llm.concurrency=4", "symbols.candidates.policy=sample", "symbols.candidates.sample_per_cluster=5",
    "symbols.candidates.rows_per_request=1", "progress=false",
)


@dataclass
class DrillRun:
    """What a user can see of one ``grail`` invocation: exit code, output, and the stores it left."""

    returncode: int
    stdout: str
    stderr: str
    outputs: Path
    seconds: float

    @property
    def error_line(self) -> str:
        """The one ``grail: error:`` line, or the last stderr line when there is none."""
        lines = [line for line in self.stderr.splitlines() if line.strip()]
        errors = [line for line in lines if line.startswith("grail: error:")]
        return errors[-1] if errors else (lines[-1] if lines else "")

    @property
    def traceback(self) -> bool:
        return "Traceback (most recent call last)" in self.stderr


def grail_command(server_url: str, outputs: Path, *overrides: str, multirun: bool = False,
                  figures: bool = False) -> list[str]:
    """The ``python -m grail`` command line of a drill against ``server_url``. A drill is about the LLM,
    the stores and the processes, not the figures: they are left out (~2 s of CPU a run) unless asked for."""
    return [sys.executable, "-m", "grail", *(["-m"] if multirun else []), f"paths.outputs={outputs}",
            f"llm.api_base={server_url}", *DRILL_OVERRIDES, f"figures={str(figures).lower()}", *overrides]


def drill_env(with_key: bool = True) -> dict[str, str]:
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
    env.pop(API_KEY_ENV, None)
    if with_key:
        env[API_KEY_ENV] = DRILL_KEY
    return env


def _start_fresh(command: list[str], *, cwd: Path, env: dict[str, str], capture: bool) -> subprocess.Popen:
    where = subprocess.PIPE if capture else subprocess.DEVNULL
    return subprocess.Popen(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=where, stderr=where, text=True)


# How a drill starts its ``python -m grail`` command (stdout and stderr as text pipes, or /dev/null):
# a fresh interpreter. The test suite points it at its warm Python (tests/warm_python.py), which forks
# the command from a process that has GRAIL's modules imported; what is returned has the pid, poll,
# wait, communicate and kill of a Popen.
start_grail: Callable[..., subprocess.Popen] = _start_fresh


def run_grail(server_url: str, outputs: Path, *overrides: str, multirun: bool = False, with_key: bool = True,
              timeout_s: float = 600) -> DrillRun:
    """Run ``grail`` once against the server, as a user would."""
    started = time.monotonic()
    proc = start_grail(grail_command(server_url, outputs, *overrides, multirun=multirun), cwd=REPO_ROOT,
                       env=drill_env(with_key), capture=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    return DrillRun(proc.returncode, stdout, stderr, outputs, time.monotonic() - started)


def stored_replies(folder: Path) -> list[dict]:
    """Every value in a response store folder (a run's is ``<paths.outputs>/llm_cache``)."""
    import diskcache

    if not Path(folder).is_dir():
        return []
    with diskcache.Cache(str(folder)) as cache:
        return [cache[key] for key in cache.iterkeys()]


def bad_stored_replies(folder: Path, server: FaultServer) -> list[str]:
    """Store entries that are not a reply the server delivered in full (each one a bug)."""
    bad = []
    for value in stored_replies(folder):
        if "embedding" in value:
            if not value["embedding"]:
                bad.append("an empty embedding")
        elif not isinstance(value, dict) or not value.get("text") or value["text"] not in server.delivered:
            bad.append(repr(value)[:80])
    return bad


def mlflow_runs(outputs: Path) -> list:
    """The runs in the drill's MLflow SQLite store (parents of sweeps included)."""
    from mlflow.tracking import MlflowClient

    db = Path(outputs) / "mlflow.db"
    if not db.is_file():
        return []
    client = MlflowClient(f"sqlite:///{db}")
    experiment = client.get_experiment_by_name("grail")
    return client.search_runs([experiment.experiment_id]) if experiment else []


@dataclass
class Outcome:
    """One row of the table; ``facts`` holds what was measured, for tests and for the reader."""

    case: str
    injected: str
    expected: str
    outcome: str
    requests: int
    stored: str
    ok: bool
    seconds: float
    facts: dict[str, Any] = field(default_factory=dict)


def one_line_failure(run: DrillRun) -> bool:
    """Failed with exit code 2, one ``grail: error:`` line naming the provider, and no traceback."""
    return (run.returncode == 2 and run.error_line.startswith("grail: error:") and not run.traceback
            and "openai/local-model" in run.error_line)


def _store_facts(outputs: Path, server: FaultServer) -> tuple[str, list[str]]:
    """("N entries, all delivered" or "... K bad", the bad entries) of the drill's response store."""
    bad = bad_stored_replies(outputs / "llm_cache", server)
    n = len(stored_replies(outputs / "llm_cache"))
    return (f"{n} entries, {len(bad)} bad" if bad else f"{n} entries, all delivered"), bad


def _retried(server: FaultServer) -> int:
    """Requests beyond the first for each prompt: the client's retries as the server saw them."""
    with server._lock:
        return len(server.requests) - len({(r.endpoint, r.digest) for r in server.requests})


def drill_fault(fault: str, persistent: bool, workdir: Path, embeddings: bool = False) -> Outcome:
    """One fault on the first attempt of the first prompt (``persistent``: on every request).

    ``embeddings``: on the embedding request of VSMA instead (``symbols/vsma=embedding``).
    Once, the run must complete through retries or stop with one line; for good, stop with one line.
    """
    case = f"{fault} {'always' if persistent else 'once'}{' (embeddings)' if embeddings else ''}"
    outputs = workdir / case.replace(" ", "_").replace("(", "").replace(")", "")
    if persistent:
        plan = FaultPlan(always=fault)
    elif embeddings:
        plan = FaultPlan(embedding_first_attempts=(fault,))
    else:
        plan = FaultPlan(first_attempts=(fault,))
    extra = ("symbols/vsma=embedding", "llm.embedding_model=openai/hash-embed") if embeddings else ()
    with FaultServer(plan, slow_s=7.0) as server:
        run = run_grail(server.url, outputs, *extra)
        requests = server.count("chat") + server.count("embeddings")
        retried = _retried(server)
        stored, bad = _store_facts(outputs, server)
    if persistent:
        expected, ok = "fails, one line", one_line_failure(run)
    else:
        expected, ok = "completes, or one line", run.returncode == 0 or one_line_failure(run)
    outcome = (f"completed; {retried} request(s) retried" if run.returncode == 0
               else f"exit {run.returncode}: {run.error_line}")
    facts = {"run": run, "retried": retried, "bad_stored": bad}
    return Outcome(case, FAULT_TEXT[fault], expected, outcome, requests, stored, ok and not bad, run.seconds, facts)


def drill_kill(workdir: Path, answered_before_kill: int = 10) -> Outcome:
    """kill -9 during the candidate labelling, then rerun: nothing answered before the kill is asked again.

    The server answers ``answered_before_kill`` prompts, then holds every further request; once
    one is held (the client is mid-labelling) the process gets SIGKILL, and the same command runs again.
    """
    outputs = workdir / "kill9"
    overrides = ("symbols.candidates.sample_per_cluster=10",)
    started = time.monotonic()
    with FaultServer(FaultPlan(always="slow", always_after=answered_before_kill), slow_s=600) as server:
        proc = start_grail(grail_command(server.url, outputs, *overrides), cwd=REPO_ROOT, env=drill_env(),
                           capture=False)
        try:
            _wait_for(lambda: server.count("chat", fault="slow") >= 1 or proc.poll() is not None, 600)
            time.sleep(1.0)  # the answers that arrived are stored the moment they arrive
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
        before = server.answered("chat")
        cut_at = len(server.requests)
        server.set_plan(FaultPlan())
        rerun = run_grail(server.url, outputs, *overrides)
        asked_again = {r.digest for r in server.requests[cut_at:]} & before
        stored, bad = _store_facts(outputs, server)
        requests = len(server.requests) - cut_at
    statuses = sorted(r.info.status for r in mlflow_runs(outputs))
    ok = (proc.returncode == -signal.SIGKILL and rerun.returncode == 0 and not asked_again and not bad
          and statuses == ["FINISHED", "KILLED"])
    outcome = (f"killed after {len(before)} answers; rerun exit {rerun.returncode}, "
               f"{requests} requests, {len(asked_again)} for a prompt answered before the kill; "
               f"MLflow: {', '.join(statuses)}")
    facts = {"killed_returncode": proc.returncode, "answered_before_kill": len(before), "rerun": rerun,
             "rerun_requests": requests, "asked_again": len(asked_again), "bad_stored": bad,
             "mlflow_statuses": statuses}
    return Outcome("kill -9, rerun", "SIGKILL during candidate labelling", "rerun asks nothing already answered",
                   outcome, requests, stored, ok, time.monotonic() - started, facts)


def drill_parallel(workdir: Path) -> Outcome:
    """A joblib sweep of four runs, two at a time (the machine's two cores) in loky worker processes,
    sharing one response store and one MLflow SQLite store. (Eight runs at once on one fresh outputs
    folder are tests/test_concurrency.py's; two workers for four jobs also has each run a second job.)"""
    outputs = workdir / "parallel4"
    with FaultServer() as server:
        run = run_grail(server.url, outputs, "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                        "seed=0,1", "transform.k=3,30", multirun=True)
        stored, bad = _store_facts(outputs, server)
        requests = server.count("chat")
    runs = mlflow_runs(outputs)
    jobs = [r for r in runs if r.data.tags.get("grail.role") != "sweep"]
    finished = sum(1 for r in jobs if r.info.status == "FINISHED")
    logs = run.stderr + run.stdout + "".join(p.read_text() for p in outputs.glob("multirun/*/*/*/*.log"))
    locked = "database is locked" in logs
    ok = run.returncode == 0 and len(jobs) == 4 and finished == 4 and not locked and not bad
    outcome = (f"exit {run.returncode}; {finished}/4 runs FINISHED in MLflow, {len(jobs)} recorded; "
               f"'database is locked' {'seen' if locked else 'never seen'}")
    facts = {"run": run, "jobs_recorded": len(jobs), "jobs_finished": finished, "locked": locked, "bad_stored": bad,
             "parents": len(runs) - len(jobs)}
    return Outcome("4 runs, 2 at a time", "joblib n_jobs=2, one store, one mlflow.db", "all four complete and recorded",
                   outcome, requests, stored, ok, run.seconds, facts)


def drill_missing_key(workdir: Path) -> Outcome:
    """A real provider's API key is not set: one line, before any work (the server needs a key,
    so the key is made required; conf/llm/openai_compatible.yaml makes it optional for local servers)."""
    outputs = workdir / "no_key"
    with FaultServer() as server:
        run = run_grail(server.url, outputs, "llm.api_key_optional=false", with_key=False)
        requests = server.count("chat")
    ok = run.returncode == 2 and not run.traceback and API_KEY_ENV in run.error_line and requests == 0
    return Outcome("missing API key", f"{API_KEY_ENV} unset", "fails, one line, no request",
                   f"exit {run.returncode}: {run.error_line}", requests,
                   f"{len(stored_replies(outputs / 'llm_cache'))} entries", ok, run.seconds, {"run": run})


def drill_unreachable_tracking(workdir: Path) -> Outcome:
    """The tracking URI names a server nobody runs: one line, no LLM request."""
    outputs = workdir / "no_tracking"
    with socket.socket() as probe:  # a port that was free a moment ago: nothing listens there
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with FaultServer() as server:
        run = run_grail(server.url, outputs, f"tracking.tracking_uri=http://127.0.0.1:{port}")
        requests = server.count("chat")
    ok = run.returncode == 2 and not run.traceback and "tracking.tracking_uri" in run.error_line and requests == 0
    return Outcome("unreachable tracking URI", f"http://127.0.0.1:{port} (closed)", "fails, one line, no request",
                   f"exit {run.returncode}: {run.error_line}", requests,
                   f"{len(stored_replies(outputs / 'llm_cache'))} entries", ok, run.seconds, {"run": run})


def _wait_for(condition: Callable[[], bool], timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"condition not met within {timeout_s:.0f} s")
        time.sleep(0.1)


def drill_sandbox(drill: Drill) -> Outcome:
    """A hostile program against the sandbox's own channels; no server, no LLM request."""
    return Outcome(requests=0, stored="-", **run_sandbox_drill(drill))


def all_drills(workdir: Path, only: Sequence[str] = ()) -> list[Callable[[], Outcome]]:
    """The drills of the issue in table order (``only``: names to keep, e.g. "500", "kill", "parallel")."""
    drills: list[tuple[str, Callable[[], Outcome]]] = []
    for persistent in (False, True):
        for fault in FAULTS:
            drills.append((fault, lambda f=fault, p=persistent: drill_fault(f, p, workdir)))
    drills += [("embeddings", lambda: drill_fault("500", False, workdir, embeddings=True)),
               ("kill", lambda: drill_kill(workdir)), ("parallel", lambda: drill_parallel(workdir)),
               ("key", lambda: drill_missing_key(workdir)), ("tracking", lambda: drill_unreachable_tracking(workdir))]
    drills += [("sandbox", lambda d=d: drill_sandbox(d)) for d in sandbox_drills()]
    return [fn for name, fn in drills if not only or name in only]


def render(outcomes: Sequence[Outcome]) -> str:
    """The outcomes as a fixed-width text table (what ``make faults`` prints)."""
    header = ("case", "injected", "expected", "outcome", "requests", "response store", "ok", "s")
    rows = [(o.case, o.injected, o.expected, o.outcome, str(o.requests), o.stored, "PASS" if o.ok else "FAIL",
             f"{o.seconds:.0f}") for o in outcomes]
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = lambda r: " | ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
    return "\n".join([line(header), "-+-".join("-" * w for w in widths), *map(line, rows)])


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m grail.tools.faults``: run the drills, print the table; exit 1 when one fails."""
    parser = argparse.ArgumentParser(prog="python -m grail.tools.faults", description=__doc__.split("\n\n")[0])
    names = ", ".join((*FAULTS, "embeddings", "kill", "parallel", "key", "tracking", "sandbox"))
    parser.add_argument("only", nargs="*", help=f"drills to run (default all): {names}")
    parser.add_argument("--workdir", type=Path, help="where the drills' outputs go (default: a temporary folder)")
    args = parser.parse_args(argv)
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="grail-faults-"))
    outcomes = []
    for drill in all_drills(workdir, args.only):
        outcomes.append(drill())
        print(f"  {outcomes[-1].case}: {'PASS' if outcomes[-1].ok else 'FAIL'}", file=sys.stderr, flush=True)
    print(render(outcomes))
    print(f"\n{sum(o.ok for o in outcomes)} passed, {sum(not o.ok for o in outcomes)} failed   (outputs in {workdir})")
    sys.exit(0 if all(o.ok for o in outcomes) else 1)


if __name__ == "__main__":
    main()
