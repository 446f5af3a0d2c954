"""A domain's rules (its actions) read from the PDDL text, and the domain with some of them removed.

Working on the text (not on a parsed object printed back) keeps everything else in the domain
exactly as written, so an ablated or pruned domain differs from the original only by the removed
``(:action ...)`` blocks.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable

from grail.errors import InputError
from grail.pddl.validate import _blank_comments, parse_domain_text

_ACTION = re.compile(r"\(\s*:action\s+([^\s()]+)", re.IGNORECASE)  # PDDL is case-insensitive


def _action_spans(domain_text: str) -> list[tuple[str, int, int]]:
    """(name, start, end) of every ``(:action ...)`` block, in order; names lower case."""
    clean = _blank_comments(domain_text)
    spans = []
    for match in _ACTION.finditer(clean):
        depth = 0
        for end in range(match.start(), len(clean)):
            depth += {"(": 1, ")": -1}.get(clean[end], 0)
            if depth == 0:
                spans.append((match.group(1).lower(), match.start(), end + 1))
                break
    return spans


def domain_rules(domain_text: str) -> list[str]:
    """The action names of a domain, in order; the domain must parse and name each action once.

    The ``pddl`` parser keeps only one of two actions with the same name, and Fast Downward
    takes the domain too, so a repeated name is caught here: which of the two a plan step or an
    ablation means would be a guess.
    """
    parse_domain_text(domain_text)
    names = [name for name, _, _ in _action_spans(domain_text)]
    repeated = sorted(name for name, count in Counter(names).items() if count > 1)
    if repeated:
        raise InputError(f"action name {repeated[0]!r} is defined {Counter(names)[repeated[0]]} times in the "
                         f"domain; each action needs its own name (actions: {', '.join(names)})")
    if not names:
        raise InputError("the domain has no (:action ...): there are no rules to analyse")
    return names


def without_rules(domain_text: str, rules: Iterable[str]) -> str:
    """The domain text with the named actions' blocks removed (a rule it lacks raises InputError)."""
    drop = {rule.lower() for rule in rules}
    spans = _action_spans(domain_text)
    missing = sorted(drop - {name for name, _, _ in spans})
    if missing:
        raise InputError(f"the domain has no action {missing[0]!r} (it has {', '.join(n for n, _, _ in spans)})")
    text = domain_text
    for name, start, end in reversed(spans):
        if name in drop:
            line_start = text.rfind("\n", 0, start) + 1
            if not text[line_start:start].strip():  # the block starts its line: drop the indentation too
                start = line_start
            text = text[:start] + text[end:]
    return text
