"""Mazes in the simulator (PyBullet or Drake): execute plans with the grounded motor primitives, and
check a domain's meaning.

This closes the paper's loop (Sec. 5, Fig. 6C: "the robot was able to successfully navigate the
maze"): a plan found for a PDDL maze problem is driven step by step in the simulator, each step
replayed by the motor primitive of its action, and the cells the robot really reaches are
recorded. :func:`semantic_check` asks the finer question before any maze is driven: does each
action do in the simulator what the domain says it does?

Both drive as the run's :class:`DriveSettings` say (:func:`drive_settings` reads them off the config), its
``world_factory`` the world class to build the maze in (:class:`~grail.sim.pybullet_sim.PyBulletWorld`
or :class:`~grail.sim.drake_sim.DrakeWorld`). Any class with that constructor and the :class:`MazeWorld`
methods will do.

Grid and world frames: cell ``(r, c)`` (0-based, as in :mod:`grail.tasks.grid`) has its centre at
``x = c * cell_size_m``, ``y = -r * cell_size_m``. So "up" (row - 1) is +y (yaw pi/2), "right"
is +x (yaw 0), "down" is -y (yaw -pi/2) and "left" is -x (yaw pi).

One module on purpose (over 400 lines): plan execution and the semantic check drive the robot
with the same driver, correction and cell bookkeeping.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import pandas as pd
from pddl.core import Domain

from grail.report.figures import save_figure
from grail.errors import ConfigError, InputError
from grail.tasks.grid import DIRECTIONS, ROBOT_AT, Cell, cell_name, cells_visited
from grail.tasks.maze import Maze, cell_center, draw_maze, maze_legend_handles, to_problem_pddl
from grail.pddl.validate import declared_constants, parse_domain_text, plan_steps, replay, successors
from grail.sim.world import check_twist
from grail.sim.world import substeps_per_sample as _substeps
from grail.symbols.grounding import MotorPrimitive

class MazeWorld(Protocol):
    """What driving a maze needs from a simulator world (PyBulletWorld and DrakeWorld have it)."""

    physics_hz: int

    def add_box(self, center_xy: tuple[float, float], size_xyz: tuple[float, float, float]) -> int: ...
    def reset_pose(self, x: float, y: float, yaw: float) -> None: ...
    def pose(self) -> tuple[float, float, float]: ...
    def command(self, twist: Mapping[str, float]) -> None: ...
    def step(self, n: int = 1) -> None: ...
    def in_collision_with(self, body_ids: Iterable[int]) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> MazeWorld: ...
    def __exit__(self, *exc: object) -> None: ...


WorldFactory = Callable[..., MazeWorld]
"""A world class: called as ``factory(robot, room_size_m=..., physics_hz=..., start_pose=(x, y, yaw))``."""


@dataclass(frozen=True)
class DriveSettings:
    """How mazes are driven, read off a run's config by :func:`drive_settings` alone, so that the semantic check,
    the execution stage and the field stage drive alike."""

    cell_size_m: float  # the grid's cell: the configured one, or the lattice's (grail.domain.lattice)
    rate_hz: float  # the control rate the primitives and the correction are commanded at
    robot: str  # the simulated robot (simulator.robot)
    physics_hz: int  # physics steps per second while driving (execution.physics_hz)
    world_factory: WorldFactory  # the simulator's world class


def drive_settings(cfg: Any, cell_size_m: float, world_factory: WorldFactory) -> DriveSettings:
    """The drive settings of a run's config: the simulator's robot and rate (a log's plans: its ``drive_rate_hz``),
    the execution stage's physics rate; the cell and the world class are the run's (its lattice, its simulator)."""
    rate_hz = cfg.simulator.get("drive_rate_hz") or cfg.simulator.rate_hz
    return DriveSettings(float(cell_size_m), float(rate_hz), str(cfg.simulator.robot), int(cfg.execution.physics_hz),
                         world_factory)


def backend_name(world_factory: WorldFactory) -> str:
    """The simulator's name for titles and logs: ``PyBulletWorld`` -> "PyBullet", ``DrakeWorld`` -> "Drake"."""
    return getattr(world_factory, "__name__", "simulator").removesuffix("World")


YAWS: dict[str, float] = {"right": 0.0, "up": math.pi / 2, "left": math.pi, "down": -math.pi / 2}
"""The world yaw of each grid direction (see the module docstring)."""

BLOCK_FILL = 0.9
"""A wall box covers this fraction of its cell, so a robot in an open neighbour does not touch it."""

COMMANDABLE = ("u", "v", "wz")
"""The twist channels a ground base can follow; w, wx, wy must be zero in a primitive."""

SETTLE_S = 0.5  # after each primitive the base is stopped and left to come to rest
# Between-step correction (see execute_plan): proportional gains, saturation, tolerances, time bound.
K_YAW, MAX_WZ, YAW_TOL = 3.0, 0.8, 0.005  # 1/s, rad/s, rad
K_POS, MAX_U, POS_TOL = 1.5, 0.2, 0.005  # 1/s, m/s, m
MAX_CORRECTION_S = 5.0  # per phase (rotate, drive), so a correction can never run away
STILL = 1e-6  # a speed (m/s) or a yaw rate (rad/s) below this is none


# -- grid <-> world -------------------------------------------------------------------------


def heading_of(yaw: float) -> str:
    """The grid direction nearest to a world yaw (rad)."""
    quarter = round(yaw / (math.pi / 2)) % 4
    return ("right", "up", "left", "down")[quarter]


def cell_of(x: float, y: float, cell_size_m: float = 1.0) -> Cell:
    """The (row, col) of the cell containing world point (x, y); may lie outside the grid."""
    return (round(-y / cell_size_m), round(x / cell_size_m))


def build_maze(world: MazeWorld, maze: Maze, cell_size_m: float, wall_height_m: float = 0.3) -> list[int]:
    """A box per blocked cell plus a boundary ring of four long boxes around the grid; their body ids.

    Every box leaves the same gap, (1 - BLOCK_FILL) / 2 of a cell, to the open cells next to
    it, so touching one means the robot left its cell's corridor.
    """
    side = BLOCK_FILL * cell_size_m
    ids = [world.add_box(cell_center(cell, cell_size_m), (side, side, wall_height_m)) for cell in sorted(maze.blocked)]
    # The ring occupies the virtual rows -1 and `rows` (corners included) and columns -1 and `cols`.
    width = (maze.cols + 2) * cell_size_m
    height = maze.rows * cell_size_m
    x_mid = (maze.cols - 1) / 2 * cell_size_m
    y_mid = -(maze.rows - 1) / 2 * cell_size_m
    ids.append(world.add_box((x_mid, cell_size_m), (width, side, wall_height_m)))
    ids.append(world.add_box((x_mid, -maze.rows * cell_size_m), (width, side, wall_height_m)))
    ids.append(world.add_box((-cell_size_m, y_mid), (side, height, wall_height_m)))
    ids.append(world.add_box((maze.cols * cell_size_m, y_mid), (side, height, wall_height_m)))
    return ids


def _maze_world(maze: Maze, drive: DriveSettings) -> tuple[MazeWorld, list[int]]:
    """A fresh world whose room (centred at the origin) holds the maze and its ring; the robot at the start."""
    cell_size_m = drive.cell_size_m
    if not cell_size_m > 0:
        raise ConfigError(f"cell_size_m={cell_size_m!r}: must be > 0 (m)")
    room = 2.0 * (max(maze.rows, maze.cols) + 2) * cell_size_m
    x, y = cell_center(maze.start, cell_size_m)
    world = drive.world_factory(drive.robot, room_size_m=room, physics_hz=drive.physics_hz,
                                start_pose=(x, y, YAWS[maze.start_facing]))
    try:
        return world, build_maze(world, maze, cell_size_m)
    except BaseException:
        world.close()
        raise


# -- driving ----------------------------------------------------------------------------------


def _action_of(step: str) -> str:
    """The PDDL action name of a plan step, ``"(move a b up)"`` -> ``"move"``."""
    tokens = step.strip().removeprefix("(").removesuffix(")").split()
    if not tokens:
        raise InputError(f"plan step {step!r} is empty; expected (action arg1 arg2 ...)")
    return tokens[0].lower()


def _check_primitive(action: str, primitive: MotorPrimitive, robot: str) -> None:
    """Reject a primitive the base cannot follow before anything is simulated."""
    for channel, value in primitive.twist.items():
        if channel not in COMMANDABLE and float(value) != 0.0:
            raise ConfigError(f"motor primitive of {action!r}: channel {channel}={value!r} cannot be commanded "
                              f"on a ground base (only {', '.join(COMMANDABLE)})")
    check_twist(robot, primitive.twist, where=f"motor primitive of {action!r}: twist")
    if not (math.isfinite(primitive.duration_s) and primitive.duration_s >= 0):
        raise ConfigError(f"motor primitive of {action!r}: duration_s={primitive.duration_s!r} must be >= 0")


def _primitives_for(actions: Sequence[str], primitives: Mapping[str, MotorPrimitive], robot: str
                    ) -> dict[str, MotorPrimitive]:
    """The primitive of each named action (lower-case PDDL names), all checked."""
    known = {name.lower(): primitive for name, primitive in primitives.items()}
    for action in actions:
        if action.lower() not in known:
            raise ConfigError(f"action {action!r} has no motor primitive (known: {', '.join(sorted(known)) or 'none'})")
        _check_primitive(action, known[action.lower()], robot)
    return known


def planar_speeds(twist: Mapping[str, float]) -> tuple[float, float]:
    """(linear speed in the plane, |yaw rate|) of a body twist."""
    return math.hypot(float(twist.get("u", 0.0)), float(twist.get("v", 0.0))), abs(float(twist.get("wz", 0.0)))


def spins_in_place(twist: Mapping[str, float]) -> bool:
    """Whether a body twist turns the robot without driving it (a yaw rate, no speed)."""
    speed, rate = planar_speeds(twist)
    return rate > STILL and speed <= STILL


def turns_in_place(primitives: Mapping[str, MotorPrimitive]) -> bool:
    """Whether one of the robot's own motions is a turn in place: only then does the correction turn it so."""
    return any(spins_in_place(p.twist) for p in primitives.values())


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class _Driver:
    """Drives the robot of a maze world and records what a run needs (trajectory, cells, contacts)."""

    def __init__(self, world: MazeWorld, walls: list[int], maze: Maze, drive: DriveSettings) -> None:
        self.world, self.walls, self.maze, self.cell_size_m = world, walls, maze, drive.cell_size_m
        self.substeps = _substeps(world.physics_hz, drive.rate_hz)
        self.trajectory: list[tuple[float, float]] = []
        self.cells: list[Cell] = []
        self.entered_blocked = False
        self.touched_wall = False
        self._record()

    def _record(self) -> None:
        x, y, _ = self.world.pose()
        cell = cell_of(x, y, self.cell_size_m)
        self.trajectory.append((x, y))
        if not self.cells or self.cells[-1] != cell:
            self.cells.append(cell)
        self.entered_blocked |= not self.maze.is_open(cell)  # a blocked cell, or off the grid
        self.touched_wall |= self.world.in_collision_with(self.walls)

    def _tick(self, n: int | None = None) -> None:
        self.world.step(self.substeps if n is None else n)
        self._record()

    def observed(self) -> tuple[Cell, str]:
        x, y, yaw = self.world.pose()
        return cell_of(x, y, self.cell_size_m), heading_of(yaw)

    def run(self, primitive: MotorPrimitive) -> None:
        """Hold the primitive's twist for its duration (to the physics step), then stop and settle."""
        remaining = round(primitive.duration_s * self.world.physics_hz)
        self.world.command({k: float(v) for k, v in primitive.twist.items() if k in COMMANDABLE})
        while remaining > 0:
            n = min(self.substeps, remaining)
            self._tick(n)
            remaining -= n
        self.stop()

    def stop(self) -> None:
        self.world.command({})
        for _ in range(round(SETTLE_S * self.world.physics_hz / self.substeps)):
            self._tick()

    def correct(self, turn_in_place: bool) -> None:
        """Square up to the nearest grid heading and drive to the centre of the current cell, or, for a robot
        with no turn in place (``turn_in_place`` False), only drive forward to it (see execute_plan)."""
        x, y, yaw = self.world.pose()
        target_yaw = YAWS[heading_of(yaw)]
        cx, cy = cell_center(cell_of(x, y, self.cell_size_m), self.cell_size_m)
        ticks = round(MAX_CORRECTION_S * self.world.physics_hz / self.substeps)
        for _ in range(ticks if turn_in_place else 0):  # 1. rotate in place
            error = _wrap(target_yaw - self.world.pose()[2])
            if abs(error) < YAW_TOL:
                break
            self.world.command({"wz": max(-MAX_WZ, min(MAX_WZ, K_YAW * error))})
            self._tick()
        for _ in range(ticks):  # 2. drive along the heading, holding it (or forward alone, without turning)
            x, y, yaw = self.world.pose()
            along = (cx - x) * math.cos(target_yaw) + (cy - y) * math.sin(target_yaw)
            if abs(along) < POS_TOL or (not turn_in_place and along < 0):
                break
            hold = max(-MAX_WZ, min(MAX_WZ, K_YAW * _wrap(target_yaw - yaw))) if turn_in_place else 0.0
            self.world.command({"u": max(-MAX_U, min(MAX_U, K_POS * along)), "wz": hold})
            self._tick()
        self.stop()


@dataclass(frozen=True)
class ExecutionResult:
    """What driving one plan in the simulator gave.

    ``success``: the robot ended in the goal cell (facing the goal heading, when the maze asks
    for one) and its centre never entered a blocked cell
    (or left the grid). ``touched_wall``: the robot touched a maze wall box in some sample, even
    without entering its cell. ``cells_visited`` lists the cells the centre passed through
    (consecutive repeats dropped); ``steps`` holds, per plan step, the cell and heading observed
    after it (after the correction, when on) and the pose (x, y, yaw) they were read from.
    """

    success: bool
    final_cell: Cell
    final_heading: str
    entered_blocked: bool
    touched_wall: bool
    cells_visited: list[Cell]
    trajectory_xy: list[tuple[float, float]]
    steps: list[dict[str, object]]
    cell_size_m: float = 1.0
    backend: str = "PyBullet"  # the simulator the plan was driven in


def execute_plan(maze: Maze, plan: Sequence[str], primitives: Mapping[str, MotorPrimitive], drive: DriveSettings,
                 correction: bool) -> ExecutionResult:
    """Drive ``plan`` in a fresh maze world of ``drive.world_factory``, each step by its action's motor primitive.

    ``primitives`` maps PDDL action names to motor primitives (the grounded symbols'). Each step
    commands the primitive's twist for its ``duration_s``, then stops the base and lets it come
    to rest (SETTLE_S). With ``correction`` on, a closed-loop correction follows every step, as
    a localized real robot would do: it reads the simulator's pose (standing in for
    localization), rotates in place to the nearest grid heading, then drives along that heading
    to the centre of the cell it is in, both with saturated proportional control at ``drive.rate_hz``
    and each phase bounded to MAX_CORRECTION_S. It removes the small heading and distance errors
    an open-loop primitive leaves, which would otherwise add up over a 25-step plan; the
    sideways (cross-track) offset is not driven out, as a differential drive would need a
    turn-drive-turn manoeuvre for it, and straight moves keep it negligible. It never picks a
    cell or heading for the robot: a primitive that turns 60 degrees is squared to 90 only if
    90 is nearer than 0. The correction uses the robot's own motions: when none of ``primitives``
    turns in place (a car-like robot, :mod:`grail.domain.lattice`), it does not turn at all and only
    drives forward to a centre still ahead (the heading errors stay the arcs' own). Unknown actions
    and primitives with channels a ground base cannot follow raise ConfigError before anything is
    simulated.
    """
    steps = plan_steps(plan)
    known = _primitives_for([_action_of(step) for step in steps], primitives, drive.robot)
    turning = turns_in_place(known)
    world, walls = _maze_world(maze, drive)
    with world:
        driver = _Driver(world, walls, maze, drive)
        observed = []
        for step in steps:
            driver.run(known[_action_of(step)])
            if correction:
                driver.correct(turning)
            cell, heading = driver.observed()
            x, y, yaw = world.pose()
            observed.append({"step": step, "cell": cell, "heading": heading, "x": x, "y": y, "yaw": yaw})
        final_cell, final_heading = driver.observed()
    return ExecutionResult(
        success=(final_cell == maze.goal and not driver.entered_blocked
                 and maze.goal_facing in (None, final_heading)),
        final_cell=final_cell,
        final_heading=final_heading,
        entered_blocked=driver.entered_blocked,
        touched_wall=driver.touched_wall,
        cells_visited=driver.cells,
        trajectory_xy=driver.trajectory,
        steps=observed,
        cell_size_m=drive.cell_size_m,
        backend=backend_name(drive.world_factory),
    )


# -- the domain's meaning against the simulator -----------------------------------------------


def _maze_problem(domain: Domain, domain_text: str, maze: Maze, name: str) -> str:
    """The maze as a problem for this domain (typed when it declares types; its constants left out)."""
    return to_problem_pddl(maze, str(domain.name), name, typed=bool(domain.types),
                           domain_constants=declared_constants(domain_text))


def _atom_values(state: frozenset[str], predicate: str) -> str:
    """The arguments of the one-argument atoms of ``predicate``, e.g. "cell0102"; "none" or joined by "+"."""
    values = sorted(atom[len(predicate) + 2:-1] for atom in state if atom.startswith(f"({predicate} "))
    return "+".join(values) or "none"


def _predictions(domain: Domain, domain_text: str, maze: Maze, action: str) -> list[tuple[str, str]]:
    """The (cell, heading) outcomes the domain predicts for one action from the maze's start (sorted, unique)."""
    problem = _maze_problem(domain, domain_text, maze, "semantic_check")
    return sorted({(_atom_values(state, "at"), _atom_values(state, "facing"))
                   for _, state in successors(domain, problem, action)})


def _predicted(predictions: list[tuple[str, str]]) -> tuple[str, str]:
    if not predictions:
        return "not applicable", "not applicable"
    return " | ".join(cell for cell, _ in predictions), " | ".join(facing for _, facing in predictions)


def semantic_check(domain_text: str, primitives: Mapping[str, MotorPrimitive], action_names: Sequence[str],
                   drive: DriveSettings) -> pd.DataFrame:
    """Check the domain's meaning against the simulator: does each action do what its PDDL says?

    A domain can be valid PDDL, solve every maze, and still mean something else than the robot
    does (turnleft bound to a right turn, a move that goes backwards, a move through walls). For
    each named action and each start heading, the robot stands at the centre of an open 3x3
    maze, the action's motor primitive runs ONCE (no correction), and the cell and
    heading it ends in are compared with the PDDL prediction: the ``(at ...)`` and ``(facing
    ...)`` atoms of the state :func:`grail.pddl.validate.successors` gives for that action in that
    start state. When no grounding applies, the prediction is "not applicable" (and ``agree`` is
    False: the domain forbids what the robot can do); several differing predictions are joined by
    " | " (also a disagreement). When the primitive took the robot into a neighbouring cell, it
    runs once more with the four neighbours blocked (``blocked_cell``): the robot hits the wall
    of the cell it drove at, and a domain agrees only if the action is then not applicable, or
    predicts the cell the robot stayed in. One row per (action, start heading[, blocked]).
    """
    domain = parse_domain_text(domain_text)
    known = _primitives_for(action_names, primitives, drive.robot)
    centre = (1, 1)
    neighbours = frozenset({(0, 1), (1, 0), (1, 2), (2, 1)})
    worlds: dict[bool, tuple[MazeWorld, list[int]]] = {}
    rows = []

    def run_once(action: str, heading: str, walled: bool) -> tuple[_Driver, Maze]:
        maze = Maze(3, 3, neighbours if walled else frozenset(), centre, (0, 0), heading)
        if walled not in worlds:
            worlds[walled] = _maze_world(maze, drive)
        world, walls = worlds[walled]
        world.reset_pose(*cell_center(centre, drive.cell_size_m), YAWS[heading])
        driver = _Driver(world, walls, maze, drive)
        driver.run(known[action.lower()])
        return driver, maze

    def case(action: str, heading: str, walled: bool) -> tuple[dict, Cell]:
        """One row and the cell the robot ended in (walled: every neighbour blocked)."""
        driver, maze = run_once(action, heading, walled)
        predictions = _predictions(domain, domain_text, maze, action)
        cell, observed_heading = driver.observed()
        observed = (cell_name(cell) if maze.in_grid(cell) else "outside", observed_heading)
        predicted_cell, predicted_heading = _predicted(predictions)
        in_order = (not predictions or (predictions == [observed] and maze.is_open(cell))) if walled else \
            predictions == [observed]
        return {"action": action, "start_cell": cell_name(centre), "start_heading": heading, "blocked_cell": "",
                "predicted_cell": predicted_cell, "predicted_heading": predicted_heading, "observed_cell": observed[0],
                "observed_heading": observed[1], "touched_wall": bool(walled and driver.touched_wall),
                "agree": in_order}, cell

    try:
        for action in action_names:
            for heading in DIRECTIONS:
                row, cell = case(action, heading, walled=False)
                rows.append(row)
                if cell in neighbours:
                    rows.append({**case(action, heading, walled=True)[0], "blocked_cell": cell_name(cell)})
    finally:
        for world, _ in worlds.values():
            world.close()
    return pd.DataFrame(rows)


def disagreements(table: pd.DataFrame, labels: Mapping[str, str] | None = None) -> list[str]:
    """Each row of a semantic check where the domain and the robot differ, in words (one line each).

    ``labels`` names the symbol whose primitive drove each action (action -> symbol name).
    """
    labels = {k.lower(): v for k, v in (labels or {}).items()}
    lines = []
    for row in table[~table["agree"].astype(bool)].to_dict("records"):
        action = str(row["action"])
        start = f"{action} from {row['start_cell']} facing {row['start_heading']}"
        if row.get("blocked_cell"):
            start += f" with {row['blocked_cell']} blocked"
        outcomes = [f"{cell} facing {heading}" for cell, heading in
                    zip(str(row["predicted_cell"]).split(" | "), str(row["predicted_heading"]).split(" | "))]
        if row["predicted_cell"] == "not applicable":
            predicts = "is not applicable in the domain"
        elif len(outcomes) > 1:
            predicts = f"allows {len(outcomes)} outcomes ({', '.join(outcomes)})"
        else:
            predicts = f"predicts {outcomes[0]}"
        primitive = f"the robot, driven with the '{labels.get(action.lower(), action)}' primitive,"
        if row.get("blocked_cell") and row.get("touched_wall"):
            observed = (f"{primitive} hit the wall of the blocked cell {row['blocked_cell']} and stayed in "
                        f"{row['observed_cell']} facing {row['observed_heading']}")
        else:
            observed = f"{primitive} ended in {row['observed_cell']} facing {row['observed_heading']}"
        lines.append(f"{start} {predicts}; {observed}.")
    return lines


def agreement(table: pd.DataFrame) -> dict[str, float]:
    """The fraction of start states in which each action did what the domain predicts."""
    return {str(action): float(agree.mean()) for action, agree in table.groupby("action", sort=False)["agree"]}


def plan_cells(domain_text: str, maze: Maze, plan: Sequence[str]) -> list[Cell]:
    """The cells a plan passes through, start first, by replaying it with the plan validator."""
    domain = parse_domain_text(domain_text)
    problem = _maze_problem(domain, domain_text, maze, "plan_cells")
    return cells_visited(replay(domain, problem, plan, predicate=ROBOT_AT))


# -- figures ----------------------------------------------------------------------------------


def path_figure(maze: Maze, result: ExecutionResult, path: Path) -> Path:
    """Fig. 6C as a top view: the maze and the trajectory the robot drove through it."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 5.5 * maze.rows / maze.cols + 0.6))
    ax = fig.add_subplot()
    draw_maze(ax, maze, result.cell_size_m)
    xs, ys = zip(*result.trajectory_xy) if result.trajectory_xy else ((), ())
    ax.plot(xs, ys, color="tab:red", lw=1.5, label="driven path")
    verdict = "reached the goal" if result.success else "did not reach the goal"
    ax.set_title(f"Plan executed in {result.backend}: {verdict}" + (" (touched a wall)" if result.touched_wall else ""),
                 fontsize=9)
    ax.legend(handles=maze_legend_handles(ax), loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=4, fontsize=8,
              frameon=False)
    return save_figure(fig, path)
