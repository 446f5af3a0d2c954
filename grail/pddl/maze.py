"""Random grid mazes and their PDDL problems, in the fixed vocabulary of the domain prompt.

The vocabulary is human-provided information (the paper's Fig. 5D, blue part): the LLM-written
domain and these generated problems must agree on it, so it is spelled out once here:

- objects ``cellRRCC`` (1-based row and column, two digits each, e.g. ``cell0101``) of type
  ``cell`` and the directions ``up right down left`` of type ``direction``;
- init ``(open c)`` or ``(blocked c)`` for every cell, ``(adjacent from to dir)`` for every
  in-grid neighbour pair (open and blocked neighbours alike; up = row - 1, down = row + 1,
  left = col - 1, right = col + 1), ``(at start)`` and ``(facing dir)``;
- goal ``(at goal)``.

In Python a cell is a 0-based ``(row, col)`` tuple; :func:`cell_name` maps it to the 1-based
PDDL name, so ``(0, 0)`` is ``cell0101``.
"""

from __future__ import annotations

import json
import random
import re
from collections import deque
from collections.abc import Collection, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from grail.errors import ConfigError, InputError

Cell = tuple[int, int]

# Clockwise order: turning right moves one step along this tuple.
DIRECTIONS: tuple[str, ...] = ("up", "right", "down", "left")
OFFSETS: dict[str, Cell] = {"up": (-1, 0), "right": (0, 1), "down": (1, 0), "left": (0, -1)}
MAX_SIDE = 99  # cell names hold two digits per coordinate

_PDDL_NAME = re.compile(r"[A-Za-z][-_A-Za-z0-9]*")
_CELL_NAME = re.compile(r"cell(\d{2})(\d{2})")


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
        for direction in DIRECTIONS:
            dr, dc = OFFSETS[direction]
            other = (cell[0] + dr, cell[1] + dc)
            if self.in_grid(other):
                yield direction, other


def cell_name(cell: Cell) -> str:
    """PDDL object name of a 0-based cell: ``(0, 0)`` -> ``cell0101``."""
    return f"cell{cell[0] + 1:02d}{cell[1] + 1:02d}"


def parse_cell_name(text: str) -> Cell:
    """The 0-based cell of a PDDL name such as ``cell0102`` (inverse of :func:`cell_name`)."""
    match = _CELL_NAME.fullmatch(text.strip().lower())
    if match is None or int(match.group(1)) < 1 or int(match.group(2)) < 1:
        raise InputError(f"{text!r} is not a cell name of the form cellRRCC (1-based)")
    return (int(match.group(1)) - 1, int(match.group(2)) - 1)


