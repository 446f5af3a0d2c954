"""Density clustering of transformed observations into action types (HDBSCAN).

HDBSCAN fits GRAIL's needs: the number of action types is not known in advance, and
observations taken while the robot accelerates between actions are outliers, not a cluster.
A log longer than ``max_fit_rows`` is clustered on a seeded sample of its rows and the rest are
assigned to those clusters by HDBSCAN's ``approximate_predict``: an hour at 50 Hz then costs
about what a log of ``max_fit_rows`` does, where a fit on every row would not fit in memory.
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass
from collections.abc import Sequence
from typing import Any, Optional

import hdbscan
import numpy as np
import pandas as pd

from grail.errors import InputError

log = logging.getLogger(__name__)

NOISE = -1
# A channel whose values spread less than this (SI units, plus the same fraction of its size) is
# constant: what is left is rounding in the log or in velocities computed from its poses.
CONSTANT_TOLERANCE = 1e-6
MAX_VALUE = 1e6  # the largest velocity (SI units) or feature clustered: beyond any vehicle, far below overflow


@dataclass(frozen=True)
class Clustering:
    """Labels per observation (``NOISE`` = -1 for outliers) and the figures a run records."""

    labels: np.ndarray
    probabilities: np.ndarray
    relative_validity: float  # HDBSCAN's DBCV approximation: higher is better, needs no labels
    fitted: Optional[np.ndarray] = None  # the rows HDBSCAN was fitted on (None: all); the rest were assigned

    @property
    def n_clusters(self) -> int:
        return int(len(set(self.labels.tolist()) - {NOISE}))

    @property
    def noise_fraction(self) -> float:
        return float(np.mean(self.labels == NOISE)) if len(self.labels) else 0.0

    def cluster_ids(self) -> list[int]:
        return sorted(set(self.labels.tolist()) - {NOISE})


MIN_CLUSTER_FLOOR = 30  # a size from min_cluster_fraction is never below this (the paper's 30 samples)
PREDICT_CHUNK = 10_000  # rows assigned per approximate_predict call: bounds its neighbour arrays (2 x min_samples each)


class HDBSCANClusterer:
    """HDBSCAN with every parameter from config; labels renumbered by first appearance in time.

    Every value comes from ``conf/clustering/hdbscan.yaml``. ``min_cluster_size`` None takes ``min_cluster_fraction`` of the samples (at least
    ``MIN_CLUSTER_FLOOR``): a motion must hold for a share of the log, whether it has 1,500 rows or
    40,000. HDBSCAN's parallel core distances run on threads, so a run leaves no worker process
    behind (loky's would wait out their idle timeout at the interpreter's exit).
    ``max_fit_rows`` (None: no limit) caps the rows fitted; sizes then count rows of that sample.
    """

    def __init__(self, *, min_cluster_size: Optional[int], min_samples: Optional[int],
                 cluster_selection_epsilon: float, cluster_selection_method: str, metric: str,
                 allow_single_cluster: bool, min_cluster_fraction: float, max_fit_rows: Optional[int], seed: int,
                 progress: bool):
        self.min_cluster_fraction = float(min_cluster_fraction)
        self.max_fit_rows = None if max_fit_rows is None else int(max_fit_rows)
        self.seed, self.progress = int(seed), bool(progress)
        self.params = dict(min_cluster_size=None if min_cluster_size is None else int(min_cluster_size),
                           min_samples=None if min_samples is None else int(min_samples),
                           cluster_selection_epsilon=float(cluster_selection_epsilon),
                           cluster_selection_method=cluster_selection_method, metric=metric,
                           allow_single_cluster=bool(allow_single_cluster))

    def size_for(self, n: int) -> int:
        """The min_cluster_size used on a log of ``n`` samples (of which at most ``max_fit_rows`` are fitted)."""
        if self.params["min_cluster_size"] is not None:
            return int(self.params["min_cluster_size"])
        fitted = n if self.max_fit_rows is None else min(n, self.max_fit_rows)
        return max(MIN_CLUSTER_FLOOR, int(round(self.min_cluster_fraction * fitted)))

    def fit_rows(self, n: int) -> Optional[np.ndarray]:
        """The rows to fit, in time order: None (all) up to ``max_fit_rows``, else a seeded sample of that many."""
        if self.max_fit_rows is None or n <= self.max_fit_rows:
            return None
        return np.sort(np.random.default_rng(self.seed).choice(n, size=self.max_fit_rows, replace=False))

    def __call__(self, features: np.ndarray) -> Clustering:
        import joblib

        fitted = self.fit_rows(len(features))
        sample = features if fitted is None else features[fitted]
        params = {**self.params, "min_cluster_size": self.size_for(len(features))}
        model = hdbscan.HDBSCAN(gen_min_span_tree=True, prediction_data=fitted is not None, **params)
        with warnings.catch_warnings(), joblib.parallel_backend("threading"):
            warnings.simplefilter("ignore")  # hdbscan warns about sklearn deprecations and ties
            raw = model.fit_predict(sample)
            try:
                validity = float(model.relative_validity_)
            except (ValueError, ZeroDivisionError, IndexError):
                validity = float("nan")
            probabilities = np.asarray(model.probabilities_, dtype=float)
            if fitted is not None:
                raw, probabilities = self._assign(model, features, fitted, raw, probabilities)
        return Clustering(labels=renumber(raw), probabilities=probabilities, relative_validity=validity, fitted=fitted)

    def _assign(self, model: Any, features: np.ndarray, fitted: np.ndarray, fit_labels: np.ndarray,
                fit_probabilities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Labels of every row: the fit's for the sampled rows, approximate_predict's for the others."""
        from tqdm import tqdm

        labels, probabilities = np.empty(len(features), dtype=int), np.empty(len(features), dtype=float)
        labels[fitted], probabilities[fitted] = fit_labels, fit_probabilities
        rest = np.setdiff1d(np.arange(len(features)), fitted, assume_unique=True)
        log.info("HDBSCAN: fitted on %d of %d rows (clustering.max_fit_rows), assigning the other %d",
                 len(fitted), len(features), len(rest))
        with tqdm(total=len(rest), desc="HDBSCAN assign", unit="row", disable=not self.progress, leave=False) as bar:
            for start in range(0, len(rest), PREDICT_CHUNK):
                rows = rest[start:start + PREDICT_CHUNK]
                labels[rows], probabilities[rows] = hdbscan.approximate_predict(model, features[rows])
                bar.update(len(rows))
        return labels, probabilities


