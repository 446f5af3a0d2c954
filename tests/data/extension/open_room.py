"""A task family of one's own (tests/test_extending.py): reach a cell of an empty room.

One module and one YAML file (``conf/task/open_room.yaml``, whose ``_target_`` names the class):
the module defines the family and the schema of its settings; nothing in GRAIL names it. Its
problems are in the grid vocabulary of :mod:`grail.tasks.grid` (every cell open), so the maze's
human-provided prompt text describes them.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from grail.config import bounded
from grail.tasks.base import TaskFamily
from grail.tasks.grid import DIRECTIONS, Cell
from grail.tasks.maze import Maze, maze_to_json, paths_grid_figure, to_problem_pddl


@dataclass
class OpenRoomConfig:
    _target_: str
    n: int = bounded(ge=1, le=100)
    side: int = bounded(ge=2, le=20)
    seed: int = bounded(ge=0)
    human_info: str = bounded(non_empty=True)
    domain_name: str = bounded(non_empty=True)


class OpenRoom(TaskFamily):
    """``n`` empty ``side`` x ``side`` rooms, each with a random start, heading and goal."""

    schema = OpenRoomConfig
    problem_prefix = "room"

    def __init__(self, n: int, side: int, seed: int, human_info: str, domain_name: str) -> None:
        self.n, self.side, self.seed, self.human_info, self.domain_name = n, side, seed, human_info, domain_name

    def _rooms(self, n: int, stream: str) -> list[Maze]:
        rooms = []
        for i in range(n):
            rng = random.Random(f"open-room:{stream}:{i}")
            start, goal = rng.sample([(r, c) for r in range(self.side) for c in range(self.side)], 2)
            rooms.append(Maze(self.side, self.side, frozenset(), start, goal, rng.choice(DIRECTIONS)))
        return rooms

    def _draw(self) -> list[Maze]:
        return self._rooms(self.n, str(self.seed))

    def training_instances(self, n: int) -> list[Maze]:
        return self._rooms(n, f"training-{self.seed}")

    def problem(self, instance: Maze, name: str, typed: bool, constants: Sequence[str]) -> str:
        return to_problem_pddl(instance, self.domain_name, name, typed, constants)

    def instance_json(self, instance: Maze) -> str:
        return maze_to_json(instance)

    def figure(self, instances: Sequence[Maze], paths: Sequence[Sequence[Cell]], path: Path) -> Path:
        return paths_grid_figure(instances, paths, path)
