"""What the domain checker tells the LLM: each mistake named, with where it is and what is wrong.

The checks in :mod:`grail.domain.generation` decide whether a domain is rejected; this module
words the evidence so that a reader (a person, a language model, the offline responder) can act
on it: parse errors with line, column and the offending text and whether the parentheses
balance; predicates used but not declared, or with the wrong number of arguments; parameters of
undeclared types; actions no robot action corresponds to. It reads the domain text with its own
small s-expression reader, because the positions matter and the ``pddl`` library keeps none.
"""

from __future__ import annotations

import re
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
    named = declaration_errors(text)
    if named and not re.match(r"line \d+, column \d+", message):  # the parser gave no place: name it first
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
