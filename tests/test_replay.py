"""Real robot logs as input (simulator=replay): CSV/Parquet with a mapping and units, ROS bags, MCAP."""

from __future__ import annotations

import copy
import functools
import json
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from omegaconf import OmegaConf
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Ros2Writer
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from conftest import REPO, build_part, compose, run_grail
from grail.errors import ConfigError, InputError
from grail.sim.actuation import ActuationSequence
from grail.sim.replay import ReplaySimulator
from grail.trajectory import COLUMNS, EVAL_COLUMN

EXAMPLE = REPO / "tests" / "data" / "example_odometry.csv"
EXAMPLE_ARGS = (
    "simulator=replay", f"simulator.path={EXAMPLE}",
    "simulator.columns={t: time_ms, x: pos_x, y: pos_y, yaw: heading_deg, u: speed, wz: yaw_rate_dps}",
    "simulator.units.time=ms", "simulator.units.angle=deg", "simulator.units.angular_velocity=deg/s",
    "simulator.label_column=action",
)  # fmt: skip
ROS1 = get_typestore(Stores.ROS1_NOETIC)
ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ODOMETRY = "nav_msgs/msg/Odometry"
IMU = "sensor_msgs/msg/Imu"
EPOCH = 1_700_000_000.0  # bag stamps are wall-clock times


@pytest.fixture(scope="module")
def truth() -> pd.DataFrame:
    """A clean 6 s PyBullet trajectory with every action (the log the tests write in each format)."""
    actions = {"forward": {"u": 0.2}, "left": {"wz": 0.6}, "right": {"wz": -0.6}, "still": {}}
    segments = [{"action": a, "duration_s": d} for a, d in [("still", 1), ("forward", 2), ("left", 1.5), ("right", 1.5)]]
    return build_part("simulator", "simulator.noise_std=0.0", "progress=false").run(ActuationSequence(segments, actions))


@functools.cache
def _replay_values() -> dict:
    return OmegaConf.to_container(compose("simulator=replay", "progress=false").simulator, resolve=True)


def replay(path: Path, **settings: object) -> ReplaySimulator:
    """The replay simulator of ``path``: conf/simulator/replay.yaml's values with ``settings`` in their place
    (``units`` merged quantity by quantity, as ``simulator.units.<quantity>=`` overrides are), built by
    its constructor so that its own checks are the ones under test."""
    values = copy.deepcopy(_replay_values())
    del values["_target_"]
    values["units"].update(settings.pop("units", {}))
    return ReplaySimulator(**{**values, "path": str(path), **settings})


def assert_same(got: pd.DataFrame, want: pd.DataFrame, tol: float = 1e-6) -> None:
    assert list(got.columns) == [*COLUMNS, EVAL_COLUMN]
    assert len(got) == len(want)
    for column in COLUMNS:
        assert np.abs(got[column].to_numpy() - want[column].to_numpy()).max() < tol, column


# -- CSV and Parquet -----------------------------------------------------------------------


def test_csv_with_a_column_mapping_and_units_reads_back(truth: pd.DataFrame, tmp_path: Path) -> None:
    names = {"t": "stamp_ms", "x": "px_cm", "y": "py_cm", "z": "pz_cm", "u": "vx", "v": "vy", "w": "vz",
             "wx": "gx", "wy": "gy", "wz": "gz", "roll": "roll_deg", "pitch": "pitch_deg", "yaw": "heading_deg"}
    scale = {"t": 1000.0, "x": 100.0, "y": 100.0, "z": 100.0, "u": 3.6, "v": 3.6, "w": 3.6,
             "wx": 180 / math.pi, "wy": 180 / math.pi, "wz": 180 / math.pi,
             "roll": 180 / math.pi, "pitch": 180 / math.pi, "yaw": 180 / math.pi}
    log = pd.DataFrame({names[c]: truth[c] * scale[c] for c in COLUMNS})
    log["stamp_ms"] += 5_000_000  # a recorder's clock does not start at 0
    log["what"] = truth[EVAL_COLUMN]
    path = tmp_path / "odometry.csv"
    log.to_csv(path, index=False)
    units = {"time": "ms", "length": "cm", "angle": "deg", "linear_velocity": "km/h", "angular_velocity": "deg/s"}
    got = replay(path, columns=names, units=units, label_column="what").run(None)
    assert_same(got, truth)
    assert got["t"].iloc[0] == 0.0 and np.allclose(np.diff(got["t"]), 0.05)
    assert list(got[EVAL_COLUMN]) == list(truth[EVAL_COLUMN])


