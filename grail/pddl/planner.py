"""The planner interface: what the plan stage asks of Fast Downward and of the generalized planner alike.

A planner is prepared once for a domain (Fast Downward: nothing to do; the generalized planner:
the LLM writes and debugs its program on training problems), then solves many problems of that
domain. The validator that checks LLM-written domains and replans ablations is a separate part
(``validator`` in the config), always Fast Downward: it is not found inside a planner.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol



@dataclass(frozen=True)
class PlanResult:
    """What one planner call gave: a status, the plan and where the time went.

    ``plan`` holds lower-case steps such as ``"(move cell0101 cell0102 right)"``. Times are
    wall-clock seconds; ``translate_time_s`` / ``search_time_s`` are as reported by the two
    components (None when a component did not finish), ``wall_time_s`` is the whole call.
    ``ground_actions`` is the number of ground operators the translator produced.
    """

    status: str
    plan: tuple[str, ...] = ()
    cost: int | None = None
    translate_time_s: float | None = None
    search_time_s: float | None = None
    wall_time_s: float = 0.0
    ground_actions: int | None = None
    error_text: str = ""
    exit_code: int | None = None

    @property
    def solved(self) -> bool:
        """True when a plan was found."""
        return self.status == "solved"

    @property
    def reason(self) -> str:
        """Why there is no plan, in one line ("" when solved), for a user or a note.

        For an error this is the planner's first meaningful line with its detail, e.g.
        ``Predicate 'at-robby' of arity 1 used with 2 arguments. Got: (at-robby rooma roomb)``,
        not the exit code (which ``error_text`` starts with, for the LLM that repairs a domain).
        """
        if self.solved:
            return ""
        return failure_reason(self.error_text) or _STATUS_REASONS.get(self.status, self.status)


@dataclass(frozen=True)
class PlannerSession:
    """What preparing a planner may use: the LLM client, the prompt templates and a folder of its own."""

    client: Any
    prompts_dir: Path
    out_dir: Path
    progress: bool = False


@dataclass
class Preparation:
    """What preparing a planner produced, for the run's record."""

    metrics: dict[str, float] = field(default_factory=dict)
    files: dict[str, Path] = field(default_factory=dict)
    summary: list[str] = field(default_factory=list)


class Planner(Protocol):
    """Fast Downward and the generalized planner both offer these."""

    name: str
    n_training: int  # training problems :meth:`prepare` wants (0: none)

    def prepare(self, domain_text: str, training_problems: Sequence[str], session: PlannerSession) -> Preparation:
        """Get ready to solve problems of this domain (may ask the LLM)."""
        ...

    def solve_many(self, domain_text: str, problems: Sequence[str], progress: bool = False) -> list[PlanResult]:
        """One result per problem, order preserved; never raises for what a problem does."""
        ...


# How a planner's error text reads to a user: Fast Downward's messages, which every planner here
# produces or imitates (the generalized planner leads its text with the failure category).
_STATUS_REASONS = {"unsolvable": "Fast Downward proved that no plan exists",
                   "timeout": "Fast Downward hit a resource limit", "error": "Fast Downward failed"}
_HEADER = re.compile(r"^Fast Downward \w+ failed with exit code")
# What the component was doing when it failed: the translator's "-> Parsing ..." chain, the
# search's "Traceback:" of its option parser.
_CONTEXT = re.compile(r"^(->|Parsing\b|Traceback:$|Start semantic analysis)")
_DETAIL = ("Got:", "Reason:", "Expected:")
_MAX_REASON_CHARS = 400


def failure_reason(error_text: str) -> str:
    """The first meaningful line of :attr:`PlanResult.error_text`, with the detail lines after it.

    The exit-code header and the translator's "Parsing ..." chain are skipped; "Got: ..." and
    "Reason: ..." lines that follow the message are joined to it; of a Python traceback the
    last line (the exception) is taken.
    """
    lines = [line.strip() for line in error_text.splitlines()
             if line.strip() and not _HEADER.match(line.strip()) and not _CONTEXT.match(line.strip())
             and line.strip() != "..."]
    if not lines:
        return error_text.strip().splitlines()[0] if error_text.strip() else ""
    if lines[0].startswith("Traceback (most recent call last)"):  # a Python traceback: its exception
        return lines[-1][:_MAX_REASON_CHARS]
    picked = [lines[0]]
    for line in lines[1:]:
        if not line.startswith(_DETAIL) or len(picked) == 3:
            break
        picked.append(line)
    text = " ".join(part if part.endswith((".", ":", "!", "?")) or i == len(picked) - 1 else part + "."
                    for i, part in enumerate(picked))
    return text if len(text) <= _MAX_REASON_CHARS else text[:_MAX_REASON_CHARS - 3] + "..."
