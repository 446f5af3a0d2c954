"""The colour-maze task family (the paper's Sec. 6, Fig. 11): keep to cells of one colour.

A colour maze has a green start, a blue goal, red impassable edge cells and every other cell white
or black, with a white and a black start-goal path (both checked by search). Its problems use the
grid vocabulary of :mod:`grail.tasks.grid` with one colour fact per cell, e.g. ``(white cell0203)``
instead of the maze's ``(open c)``; the human-provided prompt text (``prompts/color_maze_info.txt``)
says which colour to keep to. The experiment that compares GRAIL's re-use with Q-learning is
:mod:`grail.experiments.color_maze`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from grail.config.bounds import bounded
from grail.errors import ConfigError, InputError
from grail.tasks.base import TaskFamily
from grail.tasks.grid import (DIRECTIONS, OFFSETS, Cell, cell_name, check_grid, draw_layouts, grid_problem,
                              resolve_min_distance, shortest_path)

COLOURS: tuple[str, ...] = ("white", "black", "green", "blue", "red")
START, GOAL, EDGE = "green", "blue", "red"
REQUIREMENTS: tuple[str, str] = ("white", "black")  # the original and the inverted requirement
COLOUR_RGB = {"white": "#ffffff", "black": "#202020", "green": "#2ca02c", "blue": "#1f77b4", "red": "#d62728"}


@dataclass(frozen=True)
class ColorMaze:
    """A grid of colours, row by row; the start is its one green cell, the goal its one blue cell."""

    colours: tuple[tuple[str, ...], ...]
    start_facing: str = "up"

    def __post_init__(self) -> None:
        object.__setattr__(self, "colours", tuple(tuple(row) for row in self.colours))
        if not self.colours or len({len(row) for row in self.colours}) != 1:
            raise InputError("a colour maze needs rows of equal, non-zero length")
        bad = sorted({c for row in self.colours for c in row} - set(COLOURS))
        if bad:
            raise InputError(f"colour {bad[0]!r} is not one of: {', '.join(COLOURS)}")
        for colour in (START, GOAL):
            n = sum(row.count(colour) for row in self.colours)
            if n != 1:
                raise InputError(f"a colour maze needs exactly one {colour} cell, this one has {n}")
        if self.start_facing not in DIRECTIONS:
            raise InputError(f"start_facing {self.start_facing!r} is not one of {', '.join(DIRECTIONS)}")

    @property
    def rows(self) -> int:
        return len(self.colours)

    @property
    def cols(self) -> int:
        return len(self.colours[0])

    def colour(self, cell: Cell) -> str:
        return self.colours[cell[0]][cell[1]]

    def cells_of(self, colour: str) -> frozenset[Cell]:
        return frozenset((r, c) for r, row in enumerate(self.colours) for c, value in enumerate(row) if value == colour)

    @property
    def start(self) -> Cell:
        return next(iter(self.cells_of(START)))

    @property
    def goal(self) -> Cell:
        return next(iter(self.cells_of(GOAL)))

    def path_length(self, keep_to: str) -> int | None:
        """Fewest moves from start to goal keeping to ``keep_to`` cells (breadth-first search); None if none."""
        path = shortest_path(self.start, self.goal, lambda cell: self.colour(cell) in (keep_to, START, GOAL),
                             self.rows, self.cols)
        return None if path is None else len(path) - 1

    def to_json(self) -> str:
        return json.dumps({"colours": [list(row) for row in self.colours], "start_facing": self.start_facing})


def color_maze_from_json(text: str) -> ColorMaze:
    """A colour maze from :meth:`ColorMaze.to_json` text."""
    try:
        data = json.loads(text)
        return ColorMaze(data["colours"], data["start_facing"])
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise InputError(f"colour maze JSON is malformed: {error}") from error


def generate_color_mazes(n: int, rows: int = 10, cols: int = 10, white_fraction: float = 0.5, seed: int = 0,
                         min_distance: int | None = None, max_attempts: int = 1000) -> list[ColorMaze]:
    """``n`` seeded colour mazes, each with a white and a black start-goal path (checked by search).

    The edge cells are red. Start and goal are inner cells at least ``min_distance`` apart
    (Manhattan; default half the inner span). A random shortest start-goal path is painted white, a
    shortest path avoiding it black (the layout is drawn again when there is none); every other
    inner cell is white with probability ``white_fraction``. Maze ``i`` has its own random stream.
    """
    if n < 1:
        raise ConfigError(f"task.n={n}: must be >= 1")
    check_grid(rows, cols, 4, "colour maze (edge included)")
    if not 0.0 < white_fraction < 1.0:
        raise ConfigError(f"task.white_fraction={white_fraction}: must be in (0, 1)")
    min_distance = resolve_min_distance(min_distance, (rows - 2) + (cols - 2) - 2, "task")
    inner = [(r, c) for r in range(1, rows - 1) for c in range(1, cols - 1)]

    def fill(rng, start: Cell, goal: Cell) -> ColorMaze | None:
        white = _random_shortest_path(start, goal, rng)
        free = set(inner) - set(white[1:-1])
        black = shortest_path(start, goal, free.__contains__, rows, cols, rng)
        if black is None:
            return None
        grid = [[EDGE] * cols for _ in range(rows)]
        for r, c in inner:
            grid[r][c] = "white" if rng.random() < white_fraction else "black"
        for colour, path in (("white", white), ("black", black)):
            for r, c in path:
                grid[r][c] = colour
        grid[start[0]][start[1]], grid[goal[0]][goal[1]] = START, GOAL
        maze = ColorMaze(grid, rng.choice(DIRECTIONS))
        return maze if all(maze.path_length(colour) is not None for colour in REQUIREMENTS) else None

    return draw_layouts("grail-color-maze", n, seed, inner, min_distance, max_attempts, fill,
                        f"no {rows}x{cols} colour maze with a white and a black path and start-goal distance "
                        f">= {min_distance} in {max_attempts} attempts; lower task.min_distance")


def _random_shortest_path(start: Cell, goal: Cell, rng) -> list[Cell]:
    """A uniformly shuffled staircase of row and column steps from start to goal."""
    dr, dc = goal[0] - start[0], goal[1] - start[1]
    steps = [(1 if dr > 0 else -1, 0)] * abs(dr) + [(0, 1 if dc > 0 else -1)] * abs(dc)
    rng.shuffle(steps)
    path = [start]
    for step in steps:
        path.append((path[-1][0] + step[0], path[-1][1] + step[1]))
    return path


def to_problem_pddl(maze: ColorMaze, domain_name: str, name: str, typed: bool = True,
                    domain_constants: Sequence[str] = ()) -> str:
    """The colour maze as a PDDL problem: the grid vocabulary with one colour fact per cell."""
    return grid_problem(name, domain_name, maze.rows, maze.cols, lambda cell: f"({maze.colour(cell)} {cell_name(cell)})",
                        maze.start, maze.start_facing, f"(at {cell_name(maze.goal)})", typed, domain_constants)


def off_colour(maze: ColorMaze, cells: Sequence[Cell], keep_to: str) -> list[Cell]:
    """The cells of a path that break "keep to ``keep_to`` cells" (start and goal excepted)."""
    return [cell for cell in cells if maze.colour(cell) not in (keep_to, START, GOAL)]


@dataclass
class ColorMazeTaskConfig:
    """The settings of ``task=color_maze`` (``conf/task/color_maze.yaml``)."""

    _target_: str
    n: int = bounded(ge=1, le=1000)  # mazes (and Q-learning runs): seed i draws maze i and agent i
    rows: int = bounded(ge=4, le=99)  # including the red edge
    cols: int = bounded(ge=4, le=99)
    white_fraction: float = bounded(gt=0, lt=1)  # share of the free cells off the two guaranteed paths
    min_distance: Optional[int] = bounded(ge=1)  # start-goal Manhattan distance; null = half the inner span
    seed: int = bounded(ge=0)
    human_info: str = bounded(non_empty=True)  # the only part of the domain prompt that differs from the maze
    domain_name: str = bounded(non_empty=True)


class ColorMazeTask(TaskFamily):
    """Random colour mazes (``task=color_maze``): keep to white cells (then, inverted, to black ones)."""

    schema = ColorMazeTaskConfig
    problem_prefix = "color"

    def __init__(self, n: int, rows: int, cols: int, white_fraction: float, min_distance: int | None, seed: int,
                 human_info: str, domain_name: str) -> None:
        self.n, self.rows, self.cols, self.white_fraction = n, rows, cols, white_fraction
        self.min_distance, self.seed, self.human_info, self.domain_name = min_distance, seed, human_info, domain_name

    def _draw(self) -> list[ColorMaze]:
        return generate_color_mazes(self.n, self.rows, self.cols, self.white_fraction, self.seed, self.min_distance)

    def task_names(self, n: int | None = None) -> list[str]:
        return [f"color{i:02d}" for i in range(len(self.instances) if n is None else n)]

    def training_instances(self, n: int) -> list[ColorMaze]:
        return generate_color_mazes(n, 6, 6, self.white_fraction, -(self.seed + 1))

    def problem(self, instance: ColorMaze, name: str, typed: bool, constants: Sequence[str]) -> str:
        return to_problem_pddl(instance, self.domain_name, name, typed, constants)

    def instance_json(self, instance: ColorMaze) -> str:
        return instance.to_json()

    def no_plan_feedback(self) -> str:
        return ("Fast Downward found no plan for any of the colour-maze problems, although each has a path from "
                "the green start to the blue goal through cells of the colour to keep to; the actions' "
                "preconditions or effects are wrong.")

    def figure(self, instances: Sequence[ColorMaze], paths: Sequence[Sequence[Cell]], path: Path) -> Path:
        return mazes_figure(instances, paths, [[] for _ in instances], path)


# -- figures ----------------------------------------------------------------------------------


def draw_color_maze(ax, maze: ColorMaze, cells: Sequence[Cell], title: str, line: str = "tab:orange") -> None:
    """The maze in its colours (row 0 at the top) with a path through the cell centres."""
    from matplotlib.colors import ListedColormap

    index = {colour: i for i, colour in enumerate(COLOURS)}
    grid = [[index[c] for c in row] for row in maze.colours]
    ax.imshow(grid, cmap=ListedColormap([COLOUR_RGB[c] for c in COLOURS]), vmin=0, vmax=len(COLOURS) - 1)
    for k in range(maze.cols + 1):
        ax.axvline(k - 0.5, color="#888888", lw=0.4)
    for k in range(maze.rows + 1):
        ax.axhline(k - 0.5, color="#888888", lw=0.4)
    if cells:
        ax.plot([c for _, c in cells], [r for r, _ in cells], color=line, lw=2.2, marker="o", ms=3)
    dr, dc = OFFSETS[maze.start_facing]
    ax.annotate("", xy=(maze.start[1] + 0.4 * dc, maze.start[0] + 0.4 * dr), xytext=(maze.start[1], maze.start[0]),
                arrowprops={"arrowstyle": "->", "color": "white", "lw": 1.5})
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def mazes_figure(mazes: Sequence[ColorMaze], white_cells: Sequence[Sequence[Cell]], black_cells: Sequence[Sequence[Cell]],
                 path: Path, ncols: int = 5) -> Path:
    """Every colour maze with GRAIL's white plan (orange) and its inverted black plan (magenta)."""
    from matplotlib.figure import Figure

    from grail.report.figures import save_figure

    ncols = min(ncols, len(mazes))
    nrows = -(-len(mazes) // ncols)
    fig = Figure(figsize=(2.8 * ncols, 2.9 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax in axes.flat[len(mazes):]:
        ax.set_axis_off()
    for i, (ax, maze) in enumerate(zip(axes.flat, mazes)):
        draw_color_maze(ax, maze, white_cells[i], f"maze {i}: white (orange), black (magenta)")
        if black_cells[i]:
            ax.plot([c for _, c in black_cells[i]], [r for r, _ in black_cells[i]], color="magenta", lw=2.2,
                    marker="o", ms=3)
        ax.title.set_fontsize(7)
    return save_figure(fig, path)
