"""Symbol induction as one call: trajectory in, grounded symbols and their evidence out.

Order follows the paper's Fig. 2: transform → cluster → candidates → VSMA → grounding. The
evaluation column is dropped on entry (:func:`grail.trajectory.method_view`) so nothing here
can read the commanded actions; the ARI against them is computed by the caller.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import pandas as pd

from grail.symbols import vsma
from grail.symbols.candidates import active_channels, generate_candidates, select_rows
from grail.symbols.cluster import Clustering, check_clusterable, check_clusters, check_values
from grail.symbols.grounding import GroundedSymbol, ground_symbols, save_symbols, symbols_table
from grail.symbols.merging import merge_same_motions, relabel
from grail.templates import load_template
from grail.trajectory import method_view
from grail.report import figures as fig
from grail.report.drawer import INLINE, FigureDrawer

log = logging.getLogger(__name__)


@dataclass
class SymbolsOutcome:
    clustering: Clustering
    raw_clustering: Clustering
    channels: list[str]
    candidates: pd.DataFrame
    counts: pd.DataFrame
    names: dict[int, str]
    symbols: list[GroundedSymbol]
    files: dict[str, Path] = field(default_factory=dict)
    found_clusters: int = 0  # HDBSCAN's, before clusters of one motion were merged (``clustering`` is after)


def run_symbol_stage(table: pd.DataFrame, transform: Callable, clusterer: Callable, client: Any,
                     symbols_cfg: Any, prompts_dir: str | Path, run_dir: Path, seed: int,
                     timings: dict[str, float] | None = None, figures: FigureDrawer = INLINE) -> SymbolsOutcome:
    """Cluster, label, choose and ground; writes tables, figures and ``symbols.json`` to ``run_dir``."""
    from hydra.utils import instantiate

    from grail.infra.timing import timed

    timings = timings if timings is not None else {}
    data = method_view(table)
    cand_cfg, ground_cfg = symbols_cfg.candidates, symbols_cfg.grounding
    check_clusterable(data, transform.channels, clusterer)  # in words, before any LLM request
    with timed(timings, "transform_cluster"):
        features = transform(data)
        check_values(features, transform.channels, "the transformed features")  # before HDBSCAN, which would hang
        clustering = clusterer(features)
        raw = data[transform.channels].to_numpy(dtype=float)
        raw_clustering = clusterer(raw)
    log.info("clustering: %d clusters, %.1f%% noise", clustering.n_clusters, 100 * clustering.noise_fraction)
    check_clusters(clustering, clusterer)

    channels = active_channels(data, cand_cfg.min_magnitude, cand_cfg.active_fraction, transform.channels)
    plot_channels = channels or list(transform.channels[:2])
    with timed(timings, "figures"):  # handed over now: drawn while the candidates are asked for
        figure_files: dict[str, Path] = {}
        figures.draw_into(figure_files, "fig3a", fig.trajectory_figure, data, plot_channels,
                          path=run_dir / "fig3a_trajectory.png")
    template = load_template(prompts_dir, cand_cfg.prompt)
    rows = select_rows(clustering.labels, cand_cfg.policy, cand_cfg.sample_per_cluster, seed, clustering.fitted)
    with timed(timings, "candidates"):
        rows_template = load_template(prompts_dir, cand_cfg.rows_prompt) if cand_cfg.rows_per_request > 1 else None
        candidates = generate_candidates(data, clustering.labels, client, template, channels, rows,
                                         max_tokens=cand_cfg.max_tokens, rows_per_request=cand_cfg.rows_per_request,
                                         rows_template=rows_template).table
    with timed(timings, "vsma"):
        names = vsma.choose_symbols(candidates, instantiate(symbols_cfg.vsma).vectorizer(client))
        counts = vsma.candidate_counts(candidates)
    found = clustering.n_clusters
    with timed(timings, "grounding"):
        def ground(labels) -> list[GroundedSymbol]:
            return ground_symbols(data, labels, names, cand_cfg.min_magnitude, ground_cfg.cell_size_m,
                                  ground_cfg.turn_angle_deg, ground_cfg.still_duration_s)

        merge = merge_same_motions(clustering, names, ground(clustering.labels))
        if merge.merged or merge.names != names:
            clustering, names = merge.clustering, merge.names
            candidates = relabel(candidates, merge.mapping)
            counts = vsma.candidate_counts(candidates)
            log.info("symbols: %d clusters are %d action types", found, clustering.n_clusters)
        symbols = ground(clustering.labels)

    files = {
        "candidates": run_dir / "candidates.csv",
        "candidate_counts": run_dir / "candidate_counts.csv",
        "symbols_json": run_dir / "symbols.json",
        "symbols_table": run_dir / "symbols.csv",
        "labels": run_dir / "clusters.csv",
    }
    candidates.to_csv(files["candidates"], index=False)
    counts.to_csv(files["candidate_counts"], index=False)
    save_symbols(symbols, files["symbols_json"])
    symbols_table(symbols).to_csv(files["symbols_table"], index=False)
    pd.DataFrame({"t": data["t"], "cluster": clustering.labels, "raw_cluster": raw_clustering.labels}).to_csv(
        files["labels"], index=False)

    files.update(figure_files)
    with timed(timings, "figures"):
        axes = _two_axes(plot_channels, transform.channels)
        idx = [transform.channels.index(c) for c in axes]
        figures.draw_into(files, "fig3bd", fig.clustering_figure, raw[:, idx], raw_clustering.labels, features[:, idx],
                          clustering.labels, axes, getattr(transform, "k", None),
                          path=run_dir / "fig3bd_clustering.png", names=names)
        figures.draw_into(files, "fig5a", fig.candidates_figure, counts, names, path=run_dir / "fig5a_candidates.png")
    return SymbolsOutcome(clustering, raw_clustering, channels, candidates, counts, names, symbols, files, found)


def _two_axes(preferred: list[str], available: list[str]) -> list[str]:
    """Two channels to draw the clustering in: the moving ones first."""
    chosen = [c for c in preferred if c in available][:2]
    chosen += [c for c in available if c not in chosen][: 2 - len(chosen)]
    return chosen if len(chosen) == 2 else chosen * 2
