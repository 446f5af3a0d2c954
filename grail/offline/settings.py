"""What every part of the offline responder shares: its settings, the skill shape, message text.

A small module of its own so the responder and its skills all import it and none imports
another (the responder imports the skills; no skill imports the responder).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from grail.errors import ConfigError

PROVIDER = "grail-offline"
DEFAULT_MODEL = f"{PROVIDER}/scripted"
# Name of the per-call keyword the client passes through litellm (it arrives in optional_params)
# carrying the settings to answer with, so two clients with different settings can share one process.
SETTINGS_PARAM = "grail_offline"


@dataclass(frozen=True)
class OfflineSettings:
    """What changes the responder's answers (so it is also part of every cache key).

    The valid values are declared once, in the config schema (``OfflineResponderConfig`` in
    :mod:`grail.config`, choices from :mod:`grail.offline.mistakes`), the values in
    ``conf/llm/offline.yaml`` (code outside a run builds them from the composed config, as the tools do).
    """

    wrong_rate: float
    seed: int
    domain_mistake: str  # the first PDDL domain of a conversation carries this mistake
    genplan_mistake: str  # the first generalized-planner program carries this mistake

    @classmethod
    def from_dict(cls, values: dict | None) -> "OfflineSettings":
        """Settings from a mapping (a client's per-call settings); an unknown key is an error, not ignored."""
        values = dict(values or {})
        known = ("wrong_rate", "seed", "domain_mistake", "genplan_mistake")
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise ConfigError(f"offline: unknown setting(s) {', '.join(unknown)}; known: {', '.join(known)}")
        return cls(**values)

    def as_dict(self) -> dict:
        return {"wrong_rate": float(self.wrong_rate), "seed": int(self.seed), "domain_mistake": self.domain_mistake,
                "genplan_mistake": self.genplan_mistake}


class Skill(Protocol):
    """One kind of prompt the responder can answer (built with the :class:`OfflineSettings` to answer with)."""

    name: str

    def matches(self, prompt_text: str) -> bool:
        """Whether this skill answers this prompt."""
        ...

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        """The reply, derived from the prompt text (and the conversation it ends) only; randomness from ``rng``."""
        ...


def message_text(message: dict) -> str:
    """The text of a chat message whose content is a string or a list of OpenAI content parts."""
    content = message.get("content")
    if content is None:
        return ""
    if isinstance(content, str):
        return content
    parts = []
    for part in content:
        if isinstance(part, dict) and part.get("type") == "text":
            parts.append(str(part.get("text", "")))
        elif isinstance(part, str):
            parts.append(part)
    return "\n".join(parts)


def plain_conversation(conversation: list[dict]) -> list[dict]:
    """The conversation as ``{"role", "content"}`` messages whose content is plain text."""
    return [{"role": m.get("role"), "content": message_text(m)} for m in conversation]
