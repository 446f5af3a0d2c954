"""Real robot logs as input: a recorded trajectory stands in for the simulator (``simulator=replay``).

:class:`ReplaySimulator` reads a log once, when it is built, measures its rate, checks it,
keeps that rate (or resamples to ``rate_hz``) and converts it to the 13 body-frame values of
:data:`grail.trajectory.COLUMNS` (:mod:`grail.sim.log_stream`); ``run`` then hands that table to
the pipeline like a simulator would, and :attr:`ReplaySimulator.log_report` says what was
measured. Readable logs:

* CSV and Parquet tables (read here), with a column mapping (``columns``: GRAIL name -> column in
  the file; unmapped names are looked up as they are) and units (``units``). Required: ``t``,
  ``x``, ``y`` and an orientation, as ``yaw`` (``roll``, ``pitch`` optional) or as a quaternion
  ``qx, qy, qz, qw``. ``z`` defaults to 0. A velocity without a column is computed from the
  poses. Velocities are body-frame unless ``velocity_frame=world``. ``label_column`` may name a
  column of known actions, kept for evaluation.
* ROS 1 bags (``.bag``), ROS 2 bags (a folder with ``metadata.yaml``, sqlite3 or MCAP storage, or
  a bare ``.db3``) and MCAP files (``.mcap``), read by :mod:`grail.sim.rosbag_log`: odometry,
  optionally an IMU, and optionally the velocity commands (``cmd_vel_topic``) as evaluation labels.

Every problem with the log (missing file, column or topic, wrong message type, NaN or infinite
values, timestamps that go backwards or repeat, a gap, irregular intervals, an empty file) is an
:class:`~grail.errors.InputError` naming the file and what is wrong; a bad setting is a
:class:`~grail.errors.ConfigError`. Both are raised by the constructor, before the pipeline
writes anything.
"""

from __future__ import annotations

import json
import logging
import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from grail.errors import ConfigError, InputError
from grail.sim.actuation import ActuationSequence, _plain
from grail.sim.log_stream import (ANGLES, AXIS_CORRELATION, HEADING_OFF_DEG, Stream, Timing, check_finite, check_stream,
                                  euler, heading_offset_deg, resampling, to_table, world_to_body, yaw_rate_axis)
from grail.trajectory import MAPPABLE, QUATERNION, UNIT_FACTORS
from grail.trajectory import EVAL_COLUMN, VELOCITY_CHANNELS

log = logging.getLogger(__name__)

QUANTITY: dict[str, str] = {
    "t": "time", "x": "length", "y": "length", "z": "length",
    "u": "linear_velocity", "v": "linear_velocity", "w": "linear_velocity",
    "wx": "angular_velocity", "wy": "angular_velocity", "wz": "angular_velocity",
    "roll": "angle", "pitch": "angle", "yaw": "angle",
}  # fmt: skip
FORMATS: dict[str, str] = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet", ".bag": "rosbag1",
                           ".mcap": "mcap", ".db3": "rosbag2"}
BAG_FORMATS = ("rosbag1", "rosbag2", "mcap")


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
        check_finite(path, Stream(values["t"], values, where, "row"), list(QUATERNION))
        quaternions = np.column_stack([values.pop(q) for q in QUATERNION])
        norms = np.linalg.norm(quaternions, axis=1)
        if (norms < 1e-6).any():
            row = int(np.flatnonzero(norms < 1e-6)[0])
            raise InputError(f"{path}: the quaternion in row {row + 1} is zero; it cannot be an orientation")
        values.update(euler(quaternions, "the quaternion columns", ", ".join(map(repr, map(name, QUATERNION))), where))
    labels = None
    if label_column is not None:
        if label_column not in frame.columns:
            raise InputError(f"{path}: no column {label_column!r} (simulator.label_column); "
                             f"the file has {', '.join(map(str, frame.columns))}")
        labels = frame[label_column].astype(str).to_numpy()
    stream = Stream(values.pop("t"), values, where, "row", labels)
    if velocity_frame == "world":
        stream.values.update(world_to_body(stream.values))
    return stream


