"""ROS 1 bags, ROS 2 bags and MCAP files as log streams, read with the pure-Python ``rosbags`` library.

Topics read: ``nav_msgs/msg/Odometry`` (its twist is in the body frame, REP 105), optionally
``sensor_msgs/msg/Imu`` (gyro rates; roll and pitch when it has an orientation) and optionally
the velocity commands, ``geometry_msgs/msg/Twist`` or ``TwistStamped``, whose sign pattern names
the commanded action of each sample (:func:`command_names`) for evaluation only. ROS messages are
in SI units (REP 103).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from grail.errors import ConfigError, InputError
from grail.sim.log_stream import IDLE, Stream, check_finite, euler

ODOMETRY = "nav_msgs/msg/Odometry"
IMU = "sensor_msgs/msg/Imu"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
DEADBAND = 0.01
"""A commanded speed (m/s) or yaw rate (rad/s) within this of 0 is 0: it does not move a base."""
KINDS = {"rosbag1": "ROS 1 bag", "rosbag2": "ROS 2 bag", "mcap": "MCAP file"}


def _stamp(message: Any, timestamp_ns: int, stamps: str) -> float:
    if stamps == "log" or not hasattr(message, "header"):  # a Twist has no header: its receive time
        return timestamp_ns * 1e-9
    stamp = message.header.stamp
    return stamp.sec + stamp.nanosec * 1e-9


def _connections(path: Path, reader: Any, topic: str, msgtypes: tuple[str, ...], key: str) -> list[Any]:
    """The bag's connections on ``topic``, checked to carry one of ``msgtypes``."""
    found = [c for c in reader.connections if c.topic == topic]
    if not found:
        topics = ", ".join(sorted(f"{c.topic} ({c.msgtype})" for c in reader.connections)) or "none"
        raise InputError(f"{path}: no topic {topic!r} (simulator.{key}); the log has {topics}")
    wrong = [c.msgtype for c in found if c.msgtype not in msgtypes]
    if wrong:
        raise InputError(f"{path}: topic {topic!r} carries {wrong[0]}, expected {' or '.join(msgtypes)} "
                         f"(simulator.{key})")
    return found


def read_bag(path: Path, fmt: str, odometry_topic: str, imu_topic: str | None = None, stamps: str = "header",
             cmd_vel_topic: str | None = None) -> tuple[Stream, Stream | None, Stream | None]:
    """The odometry, IMU and command messages of a ROS 1/ROS 2 bag or MCAP file as Streams.

    The IMU and command streams are None when their topic is not set. Commands are ordered by
    their stamps; a ``Twist`` has no header, so its recorder receive time is its stamp.
    """
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if path.is_file() and path.stat().st_size == 0:
        raise InputError(f"{path}: the file is empty")
    if fmt == "rosbag1" and path.suffix != ".bag":
        raise ConfigError(f"simulator.path={str(path)!r}: a ROS 1 bag must be named *.bag (rosbags reads it by its suffix)")
    topics = {odometry_topic: ((ODOMETRY,), "odometry_topic")}
    if imu_topic is not None:
        topics[imu_topic] = ((IMU,), "imu_topic")
    if cmd_vel_topic is not None:
        topics[cmd_vel_topic] = ((TWIST, TWIST_STAMPED), "cmd_vel_topic")
    if len(topics) < 1 + (imu_topic is not None) + (cmd_vel_topic is not None):
        raise ConfigError(f"simulator.odometry_topic, imu_topic and cmd_vel_topic must differ; they are "
                          f"{odometry_topic!r}, {imu_topic!r}, {cmd_vel_topic!r}")
    messages: dict[str, list[tuple[float, Any]]] = {topic: [] for topic in topics}
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            wanted = [c for topic, (types, key) in topics.items() for c in _connections(path, reader, topic, types, key)]
            for connection, timestamp, raw in reader.messages(connections=wanted):
                message = reader.deserialize(raw, connection.msgtype)
                messages[connection.topic].append((_stamp(message, timestamp, stamps), message))
    except (InputError, ConfigError):
        raise
    except Exception as exc:  # rosbags' reader, storage and serde errors: the first line says what
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{path}: not a readable {KINDS[fmt]} ({first})") from None
    for topic, items in messages.items():
        if not items:
            raise InputError(f"{path}: topic {topic!r} has no messages")
    imu = _imu_stream(imu_topic, messages[imu_topic]) if imu_topic is not None else None
    commands = _command_stream(path, cmd_vel_topic, messages[cmd_vel_topic]) if cmd_vel_topic is not None else None
    return _odometry_stream(odometry_topic, messages[odometry_topic]), imu, commands


