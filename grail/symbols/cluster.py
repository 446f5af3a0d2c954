"""Density clustering of transformed observations into action types (HDBSCAN).

HDBSCAN fits GRAIL's needs: the number of action types is not known in advance, and
observations taken while the robot accelerates between actions are outliers, not a cluster.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from collections.abc import Sequence
from typing import Any, Optional

import hdbscan
import numpy as np
import pandas as pd

from grail.errors import InputError

NOISE = -1
# A channel whose values spread less than this (SI units, plus the same fraction of its size) is
# constant: what is left is rounding in the log or in velocities computed from its poses.
CONSTANT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Clustering:
    """Labels per observation (``NOISE`` = -1 for outliers) and the figures a run records."""

    labels: np.ndarray
    probabilities: np.ndarray
    relative_validity: float  # HDBSCAN's DBCV approximation: higher is better, needs no labels

    @property
    def n_clusters(self) -> int:
        return int(len(set(self.labels.tolist()) - {NOISE}))

    @property
    def noise_fraction(self) -> float:
        return float(np.mean(self.labels == NOISE)) if len(self.labels) else 0.0

    def cluster_ids(self) -> list[int]:
        return sorted(set(self.labels.tolist()) - {NOISE})


class HDBSCANClusterer:
    """HDBSCAN with every parameter from config; labels renumbered by first appearance in time."""

    def __init__(self, min_cluster_size: int = 30, min_samples: Optional[int] = None,
                 cluster_selection_epsilon: float = 0.0, cluster_selection_method: str = "eom",
                 metric: str = "euclidean", allow_single_cluster: bool = False):
        self.params = dict(min_cluster_size=int(min_cluster_size),
                           min_samples=None if min_samples is None else int(min_samples),
                           cluster_selection_epsilon=float(cluster_selection_epsilon),
                           cluster_selection_method=cluster_selection_method, metric=metric,
                           allow_single_cluster=bool(allow_single_cluster))

    def __call__(self, features: np.ndarray) -> Clustering:
        model = hdbscan.HDBSCAN(gen_min_span_tree=True, **self.params)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # hdbscan warns about sklearn deprecations and ties
            raw = model.fit_predict(features)
            try:
                validity = float(model.relative_validity_)
            except (ValueError, ZeroDivisionError, IndexError):
                validity = float("nan")
        return Clustering(labels=_renumber(raw), probabilities=np.asarray(model.probabilities_, dtype=float),
                          relative_validity=validity)


def _renumber(labels: np.ndarray) -> np.ndarray:
    """Number clusters 0, 1, 2, … in order of first appearance, so runs read alike."""
    order: dict[int, int] = {}
    for label in labels.tolist():
        if label != NOISE and label not in order:
            order[label] = len(order)
    return np.array([order.get(label, NOISE) for label in labels.tolist()], dtype=int)


def check_clusterable(data: pd.DataFrame, channels: Sequence[str], clusterer: Any) -> None:
    """Raise InputError, in words, when a log cannot give action types to name.

    Called before clustering, so no LLM request is spent on it: a log with fewer samples than
    ``min_cluster_size``, or one whose clustered channels never change (one motion, or none:
    HDBSCAN would split identical points into arbitrary clusters, each then named alike).
    """
    params = getattr(clusterer, "params", {})
    size = int(params.get("min_cluster_size", 2))
    n = len(data)
    if n < size:
        two = "" if params.get("allow_single_cluster") else f", and {2 * size} for two"
        raise InputError(f"the log has {n} samples, too few for clustering.min_cluster_size={size} (HDBSCAN needs "
                         f"{size} samples for one action type{two}): no action type can be found or named; "
                         "give a longer log or lower clustering.min_cluster_size")
    values = data[list(channels)].to_numpy(dtype=float)
    spread = np.nanmax(values, axis=0) - np.nanmin(values, axis=0)
    middle = np.nanmean(values, axis=0)
    if n and np.all(spread <= CONSTANT_TOLERANCE * (1 + np.abs(middle))):
        shown = ", ".join(f"{c}={v:.3g}" for c, v in zip(channels, middle))
        still = np.all(np.abs(middle) <= CONSTANT_TOLERANCE)
        raise InputError(f"every clustered channel is constant over the {n} samples ({shown}): the log holds "
                         f"{'no motion (the robot stands still)' if still else 'a single motion'}, one cluster, so "
                         "there are no actions to tell apart and name; give a log in which the robot moves in more "
                         "than one way")


def check_clusters(clustering: Clustering, clusterer: Any) -> None:
    """Raise InputError when clustering found no cluster (every sample is noise): nothing to name."""
    if clustering.n_clusters == 0:
        size = getattr(clusterer, "params", {}).get("min_cluster_size", "?")
        raise InputError(f"HDBSCAN found no cluster: all {len(clustering.labels)} samples are noise with "
                         f"clustering.min_cluster_size={size}, so there is no action type to name; give a longer "
                         "log, one that holds each motion for longer, or lower clustering.min_cluster_size")