def test_parquet_with_a_quaternion_and_world_frame_velocities(truth: pd.DataFrame, tmp_path: Path) -> None:
    rotation = Rotation.from_euler("xyz", truth[["roll", "pitch", "yaw"]].to_numpy(copy=True))
    quaternion = rotation.as_quat()
    linear = rotation.apply(truth[["u", "v", "w"]].to_numpy(copy=True))  # body -> world
    angular = rotation.apply(truth[["wx", "wy", "wz"]].to_numpy(copy=True))
    log = pd.DataFrame({"t": truth["t"], "x": truth["x"], "y": truth["y"], "z": truth["z"],
                        "qx": quaternion[:, 0], "qy": quaternion[:, 1], "qz": quaternion[:, 2], "qw": quaternion[:, 3],
                        "u": linear[:, 0], "v": linear[:, 1], "w": linear[:, 2],
                        "wx": angular[:, 0], "wy": angular[:, 1], "wz": angular[:, 2]})
    path = tmp_path / "log.parquet"
    log.to_parquet(path)
    got = replay(path, velocity_frame="world").run(None)
    assert_same(got, truth)
    assert got[EVAL_COLUMN].isna().all()  # no labels in a real log


def test_velocities_missing_from_the_log_are_computed_from_the_poses(truth: pd.DataFrame, tmp_path: Path) -> None:
    path = tmp_path / "poses.csv"
    truth[["t", "x", "y", "yaw"]].to_csv(path, index=False)
    got = replay(path).run(None)
    label = truth[EVAL_COLUMN]
    settled = (label.shift(3) == label) & (label.shift(-1) == label)  # a central difference within one action
    for channel in ("u", "v", "wz"):
        error = np.abs(got[channel] - truth[channel])[settled]
        assert error.max() < 0.02, channel


def test_a_faster_log_is_resampled_with_yaw_unwrapped(tmp_path: Path) -> None:
    t = np.arange(0, 10.0001, 0.01)  # 100 Hz, turning at 1 rad/s: yaw passes +-pi
    yaw = np.arctan2(np.sin(t + 2.5), np.cos(t + 2.5))
    frame = pd.DataFrame({"t": t, "x": np.zeros_like(t), "y": np.zeros_like(t), "yaw": yaw, "wz": np.ones_like(t)})
    path = tmp_path / "turn.csv"
    frame.to_csv(path, index=False)
    got = replay(path, rate_hz=20.0).run(None)
    assert len(got) == 201 and got["t"].iloc[-1] == pytest.approx(10.0)
    expected = np.arctan2(np.sin(got["t"] + 2.5), np.cos(got["t"] + 2.5))
    assert np.abs(np.angle(np.exp(1j * (got["yaw"] - expected)))).max() < 1e-9
    assert np.allclose(got["wz"], 1.0)


def circle_log(rate_hz: float, u: float = 0.3, wz: float = 0.5, seconds: float = 10.0) -> pd.DataFrame:
    """Driving a circle at a constant twist, sampled at ``rate_hz`` from a recorder clock at 1000 s."""
    t = np.arange(0, seconds + 1e-9, 1.0 / rate_hz)
    yaw = wz * t
    return pd.DataFrame({"t": 1000.0 + t, "x": u / wz * np.sin(yaw), "y": u / wz * (1 - np.cos(yaw)),
                         "yaw": np.arctan2(np.sin(yaw), np.cos(yaw)), "u": u, "wz": wz})


@pytest.mark.parametrize("log_hz,method", [(50.0, "averaged into bins"), (10.0, "interpolated")])
def test_a_log_at_another_rate_is_measured_and_resampled(tmp_path: Path, log_hz: float, method: str) -> None:
    path = _csv(tmp_path, circle_log(log_hz), f"circle_{log_hz:g}hz.csv")
    simulator = replay(path, rate_hz=20.0)
    got = simulator.run(None)
    assert len(got) == 201 and np.allclose(np.diff(got["t"]), 0.05) and got["t"].iloc[-1] == pytest.approx(10.0)
    assert np.allclose(got["u"], 0.3, atol=1e-9) and np.allclose(got["wz"], 0.5, atol=1e-9)  # constant stays constant
    assert np.allclose(np.unwrap(got["yaw"]), 0.5 * got["t"], atol=1e-9)
    assert np.hypot(got["x"] - 0.6 * np.sin(0.5 * got["t"]), got["y"] - 0.6 * (1 - np.cos(0.5 * got["t"]))).max() < 1e-3
    report = simulator.log_report
    odometry = report.streams["odometry"]
    assert odometry.rate_hz == pytest.approx(log_hz) and odometry.jitter < 1e-6 and report.velocities["odometry"] == method
    assert report.metrics()["log_rate_hz"] == pytest.approx(log_hz)
    assert f"at {log_hz:g} Hz" in report.line() and "resampled to 20 Hz" in report.line()


