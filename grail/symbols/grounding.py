"""Grounding: what each symbol means in physical units, and the motor primitive that replays it.

Both come from the cluster's own observations, never from the commanded actions: the meaning
names the channels that move (sign, mean, spread), and the primitive is the mean velocity
command plus how long one step lasts (one grid cell for a translation, one quarter turn for a
rotation), derived from the measured speed. A cluster in which nothing moves is the null action.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from grail.trajectory import CHANNELS, VELOCITY_CHANNELS

DRIFT_SHARE = 0.2
"""A channel whose cluster mean is under this share of the largest of its kind (linear, angular) is drift:
a car's lateral slip or a road's climb beside its forward speed is not a motion of the symbol."""


@dataclass(frozen=True)
class ChannelStats:
    channel: str
    description: str
    unit: str
    mean: float
    std: float
    moving: bool


@dataclass(frozen=True)
class MotorPrimitive:
    """A body-velocity command held for ``duration_s``: one discrete step of the action."""

    twist: dict[str, float]
    duration_s: float
    kind: str  # "translation", "rotation", "combined" or "null"
    step: str  # what one step achieves, in words


@dataclass(frozen=True)
class GroundedSymbol:
    cluster: int
    name: str
    identifier: str  # the name as a PDDL-safe identifier, e.g. "move_forward"
    meaning: str
    is_null: bool
    n_observations: int
    channels: list[ChannelStats] = field(default_factory=list)
    primitive: MotorPrimitive | None = None


def identifier(name: str) -> str:
    """A PDDL/Python-safe identifier for a symbol name."""
    ident = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return ident if ident and ident[0].isalpha() else f"a_{ident}"


def _describe(stat: ChannelStats) -> str:
    sign = "positive" if stat.mean > 0 else "negative"
    return f"{sign} {stat.description}, about {abs(stat.mean):.2f} {stat.unit} (sd {stat.std:.2f})"


def _primitive(moving: list[ChannelStats], cell_size_m: float, turn_angle_deg: float,
               still_duration_s: float) -> MotorPrimitive:
    twist = {s.channel: round(s.mean, 4) for s in moving}
    linear = [s for s in moving if CHANNELS[s.channel].kind == "linear"]
    angular = [s for s in moving if CHANNELS[s.channel].kind == "angular"]
    if not moving:
        return MotorPrimitive(twist, still_duration_s, "null", f"stand still for {still_duration_s:g} s")
    if angular:
        rate = max(abs(s.mean) for s in angular)
        duration = math.radians(turn_angle_deg) / rate
        kind = "combined" if linear else "rotation"
        return MotorPrimitive(twist, round(duration, 3), kind, f"a {turn_angle_deg:g} degree turn")
    speed = math.hypot(*[s.mean for s in linear])
    return MotorPrimitive(twist, round(cell_size_m / speed, 3), "translation", f"one cell ({cell_size_m:g} m)")


def ground_symbols(table: pd.DataFrame, labels: np.ndarray, names: dict[int, str], min_magnitude: float,
                   cell_size_m: float = 1.0, turn_angle_deg: float = 90.0, still_duration_s: float = 1.0,
                   channels: Sequence[str] = VELOCITY_CHANNELS) -> list[GroundedSymbol]:
    """One grounded symbol per cluster: a channel moves when its cluster mean exceeds ``min_magnitude``
    and ``DRIFT_SHARE`` of the largest mean of its kind."""
    symbols = []
    for cluster, name in sorted(names.items()):
        rows = table[labels == cluster]
        means = {c: float(rows[c].mean()) for c in channels}
        largest = {kind: max((abs(m) for c, m in means.items() if CHANNELS[c].kind == kind), default=0.0)
                   for kind in ("linear", "angular")}
        stats = [ChannelStats(c, CHANNELS[c].description, CHANNELS[c].unit, means[c], float(rows[c].std(ddof=0)),
                              bool(abs(means[c]) > max(min_magnitude, DRIFT_SHARE * largest[CHANNELS[c].kind])))
                 for c in channels]
        moving = [s for s in stats if s.moving]
        meaning = "; ".join(_describe(s) for s in moving) if moving else "no motion: every velocity near zero"
        symbols.append(GroundedSymbol(
            cluster=int(cluster), name=name, identifier=identifier(name), meaning=meaning,
            is_null=not moving, n_observations=int(len(rows)), channels=stats,
            primitive=_primitive(moving, cell_size_m, turn_angle_deg, still_duration_s)))
    return symbols


def save_symbols(symbols: list[GroundedSymbol], path: Path) -> Path:
    """``symbols.json``: the contract later stages (domain generation, execution) read."""
    Path(path).write_text(json.dumps({"symbols": [asdict(s) for s in symbols]}, indent=2))
    return Path(path)


def load_symbols(path: Path) -> list[GroundedSymbol]:
    data = json.loads(Path(path).read_text())["symbols"]
    return [GroundedSymbol(**{**s, "channels": [ChannelStats(**c) for c in s["channels"]],
                              "primitive": MotorPrimitive(**s["primitive"]) if s["primitive"] else None})
            for s in data]


def symbols_table(symbols: list[GroundedSymbol]) -> pd.DataFrame:
    """The paper's Fig. 5B: cluster, symbol, meaning, and the motor primitive."""
    return pd.DataFrame([{
        "cluster": s.cluster, "symbol": s.name, "meaning": s.meaning, "observations": s.n_observations,
        "primitive": ", ".join(f"{k}={v:+.3f}" for k, v in s.primitive.twist.items()) or "zero command",
        "step_duration_s": s.primitive.duration_s, "step": s.primitive.step} for s in symbols])
