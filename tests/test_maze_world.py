"""Plans driven in PyBullet mazes, and the domain's meaning checked against the simulator."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from conftest import compose

from grail.errors import ConfigError
from grail.pddl.fast_downward import driver_path
from grail.tools.compose import drive, fast_downward
from grail.tasks.maze import Maze, generate_mazes, to_problem_pddl
from grail.pddl.validate import declared_constants
from grail.sim.maze_world import (
    agreement,
    build_maze,
    cell_of,
    execute_plan,
    heading_of,
    path_figure,
    plan_cells,
    semantic_check,
)
from grail.tasks.maze import cell_center, paths_grid_figure
from grail.sim.pybullet_sim import PyBulletWorld
from grail.symbols.grounding import MotorPrimitive

DOMAIN_TEXT = (Path(__file__).parent / "data" / "maze_domain.pddl").read_text()
ACTIONS = ["move", "turnleft", "turnright"]
# Like the grounded primitives: one 1 m cell at 0.15 m/s, a quarter turn at 0.785 rad/s.
MOVE = MotorPrimitive({"u": 0.15}, 6.67, "translation", "one cell (1 m)")
LEFT = MotorPrimitive({"wz": 0.785}, 2.0, "rotation", "a 90 degree turn")
RIGHT = MotorPrimitive({"wz": -0.785}, 2.0, "rotation", "a 90 degree turn")
PRIMITIVES = {"move": MOVE, "turnleft": LEFT, "turnright": RIGHT}


def test_grid_and_world_frames() -> None:
    assert cell_center((2, 3)) == (3.0, -2.0)
    assert cell_of(3.4, -1.6) == (2, 3) and cell_of(1.0, 1.0, cell_size_m=0.5) == (-2, 2)
    assert [heading_of(yaw) for yaw in (0.0, math.pi / 2, math.pi, -math.pi / 2, -math.pi, 0.7)] == [
        "right", "up", "left", "down", "left", "right"]


def test_maze_walls_leave_the_neighbouring_cells_free() -> None:
    maze = Maze(3, 3, frozenset({(0, 1), (1, 0), (1, 2), (2, 1)}), (1, 1), (0, 0))
    cfg = compose()  # a maze world as the execution stage builds it: the simulator's robot, execution's physics rate
    with PyBulletWorld(cfg.simulator.robot, room_size_m=12.0, physics_hz=cfg.execution.physics_hz) as world:
        walls = build_maze(world, maze, 1.0)
        assert len(walls) == 4 + 4  # one per blocked cell plus the boundary ring
        world.reset_pose(*cell_center((1, 1)), 0.3)  # boxed in on four sides, turned off-grid
        world.step(24)
        assert not world.in_collision_with(walls)


def test_semantic_check_agrees_for_the_reference_domain() -> None:
    table = semantic_check(DOMAIN_TEXT, PRIMITIVES, ACTIONS, drive())
    open_rows, walled = table[table["blocked_cell"] == ""], table[table["blocked_cell"] != ""]
    assert len(open_rows) == 12 and set(table["start_heading"]) == {"up", "right", "down", "left"}
    # move also runs once per heading into a blocked neighbour: the robot hits the wall, the domain forbids it
    assert set(walled["action"]) == {"move"} and len(walled) == 4 and walled["touched_wall"].all()
    assert set(walled["predicted_cell"]) == {"not applicable"}
    assert agreement(table) == {"move": 1.0, "turnleft": 1.0, "turnright": 1.0}
    up = table[(table["action"] == "move") & (table["start_heading"] == "up")].iloc[0]
    assert (up["start_cell"], up["predicted_cell"], up["observed_cell"]) == ("cell0202", "cell0102", "cell0102")


def test_semantic_check_catches_a_wrong_mapping() -> None:
    swapped = {**PRIMITIVES, "turnleft": RIGHT}
    table = semantic_check(DOMAIN_TEXT, swapped, ["turnleft"], drive())
    assert agreement(table) == {"turnleft": 0.0}
    row = table[table["start_heading"] == "up"].iloc[0]
    assert (row["predicted_heading"], row["observed_heading"]) == ("left", "right")


def test_semantic_check_reports_an_action_the_domain_forbids() -> None:
    never = DOMAIN_TEXT.replace("(open ?to))", "(open ?to) (blocked ?to))")  # move can never apply
    table = semantic_check(never, PRIMITIVES, ["move"], drive())
    open_rows = table[table["blocked_cell"] == ""]
    assert set(table["predicted_cell"]) == {"not applicable"} and not open_rows["agree"].any()
    assert agreement(table) == {"move": 0.5}  # forbidding the move is right only where the cell ahead is blocked


@pytest.fixture(scope="module")
def solved_6x6() -> tuple[Maze, tuple[str, ...]]:
    try:
        driver_path()
    except ConfigError as error:
        pytest.skip(str(error))
    maze = generate_mazes(6, 6, 6, 0.3, seed=0)[5]  # its plan has 12 steps, both turns among them
    problem = to_problem_pddl(maze, "simple_maze", "maze6", domain_constants=declared_constants(DOMAIN_TEXT))
    result = fast_downward(time_limit_s=20, workers=1).solve(DOMAIN_TEXT, problem)
    assert result.solved, result.error_text
    return maze, result.plan


def test_fast_downward_plan_drives_the_robot_to_the_goal(solved_6x6, tmp_path: Path) -> None:
    maze, plan = solved_6x6
    assert {"(turnleft)", "(turnright)"} <= set(plan)
    result = execute_plan(maze, plan, PRIMITIVES, drive(), correction=True)
    assert result.success and result.final_cell == maze.goal
    assert not result.entered_blocked and not result.touched_wall
    assert len(result.steps) == len(plan) and result.steps[-1]["cell"] == maze.goal
    assert result.cells_visited[0] == maze.start and result.cells_visited[-1] == maze.goal
    # the cells driven through are the ones the plan says, in order
    assert result.cells_visited == plan_cells(DOMAIN_TEXT, maze, plan)
    assert path_figure(maze, result, tmp_path / "path.png").stat().st_size > 0
    grid = paths_grid_figure([maze, maze], [result.cells_visited, []], tmp_path / "paths.png", ncols=5)
    assert grid.stat().st_size > 0


def test_a_move_into_a_wall_is_seen() -> None:
    maze = Maze(1, 3, frozenset({(0, 1)}), (0, 0), (0, 2), "right")
    result = execute_plan(maze, ["(move cell0101 cell0102 right)"], PRIMITIVES, drive(), correction=True)
    assert result.touched_wall and not result.success and result.final_cell == (0, 0)


def test_unknown_actions_and_uncommandable_channels_are_config_errors() -> None:
    maze = Maze(1, 3, frozenset(), (0, 0), (0, 2), "right")
    with pytest.raises(ConfigError, match="'fly'.*move, turnleft, turnright"):
        execute_plan(maze, ["(move cell0101 cell0102 right)", "(fly cell0102)"], PRIMITIVES, drive(), correction=True)
    climbing = {**PRIMITIVES, "move": MotorPrimitive({"u": 0.15, "w": 0.1}, 6.67, "combined", "one cell")}
    with pytest.raises(ConfigError, match="w=0.1"):
        execute_plan(maze, ["(move cell0101 cell0102 right)"], climbing, drive(), correction=True)
    with pytest.raises(ConfigError, match="sideways"):
        semantic_check(DOMAIN_TEXT, {"move": MotorPrimitive({"v": 0.15}, 6.67, "translation", "")}, ["move"], drive())


# An arc-only robot (actuation=arcs_only): forward at 0.15 m/s, quarter arcs of radius 1 m, never a turn in place.
ARCS = {"forward": MOVE, "veer": MotorPrimitive({"u": 0.15, "wz": 0.15}, 10.47, "combined", "a 90 degree arc")}


def test_the_correction_of_a_robot_with_no_turn_in_place_uses_only_its_own_motions() -> None:
    """Between steps the correction drives forward to a cell centre still ahead; it neither turns the robot in
    place (its heading stays where its arc left it) nor backs it up (a centre behind stays behind)."""
    maze = Maze(3, 3, frozenset(), (2, 0), (1, 1), "right")
    short_arc = {**ARCS, "veer": MotorPrimitive({"u": 0.15, "wz": 0.15}, 9.5, "combined", "")}  # 81.6 degrees
    arc_end = execute_plan(maze, ["(veer)"], short_arc, drive(), correction=True).steps[-1]
    assert arc_end["cell"] == (1, 1) and arc_end["yaw"] == pytest.approx(0.15 * 9.5, abs=0.03)
    squared = execute_plan(maze, ["(veer)"], {**short_arc, "spin": LEFT}, drive(), correction=True).steps[-1]
    assert squared["yaw"] == pytest.approx(math.pi / 2, abs=0.01)  # a robot that turns in place is squared up
    row = Maze(1, 3, frozenset(), (0, 0), (0, 1), "right")
    short = execute_plan(row, ["(forward)"], {**ARCS, "forward": MotorPrimitive({"u": 0.15}, 6.0, "translation", "")},
                         drive(), correction=True).steps[-1]
    assert short["x"] == pytest.approx(1.0, abs=0.01)  # 0.9 m driven, then forward to the centre
    long = execute_plan(row, ["(forward)"], {**ARCS, "forward": MotorPrimitive({"u": 0.15}, 7.3, "translation", "")},
                        drive(), correction=True).steps[-1]
    assert long["x"] == pytest.approx(1.095, abs=0.01)  # past the centre: no motion of its own takes it back
