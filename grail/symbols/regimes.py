"""Motion regimes read off the forward speed u and the yaw rate wz: a label-free yardstick for real logs.

A recorded log rarely has the commanded actions; what a roboticist would call its motions can
still be read off two channels, with thresholds fixed here in physical units (not fitted to
any log, and not the ones the clustering or the offline responder use):

* ``still``: |u| < ``STILL_SPEED`` (0.05 m/s) and |wz| < ``TURN_RATE`` (0.1 rad/s);
* ``forward`` / ``backward``: moving, |wz| < ``TURN_RATE`` (heading changes by under ~6 deg/s);
* ``spin_left`` / ``spin_right``: |wz| >= ``TURN_RATE`` and a turning radius |u| / |wz| under
  ``SPIN_RADIUS`` (0.25 m: about a point inside the robot's footprint);
* ``arc_left`` / ``arc_right``: turning with a larger radius (driving forward or back while turning).

The regime-ARI of a clustering is its adjusted Rand index against these labels (noise, -1, counts
as one more cluster, as in the run's ARI): it says whether the symbols follow the motions, not
whether they are named well.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

STILL_SPEED = 0.05  # m/s
TURN_RATE = 0.05  # rad/s
SPIN_RADIUS = 0.25  # m


def regimes(table: pd.DataFrame) -> np.ndarray:
    """One regime name per row of a table with columns ``u`` and ``wz`` (SI units)."""
    u = table["u"].to_numpy(dtype=float)
    wz = table["wz"].to_numpy(dtype=float)
    turning = np.abs(wz) >= TURN_RATE
    moving = np.abs(u) >= STILL_SPEED
    side = np.where(wz > 0, "left", "right")
    spin = turning & (np.abs(u) < np.maximum(STILL_SPEED, SPIN_RADIUS * np.abs(wz)))
    out = np.where(u > 0, "forward", "backward").astype(object)
    out[~moving & ~turning] = "still"
    out[turning & ~spin] = np.char.add("arc_", side[turning & ~spin].astype(str))
    out[spin] = np.char.add("spin_", side[spin].astype(str))
    return out


def regime_ari(table: pd.DataFrame, labels: np.ndarray) -> float:
    """The adjusted Rand index of ``labels`` (one per row) against :func:`regimes` of ``table``."""
    return float(adjusted_rand_score(regimes(table), labels))


def regime_counts(table: pd.DataFrame) -> dict[str, int]:
    """How many rows each regime has, most common first (a log's motion summary)."""
    names, counts = np.unique(regimes(table), return_counts=True)
    order = np.argsort(-counts, kind="stable")
    return {str(names[i]): int(counts[i]) for i in order}
