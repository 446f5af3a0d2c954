"""Drake simulator: the same differential-drive base as in PyBullet, simulated by Drake's MultibodyPlant.

The paper collects its data in Drake. :class:`DrakeWorld` offers what :class:`~grail.sim.pybullet_sim.
PyBulletWorld` offers (both are :class:`~grail.sim.world.WorldBase`: boxes, pose, sample, command,
step, contacts), so the data collection and the maze execution of :mod:`grail.sim.maze_world` run
unchanged on either backend.
:class:`DrakeSimulator` takes the PyBullet simulator's settings (and their checks) and produces
the same 13-value table at the same rate.

The robot model is ``models/diffdrive_drake.urdf`` (the PyBullet model with Drake's contact
properties). The wheels are velocity-controlled by Drake's implicit PD actuators (no position
term) with the model's torque limit, as PyBullet's VELOCITY_CONTROL motors are. Drake is an
optional extra: without it, building a Drake simulator or world raises a ConfigError naming it.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from types import ModuleType
from typing import Any

import numpy as np

from grail.errors import ConfigError
from grail.sim.pybullet_sim import PyBulletSimulator
from grail.sim.world import MODELS_DIR, WorldBase, check_twist

log = logging.getLogger(__name__)

DRAKE_EXTRA = "pip install -e '.[drake]'"
DRAKE_MODELS = {"diffdrive": "diffdrive_drake.urdf"}
"""Drake's model file of each robot in :data:`grail.sim.world.ROBOTS` (same geometry and inertia)."""

WHEEL_VELOCITY_GAIN = 50.0
"""N*m*s/rad of the wheels' velocity controller: stiff, so the torque limit sets the acceleration."""
GROUND_FRICTION = 1.0  # as PyBullet's plane.urdf
GROUND_SIZE_M = 200.0  # a thick box as the ground (Drake's half-space gives a warning per world)


def import_drake() -> ModuleType:
    """pydrake.all, or a ConfigError that names the optional extra to install."""
    try:
        import pydrake.all as drake
    except ImportError:
        raise ConfigError(f"simulator=drake: pydrake is not installed; install the Drake extra with {DRAKE_EXTRA}") from None
    return drake


