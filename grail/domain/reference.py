"""The independent reference for plan lengths: the fewest steps the robot's own moves allow.

A domain's own optimal plans (Fast Downward on the accepted domain) are no yardstick for that
domain: one whose move also opens the cell ahead plans shorter than the robot can drive, and would
measure itself 100 % optimal. The reference here reads no PDDL. Its moves are what the simulator
saw each action's motor primitive do from every heading (the semantic check's observed cells and
headings), or, where no simulator checked them, the primitives' own motion (the twist held for its
duration, integrated exactly); the task family's reference solver (for the maze a breadth-first
search over cell and heading, :func:`grail.tasks.maze.fewest_steps`) counts the fewest steps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

from grail.pddl.fast_downward import PlanResult
from grail.sim.maze_world import YAWS, heading_of
from grail.symbols.grounding import MotorPrimitive
from grail.tasks.base import TaskFamily
from grail.tasks.grid import DIRECTIONS, OFFSETS, Cell, parse_cell_name
from grail.tasks.maze import MazeTask, Move

OBSERVED = "the fewest steps over the moves the simulator observed (BFS over cell and heading, no PDDL)"
NOMINAL = "the fewest steps over the motor primitives' own motion (BFS over cell and heading, no PDDL)"
DOMAIN_OWN = ("Fast Downward's optimum under the accepted domain (this task family has no reference solver: "
              "not independent of the domain)")


@dataclass(frozen=True)
class Reference:
    """Per task the reference length (None: the reference finds no way), and what it is, in words."""

    lengths: list[int | None]
    source: str
    independent: bool


def _path(offset: Cell, heading: str, facing: str) -> tuple[Cell, ...]:
    """The cells a move from ``heading`` to ``facing`` passes through: every cell of a straight line; an arc
    into the cell ahead (or behind) and aside passes the cell ahead (or behind) first; else only where it ends."""
    dr, dc = offset
    if offset == (0, 0):
        return ()
    if dr == 0 or dc == 0:
        steps = max(abs(dr), abs(dc))
        return tuple((dr * k // steps, dc * k // steps) for k in range(1, steps + 1))
    if abs(dr) == abs(dc) == 1 and facing != heading:
        return ((dr, 0) if OFFSETS[heading][0] else (0, dc), offset)  # along the heading's axis first
    return (offset,)


def observed_moves(table: pd.DataFrame) -> list[Move]:
    """The moves a semantic check's table observed: each action from each heading in the open maze
    (a move that left the 3x3 maze is not counted: where it ended is unknown)."""
    moves = []
    for row in table.to_dict("records"):
        if row.get("blocked_cell") or row["observed_cell"] == "outside":
            continue
        start, end = parse_cell_name(str(row["start_cell"])), parse_cell_name(str(row["observed_cell"]))
        heading, facing = str(row["start_heading"]), str(row["observed_heading"])
        moves.append(Move(str(row["action"]), heading, _path((end[0] - start[0], end[1] - start[1]), heading, facing),
                          facing))
    return moves


def nominal_moves(primitives: Mapping[str, MotorPrimitive], cell_size_m: float) -> list[Move]:
    """Each primitive's motion from each heading: body twist (u, v, wz) held for its duration, on the grid."""
    moves = []
    for action, primitive in primitives.items():
        u, v = float(primitive.twist.get("u", 0.0)), float(primitive.twist.get("v", 0.0))
        wz, seconds = float(primitive.twist.get("wz", 0.0)), float(primitive.duration_s)
        for heading in DIRECTIONS:
            yaw = YAWS[heading]
            end = yaw + wz * seconds
            if abs(wz) < 1e-9:
                dx = (u * math.cos(yaw) - v * math.sin(yaw)) * seconds
                dy = (u * math.sin(yaw) + v * math.cos(yaw)) * seconds
            else:
                dx = (u * (math.sin(end) - math.sin(yaw)) + v * (math.cos(end) - math.cos(yaw))) / wz
                dy = (u * (math.cos(yaw) - math.cos(end)) + v * (math.sin(end) - math.sin(yaw))) / wz
            offset = (round(-dy / cell_size_m), round(dx / cell_size_m))  # +y is up (row - 1), +x is right
            moves.append(Move(action, heading, _path(offset, heading, heading_of(end)), heading_of(end)))
    return moves


def reference_for(task: TaskFamily, semantic: pd.DataFrame | None, primitives: Mapping[str, MotorPrimitive],
                  cell_size_m: float, domain_optimum: Sequence[PlanResult]) -> Reference:
    """The reference lengths of the task's instances: over the observed moves when the simulator checked
    them, else over the primitives' motion; a task family without a reference solver gets the domain's
    own optimum, named as such."""
    if not isinstance(task, MazeTask):
        return Reference([len(r.plan) if r.solved else None for r in domain_optimum], DOMAIN_OWN, False)
    if semantic is not None and len(semantic):
        return Reference(task.reference_lengths(observed_moves(semantic)), OBSERVED, True)
    return Reference(task.reference_lengths(nominal_moves(primitives, cell_size_m)), NOMINAL, True)
