"""Real robot logs as input: a recorded trajectory stands in for the simulator (``simulator=replay``).

:class:`ReplaySimulator` reads a log once, when it is built, checks it, resamples it to
``rate_hz`` and converts it to the 13 body-frame values of :data:`grail.trajectory.COLUMNS`;
``run`` then hands that table to the pipeline like a simulator would. Readable logs:

* CSV and Parquet tables, with a column mapping (``columns``: GRAIL name -> column in the file;
  unmapped names are looked up as they are) and units (``units``). Required: ``t``, ``x``, ``y``
  and an orientation, as ``yaw`` (``roll``, ``pitch`` optional) or as a quaternion ``qx, qy, qz,
  qw``. ``z`` defaults to 0. A velocity without a column is computed from the poses. Velocities
  are body-frame unless ``velocity_frame=world``.
* ROS 1 bags (``.bag``), ROS 2 bags (a folder with ``metadata.yaml``, sqlite3 or MCAP storage, or
  a bare ``.db3``) and MCAP files (``.mcap``), read with the pure-Python ``rosbags`` library:
  ``nav_msgs/msg/Odometry`` on ``odometry_topic`` (its twist is in the body frame, REP 105) and,
  optionally, ``sensor_msgs/msg/Imu`` on ``imu_topic``, whose gyro gives wx, wy, wz and whose
  orientation (when given) gives roll and pitch. ROS messages are in SI units (REP 103).

Every problem with the log (missing file, column or topic, wrong message type, NaN or infinite
values, timestamps that go backwards or repeat, a rate far from the expected one, a gap, an
empty file) is an :class:`~grail.errors.InputError` naming the file and what is wrong; a bad
setting is a :class:`~grail.errors.ConfigError`. Both are raised by the constructor, before the
pipeline writes anything.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from grail.errors import ConfigError, InputError
from grail.sim.actuation import ActuationSequence, _plain
from grail.sim.units import MAPPABLE, QUATERNION, UNIT_FACTORS
from grail.trajectory import COLUMNS, EVAL_COLUMN, VELOCITY_CHANNELS

log = logging.getLogger(__name__)

ANGLES: tuple[str, ...] = ("roll", "pitch", "yaw")
QUANTITY: dict[str, str] = {
    "t": "time", "x": "length", "y": "length", "z": "length",
    "u": "linear_velocity", "v": "linear_velocity", "w": "linear_velocity",
    "wx": "angular_velocity", "wy": "angular_velocity", "wz": "angular_velocity",
    "roll": "angle", "pitch": "angle", "yaw": "angle",
}  # fmt: skip
FORMATS: dict[str, str] = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet", ".bag": "rosbag1",
                           ".mcap": "mcap", ".db3": "rosbag2"}
BAG_FORMATS = ("rosbag1", "rosbag2", "mcap")
ODOMETRY = "nav_msgs/msg/Odometry"
IMU = "sensor_msgs/msg/Imu"


@dataclass
class Stream:
    """Samples of one source before resampling: stamps (s), SI values by channel, optional labels.

    ``where`` says, per channel, where the values came from (for error messages), ``unit`` what
    one sample is called in the file ("row", "message").
    """

    t: np.ndarray
    values: dict[str, np.ndarray]
    where: dict[str, str]
    unit: str
    labels: np.ndarray | None = None


# -- reading --------------------------------------------------------------------------------


def detect_format(path: Path, fmt: str = "auto") -> str:
    """The log format, from ``fmt`` or else from the name (a folder is a ROS 2 bag)."""
    if fmt != "auto":
        if fmt not in (*FORMATS.values(), "auto"):
            raise ConfigError(f"simulator.format={fmt!r}: choose one of auto, {', '.join(sorted(set(FORMATS.values())))}")
        return fmt
    if path.is_dir():
        return "rosbag2"
    if path.suffix.lower() not in FORMATS:
        raise ConfigError(f"simulator.path={str(path)!r}: cannot tell the format from the name; "
                          f"name it *{', *'.join(FORMATS)} or set simulator.format")
    return FORMATS[path.suffix.lower()]


MAX_LINE_BYTES = 1 << 20  # a CSV row longer than this is not a log sample (binary, or holes of a sparse file)
_BLOCK_BYTES = 8 << 20  # the CSV is checked and parsed this many bytes / rows at a time
_CHUNK_ROWS = 200_000


def _read_frame(path: Path, fmt: str, max_table_mb: float = 512.0) -> pd.DataFrame:
    """A CSV or Parquet file as a DataFrame; an empty, unreadable or too large file is an InputError.

    A table is read whole into memory, so one larger than ``max_table_mb`` is refused before
    reading; a CSV is first checked block by block (a NUL byte or a line longer than
    ``MAX_LINE_BYTES`` means it is not a text log) and then parsed in chunks of rows, so no
    single allocation grows with a malformed file.
    """
    size = path.stat().st_size if path.is_file() else 0
    if path.is_file() and size == 0:
        raise InputError(f"{path}: the file is empty")
    if size > max_table_mb * 2**20:
        megabytes = size / 2**20
        shown = f"{megabytes:,.0f}" if megabytes >= 10 else f"{megabytes:.2g}"
        raise InputError(f"{path}: the file is {shown} MB, more than simulator.max_table_mb="
                         f"{max_table_mb:g} (a CSV/Parquet log is read whole into memory); cut the log to the part to "
                         "analyse, or raise simulator.max_table_mb")
    try:
        if fmt == "parquet":
            frame = pd.read_parquet(path)
        else:
            _check_csv_text(path)
            with pd.read_csv(path, chunksize=_CHUNK_ROWS) as chunks:
                frame = pd.concat(list(chunks), ignore_index=True)
    except InputError:
        raise
    except pd.errors.EmptyDataError:
        raise InputError(f"{path}: the file is empty") from None
    except Exception as exc:  # pyarrow and the CSV parser raise many types; the first line says what
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{path}: not a readable {fmt} file ({first})") from None
    if frame.empty:
        raise InputError(f"{path}: no samples (the table has a header but no rows)")
    return frame


def _check_csv_text(path: Path) -> None:
    """Read the file in blocks: a NUL byte or an overlong line is an InputError naming its offset."""
    offset, current = 0, 0  # current: the length of the line still open at the end of the last block
    with open(path, "rb") as file:
        while block := file.read(_BLOCK_BYTES):
            nul = block.find(b"\0")
            if nul >= 0:
                raise InputError(f"{path}: byte {offset + nul} is a NUL byte: not a CSV text file (a binary file, or "
                                 "one with holes such as a sparse or partly written file)")
            parts = block.split(b"\n")
            lengths = [current + len(parts[0]), *(len(part) for part in parts[1:])]
            if max(lengths) > MAX_LINE_BYTES:
                raise InputError(f"{path}: a line in bytes {offset}-{offset + len(block)} is longer than "
                                 f"{MAX_LINE_BYTES} bytes: not a CSV log of samples")
            current = lengths[-1]
            offset += len(block)


def _column(path: Path, frame: pd.DataFrame, column: str, key: str) -> np.ndarray:
    """One numeric column as floats, or an InputError naming it."""
    values = pd.to_numeric(frame[column], errors="coerce")
    bad = values.isna() & frame[column].notna()
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        named = repr(column) if column == key else f"{column!r} ({key})"
        raise InputError(f"{path}: column {named} holds {frame[column].iloc[row]!r} in row {row + 1}, not a number")
    return values.to_numpy(dtype=float)


def read_table(path: Path, fmt: str, columns: Mapping[str, str], units: Mapping[str, str],
               velocity_frame: str = "body", label_column: str | None = None, max_table_mb: float = 512.0) -> Stream:
    """A CSV/Parquet log as a Stream: mapped columns, SI units, orientation as roll/pitch/yaw.

    Velocities keep the frame they were logged in (see :func:`to_table`); missing optional
    channels are simply absent from ``values``. A file larger than ``max_table_mb`` is refused.
    """
    frame = _read_frame(path, fmt, max_table_mb)

    def name(key: str) -> str:
        return str(columns.get(key, key))

    def missing(key: str, why: str) -> InputError:
        return InputError(f"{path}: no column {name(key)!r} ({why}); the file has {', '.join(map(str, frame.columns))}; "
                          f"map it with simulator.columns.{key}=<column>")

    for key in columns:  # a column the user named explicitly must be there
        if name(key) not in frame.columns:
            raise missing(key, f"simulator.columns.{key}")
    for key in ("t", "x", "y"):
        if name(key) not in frame.columns:
            raise missing(key, "required")
    has_yaw = name("yaw") in frame.columns
    has_quaternion = all(name(q) in frame.columns for q in QUATERNION)
    if not has_yaw and not has_quaternion:
        raise missing("yaw", "an orientation is required: yaw, or the quaternion qx, qy, qz, qw")
    wanted = ["t", "x", "y", "z", *VELOCITY_CHANNELS]
    wanted += list(QUATERNION) if has_quaternion and not has_yaw else list(ANGLES)
    values: dict[str, np.ndarray] = {}
    where: dict[str, str] = {}
    for key in wanted:
        if name(key) not in frame.columns:
            continue
        factor = UNIT_FACTORS[QUANTITY[key]][units[QUANTITY[key]]] if key in QUANTITY else 1.0  # a quaternion has none
        values[key] = _column(path, frame, name(key), key) * factor
        where[key] = f"column {name(key)!r}"
    if "qx" in values:
        _check_finite(path, Stream(values["t"], values, where, "row"), list(QUATERNION))
        quaternions = np.column_stack([values.pop(q) for q in QUATERNION])
        norms = np.linalg.norm(quaternions, axis=1)
        if (norms < 1e-6).any():
            row = int(np.flatnonzero(norms < 1e-6)[0])
            raise InputError(f"{path}: the quaternion in row {row + 1} is zero; it cannot be an orientation")
        values.update(_euler(quaternions, "the quaternion columns", ", ".join(map(repr, map(name, QUATERNION))), where))
    labels = None
    if label_column is not None:
        if label_column not in frame.columns:
            raise InputError(f"{path}: no column {label_column!r} (simulator.label_column); "
                             f"the file has {', '.join(map(str, frame.columns))}")
        labels = frame[label_column].astype(str).to_numpy()
    stream = Stream(values.pop("t"), values, where, "row", labels)
    if velocity_frame == "world":
        stream.values.update(_world_to_body(stream.values))
    return stream


def _stamp(message: Any, timestamp_ns: int, stamps: str) -> float:
    if stamps == "log":
        return timestamp_ns * 1e-9
    stamp = message.header.stamp
    return stamp.sec + stamp.nanosec * 1e-9


def _connections(path: Path, reader: Any, topic: str, msgtype: str, key: str) -> list[Any]:
    """The bag's connections on ``topic``, checked to carry ``msgtype``."""
    found = [c for c in reader.connections if c.topic == topic]
    if not found:
        topics = ", ".join(sorted(f"{c.topic} ({c.msgtype})" for c in reader.connections)) or "none"
        raise InputError(f"{path}: no topic {topic!r} (simulator.{key}); the log has {topics}")
    wrong = [c.msgtype for c in found if c.msgtype != msgtype]
    if wrong:
        raise InputError(f"{path}: topic {topic!r} carries {wrong[0]}, expected {msgtype} (simulator.{key})")
    return found


