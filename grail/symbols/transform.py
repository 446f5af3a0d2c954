"""Feature transforms applied to the velocity channels before clustering.

HDBSCAN clusters on density, but raw odometry is roughly uniform in density whatever its
magnitude. The scaled arctangent f(x) = 2·atan(k·x/s) pulls large magnitudes together (any fast
forward motion lands near ±π) and spreads small ones apart; a deadband first zeroes magnitudes
too small to be motion, so a robot standing still becomes one dense point.

The scale s follows the data (``scale=percentile``): a percentile of the moving magnitudes, so a
car at 10 m/s and an indoor base at 0.15 m/s both land on the arctangent's bend rather than one
saturating and the other not. Channels of one kind (linear, angular) share the largest of their
scales: a velocity that is small beside the others of its kind (a car's lateral drift, a road's
climb) stays small instead of being blown up to the size of the main motion. ``scale=none`` is
the paper's transform, 2·atan(k·x) on SI values.

The settings have no defaults here: they come from ``conf/transform/``.
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np
import pandas as pd

from grail.errors import ConfigError, InputError
from grail.trajectory import CHANNELS


class Transform(Protocol):
    channels: list[str]

    def __call__(self, table: pd.DataFrame) -> np.ndarray: ...


def _columns(table: pd.DataFrame, channels: Sequence[str]) -> np.ndarray:
    missing = [c for c in channels if c not in table.columns]
    if missing:
        raise InputError(f"transform.channels: column(s) {', '.join(missing)} not in the trajectory")
    return table[list(channels)].to_numpy(dtype=float)


SCALES = ("percentile", "none")


class ArctanTransform:
    """f(x) = 2·atan(k·x/s) after a deadband |x| < deadband → 0; s per channel kind from the data.

    ``scale="none"`` keeps s = 1 (the paper's transform, k = 10 on SI values). After a call,
    :attr:`scales` holds the s used for each channel.
    """

    def __init__(self, k: float, deadband: float, channels: Sequence[str], scale: str, scale_percentile: float) -> None:
        if scale not in SCALES:
            raise ConfigError(f"transform.scale={scale!r}: choose one of {', '.join(SCALES)}")
        self.k = float(k)
        self.deadband = float(deadband)
        self.channels = list(channels)
        self.scale = scale
        self.scale_percentile = float(scale_percentile)
        self.scales: dict[str, float] = {c: 1.0 for c in self.channels}

    def __call__(self, table: pd.DataFrame) -> np.ndarray:
        x = _columns(table, self.channels)
        x = np.where(np.abs(x) < self.deadband, 0.0, x)
        if self.scale == "percentile":
            self.scales = data_scales(x, self.channels, self.scale_percentile, floor=max(self.deadband, 1e-9))
        return 2.0 * np.arctan(self.k * x / np.array([self.scales[c] for c in self.channels]))


def data_scales(x: np.ndarray, channels: Sequence[str], percentile: float, floor: float) -> dict[str, float]:
    """Per channel: the ``percentile`` of its nonzero magnitudes, then the largest of its kind; >= ``floor``.

    Only moving samples count (zeros are the deadband's "no motion"), so how long a robot stands
    still does not change the scale of its motions. A channel that never moves gets its kind's
    scale (its zeros stay zeros); a kind that never moves gets 1.
    """
    own = {}
    for i, channel in enumerate(channels):
        moving = np.abs(x[:, i][x[:, i] != 0])
        own[channel] = float(np.percentile(moving, percentile)) if len(moving) else 0.0
    largest = {kind: max((v for c, v in own.items() if CHANNELS[c].kind == kind), default=0.0)
               for kind in ("linear", "angular")}
    return {c: max(largest[CHANNELS[c].kind], floor) if largest[CHANNELS[c].kind] > 0 else 1.0 for c in channels}


class IdentityTransform:
    """The raw values: the baseline on which the paper shows HDBSCAN failing (Fig. 3B)."""

    def __init__(self, channels: Sequence[str]) -> None:
        self.channels = list(channels)

    def __call__(self, table: pd.DataFrame) -> np.ndarray:
        return _columns(table, self.channels)


class StandardTransform:
    """Per-channel z-score, the usual preprocessing, for comparison; constant channels map to 0."""

    def __init__(self, channels: Sequence[str]) -> None:
        self.channels = list(channels)

    def __call__(self, table: pd.DataFrame) -> np.ndarray:
        x = _columns(table, self.channels)
        std = x.std(axis=0)
        return (x - x.mean(axis=0)) / np.where(std > 0, std, 1.0)
