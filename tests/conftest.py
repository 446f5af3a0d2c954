"""Shared fixtures: every test writes into its own temporary outputs folder."""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Callable

import pytest
import warm_python

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ["GRAIL_SERVER"] = "off"  # a grail-server the developer started is not the code under test (test_server starts its own)
# A suite started in the background (`make test &`, nohup, a script's `cmd &`) inherits SIGINT (and SIGQUIT)
# ignored, and so would every process it starts: the tests that Ctrl-C a fresh run (test_tracking, test_server)
# need SIGINT as a terminal gives it. Python's own handler here becomes the default in every child it execs.
for _signum in (signal.SIGINT, signal.SIGQUIT):
    if signal.getsignal(_signum) == signal.SIG_IGN:
        signal.signal(_signum, signal.default_int_handler if _signum == signal.SIGINT else signal.SIG_DFL)
REPO = Path(__file__).resolve().parents[1]

from grail.tools import faults  # noqa: E402 - after the environment above
from grail.tools.compose import compose  # noqa: E402, F401 - the app's config, as `grail` composes it

faults.start_grail = warm_python.popen  # the drills' grail commands are forked from the warm Python too


def run_grail(*overrides: str, outputs: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python -m grail`` as a user would, with all outputs under ``outputs``."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return warm_python.run([sys.executable, "-m", "grail", f"paths.outputs={outputs}", "progress=false", *overrides],
                           cwd=REPO, env=env, timeout=timeout)


def run_main(main: Callable[[list[str]], None], argv: list[str]) -> subprocess.CompletedProcess:
    """A command's ``main(argv)`` in this process (no interpreter start, no imports per case): its
    exit code and what it printed, as a subprocess's. Any exception but the exit is not caught: a
    traceback fails the test. What logging writes to the real stderr is not in ``stderr``: keep a
    case of each kind through the command itself."""
    stdout, stderr = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            main(argv)
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
    return subprocess.CompletedProcess(argv, code, stdout.getvalue(), stderr.getvalue())


# marker -> (is the component there?, what to do when it is not). A missing component fails the
# test with this line instead of skipping it silently; deselect with -m "not <marker>".
REQUIRED = {
    "drake": (lambda: __import__("importlib.util").util.find_spec("pydrake") is not None,
              "pydrake is not installed: `make test` installs the drake extra (pip install -e '.[drake]')"),
    "chromium": (lambda: __import__("shutil").which("chromium") is not None,
                 "chromium is not installed: `make test` installs it (apt-get install chromium)"),
    "mlflow_server": (lambda: (Path(sys.executable).parent / "mlflow").exists(),
                      "the mlflow command is not installed next to this Python"),
}