def shortest_path_length(maze: Maze) -> int | None:
    """Fewest moves from start to goal through open cells, ignoring turns; None when cut off.

    Breadth-first search; used to guarantee solvability and as a lower bound in checks.
    """
    distance = {maze.start: 0}
    queue = deque([maze.start])
    while queue:
        cell = queue.popleft()
        if cell == maze.goal:
            return distance[cell]
        for _, other in maze.neighbours(cell):
            if other not in distance and maze.is_open(other):
                distance[other] = distance[cell] + 1
                queue.append(other)
    return None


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
) -> list[Maze]:
    """``n`` seeded random mazes, each with a start-goal path checked by breadth-first search.

    Each maze draws from its own random stream (seeded by ``seed`` and its index), so the first
    k mazes are the same whatever ``n`` is. Exactly ``round(blocked_fraction * rows * cols)``
    cells are blocked (never the start or goal); start and goal are at least ``min_distance``
    apart in Manhattan distance (default: half the grid's diameter, ``(rows + cols - 2) // 2``;
    ``rows + cols - 2`` forces opposite corners). A layout without a path is drawn again.
    ``goal_facing`` also draws a heading the robot must have at the goal (drawn after the
    layout, so the layouts are the same either way).
    """
    if n < 0:
        raise ConfigError(f"number of mazes must be >= 0, got {n}")
    if not (1 <= rows <= MAX_SIDE and 1 <= cols <= MAX_SIDE) or rows * cols < 2:
        raise ConfigError(f"maze size {rows}x{cols} must be 1..{MAX_SIDE} per side with >= 2 cells")
    if not 0.0 <= blocked_fraction < 1.0:
        raise ConfigError(f"blocked_fraction must be in [0, 1), got {blocked_fraction}")
    diameter = rows + cols - 2
    if min_distance is None:
        min_distance = max(1, diameter // 2)
    if not 1 <= min_distance <= diameter:
        raise ConfigError(f"min_distance must be in 1..{diameter} for a {rows}x{cols} maze, got {min_distance}")
    n_blocked = min(round(blocked_fraction * rows * cols), rows * cols - 2)
    return [
        _generate_one(random.Random(f"grail-maze:{seed}:{index}"), rows, cols, n_blocked, min_distance, max_attempts,
                      goal_facing)
        for index in range(n)
    ]


def _generate_one(
    rng: random.Random, rows: int, cols: int, n_blocked: int, min_distance: int, max_attempts: int,
    goal_facing: bool = False,
) -> Maze:
    cells = [(r, c) for r in range(rows) for c in range(cols)]
    for _ in range(max_attempts):
        start = rng.choice(cells)
        far = [cell for cell in cells if abs(cell[0] - start[0]) + abs(cell[1] - start[1]) >= min_distance]
        if not far:
            continue
        goal = rng.choice(far)
        others = [cell for cell in cells if cell != start and cell != goal]
        blocked = frozenset(rng.sample(others, n_blocked))
        maze = Maze(rows, cols, blocked, start, goal, rng.choice(DIRECTIONS))
        if shortest_path_length(maze) is not None:
            if goal_facing:
                opposite = DIRECTIONS[(DIRECTIONS.index(maze.start_facing) + 2) % 4]
                maze = replace(maze, goal_facing=opposite if rng.random() < 0.5 else rng.choice(DIRECTIONS))
            return maze
    raise ConfigError(
        f"no solvable {rows}x{cols} maze with {n_blocked} blocked cells and start-goal distance "
        f">= {min_distance} in {max_attempts} attempts; lower blocked_fraction or min_distance"
    )


def to_problem_pddl(
    maze: Maze,
    domain_name: str,
    name: str,
    typed: bool = True,
    domain_constants: Collection[str] = (),
) -> str:
    """The maze as a PDDL problem in the fixed vocabulary (see the module docstring).

    ``typed=False`` lists the objects without ``- cell`` / ``- direction`` for untyped domains.
    ``domain_constants`` names objects the domain already declares in ``:constants`` (a domain
    whose turn actions mention ``up`` etc. must): they are left out of ``:objects`` because
    Fast Downward rejects a name declared twice.
    """
    for label, value in (("domain name", domain_name), ("problem name", name)):
        if not _PDDL_NAME.fullmatch(value):
            raise InputError(f"{label} {value!r} is not a PDDL name (a letter, then letters, digits, - or _)")
    skip = {constant.lower() for constant in domain_constants}
    cells = [cell_name(cell) for cell in maze.cells() if cell_name(cell) not in skip]
    directions = [direction for direction in DIRECTIONS if direction not in skip]
    objects = []
    for names, type_name in ((cells, "cell"), (directions, "direction")):
        if names:
            objects.append(" ".join(names) + (f" - {type_name}" if typed else ""))

    init = []
    for cell in maze.cells():
        init.append(f"({'blocked' if cell in maze.blocked else 'open'} {cell_name(cell)})")
    for cell in maze.cells():
        for direction, other in maze.neighbours(cell):
            init.append(f"(adjacent {cell_name(cell)} {cell_name(other)} {direction})")
    init.append(f"(at {cell_name(maze.start)})")
    init.append(f"(facing {maze.start_facing})")

    lines = [f"(define (problem {name})", f"  (:domain {domain_name})", "  (:objects"]
    lines += [f"    {group}" for group in objects]
    lines += ["  )", "  (:init"]
    lines += [f"    {atom}" for atom in init]
    goal = f"(at {cell_name(maze.goal)})"
    if maze.goal_facing is not None:
        goal = f"(and {goal} (facing {maze.goal_facing}))"
    lines += ["  )", f"  (:goal {goal})", ")", ""]
    return "\n".join(lines)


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
