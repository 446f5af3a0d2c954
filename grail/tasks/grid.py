"""What every grid task family shares: cells and their PDDL names, headings, seeded streams, search.

The vocabulary is human-provided information (the paper's Fig. 5D, blue part) and is spelled out
once here: objects ``cellRRCC`` (1-based row and column, two digits each, e.g. ``cell0101``) of
type ``cell``, the headings ``up right down left`` of type ``direction``, ``(adjacent from to dir)``
for every in-grid neighbour pair (up = row - 1, down = row + 1, left = col - 1, right = col + 1),
``(at c)`` and ``(facing dir)``. In Python a cell is a 0-based ``(row, col)`` tuple.

Both the open/blocked maze (:mod:`grail.tasks.maze`) and the colour maze
(:mod:`grail.tasks.color_maze`) draw their layouts with :func:`draw_layouts` and write their
problems with :func:`grid_problem`; only the per-cell facts and the goal differ.
"""

from __future__ import annotations

import random
import re
from collections import deque
from collections.abc import Callable, Collection, Iterable, Iterator, Sequence
from functools import lru_cache
from typing import TypeVar

from grail.errors import ConfigError, InputError, PlanningError

Cell = tuple[int, int]
T = TypeVar("T")

# Clockwise order: turning right moves one step along this tuple.
DIRECTIONS: tuple[str, ...] = ("up", "right", "down", "left")
OFFSETS: dict[str, Cell] = {"up": (-1, 0), "right": (0, 1), "down": (1, 0), "left": (0, -1)}
MAX_SIDE = 99  # cell names hold two digits per coordinate

_PDDL_NAME = re.compile(r"[A-Za-z][-_A-Za-z0-9]*")
_CELL_NAME = re.compile(r"cell(\d{2})(\d{2})")


@lru_cache(maxsize=4096)  # every problem names every cell of its grid
def cell_name(cell: Cell) -> str:
    """The PDDL object name of a 0-based cell: ``(0, 0)`` is ``cell0101``."""
    row, col = cell
    if not (0 <= row < MAX_SIDE and 0 <= col < MAX_SIDE):
        raise InputError(f"cell {cell} is outside the 0..{MAX_SIDE - 1} range that cell names can hold")
    return f"cell{row + 1:02d}{col + 1:02d}"


def parse_cell_name(text: str) -> Cell:
    """The 0-based cell of a PDDL name such as ``cell0102`` (inverse of :func:`cell_name`)."""
    match = _CELL_NAME.fullmatch(text.strip().lower())
    if match is None or int(match.group(1)) < 1 or int(match.group(2)) < 1:
        raise InputError(f"{text!r} is not a cell name of the form cellRRCC (1-based)")
    return (int(match.group(1)) - 1, int(match.group(2)) - 1)


def neighbours(cell: Cell, rows: int, cols: int) -> Iterator[tuple[str, Cell]]:
    """(heading, cell) for each in-grid neighbour, in :data:`DIRECTIONS` order."""
    for direction in DIRECTIONS:
        dr, dc = OFFSETS[direction]
        other = (cell[0] + dr, cell[1] + dc)
        if 0 <= other[0] < rows and 0 <= other[1] < cols:
            yield direction, other


def shortest_path(start: Cell, goal: Cell, passable: Callable[[Cell], bool], rows: int, cols: int,
                  rng: random.Random | None = None) -> list[Cell] | None:
    """A fewest-moves path from start to goal through passable cells (breadth-first search), or None.

    With ``rng`` the neighbours are tried in random order, so ties between shortest paths are
    broken at random (the colour maze's second path).
    """
    parent: dict[Cell, Cell | None] = {start: None}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        if cell == goal:
            path = [cell]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])  # type: ignore[arg-type]
            return path[::-1]
        headings = list(DIRECTIONS)
        if rng is not None:
            rng.shuffle(headings)
        for heading in headings:
            other = (cell[0] + OFFSETS[heading][0], cell[1] + OFFSETS[heading][1])
            in_grid = 0 <= other[0] < rows and 0 <= other[1] < cols
            if in_grid and other not in parent and passable(other):
                parent[other] = cell
                queue.append(other)
    return None


def check_grid(rows: int, cols: int, min_side: int, key: str) -> None:
    """A grid size the cell names can hold, with at least ``min_side`` cells per side."""
    if not (min_side <= rows <= MAX_SIDE and min_side <= cols <= MAX_SIDE):
        raise ConfigError(f"{key} size {rows}x{cols}: each side must be {min_side}..{MAX_SIDE}")


