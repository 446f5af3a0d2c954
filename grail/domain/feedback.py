"""What the domain checker tells the LLM: each mistake named, with where it is and what is wrong.

The checks in :mod:`grail.domain.generation` decide whether a domain is rejected; this module
words the evidence so that a reader (a person, a language model, the offline responder) can act
on it: parse errors with line, column and the offending text and whether the parentheses
balance; predicates used but not declared, or with the wrong number of arguments; parameters of
undeclared types; actions no robot action corresponds to. Where the checker can know the cause it
names the cause, not the symptom: a character outside ASCII by code point and position, a domain
named otherwise than the problems, an action defined twice, a construct used without the
requirement it needs, an argument whose type is not the one its predicate takes. It reads the
domain text with its own small s-expression reader, because the positions matter and the ``pddl``
library keeps none.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from typing import Sequence

_KEYWORDS = frozenset({"and", "or", "not", "when", "forall", "exists", "imply", "=", "increase", "decrease",
                       "assign", "scale-up", "scale-down"})


@dataclass(frozen=True)
class Node:
    """A parenthesised expression (``items``) or a token (``token``), at ``offset`` in the text."""

    offset: int
    token: str | None = None
    items: tuple["Node", ...] = ()

    @property
    def head(self) -> str | None:
        return self.items[0].token.lower() if self.items and self.items[0].token else None


def line_col(text: str, offset: int) -> tuple[int, int]:
    """1-based line and column of an offset."""
    before = text[:offset]
    return before.count("\n") + 1, offset - (before.rfind("\n") + 1) + 1


def where(text: str, offset: int) -> str:
    line, column = line_col(text, offset)
    source = text.splitlines()[line - 1].strip() if line <= len(text.splitlines()) else ""
    return f"line {line}, column {column} (in: {source[:80]})"


def _blank_comments(text: str) -> str:
    return re.sub(r";[^\n]*", lambda m: " " * len(m.group(0)), text)


def balance(text: str) -> str | None:
    """Whether the parentheses balance; if not, how, and where the first unmatched one is."""
    clean = _blank_comments(text)
    opened: list[int] = []
    for offset, char in enumerate(clean):
        if char == "(":
            opened.append(offset)
        elif char == ")":
            if not opened:
                extra = clean.count(")") - clean.count("(")
                return (f"The parentheses do not balance: {max(extra, 1)} ')' more than '('; the first ')' that "
                        f"closes nothing is at {where(text, offset)}.")
            opened.pop()
    if opened:
        return (f"The parentheses do not balance: {len(opened)} '(' never closed; the outermost one still open "
                f"starts at {where(text, opened[0])}.")
    return None


def read(text: str) -> list[Node]:
    """The top-level expressions of a balanced text (comments dropped)."""
    stack: list[tuple[int, list[Node]]] = [(0, [])]
    for found in re.finditer(r"\(|\)|[^\s()]+", _blank_comments(text)):
        token = found.group(0)
        if token == "(":
            stack.append((found.start(), []))
        elif token == ")" and len(stack) > 1:
            start, items = stack.pop()
            stack[-1][1].append(Node(start, items=tuple(items)))
        elif token != ")":
            stack[-1][1].append(Node(found.start(), token=token))
    while len(stack) > 1:  # unbalanced: close what is open (balance() reports it)
        start, items = stack.pop()
        stack[-1][1].append(Node(start, items=tuple(items)))
    return stack[0][1]


def typed_names(items: Sequence[Node]) -> list[tuple[str, str, int]]:
    """``?a ?b - t ?c`` -> [(?a, t, offset), (?b, t, offset), (?c, object, offset)] (lower case)."""
    out, pending, i = [], [], 0
    while i < len(items):
        item = items[i]
        if item.token == "-" and i + 1 < len(items):
            kind = items[i + 1].token.lower() if items[i + 1].token else "object"
            out += [(name, kind, offset) for name, offset in pending]
            pending, i = [], i + 2
            continue
        if item.token:
            pending.append((item.token.lower(), item.offset))
        i += 1
    return out + [(name, "object", offset) for name, offset in pending]


def _define(text: str) -> Node | None:
    return next((n for n in read(text) if n.head == "define"), None)


def _section(define: Node, key: str) -> list[Node]:
    return [n for n in define.items[1:] if n.head == key]


def _atoms(node: Node) -> list[Node]:
    """The predicate atoms in a condition or effect (quantifier variable lists skipped)."""
    if node.token is not None or not node.items:
        return []
    head = node.head
    if head in ("forall", "exists"):
        return [a for part in node.items[2:] for a in _atoms(part)]
    if head in _KEYWORDS:
        return [a for part in node.items[1:] for a in _atoms(part)]
    return [node]


def declaration_errors(text: str) -> list[str]:
    """Predicates used but not declared or with the wrong number of arguments; parameters of undeclared types.

    One sentence each, with line, column and the offending text; [] when the names are in order.
    """
    define = _define(text)
    if define is None:
        return []
    declared: dict[str, list[tuple[str, str, int]]] = {}
    for section in _section(define, ":predicates"):
        for predicate in section.items[1:]:
            if predicate.items and predicate.items[0].token:
                declared[predicate.items[0].token.lower()] = typed_names(predicate.items[1:])
    types = {name for section in _section(define, ":types") for name, _, _ in typed_names(section.items[1:])}
    types |= {kind for section in _section(define, ":types") for _, kind, _ in typed_names(section.items[1:])}
    types.add("object")
    errors: list[str] = []
    typed_text = bool(_section(define, ":types")) or ":typing" in text.lower()
    typed_uses: list[tuple[str, int, str]] = []  # (type, offset, what has it)
    for section in _section(define, ":constants"):
        typed_uses += [(kind, offset, f"constant {name}") for name, kind, offset in typed_names(section.items[1:])]
    for section in _section(define, ":predicates"):
        for predicate in section.items[1:]:
            typed_uses += [(kind, offset, f"{name} of predicate {predicate.head}")
                           for name, kind, offset in typed_names(predicate.items[1:])]
    for action in _section(define, ":action"):
        name = action.items[1].token if len(action.items) > 1 and action.items[1].token else "?"
        fields = {action.items[i].token.lower(): action.items[i + 1] for i in range(2, len(action.items) - 1)
                  if action.items[i].token and action.items[i].token.startswith(":")}
        parameters = fields[":parameters"].items if ":parameters" in fields else ()
        typed_uses += [(kind, offset, f"parameter {variable} of action {name}")
                       for variable, kind, offset in typed_names(parameters)]
        for key in (":precondition", ":effect"):
            for atom in _atoms(fields[key]) if key in fields else []:
                predicate, arguments = atom.head or "", [i.token or "(...)" for i in atom.items[1:]]
                used = "(" + " ".join([predicate, *arguments]) + ")"
                if predicate not in declared:
                    errors.append(f"predicate {predicate} is not declared in (:predicates ...); action {name} uses "
                                  f"it as {used}, with {len(arguments)} argument(s), at {where(text, atom.offset)}.")
                elif len(arguments) != len(declared[predicate]):
                    signature = " ".join(f"{v} - {t}" for v, t, _ in declared[predicate])
                    errors.append(f"action {name} uses {used} with {len(arguments)} argument(s); {predicate} is "
                                  f"declared with {len(declared[predicate])}: ({predicate} {signature}), at "
                                  f"{where(text, atom.offset)}.")
    if typed_text:
        known = ", ".join(sorted(types - {"object"})) or "none: the domain has no (:types ...)"
        for kind in dict.fromkeys(k for k, _, _ in typed_uses if k not in types):
            uses = [(offset, who) for k, offset, who in typed_uses if k == kind]
            more = f", and {len(uses) - 1} more" if len(uses) > 1 else ""
            errors.insert(0, f"the type {kind} (of {uses[0][1]}{more}) is not declared (declared types: {known}), "
                             f"at {where(text, uses[0][0])}.")
    seen: list[str] = []
    return [e for e in errors if not (e in seen or seen.append(e))]


def parse_feedback(text: str, parser_message: str) -> str:
    """The parser's failure, with line, column and offending text, and what else is known about the text."""
    message = re.sub(r"\{([^{}]*)\}", lambda m: "{" + ", ".join(sorted(m.group(1).split(", "))) + "}",
                     parser_message.removeprefix("PDDL domain does not parse: "))  # a set's order varies by run
    unbalanced = balance(text)
    if unbalanced:
        return f"The domain does not parse: {message}\n{unbalanced}"
    keywords = keyword_errors(text)
    named = keywords + declaration_errors(text)
    if "requirement" in message.lower():  # which construct needs it, and where
        named = requirement_errors(text) + named
    if keywords or named and not re.match(r"line \d+, column \d+", message):  # the cause (or a place) first
        return "\n".join([f"The domain does not parse: {named[0]}", *named[1:], f"(the parser: {message})"])
    quoted = re.search(r"'([^'\s]+)'", message)
    token = re.search(r"(?<![\w?-])" + re.escape(quoted.group(1)) + r"(?![\w-])", text) if quoted else None
    if token and not re.match(r"line \d+, column \d+", message):
        message = f"{message.rstrip('.')}, at {where(text, token.start())}."
    return "\n".join([f"The domain does not parse: {message}", *named])


