"""The paper's figures, drawn from a run's own data, and :func:`save_figure`, the one way a figure is saved.

Figures are built as :class:`matplotlib.figure.Figure` objects, not through pyplot, so drawing
needs no display and no backend: nothing selects one at import time. matplotlib is imported
inside the functions: a run draws its figures in a worker process (:mod:`grail.report.drawer`),
so the run's own process, which imports this module for the functions' names, never loads it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

from grail.trajectory import CHANNELS

NOISE_COLOR = "#b0b0b0"
DPI = 110  # every saved figure of a run
PNG_OPTIONS = {"compress_level": 1}  # zlib's fastest level: files ~10% larger than at the default 6, written faster


def save_figure(fig: Figure, path: str | Path, rect: tuple[float, float, float, float] | None = None) -> Path:
    """Lay the figure out (within ``rect``, e.g. to leave room for a figure legend), write it to
    ``path`` (the format from its suffix) and release it.

    A figure made with pyplot is closed too, so a long run does not keep every figure open.
    """
    path = Path(path)
    fig.tight_layout(rect=rect)
    partial = path.with_name(f".{path.stem}.partial{path.suffix}")  # renamed when whole: never a half-written figure
    fig.savefig(partial, dpi=DPI, **({"pil_kwargs": PNG_OPTIONS} if path.suffix.lower() == ".png" else {}))
    os.replace(partial, path)
    if fig.canvas.manager is not None:  # made by pyplot: registered there until closed
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path


def _cluster_colors(labels: np.ndarray, palette_of: dict[int, int] | None = None) -> list:
    """A colour per point: cluster ``c`` gets palette entry ``palette_of[c]`` (default ``c``), noise grey."""
    import matplotlib

    palette = matplotlib.colormaps["tab10"]
    mapping = palette_of or {}
    return [NOISE_COLOR if label < 0 else palette(mapping.get(int(label), int(label)) % 10) for label in labels]


def matched_palette(raw_labels: np.ndarray, labels: np.ndarray) -> dict[int, int]:
    """Raw cluster -> the colour of the final cluster it shares most points with, so the same group
    of observations has the same colour in Figs. 3B and 3D; a second raw cluster on the same final
    cluster (or one only on noise) gets a colour no final cluster uses."""
    finals = sorted(set(labels.tolist()) - {-1})
    spare = iter(i for i in range(10, 100) if i % 10 not in {f % 10 for f in finals})
    taken: set[int] = set()
    palette: dict[int, int] = {}
    for raw in sorted(set(raw_labels.tolist()) - {-1}, key=lambda r: -int(np.sum(raw_labels == r))):
        overlap = pd.Series(labels[(raw_labels == raw) & (labels >= 0)]).value_counts()
        best = int(overlap.index[0]) if len(overlap) else None
        palette[raw] = best if best is not None and best not in taken else next(spare, raw)
        taken.add(palette[raw])
    return palette


def trajectory_figure(table: pd.DataFrame, channels: Sequence[str], path: Path) -> Path:
    """Fig. 3A: the velocity channels that move, against time."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 2.2 * len(channels)))
    axes = fig.subplots(len(channels), 1, sharex=True, squeeze=False)
    for ax, channel in zip(axes[:, 0], channels):
        ax.plot(table["t"], table[channel], lw=0.9)
        ax.set_ylabel(f"{channel} [{CHANNELS[channel].unit}]")
        ax.set_title(CHANNELS[channel].description, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure(fig, path)


STACK_SHARE = 0.02  # a point where this share of the samples or more lie on top of each other is marked


def _scatter(ax: Axes, points: np.ndarray, labels: np.ndarray, title: str, axis_names: Sequence[str],
             palette_of: dict[int, int] | None = None, names: dict[int, str] | None = None) -> None:
    ax.scatter(points[:, 0], points[:, 1], c=_cluster_colors(labels, palette_of), s=8, alpha=0.7, linewidths=0)
    _mark_stacks(ax, points, labels, palette_of)
    clusters = sorted(set(labels.tolist()) - {-1})
    ax.set_title(f"{title}\n{len(clusters)} clusters, {np.mean(labels < 0):.1%} noise", fontsize=9)
    ax.set_xlabel(axis_names[0])
    ax.set_ylabel(axis_names[1])
    ax.grid(alpha=0.3)
    import matplotlib
    import matplotlib.lines

    palette = matplotlib.colormaps["tab10"]
    handles = [matplotlib.lines.Line2D([], [], ls="", marker="o", color=palette((palette_of or {}).get(c, c) % 10),
                                       label=f"{c}: {names[c]}" if names and c in names else f"cluster {c}")
               for c in clusters]
    if np.any(labels < 0):
        handles.append(matplotlib.lines.Line2D([], [], ls="", marker="o", color=NOISE_COLOR, label="noise"))
    ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.8)


