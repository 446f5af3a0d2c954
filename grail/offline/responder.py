"""The offline provider: a deterministic SCRIPTED RESPONDER that litellm reaches as ``grail-offline/...``.

It is NOT a language model. It derives every answer from the text of the prompt it receives
(for a candidate prompt: the velocity numbers written in it), never from knowledge of the
expected result: it cannot see the trajectory table, the commanded actions or any ground truth.
It exists so the whole pipeline, including litellm, the cache, retries and accounting, runs on a
machine with no LLM service, and so runs are reproducible.

How it is built (the litellm registration is in :mod:`grail.offline.provider`):

- A small explicit registry of *skills* (:data:`SKILLS`). A skill has ``matches(prompt_text)`` and
  ``answer(prompt_text, rng)``; the responder gives the last user message to the first skill
  that matches. Later stages add their skills (PDDL domain, repair, planner code) by writing a
  class and adding it to :data:`SKILLS`.
- Each answer is drawn with a numpy Generator seeded by sha256 of (responder seed, sample index,
  prompt text): the same prompt always gets the same answer, a changed number usually changes it.
- A prompt no skill recognises gets :class:`UnrecognisedPrompt`, a reply-level error that litellm
  surfaces as a BadRequestError (not retried, never cached).
- Replies carry a usage block whose token counts are whitespace-separated word counts (a simple
  deterministic stand-in for a tokenizer), and a response cost of 0.
"""

from __future__ import annotations

import hashlib
import threading
from typing import Any, Callable

import litellm
import numpy as np
from litellm.llms.custom_llm import CustomLLM, CustomLLMError

from grail.offline.candidate_skill import CandidateSkill
from grail.offline.color_skill import InversionSkill
from grail.offline.domain_dialogue import DomainSkill
from grail.offline.genplan_skill import GenplanSkill
from grail.offline.settings import DEFAULT_MODEL, PROVIDER, SETTINGS_PARAM, OfflineSettings, Skill, message_text  # noqa: F401




class UnrecognisedPrompt(CustomLLMError):
    """No skill recognises the prompt. Status 422 makes litellm raise a (non-retryable) BadRequestError."""

    def __init__(self, message: str) -> None:
        super().__init__(status_code=422, message=message)


class SkillFailed(CustomLLMError):
    """A skill raised while answering. The responder is deterministic, so retrying cannot help:
    status 422 keeps litellm from reporting it as a (retryable) connection error."""

    def __init__(self, message: str) -> None:
        super().__init__(status_code=422, message=message)


# The registry, in dispatch order: the first skill whose matches() is true answers.
# To add a skill: write a class taking OfflineSettings, with name/matches/answer, and list it here.
SKILLS: list[Callable[[OfflineSettings], Skill]] = [
    CandidateSkill,
    DomainSkill,
    InversionSkill,
    GenplanSkill,
]


def prompt_rng(prompt_text: str, seed: int, sample_index: int = 0) -> np.random.Generator:
    """A Generator seeded by sha256 of (seed, sample index, prompt): stable across processes."""
    digest = hashlib.sha256(f"{seed}\x1f{sample_index}\x1f{prompt_text}".encode("utf-8")).digest()
    return np.random.default_rng(int.from_bytes(digest, "big"))


def _word_count(text: str) -> int:
    return len(text.split())


class OfflineResponder(CustomLLM):
    """Deterministic scripted responder registered with litellm as provider ``grail-offline``.

    It is NOT a language model: every answer is derived from the text of the prompt it receives,
    never from knowledge of the expected result. ``wrong_rate`` is the probability of a plausible
    wrong answer (noise for clustering and VSMA to remove); ``seed`` changes every draw.
    Per-call settings passed by the client (keyword ``grail_offline``) override these defaults.
    ``calls`` counts the prompts it has answered or refused, so tests can see whether it was reached.
    """

    def __init__(self, wrong_rate: float = 0.1, seed: int = 0) -> None:
        super().__init__()
        self.settings = OfflineSettings(wrong_rate=wrong_rate, seed=seed, domain_mistake="none", genplan_mistake="none")
        self.calls = 0
        self._lock = threading.Lock()
        self._skills: dict[OfflineSettings, list[Skill]] = {}

    def skills_for(self, settings: OfflineSettings) -> list[Skill]:
        """The registered skills built for these settings (built once per settings)."""
        with self._lock:
            if settings not in self._skills:
                self._skills[settings] = [factory(settings) for factory in SKILLS]
            return self._skills[settings]

    def respond(self, messages: list[dict], settings: OfflineSettings | None = None, sample_index: int = 0) -> str:
        """The answer to a conversation: dispatched on its last user message."""
        with self._lock:
            self.calls += 1
        settings = settings or self.settings
        user_texts = [message_text(m) for m in messages if m.get("role") == "user"]
        if not user_texts:
            raise UnrecognisedPrompt(f"{PROVIDER}: the conversation has no user message")
        prompt_text = user_texts[-1]
        for skill in self.skills_for(settings):
            if skill.matches(prompt_text):
                try:
                    return skill.answer(prompt_text, prompt_rng(prompt_text, settings.seed, sample_index), messages)
                except Exception as exc:  # noqa: BLE001  # a skill bug: deterministic, so report it, never retry
                    raise SkillFailed(f"{PROVIDER}: skill {skill.name!r} failed: {type(exc).__name__}: {exc}") from exc
        names = ", ".join(getattr(factory, "name", repr(factory)) for factory in SKILLS)
        start = " ".join(prompt_text.split())[:60]
        raise UnrecognisedPrompt(f"{PROVIDER}: no skill recognises this prompt (skills: {names}); it starts {start!r}")

    def _reply(self, model: str, messages: list[dict], optional_params: dict | None) -> litellm.ModelResponse:
        params = optional_params or {}
        overrides = dict(params.get(SETTINGS_PARAM) or {})
        sample_index = int(overrides.pop("sample_index", 0))
        settings = OfflineSettings.from_dict({**self.settings.as_dict(), **overrides})
        text = self.respond(messages, settings, sample_index)
        prompt_tokens = sum(_word_count(message_text(m)) for m in messages)
        completion_tokens = _word_count(text)
        response = litellm.ModelResponse(
            choices=[{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}],
            model=model,
            usage={"prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens, "total_tokens": prompt_tokens + completion_tokens},
        )
        # Stamped so litellm does not look the model up in its price list (a free answer; also faster).
        response._hidden_params["response_cost"] = 0.0
        return response

    def completion(self, model: str, messages: list, *args: Any, **kwargs: Any) -> litellm.ModelResponse:
        """litellm's sync entry point for ``litellm.completion(model="grail-offline/...")``."""
        return self._reply(model, messages, kwargs.get("optional_params"))

    async def acompletion(self, model: str, messages: list, *args: Any, **kwargs: Any) -> litellm.ModelResponse:
        """litellm's async entry point; the work is a few microseconds of parsing, so no awaiting."""
        return self._reply(model, messages, kwargs.get("optional_params"))

    def __repr__(self) -> str:
        return f"OfflineResponder(wrong_rate={self.settings.wrong_rate}, seed={self.settings.seed})"
