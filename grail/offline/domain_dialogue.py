"""The domain skill's dialogue: a domain request is answered by composing (:mod:`grail.offline.domain_skill`),
a repair request by repairing from the evidence (:mod:`grail.offline.domain_repair`).

Its own module so that neither of the two imports the other's caller.
"""

from __future__ import annotations

import numpy as np

from grail.offline.domain_repair import repair_domain
from grail.offline.domain_skill import (DomainPromptError, compose_domain, is_domain_request, is_repair_request,
                                        left_out_lines)
from grail.offline.settings import OfflineSettings, plain_conversation


def answer_domain_conversation(messages: list[dict], mistake: str) -> str:
    """Reply to a domain request (maybe with the mistake), or hand a repair request to the repair skill."""
    users = [m["content"] for m in messages if m.get("role") == "user"]
    request = next((u for u in users if is_domain_request(u)), None)
    if request is None:
        raise DomainPromptError("a repair request without the original domain request in the conversation")
    replies = [m["content"] for m in messages if m.get("role") == "assistant"]
    if replies and not is_domain_request(users[-1]):
        return repair_domain(request, replies[-1], users[-1])
    domain = compose_domain(request, mistake)
    if "(define" not in domain:
        return domain
    return f"Here is the PDDL domain.\n{left_out_lines(request)}\n```pddl\n{domain}```\n"


class DomainSkill:
    """Writes the PDDL domain a domain prompt describes, and answers its repair requests.

    The domain is composed from the stated symbols and predicates only; the repair answer
    recomposes it from the original request in the conversation.
    """

    name = "pddl_domain"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.domain_mistake

    def matches(self, prompt_text: str) -> bool:
        return is_domain_request(prompt_text) or is_repair_request(prompt_text)

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        return answer_domain_conversation(plain_conversation(conversation), self.mistake)
