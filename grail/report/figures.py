"""The paper's figures, drawn from a run's own data (matplotlib, no display)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from grail.trajectory import CHANNELS  # noqa: E402

NOISE_COLOR = "#b0b0b0"


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _cluster_colors(labels: np.ndarray) -> list:
    palette = plt.get_cmap("tab10")
    return [NOISE_COLOR if label < 0 else palette(label % 10) for label in labels]


def trajectory_figure(table: pd.DataFrame, channels: Sequence[str], path: Path) -> Path:
    """Fig. 3A: the velocity channels that move, against time."""
    fig, axes = plt.subplots(len(channels), 1, figsize=(9, 2.2 * len(channels)), sharex=True, squeeze=False)
    for ax, channel in zip(axes[:, 0], channels):
        ax.plot(table["t"], table[channel], lw=0.9)
        ax.set_ylabel(f"{channel} [{CHANNELS[channel].unit}]")
        ax.set_title(CHANNELS[channel].description, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    return _save(fig, path)


def _scatter(ax: plt.Axes, points: np.ndarray, labels: np.ndarray, title: str, axis_names: Sequence[str]) -> None:
    ax.scatter(points[:, 0], points[:, 1], c=_cluster_colors(labels), s=8, alpha=0.7, linewidths=0)
    n = len(set(labels.tolist()) - {-1})
    ax.set_title(f"{title}\n{n} clusters, {np.mean(labels < 0):.0%} noise", fontsize=9)
    ax.set_xlabel(axis_names[0])
    ax.set_ylabel(axis_names[1])
    ax.grid(alpha=0.3)


def clustering_figure(raw: np.ndarray, raw_labels: np.ndarray, transformed: np.ndarray, labels: np.ndarray,
                      axis_names: Sequence[str], k: float | None, path: Path) -> Path:
    """Figs. 3B–D: raw data clustered, the transform, and the transformed data clustered."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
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
    return _save(fig, path)


def candidates_figure(counts: pd.DataFrame, symbols: dict[int, str], path: Path, top: int = 6) -> Path:
    """Fig. 5A: each cluster's most frequent candidates, the chosen symbol highlighted."""
    clusters = sorted(counts["cluster"].unique())
    fig, axes = plt.subplots(1, max(len(clusters), 1), figsize=(3.6 * max(len(clusters), 1), 3.4), squeeze=False)
    for ax, cluster in zip(axes[0], clusters):
        rows = counts[counts["cluster"] == cluster].head(top).iloc[::-1]
        colors = ["tab:green" if c == symbols.get(cluster) else "tab:gray" for c in rows["candidate"]]
        ax.barh(rows["candidate"], rows["count"], color=colors)
        ax.set_title(f"cluster {cluster}: {symbols.get(cluster, '?')}", fontsize=9)
        ax.tick_params(axis="y", labelsize=8)
    return _save(fig, path)
