"""The unsupervised choice of the clustering: one cluster per motion, judged without labels.

HDBSCAN's own score (DBCV) rewards many small dense clusters: on a real log it splits one cruise
by speed into dozens, and a search by it chose worse symbols than the defaults. The criterion
here judges what the clusters would become as symbols. Every candidate (a transform gain ``k``, a
``min_cluster_fraction`` and a ``cluster_selection_epsilon``) is clustered on one sample of the
log and ranked, first key first:

1. **at most ``max_symbols`` clusters**: more are no repertoire of actions a domain can use (a
   candidate with more is never chosen; the defaults stay if no candidate has fewer);
2. **more distinct motions**: clusters grounded to a different sign pattern of moving channels
   (:func:`grail.symbols.merging.signature`, as the merge after naming reads it); a clustering that
   tells the turns from the straight runs beats one that lumps them together;
3. **score = stability - noise - repeated**, each a share between 0 and 1:

   * *stability*: the mean ARI between the sample's clustering and the clusterings of
     ``resamples`` random subsets of ``resample_fraction`` of it, on the rows they share (the
     same subsets for every candidate): a split that comes and goes with the sample is no motion;
   * *noise*: the rows left as noise, observations no symbol explains;
   * *repeated*: the rows in clusters whose motion repeats that of a larger cluster: one motion
     split at a dip in density, which would be named alike and merged again.

The run's own settings are always a candidate and start ``margin`` ahead on the score, so they
stay unless a candidate is better by more than resampling noise. Stability is computed only for
candidates whose score could still win (it is at most 1), which gives the same choice as computing
it for all. Nothing here reads a label, a regime or a commanded action.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

from grail.symbols.cluster import NOISE
from grail.symbols.grounding import ground_symbols
from grail.symbols.merging import signature


@dataclass(frozen=True)
class Candidate:
    """One setting tried: None for ``k`` keeps the transform's own (one without a gain has none)."""

    k: float | None
    min_cluster_fraction: float
    cluster_selection_epsilon: float
    min_cluster_size: int | None = None  # the run's own, on the defaults' candidate; the grid's use the fraction
    default: bool = False

    def overrides(self) -> str:
        """The setting as the command-line overrides that give it."""
        size = [] if self.min_cluster_size is None else [f"clustering.min_cluster_size={self.min_cluster_size}"]
        return " ".join(([] if self.k is None else [f"transform.k={self.k:g}"]) + size + [
            f"clustering.min_cluster_fraction={self.min_cluster_fraction:g}",
            f"clustering.cluster_selection_epsilon={self.cluster_selection_epsilon:g}"])


@dataclass(frozen=True)
class Judged:
    """What a candidate's clustering of the sample gives, and its rank key."""

    candidate: Candidate
    clusters: int
    motions: int
    noise: float
    repeated: float
    stability: float = math.nan  # nan: not computed (the candidate could not win)
    eligible: bool = True  # at most max_symbols clusters

    @property
    def bound(self) -> float:
        """The highest score this candidate can reach (stability 1)."""
        return 1.0 - self.noise - self.repeated

    @property
    def score(self) -> float:
        return self.stability - self.noise - self.repeated

    def key(self, margin: float, score: float | None = None) -> tuple[bool, int, float]:
        head_start = margin if self.candidate.default else 0.0
        return self.eligible, self.motions, (self.score if score is None else score) + head_start


@dataclass(frozen=True)
class Choice:
    chosen: Judged
    default: Judged
    judged: list[Judged]
    sample_rows: int
    rows: int
    seconds: float

    def table(self) -> pd.DataFrame:
        """One row per candidate, the chosen one marked (``search.csv`` of a run)."""
        return pd.DataFrame([{
            "k": j.candidate.k, "min_cluster_size": j.candidate.min_cluster_size,
            "min_cluster_fraction": j.candidate.min_cluster_fraction,
            "cluster_selection_epsilon": j.candidate.cluster_selection_epsilon, "clusters": j.clusters,
            "eligible": j.eligible, "motions": j.motions, "noise": j.noise, "repeated": j.repeated,
            "stability": j.stability, "score": j.score, "default": j.candidate.default,
            "chosen": j is self.chosen} for j in self.judged])