def action_names(text: str) -> list[str]:
    define = _define(text)
    return [a.items[1].token for a in _section(define, ":action")
            if len(a.items) > 1 and a.items[1].token] if define else []


# -- causes the checker can name before any planner runs ------------------------------------------

INVISIBLE = frozenset("\u200b\u200c\u200d\u2060\ufeff\u00ad")  # zero-width and soft-hyphen characters
_MAX_CHARACTERS = 5


def character_name(char: str) -> str:
    """``U+00A0 NO-BREAK SPACE`` (the code point and its Unicode name)."""
    return f"U+{ord(char):04X} {unicodedata.name(char, 'unnamed character')}"


def character_errors(text: str) -> list[str]:
    """Characters outside ASCII outside comments (Fast Downward refuses them; an invisible one breaks a
    name), each by code point, name and position, the line shown with it spelled out."""
    clean = _blank_comments(text)
    found = [(offset, char) for offset, char in enumerate(clean) if ord(char) > 127]
    errors = []
    for offset, char in found[:_MAX_CHARACTERS]:
        line, column = line_col(text, offset)
        source = text.splitlines()[line - 1]
        shown = "".join(f"<{character_name(c).split(' ', 1)[0]}>" if ord(c) > 127 else c for c in source).strip()
        kind = "an invisible character" if char in INVISIBLE else "a character outside ASCII"
        errors.append(f"line {line}, column {column}: {character_name(char)}, {kind} (PDDL is plain ASCII; Fast "
                      f"Downward refuses the domain), in: {shown[:100]}")
    if len(found) > _MAX_CHARACTERS:
        errors.append(f"... and {len(found) - _MAX_CHARACTERS} more characters outside ASCII.")
    return errors


