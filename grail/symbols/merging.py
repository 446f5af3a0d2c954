"""One symbol per motion: clusters that mean the same motion under the same name become one action type.

Density clustering splits one motion wherever its density has a dip: a robot cruising at 0.9
and at 1.1 m/s, a car at 5 and at 12 m/s. The LLM then names each part alike, and a domain with
three ``veer_left`` actions can tell them apart by nothing. After naming, clusters whose name
(as an identifier) and grounded meaning (which channels move, and which way) coincide are merged
into one; clusters that share a name but not a meaning keep their own symbol under a numbered
name ("veer left 2"), so no two symbols share a name anywhere downstream.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

from grail.symbols.cluster import NOISE, Clustering, renumber
from grail.symbols.grounding import GroundedSymbol, identifier

log = logging.getLogger(__name__)


def signature(symbol: GroundedSymbol) -> tuple[tuple[str, int], ...]:
    """The grounded meaning as a key: each moving channel with the sign of its mean."""
    return tuple((s.channel, 1 if s.mean > 0 else -1) for s in symbol.channels if s.moving)


@dataclass(frozen=True)
class Merge:
    """Cluster labels and names after merging, and which old clusters became which action type."""

    clustering: Clustering
    names: dict[int, str]
    members: dict[int, list[int]]  # new cluster -> the clusters it was made of
    mapping: dict[int, int]  # old cluster -> new cluster

    @property
    def merged(self) -> int:
        """How many clusters were folded into another."""
        return sum(len(m) - 1 for m in self.members.values())


def merge_same_motions(clustering: Clustering, names: dict[int, str], symbols: list[GroundedSymbol]) -> Merge:
    """Merge clusters with the same identifier and meaning; number the names that still repeat.

    The merged cluster keeps the name of its largest member; labels are renumbered by first
    appearance in time, as the clustering's are.
    """
    sizes = {s.cluster: s.n_observations for s in symbols}
    keys = {s.cluster: (identifier(s.name), signature(s)) for s in symbols}
    groups: dict[tuple, list[int]] = {}
    for cluster in sorted(keys, key=lambda c: (-sizes[c], c)):
        groups.setdefault(keys[cluster], []).append(cluster)
    head = {cluster: members[0] for members in groups.values() for cluster in members}
    labels = np.array([head.get(int(label), NOISE) if label != NOISE else NOISE for label in clustering.labels])
    renumbered = renumber(labels)
    new_of = {old: int(renumbered[np.flatnonzero(labels == head[old])[0]]) for old in head}
    members = {}
    for old, new in sorted(new_of.items()):
        members.setdefault(new, []).append(old)
    new_names = _distinct({new_of[group[0]]: names[group[0]] for group in groups.values()})
    for new, olds in sorted(members.items()):
        if len(olds) > 1:
            log.info("symbols: clusters %s are one motion, %r (%s): merged", ", ".join(map(str, olds)),
                     new_names[new], ", ".join(f"{'+' if sign > 0 else '-'}{channel}" for channel, sign in
                                               keys[olds[0]][1]) or "no motion")
    merged = Clustering(labels=renumbered, probabilities=clustering.probabilities,
                        relative_validity=clustering.relative_validity, fitted=clustering.fitted)
    return Merge(merged, new_names, members, new_of)


def _distinct(names: dict[int, str]) -> dict[int, str]:
    """Names made distinct as identifiers: a repeat (in cluster order) gets " 2", " 3", ..."""
    seen: dict[str, int] = {}
    taken = {identifier(n) for n in names.values()}
    out = {}
    for cluster, name in sorted(names.items()):
        key = identifier(name)
        seen[key] = seen.get(key, 0) + 1
        if seen[key] == 1:
            out[cluster] = name
            continue
        number = seen[key]
        while identifier(f"{name} {number}") in taken:
            number += 1
        out[cluster] = f"{name} {number}"
        taken.add(identifier(out[cluster]))
        log.warning("symbols: %r names clusters of different motions; cluster %d is %r", name, cluster, out[cluster])
    return out


def relabel(candidates: pd.DataFrame, mapping: dict[int, int]) -> pd.DataFrame:
    """The candidate table with its cluster column in the merged numbering (noise stays noise)."""
    return candidates.assign(cluster=[mapping.get(int(c), NOISE) for c in candidates["cluster"]])
