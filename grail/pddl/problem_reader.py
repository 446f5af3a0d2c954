"""A fast reader for plain PDDL problems, building the same ``pddl`` objects as the lark parser.

Why: the ``pddl`` library's lark parser takes ~40 ms for a 10x10 maze problem, more than Fast
Downward's translation of it, and the domain stage parses every problem it validates. Most
problems are plain: ``(:requirements ...)``, ``(:objects ...)`` with single types, ``(:init
...)`` of atoms and negated atoms, a ``(:goal ...)`` of atoms under ``and``/``not``. For those,
this module builds the :class:`pddl.core.Problem` the lark parser and ``pddl``'s problem
transformer would build (the same constructors, called with the same arguments, in the same
order). Anything else (``either``, numbers, ``=``, ``or``, quantifiers, metrics, a name that is a
grammar keyword, a token that is not a NAME, a section out of place) returns None, and the
caller parses with lark, which then also gives its usual error for a problem that is wrong.
tests/test_problem_reader.py proves the two equal on every problem the tests use and on
generated mazes.
"""

from __future__ import annotations

import re
from functools import lru_cache
from collections.abc import Set as AbstractSet
from typing import Any

from pddl.core import Problem
from pddl.helpers.base import ensure_set
from pddl.logic.base import And, Formula, Not
from pddl.logic.predicates import Predicate
from pddl.logic.terms import Constant
from pddl.parser import GRAMMAR_FILE
from pddl.parser.symbols import ALL_SYMBOLS
from pddl.requirements import Requirements

_COMMENT = re.compile(r";[^\n]*")
_NAME = re.compile(r"[a-zA-Z][a-zA-Z0-9\-_]*")  # the grammar's NAME terminal
# The grammar's string terminals ("and", "either", ":strips", ...): a NAME equal to one of them
# is lexed as that keyword by lark (and refused by pddl's name checks), so such a name is left to lark.
_KEYWORDS = frozenset(re.findall(r'"([^"]+)"', GRAMMAR_FILE.read_text())) | ALL_SYMBOLS  # and pddl's own
_REQUIREMENTS = {":" + r.value: r for r in Requirements if ":" + r.value in _KEYWORDS}


class _NotPlain(Exception):
    """The text is outside the plain subset: the lark parser reads it."""


def read_plain_problem(text: str) -> PlainProblem | None:
    """The problem of a plain (lower-case) PDDL text, as the lark parser builds it; None when not plain."""
    try:
        tree = _nested(text)
        return _problem(tree)
    except _NotPlain:
        return None
    except Exception:  # noqa: BLE001 - e.g. a duplicate object: lark then raises its own error for it
        return None


def _nested(text: str) -> list:
    """The text as nested lists of tokens (exactly one top-level list)."""
    if ";" in text:
        text = _COMMENT.sub("", text)
    stack: list[list] = [[]]
    top = stack[0]
    for token in text.replace("(", " ( ").replace(")", " ) ").split():
        if token == "(":
            top = []
            stack.append(top)
        elif token == ")":
            if len(stack) == 1:
                raise _NotPlain
            done = stack.pop()
            top = stack[-1]
            top.append(done)
        else:
            top.append(token)
    if len(stack) != 1 or len(top) != 1 or not isinstance(top[0], list):
        raise _NotPlain
    return top[0]


def _name(token: Any) -> str:
    if not (isinstance(token, str) and _is_plain_name(token)):
        raise _NotPlain
    return token


@lru_cache(maxsize=8192)
def _is_plain_name(token: str) -> bool:
    return token not in _KEYWORDS and _NAME.fullmatch(token) is not None


def _head(item: Any, keyword: str) -> list:
    if not isinstance(item, list) or not item or item[0] != keyword:
        raise _NotPlain
    return item[1:]


class PlainProblem(Problem):
    """A :class:`pddl.core.Problem` read by this module: its objects and initial atoms as plain data.

    ``object_types`` (name -> its declared type or None) and ``init_atoms`` ((positive?, atom)
    with atoms such as ``("at", "cell0101")``) are what the plan validator replays from. The
    ``pddl`` objects of :attr:`objects` and :attr:`init` (~460 predicates for a 10x10 maze, most of
    the cost of reading it) are built on first use, by the same constructors the lark transformer
    calls, so the problem equals and prints as the lark parse does.
    """

    def __init__(self, fields: dict[str, Any], object_types: dict[str, str | None],
                 init_atoms: tuple[tuple[bool, tuple[str, ...]], ...], has_objects: bool) -> None:
        self.object_types, self.init_atoms = object_types, init_atoms
        self._has_objects = has_objects
        # Problem.__init__ checks that the initial facts are literals (these are: atoms and negated
        # atoms); it sees none here, so that they are not built yet.
        self._built: tuple[AbstractSet[Constant], AbstractSet[Formula]] | None = (frozenset(), frozenset())
        super().__init__(**fields)
        self._built = None

    @property
    def objects(self) -> AbstractSet[Constant]:
        return self._pddl_objects()[0]

    @property
    def init(self) -> AbstractSet[Formula]:
        return self._pddl_objects()[1]

    def _pddl_objects(self) -> tuple[AbstractSet[Constant], AbstractSet[Formula]]:
        if self._built is None:
            constants = {name: Constant(name, type_tag=type_) for name, type_ in self.object_types.items()}
            init = []
            for positive, (predicate, *terms) in self.init_atoms:
                atom = Predicate(predicate, *(Constant(t) if constants.get(t) is None else constants[t] for t in terms))
                init.append(atom if positive else Not(atom))
            # as Problem.__init__ stores what the transformer passes
            self._built = (ensure_set(list(constants.values()) if self._has_objects else None), ensure_set(init))
        return self._built


