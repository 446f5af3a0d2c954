"""Command-line slips and logs GRAIL cannot use (issue 17): one ``grail: error:`` line, exit 2, no traceback.

The logs are made here: a 2 GB sparse CSV (no disk space: a file of holes), a CSV with NUL
bytes, a log whose velocities never change and a 10-row log.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import diskcache
import numpy as np
import pandas as pd
import pytest

from conftest import REPO, run_grail
import warm_python


def run_sweep(*overrides: str, outputs: Path) -> subprocess.CompletedProcess:
    """``grail -m ...`` as a user types it (Hydra takes its flags before the overrides)."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return warm_python.run([sys.executable, "-m", "grail", "-m", f"paths.outputs={outputs}", "progress=false",
                           *overrides], cwd=REPO, env=env, timeout=600)


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("grail: error:")]


def files_under(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if p.is_file()] if folder.exists() else []


def write_log(path: Path, n: int, turning: bool) -> Path:
    """A CSV odometry log at 20 Hz: driving straight at 0.1 m/s, turning at 0.5 rad/s if ``turning``."""
    t = np.arange(n) / 20.0
    yaw = 0.5 * t if turning else 0.0 * t
    pd.DataFrame({"t": t, "x": 0.1 * t, "y": 0.0 * t, "yaw": yaw}).to_csv(path, index=False)
    return path


def test_an_api_key_on_the_command_line_is_refused_and_never_written(tmp_path: Path) -> None:
    run = run_grail("+llm.api_key=sk-test-0123456789", outputs=tmp_path / "outputs")
    assert run.returncode == 2, run.stderr[-2000:]
    (line,) = error_lines(run.stderr)
    assert "an API key is never taken on the command line" in line and "llm.api_key_env" in line
    assert "sk-test-0123456789" not in line and "Traceback" not in run.stderr
    assert files_under(tmp_path / "outputs") == []  # no .hydra/overrides.yaml holding the key


@pytest.mark.parametrize("override, message, valid", [
    ("+foo=1", "foo: unknown key (is 'foo' misspelt?); the keys are: ", "transform"),
    ("+transform.foo=1", "transform.foo: unknown key in transform (is 'foo' misspelt?); the keys of transform are: ",
     "deadband"),
])
def test_a_key_grail_does_not_know_added_with_plus_is_refused_before_any_folder(tmp_path: Path, override: str,
                                                                                  message: str, valid: str) -> None:
    """Hydra's ``+`` adds any key; GRAIL's schemas say which it reads (a run ignored ``+foo=1`` and
    ``+transform.foo=1`` failed halfway, in a run folder, with a multi-line error)."""
    run = run_grail(override, outputs=tmp_path / "outputs")
    assert run.returncode == 2, run.stderr[-2000:]
    (line,) = error_lines(run.stderr)
    assert line.startswith(f"grail: error: {message}") and len(run.stderr.strip().splitlines()) == 1
    assert valid in line.split("are: ")[1].split(", ")  # the keys there are, named
    assert files_under(tmp_path / "outputs") == []


