"""Tabular Q-learning on a grid of cells and headings: the non-symbolic baseline of the paper's Fig. 11.

The agent knows nothing of colours or rules; it only sees states (cell, heading), its actions and
rewards. Its moves are given as effects per action and heading (in the colour-maze experiment they
are read from GRAIL's own PDDL actions, so both sides move alike). The update is the paper's:
``Q(s,a) <- Q(s,a) + alpha * (r + gamma * max_a' Q(s',a') - Q(s,a))`` (no bootstrap from a terminal
state), with epsilon-greedy exploration whose epsilon decays per episode. After every episode the
greedy policy is rolled out from the start; training stops at the first greedy rollout that reaches
the goal, which is what "episodes to success" counts.
"""

from __future__ import annotations

import random
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from grail.errors import ConfigError, InputError
from grail.tasks.grid import DIRECTIONS, Cell

Effect = tuple[int, int, str]  # (row offset, column offset, heading after) of one action from one heading


@dataclass(frozen=True)
class GridTask:
    """What the agent is trained on: the grid, where it starts, the goal and what each cell does.

    ``walls``: cells it cannot enter (it stays, reward_wall). ``forbidden``: cells whose entry ends
    the episode with reward_forbidden. ``effects[action][heading]`` is the action's move.
    """

    rows: int
    cols: int
    start: Cell
    start_heading: str
    goal: Cell
    walls: frozenset[Cell]
    forbidden: frozenset[Cell]
    actions: tuple[str, ...]
    effects: Mapping[str, Mapping[str, Effect]]

    def __post_init__(self) -> None:
        if not self.actions:
            raise InputError("the Q-learning task has no actions")
        for action in self.actions:
            missing = [h for h in DIRECTIONS if h not in self.effects.get(action, {})]
            if missing:
                raise InputError(f"action {action!r} has no effect for heading(s) {', '.join(missing)}")
        if self.start_heading not in DIRECTIONS:
            raise InputError(f"start heading {self.start_heading!r} is not one of {', '.join(DIRECTIONS)}")

    def state(self, cell: Cell, heading: str) -> int:
        """The state index of a cell and heading."""
        return (cell[0] * self.cols + cell[1]) * len(DIRECTIONS) + DIRECTIONS.index(heading)

    def cell_of(self, state: int) -> Cell:
        return divmod(state // len(DIRECTIONS), self.cols)


@dataclass
class Training:
    """One training run: whether and when the greedy policy succeeded, its curve and its Q-table.

    ``episodes`` and ``env_steps`` count the training episodes and environment steps up to and
    including the episode after which the greedy policy first reached the goal (all of them when it
    never did). ``greedy_cells`` is the final greedy rollout's path, ``greedy_outcome`` how it ended.
    """

    success: bool
    episodes: int
    env_steps: int
    curve: pd.DataFrame  # episode, return, steps, epsilon, greedy_success
    q: np.ndarray  # (rows, cols, headings, actions)
    greedy_cells: list[Cell]
    greedy_outcome: str  # "goal", "forbidden" or "timeout"
    wall_time_s: float
    epsilon_end: float  # the exploration rate the next episode would have used


class _Tables:
    """The task's transitions precomputed as lists (next state, reward, outcome) per state and action."""

    def __init__(self, task: GridTask, settings: Any) -> None:
        n_states = task.rows * task.cols * len(DIRECTIONS)
        self.next: list[list[int]] = [[0] * len(task.actions) for _ in range(n_states)]
        self.reward: list[list[float]] = [[0.0] * len(task.actions) for _ in range(n_states)]
        self.outcome: list[list[str]] = [[""] * len(task.actions) for _ in range(n_states)]
        for r in range(task.rows):
            for c in range(task.cols):
                for heading in DIRECTIONS:
                    s = task.state((r, c), heading)
                    for a, action in enumerate(task.actions):
                        dr, dc, after = task.effects[action][heading]
                        target = (r + dr, c + dc)
                        inside = 0 <= target[0] < task.rows and 0 <= target[1] < task.cols
                        if not inside or target in task.walls:
                            landing, reward, outcome = (r, c), settings.reward_wall, "wall"
                        elif target == task.goal:
                            landing, reward, outcome = target, settings.reward_goal, "goal"
                        elif target in task.forbidden:
                            landing, reward, outcome = target, settings.reward_forbidden, "forbidden"
                        else:
                            landing, reward, outcome = target, settings.reward_step, "step"
                        self.next[s][a], self.reward[s][a] = task.state(landing, after), float(reward)
                        self.outcome[s][a] = outcome


def check_settings(settings: Any) -> None:
    """Relations between values that the per-field bounds cannot state."""
    if settings.epsilon_min > settings.epsilon_start:
        raise ConfigError(f"qlearning.epsilon_min={settings.epsilon_min} must be <= "
                          f"qlearning.epsilon_start={settings.epsilon_start}")


def _greedy_rollout(task: GridTask, q: Sequence[Sequence[float]], tables: _Tables,
                    max_steps: int) -> tuple[list[Cell], str]:
    """The greedy policy's path from the start (first best action on ties) and how it ended."""
    s = task.state(task.start, task.start_heading)
    cells = [task.start]
    for _ in range(max_steps):
        row = q[s]
        a = max(range(len(row)), key=row.__getitem__)
        outcome, s = tables.outcome[s][a], tables.next[s][a]
        cell = task.cell_of(s)
        if cell != cells[-1]:
            cells.append(cell)
        if outcome in ("goal", "forbidden"):
            return cells, outcome
    return cells, "timeout"


def train(task: GridTask, settings: Any, seed: str, q0: np.ndarray | None = None,
          epsilon_start: float | None = None) -> Training:
    """Q-learning from ``q0`` (zeros when None) until the greedy policy reaches the goal.

    ``settings`` carries alpha, gamma, the epsilon schedule, the rewards and the episode limits
    (:class:`grail.stages.color_maze.QLearningConfig`); ``seed`` seeds exploration, so a run is reproducible.
    ``epsilon_start`` overrides the schedule's first value (a retraining that continues it).
    """
    check_settings(settings)
    started = time.perf_counter()
    tables = _Tables(task, settings)
    n_actions = len(task.actions)
    shape = (task.rows, task.cols, len(DIRECTIONS), n_actions)
    if q0 is not None and q0.shape != shape:
        raise InputError(f"the starting Q-table has shape {q0.shape}, this task needs {shape}")
    start_table = np.zeros(shape) if q0 is None else q0
    q = [list(map(float, row)) for row in start_table.reshape(-1, n_actions)]  # lists: fast scalar updates
    rng = random.Random(seed)
    alpha, gamma = float(settings.alpha), float(settings.gamma)
    epsilon = float(settings.epsilon_start if epsilon_start is None else epsilon_start)
    start = task.state(task.start, task.start_heading)
    rows, env_steps, success = [], 0, False
    cells, outcome = [task.start], "timeout"
    for episode in range(1, int(settings.max_episodes) + 1):
        s, total, steps = start, 0.0, 0
        for _ in range(int(settings.max_steps)):
            row = q[s]
            if rng.random() < epsilon:
                a = rng.randrange(n_actions)
            else:
                best = max(row)
                a = rng.choice([i for i, v in enumerate(row) if v == best])
            s2, r, kind = tables.next[s][a], tables.reward[s][a], tables.outcome[s][a]
            done = kind in ("goal", "forbidden")
            target = r if done else r + gamma * max(q[s2])
            row[a] += alpha * (target - row[a])
            total += r
            steps += 1
            s = s2
            if done:
                break
        env_steps += steps
        cells, outcome = _greedy_rollout(task, q, tables, int(settings.max_steps))
        rows.append({"episode": episode, "return": total, "steps": steps, "epsilon": epsilon,
                     "greedy_success": outcome == "goal"})
        epsilon = max(float(settings.epsilon_min), epsilon * float(settings.epsilon_decay))
        if outcome == "goal":
            success = True
            break
    return Training(success, len(rows), env_steps, pd.DataFrame(rows), np.asarray(q).reshape(shape),
                    cells, outcome, time.perf_counter() - started, epsilon)
