"""Samples of a recorded log on their way to the analysed table: checked, timed, resampled.

A log is read (:mod:`grail.sim.replay` for CSV/Parquet, :mod:`grail.sim.rosbag_log` for bags)
into :class:`Stream`\\ s. :func:`check_stream` measures each stream's rate from its timestamps
and refuses only what cannot be resampled honestly (unordered or non-finite stamps, gaps,
irregular intervals); :func:`to_table` puts the streams on the uniform grid of ``rate_hz`` and
fills the 13 body-frame columns of :data:`grail.trajectory.COLUMNS`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from grail.errors import InputError
from grail.trajectory import COLUMNS, EVAL_COLUMN, VELOCITY_CHANNELS

ANGLES: tuple[str, ...] = ("roll", "pitch", "yaw")
AVERAGE_FROM = 1.5
"""A stream with at least this many samples per grid period has its velocities averaged into bins."""
IDLE = "still"
"""The label of a sample no command is in effect for (the actuation's name for standing still)."""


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


@dataclass(frozen=True)
class Timing:
    """What the timestamps of a stream say: its rate, how regular it is, its longest gap."""

    samples: int
    duration_s: float
    rate_hz: float  # 1 / the median interval: a dropped message does not move it
    jitter: float  # the median deviation of the intervals from their mean, as a fraction of the mean
    max_gap_s: float

    def describe(self, unit: str) -> str:
        return (f"{self.samples} {unit}s over {self.duration_s:.1f} s at {self.rate_hz:.3g} Hz "
                f"(jitter {self.jitter:.1%})")


def euler(quaternions: np.ndarray, topic: str, field: str, where: dict[str, str]) -> dict[str, np.ndarray]:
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


def check_finite(path: Path, stream: Stream, keys: list[str] | None = None) -> None:
    """Every stamp and value (of ``keys``, default all) is finite, or an InputError naming the first that is not."""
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


def measured_rate(t: np.ndarray) -> float:
    """Samples per second: 1 / the median interval (robust to the odd dropped or late message)."""
    return 1.0 / float(np.median(np.diff(t)))


def check_stream(path: Path, stream: Stream, max_jitter: float, max_gap_s: float, what: str = "log") -> Timing:
    """Measure the stream's rate and refuse one GRAIL cannot resample honestly.

    Refused: fewer than 2 samples, non-finite values, stamps that repeat or go backwards, a rate
    slower than one sample per ``max_gap_s``, a gap longer than ``max_gap_s``, and jitter above
    ``max_jitter``. Jitter is the median deviation of the intervals from the mean interval
    (duration / intervals), as a fraction of the mean: stamps with random timing noise of +-a
    have a jitter of about 0.6 a / interval, receive times of messages delivered in bursts one
    near 1, and a log in which a share q of the intervals spans a dropped message one of
    q / (1 + q) (0.25: a third of them), so a dropped message here and there is accepted. Any steady rate is accepted;
    :func:`to_table` resamples it.
    """
    if len(stream.t) < 2:
        raise InputError(f"{path}: only {len(stream.t)} {stream.unit}(s) in the {what}; at least 2 are needed")
    check_finite(path, stream)
    steps = np.diff(stream.t)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        how = "repeat" if steps[i - 1] == 0 else "go backwards"
        raise InputError(f"{path}: timestamps {how} at {stream.unit} {i + 1} of the {what} "
                         f"(t={stream.t[i] - stream.t[0]:.6f} s after {stream.t[i - 1] - stream.t[0]:.6f} s)")
    median, mean = float(np.median(steps)), float(np.mean(steps))
    timing = Timing(len(stream.t), float(stream.t[-1] - stream.t[0]), 1.0 / median,
                    float(np.median(np.abs(steps - mean))) / mean, float(steps.max()))
    if median > max_gap_s:
        raise InputError(f"{path}: the {what} is sampled at {timing.rate_hz:.3g} Hz (every {median:.3g} s), slower "
                         f"than one sample per simulator.max_gap_s={max_gap_s:g} s; a log of at least "
                         f"{1 / max_gap_s:.3g} Hz is needed, or raise max_gap_s")
    if timing.max_gap_s > max_gap_s:
        i = int(np.argmax(steps))
        raise InputError(f"{path}: a {steps[i]:.3g} s gap in the {what} after t={stream.t[i] - stream.t[0]:.3f} s "
                         f"(simulator.max_gap_s={max_gap_s:g}; the {what} is sampled at {timing.rate_hz:.3g} Hz); "
                         "cut the log or raise max_gap_s")
    if timing.jitter > max_jitter:
        raise InputError(f"{path}: the {what}'s sample intervals are irregular: {mean * 1e3:.3g} ms on average "
                         f"({1 / mean:.3g} Hz), typically {timing.jitter * mean * 1e3:.3g} ms off it (jitter "
                         f"{timing.jitter:.0%}), more than simulator.max_jitter={max_jitter:g}; steady stamps are "
                         "needed (sensor stamps: simulator.stamps=header), or raise max_jitter")
    return timing


MIN_TURNING = 0.02  # rad/s: a log whose yaw rate varies less than this has no turns to check a gyro against
AXIS_CORRELATION = 0.5  # a gyro axis this correlated with the poses' yaw rate carries it
HEADING_OFF_DEG = 20.0  # a pose heading further than this from the direction of travel is worth a warning
MOVING_SPEED = 0.2  # m/s: travel slower than this says nothing about the direction


def yaw_rate_axis(odometry: Stream, imu: Stream) -> tuple[str, dict[str, float]] | None:
    """The IMU gyro axis that carries the yaw rate of the odometry's poses, and each axis's correlation.

    None when the poses hardly turn (nothing to compare). A body-frame IMU (REP 103, z up) has it
    on z; an IMU mounted turned, whose frame is not remapped, on another axis.
    """
    turn = np.gradient(np.unwrap(odometry.values["yaw"]), odometry.t)
    at = np.interp(imu.t, odometry.t, turn)
    if float(np.std(at)) < MIN_TURNING:
        return None
    correlations = {}
    for key in ("wx", "wy", "wz"):
        gyro = imu.values[key]
        correlations[key] = float(np.corrcoef(gyro, at)[0, 1]) if np.std(gyro) > 0 else 0.0
    return max(correlations, key=lambda k: abs(correlations[k])), correlations


def heading_offset_deg(odometry: Stream) -> float | None:
    """The median angle (deg) between the pose heading and the direction of travel while moving.

    Driving backwards counts as along the heading. None when the log hardly moves. A heading far
    off the travel direction is a yaw of another frame (a camera, a turned IMU) or velocities and
    poses of different frames.
    """
    x, y, t = odometry.values["x"], odometry.values["y"], odometry.t
    dx, dy = np.gradient(x, t), np.gradient(y, t)
    moving = np.hypot(dx, dy) > MOVING_SPEED
    if moving.sum() < 10:
        return None
    off = np.abs(np.angle(np.exp(1j * (np.arctan2(dy, dx) - odometry.values["yaw"]))))[moving]
    return float(np.degrees(np.median(np.minimum(off, np.pi - off))))


# -- converting -----------------------------------------------------------------------------


def rotations(values: Mapping[str, np.ndarray]) -> Any:
    """scipy Rotations of the roll/pitch/yaw rows (imported here: config.py imports the log readers)."""
    from scipy.spatial.transform import Rotation

    n = len(values["yaw"])
    roll = values.get("roll", np.zeros(n))
    pitch = values.get("pitch", np.zeros(n))
    return Rotation.from_euler("xyz", np.column_stack([roll, pitch, values["yaw"]]))


def world_to_body(values: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """World-frame velocity channels rotated into the body frame (those present)."""
    inverse = rotations(values).inv()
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


def _bin_means(grid: np.ndarray, t: np.ndarray, values: np.ndarray, period: float) -> np.ndarray:
    """The mean of the piecewise-linear signal over each grid sample's bin [t_k - period/2, t_k + period/2].

    Each sample weighs by the time it covers, so uneven stamps and a dropped message do not skew
    the mean; a bin at the ends of the log covers only its part inside the log.
    """
    edges = np.clip(np.r_[grid - period / 2, grid[-1] + period / 2], t[0], t[-1])
    area = np.r_[0.0, np.cumsum(np.diff(t) * (values[1:] + values[:-1]) / 2)]  # the integral up to each stamp
    i = np.clip(np.searchsorted(t, edges, side="right") - 1, 0, len(t) - 2)
    at_edges = area[i] + (edges - t[i]) * (values[i] + np.interp(edges, t, values)) / 2
    return np.diff(at_edges) / np.diff(edges)


def resampling(stream_rate_hz: float, rate_hz: float) -> str:
    """How a stream's velocities reach the grid: "averaged into bins" or "interpolated"."""
    return "averaged into bins" if stream_rate_hz >= AVERAGE_FROM * rate_hz else "interpolated"


def _resample(grid: np.ndarray, stream: Stream, rate_hz: float) -> dict[str, np.ndarray]:
    """The stream's channels on the grid.

    Poses (positions, angles unwrapped) are interpolated linearly at the grid times: they are
    smooth, and interpolation is what a pose is between two stamps. Velocities are what an
    engineer decimating odometry or a gyro expects: from a log with at least ``AVERAGE_FROM``
    samples per grid period, the mean over each grid sample's bin (a box filter: the mean
    velocity over the period, with the sensor noise averaged down rather than aliased as picking
    every n-th sample would); from a slower log, where a bin holds about one sample and there is
    nothing to average, linear interpolation. A constant velocity stays that velocity either way.
    """
    average = resampling(measured_rate(stream.t), rate_hz) == "averaged into bins"
    out: dict[str, np.ndarray] = {}
    for key, values in stream.values.items():
        if average and key in VELOCITY_CHANNELS:
            out[key] = _bin_means(grid, stream.t, values, 1.0 / rate_hz)
        else:
            out[key] = _interp(grid, stream.t, values, angle=key in ANGLES)
    return out


def _derived_velocities(grid: np.ndarray, table: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Body-frame velocities from the resampled poses: differentiated positions and orientations."""
    rotation = rotations(table)
    world = np.column_stack([np.gradient(table[k], grid) for k in ("x", "y", "z")])
    u, v, w = rotation.inv().apply(world).T
    # body rate: the relative rotation between neighbouring samples (central where possible)
    before = np.r_[0, np.arange(len(grid) - 1)]
    after = np.r_[np.arange(1, len(grid)), len(grid) - 1]
    relative = (rotation[before].inv() * rotation[after]).as_rotvec()
    rates = relative / (grid[after] - grid[before])[:, None]
    return {"u": u, "v": v, "w": w, "wx": rates[:, 0], "wy": rates[:, 1], "wz": rates[:, 2]}


def command_labels(grid: np.ndarray, commands: Stream, timeout_s: float | None) -> np.ndarray:
    """Each grid sample's label: the name of the last command sent strictly before it.

    A command sent at the sample's own instant has not acted on the measured state yet (the
    simulators label a sample with the command that produced it the same way). No command yet,
    or the last one older than ``timeout_s`` (a base controller stops then), is :data:`IDLE`.
    """
    index = np.searchsorted(commands.t, grid, side="left") - 1
    names = commands.labels[np.clip(index, 0, None)].astype(object)
    idle = index < 0
    if timeout_s is not None:
        idle |= grid - commands.t[np.clip(index, 0, None)] > timeout_s
    names[idle] = IDLE
    return names


def to_table(odometry: Stream, rate_hz: float, imu: Stream | None = None, commands: Stream | None = None,
             command_timeout_s: float | None = None) -> pd.DataFrame:
    """Resample onto t = 0, 1/rate_hz, ... (see :func:`_resample`) and fill the 13 columns.

    The IMU (when given) overrides wx, wy, wz and, when it has an orientation, roll and pitch;
    a velocity channel neither source has is computed from the poses. The evaluation column
    holds the log's own labels (a CSV label column: the label of the last row at or before each
    grid time), else the commanded actions of ``commands`` (:func:`command_labels`), else None.
    """
    start = odometry.t[0]
    if imu is not None:
        start = max(start, imu.t[0])
    end = min(odometry.t[-1], imu.t[-1]) if imu is not None else odometry.t[-1]
    grid = start + np.arange(int(math.floor((end - start) * rate_hz + 1e-6)) + 1) / rate_hz
    table: dict[str, np.ndarray] = {}
    for stream in (odometry, imu):
        if stream is not None:
            table.update(_resample(grid, stream, rate_hz))
    n = len(grid)
    table.setdefault("z", np.zeros(n))
    for key in ("roll", "pitch"):
        table.setdefault(key, np.zeros(n))
    missing = [k for k in VELOCITY_CHANNELS if k not in table]
    if missing:
        derived = _derived_velocities(grid, table)
        table.update({k: derived[k] for k in missing})
    frame = pd.DataFrame({"t": grid - grid[0], **{k: table[k] for k in COLUMNS[1:]}}, columns=list(COLUMNS))
    if odometry.labels is not None:
        index = np.searchsorted(odometry.t, grid, side="right") - 1
        frame[EVAL_COLUMN] = odometry.labels[np.clip(index, 0, len(odometry.labels) - 1)]
    elif commands is not None:
        frame[EVAL_COLUMN] = command_labels(grid, commands, command_timeout_s)
    else:
        frame[EVAL_COLUMN] = None  # a log without labels or commands: no ARI
    return frame