def read_bag(path: Path, fmt: str, odometry_topic: str, imu_topic: str | None = None,
             stamps: str = "header") -> tuple[Stream, Stream | None]:
    """Odometry (and IMU) messages of a ROS 1/ROS 2 bag or MCAP file as Streams."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if path.is_file() and path.stat().st_size == 0:
        raise InputError(f"{path}: the file is empty")
    kind = {"rosbag1": "ROS 1 bag", "rosbag2": "ROS 2 bag", "mcap": "MCAP file"}[fmt]
    if fmt == "rosbag1" and path.suffix != ".bag":
        raise ConfigError(f"simulator.path={str(path)!r}: a ROS 1 bag must be named *.bag (rosbags reads it by its suffix)")
    odometry: list[tuple[float, Any]] = []
    imu: list[tuple[float, Any]] = []
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            wanted = _connections(path, reader, odometry_topic, ODOMETRY, "odometry_topic")
            if imu_topic is not None:
                wanted += _connections(path, reader, imu_topic, IMU, "imu_topic")
            for connection, timestamp, raw in reader.messages(connections=wanted):
                message = reader.deserialize(raw, connection.msgtype)
                target = odometry if connection.topic == odometry_topic else imu
                target.append((_stamp(message, timestamp, stamps), message))
    except InputError:
        raise
    except Exception as exc:  # rosbags' reader, storage and serde errors: the first line says what
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{path}: not a readable {kind} ({first})") from None
    if not odometry:
        raise InputError(f"{path}: topic {odometry_topic!r} has no messages")
    if imu_topic is not None and not imu:
        raise InputError(f"{path}: topic {imu_topic!r} has no messages")
    return _odometry_stream(odometry_topic, odometry), _imu_stream(imu_topic, imu) if imu_topic else None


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
    values.update(_euler(quaternions, topic, "pose.pose.orientation", where))
    return Stream(np.array([t for t, _ in messages]), values, where, "message")


def _imu_stream(topic: str, messages: list[tuple[float, Any]]) -> Stream:
    values = {key: np.array([getattr(m.angular_velocity, axis) for _, m in messages], dtype=float)
              for key, axis in (("wx", "x"), ("wy", "y"), ("wz", "z"))}
    where = {key: f"{topic} angular_velocity" for key in values}
    # orientation_covariance[0] == -1 means "no orientation estimate" (sensor_msgs/Imu)
    if all(float(m.orientation_covariance[0]) != -1.0 for _, m in messages):
        quaternions = np.array([[m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w]
                                for _, m in messages], dtype=float)
        angles = _euler(quaternions, topic, "orientation", where)
        values.update({"roll": angles["roll"], "pitch": angles["pitch"]})
    return Stream(np.array([t for t, _ in messages]), values, where, "message")


def _euler(quaternions: np.ndarray, topic: str, field: str, where: dict[str, str]) -> dict[str, np.ndarray]:
    """Roll, pitch, yaw (PyBullet's and Drake's convention: extrinsic x-y-z) of quaternion rows."""
    from scipy.spatial.transform import Rotation

    norms = np.linalg.norm(quaternions, axis=1)
    ok = np.isfinite(norms) & (norms > 1e-6)
    angles = np.full((len(quaternions), 3), np.nan)  # a bad quaternion becomes NaN, reported by the checks
    if ok.any():
        angles[ok] = Rotation.from_quat(quaternions[ok]).as_euler("xyz")
    for key in ANGLES:
        where[key] = f"{topic} {field}"
    return {key: angles[:, i] for i, key in enumerate(ANGLES)}


# -- checking -------------------------------------------------------------------------------


def _check_finite(path: Path, stream: Stream, keys: list[str] | None = None) -> None:
    if not np.isfinite(stream.t).all():
        i = int(np.flatnonzero(~np.isfinite(stream.t))[0])
        raise InputError(f"{path}: the timestamp of {stream.unit} {i + 1} is {stream.t[i]!r}; timestamps must be finite")
    for key in keys or list(stream.values):
        column = stream.values[key]
        bad = ~np.isfinite(column)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            value = "NaN" if np.isnan(column[i]) else ("infinite" if np.isinf(column[i]) else repr(column[i]))
            raise InputError(f"{path}: {key} from {stream.where[key]} is {value} in {stream.unit} {i + 1} "
                             f"(t={stream.t[i] - stream.t[0]:.3f} s); every value must be a finite number")


def check_stream(path: Path, stream: Stream, expected_hz: float | None, tolerance: float, max_gap_s: float,
                 what: str = "log") -> None:
    """Reject a stream GRAIL cannot resample honestly: too short, non-finite, unordered, off-rate or gappy.

    ``expected_hz`` None skips the rate check (e.g. for the IMU, resampled onto the odometry's grid).
    """
    if len(stream.t) < 2:
        raise InputError(f"{path}: only {len(stream.t)} {stream.unit}(s) in the {what}; at least 2 are needed")
    _check_finite(path, stream)
    steps = np.diff(stream.t)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        how = "repeat" if steps[i - 1] == 0 else "go backwards"
        raise InputError(f"{path}: timestamps {how} at {stream.unit} {i + 1} of the {what} "
                         f"(t={stream.t[i] - stream.t[0]:.6f} s after {stream.t[i - 1] - stream.t[0]:.6f} s)")
    if expected_hz is not None:
        rate = 1.0 / float(np.median(steps))
        if abs(rate - expected_hz) > tolerance * expected_hz:
            raise InputError(f"{path}: the {what} is sampled at {rate:.3g} Hz, far from the expected {expected_hz:g} Hz "
                             f"(+/-{tolerance:.0%}); if that is its rate, set simulator.log_rate_hz={rate:.3g} "
                             f"(it is then resampled to simulator.rate_hz)")
    if steps.max() > max_gap_s:
        i = int(np.argmax(steps))
        raise InputError(f"{path}: a {steps[i]:.3g} s gap in the {what} after t={stream.t[i] - stream.t[0]:.3f} s "
                         f"(simulator.max_gap_s={max_gap_s:g}); cut the log or raise max_gap_s")


# -- converting -----------------------------------------------------------------------------


def _rotations(values: Mapping[str, np.ndarray]) -> Any:
    """scipy Rotations of the roll/pitch/yaw rows (imported here: config.py imports this module)."""
    from scipy.spatial.transform import Rotation

    n = len(values["yaw"])
    roll = values.get("roll", np.zeros(n))
    pitch = values.get("pitch", np.zeros(n))
    return Rotation.from_euler("xyz", np.column_stack([roll, pitch, values["yaw"]]))


def _world_to_body(values: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """World-frame velocity channels rotated into the body frame (those present)."""
    inverse = _rotations(values).inv()
    out: dict[str, np.ndarray] = {}
    for triple in (("u", "v", "w"), ("wx", "wy", "wz")):
        if any(k in values for k in triple):
            n = len(values["yaw"])
            vectors = np.column_stack([values.get(k, np.zeros(n)) for k in triple])
            body = inverse.apply(vectors)
            out.update({k: body[:, i] for i, k in enumerate(triple) if k in values})
    return out


def _interp(grid: np.ndarray, t: np.ndarray, values: np.ndarray, angle: bool = False) -> np.ndarray:
    if angle:  # unwrap, interpolate, wrap back to (-pi, pi]
        resampled = np.interp(grid, t, np.unwrap(values))
        return np.arctan2(np.sin(resampled), np.cos(resampled))
    return np.interp(grid, t, values)


def _derived_velocities(grid: np.ndarray, table: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Body-frame velocities from the resampled poses: differentiated positions and orientations."""
    rotations = _rotations(table)
    world = np.column_stack([np.gradient(table[k], grid) for k in ("x", "y", "z")])
    u, v, w = rotations.inv().apply(world).T
    # body rate: the relative rotation between neighbouring samples (central where possible)
    before = np.r_[0, np.arange(len(grid) - 1)]
    after = np.r_[np.arange(1, len(grid)), len(grid) - 1]
    relative = (rotations[before].inv() * rotations[after]).as_rotvec()
    rates = relative / (grid[after] - grid[before])[:, None]
    return {"u": u, "v": v, "w": w, "wx": rates[:, 0], "wy": rates[:, 1], "wz": rates[:, 2]}


def to_table(odometry: Stream, rate_hz: float, imu: Stream | None = None) -> pd.DataFrame:
    """Resample onto t = 0, 1/rate_hz, ... (linear, angles unwrapped) and fill the 13 columns.

    The IMU (when given) overrides wx, wy, wz and, when it has an orientation, roll and pitch;
    a velocity channel neither source has is computed from the poses.
    """
    start = odometry.t[0]
    if imu is not None:
        start = max(start, imu.t[0])
    end = min(odometry.t[-1], imu.t[-1]) if imu is not None else odometry.t[-1]
    grid = start + np.arange(int(math.floor((end - start) * rate_hz + 1e-6)) + 1) / rate_hz
    table: dict[str, np.ndarray] = {}
    for stream in (odometry, imu):
        if stream is None:
            continue
        for key, values in stream.values.items():
            table[key] = _interp(grid, stream.t, values, angle=key in ANGLES)
    n = len(grid)
    table.setdefault("z", np.zeros(n))
    for key in ("roll", "pitch"):
        table.setdefault(key, np.zeros(n))
    missing = [k for k in VELOCITY_CHANNELS if k not in table]
    if missing:
        derived = _derived_velocities(grid, table)
        table.update({k: derived[k] for k in missing})
    frame = pd.DataFrame({"t": grid - grid[0], **{k: table[k] for k in COLUMNS[1:]}}, columns=list(COLUMNS))
    if odometry.labels is not None:  # the label of the last sample at or before each grid time
        index = np.searchsorted(odometry.t, grid, side="right") - 1
        frame[EVAL_COLUMN] = odometry.labels[np.clip(index, 0, len(odometry.labels) - 1)]
    else:
        frame[EVAL_COLUMN] = None  # a real log has no commanded actions: no ARI
    return frame


# -- the simulator stand-in -----------------------------------------------------------------


def _positive(name: str, value: Any, upper: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0 \
            or (upper is not None and value >= upper):
        bound = f" and < {upper:g}" if upper is not None else ""
        raise ConfigError(f"simulator.{name}={value!r}: must be a number > 0{bound}")
    return float(value)


class ReplaySimulator:
    """A recorded trajectory in place of the simulator: read, checked and resampled when built.

    ``columns`` and ``units`` apply to CSV/Parquet; ``odometry_topic``, ``imu_topic`` and
    ``stamps`` ("header": message header stamps, "log": the recorder's receive times) to bags.
    ``log_rate_hz`` is the rate the log was recorded at (None = ``rate_hz``): a log sampled
    farther than ``rate_tolerance`` from it is rejected, and so is a gap longer than ``max_gap_s``.
    ``label_column`` optionally names a column of known actions, kept as the evaluation column.
    ``robot`` and ``physics_hz`` are used when plans are later driven in a simulated maze.
    ``max_table_mb`` caps a CSV/Parquet log, which is read whole (bags are read message by message).
    """

    def __init__(
        self,
        path: str,
        format: str = "auto",
        rate_hz: float = 20.0,
        log_rate_hz: float | None = None,
        rate_tolerance: float = 0.25,
        max_gap_s: float = 0.5,
        columns: Mapping[str, str] | None = None,
        units: Mapping[str, str] | None = None,
        velocity_frame: str = "body",
        label_column: str | None = None,
        odometry_topic: str = "/odom",
        imu_topic: str | None = None,
        stamps: str = "header",
        robot: str = "diffdrive",
        physics_hz: int = 240,
        progress: bool = True,
        max_table_mb: float = 512.0,
    ) -> None:
        self.rate_hz = _positive("rate_hz", rate_hz)
        self.log_rate_hz = self.rate_hz if log_rate_hz is None else _positive("log_rate_hz", log_rate_hz)
        self.rate_tolerance = _positive("rate_tolerance", rate_tolerance, upper=1.0)
        self.max_gap_s = _positive("max_gap_s", max_gap_s)
        columns = {k: v for k, v in dict(_plain(columns) or {}).items() if v is not None}  # None: same name
        unknown = [k for k in columns if k not in MAPPABLE]
        if unknown:
            raise ConfigError(f"simulator.columns.{unknown[0]}: unknown name; map any of {', '.join(MAPPABLE)}")
        units = {"time": "s", "length": "m", "angle": "rad", "linear_velocity": "m/s", "angular_velocity": "rad/s",
                 **dict(_plain(units) or {})}
        for quantity, unit in units.items():
            if quantity not in UNIT_FACTORS:
                raise ConfigError(f"simulator.units.{quantity}: unknown quantity; choose among {', '.join(UNIT_FACTORS)}")
            if unit not in UNIT_FACTORS[quantity]:
                raise ConfigError(f"simulator.units.{quantity}={unit!r}: choose one of {', '.join(UNIT_FACTORS[quantity])}")
        if velocity_frame not in ("body", "world"):
            raise ConfigError(f"simulator.velocity_frame={velocity_frame!r}: choose one of body, world")
        if stamps not in ("header", "log"):
            raise ConfigError(f"simulator.stamps={stamps!r}: choose one of header, log")
        self.robot, self.physics_hz, self.progress = robot, physics_hz, progress
        if not path:
            raise ConfigError("simulator.path: no log given; set simulator.path=<your log file or bag folder>")
        self.path = Path(path).expanduser()
        if not self.path.exists():
            raise InputError(f"{self.path}: no such file or folder (simulator.path)")
        self.format = detect_format(self.path, format)
        imu = None
        if self.format in BAG_FORMATS:
            odometry, imu = read_bag(self.path, self.format, odometry_topic, imu_topic, stamps)
        else:
            odometry = read_table(self.path, self.format, columns, units, velocity_frame, label_column,
                                  _positive("max_table_mb", max_table_mb))
        check_stream(self.path, odometry, self.log_rate_hz, self.rate_tolerance, self.max_gap_s,
                     what="odometry" if self.format in BAG_FORMATS else "log")
        if imu is not None:
            check_stream(self.path, imu, None, self.rate_tolerance, self.max_gap_s, what=f"IMU topic {imu_topic!r}")
            overlap = min(odometry.t[-1], imu.t[-1]) - max(odometry.t[0], imu.t[0])
            if overlap < 2.0 / self.rate_hz:
                raise InputError(f"{self.path}: the IMU topic {imu_topic!r} and the odometry do not overlap in time")
        self.table = to_table(odometry, self.rate_hz, imu)
        log.info("read %s (%s): %d samples over %.1f s, resampled to %g Hz", self.path, self.format,
                 len(odometry.t), odometry.t[-1] - odometry.t[0], self.rate_hz)

    @property
    def world_factory(self) -> Any:
        """The world class plans are driven in: a log has no world of its own, so PyBullet's."""
        from grail.sim.pybullet_sim import PyBulletWorld  # not at import: config.py imports this module

        return PyBulletWorld

    def run(self, actuation: ActuationSequence | None = None) -> pd.DataFrame:
        """The log's table (:data:`grail.trajectory.COLUMNS` plus the evaluation column); ``actuation`` is not used."""
        return self.table.copy()
