"""What every simulator world shares, whatever its physics engine: the robot models and :class:`WorldBase`.

:class:`~grail.sim.pybullet_sim.PyBulletWorld` and :class:`~grail.sim.drake_sim.DrakeWorld`
both derive from :class:`WorldBase`, so the data collection and the maze execution run
unchanged on either. Nothing here imports a physics engine.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Self

from grail.errors import ConfigError

MODELS_DIR = Path(__file__).parent / "models"
"""Robot model files ship inside the package (see ``tool.setuptools.package-data``)."""


@dataclass(frozen=True)
class RobotModel:
    """What the Python side needs to know about a robot model file to drive it.

    The geometry numbers must match the URDF (a test checks them against the loaded model).
    """

    urdf: str
    spawn_z_m: float  # base height when resting on the ground
    drive: str = "wheels"  # "wheels": differential-drive wheel motors; "force": holonomic base controller
    left_wheel_joint: str = ""
    right_wheel_joint: str = ""
    wheel_radius_m: float = 0.0
    track_width_m: float = 0.0
    wheel_torque_limit_nm: float = 0.0  # per wheel: bounds acceleration, so transitions take a few samples
    max_force_n: float = 0.0  # "force" drive: planar force limit (bounds acceleration)
    max_torque_nm: float = 0.0  # "force" drive: yaw torque limit
    velocity_gain: float = 0.0  # "force" drive: 1/s, how fast the twist error is closed
    lateral_motion: bool = False  # can the base follow a v (sideways) command?


ROBOTS: dict[str, RobotModel] = {
    "diffdrive": RobotModel(
        urdf="diffdrive.urdf",
        left_wheel_joint="left_wheel_joint",
        right_wheel_joint="right_wheel_joint",
        wheel_radius_m=0.10,
        track_width_m=0.46,
        wheel_torque_limit_nm=4.0,
        spawn_z_m=0.10,
    ),
    "omni": RobotModel(
        urdf="omni.urdf",
        spawn_z_m=0.10,
        drive="force",
        max_force_n=60.0,
        max_torque_nm=8.0,
        velocity_gain=25.0,
        lateral_motion=True,
    ),
}

WALL_THICKNESS_M = 0.10
WALL_HEIGHT_M = 0.50


def robot_model(name: str) -> RobotModel:
    if name not in ROBOTS:
        raise ConfigError(f"simulator.robot={name!r}: unknown robot model; choose one of {', '.join(sorted(ROBOTS))}")
    return ROBOTS[name]


def check_twist(robot: str, twist: Mapping[str, float], where: str = "twist") -> None:
    """Reject a twist the robot cannot follow (a sideways v on a differential drive)."""
    v = float(twist.get("v", 0.0))
    if v != 0.0 and not robot_model(robot).lateral_motion:
        raise ConfigError(f"{where}.v={v!r}: robot {robot!r} is a differential drive and cannot move sideways; use v=0")


class WorldBase:
    """What every simulator world shares, whatever its physics engine.

    A subclass calls :meth:`__init__` first, builds its scene (setting ``wall_ids``, e.g. with
    :meth:`_build_room`) and provides the engine calls ``close``, ``add_box``, ``set_twist``,
    ``step``, ``sample`` and ``in_collision_with``; the base controller (the acceleration-limited
    ramp), the clock, the room and the fixed-rate drive loop are written once here.
    """

    wall_ids: list[int]

    def __init__(self, robot: str, room_size_m: float, physics_hz: int, max_linear_accel: float,
                 max_angular_accel: float) -> None:
        self.model = robot_model(robot)
        # The base controller's acceleration limits (0 = none): a command is ramped towards,
        # as a real base does, so transitions between actions are gradual.
        self.accel_limits = {"u": float(max_linear_accel), "v": float(max_linear_accel), "wz": float(max_angular_accel)}
        self._target: dict[str, float] = {"u": 0.0, "v": 0.0, "wz": 0.0}
        self._command: dict[str, float] = dict(self._target)
        self.robot_name = robot
        self.room_size_m = float(room_size_m)
        self.physics_hz = int(physics_hz)
        self._steps = 0

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()

    def _build_room(self, side: float) -> list[int]:
        """Four thin walls whose inner faces enclose a ``side`` x ``side`` square centred at the origin."""
        offset = side / 2.0 + WALL_THICKNESS_M / 2.0
        length = side + 2.0 * WALL_THICKNESS_M
        return [
            self.add_box((offset, 0.0), (WALL_THICKNESS_M, length, WALL_HEIGHT_M)),
            self.add_box((-offset, 0.0), (WALL_THICKNESS_M, length, WALL_HEIGHT_M)),
            self.add_box((0.0, offset), (length, WALL_THICKNESS_M, WALL_HEIGHT_M)),
            self.add_box((0.0, -offset), (length, WALL_THICKNESS_M, WALL_HEIGHT_M)),
        ]

    @property
    def time_s(self) -> float:
        """Simulated time since the world was built (s), counted in physics steps."""
        return self._steps / self.physics_hz

    def command(self, twist: Mapping[str, float]) -> None:
        """Set the target twist; :meth:`step` ramps the wheel command to it within the acceleration limits."""
        check_twist(self.robot_name, twist)
        self._target = {k: float(twist.get(k, 0.0)) for k in self._target}
        if not any(self.accel_limits.values()):
            self._command = dict(self._target)
            self.set_twist(self._command)

    def _ramp(self) -> None:
        dt = 1.0 / self.physics_hz
        changed = False
        for key, target in self._target.items():
            current, limit = self._command[key], self.accel_limits[key]
            if current != target:
                delta = target - current
                if limit > 0 and abs(delta) > limit * dt:
                    delta = math.copysign(limit * dt, delta)
                self._command[key] = current + delta
                changed = True
        if changed:
            self.set_twist(self._command)

    def drive(self, twist: Mapping[str, float], duration_s: float, rate_hz: float) -> list[dict[str, float]]:
        """Hold ``twist`` for ``duration_s`` and return a sample every 1/rate_hz s (taken at the start of each interval)."""
        substeps = substeps_per_sample(self.physics_hz, rate_hz)
        self.command(twist)
        samples = []
        for _ in range(round(duration_s * rate_hz)):
            samples.append(self.sample())
            self.step(substeps)
        return samples

    def touches_room_walls(self) -> bool:
        """Whether the robot touched one of the room's four walls in the last physics step."""
        return self.in_collision_with(self.wall_ids)


def substeps_per_sample(physics_hz: int, rate_hz: float) -> int:
    """Physics steps per sample; physics_hz must be a whole multiple of rate_hz."""
    ratio = physics_hz / rate_hz
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9:
        raise ConfigError(
            f"simulator.physics_hz={physics_hz!r}: must be a positive whole multiple of rate_hz={rate_hz!r}"
        )
    return n
