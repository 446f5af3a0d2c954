"""The robot's traces for an action-model learner: random walks of its grounded primitives in mazes.

A learner from the field needs what GRAIL's LLM is never given: states in the task family's predicates
and each step's objects. Here the world supplies both. The robot's moves are what its motor primitives
do from each heading (:mod:`grail.domain.reference`: as the simulator observed them, or their own
motion), a step applies where every cell it passes is open, and each state is abstracted to the maze
vocabulary of :mod:`grail.tasks.grid` (``open``/``blocked``, ``adjacent``, ``at``, ``facing``). A step
names its objects as the LLM's domain does: the cells it leaves and enters and the heading it starts
with, and the heading it ends with when it turns.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

from grail.tasks.grid import cell_name
from grail.tasks.maze import Maze, Move

Atom = tuple[str, ...]


@dataclass(frozen=True)
class Step:
    """One state (every atom that holds, as a ground atom tuple) and the action taken from it (None: last)."""

    atoms: frozenset[Atom]
    action: str | None
    args: tuple[str, ...] = ()


@dataclass(frozen=True)
class Trace:
    """A random walk in one maze: its objects (name -> type) and its steps."""

    objects: dict[str, str]
    steps: tuple[Step, ...]

    @property
    def universe(self) -> frozenset[Atom]:
        """Every atom that holds somewhere in the trace: the fluents a closed-world state is stated over."""
        return frozenset().union(*(step.atoms for step in self.steps))


def static_atoms(maze: Maze) -> set[Atom]:
    """What never changes in a maze: open and blocked cells, and adjacency."""
    atoms: set[Atom] = {("blocked" if cell in maze.blocked else "open", cell_name(cell)) for cell in maze.cells()}
    for cell in maze.cells():
        atoms |= {("adjacent", cell_name(cell), cell_name(other), direction)
                  for direction, other in maze.neighbours(cell)}
    return atoms


def random_walk(maze: Maze, moves: Sequence[Move], length: int, rng: random.Random) -> Trace:
    """``length`` steps from the maze's start, each a move drawn uniformly from those that apply."""
    by_heading: dict[str, list[Move]] = {}
    for move in moves:
        if move.path or move.facing != move.heading:
            by_heading.setdefault(move.heading, []).append(move)
    statics = static_atoms(maze)
    objects = {cell_name(cell): "cell" for cell in maze.cells()}
    objects |= {d: "direction" for d in ("up", "right", "down", "left")}
    cell, heading = maze.start, maze.start_facing
    steps = []
    for _ in range(length):
        state = frozenset(statics | {("at", cell_name(cell)), ("facing", heading)})
        options = []
        for move in by_heading.get(heading, ()):
            passed = [(cell[0] + dr, cell[1] + dc) for dr, dc in move.path]
            if all(maze.is_open(other) for other in passed):
                options.append((move, passed[-1] if passed else cell))
        if not options:
            break
        move, end = rng.choice(options)
        args = ((cell_name(cell), cell_name(end)) if end != cell else ()) + (heading,)
        args += (move.facing,) if move.facing != heading else ()
        steps.append(Step(state, move.action, args))
        cell, heading = end, move.facing
    steps.append(Step(frozenset(statics | {("at", cell_name(cell)), ("facing", heading)}), None))
    return Trace(objects, tuple(steps))


def walks(mazes: Sequence[Maze], moves: Sequence[Move], length: int, seed: int) -> list[Trace]:
    """One random walk per maze, seeded (trace i is the same whatever the number of mazes)."""
    return [random_walk(maze, moves, length, random.Random(f"grail-walk-{seed}-{i}")) for i, maze in enumerate(mazes)]


def drives(maze: Maze, moves: Sequence[Move], primitives: Sequence[str]) -> bool:
    """Whether the robot, driving ``primitives`` in turn from the start, passes only open cells and ends at the goal."""
    table = {(move.action, move.heading): move for move in moves}
    cell, heading = maze.start, maze.start_facing
    for primitive in primitives:
        move = table.get((primitive, heading))
        if move is None:
            return False
        passed = [(cell[0] + dr, cell[1] + dc) for dr, dc in move.path]
        if not all(maze.is_open(other) for other in passed):
            return False
        cell, heading = (passed[-1] if passed else cell), move.facing
    return cell == maze.goal and maze.goal_facing in (None, heading)