def test_a_fast_noisy_log_is_averaged_not_decimated(tmp_path: Path) -> None:
    """100 Hz wheel speeds with noise: each 20 Hz sample is the mean of its 50 ms, so the noise drops by about sqrt(5)."""
    log = circle_log(100.0)
    noise = np.random.default_rng(3).normal(0.0, 0.02, len(log))
    path = _csv(tmp_path, log.assign(u=0.3 + noise), "noisy.csv")
    got = replay(path, rate_hz=20.0).run(None)
    assert got["u"].mean() == pytest.approx(0.3, abs=0.002)
    assert got["u"].std() < 0.6 * noise.std()  # picking every 5th sample would keep all of it


def test_dropped_messages_and_timing_noise_are_accepted(tmp_path: Path) -> None:
    log = circle_log(50.0)
    rng = np.random.default_rng(7)
    log = log.drop(index=rng.choice(np.arange(1, len(log) - 1), size=len(log) // 10, replace=False))  # 10 % dropped
    log["t"] += rng.uniform(-0.002, 0.002, len(log))  # +-2 ms of stamp noise
    simulator = replay(_csv(tmp_path, log, "lossy.csv"))
    assert simulator.log_report.streams["odometry"].rate_hz == pytest.approx(50.0, rel=0.1)
    assert np.allclose(simulator.run(None)["u"], 0.3)


# -- ROS bags and MCAP ---------------------------------------------------------------------


def odometry_message(store, t: float, row: pd.Series, ros1: bool):
    types = store.types
    stamp = types["builtin_interfaces/msg/Time"](sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))
    header = types["std_msgs/msg/Header"](**({"seq": 0} if ros1 else {}), stamp=stamp, frame_id="odom")
    q = Rotation.from_euler("xyz", [row["roll"], row["pitch"], row["yaw"]]).as_quat()
    vector, quaternion = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Quaternion"]
    pose = types["geometry_msgs/msg/Pose"](position=types["geometry_msgs/msg/Point"](x=row["x"], y=row["y"], z=row["z"]),
                                           orientation=quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))
    twist = types["geometry_msgs/msg/Twist"](linear=vector(x=row["u"], y=row["v"], z=row["w"]),
                                             angular=vector(x=row["wx"], y=row["wy"], z=row["wz"]))
    return types[ODOMETRY](header=header, child_frame_id="base_link",
                           pose=types["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                           twist=types["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)))


