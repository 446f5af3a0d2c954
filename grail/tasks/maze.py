"""The open/blocked maze task family (the paper's Sec. 5), and the goal-facing family built on it.

Random rows x cols grids with blocked cells, a start cell and heading and a goal cell, in the
fixed grid vocabulary of :mod:`grail.tasks.grid`: init ``(open c)`` or ``(blocked c)`` for every
cell, adjacency for every in-grid neighbour pair (open and blocked alike), ``(at start)``,
``(facing dir)``; goal ``(at goal)``, or ``(and (at goal) (facing dir))`` when the family asks
for a heading at the goal (``goal_facing: true``, :file:`conf/task/goal_facing.yaml`).
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional

from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.errors import ConfigError, InputError
from grail.tasks.base import TaskFamily
from grail.tasks.grid import (DIRECTIONS, MAX_SIDE, OFFSETS, Cell, cell_name, check_grid, draw_layouts,  # noqa: F401
                              grid_problem, neighbours, parse_cell_name, resolve_min_distance, shortest_path)


@dataclass(frozen=True)
class Maze:
    """A rows x cols grid with blocked cells, a start cell and heading, and a goal cell."""

    rows: int
    cols: int
    blocked: frozenset[Cell]
    start: Cell
    goal: Cell
    start_facing: str = "up"
    goal_facing: str | None = None  # a second task family: the goal must be reached facing this way

    def __post_init__(self) -> None:
        if not (1 <= self.rows <= MAX_SIDE and 1 <= self.cols <= MAX_SIDE):
            raise InputError(f"maze size {self.rows}x{self.cols} is outside 1..{MAX_SIDE} per side")
        object.__setattr__(self, "blocked", frozenset(tuple(cell) for cell in self.blocked))
        object.__setattr__(self, "start", tuple(self.start))
        object.__setattr__(self, "goal", tuple(self.goal))
        for cell in self.blocked:
            if not self.in_grid(cell):
                raise InputError(f"blocked cell {cell} is outside the {self.rows}x{self.cols} grid")
        for label, cell in (("start", self.start), ("goal", self.goal)):
            if not self.in_grid(cell):
                raise InputError(f"{label} cell {cell} is outside the {self.rows}x{self.cols} grid")
            if cell in self.blocked:
                raise InputError(f"{label} cell {cell} is blocked")
        if self.start == self.goal:
            raise InputError(f"start and goal are the same cell {self.start}")
        if self.start_facing not in DIRECTIONS:
            raise InputError(f"start_facing {self.start_facing!r} is not one of {DIRECTIONS}")
        if self.goal_facing is not None and self.goal_facing not in DIRECTIONS:
            raise InputError(f"goal_facing {self.goal_facing!r} is not one of {DIRECTIONS}")

    def in_grid(self, cell: Cell) -> bool:
        """True when the cell lies inside the grid."""
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def is_open(self, cell: Cell) -> bool:
        """True when the cell is inside the grid and not blocked."""
        return self.in_grid(cell) and cell not in self.blocked

    def cells(self) -> Iterator[Cell]:
        """Every cell, row by row."""
        for r in range(self.rows):
            for c in range(self.cols):
                yield (r, c)

    def neighbours(self, cell: Cell) -> Iterator[tuple[str, Cell]]:
        """(direction, cell) for every in-grid neighbour, open or blocked."""
        return neighbours(cell, self.rows, self.cols)


def shortest_path_length(maze: Maze) -> int | None:
    """Fewest moves from start to goal through open cells, ignoring turns; None when cut off."""
    path = shortest_path(maze.start, maze.goal, maze.is_open, maze.rows, maze.cols)
    return None if path is None else len(path) - 1


def generate_mazes(
    n: int = 25,
    rows: int = 10,
    cols: int = 10,
    blocked_fraction: float = 0.3,
    seed: int = 0,
    *,
    min_distance: int | None = None,
    max_attempts: int = 1000,
    goal_facing: bool = False,
    moves: Sequence[Move] | None = None,
) -> list[Maze]:
    """``n`` seeded random mazes, each with a start-goal path checked by breadth-first search.

    Each maze draws from its own random stream (seeded by ``seed`` and its index), so the first
    k mazes are the same whatever ``n`` is. Exactly ``round(blocked_fraction * rows * cols)``
    cells are blocked (never the start or goal); start and goal are at least ``min_distance``
    apart in Manhattan distance (default: half the grid's diameter, ``(rows + cols - 2) // 2``;
    ``rows + cols - 2`` forces opposite corners). A layout without a path is drawn again.
    ``goal_facing`` also draws a heading the robot must have at the goal (drawn after the
    layout, so the layouts are the same either way). With ``moves`` (the robot's own, e.g. a robot
    that turns only while driving) a maze they cannot solve is drawn again too.
    """
    if n < 0:
        raise ConfigError(f"number of mazes must be >= 0, got {n}")
    check_grid(rows, cols, 1, "maze")
    if rows * cols < 2:
        raise ConfigError(f"maze size {rows}x{cols} must have >= 2 cells")
    if not 0.0 <= blocked_fraction < 1.0:
        raise ConfigError(f"blocked_fraction must be in [0, 1), got {blocked_fraction}")
    min_distance = resolve_min_distance(min_distance, rows + cols - 2, "maze")
    n_blocked = min(round(blocked_fraction * rows * cols), rows * cols - 2)
    cells = [(r, c) for r in range(rows) for c in range(cols)]

    def fill(rng, start: Cell, goal: Cell) -> Maze | None:
        others = [cell for cell in cells if cell != start and cell != goal]
        maze = Maze(rows, cols, frozenset(rng.sample(others, n_blocked)), start, goal, rng.choice(DIRECTIONS))
        if shortest_path_length(maze) is None:
            return None
        if goal_facing:
            opposite = DIRECTIONS[(DIRECTIONS.index(maze.start_facing) + 2) % 4]
            maze = replace(maze, goal_facing=opposite if rng.random() < 0.5 else rng.choice(DIRECTIONS))
        return maze if moves is None or fewest_steps(maze, moves) is not None else None

    return draw_layouts("grail-maze", n, seed, cells, min_distance, max_attempts, fill,
                        f"no solvable {rows}x{cols} maze with {n_blocked} blocked cells and start-goal distance "
                        f">= {min_distance} in {max_attempts} attempts; lower blocked_fraction or min_distance")


def to_problem_pddl(
    maze: Maze,
    domain_name: str,
    name: str,
    typed: bool = True,
    domain_constants: Collection[str] = (),
) -> str:
    """The maze as a PDDL problem in the fixed vocabulary (see :func:`grail.tasks.grid.grid_problem`)."""
    goal = f"(at {cell_name(maze.goal)})"
    if maze.goal_facing is not None:
        goal = f"(and {goal} (facing {maze.goal_facing}))"
    return grid_problem(name, domain_name, maze.rows, maze.cols,
                        lambda cell: f"({'blocked' if cell in maze.blocked else 'open'} {cell_name(cell)})",
                        maze.start, maze.start_facing, goal, typed, domain_constants)


def maze_to_json(maze: Maze) -> str:
    """The maze as JSON text (0-based [row, col] pairs, blocked cells sorted)."""
    return json.dumps(
        {
            "rows": maze.rows,
            "cols": maze.cols,
            "blocked": [list(cell) for cell in sorted(maze.blocked)],
            "start": list(maze.start),
            "goal": list(maze.goal),
            "start_facing": maze.start_facing,
            "goal_facing": maze.goal_facing,
        }
    )


def maze_from_json(text: str | Path) -> Maze:
    """A maze from the JSON text written by :func:`maze_to_json` (or from a file holding it)."""
    if isinstance(text, Path):
        try:
            text = text.read_text()
        except OSError as error:
            raise InputError(f"cannot read maze file {text}: {error}") from error
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(f"maze JSON does not parse: {error}") from error
    if not isinstance(data, dict):
        raise InputError(f"maze JSON must be an object, got {type(data).__name__}")
    missing = {"rows", "cols", "blocked", "start", "goal", "start_facing"} - data.keys()
    if missing:
        raise InputError(f"maze JSON lacks the field(s) {sorted(missing)}")
    try:
        return Maze(
            rows=int(data["rows"]),
            cols=int(data["cols"]),
            blocked=frozenset(_as_cell(cell) for cell in data["blocked"]),
            start=_as_cell(data["start"]),
            goal=_as_cell(data["goal"]),
            start_facing=str(data["start_facing"]),
            goal_facing=None if data.get("goal_facing") is None else str(data["goal_facing"]),
        )
    except (TypeError, ValueError) as error:
        raise InputError(f"maze JSON has a malformed value: {error}") from error


def _as_cell(value: object) -> Cell:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(f"a cell must be a [row, col] pair, got {value!r}")
    return (int(value[0]), int(value[1]))


# -- the reference solver: the fewest steps the robot's own moves allow, independent of any PDDL ------


@dataclass(frozen=True)
class Move:
    """What one of the robot's actions does from one heading: the cells it passes through (offsets from
    its cell, in order; the last is where it ends; empty when it stays) and the heading it ends with."""

    action: str
    heading: str
    path: tuple[Cell, ...]
    facing: str


def fewest_steps(maze: Maze, moves: Sequence[Move]) -> int | None:
    """The fewest actions from the start (cell and heading) to the goal (with its heading, when the maze
    asks for one), by breadth-first search over (cell, heading); None when no sequence of moves gets there.

    A move applies when every cell on its path is open: the robot cannot enter a blocked cell or leave
    the grid, and nothing it does opens or closes a cell. The moves are the robot's (what the simulator
    observed, or the primitives' own motion), so no PDDL domain enters the count.
    """
    by_heading: dict[str, list[Move]] = {}
    for move in moves:
        if move.path or move.facing != move.heading:  # a move that changes nothing never shortens a plan
            by_heading.setdefault(move.heading, []).append(move)
    start = (maze.start, maze.start_facing)
    depth = {start: 0}
    queue = [start]
    for cell, heading in queue:  # (the list grows as it is read: a FIFO queue)
        if cell == maze.goal and maze.goal_facing in (None, heading):
            return depth[cell, heading]
        for move in by_heading.get(heading, ()):
            passed = [(cell[0] + dr, cell[1] + dc) for dr, dc in move.path]
            if all(maze.is_open(other) for other in passed):
                state = (passed[-1] if passed else cell, move.facing)
                if state not in depth:
                    depth[state] = depth[cell, heading] + 1
                    queue.append(state)
    return None


@dataclass
class MazeTaskConfig:
    """The settings of ``task=maze`` (``conf/task/maze.yaml``)."""

    _target_: str
    n: int = bounded(ge=1, le=10000)
    rows: int = bounded(ge=2, le=99)
    cols: int = bounded(ge=2, le=99)
    blocked_fraction: float = bounded(ge=0, lt=0.9)
    min_distance: Optional[int] = bounded(ge=1)  # start-goal Manhattan distance; null = half the span
    goal_facing: bool = MISSING  # the goal must also be reached facing a given way
    seed: int = bounded(ge=0)
    human_info: str = bounded(non_empty=True)  # the human-provided part of the domain prompt (Fig. 5D, blue)
    domain_name: str = bounded(non_empty=True)
    training_size: int = bounded(ge=3, le=20)  # the generalized planner's training mazes are n x n
    training_blocked_fraction: float = bounded(ge=0, lt=0.9)


class MazeTask(TaskFamily):
    """Random open/blocked mazes (``task=maze``), optionally with a heading at the goal (``task=goal_facing``).

    The training instances of the generalized planner are ``training_size`` squares drawn from the
    stream of seed ``-(seed + 1)``: evaluation seeds are >= 0, so no evaluation maze is among them.
    """

    schema = MazeTaskConfig
    drivable = True
    problem_prefix = "maze"

    def __init__(self, n: int, rows: int, cols: int, blocked_fraction: float, min_distance: int | None,
                 goal_facing: bool, seed: int, human_info: str, domain_name: str, training_size: int,
                 training_blocked_fraction: float) -> None:
        self.n, self.rows, self.cols, self.blocked_fraction = n, rows, cols, blocked_fraction
        self.min_distance, self.goal_facing, self.seed = min_distance, goal_facing, seed
        self.human_info, self.domain_name = human_info, domain_name
        self.training_size, self.training_blocked_fraction = training_size, training_blocked_fraction

    moves: Sequence[Move] | None = None  # the robot's own moves, when every maze must be solvable by them

    def fitted(self, moves: Sequence[Move]) -> "MazeTask":
        """The same family with every maze (evaluation and training) one the robot's ``moves`` solve: for a
        robot whose moves do not reach every open cell from every heading (no turn in place)."""
        task = copy.copy(self)
        task.__dict__.pop("instances", None)
        task.__dict__.pop("_problems", None)
        task.moves = tuple(moves)
        return task

    def _draw(self) -> list[Maze]:
        return generate_mazes(self.n, self.rows, self.cols, self.blocked_fraction, self.seed,
                              min_distance=self.min_distance, goal_facing=self.goal_facing, moves=self.moves)

    def training_instances(self, n: int) -> list[Maze]:
        return generate_mazes(n, self.training_size, self.training_size, self.training_blocked_fraction,
                              seed=-(self.seed + 1), goal_facing=self.goal_facing, moves=self.moves)

    def problem(self, instance: Maze, name: str, typed: bool, constants: Sequence[str]) -> str:
        return to_problem_pddl(instance, self.domain_name, name, typed, constants)

    def instance_json(self, instance: Maze) -> str:
        return maze_to_json(instance)

    def no_plan_feedback(self) -> str:
        facing = " and then turn to the required heading" if self.goal_facing else ""
        return ("Fast Downward found no plan for any of the maze problems, although each has a path from the "
                f"start to the goal through open cells{facing}; the actions' preconditions or effects are wrong.")

    def figure(self, instances: Sequence[Maze], paths: Sequence[Sequence[Cell]], path: Path) -> Path:
        return paths_grid_figure(instances, paths, path)

    def reference_lengths(self, moves: Sequence[Move]) -> list[int | None]:
        """Per evaluation maze, the fewest steps the robot's ``moves`` allow (:func:`fewest_steps`)."""
        return [fewest_steps(maze, moves) for maze in self.instances]