class DrakeWorld(WorldBase):
    """A Drake diagram (MultibodyPlant + SceneGraph) holding a ground, a square room and the robot.

    Drake fixes a plant's geometry when it is finalized, so boxes are collected first and the
    diagram is built on the first call that needs the simulation (pose, sample, step, ...);
    :meth:`add_box` after that raises RuntimeError. Same constructor and methods as
    :class:`~grail.sim.pybullet_sim.PyBulletWorld`; use it as a context manager too.
    """

    def __init__(
        self,
        robot: str,
        room_size_m: float,
        physics_hz: int,
        start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        max_linear_accel: float = 0.0,
        max_angular_accel: float = 0.0,
    ) -> None:
        self._drake = import_drake()
        if robot not in DRAKE_MODELS:
            raise ConfigError(f"simulator.robot={robot!r}: no Drake model; choose one of {', '.join(sorted(DRAKE_MODELS))}")
        super().__init__(robot, room_size_m, physics_hz, max_linear_accel, max_angular_accel)
        self._start_pose = tuple(float(v) for v in start_pose)
        self._boxes: list[tuple[tuple[float, float], tuple[float, float, float]]] = []
        self._geometry: list[Any] = []  # GeometryId of each box, by box id, once built
        self._simulator: Any = None
        self._closed = False
        self.wall_ids: list[int] = self._build_room(self.room_size_m)

    # -- lifetime ---------------------------------------------------------------------------

    def close(self) -> None:
        """Drop the diagram (idempotent); the world cannot be used afterwards."""
        self._simulator = None
        self._closed = True

    # -- scene ------------------------------------------------------------------------------

    def add_box(self, center_xy: tuple[float, float], size_xyz: tuple[float, float, float]) -> int:
        """A static box standing on the ground (room and maze walls); returns its id for contact checks."""
        if self._simulator is not None or self._closed:
            raise RuntimeError("DrakeWorld.add_box: the simulation has started (or the world is closed); add every box first")
        self._boxes.append(((float(center_xy[0]), float(center_xy[1])), tuple(float(s) for s in size_xyz)))
        return len(self._boxes) - 1

    def _build(self) -> None:
        """Finalize the plant with every box added so far and start a simulator at the start pose."""
        d = self._drake
        builder = d.DiagramBuilder()
        plant, scene_graph = d.AddMultibodyPlant(
            d.MultibodyPlantConfig(time_step=1.0 / self.physics_hz, discrete_contact_approximation="sap"), builder)
        (instance,) = d.Parser(plant).AddModels(str(MODELS_DIR / DRAKE_MODELS[self.robot_name]))
        world = plant.world_body()
        plant.RegisterCollisionGeometry(world, d.RigidTransform([0.0, 0.0, -0.5]), d.Box(GROUND_SIZE_M, GROUND_SIZE_M, 1.0),
                                        "ground", d.CoulombFriction(GROUND_FRICTION, GROUND_FRICTION))
        friction = d.CoulombFriction(0.5, 0.5)  # PyBullet's default for a body
        for index, ((x, y), (sx, sy, sz)) in enumerate(self._boxes):
            pose = d.RigidTransform([x, y, sz / 2.0])
            self._geometry.append(plant.RegisterCollisionGeometry(world, pose, d.Box(sx, sy, sz), f"box{index}", friction))
        wheels = []
        for joint_name in (self.model.left_wheel_joint, self.model.right_wheel_joint):
            joint = plant.GetJointByName(joint_name, instance)
            actuator = plant.AddJointActuator(f"{joint_name}_motor", joint, self.model.wheel_torque_limit_nm)
            actuator.set_controller_gains(d.PdControllerGains(p=0.0, d=WHEEL_VELOCITY_GAIN))
            wheels.append(joint)
        plant.Finalize()
        diagram = builder.Build()
        simulator = d.Simulator(diagram)
        context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        plant.get_actuation_input_port(instance).FixValue(context, np.zeros(2))
        self._plant, self._scene_graph, self._instance, self._wheels = plant, scene_graph, instance, wheels
        self._base = plant.GetBodyByName("base_link", instance)
        self._context = context
        self._scene_context = scene_graph.GetMyContextFromRoot(simulator.get_mutable_context())
        self._desired = plant.get_desired_state_input_port(instance)
        self._simulator = simulator
        self._place(*self._start_pose)
        simulator.Initialize()

    def _ready(self) -> None:
        if self._closed:
            raise RuntimeError("DrakeWorld is closed")
        if self._simulator is None:
            self._build()

    # -- robot state ------------------------------------------------------------------------

    def _place(self, x: float, y: float, yaw: float) -> None:
        d = self._drake
        pose = d.RigidTransform(d.RollPitchYaw(0.0, 0.0, yaw), [x, y, self.model.spawn_z_m])
        self._plant.SetFreeBodyPose(self._context, self._base, pose)
        self._plant.SetFreeBodySpatialVelocity(self._context, self._base, d.SpatialVelocity(np.zeros(3), np.zeros(3)))
        for joint in self._wheels:
            joint.set_angle(self._context, 0.0)
            joint.set_angular_rate(self._context, 0.0)
        self._command = {k: 0.0 for k in self._command}
        self._target = dict(self._command)
        self.set_twist({})

    def reset_pose(self, x: float, y: float, yaw: float) -> None:
        """Put the robot at rest at (x, y) facing ``yaw`` (rad), e.g. at a maze's start cell."""
        if self._simulator is None:
            self._start_pose = (float(x), float(y), float(yaw))
            self._ready()
        else:
            self._place(x, y, yaw)

    def pose(self) -> tuple[float, float, float]:
        """Planar pose (x, y, yaw) of the base in the world frame."""
        self._ready()
        pose = self._plant.EvalBodyPoseInWorld(self._context, self._base)
        yaw = self._drake.RollPitchYaw(pose.rotation()).yaw_angle()
        return float(pose.translation()[0]), float(pose.translation()[1]), float(yaw)

    def sample(self) -> dict[str, float]:
        """The 13 values of :data:`grail.trajectory.COLUMNS` now, velocities in the BODY frame."""
        self._ready()
        pose = self._plant.EvalBodyPoseInWorld(self._context, self._base)
        velocity = self._plant.EvalBodySpatialVelocityInWorld(self._context, self._base)
        body_from_world = pose.rotation().matrix().T
        u, v, w = body_from_world @ velocity.translational()
        wx, wy, wz = body_from_world @ velocity.rotational()
        rpy = self._drake.RollPitchYaw(pose.rotation())
        x, y, z = pose.translation()
        return {
            "t": self.time_s,
            "x": float(x), "y": float(y), "z": float(z),
            "u": float(u), "v": float(v), "w": float(w),
            "wx": float(wx), "wy": float(wy), "wz": float(wz),
            "pitch": float(rpy.pitch_angle()), "roll": float(rpy.roll_angle()), "yaw": float(rpy.yaw_angle()),
        }  # fmt: skip

    # -- actuation --------------------------------------------------------------------------

    def set_twist(self, twist: Mapping[str, float]) -> None:
        """Command the body twist {u, v, wz} as wheel speeds (differential-drive inverse kinematics)."""
        check_twist(self.robot_name, twist)
        if self._simulator is None:
            return  # applied by _place when the diagram is built (the base starts at rest)
        u = float(twist.get("u", 0.0))
        wz = float(twist.get("wz", 0.0))
        half_track = self.model.track_width_m / 2.0
        left = (u - wz * half_track) / self.model.wheel_radius_m
        right = (u + wz * half_track) / self.model.wheel_radius_m
        # Desired state [q_left, q_right, v_left, v_right]; the positions are ignored (p = 0).
        self._desired.FixValue(self._context, np.array([0.0, 0.0, left, right]))

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps of 1/physics_hz s, ramping the command towards its target."""
        self._ready()
        if not any(self.accel_limits.values()):  # nothing to ramp: one call for all n steps
            self._steps += n
            self._simulator.AdvanceTo(self._steps / self.physics_hz)
            return
        for _ in range(n):
            self._ramp()
            self._steps += 1
            self._simulator.AdvanceTo(self._steps / self.physics_hz)

    def in_collision_with(self, body_ids: Iterable[int]) -> bool:
        """Whether the robot penetrates any of the boxes ``body_ids`` now (e.g. a maze wall)."""
        self._ready()
        wanted = {self._geometry[i] for i in body_ids}
        if not wanted:
            return False
        query = self._scene_graph.get_query_output_port().Eval(self._scene_context)
        return any(pair.id_A in wanted or pair.id_B in wanted for pair in query.ComputePointPairPenetration())


class DrakeSimulator(PyBulletSimulator):
    """Runs an actuation sequence on the Drake robot and returns the odometry table.

    The settings, their checks, the labelling (row k is labelled with the action that produced
    it) and the seeded sensor noise are the PyBullet simulator's; only the physics differ.
    """

    world_factory = DrakeWorld
    """The world class the sequence runs in and plans are driven in."""
    backend = "Drake"

    def __init__(self, **settings: Any) -> None:
        import_drake()  # fail at construction, before any file is written
        super().__init__(**settings)