def imu_message(store, t: float, roll: float, pitch: float, gyro: tuple[float, float, float], has_orientation: bool):
    types = store.types
    stamp = types["builtin_interfaces/msg/Time"](sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))
    q = Rotation.from_euler("xyz", [roll, pitch, 0.0]).as_quat()
    vector = types["geometry_msgs/msg/Vector3"]
    covariance = np.zeros(9) if has_orientation else np.r_[-1.0, np.zeros(8)]
    return types[IMU](header=types["std_msgs/msg/Header"](stamp=stamp, frame_id="imu"),
                      orientation=types["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
                      orientation_covariance=covariance, angular_velocity=vector(x=gyro[0], y=gyro[1], z=gyro[2]),
                      angular_velocity_covariance=np.zeros(9), linear_acceleration=vector(x=0.0, y=0.0, z=9.81),
                      linear_acceleration_covariance=np.zeros(9))


def write_bag(path: Path, kind: str, messages: dict[str, tuple[str, list[tuple[float, object]]]]) -> Path:
    """Write {topic: (msgtype, [(stamp, message)])} with rosbags' own writers; returns what to read."""
    if kind == "rosbag1":
        with Ros1Writer(path) as writer:
            for topic, (msgtype, items) in messages.items():
                connection = writer.add_connection(topic, msgtype, typestore=ROS1)
                for stamp, message in items:
                    writer.write(connection, int(stamp * 1e9), ROS1.serialize_ros1(message, msgtype))
        return path
    plugin = StoragePlugin.SQLITE3 if kind == "rosbag2" else StoragePlugin.MCAP
    with Ros2Writer(path, version=9, storage_plugin=plugin) as writer:
        for topic, (msgtype, items) in messages.items():
            connection = writer.add_connection(topic, msgtype, typestore=ROS2)
            for stamp, message in items:
                writer.write(connection, int(stamp * 1e9), ROS2.serialize_cdr(message, msgtype))
    return next(path.glob("*.mcap")) if kind == "mcap" else path  # MCAP: the bare file, no metadata.yaml


def odometry_bag(path: Path, kind: str, table: pd.DataFrame, stamps: np.ndarray | None = None,
                 topic: str = "/odom") -> Path:
    store = ROS1 if kind == "rosbag1" else ROS2
    stamps = EPOCH + table["t"].to_numpy() if stamps is None else stamps
    items = [(s, odometry_message(store, s, row, kind == "rosbag1")) for s, (_, row) in zip(stamps, table.iterrows())]
    return write_bag(path, kind, {topic: (ODOMETRY, items)})


@pytest.mark.parametrize("kind,name", [("rosbag1", "log.bag"), ("rosbag2", "log_ros2"), ("mcap", "log_mcap")])
def test_odometry_bags_read_back(truth: pd.DataFrame, tmp_path: Path, kind: str, name: str) -> None:
    path = odometry_bag(tmp_path / name, kind, truth)
    simulator = replay(path)
    assert simulator.format == kind
    assert_same(simulator.run(None), truth)


def test_a_ros2_bag_with_mcap_storage_reads_as_a_folder(truth: pd.DataFrame, tmp_path: Path) -> None:
    odometry_bag(tmp_path / "bag", "mcap", truth)
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    assert_same(replay(tmp_path / "bag").run(None), truth)


@pytest.mark.parametrize("has_orientation", [True, False])
def test_imu_gives_body_rates_and_tilt(truth: pd.DataFrame, tmp_path: Path, has_orientation: bool) -> None:
    still = truth.assign(wz=0.0)  # wheel odometry that lost the yaw rate; the gyro still has it
    odometry = [(EPOCH + t, odometry_message(ROS2, EPOCH + t, row, False)) for t, (_, row) in zip(still["t"], still.iterrows())]
    imu_t = np.arange(0.0, truth["t"].iloc[-1] + 1e-9, 0.01)  # a 100 Hz IMU
    gyro_z = np.interp(imu_t, truth["t"], truth["wz"])
    imu = [(EPOCH + t, imu_message(ROS2, EPOCH + t, 0.02, -0.01, (0.001, 0.002, g), has_orientation))
           for t, g in zip(imu_t, gyro_z)]
    path = write_bag(tmp_path / "with_imu", "mcap", {"/odom": (ODOMETRY, odometry), "/imu": (IMU, imu)})
    got = replay(path, imu_topic="/imu").run(None)
    label = truth[EVAL_COLUMN]
    settled = (label.shift(1) == label) & (label.shift(-2) == label)  # the 100 Hz gyro is averaged into 50 ms bins
    assert np.abs(got["wz"] - truth["wz"])[settled].max() < 2e-3  # of 0.6 rad/s
    assert np.allclose(got["wx"], 0.001) and np.allclose(got["wy"], 0.002)
    roll, pitch = (0.02, -0.01) if has_orientation else (truth["roll"], truth["pitch"])  # else the odometry's
    assert np.abs(got["roll"] - roll).max() < 1e-6 and np.abs(got["pitch"] - pitch).max() < 1e-6


def test_receive_times_can_replace_broken_header_stamps(truth: pd.DataFrame, tmp_path: Path) -> None:
    store = ROS2
    items = [(EPOCH + t, odometry_message(store, 0.0, row, False)) for t, (_, row) in zip(truth["t"], truth.iterrows())]
    path = write_bag(tmp_path / "zero_stamps", "rosbag2", {"/odom": (ODOMETRY, items)})
    with pytest.raises(InputError, match="timestamps repeat"):
        replay(path)
    assert_same(replay(path, stamps="log").run(None), truth)


# -- commanded actions from /cmd_vel ---------------------------------------------------------

TWIST, TWIST_STAMPED = "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"
TWISTS = {"forward": (0.2, 0.0, 0.0), "left": (0.0, 0.0, 0.6), "right": (0.0, 0.0, -0.6), "still": (0.0, 0.0, 0.0)}


def twist_message(store, t: float, twist: tuple[float, float, float], msgtype: str, ros1: bool):
    types = store.types
    vector = types["geometry_msgs/msg/Vector3"]
    message = types[TWIST](linear=vector(x=twist[0], y=twist[1], z=0.0), angular=vector(x=0.0, y=0.0, z=twist[2]))
    if msgtype == TWIST:
        return message
    stamp = types["builtin_interfaces/msg/Time"](sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))
    header = types["std_msgs/msg/Header"](**({"seq": 0} if ros1 else {}), stamp=stamp, frame_id="base_link")
    return types[TWIST_STAMPED](header=header, twist=message)