# -- the simulator stand-in -----------------------------------------------------------------


@dataclass
class LogReport:
    """What was measured in the log and how it became the table: logged, written and tracked with the run."""

    path: str
    format: str
    rate_hz: float  # the table's rate
    streams: dict[str, Timing]  # "odometry" (the log) and "imu": their measured timing
    velocities: dict[str, str]  # stream -> "averaged into bins" | "interpolated"
    labels: str  # where the evaluation column comes from
    label_counts: dict[str, int] = field(default_factory=dict)
    resampled: bool = True  # False: the table keeps the log's own rate (simulator.rate_hz=null)
    derived: list[str] = field(default_factory=list)  # velocity channels computed from the poses
    warnings: list[str] = field(default_factory=list)  # what the sensor checks found doubtful

    def line(self) -> str:
        """One line for the log and the end-of-run summary."""
        parts = [f"{name} {timing.describe('sample')}, velocities {self.velocities[name]}"
                 for name, timing in self.streams.items()]
        rate = f"resampled to {self.rate_hz:g} Hz" if self.resampled else f"kept at its own {self.rate_hz:.3g} Hz"
        derived = f"; {', '.join(self.derived)} derived from the poses" if self.derived else ""
        warned = "".join(f"; warning: {w}" for w in self.warnings)
        return f"log {self.path} ({self.format}): {'; '.join(parts)}; {rate}{derived}; labels: {self.labels}{warned}"

    def metrics(self) -> dict[str, float]:
        """Flat numbers for MLflow: the log's measured rate, jitter, longest gap, length (and the IMU's rate)."""
        odometry = self.streams["odometry"]
        metrics = {"log_rate_hz": odometry.rate_hz, "log_jitter": odometry.jitter, "log_max_gap_s": odometry.max_gap_s,
                   "log_duration_s": odometry.duration_s, "log_samples": float(odometry.samples)}
        if "imu" in self.streams:
            metrics.update({"log_imu_rate_hz": self.streams["imu"].rate_hz, "log_imu_jitter": self.streams["imu"].jitter})
        return metrics

    def write(self, path: Path) -> Path:
        """The report as JSON (``log_report.json`` in the run folder)."""
        path.write_text(json.dumps(asdict(self), indent=2) + "\n")
        return path


def _check_yaw_axis(path: Path, odometry: Stream, imu: Stream, topic: str | None) -> None:
    """Refuse, in one line, an IMU whose gyro carries the poses' yaw rate on another axis than z."""
    found = yaw_rate_axis(odometry, imu)
    if found is None:
        return
    axis, correlations = found
    if axis != "wz" and abs(correlations[axis]) >= AXIS_CORRELATION:
        shown = ", ".join(f"{k[1]} {v:+.2f}" for k, v in correlations.items())
        source = imu.where["wz"].removeprefix(f"{topic} ")
        raise InputError(f"{path}: the IMU topic {topic!r} ({source}) carries the yaw rate on its {axis[1]} "
                         f"axis, not z (correlation with the poses' yaw rate: {shown}): its frame is turned against "
                         "the robot's; remap the IMU to the body frame (REP 103) or leave simulator.imu_topic unset "
                         "to use the odometry's rates")


def _own_rate(timing: Timing) -> float:
    """The log's rate for its table: its median interval to the microsecond (stamps of 1.7e9 s carry float
    noise of a few 1e-7 s that would otherwise put the grid off the samples)."""
    return 1.0 / round(1.0 / timing.rate_hz, 6)


def _check_regular(path: Path) -> None:
    """A log is a regular file or a folder (a ROS 2 bag): a FIFO, socket or device would block or never end."""
    import stat

    mode = path.stat().st_mode
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else
                "a character device" if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode) else
                "not a regular file")
        raise InputError(f"{path}: {kind}, not a log file; give a regular file (CSV, Parquet, .bag, .mcap, .db3) or "
                         "a ROS 2 bag folder (simulator.path)")