def _mark_stacks(ax: Axes, points: np.ndarray, labels: np.ndarray, palette_of: dict[int, int] | None) -> None:
    """Samples that share one point (every stand-still sample after the deadband: f = (0, 0)) would be one
    dot, hidden under the others: drawn on top, larger, with their count."""
    if len(points) == 0:
        return
    where, first, counts = np.unique(points[:, :2], axis=0, return_index=True, return_counts=True)
    for point, i, count in zip(where, first, counts):
        if count >= max(2, STACK_SHARE * len(points)):
            ax.scatter([point[0]], [point[1]], c=_cluster_colors(labels[i:i + 1], palette_of), s=90, marker="o",
                       edgecolors="black", linewidths=1.2, zorder=5)
            ax.annotate(f"{count} samples here", (point[0], point[1]), xytext=(8, 8), textcoords="offset points",
                        fontsize=8, zorder=6, bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8, "lw": 0.5})


def _transform_panel(ax: Axes, raw: np.ndarray, transformed: np.ndarray, axis_names: Sequence[str],
                     k: float | None) -> None:
    """Fig. 3C as the run applied it to each drawn channel: its samples (f against x) and the curve
    they lie on, with the deadband's zeros and the channel's own gain k/s read from them, not a
    formula drawn beside the data."""
    zero = (transformed[:, :2] == 0) & (raw[:, :2] != 0)  # moved, yet mapped to no motion: the deadband
    band = float(np.abs(raw[:, :2][zero]).max()) if k is not None and zero.any() else 0.0
    for i, name in enumerate(axis_names[:2]):
        x, f = raw[:, i], transformed[:, i]
        moving = (f != 0) & (x != 0)
        xs = np.linspace(min(x.min(), -band), max(x.max(), band), 400)
        if k is not None and moving.any():
            gain = float(np.median(np.tan(f[moving] / 2) / x[moving]))
            curve, label = np.where(np.abs(xs) < band, 0.0, 2 * np.arctan(gain * xs)), f"{_axis_label(name)}: k/s = {gain:.3g}"
        else:
            curve, label = xs, _axis_label(name)
        line = ax.plot(xs, curve, lw=1.0, label=label)[0]
        ax.scatter(x, f, s=6, color=line.get_color(), alpha=0.5, linewidths=0)
    if band:
        ax.axvspan(-band, band, color="tab:orange", alpha=0.15, lw=0, label=f"deadband: |x| < {band:.2g} gives f = 0")
    title = f"C. f(x) = 2·atan(k·x/s), k = {k:g}, 0 in the deadband" if k is not None else "C. transform: identity"
    ax.set_title(f"{title}\n(the drawn channels' samples, as applied)", fontsize=9)
    ax.set_xlabel("x: a velocity [m/s or rad/s]")
    ax.set_ylabel("f(x) [dimensionless]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.8)


def _axis_label(name: str, wrap: str = "") -> str:
    """``u [m/s]`` for a channel; a transformed value ``f(u)`` has no unit (it is in radians of atan)."""
    unit = CHANNELS[name].unit if name in CHANNELS else ""
    if wrap:
        return f"{wrap}({name}) [dimensionless]"
    return f"{name} [{unit}]" if unit else name


def clustering_figure(raw: np.ndarray, raw_labels: np.ndarray, transformed: np.ndarray, labels: np.ndarray,
                      axis_names: Sequence[str], k: float | None, path: Path,
                      names: dict[int, str] | None = None) -> Path:
    """Figs. 3B–D: raw data clustered, the transform, and the transformed data clustered. Each
    final cluster has one colour in B and D, its legend names the symbol VSMA chose for it."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(14, 4.6))
    axes = fig.subplots(1, 3)
    raw_palette = matched_palette(np.asarray(raw_labels), np.asarray(labels))
    raw_names = {r: f"mostly {names[c]}" for r, c in raw_palette.items() if names and c in names}
    _scatter(axes[0], raw, raw_labels, "B. HDBSCAN on raw odometry", [_axis_label(a) for a in axis_names],
             raw_palette, raw_names)
    _transform_panel(axes[1], np.asarray(raw, dtype=float), np.asarray(transformed, dtype=float), axis_names, k)
    _scatter(axes[2], transformed, labels, "D. HDBSCAN on transformed odometry",
             [_axis_label(a, "f") for a in axis_names], None, names)
    return save_figure(fig, path)


def candidates_figure(counts: pd.DataFrame, symbols: dict[int, str], path: Path, top: int = 6) -> Path:
    """Fig. 5A: each cluster's most frequent candidates, the chosen symbol highlighted; one count scale
    for every panel, so clusters are compared at a glance."""
    clusters = sorted(counts["cluster"].unique())
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.6 * max(len(clusters), 1), 3.4))
    axes = fig.subplots(1, max(len(clusters), 1), squeeze=False, sharex=True)
    for ax, cluster in zip(axes[0], clusters):
        rows = counts[counts["cluster"] == cluster].head(top).iloc[::-1]
        colors = ["tab:green" if c == symbols.get(cluster) else "tab:gray" for c in rows["candidate"]]
        ax.barh(rows["candidate"], rows["count"], color=colors)
        ax.set_title(f"cluster {cluster}: {symbols.get(cluster, '?')}", fontsize=9)
        ax.set_xlabel("observations answered with it")
        ax.tick_params(axis="y", labelsize=8)
    return save_figure(fig, path)