def bag_with_commands(path: Path, kind: str, table: pd.DataFrame, msgtype: str = TWIST, twists: dict = TWISTS,
                      drop: tuple[float, float] | None = None, shift_s: float = 0.0) -> Path:
    """Odometry of ``table`` plus /cmd_vel at 10 Hz: the commands that produced its commanded actions."""
    store, ros1 = (ROS1, True) if kind == "rosbag1" else (ROS2, False)
    stamps = EPOCH + table["t"].to_numpy()
    odometry = [(s, odometry_message(store, s, row, ros1)) for s, (_, row) in zip(stamps, table.iterrows())]
    labels = table[EVAL_COLUMN].to_numpy()  # a sample's label is the command sent at the sample before it
    sent = [(stamps[j] + 0.01 + shift_s, twists[labels[min(j + 1, len(labels) - 1)]]) for j in range(0, len(labels), 2)
            if drop is None or not drop[0] <= table["t"].iloc[j] < drop[1]]  # 10 ms after each other sample
    commands = [(stamp, twist_message(store, stamp, twist, msgtype, ros1)) for stamp, twist in sent]
    return write_bag(path, kind, {"/odom": (ODOMETRY, odometry), "/cmd_vel": (msgtype, commands)})


@pytest.mark.parametrize("kind,msgtype", [("rosbag1", TWIST), ("rosbag1", TWIST_STAMPED), ("rosbag2", TWIST_STAMPED),
                                          ("mcap", TWIST)])
def test_cmd_vel_gives_the_commanded_action_of_each_sample(truth: pd.DataFrame, tmp_path: Path, kind: str,
                                                           msgtype: str) -> None:
    path = bag_with_commands(tmp_path / ("log.bag" if kind == "rosbag1" else "log"), kind, truth, msgtype)
    simulator = replay(path, cmd_vel_topic="/cmd_vel")
    got = simulator.run(None)
    assert list(got[EVAL_COLUMN]) == list(truth[EVAL_COLUMN])  # the simulator's own labels, sample for sample
    assert simulator.log_report.labels == "commanded actions on /cmd_vel"
    assert simulator.log_report.label_counts == truth[EVAL_COLUMN].value_counts().sort_index().to_dict()


def test_a_command_older_than_the_timeout_is_standing_still(truth: pd.DataFrame, tmp_path: Path) -> None:
    path = bag_with_commands(tmp_path / "quiet", "mcap", truth, drop=(1.5, 3.0))  # the teleop went quiet while forward
    t = truth["t"]
    quiet = (t > 1.41 + 0.5) & (t < 3.01)  # the last command was sent at 1.41 s, the next at 3.01 s
    got = replay(path, cmd_vel_topic="/cmd_vel").run(None)
    assert (got[EVAL_COLUMN][quiet] == "still").all()
    assert (got[EVAL_COLUMN][~quiet] == truth[EVAL_COLUMN][~quiet]).all()
    held = replay(path, cmd_vel_topic="/cmd_vel", cmd_vel_timeout_s=None).run(None)
    assert list(held[EVAL_COLUMN]) == list(truth[EVAL_COLUMN])  # no timeout: the last command holds


def test_commands_are_named_like_the_actuations_actions() -> None:
    """A bag's labels and a simulation's name the same twist alike, so their ARIs compare."""
    from grail.sim.rosbag_log import command_names

    for config in sorted(REPO.glob("conf/actuation/*.yaml")):
        loaded = yaml.safe_load(config.read_text())
        commands = loaded.get("commands") or loaded["actuation"]["commands"]
        for name, twist in commands.items():
            twist = twist or {}
            got = command_names(*(np.array([float(twist.get(k, 0.0))]) for k in ("u", "v", "wz")))
            assert list(got) == [name], (config.name, name)
    others = {"backward+left": (-0.2, 0, 0.5), "forward+strafe_left": (0.1, 0.1, 0), "still": (0.004, -0.003, 0.002)}
    u, v, wz = (np.array(c, dtype=float) for c in zip(*others.values()))
    assert list(command_names(u, v, wz)) == list(others)  # other mixes join their parts; joystick rest noise is still


# -- bad input: one line naming the file and what is wrong ----------------------------------


def _csv(tmp_path: Path, frame: pd.DataFrame, name: str) -> Path:
    path = tmp_path / name
    frame.to_csv(path, index=False)
    return path


