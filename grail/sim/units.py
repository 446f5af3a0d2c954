"""The units and column names a recorded robot log may use (:mod:`grail.sim.replay` reads the log).

Constants only, so the config schema can list the valid choices without importing the log reader.
"""

from __future__ import annotations

import math

from grail.trajectory import COLUMNS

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
