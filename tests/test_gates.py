"""Outcome gates: no run whose task failed exits 0, judged against what GRAIL did not make.

Each run starts from a mistake written by hand (tests/data/corpus/), not by the offline responder:
a loopback OpenAI-compatible server (grail.tools.repairs.MutatingServer) answers the loop's first
request with it and every other request with the responder. With the simulator's semantic check
off, the domain loop has no way to see that these domains mean something the robot does not do;
the outcome gates see it in what the run achieved: plans shorter than the fewest steps the robot's
own moves allow, mazes the robot drives without reaching the goal, evaluation tasks unsolved.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from conftest import run_grail

from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY
from grail.tools.faults import mlflow_runs
from grail.tools.repairs import MutatingServer, first_code_request, first_domain_request

CORPUS = Path(__file__).parent / "data" / "corpus"
EXIT_TASK_FAILED = 3
# the whole pipeline, small: 3 mazes, one of them driven, 25 phrases a cluster, no figures
SMALL = ("llm=openai_compatible", "symbols.candidates.policy=sample", "task.n=3", "execution.mazes=1",
         "figures=false")


@pytest.fixture(autouse=True)
def key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(API_KEY_ENV, DRILL_KEY)


def run_from(kind: str, name: str, outputs: Path, *overrides: str):
    """``grail`` on SMALL against a server whose first domain (or program) reply is the corpus file ``name``;
    then the run's exit 3, its one line, its files and its FAILED MLflow run are checked."""
    text = (CORPUS / kind / name).read_text()
    with MutatingServer(first_domain_request if kind == "domains" else first_code_request, lambda _: text) as server:
        result = run_grail(*SMALL, f"llm.api_base={server.url}", *overrides, outputs=outputs)
    return result, assert_failed_and_recorded(outputs, result)


def error_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.startswith("grail: error:")]
    assert len(lines) == 1, stderr[-2000:]
    return lines[0]


def run_folder(outputs: Path) -> Path:
    (folder,) = [p for p in (outputs / "runs").glob("*/*") if p.is_dir()]
    return folder


def assert_failed_and_recorded(outputs: Path, result) -> Path:
    """Exit 3, one line, everything written, the MLflow run FAILED with the run's metrics."""
    assert result.returncode == EXIT_TASK_FAILED, result.stderr[-3000:]
    assert "Traceback" not in result.stderr
    folder = run_folder(outputs)
    for name in ("domain.pddl", "plans.csv", "report.html", "config.yaml"):
        assert (folder / name).is_file(), name
    assert "GRAIL run finished: the task FAILED" in result.stdout
    (run,) = mlflow_runs(outputs)
    assert run.info.status == "FAILED"
    assert run.data.metrics["gates_failed"] >= 1
    return folder


@pytest.mark.slow
def test_a_domain_that_plans_shorter_than_the_robot_can_drive_fails_the_run(outputs: Path) -> None:
    # a move_forward that may cross two cells: with the semantic check off, the domain loop cannot tell
    result, folder = run_from("domains", "09_leap.txt", outputs, "execution.semantic_check=false")
    line = error_line(result.stderr)
    assert line.startswith("grail: error: the task failed: plan: 3/3 validated plans are shorter than the robot "
                           "can drive (e.g. maze001: "), line
    assert "the fewest steps over the motor primitives' own motion" in line
    assert "(and 1 more: see the summary)" in line  # the driven maze is not reached either
    assert "FAILED execution: the robot reached the goal in 0/1 driven mazes" in result.stdout
    plans = pd.read_csv(folder / "plans.csv")
    assert plans["below_reference"].all()
    assert (plans["plan_length"] < plans["reference_length"]).all()
    assert (plans["plan_length"] == plans["optimal_length"]).all()  # the domain's own optimum agrees with itself


@pytest.mark.slow
def test_turns_bound_to_the_wrong_primitives_fail_where_the_robot_drives(outputs: Path) -> None:
    # turn_left written as a right turn and back: plans as long as the reference, but the robot gets lost
    result, folder = run_from("domains", "10_swapped_turns.txt", outputs, "execution.semantic_check=false")
    line = error_line(result.stderr)
    assert line.startswith("grail: error: the task failed: execution: the robot reached the goal in 0/1 driven "
                           "mazes (maze 1 ended in "), line
    assert line.endswith(")") and "more: see the summary" not in line
    driven = pd.read_csv(folder / "execution.csv")
    assert not driven["success"].any()
    assert pd.read_csv(folder / "plans.csv")["excess_steps"].eq(0).all()


@pytest.mark.slow
def test_a_generalized_planner_right_only_on_its_training_mazes_fails_the_run(outputs: Path) -> None:
    # iterative deepening to depth 16: every 6x6 training maze solved, no 10x10 evaluation maze
    result, folder = run_from("programs", "01_depth_limited.txt", outputs, "planner=generalized", "planner.workers=1")
    line = error_line(result.stderr)
    assert line.startswith("grail: error: the task failed: plan: generalized planner solved 0/3 evaluation tasks "
                           "with validated plans, fewer than gates.min_solved=1 asks (3/3); first unsolved: maze001: "
                           "goal not reached"), line
    assert (folder / "genplan" / "accepted_program.py").read_text().count("MAX_DEPTH = 16") == 1
    assert not pd.read_csv(folder / "plans.csv")["valid"].any()


@pytest.mark.slow
def test_a_valid_but_roundabout_program_is_measured_against_the_reference(outputs: Path) -> None:
    # depth first: every plan valid and longer than needed; the summary says by how much, and a gate can refuse it
    result, _ = run_from("programs", "02_depth_first.txt", outputs, "planner=generalized", "planner.workers=1",
                         "gates.max_length_ratio=1.05")
    summary = next(line for line in result.stdout.splitlines() if "tasks: 3/3 solved by generalized planner" in line)
    ratio = int(summary.split("; ")[1].split("%")[0])
    assert ratio > 105 and "of the reference length" in summary and "0 shorter" in summary
    assert error_line(result.stderr) == (f"grail: error: the task failed: plan: the plans are {ratio}% of the "
                                         "reference length, above gates.max_length_ratio=1.05")