def _bad_inputs(truth: pd.DataFrame, tmp_path: Path) -> dict[str, tuple[Path, dict, str]]:
    """name -> (log path, ReplaySimulator keywords, expected message pattern)."""
    poses = truth[["t", "x", "y", "yaw"]]
    nan = poses.copy()
    nan.loc[17, "x"] = np.nan
    inf = poses.copy()
    inf.loc[5, "yaw"] = np.inf
    backwards = poses.copy()
    backwards.loc[30, "t"] = backwards.loc[28, "t"]
    repeated = poses.copy()
    repeated.loc[30, "t"] = repeated.loc[29, "t"]
    slow = poses.iloc[::20]  # 1 Hz: slower than one sample per max_gap_s
    bursty = poses.iloc[:-1].assign(t=poses["t"] + np.where(np.arange(len(poses)) % 2, -0.045, 0.0))  # pairs
    gap = poses.drop(index=range(40, 60))
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    header_only = tmp_path / "header.csv"
    header_only.write_text("t,x,y,yaw\n")
    imu_only = write_bag(tmp_path / "imu_only.bag", "rosbag1", {"/odom": (IMU, [])})
    no_odometry = write_bag(tmp_path / "no_odometry.bag", "rosbag1", {"/odom": (ODOMETRY, [])})
    other_topic = odometry_bag(tmp_path / "other_topic.bag", "rosbag1", truth.iloc[:5], topic="/wheel_odom")
    empty_mcap = tmp_path / "empty.mcap"
    empty_mcap.write_bytes(b"")
    short = truth.iloc[:10]
    odometry_items = [(EPOCH + t, odometry_message(ROS1, EPOCH + t, row, True)) for t, (_, row) in zip(short["t"], short.iterrows())]
    odometry_on_cmd_vel = write_bag(tmp_path / "odometry_on_cmd_vel.bag", "rosbag1",
                                    {"/odom": (ODOMETRY, odometry_items), "/cmd_vel": (ODOMETRY, odometry_items)})
    other_clock = bag_with_commands(tmp_path / "other_clock.bag", "rosbag1", short, shift_s=-EPOCH + 5)
    not_a_bag = tmp_path / "garbage.bag"
    not_a_bag.write_bytes(b"#ROSBAG V9.9\n" + bytes(64))
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)  # reading it would block until a writer comes
    return {
        "FIFO": (fifo, {}, r"pipe\.csv: a FIFO \(named pipe\), not a log file; give a regular file"),
        "missing file": (tmp_path / "nope.csv", {}, r"nope\.csv: no such file"),
        "missing column": (_csv(tmp_path, poses.drop(columns="y"), "no_y.csv"), {}, r"no_y\.csv: no column 'y' \(required\)"),
        "mapped column missing": (_csv(tmp_path, poses, "no_speed.csv"), {"columns": {"u": "speed"}},
                                  r"no_speed\.csv: no column 'speed' \(simulator\.columns\.u\)"),
        "no orientation": (_csv(tmp_path, poses.drop(columns="yaw"), "no_yaw.csv"), {}, r"no column 'yaw' \(an orientation is required"),
        "not a number": (_csv(tmp_path, poses.astype(object).assign(x=["oops"] + [0.0] * (len(poses) - 1)), "text.csv"), {},
                         r"text\.csv: column 'x' holds 'oops' in row 1, not a number"),
        "NaN": (_csv(tmp_path, nan, "nan.csv"), {}, r"nan\.csv: x from column 'x' is NaN in row 18"),
        "infinite": (_csv(tmp_path, inf, "inf.csv"), {}, r"inf\.csv: yaw from column 'yaw' is infinite in row 6"),
        "backwards": (_csv(tmp_path, backwards, "backwards.csv"), {}, r"backwards\.csv: timestamps go backwards at row 31"),
        "repeat": (_csv(tmp_path, repeated, "repeat.csv"), {}, r"repeat\.csv: timestamps repeat at row 31"),
        "too slow": (_csv(tmp_path, slow, "slow.csv"), {}, r"slow\.csv: the log is sampled at 1 Hz \(every 1 s\), slower "
                                                           r"than one sample per simulator\.max_gap_s=0\.5 s"),
        "irregular": (_csv(tmp_path, bursty, "bursty.csv"), {}, r"bursty\.csv: the log's sample intervals are irregular: "
                      r"50 ms on average \(20 Hz\), typically 45 ms off it \(jitter 90%\), more than simulator\.max_jitter=0\.25"),
        "gap": (_csv(tmp_path, gap, "gap.csv"), {}, r"gap\.csv: a 1\.05 s gap in the log after t=1\.950 s"),
        "empty file": (empty, {}, r"empty\.csv: the file is empty"),
        "header only": (header_only, {}, r"header\.csv: no samples"),
        "missing topic": (other_topic, {}, r"other_topic\.bag: no topic '/odom' .*/wheel_odom \(nav_msgs/msg/Odometry\)"),
        "wrong message type": (imu_only, {}, r"imu_only\.bag: topic '/odom' carries sensor_msgs/msg/Imu, "
                                             r"expected nav_msgs/msg/Odometry"),
        "no messages": (no_odometry, {}, r"no_odometry\.bag: topic '/odom' has no messages"),
        "empty MCAP": (empty_mcap, {}, r"empty\.mcap: the file is empty"),
        "not a bag": (not_a_bag, {}, r"garbage\.bag: not a readable ROS 1 bag"),
        "no command topic": (other_topic, {"odometry_topic": "/wheel_odom", "cmd_vel_topic": "/cmd_vel"},
                             r"other_topic\.bag: no topic '/cmd_vel' \(simulator\.cmd_vel_topic\)"),
        "commands of another type": (odometry_on_cmd_vel, {"cmd_vel_topic": "/cmd_vel"},
                                     r"odometry_on_cmd_vel\.bag: topic '/cmd_vel' carries nav_msgs/msg/Odometry, expected "
                                     r"geometry_msgs/msg/Twist or geometry_msgs/msg/TwistStamped \(simulator\.cmd_vel_topic\)"),
        "commands on another clock": (other_clock, {"cmd_vel_topic": "/cmd_vel", "stamps": "header"},
                                      r"other_clock\.bag: the commands on '/cmd_vel' \(t=5\.010-5\.410 s\) do not overlap "
                                      r"the odometry"),
    }