def test_a_run_piped_into_head_ends_without_a_traceback(warm_outputs: Path) -> None:
    """``grail ... | head -1``: the reader leaves after the first line, the run goes on to its end
    (its folder is whole) and says nothing more (a BrokenPipeError traceback came from the log lines)."""
    command = (f"{sys.executable} -m grail paths.outputs={warm_outputs} progress=false experiment=symbols_only "
               "symbols.candidates.policy=sample tracking.enabled=false figures=false | head -1; exit ${PIPESTATUS[0]}")
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    run = subprocess.run(["bash", "-c", command], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert len(run.stdout.splitlines()) == 1 and "Traceback" not in run.stderr and "Broken pipe" not in run.stderr
    (symbols,) = warm_outputs.glob("runs/*/*/symbols.json")
    assert symbols.stat().st_size > 0


def test_a_replayed_log_is_read_once_as_the_run_says(tmp_path: Path) -> None:
    """The check before the run folder reads the log too (to refuse a bad one in one line); what it says
    is the run's to say: "read <log> ..." once, not twice."""
    log = write_log(tmp_path / "log.csv", 1500, turning=True)
    run = run_grail("simulator=replay", f"simulator.path={log}", "experiment=symbols_only", "tracking.enabled=false",
                    "symbols.candidates.policy=sample", "figures=false", outputs=tmp_path / "outputs")
    assert run.returncode == 0, run.stderr[-2000:]
    assert len([line for line in run.stdout.splitlines() if f"- read log {log} " in line]) == 1


def test_an_interval_under_the_basic_sweeper_is_refused(tmp_path: Path) -> None:
    run = run_sweep("transform.k=interval(1,10)", outputs=tmp_path / "outputs")
    assert run.returncode == 2, run.stderr[-2000:]
    (line,) = error_lines(run.stderr)
    assert line.startswith("grail: error: transform.k=interval(1,10): an interval is sampled by a sweeper such as "
                           "Optuna") and "range(1,11)" in line
    assert "Traceback" not in run.stderr and files_under(tmp_path / "outputs") == []


def test_failed_optuna_trials_are_recorded_and_a_sweep_where_all_fail_ends_in_one_line(tmp_path: Path) -> None:
    log = write_log(tmp_path / "straight.csv", 1500, turning=False)  # every trial stops in the symbol stage
    run = run_sweep("hydra/sweeper=symbols_dbcv", "experiment=symbols_only", "sweep_metric=dbcv",
                    "hydra.sweeper.n_trials=2", "simulator=replay", f"simulator.path={log}", "figures=false",
                    outputs=tmp_path / "outputs")
    assert run.returncode == 2, run.stderr[-3000:]
    assert "Traceback" not in run.stderr and "study.tell" not in run.stderr
    lines = error_lines(run.stderr)
    assert [line.split(":")[2].strip() for line in lines[:-1]] == ["job 0", "job 1"]  # one line per failed trial
    assert all("every clustered channel is constant" in line for line in lines[:-1])
    assert lines[-1] == ("grail: error: every trial of the sweep failed (each one's reason is above), so there is no "
                         "best value")
    assert "Failed experiment" in run.stdout  # Optuna recorded each trial as failed and asked for the next
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/outputs/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    roles = sorted((r.data.tags.get("grail.role", "job"), r.info.status) for r in runs)
    assert roles == [("job", "FAILED"), ("job", "FAILED"), ("sweep", "FAILED")]  # the parent run too, not RUNNING
    (parent,) = (r for r in runs if r.data.tags.get("grail.role") == "sweep")
    assert (parent.data.params["sweeper"], parent.data.params["launcher"]) == ("symbols_dbcv", "basic")
    for job in (r for r in runs if r.data.tags.get("grail.role") != "sweep"):  # Optuna's floats, short in the name
        k = float(job.data.params["transform.k"])
        assert f"transform.k={k:.4g} " in job.info.run_name and len(job.data.params["transform.k"]) > 8


@pytest.mark.parametrize("case, message", [
    ("sparse 2 GB", "the file is 2,048 MB, more than simulator.max_table_mb=512"),
    ("holes", "byte 10 is a NUL byte: not a CSV text file"),
    ("limit", "more than simulator.max_table_mb=0.01"),
])
def test_a_log_too_large_or_not_text_is_refused_before_it_is_read(tmp_path: Path, case: str, message: str) -> None:
    path = tmp_path / "log.csv"
    extra = []
    if case == "limit":
        write_log(path, 1500, turning=True)
        extra = ["simulator.max_table_mb=0.01"]
    else:
        path.write_text("t,x,y,yaw\n")
        with open(path, "r+b") as file:  # a file of holes: takes no disk space, reads as NUL bytes
            file.truncate(2 * 2**30 if case == "sparse 2 GB" else 5 * 2**20)
    run = run_grail("simulator=replay", f"simulator.path={path}", "tracking.enabled=false", *extra,
                    outputs=tmp_path / "outputs")
    assert run.returncode == 2, run.stderr[-2000:]
    (line,) = error_lines(run.stderr)
    assert message in line and "Traceback" not in run.stderr and "bad_alloc" not in run.stderr


@pytest.mark.parametrize("rows, turning, message", [
    (1500, False, "every clustered channel is constant over the 1500 samples (u=0.1, v=0, w=0, wx=0, wy=0, wz=0): "
                  "the log holds a single motion, one cluster, so there are no actions to tell apart and name"),
    (10, True, "the log has 10 samples, too few for clustering.min_cluster_size=30"),
])
def test_a_log_with_nothing_to_name_is_explained_before_any_llm_request(tmp_path: Path, rows: int, turning: bool,
                                                                       message: str) -> None:
    log = write_log(tmp_path / "log.csv", rows, turning)
    outputs = tmp_path / "outputs"
    run = run_grail("simulator=replay", f"simulator.path={log}", "tracking.enabled=false", outputs=outputs)
    assert run.returncode == 2, run.stderr[-2000:]
    (line,) = error_lines(run.stderr)
    assert message in line and "Traceback" not in run.stderr
    with diskcache.Cache(str(outputs / "llm_cache")) as answers:  # the LLM response store (llm.store=disk)
        assert len(answers) == 0  # nothing was asked of the LLM
    assert not list(outputs.rglob("candidates.csv"))


def test_ctrl_c_while_hydra_reads_a_config_ends_the_command_as_interrupted(monkeypatch: pytest.MonkeyPatch) -> None:
    """A Ctrl-C in a command's first second can land while Hydra reads one of its own config files,
    and Hydra turns it into an error of its own (an UnboundLocalError in its ``finally``, then a
    ConfigCompositionException). The command must end as interrupted, not print ``grail: error:
    cannot access local variable 'f' ...`` and exit 2, as it did (seen by sending SIGINT after 1 s)."""
    import pathlib

    from grail.commands.cli import precheck

    real_open = pathlib.Path.open

    def open_interrupted(self: pathlib.Path, *args, **kwargs):  # noqa: ANN002, ANN003
        if self.suffix == ".yaml" and "hydra" in self.parts:  # Hydra's configs, read through importlib.resources
            raise KeyboardInterrupt
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "open", open_interrupted)
    with pytest.raises(KeyboardInterrupt):
        precheck(["transform.k=3"])
