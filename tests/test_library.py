"""Beyond the paper's four actions: the holonomic robot's rule library, pruned for two task families."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from conftest import on_warm_store, run_grail

from grail.pddl.validate import parse_domain_text

pytestmark = pytest.mark.slow
# (figures=false: tests/test_presets.py runs both presets with their figures)
QUICK = ("task.n=10", "execution.mazes=1", "tracking.enabled=false", "symbols.candidates.policy=sample", "figures=false")


def _run(outputs: Path, *overrides: str) -> Path:
    result = run_grail(*overrides, *QUICK, outputs=outputs, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = [p for p in (outputs / "runs").glob("*/*") if p.is_dir()]
    return run_dir


@pytest.fixture(scope="module")
def library_runs(tmp_path_factory: pytest.TempPathFactory, warm_store: Path) -> tuple[Path, Path]:
    """Both presets, their holonomic robot's answers read from the warm store (nothing here is about LLM calls)."""
    forward, facing = (on_warm_store(warm_store, tmp_path_factory.mktemp(name)) for name in ("forward", "facing"))
    return _run(forward, "experiment=library_forward"), _run(facing, "experiment=library_facing")


def test_holonomic_robot_grounds_seven_symbols(library_runs: tuple[Path, Path]) -> None:
    run_dir, _ = library_runs
    symbols = json.loads((run_dir / "symbols.json").read_text())["symbols"]
    assert len(symbols) == 7
    meanings = {s["meaning"].split(",")[0] for s in symbols if not s["is_null"]}
    assert meanings == {f"{sign} {axis} body axis {kind} velocity" for sign in ("positive", "negative")
                        for axis, kind in (("x", "linear"), ("y", "linear"), ("z", "angular"))}
    names = " ".join(s["name"] for s in symbols)
    for word in ("forward", "backward", "turn left", "turn right"):
        assert word in names
    for side in ("left", "right"):  # the sideways motions, under whichever phrase the labels agree on
        assert names.replace(f"turn {side}", "").count(side) == 1, names
    config = (run_dir / "config.yaml").read_text()
    assert "robot: omni" in config


def test_library_domain_has_strafe_and_backward_and_solves_every_maze(library_runs: tuple[Path, Path]) -> None:
    run_dir, _ = library_runs
    actions = {a.name for a in parse_domain_text((run_dir / "domain.pddl").read_text()).actions}
    symbols = json.loads((run_dir / "symbols.json").read_text())["symbols"]
    assert actions == {s["identifier"] for s in symbols if not s["is_null"]}  # an action per moving symbol
    # six actions; each phrase ("move forward", "strafe left", "move left", ...) is the one the labels agree on
    assert len(actions) == 6 and {"move_backward", "turn_left", "turn_right"} < actions
    for side in ("left", "right"):
        assert len([a for a in actions if a.endswith(side) and a != f"turn_{side}"]) == 1, actions
    plans = pd.read_csv(run_dir / "plans.csv")
    assert len(plans) == 10 and plans["valid"].all()
    assert pd.read_csv(run_dir / "semantic_check.csv")["agree"].all()


def test_two_task_families_keep_different_rules(library_runs: tuple[Path, Path]) -> None:
    kept = []
    for run_dir in library_runs:
        analysis = run_dir / "analysis"
        pruned_domain = (analysis / "domain_pruned.pddl").read_text()
        rules = {a.name for a in parse_domain_text(pruned_domain).actions}
        assert rules and len(rules) < 6  # something was pruned
        summary = pd.read_csv(analysis / "before_after.csv", index_col=0)
        assert summary.loc["tasks solved", "after"] == summary.loc["tasks solved", "before"] == 10
        assert summary.loc["plans valid (validator)", "after"] == 10
        kept.append(rules)
    forward, facing = kept
    assert not ({"turn_left", "turn_right"} & forward)  # turns are redundant when the heading is free
    assert {"turn_left", "turn_right"} & facing  # a goal heading needs a turn
    assert forward != facing