def test_every_bad_log_is_a_one_line_input_error_naming_the_file(truth: pd.DataFrame, tmp_path: Path) -> None:
    for case, (path, settings, pattern) in _bad_inputs(truth, tmp_path).items():
        with pytest.raises(InputError, match=pattern) as info:
            replay(path, **settings)
        message = str(info.value)
        assert "\n" not in message and str(path) in message, case


def test_bad_settings_are_config_errors(tmp_path: Path, truth: pd.DataFrame) -> None:
    path = _csv(tmp_path, truth[["t", "x", "y", "yaw"]], "log.csv")
    for settings, pattern in [({"units": {"angle": "grad"}}, r"units\.angle='grad': choose one of rad, deg"),
                              ({"columns": {"heading": "yaw"}}, r"columns\.heading: unknown name"),
                              ({"rate_hz": 0}, r"rate_hz=0: must be a number > 0"),
                              ({"velocity_frame": "odom"}, r"velocity_frame='odom'"),
                              ({"format": "xls"}, r"format='xls'"),
                              ({"max_jitter": -1}, r"max_jitter=-1: must be a number > 0"),
                              ({"cmd_vel_topic": "/cmd_vel"}, r"cmd_vel_topic='/cmd_vel': applies to ROS bags and MCAP "
                                                              r"files; .* simulator\.label_column=<column>")]:
        with pytest.raises(ConfigError, match=pattern):
            replay(path, **settings)
    bag = odometry_bag(tmp_path / "log.bag", "rosbag1", truth.iloc[:10])
    with pytest.raises(ConfigError, match=r"label_column='action': applies to CSV/Parquet logs; .*cmd_vel_topic=<topic>"):
        replay(bag, label_column="action")
    with pytest.raises(ConfigError, match=r"cmd_vel_timeout_s=0: must be a number > 0"):
        replay(bag, cmd_vel_timeout_s=0)
    with pytest.raises(ConfigError, match=r"cannot tell the format from the name"):
        replay(_csv(tmp_path, truth[["t", "x", "y", "yaw"]], name="log.txt"))


def test_an_imu_turned_against_the_robot_is_refused_naming_the_axis(truth: pd.DataFrame, tmp_path: Path) -> None:
    """The yaw rate on the gyro's y axis (an IMU on its side, its frame not remapped): one line, not body rates."""
    odometry = [(EPOCH + t, odometry_message(ROS2, EPOCH + t, row, False))
                for t, (_, row) in zip(truth["t"], truth.iterrows())]
    imu_t = np.arange(0.0, truth["t"].iloc[-1] + 1e-9, 0.01)
    turn = np.interp(imu_t, truth["t"], truth["wz"])
    imu = [(EPOCH + t, imu_message(ROS2, EPOCH + t, 0.0, 0.0, (0.001, g, 0.002), False)) for t, g in zip(imu_t, turn)]
    path = write_bag(tmp_path / "turned_imu", "mcap", {"/odom": (ODOMETRY, odometry), "/imu": (IMU, imu)})
    with pytest.raises(InputError, match=r"the IMU topic '/imu' \(angular_velocity, frame 'imu'\) carries the yaw "
                                         r"rate on its y axis, not z \(correlation with the poses' yaw rate: x .*, "
                                         r"y \+1\.00, z .*\): its frame is turned") as info:
        replay(path, imu_topic="/imu")
    assert "\n" not in str(info.value)


def test_derived_velocities_and_a_heading_off_the_travel_are_said(tmp_path: Path) -> None:
    log = circle_log(20.0)
    path = _csv(tmp_path, log[["t", "x", "y", "yaw"]], "poses.csv")
    report = replay(path).log_report
    assert "u, v, w, wx, wy, wz derived from the poses" in report.line() and not report.warnings
    turned = log[["t", "x", "y"]].assign(yaw=log["yaw"] + math.radians(35))  # a camera's yaw, say
    report = replay(_csv(tmp_path, turned, "turned.csv")).log_report
    assert report.warnings == ["the pose heading is 35 deg off the direction of travel (median while moving): the "
                               "yaw may be of another frame than the positions (a camera, a turned IMU)"]
    assert "; warning: the pose heading is 35 deg off" in report.line()


