"""End to end through the Hydra app, as a user runs it: four grounded symbols, logged to MLflow.

The README's own examples of the identity transform's failure, the arity repair and the generalized
planner's debugging run, with what they must show checked, in tests/test_readme.py (one run each)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import warm_python
from conftest import REPO, run_grail

pytestmark = pytest.mark.slow
FAST = ("execution.mazes=2",)  # the robot drives two of the 25 mazes (all 25 are planned and validated)
# Where a test is about a later stage: 25 phrases a cluster name the same four symbols (the README's
# sample example checks that) with 4 batched requests instead of 60.
SAMPLE = ("symbols.candidates.policy=sample",)


def _run_dirs(outputs: Path) -> list[Path]:
    return sorted(p for p in (outputs / "runs").glob("*/*") if p.is_dir())


def _mlflow_run(outputs: Path, run_dir: Path):
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    experiment = client.get_experiment_by_name("grail")
    runs = client.search_runs([experiment.experiment_id], filter_string=f"tags.run_dir = '{run_dir}'")
    assert len(runs) == 1
    return client, runs[0]


@pytest.fixture(scope="module")
def default_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, str]:
    outputs = tmp_path_factory.mktemp("app") / "outputs"
    result = run_grail(*FAST, outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = _run_dirs(outputs)
    return outputs, run_dir, result.stdout


def test_four_grounded_symbols_with_meanings(default_run: tuple[Path, Path, str]) -> None:
    _, run_dir, stdout = default_run
    symbols = json.loads((run_dir / "symbols.json").read_text())["symbols"]
    assert len(symbols) == 4
    by_meaning = {}
    for s in symbols:
        key = "null" if s["is_null"] else s["meaning"].split(",")[0]
        by_meaning[key] = s
    assert set(by_meaning) == {"positive x body axis linear velocity", "positive z body axis angular velocity",
                               "negative z body axis angular velocity", "null"}
    assert "forward" in by_meaning["positive x body axis linear velocity"]["name"]
    assert any(w in by_meaning["positive z body axis angular velocity"]["name"] for w in ("left", "counterclockwise"))
    assert any(w in by_meaning["negative z body axis angular velocity"]["name"] for w in ("right", "clockwise"))
    assert by_meaning["null"]["primitive"]["kind"] == "null"
    forward = by_meaning["positive x body axis linear velocity"]["primitive"]
    assert forward["twist"]["u"] == pytest.approx(0.15, abs=0.01)  # the commanded 0.15 m/s, measured
    assert forward["duration_s"] == pytest.approx(1.0 / forward["twist"]["u"], rel=0.01)  # one 1 m cell
    turn = by_meaning["positive z body axis angular velocity"]["primitive"]
    assert turn["twist"]["wz"] == pytest.approx(0.785, abs=0.05)
    assert turn["duration_s"] == pytest.approx(2.0, rel=0.05)  # a quarter turn at about pi/4 rad/s
    assert "GRAIL run finished" in stdout and "grounded action symbols" in stdout


def test_clustering_bar_and_mlflow_record(default_run: tuple[Path, Path, str]) -> None:
    outputs, run_dir, _ = default_run
    client, run = _mlflow_run(outputs, run_dir)
    metrics = run.data.metrics
    assert metrics["n_clusters"] == 4
    assert metrics["ari"] >= 0.9
    assert metrics["noise_fraction"] <= 0.05
    assert metrics["llm_calls"] == 61 and metrics["llm_cache_hits"] == 0  # 1,500 candidates, 25 a request; 1 domain
    assert run.data.params["transform.k"] == "3.0"
    assert run.info.status == "FINISHED"
    artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
    for name in ("symbols.json", "trajectory.parquet", "candidates.csv", "fig3a_trajectory.png",
                 "fig3bd_clustering.png", "fig5a_candidates.png"):
        assert name in artifacts


def test_run_folder_keeps_hydras_record(default_run: tuple[Path, Path, str]) -> None:
    """A single run composes its config once (grail.commands.cli._run_once), and still leaves what Hydra's
    own run leaves: .hydra/ with the config, the task's overrides and Hydra's settings, and the log."""
    from omegaconf import OmegaConf

    _, run_dir, _ = default_run
    hydra = OmegaConf.load(run_dir / ".hydra" / "hydra.yaml").hydra
    overrides = list(OmegaConf.load(run_dir / ".hydra" / "overrides.yaml"))
    assert hydra.mode == "RUN" and hydra.job.name == "grail"
    assert "execution.mazes=2" in overrides and list(hydra.overrides.task) == overrides
    assert OmegaConf.load(run_dir / ".hydra" / "config.yaml").execution.mazes == 2
    assert hydra.runtime.output_dir == str(run_dir)
    assert "stage execution done" in (run_dir / "grail.log").read_text()


def test_warm_rerun_makes_no_provider_call(default_run: tuple[Path, Path, str]) -> None:
    outputs, first_dir, _ = default_run
    result = run_grail(*FAST, outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    second_dir = [d for d in _run_dirs(outputs) if d != first_dir][0]
    _, run = _mlflow_run(outputs, second_dir)
    assert run.data.metrics["llm_calls"] == 0
    assert run.data.metrics["llm_cache_hits"] == 61
    first = json.loads((first_dir / "symbols.json").read_text())
    assert json.loads((second_dir / "symbols.json").read_text()) == first


def test_domain_validated_on_25_mazes_and_driven(default_run: tuple[Path, Path, str]) -> None:
    outputs, run_dir, stdout = default_run
    import pandas as pd

    domain = (run_dir / "domain.pddl").read_text()
    assert "(:action move_forward" in domain and "(:action turn_left" in domain and "(:action turn_right" in domain
    assert "stand_still" not in domain  # the null action is left out
    plans = pd.read_csv(run_dir / "plans.csv")
    assert len(plans) == 25 and plans["valid"].all() and (plans["status"] == "solved").all()
    usage = pd.read_csv(run_dir / "rule_usage.csv", index_col=0)
    assert usage.loc["total steps", "total"] == plans["plan_length"].sum()
    assert usage.drop(index="total steps")["total"].sum() == plans["plan_length"].sum()
    assert usage.loc["move_forward", "min"] >= 18  # opposite corners of a 10x10 grid: at least 18 moves
    executed = pd.read_csv(run_dir / "execution.csv")
    assert len(executed) == 2 and executed["success"].all() and not executed["entered_blocked"].any()
    semantic = pd.read_csv(run_dir / "semantic_check.csv")
    assert semantic["agree"].all()
    for figure in ("fig6c_driven_path.png", "fig6d_mazes.png"):
        assert (run_dir / figure).stat().st_size > 10_000
    client, run = _mlflow_run(outputs, run_dir)
    assert run.data.metrics["plans_valid"] == 25
    assert run.data.metrics["domain_repairs"] == 0
    assert "domain.pddl" in {a.path for a in client.list_artifacts(run.info.run_id)}


def test_no_valid_domain_stops_with_the_last_error(tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    result = run_grail("llm.offline.domain_mistake=paren", "domain.max_repairs=0", "execution.enabled=false",
                       *SAMPLE, "task.n=3", "tracking.enabled=false", outputs=outputs)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.startswith("grail: error:")]
    assert len(lines) == 1 and "no valid domain after 0 repair round(s)" in lines[0] and "does not parse" in lines[0]
    (run_dir,) = _run_dirs(outputs)
    assert (run_dir / "domain_attempts" / "round0_reply.txt").is_file()  # every attempt is kept


def test_repair_a_move_that_jumps_anywhere_served_by_a_real_server(tmp_path: Path) -> None:
    """The issue's case: through llm=openai_compatible, a move_forward without the adjacency precondition
    (a jump to any open cell) plans every maze; the semantic gate rejects it and the loop repairs it."""
    import sys

    from grail.tools.faults import drill_env
    from grail.tools.repairs import MutatingServer, domain_of, first_domain_request
    from grail.tools.mutations import fenced

    def jump(reply: str) -> str:
        domain = domain_of(reply)
        assert " (adjacent ?from ?to ?dir)" in domain
        return fenced(domain.replace(" (adjacent ?from ?to ?dir)", "", 1))

    with MutatingServer(first_domain_request, jump) as server:
        result = warm_python.run(
            [sys.executable, "-m", "grail", f"paths.outputs={tmp_path / 'outputs'}", "llm=openai_compatible",
             f"llm.api_base={server.url}", "symbols.candidates.policy=sample", "progress=false", "execution.mazes=1",
             "analysis.enabled=false", "tracking.enabled=false", "task.n=4"],
            cwd=REPO, env=drill_env(), timeout=600)
    assert server.mutated == 1
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = _run_dirs(tmp_path / "outputs")
    errors = (run_dir / "domain_attempts" / "round0_errors.txt").read_text()
    assert errors.startswith("The semantic check disagrees in 8 of 16 cases, first: move_forward from cell0202 "
                             "facing up allows 9 outcomes (cell0101 facing up, cell0102 facing up,")
    assert "the robot, driven with the 'move forward' primitive, ended in cell0102 facing up." in errors
    assert "wrote move_forward again from the meaning the request states" in \
        (run_dir / "domain_attempts" / "round1_reply.txt").read_text()
    assert "accepted after 1 repair round(s)" in result.stdout
    import pandas as pd

    assert pd.read_csv(run_dir / "semantic_check.csv")["agree"].all()
    assert pd.read_csv(run_dir / "execution.csv")["success"].all()


WITH_EXIT_HANDLER = """
import atexit, sys
atexit.register(lambda: print("exit handler ran"))
sys.argv = ["grail", *sys.argv[1:]]
from grail.commands.cli import main
main()
"""


def test_a_single_run_exits_cleanly_and_a_bad_value_leaves_no_run_folder(warm_outputs: Path) -> None:
    """What the README says of a single run: the quick exit at its end still runs the exit handlers
    (this one prints), and a bad value, found in the config Hydra composed, ends in one line, exit 2,
    before the run folder is made."""
    import sys

    runs_before = set(_run_dirs(warm_outputs))
    result = warm_python.run([sys.executable, "-c", WITH_EXIT_HANDLER, f"paths.outputs={warm_outputs}", "progress=false",
                              "experiment=symbols_only", "symbols.candidates.policy=sample"],
                             cwd=REPO, timeout=300, code=True)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip().splitlines()[-1] == "exit handler ran"
    assert "GRAIL run finished" in result.stdout and "MLflow: sqlite:///" in result.stdout
    made = set(_run_dirs(warm_outputs)) - runs_before
    assert len(made) == 1
    bad = warm_python.run([sys.executable, "-c", WITH_EXIT_HANDLER, f"paths.outputs={warm_outputs}", "transform.k=-1"],
                          cwd=REPO, timeout=300, code=True)
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1] == "grail: error: transform.k=-1.0: must be > 0"
    assert set(_run_dirs(warm_outputs)) - runs_before == made
