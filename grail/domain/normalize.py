"""Deterministic normalisation of a reply before its domain is checked: the slips a program fixes for free.

A round of repair costs a request to the LLM; some slips need none. Before the checker sees a
reply's domain, this takes the ``(define ...)`` form out of the fences and prose around it (the
last complete one when the reply holds several), turns CR LF into LF, drops invisible characters
(zero-width spaces, a byte-order mark, soft hyphens), writes Unicode spaces and dashes as their
ASCII ones, turns ``#`` comments into PDDL's ``;`` comments, gives the domain the name the problems
use, and declares the requirements its constructs plainly need. Every step is named, with where it
applied, so the attempt's record (``domain_attempts/``) shows what was changed; line numbers stay
those of the extracted domain, so the checker's positions still point into it. A character it
cannot stand in for (a letter outside ASCII, an arrow) is left for the checker to name.
``domain.normalize=false`` checks the extracted form as it is, to measure the loop without this.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from grail.domain.feedback import INVISIBLE, _define, balance, character_name, declared_requirements, line_col, \
    required
from grail.errors import PlanningError

_FENCED = re.compile(r"```[a-zA-Z]*[ \t]*\n(.*?)(?:```|\Z)", re.DOTALL)
_SPACES = frozenset("\u00a0\u1680\u2000\u2001\u2002\u2003\u2004\u2005\u2006\u2007\u2008\u2009\u200a\u202f\u205f\u3000")
_DOMAIN = re.compile(r"\(define\s*\(\s*domain\b", re.IGNORECASE)  # not an example problem's (define (problem
_DASHES = frozenset("\u2010\u2011\u2012\u2013\u2014\u2212")


@dataclass
class Normalized:
    """The domain text to check and each step that made it, in words (empty: the reply's text as it was)."""

    text: str
    steps: list[str] = field(default_factory=list)


def _defines(block: str) -> list[tuple[int, int]]:
    """(start, end) of each ``(define (domain`` form in a text. Its end is where its parentheses close,
    unless PDDL follows (a ')' too many closed it early): then the text's end, for the checker to name."""
    spans, start = [], _DOMAIN.search(block).start() if _DOMAIN.search(block) else -1
    while start >= 0:
        depth, end = 0, len(block)
        for index in range(start, len(block)):
            depth += {"(": 1, ")": -1}.get(block[index], 0)
            if depth == 0:
                end = index + 1
                break
        following = block[end:].split("(define", 1)[0]
        if "(" in following or ")" in following:
            end = len(block) if "(define" not in block[end:] else end + len(following)
        spans.append((start, end))
        following_domain = _DOMAIN.search(block, end)
        start = following_domain.start() if following_domain else -1
    return spans


def extract(reply: str) -> Normalized:
    """The reply's domain: the last complete ``(define ...)`` form in its code blocks (else in its text),
    without the prose around it."""
    blocks = _FENCED.findall(reply)
    candidates = [(i, block[s:e]) for i, block in enumerate(blocks or [reply]) for s, e in _defines(block)]
    if not candidates:
        raise PlanningError("the reply contains no PDDL domain (no '(define (domain ...)' form)")
    complete = [(i, text) for i, text in candidates if balance(text) is None]
    index, text = (complete or candidates)[-1]
    steps = []
    if blocks and len(blocks) > 1:
        which = f", the last complete one of {len(candidates)} domains" if len(candidates) > 1 else ""
        steps.append(f"took the domain from code block {index + 1} of {len(blocks)}{which}")
    elif not blocks:
        steps.append("took the (define ...) form from the reply, which has no code fence")
    before, after = (blocks[index] if blocks else reply).split(text, 1)
    if before.strip() or after.strip():
        steps.append("dropped the text around the (define ...) form inside its code block" if blocks else
                     "dropped the prose around it")
    return Normalized(text.strip(), steps)


def _characters(text: str, steps: list[str]) -> str:
    """Invisible characters dropped, Unicode spaces and dashes written in ASCII; each kind named with its first place."""
    out, seen = [], {}
    for offset, char in enumerate(text):
        if char in INVISIBLE or char in _SPACES or char in _DASHES:
            seen.setdefault(char, []).append(offset)
            out.append("" if char in INVISIBLE else " " if char in _SPACES else "-")
        else:
            out.append(char)
    for char, offsets in seen.items():
        line, column = line_col(text, offsets[0])
        what = "removed" if char in INVISIBLE else f"replaced by '{' ' if char in _SPACES else '-'}'"
        times = f" ({len(offsets)} times)" if len(offsets) > 1 else ""
        steps.append(f"{character_name(char)} {what}{times}, first at line {line}, column {column}")
    return "".join(out)


def _hash_comments(text: str, steps: list[str]) -> str:
    """``# ...`` outside ``;`` comments is a comment in the writer's mind: ``; ...`` in PDDL."""
    lines, changed = text.split("\n"), []
    for number, line in enumerate(lines):
        code = line.split(";", 1)[0]
        if "#" in code:
            cut = code.index("#")
            lines[number] = line[:cut] + ";" + line[cut + 1:]
            changed.append(number + 1)
    if changed:
        steps.append(f"turned the '#' comment(s) on line(s) {', '.join(map(str, changed))} into ';' comments")
    return "\n".join(lines)


def _domain_name(text: str, expected: str, steps: list[str]) -> str:
    define = _define(text)
    named = next((n for n in define.items[1:] if n.head == "domain"), None) if define else None
    if named is None or len(named.items) < 2 or not named.items[1].token or named.items[1].token.lower() == expected:
        return text
    token = named.items[1]
    steps.append(f"renamed the domain {token.token} to {expected}, the name the problems use")
    return text[:token.offset] + expected + text[token.offset + len(token.token or ""):]


def _requirements(text: str, steps: list[str]) -> str:
    declared = declared_requirements(text)
    missing = {r: use for r, use in required(text).items() if r not in declared}
    if not missing:
        return text
    uses = ", ".join(f"{r} ({construct} at line {line_col(text, offset)[0]})"
                     for r, (construct, offset) in missing.items())
    found = re.search(r"\(:requirements\b", text, re.IGNORECASE)
    if found:
        steps.append(f"declared the requirement(s) the domain uses: {uses}")
        return text[:found.end()] + " " + " ".join(missing) + text[found.end():]
    domain = re.search(r"\(domain\s+[^\s()]+\s*\)", text, re.IGNORECASE)
    if domain is None:
        return text
    steps.append(f"added (:requirements ...) with what the domain uses: {uses}")
    return text[:domain.end()] + f" (:requirements :strips {' '.join(missing)})" + text[domain.end():]


def normalize(reply: str, domain_name: str) -> Normalized:
    """The reply's domain, normalised (see the module docstring); PlanningError when it holds none."""
    steps = ["line endings CR LF written as LF"] if "\r" in reply else []
    found = extract(reply.replace("\r\n", "\n").replace("\r", "\n"))
    text = found.text
    steps += found.steps
    text = _characters(text, steps)
    text = _hash_comments(text, steps)
    if balance(text) is None:  # names and requirements are read from the expressions
        text = _domain_name(text, domain_name, steps)
        text = _requirements(text, steps)
    return Normalized(text, steps)