def resolve_min_distance(min_distance: int | None, span: int, key: str) -> int:
    """The start-goal Manhattan distance: ``min_distance``, or half the span when None; checked against the span."""
    distance = max(1, span // 2) if min_distance is None else min_distance
    if not 1 <= distance <= span:
        raise ConfigError(f"{key}.min_distance={distance}: must be in 1..{span} for this grid")
    return distance


def draw_layouts(kind: str, n: int, seed: int, cells: Sequence[Cell], min_distance: int, max_attempts: int,
                 fill: Callable[[random.Random, Cell, Cell], T | None], failure: str) -> list[T]:
    """``n`` seeded layouts: maze ``i`` draws from its own stream, so the first k are the same whatever n is.

    Each attempt draws a start, a goal at least ``min_distance`` away (Manhattan), and lets
    ``fill(rng, start, goal)`` build the rest; None means "no good layout, draw again".
    """
    layouts = []
    cells = list(cells)
    far_from: dict[Cell, list[Cell]] = {}  # a start's far cells, worked out once (attempts repeat starts)
    for index in range(n):
        rng = random.Random(f"{kind}:{seed}:{index}")
        for _ in range(max_attempts):
            start = rng.choice(cells)
            if start not in far_from:
                far_from[start] = [c for c in cells if abs(c[0] - start[0]) + abs(c[1] - start[1]) >= min_distance]
            far = far_from[start]
            if not far:
                continue
            layout = fill(rng, start, rng.choice(far))
            if layout is not None:
                layouts.append(layout)
                break
        else:
            raise ConfigError(failure)
    return layouts


def grid_problem(name: str, domain_name: str, rows: int, cols: int, cell_facts: Callable[[Cell], str],
                 start: Cell, start_facing: str, goal: str, typed: bool = True,
                 domain_constants: Collection[str] = ()) -> str:
    """A grid task as a PDDL problem in the fixed vocabulary (see the module docstring).

    ``cell_facts(cell)`` gives the per-cell facts (e.g. ``(open cell0101)``); ``goal`` is the goal
    formula. ``typed=False`` lists objects without ``- cell`` / ``- direction`` for untyped domains.
    ``domain_constants`` names objects the domain declares in ``:constants``: they are left out of
    ``:objects`` because Fast Downward rejects a name declared twice.
    """
    for label, value in (("domain name", domain_name), ("problem name", name)):
        if not _PDDL_NAME.fullmatch(value):
            raise InputError(f"{label} {value!r} is not a PDDL name (a letter, then letters, digits, - or _)")
    cells, objects, adjacent = _grid_lines(rows, cols, frozenset(c.lower() for c in domain_constants), typed)
    lines = [f"(define (problem {name})", f"  (:domain {domain_name})", "  (:objects", *objects, "  )", "  (:init"]
    lines += [f"    {cell_facts(cell)}" for cell in cells]
    lines += adjacent
    lines += [f"    (at {cell_name(start)})", f"    (facing {start_facing})", "  )", f"  (:goal {goal})", ")", ""]
    return "\n".join(lines)


@lru_cache(maxsize=16)
def _grid_lines(rows: int, cols: int, skip: frozenset[str], typed: bool) -> tuple[tuple[Cell, ...], tuple[str, ...],
                                                                                  tuple[str, ...]]:
    """What every problem on this grid shares, written once: its cells, the ``:objects`` lines, the adjacency
    atoms' lines."""
    cells = tuple((r, c) for r in range(rows) for c in range(cols))
    named = {cell: cell_name(cell) for cell in cells}
    objects = []
    for names, type_name in (([named[c] for c in cells if named[c] not in skip], "cell"),
                             ([d for d in DIRECTIONS if d not in skip], "direction")):
        if names:
            objects.append("    " + " ".join(names) + (f" - {type_name}" if typed else ""))
    adjacent = tuple(f"    (adjacent {named[cell]} {named[other]} {direction})"
                     for cell in cells for direction, other in neighbours(cell, rows, cols))
    return cells, tuple(objects), adjacent


ROBOT_AT = "at"  # the robot's cell, ``(at cellRRCC)``: the one predicate the grid vocabulary guarantees


def cells_visited(states: Iterable[frozenset[str]]) -> list[Cell]:
    """The cells a replayed plan passes through, start first, read from each state's ``(at ...)`` atom
    (a replay may keep only those: ``replay(..., predicate=ROBOT_AT)``).

    ``at`` is the one predicate the grid vocabulary guarantees, so this works for any domain in
    that vocabulary whatever its action signatures. A state with no or several robot cells raises
    PlanningError.
    """
    cells: list[Cell] = []
    prefix = f"({ROBOT_AT} "
    for number, state in enumerate(states):
        at = [atom[len(prefix):-1] for atom in state if atom.startswith(prefix)]
        if len(at) != 1:
            raise PlanningError(f"after step {number} the robot is in {len(at)} cells, not one (check the domain's move)")
        cell = parse_cell_name(at[0])
        if not cells or cells[-1] != cell:
            cells.append(cell)
    return cells
