"""Feature transforms applied to the velocity channels before clustering.

HDBSCAN clusters on density, but raw odometry is roughly uniform in density whatever its
magnitude. The scaled arctangent f(x) = 2·atan(k·x) pulls large magnitudes together (any fast
forward motion lands near ±π) and spreads small ones apart; a deadband first zeroes magnitudes
too small to be motion, so a robot standing still becomes one dense point.

The settings have no defaults here: they come from ``conf/transform/`` (the schema's defaults).
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np
import pandas as pd

from grail.errors import InputError


class Transform(Protocol):
    channels: list[str]

    def __call__(self, table: pd.DataFrame) -> np.ndarray: ...


def _columns(table: pd.DataFrame, channels: Sequence[str]) -> np.ndarray:
    missing = [c for c in channels if c not in table.columns]
    if missing:
        raise InputError(f"transform.channels: column(s) {', '.join(missing)} not in the trajectory")
    return table[list(channels)].to_numpy(dtype=float)


class ArctanTransform:
    """f(x) = 2·atan(k·x) after a deadband |x| < deadband → 0 (the paper's transform, k = 10)."""

    def __init__(self, k: float, deadband: float, channels: Sequence[str]) -> None:
        self.k = float(k)
        self.deadband = float(deadband)
        self.channels = list(channels)

    def __call__(self, table: pd.DataFrame) -> np.ndarray:
        x = _columns(table, self.channels)
        x = np.where(np.abs(x) < self.deadband, 0.0, x)
        return 2.0 * np.arctan(self.k * x)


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
