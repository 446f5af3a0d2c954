"""Every experiment preset and actuation runs end to end from the command line, as a user types it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import REPO, run_grail

pytestmark = pytest.mark.slow
# Small but whole: every stage the preset lists runs; fewer mazes, one driven plan and 25 phrases a
# cluster (the same symbols) keep it short. Each run starts on a copy of the warm store (conftest):
# the prompts of the default maze are answered from it, a preset's own prompts are asked.
QUICK = ("task.n=4", "execution.mazes=1", "tracking.enabled=false", "symbols.candidates.policy=sample")
PRESETS = sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("preset", PRESETS)
def test_every_experiment_preset_runs(warm_outputs: Path, preset: str) -> None:
    overrides = {"color_maze": ("task.n=2",),  # (the field's full table is minutes: tests/test_field.py tests its parts)
                 "field": (*QUICK, "field.traces=1", "field.larger=1", "field.larger_size=8",
                           "field.bfgp.program_lines=3", "field.bfgp.synthesis_time_limit_s=10",
                           "field.learner_time_limit_s=5", "field.walk_length=50")}.get(preset, QUICK)
    result = run_grail(f"experiment={preset}", *overrides, outputs=warm_outputs, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "GRAIL run finished" in result.stdout and "grounded action symbols" in result.stdout
    (run_dir,) = [p for p in (warm_outputs / "runs").glob("*/*") if p.is_dir()]
    assert (run_dir / "report.html").is_file() and (run_dir / "symbols.json").is_file()


@pytest.mark.parametrize("actuation", ["holonomic", "arcs"])
def test_every_actuation_runs_the_whole_pipeline(warm_outputs: Path, actuation: str) -> None:
    result = run_grail(f"actuation={actuation}", *QUICK, outputs=warm_outputs, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "simulation: semantic agreement" in result.stdout
    # every moving symbol is in the domain, or named in the summary as left out and why
    symbols = [line.split("'")[1] for line in result.stdout.splitlines() if re.match(r"\s+\[\d+\] '", line)]
    domain_line = next(line for line in result.stdout.splitlines() if "PDDL domain: actions" in line)
    actions = domain_line.split("actions ")[1].split(";")[0].split(", ")
    for name in symbols:
        assert name == "stand still" or name.replace(" ", "_") in actions or f"left out: '{name}':" in result.stdout


def test_the_goal_facing_task_family_runs_the_whole_pipeline(warm_outputs: Path) -> None:
    """The README's worked example of a task family: one YAML file on the maze module."""
    result = run_grail("task=goal_facing", *QUICK, outputs=warm_outputs, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = [p for p in (warm_outputs / "runs").glob("*/*") if p.is_dir()]
    problem = (run_dir / "problems" / "maze001.pddl").read_text()
    assert "(:goal (and (at cell" in problem and "(facing " in problem.split("(:goal")[1]
    assert "4/4 solved by Fast Downward with validated plans" in result.stdout