def test_a_log_keeps_its_own_rate_unless_one_is_asked_for(tmp_path: Path) -> None:
    path = _csv(tmp_path, circle_log(12.5), "circle.csv")
    simulator = replay(path)
    got = simulator.run(None)
    assert simulator.rate_hz == pytest.approx(12.5) and np.allclose(np.diff(got["t"]), 0.08)
    assert len(got) == 126 and "kept at its own 12.5 Hz" in simulator.log_report.line()
    assert len(replay(path, rate_hz=25.0).run(None)) == 251


def test_velocities_no_robot_reaches_end_in_one_line_before_hdbscan(tmp_path: Path) -> None:
    """1e308 m/s is a finite number the log reader accepts; clustering it would not end (HDBSCAN's KD-tree)."""
    log = circle_log(20.0, seconds=75.0)
    log.loc[400, "u"] = 1e308
    outputs = tmp_path / "outputs"
    result = run_grail("simulator=replay", f"simulator.path={_csv(tmp_path, log, 'huge.csv')}", "experiment=symbols_only",
                       "tracking.enabled=false", outputs=outputs, timeout=300)
    assert result.returncode == 2, result.stderr[-2000:]
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("grail: error: u is 1e+308 in row 401 (t=20.000 s) of the log")
    assert not list(outputs.rglob("candidates.csv"))  # refused before any LLM request


def test_the_command_line_exits_2_with_one_line_and_writes_nothing(tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    result = run_grail("simulator=replay", f"simulator.path={tmp_path / 'missing.bag'}", outputs=outputs, timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "missing.bag: no such file" in lines[0]
    assert not outputs.exists() or not any(outputs.rglob("*.parquet")) and not (outputs / "runs").exists()


# -- the example log --------------------------------------------------------------------------


def test_example_log_is_small_and_reads_with_its_mapping() -> None:
    assert EXAMPLE.stat().st_size < 40_000
    got = build_part("simulator", *EXAMPLE_ARGS, "progress=false").run(None)
    assert len(got) == 640 and set(got[EVAL_COLUMN]) == {"forward", "left", "right", "still"}
    turning = got[got[EVAL_COLUMN] == "left"]["wz"]
    assert turning.median() == pytest.approx(math.pi / 4, abs=0.02)


@pytest.mark.slow
def test_grail_runs_on_the_example_log(tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    result = run_grail(*EXAMPLE_ARGS, "experiment=symbols_only", "symbols.candidates.policy=sample", "tracking.enabled=false", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    (symbols_file,) = outputs.glob("runs/*/*/symbols.json")
    symbols = json.loads(symbols_file.read_text())["symbols"]
    assert sorted(s["name"] for s in symbols) == ["move forward", "stand still", "turn left", "turn right"]
    assert "clusters: 4" in result.stdout


@pytest.mark.slow
def test_grail_reports_an_ari_for_a_bag_with_cmd_vel(tmp_path: Path) -> None:
    """The example log as a robot would have recorded it: /odom plus the teleop's /cmd_vel at 10 Hz, in MCAP."""
    table = build_part("simulator", *EXAMPLE_ARGS, "progress=false").run(None)
    twists = {"forward": (0.15, 0.0, 0.0), "left": (0.0, 0.0, math.pi / 4), "right": (0.0, 0.0, -math.pi / 4),
              "still": (0.0, 0.0, 0.0)}
    bag = bag_with_commands(tmp_path / "robot", "mcap", table, twists=twists)
    outputs = tmp_path / "outputs"
    result = run_grail("simulator=replay", f"simulator.path={bag}", "simulator.cmd_vel_topic=/cmd_vel",
                       "experiment=symbols_only", "symbols.candidates.policy=sample", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    ari = float(result.stdout.split("ARI vs commanded actions: ")[1].split()[0])  # a number, not "n/a"
    assert ari > 0.8, result.stdout
    assert f"log {bag} (mcap): odometry 640 samples over 32.0 s at 20 Hz" in result.stdout
    (report_file,) = outputs.glob("runs/*/*/log_report.json")
    report = json.loads(report_file.read_text())
    assert report["labels"] == "commanded actions on /cmd_vel" and report["streams"]["odometry"]["rate_hz"] == pytest.approx(20.0)
    assert set(report["label_counts"]) == {"forward", "left", "right", "still"}
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    (run,) = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    assert run.data.metrics["log_rate_hz"] == pytest.approx(20.0) and run.data.metrics["ari"] == pytest.approx(ari, abs=1e-3)