# Every test file, longest first. `make test` hands whole files to its two processes in this order
# (pytest-xdist --dist loadfile --no-loadscope-reorder), each taking the next file when it is done
# with one: the long files start first and the short ones fill in around them, so both processes
# finish together instead of one waiting while the other runs a long file it took last (a file not
# listed here comes last).
# Order: each file's summed test durations (setup to teardown) in two whole `make test` runs
# (2026-12-20, session 11; test_server.py had come last, and made its process end 103 s after the other).
LONGEST_FIRST = ("test_cluster.py", "test_readme.py", "test_server.py", "test_faults.py", "test_sweeps.py",
                 "test_concurrency.py", "test_repairs.py", "test_presets.py", "test_tracking.py", "test_compare.py",
                 "test_problem_reader.py", "test_app.py", "test_llm.py", "test_drake.py", "test_analysis.py",
                 "test_library.py", "test_figures_worker.py", "test_pddl_inputs.py", "test_report.py",
                 "test_packaging.py", "test_sandbox_hostile.py", "test_color_maze.py", "test_replay.py",
                 "test_symbols.py", "test_config.py", "test_warm_python.py", "test_sandbox.py", "test_cli_slips.py",
                 "test_genplan.py", "test_pddl.py", "test_strips_grounder.py", "test_maze_world.py", "test_domain.py",
                 "test_sim.py", "test_candidate_rows.py", "test_quick.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: a file's tests keep their order


@pytest.fixture(autouse=True)
def _required_components(request: pytest.FixtureRequest) -> None:
    for marker, (present, missing) in REQUIRED.items():
        if request.node.get_closest_marker(marker) is not None and not present():
            pytest.fail(missing)


def build_part(group: str, *overrides: str):
    """One part (e.g. ``task``, ``validator``) built from the app's config, as a run builds it."""
    from grail.config import build

    return build(compose(*overrides)[group])


def mlflow_tracker(uri: str, *overrides: str):
    """The MLflow tracker as ``tracking=mlflow`` builds it, recording into ``uri``."""
    return build_part("tracking", f"tracking.tracking_uri='{uri}'", *overrides)


def server_client(api_base: str, cache_dir: Path | str, *overrides: str):
    """The client ``llm=openai_compatible`` builds for the server at ``api_base``, answers stored under ``cache_dir``."""
    return build_part("llm", "llm=openai_compatible", f"llm.api_base={api_base}", f"llm.cache_dir={cache_dir}",
                      "progress=false", *overrides)


def offline_client(cache_dir: Path, **offline: object):
    """The offline provider's client as ``llm=offline`` builds it, answers stored under ``cache_dir``."""
    settings = {"wrong_rate": 0.0, **offline}
    return build_part("llm", f"llm.cache_dir={cache_dir}", "progress=false",
                      *(f"llm.offline.{key}={value}" for key, value in settings.items()))


@pytest.fixture
def outputs(tmp_path: Path) -> Path:
    path = tmp_path / "outputs"
    path.mkdir()
    return path


# The runs whose answers the warm store holds, each the whole pipeline with 25 phrases a cluster:
# the default robot (4 candidate requests, 1 domain request; experiment=symbols_only, task=goal_facing
# and any task.n or execution.mazes ask the same prompts) and the holonomic one (the library presets).
WARM_RUNS = tuple((*robot, "symbols.candidates.policy=sample", "task.n=1", "execution.enabled=false",
                   "tracking.enabled=false", "figures=false") for robot in ((), ("actuation=holonomic",)))


@pytest.fixture(scope="session")
def warm_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A response store made once per session by the cold runs of WARM_RUNS, shared by the xdist
    processes (the first to need it makes it under a file lock, the other waits for it). A test
    whose assertions are not about LLM calls, cache hits or faults runs on a copy of it (warm_outputs):
    its run finds every answer, so it never imports litellm (~6 s of CPU a run)."""
    import fcntl

    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base  # this session's, not an older one's
    store = shared / "warm_store"
    with open(shared / "warm_store.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not store.is_dir():
            work = Path(tempfile.mkdtemp(prefix="warm-run-", dir=shared))
            with ThreadPoolExecutor(len(WARM_RUNS)) as pool:  # both cores, one store (runs may share one)
                done = pool.map(lambda overrides: run_grail(*overrides, f"llm.cache_dir={work / 'store'}",
                                                            outputs=work / "outputs"), WARM_RUNS)
                for result in done:
                    assert result.returncode == 0, result.stderr[-3000:]
            (work / "store").rename(store)  # whole or not there
    return store


def on_warm_store(warm_store: Path, outputs: Path) -> Path:
    """``outputs`` with a copy of the warm store as its response store (llm.cache_dir's default)."""
    shutil.copytree(warm_store, outputs / "llm_cache")
    return outputs


@pytest.fixture
def warm_outputs(outputs: Path, warm_store: Path) -> Path:
    """The test's outputs folder, on a copy of the warm store."""
    return on_warm_store(warm_store, outputs)


def children_with(pid: int, marker: bytes) -> list[int]:
    """The children of ``pid`` whose command line holds ``marker`` (e.g. ``b"grail.tracking.worker"``)."""
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            children = (task / "children").read_text().split()
        except OSError:  # the thread (or the process) just ended
            continue
        for child in children:
            try:
                if marker in Path(f"/proc/{child}/cmdline").read_bytes():
                    found.append(int(child))
            except OSError:  # it just ended
                pass
    return sorted(found)


# --- sweeps: what one multirun leaves -------------------------------------------------------------

def sweep_folder(outputs: Path) -> Path:
    """The one sweep folder under ``outputs``."""
    (folder,) = [p for p in (outputs / "multirun").glob("*/*") if p.is_dir()]
    return folder


def sweep_runs(outputs: Path) -> tuple:
    """(parent run, child runs sorted by job number) from the sweep's MLflow store."""
    from mlflow.tracking import MlflowClient

    from grail.tracking.tracker import ROLE_TAG

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get(ROLE_TAG) == "sweep"]
    children = sorted((r for r in runs if r is not parent), key=lambda r: int(r.data.tags["grail.sweep_job"]))
    return parent, children


def check_sweep_record(outputs: Path, jobs: int) -> tuple:
    """(sweep folder, parent run, job runs) of the one sweep under ``outputs``, checked: one MLflow parent run
    FINISHED with a child run per job, each job's folder under the sweep folder with its symbols."""
    from grail.tracking.tracker import PARENT_TAG, SWEEP_TAG

    sweep = sweep_folder(outputs)
    parent, children = sweep_runs(outputs)
    assert len(children) == jobs
    assert parent.data.tags[SWEEP_TAG] == str(sweep) and parent.info.status == "FINISHED"
    assert parent.data.metrics["jobs"] == jobs and parent.data.metrics["jobs_finished"] == jobs
    for number, child in enumerate(children):
        assert child.data.tags[PARENT_TAG] == parent.info.run_id and child.data.tags[SWEEP_TAG] == str(sweep)
        assert child.data.tags["run_dir"] == str(sweep / str(number)) and child.info.status == "FINISHED"
        assert (sweep / str(number) / "symbols.json").is_file()
    return sweep, parent, children
