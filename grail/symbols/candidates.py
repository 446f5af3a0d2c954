"""Action-symbol candidates: one short phrase from the LLM per observation (the paper's Fig. 4).

The prompt shows the observation's velocities in the body frame and states the frame
convention, which the paper found to matter. Which channels appear follows the data: a channel
is shown when it moves in at least a small fraction of the observations, so the prompt for a
differential-drive robot lists u and ωz, and for a holonomic base also v, with no code change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np
import pandas as pd

from grail.symbols.cluster import NOISE
from grail.trajectory import CHANNELS, VELOCITY_CHANNELS


class CompletionClient(Protocol):
    def complete_many(self, conversations: list[list[dict]], desc: str = ..., max_tokens: int | None = ...) -> list: ...


def active_channels(table: pd.DataFrame, min_magnitude: float, min_fraction: float,
                    channels: Sequence[str] = VELOCITY_CHANNELS) -> list[str]:
    """Velocity channels whose magnitude exceeds ``min_magnitude`` in at least ``min_fraction`` of rows."""
    return [c for c in channels if float(np.mean(np.abs(table[c].to_numpy()) > min_magnitude)) >= min_fraction]


def build_prompt(template: str, row_number: int, time: float, values: dict[str, float]) -> str:
    """Fill the candidate template for one observation (numbered channel lines, as in Fig. 4A)."""
    lines = [f"{i}) {CHANNELS[c].description}: {v:.4f}," for i, (c, v) in enumerate(values.items(), start=1)]
    if lines:
        lines[-1] = lines[-1].rstrip(",")
    return template.format(row_number=row_number, time=f"{time:.2f}", channel_lines="\n".join(lines),
                           frame_item=len(lines) + 1)


def select_rows(labels: np.ndarray, policy: str, sample_per_cluster: int, seed: int) -> np.ndarray:
    """Rows to label: every observation ("all", the paper) or a seeded sample per cluster ("sample")."""
    if policy == "all":
        return np.arange(len(labels))
    rng = np.random.default_rng(seed)
    picked = []
    for cluster in sorted(set(labels.tolist()) - {NOISE}):
        rows = np.flatnonzero(labels == cluster)
        picked.append(rng.choice(rows, size=min(sample_per_cluster, len(rows)), replace=False))
    return np.sort(np.concatenate(picked)) if picked else np.array([], dtype=int)


@dataclass(frozen=True)
class CandidateSet:
    """The candidate table (Fig. 4B): row, time, cluster, shown velocities, prompt and phrase."""

    table: pd.DataFrame
    channels: list[str]


def generate_candidates(table: pd.DataFrame, labels: np.ndarray, client: CompletionClient, template: str,
                        channels: list[str], rows: np.ndarray, max_tokens: int | None = None) -> CandidateSet:
    """Ask the LLM for one phrase per selected observation; cached answers cost no call.
    ``max_tokens``: the answer budget of a short phrase (None: the client's, sized for domains)."""
    prompts = [build_prompt(template, int(r) + 1, float(table["t"].iloc[r]),
                            {c: float(table[c].iloc[r]) for c in channels}) for r in rows]
    replies = client.complete_many([[{"role": "user", "content": p}] for p in prompts], desc="LLM candidates",
                                   max_tokens=max_tokens)
    out = pd.DataFrame({"row": rows + 1, "t": table["t"].to_numpy()[rows], "cluster": labels[rows]})
    for c in channels:
        out[c] = table[c].to_numpy()[rows]
    out["candidate"] = [r.text.strip() for r in replies]
    out["cached"] = [r.cached for r in replies]
    return CandidateSet(table=out, channels=channels)
