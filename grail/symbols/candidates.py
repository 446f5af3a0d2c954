"""Action-symbol candidates: one short phrase from the LLM per observation (the paper's Fig. 4).

The prompt shows the observation's velocities in the body frame and states the frame
convention, which the paper found to matter. Which channels appear follows the data: a channel
is shown when it moves in at least a small fraction of the observations, so the prompt for a
differential-drive robot lists u and ωz, and for a holonomic base also v, with no code change.

One request labels ``rows_per_request`` observations (``rows_prompt``: one block per row, the
answer one ``Row <n>: <phrase>`` line per row): every observation still gets its own phrase, at a
25th of the requests, and of the instructions paid for again with each one. A row the answer
leaves out, repeats or garbles is asked again on its own, with the one-observation ``prompt``
(the paper's form, also what ``rows_per_request=1`` sends for every row).
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np
import pandas as pd

from grail.symbols.cluster import NOISE
from grail.trajectory import CHANNELS, VELOCITY_CHANNELS


log = logging.getLogger(__name__)

Observation = tuple[int, float, dict[str, float]]  # (row number, time [s], channel -> value)
# "Row 12: move forward", also "row 12 - move forward", "**Row 12:** move forward", "12. move forward"
_ANSWER_LINE = re.compile(r"^[\W_]*(?:row\s*)?(\d+)[\W_]*?[:.)\-–]\s*[*_]*\s*(.+?)\s*$", re.IGNORECASE)


class CompletionClient(Protocol):
    def complete_many(self, conversations: list[list[dict]], desc: str = ..., max_tokens: int | None = ...) -> list: ...


def active_channels(table: pd.DataFrame, min_magnitude: float, min_fraction: float,
                    channels: Sequence[str] = VELOCITY_CHANNELS) -> list[str]:
    """Velocity channels whose magnitude exceeds ``min_magnitude`` in at least ``min_fraction`` of rows."""
    return [c for c in channels if float(np.mean(np.abs(table[c].to_numpy()) > min_magnitude)) >= min_fraction]


def _channel_lines(values: dict[str, float]) -> list[str]:
    """Numbered channel lines, as in Fig. 4A: ``1) x body axis linear velocity: 0.1500,``."""
    lines = [f"{i}) {CHANNELS[c].description}: {v:.4f}," for i, (c, v) in enumerate(values.items(), start=1)]
    if lines:
        lines[-1] = lines[-1].rstrip(",")
    return lines


def channel_names(channels: Sequence[str]) -> str:
    """The shown channels in words, for the template's ``{channel_names}``: "x body axis linear velocity and ..."."""
    words = [CHANNELS[c].description for c in channels]
    return " and ".join([", ".join(words[:-1]), words[-1]]) if len(words) > 1 else "".join(words) or "no velocity"


def build_prompt(template: str, row_number: int, time: float, values: dict[str, float]) -> str:
    """Fill the candidate template for one observation."""
    lines = _channel_lines(values)
    return template.format(row_number=row_number, time=f"{time:.2f}", channel_lines="\n".join(lines),
                           frame_item=len(lines) + 1, channel_names=channel_names(list(values)))


def build_rows_prompt(template: str, observations: Sequence[Observation]) -> str:
    """Fill the several-observation template: ``{rows}`` becomes one block per observation."""
    blocks = [f"Row {row}, Time {time:.2f}:\n" + "\n".join(_channel_lines(values)) for row, time, values in observations]
    shown = list(observations[0][2]) if observations else []
    return template.format(rows="\n\n".join(blocks), count=len(blocks), channel_names=channel_names(shown))


def parse_rows_answer(text: str, rows: Sequence[int]) -> dict[int, str]:
    """Row number -> phrase, for each of ``rows`` that the answer names on exactly one line.

    A row answered twice (with different phrases), a line naming a row that was not asked and
    an empty phrase give nothing for that row: it is asked again on its own.
    """
    asked = set(rows)
    found: dict[int, list[str]] = {}
    for line in text.splitlines():
        match = _ANSWER_LINE.match(line)
        if match and int(match.group(1)) in asked and match.group(2).strip("*_ "):
            found.setdefault(int(match.group(1)), []).append(match.group(2).strip("*_ "))
    return {row: phrases[0] for row, phrases in found.items() if len(set(phrases)) == 1}


def select_rows(labels: np.ndarray, policy: str, sample_per_cluster: int, seed: int,
                fitted: np.ndarray | None = None) -> np.ndarray:
    """Rows to label: every observation ("all", the paper) or a seeded sample per cluster ("sample").

    ``fitted``: the rows HDBSCAN was fitted on when it clustered a sample of a long log; "all" then
    labels those, so the prompts, like the fit, stop growing with the log.
    """
    if policy == "all":
        return np.arange(len(labels)) if fitted is None else np.asarray(fitted)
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
                        channels: list[str], rows: np.ndarray, max_tokens: int | None = None,
                        rows_per_request: int = 1, rows_template: str | None = None) -> CandidateSet:
    """Ask the LLM for one phrase per selected observation; cached answers cost no call.

    ``max_tokens``: the answer budget of one observation's phrase (None: the client's, sized for
    domains). With ``rows_per_request > 1``, ``rows_template`` labels that many observations per
    request; the rows its answers miss are asked one by one with ``template``.
    """
    times = table["t"].to_numpy(dtype=float)
    values = {c: table[c].to_numpy(dtype=float) for c in channels}  # one column lookup each, not one per row
    observations = [(int(r) + 1, float(times[r]), {c: float(values[c][r]) for c in channels}) for r in rows]
    answers: dict[int, tuple[str, bool]] = {}  # row number -> (phrase, from the store)
    batched = rows_per_request > 1 and len(observations) > 1
    if batched:
        if rows_template is None:
            raise ValueError("rows_per_request > 1 needs rows_template")
        batches = [observations[i:i + rows_per_request] for i in range(0, len(observations), rows_per_request)]
        replies = client.complete_many([[_user(build_rows_prompt(rows_template, b))] for b in batches],
                                       desc="LLM candidates", max_tokens=None if max_tokens is None else
                                       max_tokens * rows_per_request)
        for batch, reply in zip(batches, replies):
            for row, phrase in parse_rows_answer(reply.text, [o[0] for o in batch]).items():
                answers[row] = (phrase, reply.cached)
    alone = [o for o in observations if o[0] not in answers]
    if alone and batched:
        log.warning("candidates: %d of %d rows were not answered (once, on a line of their own) by a several-row "
                    "request; asking them one by one", len(alone), len(observations))
    if alone:
        replies = client.complete_many([[_user(build_prompt(template, *o))] for o in alone],
                                       desc="LLM candidates, one row each" if batched else "LLM candidates",
                                       max_tokens=max_tokens)
        answers.update({o[0]: (reply.text.strip(), reply.cached) for o, reply in zip(alone, replies)})
    out = pd.DataFrame({"row": rows + 1, "t": table["t"].to_numpy()[rows], "cluster": labels[rows]})
    for c in channels:
        out[c] = table[c].to_numpy()[rows]
    out["candidate"] = [answers[o[0]][0] for o in observations]
    out["cached"] = [answers[o[0]][1] for o in observations]
    return CandidateSet(table=out, channels=channels)


def _user(text: str) -> dict:
    return {"role": "user", "content": text}
