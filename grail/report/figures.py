"""The paper's figures, drawn from a run's own data, and :func:`save_figure`, the one way a figure is saved.

Figures are built as :class:`matplotlib.figure.Figure` objects, not through pyplot, so drawing
needs no display and no backend: nothing selects one at import time.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from grail.trajectory import CHANNELS

NOISE_COLOR = "#b0b0b0"
DPI = 110  # every saved figure of a run


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Lay the figure out, write it to ``path`` (the format from its suffix) and release it.

    A figure made with pyplot is closed too, so a long run does not keep every figure open.
    """
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    if fig.canvas.manager is not None:  # made by pyplot: registered there until closed
        import matplotlib.pyplot as plt

        plt.close(fig)
    return Path(path)


def _cluster_colors(labels: np.ndarray) -> list:
    palette = matplotlib.colormaps["tab10"]
    return [NOISE_COLOR if label < 0 else palette(label % 10) for label in labels]


def trajectory_figure(table: pd.DataFrame, channels: Sequence[str], path: Path) -> Path:
    """Fig. 3A: the velocity channels that move, against time."""
    fig = Figure(figsize=(9, 2.2 * len(channels)))
    axes = fig.subplots(len(channels), 1, sharex=True, squeeze=False)
    for ax, channel in zip(axes[:, 0], channels):
        ax.plot(table["t"], table[channel], lw=0.9)
        ax.set_ylabel(f"{channel} [{CHANNELS[channel].unit}]")
        ax.set_title(CHANNELS[channel].description, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure(fig, path)


def _scatter(ax: Axes, points: np.ndarray, labels: np.ndarray, title: str, axis_names: Sequence[str]) -> None:
    ax.scatter(points[:, 0], points[:, 1], c=_cluster_colors(labels), s=8, alpha=0.7, linewidths=0)
    n = len(set(labels.tolist()) - {-1})
    ax.set_title(f"{title}\n{n} clusters, {np.mean(labels < 0):.0%} noise", fontsize=9)
    ax.set_xlabel(axis_names[0])
    ax.set_ylabel(axis_names[1])
    ax.grid(alpha=0.3)


def clustering_figure(raw: np.ndarray, raw_labels: np.ndarray, transformed: np.ndarray, labels: np.ndarray,
                      axis_names: Sequence[str], k: float | None, path: Path) -> Path:
    """Figs. 3B–D: raw data clustered, the transform, and the transformed data clustered."""
    fig = Figure(figsize=(13, 4.2))
    axes = fig.subplots(1, 3)
    _scatter(axes[0], raw, raw_labels, "B. HDBSCAN on raw odometry", axis_names)
    x = np.linspace(-1.0, 1.0, 400)
    if k is not None:
        axes[1].plot(x, 2 * np.arctan(k * x))
        axes[1].set_title(f"C. scaled arctangent f(x) = 2·atan({k:g}·x)", fontsize=9)
    else:
        axes[1].plot(x, x)
        axes[1].set_title("C. transform: identity", fontsize=9)
    axes[1].set_xlabel("x")
    axes[1].set_ylabel("f(x)")
    axes[1].grid(alpha=0.3)
    _scatter(axes[2], transformed, labels, "D. HDBSCAN on transformed odometry", [f"f({a})" for a in axis_names])
    return save_figure(fig, path)


def candidates_figure(counts: pd.DataFrame, symbols: dict[int, str], path: Path, top: int = 6) -> Path:
    """Fig. 5A: each cluster's most frequent candidates, the chosen symbol highlighted."""
    clusters = sorted(counts["cluster"].unique())
    fig = Figure(figsize=(3.6 * max(len(clusters), 1), 3.4))
    axes = fig.subplots(1, max(len(clusters), 1), squeeze=False)
    for ax, cluster in zip(axes[0], clusters):
        rows = counts[counts["cluster"] == cluster].head(top).iloc[::-1]
        colors = ["tab:green" if c == symbols.get(cluster) else "tab:gray" for c in rows["candidate"]]
        ax.barh(rows["candidate"], rows["count"], color=colors)
        ax.set_title(f"cluster {cluster}: {symbols.get(cluster, '?')}", fontsize=9)
        ax.tick_params(axis="y", labelsize=8)
    return save_figure(fig, path)