def domain_name_error(text: str, expected: str) -> str | None:
    """The domain's name when it is not the one the problems are written for (every problem is refused)."""
    define = _define(text)
    named = next((n for n in define.items[1:] if n.head == "domain"), None) if define else None
    if named is None or len(named.items) < 2 or not named.items[1].token:
        return None
    name = named.items[1].token
    if name.lower() == expected.lower():
        return None
    return (f"the domain is named {name}, but the problems are written for the domain {expected} (their "
            f"(:domain {expected})), so Fast Downward refuses every problem: write (define (domain {expected}) ...), "
            f"at {where(text, named.items[1].offset)}.")


def duplicate_errors(text: str) -> list[str]:
    """Actions (and predicates) defined more than once: a planner keeps one of them, silently."""
    define = _define(text)
    if define is None:
        return []
    places: dict[tuple[str, str], list[int]] = {}
    for action in _section(define, ":action"):
        if len(action.items) > 1 and action.items[1].token:
            places.setdefault(("action", action.items[1].token.lower()), []).append(action.offset)
    for section in _section(define, ":predicates"):
        for predicate in section.items[1:]:
            if predicate.head:
                places.setdefault(("predicate", predicate.head), []).append(predicate.offset)
    errors = []
    for (kind, name), offsets in places.items():
        if len(offsets) > 1:
            at = " and ".join(f"line {line_col(text, o)[0]}, column {line_col(text, o)[1]}" for o in offsets)
            errors.append(f"the {kind} {name} is defined {len(offsets)} times ({at}); a planner keeps only one of "
                          f"them: give each {kind} its own name, or remove the copy.")
    return errors


# What a construct needs declared, and what each umbrella requirement grants.
_GRANTS = {":adl": {":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
                    ":existential-preconditions", ":universal-preconditions", ":conditional-effects"},
           ":quantified-preconditions": {":existential-preconditions", ":universal-preconditions"},
           ":fluents": {":numeric-fluents", ":object-fluents"}}
_CONDITION_NEEDS = {"not": ":negative-preconditions", "or": ":disjunctive-preconditions",
                    "imply": ":disjunctive-preconditions", "exists": ":existential-preconditions",
                    "forall": ":universal-preconditions", "=": ":equality"}
_EFFECT_NEEDS = {"when": ":conditional-effects", "forall": ":conditional-effects", "increase": ":action-costs"}


def declared_requirements(text: str) -> set[str]:
    """The requirements the domain declares, umbrella ones expanded."""
    define = _define(text)
    declared = {item.token.lower() for section in (_section(define, ":requirements") if define else [])
                for item in section.items[1:] if item.token}
    for umbrella, granted in _GRANTS.items():
        if umbrella in declared:
            declared |= granted
    return declared


