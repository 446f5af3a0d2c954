"""PyBullet simulator: a differential-drive base in an empty room, logged as the 13-value table.

The paper simulates a MOVO in Drake; this stage stands in a small differential-drive base of our
own (``models/diffdrive.urdf``) in PyBullet. :class:`PyBulletWorld` owns one physics client and
knows how to drive and read the robot (what every world shares is :class:`~grail.sim.world.WorldBase`);
:class:`PyBulletSimulator` runs an :class:`~grail.sim.actuation.ActuationSequence` in a fresh
world and returns the table (:data:`grail.trajectory.COLUMNS` plus the evaluation column).
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from collections.abc import Iterable, Iterator, Mapping

import numpy as np
import pandas as pd
from tqdm import tqdm


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """PyBullet's C code prints banners ("pybullet build time", "argv[0]=") straight to fds 1 and 2;
    they would break the terminal summary and progress bars, so both are parked on /dev/null."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)


with _quiet_stdout():
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

from grail.sim.actuation import ActuationSequence
from grail.sim.world import MODELS_DIR, WorldBase, check_twist, substeps_per_sample
from grail.trajectory import COLUMNS, EVAL_COLUMN

log = logging.getLogger(__name__)
GROUND_URDF = "plane.urdf"  # models/plane.urdf: the ground slab


