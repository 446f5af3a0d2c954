"""The grid a robot's own motions fit: a lattice one turning radius wide for a robot with no turn in place.

The maze vocabulary turns the robot a quarter turn in place, or moves it one cell. A robot that can
only turn while driving (a car, a differential drive told never to spin) has neither: a quarter
arc of radius R moves it R ahead and R aside. On cells R wide that is exactly the centre of the
cell ahead and aside, facing a quarter turn away, and a forward step of R is one cell: the state
lattice of car-like planning. So for such a robot the cell is the measured turning radius, the
forward step is re-grounded to it, and the mazes are drawn so that the robot's own moves solve
them. Where no one cell fits (arcs of different radii, a turn of another angle than a quarter,
the cell size fixed by the config, cells narrower than the simulated robot sweeps, mazes wider than
the simulated ground), the run is refused with the cause and the way out before the domain prompt
is sent, not after its repairs run out; a simulated robot's commands are checked so before the run
folder is made (:meth:`grail.stages.domain.DomainStage.check_parts`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from grail.domain.reference import nominal_moves
from grail.errors import ConfigError
from grail.sim.maze_world import BLOCK_FILL, STILL, planar_speeds, spins_in_place
from grail.sim.world import robot_model
from grail.symbols.grounding import GroundedSymbol
from grail.tasks.base import TaskFamily

RADIUS_SPREAD = 0.2
"""Arcs whose turning radii differ by more than this share of their mean fit no one cell."""

GROUND_HALF_M = 100.0  # the simulated ground reaches this far from the maze's first cell (models/plane.urdf, Drake's)
CLEARANCE_M = 0.1  # what the inner wheel must clear the blocked cell's box by (the arcs' tracking error, driven open-loop)


def min_turning_radius(robot: str) -> float:
    """The tightest quarter arc the simulated robot drives on its lattice without touching a wall: the arc bends
    round the centre of the (maybe blocked) cell beside its start, whose box reaches ``BLOCK_FILL / sqrt 2`` of a
    cell towards it at the diagonal; the inner wheel passes half the track inside the arc (a robot without a
    track, the holonomic one, has no such bound)."""
    half_track = robot_model(robot).track_width_m / 2
    return (half_track + CLEARANCE_M) / (1 - BLOCK_FILL / math.sqrt(2)) if half_track else 0.0


@dataclass(frozen=True)
class Lattice:
    """The cell size the robot's motions fit, and the arcs it was scaled to (empty: the robot turns in place,
    the configured cell stands)."""

    cell_size_m: float
    radii: dict[str, float]  # arc (a symbol's or a command's name) -> its turning radius (m)

    @property
    def scaled(self) -> bool:
        return bool(self.radii)

    def describe(self, symbols: Sequence[GroundedSymbol]) -> str:
        """The summary line of a scaled lattice, with the steps the symbols (on it) were re-grounded to."""
        arcs = ", ".join(f"{name!r} {radius:.2f} m" for name, radius in self.radii.items())
        steps = "; ".join(f"{s.name!r} {s.primitive.duration_s:.2f} s = {s.primitive.step}" for s in symbols
                          if s.primitive is not None and s.primitive.kind == "translation")
        return (f"lattice: no turn in place, so cells are the measured turning radius wide ({self.cell_size_m:.2f} m; "
                f"{arcs}): a quarter arc ends in the cell ahead and aside, a forward step is one cell"
                + (f" ({steps})" if steps else ""))


def fit_lattice(twists: Mapping[str, Mapping[str, float]], cell_size_m: float, turn_angle_deg: float,
                mode: str, source: str, robot: str) -> Lattice:
    """The lattice the moving twists (name -> body twist) fit, or ConfigError naming the cause and the way out.

    A robot with a turn in place (a yaw rate without a speed), or without any arc, keeps ``cell_size_m``.
    ``mode`` "turning_radius" scales the cell to the arcs' mean radius; "fixed" keeps ``cell_size_m`` and
    refuses arcs that do not end on it. ``source`` names what the twists are ("its symbols", "its commands"),
    ``robot`` the simulated robot that drives the mazes (a lattice narrower than it sweeps is refused).
    """
    speeds = {name: planar_speeds(twist) for name, twist in twists.items()}
    spins = [name for name, twist in twists.items() if spins_in_place(twist)]
    radii = {name: speed / rate for name, (speed, rate) in speeds.items() if rate > STILL and speed > STILL}
    if spins or not radii:
        return Lattice(cell_size_m, {})
    arcs = ", ".join(f"{name!r} {radius:.2f} m" for name, radius in radii.items())
    cause = (f"the robot has no turn in place: {source} turn only while driving (turning radius {arcs}), so a "
             "quarter turn ends a radius ahead and a radius aside, never in its own cell")
    if turn_angle_deg != 90:
        raise ConfigError(f"{cause}; symbols.grounding.turn_angle_deg={turn_angle_deg:g} makes its turns end off any "
                          "grid cell: set symbols.grounding.turn_angle_deg=90")
    low, high = min(radii.values()), max(radii.values())
    mean = sum(radii.values()) / len(radii)
    if high - low > RADIUS_SPREAD * mean:
        raise ConfigError(f"{cause}; no one cell size fits arcs of {low:.2f} m and {high:.2f} m (more than "
                          f"{RADIUS_SPREAD:.0%} apart): give the arcs one radius (speed / yaw rate alike in "
                          "actuation.commands) or add a turn in place, or run stages=[simulate,symbols] for the "
                          "symbols alone")
    cell = round(mean, 2)
    if mode == "fixed" and abs(mean - cell_size_m) > RADIUS_SPREAD * cell_size_m:
        seconds = max(math.pi / 2 / speeds[name][1] for name in radii)
        raise ConfigError(f"{cause}; a quarter arc of {seconds:.1f} s fits no {cell_size_m:g} m cell "
                          f"(symbols.grounding.cell_size_m with domain.lattice=fixed): set domain.lattice=turning_radius "
                          f"(cells {cell:.2f} m wide) or symbols.grounding.cell_size_m={cell:.2f}")
    tightest = min_turning_radius(robot)
    if low < tightest:
        raise ConfigError(f"{cause}; cells {cell:.2f} m wide are narrower than the simulated robot "
                          f"(simulator.robot={robot}) sweeps on a quarter arc (a radius of at least {tightest:.2f} m): "
                          "give the arcs a wider radius (a lower yaw rate in actuation.commands) or add a turn in place")
    return Lattice(cell if mode == "turning_radius" else cell_size_m, radii)


def symbols_lattice(symbols: Sequence[GroundedSymbol], cell_size_m: float, turn_angle_deg: float,
                    mode: str, robot: str) -> Lattice:
    """The lattice of the grounded symbols' primitives (see :func:`fit_lattice`)."""
    twists = {s.name: s.primitive.twist for s in symbols if s.primitive is not None and not s.is_null}
    return fit_lattice(twists, cell_size_m, turn_angle_deg, mode, "its symbols", robot)