def _uses(node: Node, needs: dict[str, str], condition: bool) -> list[tuple[str, str, int]]:
    """(requirement, construct, offset) for each construct in a condition or effect."""
    if node.token is not None or not node.items:
        return []
    head, found = node.head, []
    if head in needs and not (head == "not" and not condition):  # (not ...) in an effect is a plain delete
        found.append((needs[head], head, node.offset))
    if head == "when" and len(node.items) == 3:
        return found + _uses(node.items[1], _CONDITION_NEEDS, True) + _uses(node.items[2], needs, condition)
    parts = node.items[2:] if head in ("forall", "exists") else node.items[1:]
    return found + [use for part in parts for use in _uses(part, needs, condition)]


def required(text: str) -> dict[str, tuple[str, int]]:
    """Each requirement the domain's constructs need, with the first construct that needs it and its offset."""
    define = _define(text)
    if define is None:
        return {}
    uses: list[tuple[str, str, int]] = []
    if _section(define, ":types") or re.search(r"\s-\s", _blank_comments(text)):
        typed = (_section(define, ":types") or [define])[0]
        uses.append((":typing", "- type", typed.offset))
    for action in _section(define, ":action"):
        fields = _fields(action)
        if ":precondition" in fields:
            uses += _uses(fields[":precondition"], _CONDITION_NEEDS, True)
        if ":effect" in fields:
            uses += _uses(fields[":effect"], _EFFECT_NEEDS, False)
    for rule in _section(define, ":derived"):
        uses.append((":derived-predicates", ":derived", rule.offset))
    first: dict[str, tuple[str, int]] = {}
    for requirement, construct, offset in uses:
        first.setdefault(requirement, (construct, offset))
    return first


def requirement_errors(text: str) -> list[str]:
    """A construct used without the requirement it needs declared (planners other than Fast Downward refuse it)."""
    declared = declared_requirements(text)
    if ":action-costs" not in declared and ":numeric-fluents" in declared:
        declared.add(":action-costs")
    return [f"the domain uses ({construct} ...), which needs the requirement {requirement}, but its (:requirements "
            f"...) does not declare it: add {requirement}, at {where(text, offset)}."
            for requirement, (construct, offset) in required(text).items() if requirement not in declared]


def _fields(action: Node) -> dict[str, Node]:
    return {action.items[i].token.lower(): action.items[i + 1] for i in range(2, len(action.items) - 1)
            if action.items[i].token and action.items[i].token.startswith(":")}


def _typed_atoms(node: Node, scope: dict[str, str]) -> list[tuple[Node, dict[str, str]]]:
    """The atoms of a condition or effect, each with the types of the variables in scope there."""
    if node.token is not None or not node.items:
        return []
    head = node.head
    if head in ("forall", "exists") and len(node.items) > 2:
        inner = {**scope, **{name: kind for name, kind, _ in typed_names(node.items[1].items)}}
        return [a for part in node.items[2:] for a in _typed_atoms(part, inner)]
    if head in _KEYWORDS:
        return [a for part in node.items[1:] for a in _typed_atoms(part, scope)]
    return [(node, scope)]