def renumber(labels: np.ndarray) -> np.ndarray:
    """Number clusters 0, 1, 2, … in order of first appearance, so runs read alike."""
    order: dict[int, int] = {}
    for label in labels.tolist():
        if label != NOISE and label not in order:
            order[label] = len(order)
    return np.array([order.get(label, NOISE) for label in labels.tolist()], dtype=int)


def _min_size(clusterer: Any, n: int) -> int:
    """The min_cluster_size a clusterer uses on ``n`` samples (2, HDBSCAN's least, for one without)."""
    size_for = getattr(clusterer, "size_for", None)
    return int(size_for(n)) if size_for is not None else 2


def check_clusterable(data: pd.DataFrame, channels: Sequence[str], clusterer: Any) -> None:
    """Raise InputError, in words, when a log cannot give action types to name.

    Called before clustering, so no LLM request is spent on it: a log with fewer samples than
    ``min_cluster_size``, or one whose clustered channels never change (one motion, or none:
    HDBSCAN would split identical points into arbitrary clusters, each then named alike).
    """
    params = getattr(clusterer, "params", {})
    n = len(data)
    size = _min_size(clusterer, n)
    if n < size:
        two = "" if params.get("allow_single_cluster") else f", and {2 * size} for two"
        raise InputError(f"the log has {n} samples, too few for clustering.min_cluster_size={size} (HDBSCAN needs "
                         f"{size} samples for one action type{two}): no action type can be found or named; "
                         "give a longer log or lower clustering.min_cluster_size")
    values = data[list(channels)].to_numpy(dtype=float)
    check_values(values, channels, "the log", data["t"].to_numpy(dtype=float) if "t" in data else None)
    spread = np.nanmax(values, axis=0) - np.nanmin(values, axis=0)
    middle = np.nanmean(values, axis=0)
    if n and np.all(spread <= CONSTANT_TOLERANCE * (1 + np.abs(middle))):
        shown = ", ".join(f"{c}={v:.3g}" for c, v in zip(channels, middle))
        still = np.all(np.abs(middle) <= CONSTANT_TOLERANCE)
        raise InputError(f"every clustered channel is constant over the {n} samples ({shown}): the log holds "
                         f"{'no motion (the robot stands still)' if still else 'a single motion'}, one cluster, so "
                         "there are no actions to tell apart and name; give a log in which the robot moves in more "
                         "than one way")


def check_values(values: np.ndarray, channels: Sequence[str], where: str, times: np.ndarray | None = None) -> None:
    """Raise InputError, in one line, for the first value HDBSCAN cannot cluster: not finite, or beyond ±MAX_VALUE.

    Checked on the log's velocities and again on the transform's features, before HDBSCAN: an
    overflowing distance (1e308 squared) sends its KD-tree into a search that does not end.
    """
    bad = ~np.isfinite(values) | (np.abs(np.nan_to_num(values, nan=0.0)) > MAX_VALUE)
    if bad.any():
        row, column = (int(i) for i in np.argwhere(bad)[0])
        at = f" (t={times[row]:.3f} s)" if times is not None else ""
        raise InputError(f"{channels[column]} is {float(values[row, column]):g} in row {row + 1}{at} of {where}: "
                         f"a value to cluster must be a finite number within ±{MAX_VALUE:g} (no robot moves faster; "
                         "HDBSCAN's distances must not overflow); check the log's values and simulator.units")


def check_clusters(clustering: Clustering, clusterer: Any) -> None:
    """Raise InputError when clustering found no cluster (every sample is noise): nothing to name."""
    if clustering.n_clusters == 0:
        size = _min_size(clusterer, len(clustering.labels))
        raise InputError(f"HDBSCAN found no cluster: all {len(clustering.labels)} samples are noise with "
                         f"clustering.min_cluster_size={size}, so there is no action type to name; give a longer "
                         "log, one that holds each motion for longer, or lower clustering.min_cluster_size")