def _odometry_stream(topic: str, messages: list[tuple[float, Any]]) -> Stream:
    fields = {
        "x": lambda m: m.pose.pose.position.x, "y": lambda m: m.pose.pose.position.y,
        "z": lambda m: m.pose.pose.position.z,
        "u": lambda m: m.twist.twist.linear.x, "v": lambda m: m.twist.twist.linear.y,
        "w": lambda m: m.twist.twist.linear.z,
        "wx": lambda m: m.twist.twist.angular.x, "wy": lambda m: m.twist.twist.angular.y,
        "wz": lambda m: m.twist.twist.angular.z,
    }  # fmt: skip
    values = {key: np.array([get(m) for _, m in messages], dtype=float) for key, get in fields.items()}
    quaternions = np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z,
                             m.pose.pose.orientation.w] for _, m in messages], dtype=float)
    where = {key: f"{topic} {'pose.pose.position' if key in ('x', 'y', 'z') else 'twist.twist'} {key}" for key in values}
    values.update(euler(quaternions, topic, "pose.pose.orientation", where))
    return Stream(np.array([t for t, _ in messages]), values, where, "message")


def _imu_stream(topic: str, messages: list[tuple[float, Any]]) -> Stream:
    values = {key: np.array([getattr(m.angular_velocity, axis) for _, m in messages], dtype=float)
              for key, axis in (("wx", "x"), ("wy", "y"), ("wz", "z"))}
    frame = getattr(getattr(messages[0][1], "header", None), "frame_id", "")
    where = {key: f"{topic} angular_velocity" + (f", frame {frame!r}" if frame else "") for key in values}
    # orientation_covariance[0] == -1 means "no orientation estimate" (sensor_msgs/Imu)
    if all(float(m.orientation_covariance[0]) != -1.0 for _, m in messages):
        quaternions = np.array([[m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w]
                                for _, m in messages], dtype=float)
        angles = euler(quaternions, topic, "orientation", where)
        values.update({"roll": angles["roll"], "pitch": angles["pitch"]})
    return Stream(np.array([t for t, _ in messages]), values, where, "message")


def _command_stream(path: Path, topic: str, messages: list[tuple[float, Any]]) -> Stream:
    """The commands in stamp order, named by :func:`command_names`; the values are kept for checking."""
    twists = [m.twist if hasattr(m, "twist") else m for _, m in messages]  # TwistStamped wraps a Twist
    values = {"u": np.array([tw.linear.x for tw in twists], dtype=float),
              "v": np.array([tw.linear.y for tw in twists], dtype=float),
              "wz": np.array([tw.angular.z for tw in twists], dtype=float)}
    where = {"u": f"{topic} linear.x", "v": f"{topic} linear.y", "wz": f"{topic} angular.z"}
    t = np.array([s for s, _ in messages])
    order = np.argsort(t, kind="stable")
    stream = Stream(t[order], {k: v[order] for k, v in values.items()}, where, "message")
    check_finite(path, stream)
    stream.labels = command_names(stream.values["u"], stream.values["v"], stream.values["wz"])
    return stream


def command_names(u: np.ndarray, v: np.ndarray, wz: np.ndarray, deadband: float = DEADBAND) -> np.ndarray:
    """The action each body twist commands, in the actuation's vocabulary (``conf/actuation/``).

    The sign pattern of linear x, linear y and angular z names it: forward / backward,
    strafe_left / strafe_right (+y is left), left / right (+z turns counter-clockwise), arc_left /
    arc_right (forward while turning), still; other mixes join their parts with "+"
    ("backward+left"). A component within ``deadband`` (m/s, rad/s) of 0 counts as 0, so a
    joystick's rest noise is still. Names, not values: the ARI compares action types, and the
    clustering has to group them across speeds.
    """
    parts = [np.where(u > deadband, "forward", np.where(u < -deadband, "backward", "")),
             np.where(v > deadband, "strafe_left", np.where(v < -deadband, "strafe_right", "")),
             np.where(wz > deadband, "left", np.where(wz < -deadband, "right", ""))]
    names = []
    for linear_x, linear_y, turn in zip(*parts):
        if linear_x == "forward" and not linear_y and turn:
            names.append(f"arc_{turn}")
        else:
            names.append("+".join(p for p in (linear_x, linear_y, turn) if p) or IDLE)
    return np.array(names, dtype=object)
