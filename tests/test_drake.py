"""The Drake backend (simulator=drake): same robot, same table, same symbols, same maze driving as PyBullet."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import REPO, on_warm_store, run_grail
from test_maze_world import DOMAIN_TEXT, PRIMITIVES
from test_sim import default_actuation, simulator

from grail.errors import ConfigError
from grail.pddl.fast_downward import driver_path
from grail.tools.compose import drive, fast_downward
from grail.tasks.maze import Maze, generate_mazes, to_problem_pddl
from grail.pddl.validate import declared_constants
from grail.sim.actuation import ActuationSequence
from grail.sim.drake_sim import DRAKE_MODELS
from grail.sim.maze_world import agreement, execute_plan, plan_cells, semantic_check
from grail.sim.world import MODELS_DIR, ROBOTS
from grail.trajectory import COLUMNS, EVAL_COLUMN

needs_drake = pytest.mark.drake


# -- the model ------------------------------------------------------------------------------


def _model(path: Path) -> dict[str, object]:
    """Masses, inertias, collision shapes and joints of a URDF: what the physics depends on."""
    root = ET.parse(path).getroot()
    links = {}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        shapes = [(g.tag, dict(g.attrib)) for c in link.iter("collision") for g in c.find("geometry")]
        links[link.get("name")] = (inertial.find("mass").get("value"), dict(inertial.find("inertia").attrib), shapes)
    joints = {j.get("name"): (j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
                              dict(j.find("origin").attrib), j.find("axis").attrib if j.find("axis") is not None else None)
              for j in root.iter("joint")}
    return {"links": links, "joints": joints}


def test_the_drake_model_is_the_pybullet_robot() -> None:
    drake_file = MODELS_DIR / DRAKE_MODELS["diffdrive"]
    assert _model(drake_file) == _model(MODELS_DIR / ROBOTS["diffdrive"].urdf)


# -- the table ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tables() -> tuple[pd.DataFrame, pd.DataFrame]:
    actuation = default_actuation()
    drake = simulator("simulator=drake", "simulator.noise_std=0.0").run(actuation)
    bullet = simulator("simulator.noise_std=0.0").run(actuation)
    return drake, bullet


@needs_drake
def test_drake_logs_the_same_13_values_at_the_same_rate(tables: tuple[pd.DataFrame, pd.DataFrame]) -> None:
    drake, bullet = tables
    assert list(drake.columns) == [*COLUMNS, EVAL_COLUMN] and len(drake) == 1500
    assert np.allclose(drake["t"], bullet["t"]) and list(drake[EVAL_COLUMN]) == list(bullet[EVAL_COLUMN])
    # the same motion: the poses of the two engines agree to a few millimetres and milliradians
    for column, tol in (("x", 0.01), ("y", 0.01), ("z", 0.001), ("yaw", 0.01), ("roll", 0.001), ("pitch", 0.001)):
        assert np.abs(drake[column] - bullet[column]).max() < tol, column


@needs_drake
def test_drake_velocities_follow_the_commands_in_the_body_frame(tables: tuple[pd.DataFrame, pd.DataFrame]) -> None:
    drake, _ = tables
    segment = (drake[EVAL_COLUMN] != drake[EVAL_COLUMN].shift()).cumsum()
    steady = drake[drake.groupby(segment).cumcount() >= 2]
    want = {"forward": (0.15, 0.0), "left": (0.0, math.pi / 4), "right": (0.0, -math.pi / 4), "still": (0.0, 0.0)}
    for action, (u, wz) in want.items():
        rows = steady[steady[EVAL_COLUMN] == action]
        assert np.abs(rows["u"] - u).max() < 0.005 and np.abs(rows["wz"] - wz).max() < 0.01, action
        assert np.abs(rows[["v", "w", "wx", "wy"]].to_numpy()).max() < 0.01, action


@needs_drake
def test_drake_noise_is_seeded() -> None:
    short = ActuationSequence([{"action": "go", "duration_s": 0.5}], {"go": {"u": 0.1}})
    a, b = (simulator("simulator=drake", "seed=3").run(short) for _ in range(2))
    c = simulator("simulator=drake", "seed=4").run(short)
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a["u"], c["u"]) and np.allclose(a["u"], c["u"], atol=0.2)


@needs_drake
def test_a_box_after_the_simulation_started_is_refused() -> None:
    with simulator("simulator=drake", "simulator.room_size_m=5.0").world() as world:
        world.add_box((1.0, 0.0), (0.2, 0.2, 0.2))
        world.step(1)
        with pytest.raises(RuntimeError, match="add every box first"):
            world.add_box((2.0, 0.0), (0.2, 0.2, 0.2))


def test_without_pydrake_the_error_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pydrake", None)
    monkeypatch.setitem(sys.modules, "pydrake.all", None)
    with pytest.raises(ConfigError, match=r"simulator=drake: pydrake is not installed.*pip install -e '\.\[drake\]'"):
        simulator("simulator=drake")


def test_the_command_line_names_the_extra_when_pydrake_is_missing(tmp_path: Path) -> None:
    code = ("import sys; sys.modules['pydrake'] = None; sys.modules['pydrake.all'] = None; "
            f"sys.argv = ['grail', 'paths.outputs={tmp_path / 'outputs'}', 'simulator=drake']; "
            "from grail.commands.cli import main; main()")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    assert result.stderr.strip().splitlines() == [
        "grail: error: simulator=drake: pydrake is not installed; install the Drake extra with pip install -e '.[drake]'"]
    assert not (tmp_path / "outputs" / "runs").exists()


# -- plans driven in a Drake maze -----------------------------------------------------------


@pytest.fixture(scope="module")
def solved_6x6() -> tuple[Maze, tuple[str, ...]]:
    try:
        driver_path()
    except ConfigError as error:
        pytest.skip(str(error))
    maze = generate_mazes(6, 6, 6, 0.3, seed=0)[5]  # 12 steps, both turns among them
    problem = to_problem_pddl(maze, "simple_maze", "maze6", domain_constants=declared_constants(DOMAIN_TEXT))
    result = fast_downward(time_limit_s=20, workers=1).solve(DOMAIN_TEXT, problem)
    assert result.solved, result.error_text
    return maze, result.plan


@needs_drake
def test_a_fast_downward_plan_drives_the_drake_robot_to_the_goal(solved_6x6) -> None:
    maze, plan = solved_6x6
    result = execute_plan(maze, plan, PRIMITIVES, drive("simulator=drake"), correction=True)
    assert result.backend == "Drake"
    assert result.success and result.final_cell == maze.goal
    assert not result.entered_blocked and not result.touched_wall
    assert result.cells_visited == plan_cells(DOMAIN_TEXT, maze, plan)


@needs_drake
def test_a_move_into_a_wall_is_seen_in_drake() -> None:
    maze = Maze(1, 3, frozenset({(0, 1)}), (0, 0), (0, 2), "right")
    result = execute_plan(maze, ["(move cell0101 cell0102 right)"], PRIMITIVES, drive("simulator=drake"),
                          correction=True)
    assert result.touched_wall and not result.success and result.final_cell == (0, 0)


@needs_drake
def test_semantic_check_in_drake_agrees_and_catches_a_swap() -> None:
    assert agreement(semantic_check(DOMAIN_TEXT, PRIMITIVES, ["move", "turnleft", "turnright"],
                                    drive("simulator=drake"))) == {"move": 1.0, "turnleft": 1.0, "turnright": 1.0}
    swapped = {**PRIMITIVES, "turnleft": PRIMITIVES["turnright"]}
    assert agreement(semantic_check(DOMAIN_TEXT, swapped, ["turnleft"], drive("simulator=drake"))) == {"turnleft": 0.0}


# -- the symbol stage on both backends --------------------------------------------------------


@pytest.mark.slow
@needs_drake
def test_both_backends_give_the_same_four_symbols(tmp_path: Path, warm_store: Path) -> None:
    on_warm_store(warm_store, tmp_path / "pybullet")  # PyBullet's answers are there (the test is about the symbols)

    def symbols(simulator: str) -> tuple[list[dict], str]:
        outputs = tmp_path / simulator
        result = run_grail(f"simulator={simulator}", "experiment=symbols_only", "symbols.candidates.policy=sample",
                           "tracking.enabled=false", "figures=false", outputs=outputs)
        assert result.returncode == 0, result.stderr[-3000:]
        (path,) = outputs.glob("runs/*/*/symbols.json")
        return json.loads(path.read_text())["symbols"], result.stdout

    with ThreadPoolExecutor(2) as pool:  # the two runs in parallel
        (bullet, bullet_out), (drake, drake_out) = pool.map(symbols, ["pybullet", "drake"])
    assert "clusters: 4" in bullet_out and "clusters: 4" in drake_out
    assert len(bullet) == len(drake) == 4
    assert sorted(s["name"] for s in drake) == ["move forward", "stand still", "turn left", "turn right"]
    by_name = {s["name"]: s for s in bullet}
    for symbol in drake:
        twin = by_name[symbol["name"]]
        assert (symbol["meaning"], symbol["is_null"]) == (twin["meaning"], twin["is_null"])
        assert symbol["primitive"]["step"] == twin["primitive"]["step"]
        assert symbol["primitive"]["duration_s"] == pytest.approx(twin["primitive"]["duration_s"], abs=0.05)
