"""The 13-value odometry table every stage after the simulator reads.

Columns follow the paper: t; x, y, z (world position, m); u, v, w (body-frame linear velocity,
m/s); wx, wy, wz (body-frame angular velocity, rad/s); pitch, roll, yaw (rad). The simulator also
writes ``EVAL_COLUMN`` (the commanded action of each sample) for evaluation only: no stage of the
method may read it, which is why :func:`method_view` drops it.
"""

from __future__ import annotations

import math

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from grail.errors import InputError

if TYPE_CHECKING:  # the config schema reads the column names here: pandas stays out of start-up
    import pandas as pd

COLUMNS: tuple[str, ...] = ("t", "x", "y", "z", "u", "v", "w", "wx", "wy", "wz", "pitch", "roll", "yaw")
VELOCITY_CHANNELS: tuple[str, ...] = ("u", "v", "w", "wx", "wy", "wz")
EVAL_COLUMN = "commanded_action"


@dataclass(frozen=True)
class Channel:
    """How a channel is named in prompts and meanings, and its physical unit."""

    name: str
    description: str
    unit: str
    kind: str  # "linear" or "angular": a translation or a rotation about the body axis
    axis: str  # "x", "y" or "z" body axis


CHANNELS: dict[str, Channel] = {
    "u": Channel("u", "x body axis linear velocity", "m/s", "linear", "x"),
    "v": Channel("v", "y body axis linear velocity", "m/s", "linear", "y"),
    "w": Channel("w", "z body axis linear velocity", "m/s", "linear", "z"),
    "wx": Channel("wx", "x body axis angular velocity", "rad/s", "angular", "x"),
    "wy": Channel("wy", "y body axis angular velocity", "rad/s", "angular", "y"),
    "wz": Channel("wz", "z body axis angular velocity", "rad/s", "angular", "z"),
}


def method_view(table: pd.DataFrame) -> pd.DataFrame:
    """The table as the method may see it: the evaluation column removed."""
    return table.drop(columns=[EVAL_COLUMN], errors="ignore")


def save(table: pd.DataFrame, path: Path) -> Path:
    """Write the table as Parquet (``.parquet``) or CSV (anything else)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".parquet":
        table.to_parquet(path, index=False)
    else:
        table.to_csv(path, index=False)
    return path


def load(path: Path) -> pd.DataFrame:
    """Read a table written by :func:`save`, checking that the 13 columns are there."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such trajectory file")
    import pandas as pd

    table = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)}; expected {', '.join(COLUMNS)}")
    return table

# The units and column names a recorded robot log may use (grail.sim.replay reads the log; the config
# schema lists the valid choices from these).
UNIT_FACTORS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9},
    "length": {"m": 1.0, "cm": 0.01, "mm": 0.001, "ft": 0.3048, "in": 0.0254},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "linear_velocity": {"m/s": 1.0, "cm/s": 0.01, "mm/s": 0.001, "km/h": 1.0 / 3.6, "ft/s": 0.3048, "mph": 0.44704},
    "angular_velocity": {"rad/s": 1.0, "deg/s": math.pi / 180.0},
}
"""Factor to SI of each unit a table column may be in, by quantity."""

QUATERNION: tuple[str, ...] = ("qx", "qy", "qz", "qw")
MAPPABLE: tuple[str, ...] = (*COLUMNS, *QUATERNION)
"""The GRAIL names a log's columns can be mapped to (``simulator.columns``)."""