def _problem(tree: list) -> PlainProblem:
    if len(tree) < 5 or tree[0] != "define":
        raise _NotPlain
    (name,) = _exactly(_head(tree[1], "problem"), 1)
    (domain_name,) = _exactly(_head(tree[2], ":domain"), 1)
    fields: dict[str, Any] = {"name": _name(name), "domain_name": _name(domain_name)}
    sections = tree[3:]
    if sections and isinstance(sections[0], list) and sections[0][:1] == [":requirements"]:
        keys = sections.pop(0)[1:]
        if not keys:
            raise _NotPlain
        fields["requirements"] = {_requirement(token) for token in keys}
    object_types: dict[str, str | None] = {}
    has_objects = bool(sections) and isinstance(sections[0], list) and sections[0][:1] == [":objects"]
    if has_objects:
        object_types = _objects(sections.pop(0)[1:])
    if len(sections) != 2:
        raise _NotPlain
    init = tuple(_init_element(item) for item in _head(sections[0], ":init"))
    (goal,) = _exactly(_head(sections[1], ":goal"), 1)
    fields["goal"] = _goal(goal)
    return PlainProblem(fields, object_types, init, has_objects)


def _exactly(items: list, n: int) -> list:
    if len(items) != n:
        raise _NotPlain
    return items


def _requirement(token: Any) -> Requirements:
    if not isinstance(token, str) or token not in _REQUIREMENTS:
        raise _NotPlain
    return _REQUIREMENTS[token]


def _objects(tokens: list) -> dict[str, str | None]:
    """``a b - t c`` -> each name's type (None: untyped), in order; a name given twice is left to lark."""
    types: dict[str, str | None] = {}
    pending: dict[str, None] = {}  # names waiting for their type; the grammar: NAME* | (NAME+ "-" NAME)+ NAME*
    i = 0
    while i < len(tokens):
        if tokens[i] == "-":
            if not pending or i + 1 == len(tokens):
                raise _NotPlain
            type_ = _name(tokens[i + 1])
            types.update((name, type_) for name in pending)
            pending, i = {}, i + 2
        else:
            if tokens[i] in types or tokens[i] in pending:
                raise _NotPlain
            pending[_name(tokens[i])] = None
            i += 1
    types.update((name, None) for name in pending)
    return types


_PLAIN_NAMES: set[str] = set()  # names found plain so far: most atoms are checked by one set look-up


def _atom_tokens(item: Any) -> tuple[str, ...]:
    if not isinstance(item, list) or not item:
        raise _NotPlain
    try:
        known = _PLAIN_NAMES.issuperset(item)
    except TypeError:  # a nested list (unhashable): not an atom
        raise _NotPlain from None
    if not known:
        if not all(isinstance(t, str) and _is_plain_name(t) for t in item):
            raise _NotPlain
        if len(_PLAIN_NAMES) > 100_000:  # a long-lived process reading many vocabularies: start over
            _PLAIN_NAMES.clear()
        _PLAIN_NAMES.update(item)
    return tuple(item)


def _init_element(item: Any) -> tuple[bool, tuple[str, ...]]:
    if isinstance(item, list) and item[:1] == ["not"]:
        (atom,) = _exactly(item[1:], 1)
        return False, _atom_tokens(atom)
    return True, _atom_tokens(item)


def _goal(item: Any) -> Any:
    """Atoms under ``and`` / ``not`` (the goal's constants carry no type, as in pddl's transformer)."""
    if isinstance(item, list) and item[:1] == ["and"]:
        return And(*(_goal(part) for part in item[1:]))
    if isinstance(item, list) and item[:1] == ["not"]:
        (part,) = _exactly(item[1:], 1)
        return Not(_goal(part))
    predicate, *terms = _atom_tokens(item)
    return Predicate(predicate, *(Constant(term) for term in terms))
