"""The planner interface: what the plan stage asks of Fast Downward and of the generalized planner alike.

A planner is prepared once for a domain (Fast Downward: nothing to do; the generalized planner:
the LLM writes and debugs its program on training problems), then solves many problems of that
domain. The validator that checks LLM-written domains and replans ablations is a separate part
(``validator`` in the config), always Fast Downward: it is not found inside a planner.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from grail.pddl.fast_downward import PlanResult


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