def grid(default: Candidate, k: Sequence[float], fractions: Sequence[float],
         epsilons: Sequence[float]) -> list[Candidate]:
    """The defaults' candidate first, then every combination of the values (k only if the transform has one)."""
    ks: Sequence[float | None] = [None] if default.k is None else k
    out = [replace(default, default=True)]
    for gain, fraction, epsilon in itertools.product(ks, fractions, epsilons):
        candidate = Candidate(None if gain is None else float(gain), float(fraction), float(epsilon))
        if candidate not in out and candidate != replace(default, default=False):
            out.append(candidate)
    return out


def choose(data: pd.DataFrame, candidates: Sequence[Candidate], features_for: Callable[[float | None], np.ndarray],
           clusterer_for: Callable[[Candidate], Callable[[np.ndarray], Any]], *, min_magnitude: float,
           max_symbols: int, sample_rows: int, resamples: int, resample_fraction: float, margin: float,
           seed: int) -> Choice:
    """Judge ``candidates`` (the first the defaults') on one sample of ``data`` and return the best.

    ``features_for(k)`` is the transform of all of ``data`` with gain ``k``; ``clusterer_for`` the
    clusterer of a candidate (returning a :class:`grail.symbols.cluster.Clustering`).
    """
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    n = len(data)
    sample = np.sort(rng.choice(n, sample_rows, replace=False)) if n > sample_rows else np.arange(n)
    subset = max(2, round(resample_fraction * len(sample)))
    subsets = [np.sort(rng.choice(len(sample), subset, replace=False)) for _ in range(resamples)]
    rows = data.iloc[sample]
    features: dict[float | None, np.ndarray] = {}
    labels: dict[Candidate, np.ndarray] = {}

    def judge(candidate: Candidate) -> Judged:
        if candidate.k not in features:
            features[candidate.k] = features_for(candidate.k)[sample]
        found = np.asarray(clusterer_for(candidate)(features[candidate.k]).labels)
        labels[candidate] = found
        motions, repeated = _motions(rows, found, min_magnitude)
        clusters = len(set(found.tolist()) - {NOISE})
        return Judged(candidate, clusters, motions, float(np.mean(found == NOISE)), repeated,
                      eligible=clusters <= max_symbols)

    def with_stability(j: Judged) -> Judged:
        x, found, cluster = features[j.candidate.k], labels[j.candidate], clusterer_for(j.candidate)
        values = [adjusted_rand_score(found[s], np.asarray(cluster(x[s]).labels)) for s in subsets]
        return replace(j, stability=float(np.mean(values)) if values else 1.0)

    judged = [judge(c) for c in candidates]
    best = default = with_stability(judged[0])
    final = {0: default}
    order = sorted((i for i in range(1, len(judged)) if judged[i].eligible),
                   key=lambda i: judged[i].key(margin, judged[i].bound), reverse=True)
    for i in order:
        if judged[i].key(margin, judged[i].bound) <= best.key(margin):
            break  # neither it nor any after it can win
        final[i] = with_stability(judged[i])
        if final[i].key(margin) > best.key(margin):
            best = final[i]
    judged = [final.get(i, j) for i, j in enumerate(judged)]
    return Choice(best, default, judged, len(sample), n, time.perf_counter() - start)


def _motions(rows: pd.DataFrame, labels: np.ndarray, min_magnitude: float) -> tuple[int, float]:
    """Distinct grounded motions among the clusters, and the share of rows in clusters repeating a larger one's."""
    clusters = sorted(set(labels.tolist()) - {NOISE})
    symbols = ground_symbols(rows, labels, {c: str(c) for c in clusters}, min_magnitude)
    seen: set = set()
    repeated = 0
    for symbol in sorted(symbols, key=lambda s: (-s.n_observations, s.cluster)):
        motion = signature(symbol)
        if motion in seen:
            repeated += symbol.n_observations
        seen.add(motion)
    return len(seen), repeated / max(1, len(labels))
