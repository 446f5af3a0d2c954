"""Density clustering of transformed observations into action types (HDBSCAN).

HDBSCAN fits GRAIL's needs: the number of action types is not known in advance, and
observations taken while the robot accelerates between actions are outliers, not a cluster.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Optional

import hdbscan
import numpy as np

NOISE = -1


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