# -- figures ----------------------------------------------------------------------------------


def cell_center(cell: Cell, cell_size_m: float = 1.0) -> tuple[float, float]:
    """World (x, y) of a cell's centre: column along +x, row along -y."""
    return (cell[1] * cell_size_m, -cell[0] * cell_size_m)


# How a maze looks in every figure of one (Fig. 6C's driven path, Fig. 6D's grid of mazes).
BLOCKED_COLOR, GRID_COLOR = "#333333", "#bbbbbb"
START_STYLE = {"marker": "s", "color": "tab:green", "ms": 8, "ls": "none", "label": "start"}
GOAL_STYLE = {"marker": "*", "color": "tab:blue", "ms": 12, "ls": "none", "label": "goal"}


def maze_legend_handles(ax) -> list:
    """The legend entries of a maze figure: what ``ax`` drew with a label, and the blocked cells (an image has none)."""
    from matplotlib.patches import Patch

    return ax.get_legend_handles_labels()[0] + [Patch(facecolor=BLOCKED_COLOR, label="blocked cell")]


def draw_maze(ax, maze: Maze, cell_size_m: float = 1.0) -> None:
    """The grid in world coordinates (row 0 at the top), blocked cells dark, start and goal marked."""
    from matplotlib.colors import ListedColormap

    grid = [[1 if (r, c) in maze.blocked else 0 for c in range(maze.cols)] for r in range(maze.rows)]
    half = cell_size_m / 2
    extent = (-half, (maze.cols - 0.5) * cell_size_m, -(maze.rows - 0.5) * cell_size_m, half)
    ax.imshow(grid, cmap=ListedColormap(["white", BLOCKED_COLOR]), vmin=0, vmax=1, extent=extent, origin="upper")
    # the grid lines as two collections, not a line each: a figure of 25 mazes draws ~10x faster
    ax.vlines([(c - 0.5) * cell_size_m for c in range(maze.cols + 1)], extent[2], extent[3], color=GRID_COLOR, lw=0.5)
    ax.hlines([-(r - 0.5) * cell_size_m for r in range(maze.rows + 1)], extent[0], extent[1], color=GRID_COLOR, lw=0.5)
    ax.plot(*cell_center(maze.start, cell_size_m), **START_STYLE)
    ax.plot(*cell_center(maze.goal, cell_size_m), **GOAL_STYLE)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def paths_grid_figure(mazes: Sequence[Maze], plans_cells: Sequence[Sequence[Cell]], path: Path, ncols: int = 5) -> Path:
    """Fig. 6D: the N mazes side by side, each with its plan's path through the cell centres.

    ``plans_cells`` holds one cell sequence per maze (empty for a maze without a plan: only the
    maze is drawn). Every maze is drawn in one set of axes, each at its own offset, with one image,
    one collection of grid lines and one of frames: 25 axes of their own made this figure most of a
    run's figure work (0.83 s of CPU, against 0.3 s drawn this way).
    """
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    from grail.report.figures import save_figure

    if len(mazes) != len(plans_cells):
        raise InputError(f"{len(mazes)} mazes but {len(plans_cells)} cell sequences")
    if ncols < 1:
        raise ConfigError(f"ncols={ncols!r}: must be >= 1")
    ncols = max(1, min(ncols, len(mazes)))
    nrows = max(1, math.ceil(len(mazes) / ncols))
    rows, cols = max(m.rows for m in mazes), max(m.cols for m in mazes)
    gap, title = max(1, cols // 8), max(1, rows // 8)  # whole cells between mazes, and above each for its title
    slot_w, slot_h = cols + gap, rows + gap + title
    # one image of every maze: 0 open, 1 blocked, NaN (not drawn) between them; cell (r, c) of maze i
    # is the unit square centred on (left_i + c, top_i - r), as draw_maze puts it at its own origin
    grid = np.full((nrows * slot_h, ncols * slot_w), np.nan)
    grid_lines, frames, starts, goals, plan_x, plan_y = [], [], [], [], [], []
    fig = Figure(figsize=(2.3 * ncols, 2.4 * nrows))
    ax = fig.subplots()
    for index, maze in enumerate(mazes):
        row, col = divmod(index, ncols)
        left, top = col * slot_w, -(row * slot_h + title)  # the centre of the maze's cell (0, 0)
        top_row, left_col = row * slot_h + title, col * slot_w  # where that cell is in the image
        for r in range(maze.rows):
            for c in range(maze.cols):
                grid[top_row + r, left_col + c] = 1.0 if (r, c) in maze.blocked else 0.0
        x0, x1, y0, y1 = left - 0.5, left + maze.cols - 0.5, top - maze.rows + 0.5, top + 0.5
        grid_lines += [[(x, y0), (x, y1)] for x in np.arange(x0 + 1, x1)]
        grid_lines += [[(x0, y), (x1, y)] for y in np.arange(y0 + 1, y1)]
        frames += [[(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]]
        starts.append((left + maze.start[1], top - maze.start[0]))
        goals.append((left + maze.goal[1], top - maze.goal[0]))
        cells = list(plans_cells[index])
        for cell in cells:
            plan_x.append(left + cell[1])
            plan_y.append(top - cell[0])
        plan_x.append(np.nan)  # one line for every plan, broken between mazes
        plan_y.append(np.nan)
        ax.text((x0 + x1) / 2, y1 + 0.25, f"maze {index + 1}" + ("" if cells else " (no plan)"), fontsize=8,
                ha="center", va="bottom")
    height, width = grid.shape
    cmap = ListedColormap(["white", BLOCKED_COLOR]).with_extremes(bad=(0, 0, 0, 0))
    ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=0, vmax=1, interpolation="nearest",
              extent=(-0.5, width - 0.5, -(height - 0.5), 0.5), origin="upper")
    ax.add_collection(LineCollection(grid_lines, colors=GRID_COLOR, linewidths=0.5))
    ax.add_collection(LineCollection(frames, colors="black", linewidths=0.8))
    ax.plot(*zip(*starts), **START_STYLE)
    ax.plot(*zip(*goals), **GOAL_STYLE)
    if any(plans_cells):
        ax.plot(plan_x, plan_y, color="tab:red", lw=1.2, label="plan (cell centres)")
    ax.set_xlim(-0.5 - gap / 2, ncols * slot_w - gap / 2 - 0.5)
    ax.set_ylim(-(nrows * slot_h) + gap / 2 + 0.5, 0.5)
    ax.set_aspect("equal")
    ax.set_axis_off()
    handles = maze_legend_handles(ax)
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    return save_figure(fig, path, rect=(0, 0.06, 1, 1))