def on_lattice(symbols: Sequence[GroundedSymbol], lattice: Lattice) -> list[GroundedSymbol]:
    """The symbols with each step restated on the lattice: a translation one cell of it, an arc's end named."""
    if not lattice.scaled:
        return list(symbols)
    fitted = []
    for s in symbols:
        p = s.primitive
        if p is not None and p.kind == "translation":
            speed = planar_speeds(p.twist)[0]
            p = replace(p, duration_s=round(lattice.cell_size_m / speed, 3), step=f"one cell ({lattice.cell_size_m:g} m)")
        elif p is not None and s.name in lattice.radii:
            backing = float(p.twist.get("u", 0.0)) < 0
            side = "left" if (float(p.twist.get("wz", 0.0)) > 0) != backing else "right"
            p = replace(p, step=f"a 90 degree arc of radius {lattice.radii[s.name]:.2f} m, ending one cell "
                                f"{'behind' if backing else 'ahead'} and one to the {side}")
        fitted.append(replace(s, primitive=p))
    return fitted


def check_ground(task: TaskFamily, lattice: Lattice) -> None:
    """A scaled lattice whose mazes reach past the simulated ground the plans are driven on is refused (the robot
    would drive off its edge)."""
    side = max(getattr(task, "rows", 0), getattr(task, "cols", 0))
    if lattice.scaled and (side - 0.5) * lattice.cell_size_m > GROUND_HALF_M:
        fits = math.floor(GROUND_HALF_M / lattice.cell_size_m + 0.5)
        raise ConfigError(f"lattice: cells {lattice.cell_size_m:.2f} m wide (the measured turning radius) make a "
                          f"{task.rows}x{task.cols} maze reach {(side - 0.5) * lattice.cell_size_m:.0f} m from its "
                          f"first cell, past the simulated ground the execution stage drives on ({GROUND_HALF_M:g} m): "
                          + (f"set task.rows and task.cols to at most {fits}, or " if fits >= 2 else "")
                          + "leave execution out of stages")


def fitted_task(task: TaskFamily, symbols: Sequence[GroundedSymbol], lattice: Lattice) -> TaskFamily:
    """The task family with instances the robot's moves on the lattice can solve (a scaled lattice only, and
    only for a family that can draw them: ``fitted(moves)``)."""
    fit = getattr(task, "fitted", None)
    if not lattice.scaled or fit is None:
        return task
    primitives = {s.identifier: s.primitive for s in symbols if s.primitive is not None and not s.is_null}
    return fit(nominal_moves(primitives, lattice.cell_size_m))