class PyBulletWorld(WorldBase):
    """One private PyBullet client (DIRECT mode) holding a ground plane, a square room and the robot.

    A private client (never the global one) lets several worlds live in one process, e.g. one
    for data collection and one per maze when plans are executed later. Use it as a context
    manager so the client is disconnected even when a stage fails. The robot, room and physics
    rate are the caller's (a simulator's settings, the execution stage's rate: no default to drift);
    by default the robot starts at the room centre and its controller has no acceleration limit.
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
        super().__init__(robot, room_size_m, physics_hz, max_linear_accel, max_angular_accel)
        with _quiet_stdout():
            self._p: BulletClient | None = BulletClient(connection_mode=pybullet.DIRECT)
        p = self._p
        p.setGravity(0.0, 0.0, -9.81)
        p.setTimeStep(1.0 / self.physics_hz)
        self.plane_id: int = p.loadURDF(str(MODELS_DIR / GROUND_URDF))  # the project's own, not pybullet_data's
        self.wall_ids: list[int] = self._build_room(self.room_size_m)
        x, y, yaw = start_pose
        self.robot_id: int = p.loadURDF(
            str(MODELS_DIR / self.model.urdf),
            basePosition=(x, y, self.model.spawn_z_m),
            baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,  # else PyBullet recomputes inertia from the shapes
        )
        joints = {p.getJointInfo(self.robot_id, j)[1].decode(): j for j in range(p.getNumJoints(self.robot_id))}
        self._wheels: tuple[int, ...] = ()
        if self.model.drive == "wheels":
            self._wheels = (joints[self.model.left_wheel_joint], joints[self.model.right_wheel_joint])
        else:
            dynamics = p.getDynamicsInfo(self.robot_id, -1)
            links = sum(p.getDynamicsInfo(self.robot_id, j)[0] for j in range(p.getNumJoints(self.robot_id)))
            self._mass, self._izz = dynamics[0] + links, dynamics[2][2]
        self._twist: dict[str, float] = {"u": 0.0, "v": 0.0, "wz": 0.0}
        # PyBullet adds a little linear/angular damping to every body by default; a real base has
        # none, and damping would bias the measured velocities below the command.
        p.changeDynamics(self.robot_id, -1, linearDamping=0.0, angularDamping=0.0)
        self.set_twist({})

    # -- lifetime ---------------------------------------------------------------------------

    @property
    def client(self) -> BulletClient:
        """The underlying client, for callers that need a PyBullet call this class does not wrap."""
        if self._p is None:
            raise RuntimeError("PyBulletWorld is closed")
        return self._p

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if self._p is not None:
            self._p.disconnect()
            self._p = None

    # -- scene ------------------------------------------------------------------------------

    def add_box(self, center_xy: tuple[float, float], size_xyz: tuple[float, float, float]) -> int:
        """A static box standing on the ground (room and maze walls); returns its body id."""
        p = self.client
        half = [s / 2.0 for s in size_xyz]
        shape = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        visual = p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=(0.8, 0.8, 0.8, 1.0))
        return p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual,
            basePosition=(center_xy[0], center_xy[1], half[2]),
        )

    # -- robot state ------------------------------------------------------------------------

    def reset_pose(self, x: float, y: float, yaw: float) -> None:
        """Put the robot at rest at (x, y) facing ``yaw`` (rad), e.g. at a maze's start cell."""
        p = self.client
        p.resetBasePositionAndOrientation(
            self.robot_id, (x, y, self.model.spawn_z_m), p.getQuaternionFromEuler((0.0, 0.0, yaw))
        )
        p.resetBaseVelocity(self.robot_id, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for joint in self._wheels:
            p.resetJointState(self.robot_id, joint, 0.0, 0.0)
        self.set_twist({})

    def pose(self) -> tuple[float, float, float]:
        """Planar pose (x, y, yaw) of the base in the world frame."""
        p = self.client
        pos, orn = p.getBasePositionAndOrientation(self.robot_id)
        return pos[0], pos[1], p.getEulerFromQuaternion(orn)[2]

    def sample(self) -> dict[str, float]:
        """The 13 values of :data:`grail.trajectory.COLUMNS` now, velocities in the BODY frame.

        PyBullet reports base velocities in the world frame; the paper's u, v, w and wx, wy, wz
        are body-axis quantities, so both vectors are rotated by the inverse base orientation.
        """
        p = self.client
        pos, orn = p.getBasePositionAndOrientation(self.robot_id)
        lin, ang = p.getBaseVelocity(self.robot_id)
        world_from_body = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        u, v, w = world_from_body.T @ np.asarray(lin)
        wx, wy, wz = world_from_body.T @ np.asarray(ang)
        roll, pitch, yaw = p.getEulerFromQuaternion(orn)
        return {
            "t": self.time_s,
            "x": pos[0], "y": pos[1], "z": pos[2],
            "u": float(u), "v": float(v), "w": float(w),
            "wx": float(wx), "wy": float(wy), "wz": float(wz),
            "pitch": pitch, "roll": roll, "yaw": yaw,
        }  # fmt: skip

    # -- actuation --------------------------------------------------------------------------

    def set_twist(self, twist: Mapping[str, float]) -> None:
        """Command the body twist {u, v, wz} as wheel speeds (differential-drive inverse kinematics).

        The wheels are velocity-controlled with a torque limit, so the base accelerates over a
        few samples instead of jumping to the new speed.
        """
        check_twist(self.robot_name, twist)
        self._twist = {k: float(twist.get(k, 0.0)) for k in ("u", "v", "wz")}
        if self.model.drive == "force":
            return  # applied every physics step by _apply_base_force
        u = float(twist.get("u", 0.0))
        wz = float(twist.get("wz", 0.0))
        half_track = self.model.track_width_m / 2.0
        left = (u - wz * half_track) / self.model.wheel_radius_m
        right = (u + wz * half_track) / self.model.wheel_radius_m
        torque = self.model.wheel_torque_limit_nm
        self.client.setJointMotorControlArray(
            self.robot_id,
            list(self._wheels),
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[left, right],
            forces=[torque, torque],
        )

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps of 1/physics_hz s, ramping the command towards its target."""
        p = self.client
        for _ in range(n):
            self._ramp()
            if self.model.drive == "force":
                self._apply_base_force()
            p.stepSimulation()
        self._steps += n

    def _apply_base_force(self) -> None:
        """The holonomic base controller: force and yaw torque towards the commanded body twist.

        External forces last one physics step in PyBullet, so this runs before every step.
        """
        p, m = self.client, self.model
        pos, orn = p.getBasePositionAndOrientation(self.robot_id)
        lin, ang = p.getBaseVelocity(self.robot_id)
        world_from_body = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        body_lin = world_from_body.T @ np.asarray(lin)
        error = np.array([self._twist["u"] - body_lin[0], self._twist["v"] - body_lin[1], 0.0])
        force = self._mass * m.velocity_gain * error
        norm = float(np.linalg.norm(force))
        if norm > m.max_force_n:
            force *= m.max_force_n / norm
        torque = float(np.clip(self._izz * m.velocity_gain * (self._twist["wz"] - ang[2]), -m.max_torque_nm,
                               m.max_torque_nm))
        p.applyExternalForce(self.robot_id, -1, (world_from_body @ force).tolist(), pos, pybullet.WORLD_FRAME)
        p.applyExternalTorque(self.robot_id, -1, [0.0, 0.0, torque], pybullet.WORLD_FRAME)

    def in_collision_with(self, body_ids: Iterable[int]) -> bool:
        """Whether the robot touched any of ``body_ids`` in the last physics step (e.g. a maze wall)."""
        bodies = set(body_ids)  # one query for all the robot's contacts (the floor's too), not one per body
        return any(point[2] in bodies for point in self.client.getContactPoints(bodyA=self.robot_id))

class PyBulletSimulator:
    """Runs an actuation sequence on a PyBullet robot and returns the odometry table.

    Each :meth:`run` builds a fresh world and a fresh noise generator from ``seed``, so the same
    settings give a bit-identical table and a different seed changes only the sensor noise.
    """

    world_factory = PyBulletWorld
    """The world class the sequence is run in and plans are driven in (a subclass swaps the physics)."""
    backend = "PyBullet"

    def __init__(
        self,
        *,
        rate_hz: float,
        physics_hz: int,
        noise_std: float,
        seed: int,
        robot: str,
        room_size_m: float,
        max_linear_accel: float,
        max_angular_accel: float,
        progress: bool,
    ) -> None:
        # The values are conf/simulator/'s (no default here, so none can drift from them); their bounds
        # are checked by the config schema (PyBulletSimulatorConfig), a relation between values here.
        self.substeps = substeps_per_sample(physics_hz, rate_hz)
        self.accel = (float(max_linear_accel), float(max_angular_accel))
        self.rate_hz = float(rate_hz)
        self.physics_hz = physics_hz
        self.noise_std = float(noise_std)
        self.seed = seed
        self.robot = robot
        self.room_size_m = float(room_size_m)
        self.progress = progress

    def world(self) -> WorldBase:
        """A fresh world with this simulator's robot, room, physics rate and controller limits."""
        return self.world_factory(self.robot, self.room_size_m, self.physics_hz, max_linear_accel=self.accel[0],
                                  max_angular_accel=self.accel[1])

    def run(self, actuation: ActuationSequence) -> pd.DataFrame:
        """Execute ``actuation`` from the room centre; one row per 1/rate_hz s, plus the commanded action.

        Row k is the state at t = k/rate_hz, labelled with the action commanded during the step
        that produced it (the one before t), so a label names the motion its row shows.
        """
        n = round(actuation.total_duration_s * self.rate_hz)
        rows: list[dict[str, float]] = []
        labels: list[str] = []
        for action, twist in actuation.commands.items():  # fail before simulating, not half-way
            check_twist(self.robot, twist, where=f"actuation.commands.{action}")
        with self.world() as world:
            current = None
            produced_by = actuation.command_at(0.0)[0]
            wall_contacts = 0
            for k in tqdm(range(n), desc=f"simulate ({self.backend})", unit="sample", disable=not self.progress):
                action, twist = actuation.command_at(k / self.rate_hz)
                if (action, twist) != current:
                    world.command(twist)
                    current = (action, twist)
                rows.append(world.sample())
                labels.append(produced_by)
                produced_by = action
                world.step(self.substeps)
                wall_contacts += world.touches_room_walls()
        if wall_contacts:
            # The paper's sequence moves the robot around an EMPTY room; a wall would corrupt the
            # velocities of that action, so say so rather than hand on a misleading table.
            log.warning("the robot touched a room wall in %d of %d samples; shorten the actuation sequence", wall_contacts, n)
        table = pd.DataFrame(rows, columns=list(COLUMNS))
        if self.noise_std > 0:
            rng = np.random.default_rng(self.seed)
            noisy = list(COLUMNS[1:])
            table[noisy] = table[noisy].to_numpy() + rng.normal(0.0, self.noise_std, size=(n, len(noisy)))
        table[EVAL_COLUMN] = labels
        log.info("simulated %d samples (%.1f s at %g Hz) on %s in %s", n, n / self.rate_hz, self.rate_hz, self.robot,
                 self.backend)
        return table