def type_errors(text: str) -> list[str]:
    """Arguments whose type is not (a subtype of) the one their predicate takes there, each by name: such
    an atom never holds, so an action that needs it never applies. Typed domains only."""
    define = _define(text)
    if define is None or not _section(define, ":types"):
        return []
    parent = {name: kind for section in _section(define, ":types") for name, kind, _ in typed_names(section.items[1:])}

    def fits(kind: str, wanted: str) -> bool:
        seen = set()
        while kind not in seen:
            if kind == wanted or wanted == "object":
                return True
            seen.add(kind)
            kind = parent.get(kind, "object")
        return False

    signature = {p.head: [(v, k) for v, k, _ in typed_names(p.items[1:])]
                 for section in _section(define, ":predicates") for p in section.items[1:] if p.head}
    constants = {name: kind for section in _section(define, ":constants")
                 for name, kind, _ in typed_names(section.items[1:])}
    errors: list[str] = []
    untyped: dict[str, tuple[list[str], str]] = {}  # type -> (constants without a type given as one, first use)
    for action in _section(define, ":action"):
        name = action.items[1].token if len(action.items) > 1 and action.items[1].token else "?"
        fields = _fields(action)
        scope = {v: k for v, k, _ in typed_names(fields[":parameters"].items)} if ":parameters" in fields else {}
        for key in (":precondition", ":effect"):
            for atom, names in _typed_atoms(fields[key], scope) if key in fields else []:
                wanted = signature.get(atom.head or "")
                arguments = [item.token.lower() if item.token else "" for item in atom.items[1:]]
                if wanted is None or len(wanted) != len(arguments):
                    continue  # (undeclared or of the wrong arity: declaration_errors names it)
                for number, (argument, (_, kind)) in enumerate(zip(arguments, wanted), start=1):
                    have = names.get(argument) if argument.startswith("?") else constants.get(argument)
                    if have is None or fits(have, kind) or have == "object" and argument.startswith("?"):
                        continue  # (a variable without a type may be bound to anything)
                    used = "(" + " ".join([atom.head or "", *arguments]) + ")"
                    declared = "(" + " ".join([atom.head or "", *(f"{v} - {k}" for v, k in wanted)]) + ")"
                    at = where(text, atom.items[number].offset)
                    if not argument.startswith("?") and have == "object":
                        listed, _ = untyped.setdefault(kind, ([], f"action {name} uses {used}, and {declared} takes "
                                                                 f"a {kind} there, at {at}"))
                        listed += [] if argument in listed else [argument]
                        continue
                    what = f"the {'parameter' if argument in scope else 'variable'} {argument}" \
                        if argument.startswith("?") else f"the constant {argument}"
                    errors.append(f"action {name} uses {used}: argument {number}, {what}, is of type {have}, but "
                                  f"{atom.head} takes a {kind} there, as declared {declared}: the atom never holds; "
                                  f"put each argument where its type is, as the predicate is declared; at {at}.")
    return [f"the constant(s) {' '.join(listed)} are declared without a type in a typed domain, so they are objects, "
            f"and an object is not a {kind}: every atom that gives one where a {kind} is taken never holds (e.g. "
            f"{first}); declare (:constants {' '.join(listed)} - {kind})."
            for kind, (listed, first) in untyped.items()] + errors


_ACTION_KEYS = (":parameters", ":precondition", ":effect")


def keyword_errors(text: str) -> list[str]:
    """A key in an action that PDDL does not have (``:effects``, ``:pre``), named with the one it stands for."""
    define = _define(text)
    errors = []
    for action in _section(define, ":action") if define else []:
        name = action.items[1].token if len(action.items) > 1 and action.items[1].token else "?"
        for item in action.items[2:]:
            key = (item.token or "").lower()
            if key.startswith(":") and key not in _ACTION_KEYS:
                near = next((k for k in _ACTION_KEYS if k.startswith(key[:4])), None)
                meant = f"; it stands for {near}" if near else ""
                errors.append(f"action {name} has the key {item.token}, which PDDL actions do not have (they have "
                              f"{', '.join(_ACTION_KEYS)}){meant}, at {where(text, item.offset)}.")
    return errors


def _required_atoms(node: Node) -> list[Node]:
    """The atoms a condition needs true whatever else holds: its conjuncts, not what is under not/or/imply."""
    if node.token is not None or not node.items:
        return []
    if node.head == "and":
        return [a for part in node.items[1:] for a in _required_atoms(part)]
    return [node] if node.head not in _KEYWORDS else []


def never_true_errors(text: str, problem_text: str) -> list[str]:
    """Predicates an action's precondition needs that never hold: no problem states one (``problem_text``
    is one of them) and no action makes one true, and they are not derived; such an action never applies."""
    define = _define(text)
    if define is None:
        return []
    stated = set(re.findall(r"\(\s*([^\s()]+)", problem_text.split("(:init", 1)[-1].split("(:goal", 1)[0]))
    derived = {rule.items[1].head for rule in _section(define, ":derived") if len(rule.items) > 1}
    made = {atom.head for action in _section(define, ":action") if ":effect" in _fields(action)
            for atom in _atoms(_fields(action)[":effect"])}
    declared = {p.head for section in _section(define, ":predicates") for p in section.items[1:] if p.head}
    errors, named = [], set()
    for action in _section(define, ":action"):
        name = action.items[1].token if len(action.items) > 1 and action.items[1].token else "?"
        precondition = _fields(action).get(":precondition")
        for atom in _required_atoms(precondition) if precondition is not None else []:
            predicate = atom.head or ""
            if predicate in stated | derived | made | {"="} or predicate not in declared or (name, predicate) in named:
                continue  # (an undeclared one is named as such: declaration_errors)
            named.add((name, predicate))
            errors.append(f"action {name} needs ({' '.join(i.token or '(...)' for i in atom.items)}), but no problem "
                          f"states a {predicate} fact and no action makes one true, so {name} never applies; the "
                          f"problems state only {', '.join(sorted(stated - {'and', 'not'}))}: use those, at "
                          f"{where(text, atom.offset)}.")
    return errors