def _positive(name: str, value: Any, upper: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0 \
            or (upper is not None and value >= upper):
        bound = f" and < {upper:g}" if upper is not None else ""
        raise ConfigError(f"simulator.{name}={value!r}: must be a number > 0{bound}")
    return float(value)


class ReplaySimulator:
    """A recorded trajectory in place of the simulator: read, measured, checked and resampled when built.

    ``columns`` and ``units`` apply to CSV/Parquet; ``odometry_topic``, ``imu_topic`` and
    ``stamps`` ("header": message header stamps, "log": the recorder's receive times) to bags.
    Any steady rate is accepted: the table keeps it (``rate_hz=None``) or is resampled to ``rate_hz``
    (``drive_rate_hz`` is the rate plans are driven at in the simulated maze); a gap longer than ``max_gap_s``
    or sample intervals with a jitter above ``max_jitter`` are refused (:func:`check_stream`).
    ``label_column`` (CSV/Parquet) or ``cmd_vel_topic`` (bags: ``geometry_msgs/Twist`` or
    ``TwistStamped``) gives the evaluation column; a command older than ``cmd_vel_timeout_s``
    counts as none (the robot stands still, as a base controller's command timeout makes it).
    ``robot`` drives the plans later in a simulated maze (at ``execution.physics_hz``).
    ``max_table_mb`` caps a CSV/Parquet log, which is read whole (bags are read message by message).
    """

    def __init__(
        self,
        *,
        path: str,
        format: str,
        rate_hz: float | None,
        max_jitter: float,
        max_gap_s: float,
        columns: Mapping[str, str | None],
        units: Mapping[str, str],
        velocity_frame: str,
        label_column: str | None,
        odometry_topic: str,
        imu_topic: str | None,
        cmd_vel_topic: str | None,
        cmd_vel_timeout_s: float | None,
        stamps: str,
        robot: str,
        progress: bool,
        max_table_mb: float,
        drive_rate_hz: float,
    ) -> None:
        # The values are conf/simulator/replay.yaml's: no default here to drift from them.
        asked_rate = None if rate_hz is None else _positive("rate_hz", rate_hz)
        self.drive_rate_hz = _positive("drive_rate_hz", drive_rate_hz)
        self.max_jitter = _positive("max_jitter", max_jitter)
        self.max_gap_s = _positive("max_gap_s", max_gap_s)
        timeout = None if cmd_vel_timeout_s is None else _positive("cmd_vel_timeout_s", cmd_vel_timeout_s)
        columns = {k: v for k, v in dict(_plain(columns) or {}).items() if v is not None}  # None: same name
        unknown = [k for k in columns if k not in MAPPABLE]
        if unknown:
            raise ConfigError(f"simulator.columns.{unknown[0]}: unknown name; map any of {', '.join(MAPPABLE)}")
        units = dict(_plain(units))
        for quantity, unit in units.items():
            if quantity not in UNIT_FACTORS:
                raise ConfigError(f"simulator.units.{quantity}: unknown quantity; choose among {', '.join(UNIT_FACTORS)}")
            if unit not in UNIT_FACTORS[quantity]:
                raise ConfigError(f"simulator.units.{quantity}={unit!r}: choose one of {', '.join(UNIT_FACTORS[quantity])}")
        if velocity_frame not in ("body", "world"):
            raise ConfigError(f"simulator.velocity_frame={velocity_frame!r}: choose one of body, world")
        if stamps not in ("header", "log"):
            raise ConfigError(f"simulator.stamps={stamps!r}: choose one of header, log")
        self.robot, self.progress = robot, progress
        if not path:
            raise ConfigError("simulator.path: no log given; set simulator.path=<your log file or bag folder>")
        self.path = Path(path).expanduser()
        if not self.path.exists():
            raise InputError(f"{self.path}: no such file or folder (simulator.path)")
        _check_regular(self.path)
        self.format = detect_format(self.path, format)
        bag = self.format in BAG_FORMATS
        if bag and label_column is not None:
            raise ConfigError(f"simulator.label_column={label_column!r}: applies to CSV/Parquet logs; a bag's "
                              "commanded actions come from simulator.cmd_vel_topic=<topic>")
        if not bag and cmd_vel_topic is not None:
            raise ConfigError(f"simulator.cmd_vel_topic={cmd_vel_topic!r}: applies to ROS bags and MCAP files; a "
                              "CSV/Parquet log's actions come from simulator.label_column=<column>")
        imu = commands = None
        if bag:
            from grail.sim.rosbag_log import read_bag  # rosbags is imported only for a bag

            odometry, imu, commands = read_bag(self.path, self.format, odometry_topic, imu_topic, stamps, cmd_vel_topic)
        else:
            odometry = read_table(self.path, self.format, columns, units, velocity_frame, label_column,
                                  _positive("max_table_mb", max_table_mb))
        streams = {"odometry": check_stream(self.path, odometry, self.max_jitter, self.max_gap_s,
                                            what="odometry" if bag else "log")}
        self.rate_hz = asked_rate or _own_rate(streams["odometry"])  # the log's own rate unless one is asked for
        self.resampled = asked_rate is not None
        if imu is not None:
            streams["imu"] = check_stream(self.path, imu, self.max_jitter, self.max_gap_s, what=f"IMU topic {imu_topic!r}")
            overlap = min(odometry.t[-1], imu.t[-1]) - max(odometry.t[0], imu.t[0])
            if overlap < 2.0 / self.rate_hz:
                raise InputError(f"{self.path}: the IMU topic {imu_topic!r} and the odometry do not overlap in time")
        if commands is not None and (commands.t[0] >= odometry.t[-1] or commands.t[-1] < odometry.t[0] - (timeout or 0)):
            raise InputError(f"{self.path}: the commands on {cmd_vel_topic!r} (t={commands.t[0]:.3f}-{commands.t[-1]:.3f} s) "
                             f"do not overlap the odometry (t={odometry.t[0]:.3f}-{odometry.t[-1]:.3f} s); with "
                             "header stamps both must use one clock (simulator.stamps=log uses the recorder's)")
        if imu is not None:
            _check_yaw_axis(self.path, odometry, imu, imu_topic)
        self.table = to_table(odometry, self.rate_hz, imu, commands, timeout)
        measured = set(odometry.values) | (set(imu.values) if imu is not None else set())
        derived = [c for c in VELOCITY_CHANNELS if c not in measured]
        offset = heading_offset_deg(odometry)
        warnings = [] if offset is None or offset <= HEADING_OFF_DEG else [
            f"the pose heading is {offset:.0f} deg off the direction of travel (median while moving): the yaw may be "
            "of another frame than the positions (a camera, a turned IMU)"]
        labels = (f"column {label_column!r}" if label_column is not None else
                  f"commanded actions on {cmd_vel_topic}" if cmd_vel_topic is not None else "none (no ARI)")
        counts = Counter(self.table[EVAL_COLUMN].dropna()) if label_column or cmd_vel_topic else Counter()
        self.log_report = LogReport(str(self.path), self.format, self.rate_hz, streams,
                                    {name: resampling(timing.rate_hz, self.rate_hz) for name, timing in streams.items()},
                                    labels, {str(k): int(n) for k, n in sorted(counts.items())}, self.resampled,
                                    derived, warnings)
        log.info("read %s", self.log_report.line())
        for warning in warnings:
            log.warning("%s: %s", self.path, warning)

    @property
    def world_factory(self) -> Any:
        """The world class plans are driven in: a log has no world of its own, so PyBullet's."""
        from grail.sim.pybullet_sim import PyBulletWorld  # not at import: config.py imports this module

        return PyBulletWorld

    def run(self, actuation: ActuationSequence | None = None) -> pd.DataFrame:
        """The log's table (:data:`grail.trajectory.COLUMNS` plus the evaluation column); ``actuation`` is not used."""
        return self.table.copy()
