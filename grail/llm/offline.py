"""The offline provider: a deterministic SCRIPTED RESPONDER that litellm reaches as ``grail-offline/...``.

It is NOT a language model. It derives every answer from the text of the prompt it receives
(for a candidate prompt: the velocity numbers written in it), never from knowledge of the
expected result: it cannot see the trajectory table, the commanded actions or any ground truth.
It exists so the whole pipeline, including litellm, the cache, retries and accounting, runs on a
machine with no LLM service, and so runs are reproducible.

How it is built:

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
import re
import threading
from dataclasses import dataclass
from typing import Any, Callable, Protocol

import litellm
import numpy as np
from litellm.llms.custom_llm import CustomLLM, CustomLLMError

from grail.errors import ConfigError
from grail.llm import domain_skill
from grail.llm.color_skill import InversionSkill
from grail.llm.domain_skill import DOMAIN_MISTAKES
from grail.llm.genplan_skill import GENPLAN_MISTAKES, GenplanSkill
from grail.trajectory import CHANNELS

PROVIDER = "grail-offline"
DEFAULT_MODEL = f"{PROVIDER}/scripted"
# Name of the per-call keyword the client passes through litellm (it arrives in optional_params)
# carrying the settings to answer with, so two clients with different settings can share one process.
SETTINGS_PARAM = "grail_offline"


class UnrecognisedPrompt(CustomLLMError):
    """No skill recognises the prompt. Status 422 makes litellm raise a (non-retryable) BadRequestError."""

    def __init__(self, message: str) -> None:
        super().__init__(status_code=422, message=message)


class SkillFailed(CustomLLMError):
    """A skill raised while answering. The responder is deterministic, so retrying cannot help:
    status 422 keeps litellm from reporting it as a (retryable) connection error."""

    def __init__(self, message: str) -> None:
        super().__init__(status_code=422, message=message)


@dataclass(frozen=True)
class OfflineSettings:
    """What changes the responder's answers (so it is also part of every cache key)."""

    wrong_rate: float = 0.1
    seed: int = 0
    domain_mistake: str = "none"  # the first PDDL domain of a conversation carries this mistake
    genplan_mistake: str = "none"  # the first generalized-planner program carries this mistake ("walk": each in turn)

    def __post_init__(self) -> None:
        if self.domain_mistake not in DOMAIN_MISTAKES:
            raise ConfigError(f"offline.domain_mistake={self.domain_mistake!r}: choose one of: {', '.join(DOMAIN_MISTAKES)}")
        if self.genplan_mistake not in GENPLAN_MISTAKES:
            raise ConfigError(f"offline.genplan_mistake={self.genplan_mistake!r}: choose one of: {', '.join(GENPLAN_MISTAKES)}")
        if isinstance(self.wrong_rate, bool) or not isinstance(self.wrong_rate, (int, float)):
            raise ConfigError(f"offline.wrong_rate must be a number in [0, 1], got {self.wrong_rate!r}")
        if not 0.0 <= float(self.wrong_rate) <= 1.0:
            raise ConfigError(f"offline.wrong_rate must be in [0, 1], got {self.wrong_rate!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ConfigError(f"offline.seed must be an integer, got {self.seed!r}")

    @classmethod
    def from_dict(cls, values: dict | None) -> "OfflineSettings":
        """Settings from a config mapping; an unknown key is an error, not silently ignored."""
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
    """One kind of prompt the responder can answer."""

    name: str

    def matches(self, prompt_text: str) -> bool:
        """Whether this skill answers this prompt."""
        ...

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        """The reply, derived from the prompt text (and the conversation it ends) only; randomness from ``rng``."""
        ...


# ---------------------------------------------------------------------------------------------
# Skill 1: action symbol candidates (the paper's Fig. 4A prompt)
# ---------------------------------------------------------------------------------------------

LINEAR_THRESHOLD = 0.05  # m/s: slower than this counts as not moving along that axis
ANGULAR_THRESHOLD = 0.05  # rad/s
STYLE_NOISE_RATE = 0.15  # share of replies with surface noise (capitals, quotes, a full stop), like real LLM output

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
# One pattern per channel, built from the channel descriptions the prompts are written with.
_CHANNEL_PATTERNS: dict[str, re.Pattern[str]] = {
    name: re.compile(re.escape(channel.description) + r"\s*[:=]\s*(" + _NUMBER + r")", re.IGNORECASE)
    for name, channel in CHANNELS.items()
}

# Synonyms per motion with weights: the first, most natural phrase is the clear favourite.
VOCABULARY: dict[str, tuple[tuple[str, float], ...]] = {
    "still": (("stand still", 6), ("stop", 1.5), ("stationary", 1.2), ("idle", 1), ("remain stationary", 1), ("no movement", 0.8)),
    "forward": (("move forward", 6), ("go forward", 1.5), ("drive forward", 1.5), ("forward", 1), ("move straight", 1), ("advance", 0.8)),
    "backward": (("move backward", 6), ("reverse", 2), ("back up", 1.5), ("drive backward", 1), ("go backward", 1)),
    "turn_left": (("turn left", 6), ("rotate left", 1.5), ("rotate counterclockwise", 1.2), ("spin left", 1), ("turning left", 1), ("pivot left", 1)),
    "turn_right": (("turn right", 6), ("rotate right", 1.5), ("rotate clockwise", 1.2), ("spin right", 1), ("turning right", 1), ("pivot right", 1)),
    "strafe_left": (("strafe left", 6), ("slide left", 2), ("move left", 1.5), ("sidestep left", 1), ("shift left", 1)),
    "strafe_right": (("strafe right", 6), ("slide right", 2), ("move right", 1.5), ("sidestep right", 1), ("shift right", 1)),
    "arc_forward_left": (("veer left", 5), ("curve left", 2), ("arc left", 1.5), ("forward left", 1)),
    "arc_forward_right": (("veer right", 5), ("curve right", 2), ("arc right", 1.5), ("forward right", 1)),
    "arc_backward_left": (("reverse left", 5), ("back up left", 1.5), ("reverse turning left", 1)),
    "arc_backward_right": (("reverse right", 5), ("back up right", 1.5), ("reverse turning right", 1)),
    "diagonal": (("move diagonally", 5), ("diagonal motion", 1.5), ("drift diagonally", 1)),
    "ascend": (("move up", 5), ("ascend", 2), ("rise", 1.5), ("go up", 1)),
    "descend": (("move down", 5), ("descend", 2), ("sink", 1), ("go down", 1)),
    "roll_left": (("roll left", 5), ("tilt left", 2), ("bank left", 1)),
    "roll_right": (("roll right", 5), ("tilt right", 2), ("bank right", 1)),
    "pitch_up": (("pitch up", 5), ("tilt backward", 2), ("nose up", 1)),
    "pitch_down": (("pitch down", 5), ("tilt forward", 2), ("nose down", 1)),
    "complex": (("complex maneuver", 4), ("move and turn", 2), ("maneuver", 2), ("combined motion", 1)),
}

# Plausible mistakes per motion (motion -> (wrong motion, weight)): mostly the opposite direction,
# sometimes a neighbouring motion (a slow turn read as moving forward, a crawl read as stopped).
CONFUSIONS: dict[str, tuple[tuple[str, float], ...]] = {
    "still": (("forward", 2), ("turn_left", 1), ("turn_right", 1)),
    "forward": (("still", 2), ("backward", 1), ("turn_left", 1), ("turn_right", 1)),
    "backward": (("forward", 3), ("still", 1)),
    "turn_left": (("turn_right", 4), ("forward", 2), ("still", 1)),
    "turn_right": (("turn_left", 4), ("forward", 2), ("still", 1)),
    "strafe_left": (("strafe_right", 3), ("turn_left", 2), ("forward", 1)),
    "strafe_right": (("strafe_left", 3), ("turn_right", 2), ("forward", 1)),
    "arc_forward_left": (("arc_forward_right", 3), ("turn_right", 1), ("backward", 1)),
    "arc_forward_right": (("arc_forward_left", 3), ("turn_left", 1), ("backward", 1)),
    "arc_backward_left": (("arc_backward_right", 3), ("forward", 1)),
    "arc_backward_right": (("arc_backward_left", 3), ("forward", 1)),
    "ascend": (("descend", 3), ("still", 1)),
    "descend": (("ascend", 3), ("still", 1)),
    "roll_left": (("roll_right", 3), ("turn_left", 1)),
    "roll_right": (("roll_left", 3), ("turn_right", 1)),
    "pitch_up": (("pitch_down", 3), ("still", 1)),
    "pitch_down": (("pitch_up", 3), ("still", 1)),
    "diagonal": (("turn_left", 1), ("turn_right", 1), ("still", 1)),
    "complex": (("forward", 1), ("still", 1)),
}


def parse_channels(prompt_text: str) -> dict[str, float]:
    """The channel readings written in the prompt, by channel name ("u", "wz", ...)."""
    readings: dict[str, float] = {}
    for name, pattern in _CHANNEL_PATTERNS.items():
        found = pattern.search(prompt_text)
        if found is not None:
            readings[name] = float(found.group(1))
    return readings


def classify_motion(readings: dict[str, float]) -> str:
    """The motion the readings describe (a key of :data:`VOCABULARY`).

    Body frame: x forward, y left, z up (right-handed). Positive rotation follows the right-hand
    rule, so wz > 0 turns left (counter-clockwise seen from above), wx > 0 rolls right (the right
    side dips), wy > 0 pitches the nose down.
    """
    moving: dict[str, float] = {}
    for name, value in readings.items():
        threshold = LINEAR_THRESHOLD if CHANNELS[name].kind == "linear" else ANGULAR_THRESHOLD
        if abs(value) > threshold:
            moving[name] = value
    if not moving:
        return "still"
    planar = {k: v for k, v in moving.items() if k in ("u", "v", "wz")}
    spatial = {k: v for k, v in moving.items() if k in ("w", "wx", "wy")}
    if spatial:
        if planar or len(spatial) > 1:
            return "complex"
        (name, value), = spatial.items()
        return {
            "w": ("ascend", "descend"),
            "wx": ("roll_right", "roll_left"),
            "wy": ("pitch_down", "pitch_up"),
        }[name][0 if value > 0 else 1]
    names = set(planar)
    if names == {"u"}:
        return "forward" if planar["u"] > 0 else "backward"
    if names == {"v"}:
        return "strafe_left" if planar["v"] > 0 else "strafe_right"
    if names == {"wz"}:
        return "turn_left" if planar["wz"] > 0 else "turn_right"
    if names == {"u", "wz"}:
        direction = "forward" if planar["u"] > 0 else "backward"
        side = "left" if planar["wz"] > 0 else "right"
        return f"arc_{direction}_{side}"
    if names == {"u", "v"}:
        return "diagonal"
    return "complex"


def _weighted_choice(options: tuple[tuple[str, float], ...], rng: np.random.Generator) -> str:
    """One option, drawn with probability proportional to its weight (one uniform draw)."""
    target = rng.random() * sum(w for _, w in options)
    for phrase, weight in options:
        target -= weight
        if target < 0:
            return phrase
    return options[-1][0]


def _style(phrase: str, rng: np.random.Generator) -> str:
    """Occasional surface noise real models produce (the paper's Fig. 4B shows quoted replies)."""
    if rng.random() >= STYLE_NOISE_RATE:
        return phrase
    form = int(rng.integers(4))
    if form == 0:
        return phrase[:1].upper() + phrase[1:]
    if form == 1:
        return phrase + "."
    if form == 2:
        return f'"{phrase}"'
    return phrase.title()


class CandidateSkill:
    """Names the motion in a candidate prompt: "Row r, Time t: Given: 1) x body axis linear velocity: ..."."""

    name = "candidate"

    def __init__(self, settings: OfflineSettings) -> None:
        self.wrong_rate = float(settings.wrong_rate)

    def matches(self, prompt_text: str) -> bool:
        lowered = prompt_text.lower()
        if "phrase" not in lowered or "action of the robot" not in lowered:
            return False
        return any(pattern.search(prompt_text) for pattern in _CHANNEL_PATTERNS.values())

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        motion = classify_motion(parse_channels(prompt_text))
        if rng.random() < self.wrong_rate:
            motion = _weighted_choice(CONFUSIONS[motion], rng)
        return _style(_weighted_choice(VOCABULARY[motion], rng), rng)


class DomainSkill:
    """Writes the PDDL domain a domain prompt describes, and answers its repair requests.

    See :mod:`grail.llm.domain_skill`: the domain is composed from the stated symbols and
    predicates only; the repair answer recomposes it from the original request in the conversation.
    """

    name = "pddl_domain"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.domain_mistake

    def matches(self, prompt_text: str) -> bool:
        return domain_skill.is_domain_request(prompt_text) or domain_skill.is_repair_request(prompt_text)

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        return domain_skill.answer_domain_conversation(
            [{"role": m.get("role"), "content": message_text(m)} for m in conversation], self.mistake)


# The registry, in dispatch order: the first skill whose matches() is true answers.
# To add a skill: write a class taking OfflineSettings, with name/matches/answer, and list it here.
SKILLS: list[Callable[[OfflineSettings], Skill]] = [
    CandidateSkill,
    DomainSkill,
    InversionSkill,
    GenplanSkill,
]


# ---------------------------------------------------------------------------------------------
# The responder (a litellm custom provider)
# ---------------------------------------------------------------------------------------------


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
        self.settings = OfflineSettings(wrong_rate=wrong_rate, seed=seed)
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


_register_lock = threading.Lock()
_priced_models: set[str] = set()


def _register_price(model: str) -> None:
    """Enter the model in litellm's price list at 0 USD.

    Without an entry litellm searches its whole price list on every reply (for the cost and its
    zero-cost diagnostic) and fails; with one the lookup is direct: about 0.5 ms less per call.
    """
    if model in _priced_models:
        return
    zero = {"input_cost_per_token": 0.0, "output_cost_per_token": 0.0, "cache_creation_input_token_cost": 0.0,
            "cache_read_input_token_cost": 0.0, "litellm_provider": PROVIDER, "mode": "chat"}
    litellm.register_model({model: dict(zero)})
    _priced_models.add(model)


def register(responder: OfflineResponder | None = None, model: str = DEFAULT_MODEL) -> OfflineResponder:
    """Make ``grail-offline/...`` models reach an OfflineResponder through litellm; idempotent.

    With no argument an already registered responder is kept (and returned); passing one installs
    it in place of any earlier ``grail-offline`` entry (tests use this to count calls). ``model``
    is also entered in litellm's price list at zero cost.
    """
    with _register_lock:
        entries = [e for e in litellm.custom_provider_map if e.get("provider") == PROVIDER]
        if responder is None and entries and isinstance(entries[0].get("custom_handler"), OfflineResponder):
            installed = entries[0]["custom_handler"]
        else:
            installed = responder or OfflineResponder()
            others = [e for e in litellm.custom_provider_map if e.get("provider") != PROVIDER]
            litellm.custom_provider_map = others + [{"provider": PROVIDER, "custom_handler": installed}]
        _register_price(model)
        return installed


def registered() -> OfflineResponder | None:
    """The responder litellm currently routes ``grail-offline`` to, if any."""
    for entry in litellm.custom_provider_map:
        if entry.get("provider") == PROVIDER and isinstance(entry.get("custom_handler"), OfflineResponder):
            return entry["custom_handler"]
    return None
