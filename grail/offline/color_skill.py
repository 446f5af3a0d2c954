"""Offline responder skill for the paper's inversion prompt (NOT a language model).

"Give me the same domain with only a single difference. Invert the meaning of black and white."
The responder reads the two words from the prompt, finds the last PDDL domain earlier in the
conversation (its own reply, or one the user pasted) and exchanges the two words wherever the
domain uses them as names, except in the ``(:predicates ...)`` declarations, which list both
either way. Nothing else is touched, so the reply is the same domain with that single difference.
It knows nothing about mazes or colours: any two names can be inverted this way.
"""

from __future__ import annotations

import re

from grail.offline.domain_repair import previous_domain
from grail.offline.domain_skill import DomainPromptError
from grail.offline.settings import plain_conversation

_INVERT = re.compile(r"invert the meaning of ([A-Za-z][\w-]*) and ([A-Za-z][\w-]*)", re.IGNORECASE)


def is_inversion_request(text: str) -> bool:
    return "same domain" in text.lower() and _INVERT.search(text) is not None


def _block_span(text: str, keyword: str) -> tuple[int, int]:
    """Start and end of the parenthesised ``(keyword ...)`` form; (0, 0) when there is none."""
    match = re.search(r"\(\s*" + re.escape(keyword) + r"\b", text, re.IGNORECASE)
    if match is None:
        return 0, 0
    depth = 0
    for i in range(match.start(), len(text)):
        depth += {"(": 1, ")": -1}.get(text[i], 0)
        if depth == 0:
            return match.start(), i + 1
    return match.start(), len(text)


def invert_names(domain_text: str, first: str, second: str) -> str:
    """The domain with the names ``first`` and ``second`` exchanged outside its predicate declarations."""
    pattern = re.compile(r"(?<![\w?-])(" + re.escape(first) + "|" + re.escape(second) + r")(?![\w-])", re.IGNORECASE)
    swap = {first.lower(): second.lower(), second.lower(): first.lower()}
    start, end = _block_span(domain_text, ":predicates")
    head, declarations, tail = domain_text[:start], domain_text[start:end], domain_text[end:]
    if not pattern.search(head + " " + tail):
        raise DomainPromptError(f"the domain does not use {first!r} or {second!r} outside its declarations")

    def exchange(part: str) -> str:
        return pattern.sub(lambda m: swap[m.group(1).lower()], part)

    return exchange(head) + declarations + exchange(tail)


def answer_inversion(prompt_text: str, conversation: list[dict]) -> str:
    """The reply to an inversion request: the conversation's last domain with the two names exchanged."""
    first, second = _INVERT.search(prompt_text).groups()  # type: ignore[union-attr]  # matches() checked it
    for message in reversed(conversation[:-1]):
        domain = previous_domain(str(message.get("content") or ""))
        if domain is None:
            continue
        inverted = invert_names(domain, first, second)
        return f"Here is the same domain with {first} and {second} inverted.\n\n```pddl\n{inverted}\n```\n"
    raise DomainPromptError("an inversion request without a PDDL domain earlier in the conversation")


class InversionSkill:
    """Answers "... same domain ... Invert the meaning of A and B" by editing the domain it was given."""

    name = "pddl_inversion"

    def __init__(self, settings: object) -> None:
        self.settings = settings  # nothing in the answer depends on them: the edit is deterministic

    def matches(self, prompt_text: str) -> bool:
        return is_inversion_request(prompt_text)

    def answer(self, prompt_text: str, rng: object, conversation: list[dict]) -> str:
        return answer_inversion(prompt_text, plain_conversation(conversation))
