"""Reading PDDL written by others: files, case, requirements, and the ``pddl`` library's quirks.

The plan validator (:mod:`grail.pddl.validate`) parses with the ``pddl`` library, which is stricter
than PDDL and than Fast Downward in places; this module makes it read what they read, and says
in one line what it cannot:

- files: UTF-8 (or ASCII) text; a byte that is not UTF-8 inside a ``;`` comment is replaced,
  anywhere else it is an InputError naming the file, line and byte offset;
- case: PDDL is case-insensitive, so text is parsed in lower case;
- problems: a goal may use what the problem and its domain declare (``pddl`` checks it against
  no requirements at all, so ``forall``/``exists``/``or`` goals failed);
- requirements: a domain that uses ``forall``/``exists``/``=``/types/... without declaring the
  requirement is refused by ``pddl`` but read by Fast Downward; :func:`undeclared_requirements`
  names what is missing and :func:`declare_requirements` adds it (``grail-analyze`` warns and
  goes on, ``--strict`` refuses);
- a problem whose ``(:goal ...)`` comes before its ``(:init ...)`` is refused with that reason
  (Fast Downward refuses it too);
- action costs: under ``:action-costs`` an ``(increase (total-cost) (road-length ?a ?b))`` reads a
  function the problem sets in its ``(:init ...)``; ``pddl`` takes every function other than
  ``total-cost`` for a numeric fluent and asks for ``:numeric-fluents`` (which Fast Downward refuses).
  Here they are read as Fast Downward reads them, and every other use of a number (a comparison, a
  ``decrease``, an ``increase`` of another function, a fraction) is refused with Fast Downward's
  own words (:func:`_check_numbers`);
- types: a type declared twice with different parents (``area - object`` then ``area - surface``)
  has every parent, a type named ``object`` in ``(:types ...)`` is the root type, and ``- object``
  may be written anywhere, as in Fast Downward (:func:`_fast_downward_types`, :func:`type_parents`).
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Iterable
from functools import lru_cache
from pathlib import Path
from typing import Any

import lark
from pddl.action import Action
from pddl.core import Domain, Problem
from pddl.exceptions import PDDLError, PDDLMissingRequirementError, PDDLValidationError
from pddl.helpers.base import ensure_set
from pddl.logic.base import And, ExistsCondition, ForallCondition, Imply, Not, Or
from pddl.logic.effects import Forall, When
from pddl.logic.functions import BinaryFunction, FunctionExpression, Increase, NumericFunction, NumericValue
from pddl.logic.predicates import DerivedPredicate
from pddl.parser import GRAMMAR_FILE, PARSERS_DIRECTORY
from pddl.parser.domain import DomainTransformer
from pddl.parser.problem import ProblemTransformer
from pddl.requirements import Requirements, _extend_domain_requirements

from grail.errors import InputError, PlanningError
from grail.pddl.problem_reader import read_plain_problem

# What each requirement allows, for warnings ("uses forall but does not declare ...").
REQUIREMENT_FEATURES: dict[str, str] = {
    ":typing": "types", ":equality": "=", ":negative-preconditions": "negated conditions",
    ":disjunctive-preconditions": "or / imply", ":existential-preconditions": "exists",
    ":universal-preconditions": "forall", ":quantified-preconditions": "exists / forall",
    ":conditional-effects": "when", ":derived-predicates": ":derived", ":numeric-fluents": "numeric fluents",
    ":action-costs": "total-cost", ":non-deterministic": "oneof",
}  # fmt: skip
# pddl's validation errors name a requirement in words, not as the requirement object.
_NAMED_IN_WORDS = {"typing": ":typing", "action costs": ":action-costs", "numeric-fluents": ":numeric-fluents"}


# ---------------------------------------------------------------------------------------------
# Files


def read_pddl_file(path: Path) -> str:
    """A PDDL file's text; bytes that are not UTF-8 are allowed only inside ``;`` comments.

    A NUL byte means a binary file. Either failure is an InputError naming the file, the line
    and the byte offset, and saying what would be readable.
    """
    data = Path(path).read_bytes()
    if b"\x00" in data:
        offset = data.index(b"\x00")
        raise InputError(f"{path}: a binary file, not PDDL text (NUL byte at offset {offset}); "
                         "give a PDDL text file (ASCII or UTF-8)")
    lines, offset = [], 0
    for number, line in enumerate(data.splitlines(keepends=True), start=1):
        try:
            lines.append(line.decode("utf-8"))
        except UnicodeDecodeError as error:
            comment = line.find(b";")
            if comment < 0 or comment > error.start:
                raise InputError(f"{path}: byte 0x{line[error.start]:02x} at offset {offset + error.start} (line "
                                 f"{number}) is not UTF-8 text; save the file as UTF-8 (or ASCII)") from None
            code = line[:comment].decode("utf-8")  # cannot fail: the first bad byte is after the ';'
            lines.append(code + line[comment:].decode("utf-8", errors="replace").replace("\ufffd", "?"))
        offset += len(line)
    return "".join(lines)


# ---------------------------------------------------------------------------------------------
# Parsing


@lru_cache(maxsize=256)
def parse_domain_text(text: str) -> Domain:
    """Parse a domain; raise PlanningError with the parser's message in one line.

    The grammar is built once (:func:`_grammar`), the transformer afresh per text: the ``pddl``
    transformer keeps state (constants, requirements) from the previous text, which would let a
    broken domain pass after a good one. Actions without ``:parameters``, ``:precondition`` or
    ``:effect`` (legal PDDL that pddl 0.5.1 fails on) are given empty ones first. The parsed
    domain of a text is remembered (the validator, the plan stage and the figures read the same).
    """
    return _parse(lambda: _read_domain(_fill_optional_action_parts(text).lower()), text, "domain")


def parse_problem_text(text: str, requirements: Iterable[str] | None = None) -> Problem:
    """Parse a problem; raise PlanningError with the parser's message in one line.

    ``requirements`` (names such as ``":universal-preconditions"``, usually the domain's) are
    what the goal may use besides the problem's own ``(:requirements ...)``; None allows every
    one (the domain is then what is checked).
    """
    return _parse_problem(text, None if requirements is None else tuple(sorted(requirements)))


@lru_cache(maxsize=4096)
def _parse_problem(text: str, requirements: tuple[str, ...] | None) -> Problem:
    allowed = None if requirements is None else [_requirement(name) for name in requirements]
    plain = read_plain_problem(text.lower())  # the same Problem, ~20x faster, for what it reads
    return plain if plain is not None else _parse(lambda: _read_problem(text.lower(), allowed), text, "problem")


def parse_problem_with_lark(text: str, requirements: Iterable[str] | None = None) -> Problem:
    """:func:`parse_problem_text` with the lark parser on every text (what the fast reader is proven equal to)."""
    allowed = None if requirements is None else [_requirement(name) for name in sorted(requirements)]
    return _parse(lambda: _read_problem(text.lower(), allowed), text, "problem")


@lru_cache(maxsize=2)
def _grammar(start: str) -> lark.Lark:
    """The ``pddl`` library's grammar for one start symbol, built once per process, and from lark's own
    cache of its tables (a file in the temp folder, keyed by the grammar and lark's version) after the
    first process: building it costs ~0.1 s, loading it ~0.01 s."""
    return lark.Lark(GRAMMAR_FILE.read_text(), parser="lalr", import_paths=[PARSERS_DIRECTORY], start=start,
                     cache=True)


def _transform(start: str, transformer: Any, text: str) -> Any:
    """Parse with the shared grammar, then transform with this text's own transformer."""
    try:
        return transformer.transform(_grammar(start).parse(text))
    except lark.exceptions.VisitError as error:  # the transformer's own error, as the inline parser raised it
        raise error.orig_exc from None


def _read_domain(text: str) -> Domain:
    typed, parents = _fast_downward_types(text)
    domain = _transform("domain", _FieldDomainTransformer(_writes_object_type(typed)), typed)
    _check_numbers(domain)
    domain._type_parents = parents  # read by type_parents()
    return domain


class _FieldDomainTransformer(DomainTransformer):
    """pddl's domain transformer, checking what the domain declares as PDDL and Fast Downward read it.

    ``pddl`` 0.5.1 checks types against ``:typing`` itself, not against ``:adl`` (which includes it),
    and every function other than ``total-cost`` against ``:numeric-fluents``. The domain is checked
    here with its requirements expanded (``:adl`` -> ``:typing``, ...) and with functions allowed:
    what they may do is :func:`_check_numbers`'s job, so that GRAIL never asks for
    ``:numeric-fluents``, which Fast Downward refuses. The domain keeps the requirements it declares.
    ``object`` is a type of every domain that writes ``- object``.
    """

    def __init__(self, object_type: bool) -> None:
        super().__init__()
        self._object_type = object_type

    def types(self, args):  # type: ignore[no-untyped-def]
        result = super().types(args)
        if self._object_type:
            result["types"].setdefault("object", None)  # the same dict as the transformer's hierarchy
        return result

    def domain(self, args):  # type: ignore[no-untyped-def]
        """pddl's ``domain`` rule, with the checking requirements above."""
        kwargs: dict[str, Any] = {}
        actions, derived = [], []
        for arg in [arg for arg in args if arg is not None][2:-1]:
            if isinstance(arg, Action):
                actions.append(arg)
            elif isinstance(arg, DerivedPredicate):
                derived.append(arg)
            else:
                kwargs.update(arg)
        if self._object_type and not kwargs.get("types"):
            kwargs["types"] = {"object": None}
        declared = ensure_set(kwargs.get("requirements"))
        checked = set(_extend_domain_requirements(set(declared)))
        checked.add(Requirements.NUMERIC_FLUENTS)
        self._types = None
        domain = Domain(**{**kwargs, "requirements": checked}, actions=actions, derived_predicates=derived)
        domain._requirements = declared  # private attribute of pddl 0.5.1: what the domain declares
        return domain


def _read_problem(text: str, allowed: list[Requirements] | None) -> Problem:
    return _transform("problem", _GoalRequirements(allowed), text)


class _GoalRequirements(ProblemTransformer):
    """pddl's problem transformer, with the goal checked against the requirements in force.

    pddl 0.5.1 parses a problem's goal with a fresh domain transformer that has no requirements,
    so every ``forall``, ``exists`` or ``or`` goal failed ("Missing PDDL requirement") even when
    both files declare it, and it leaves a quantified goal's variables unparsed. This parses
    those variables and sets the requirements (private attributes of pddl 0.5.1): the given ones
    plus the problem's own, or all of them.
    """

    def __init__(self, requirements: list[Requirements] | None) -> None:
        super().__init__()
        self._given = None if requirements is None else set(requirements)
        self._allow(set(Requirements) if self._given is None else self._given)

    def _allow(self, requirements: set[Requirements]) -> None:
        self._domain_transformer._requirements = set(requirements)
        self._domain_transformer._extended_requirements = _extend_domain_requirements(set(requirements))

    def typed_list_variable(self, args):  # type: ignore[no-untyped-def]
        """The variables of a quantified goal (pddl's problem transformer leaves them unparsed)."""
        return self._domain_transformer.typed_list_variable(args)

    def type_def(self, args):  # type: ignore[no-untyped-def]
        """The type of a quantified goal's variable."""
        return self._domain_transformer.type_def(args)

    def requirements(self, args):  # type: ignore[no-untyped-def]
        result = super().requirements(args)
        if self._given is not None:
            self._allow(self._given | set(result[1]))
        return result


def _requirement(name: str) -> Requirements:
    try:
        return Requirements(str(name).lower().removeprefix(":"))
    except ValueError:
        raise InputError(f"unknown PDDL requirement {name!r}") from None


def _parse(call: Callable[[], Any], text: str, kind: str) -> Any:
    """Run one parse; its failure becomes a PlanningError in one line."""
    try:
        return _quietly(call)
    except Exception as error:  # the pddl parser raises lark, pddl and plain Python errors
        if kind == "problem" and _goal_before_init(text):
            raise PlanningError("PDDL problem does not parse: its (:goal ...) comes before its (:init ...); PDDL "
                                "requires :objects, :init, :goal in this order, and Fast Downward refuses this "
                                "order too: move (:init ...) above (:goal ...)") from None
        raise PlanningError(f"PDDL {kind} does not parse: {_one_line(error, text)}") from None


def _quietly(call: Callable[[], Any]) -> Any:
    """Call the pddl parser. It sets sys.tracebacklimit = 0 and leaves it so when parsing fails,
    which would hide every later traceback in the process; restore it."""
    had_limit = hasattr(sys, "tracebacklimit")
    old_limit = getattr(sys, "tracebacklimit", None)
    try:
        return call()
    finally:
        if had_limit:
            sys.tracebacklimit = old_limit
        elif hasattr(sys, "tracebacklimit"):
            del sys.tracebacklimit


def _goal_before_init(text: str) -> bool:
    clean = _blank_comments(text).lower()
    goal, init = re.search(r"\(\s*:goal\b", clean), re.search(r"\(\s*:init\b", clean)
    return goal is not None and init is not None and goal.start() < init.start()


# ---------------------------------------------------------------------------------------------
# Types as Fast Downward reads them


def type_parents(domain: Domain) -> dict[str, tuple[str, ...]]:
    """Each type's declared parents (lower case; ``object`` left out, it is every type's ancestor).

    A type may have several (``area - object`` and ``area - surface`` in IPC storage): Fast
    Downward gives it every one, ``pddl``'s ``domain.types`` keeps one.
    """
    parents = getattr(domain, "_type_parents", None)
    if parents is not None:
        return parents
    return {str(child).lower(): (str(parent).lower(),) if parent is not None and str(parent) != "object" else ()
            for child, parent in domain.types.items()}


def _fast_downward_types(text: str) -> tuple[str, dict[str, tuple[str, ...]]]:
    """The (lower-case) domain text with its ``(:types ...)`` as ``pddl`` can read it, and every type's parents.

    Fast Downward reads ``(:types a b - t  a - u)`` as ``a`` below both ``t`` and ``u`` and a type
    named ``object`` as the root type; ``pddl`` refuses both. The section is written again with
    each type once (its first parent other than ``object``) and without ``object``; the parents
    are returned. Lines after the section keep their numbers. A section with ``(either ...)`` or
    a dangling ``-`` is left as written (Fast Downward refuses it too; the parser says why).
    """
    clean = _blank_comments(text)
    found = re.search(r"\(\s*:types\b", clean)
    if found is None:
        return text, {}
    end = clean.find(")", found.end())
    if end < 0 or "(" in clean[found.end():end]:
        return text, {}
    tokens = clean[found.end():end].split()
    pairs: list[tuple[str, str]] = []
    waiting: list[str] = []
    i = 0
    while i < len(tokens):
        if tokens[i] == "-":
            if i + 1 == len(tokens):
                return text, {}
            pairs += [(name, tokens[i + 1]) for name in waiting]
            waiting, i = [], i + 2
        else:
            waiting.append(tokens[i])
            i += 1
    pairs += [(name, "object") for name in waiting]
    parents: dict[str, list[str]] = {}
    for child, parent in pairs:
        declared = parents.setdefault(child, [])
        if parent != "object" and parent not in declared:
            declared.append(parent)
    parents.pop("object", None)
    result = {child: tuple(found_parents) for child, found_parents in parents.items()}
    if len(pairs) == len(parents) and "object" not in {child for child, _ in pairs}:
        return text, result
    section = " ".join(f"{child} - {ps[0] if ps else 'object'}" for child, ps in result.items())
    newlines = "\n" * text[found.end():end].count("\n")
    return text[:found.end()] + " " + section + newlines + text[end:], result


def _writes_object_type(text: str) -> bool:
    """Whether the domain writes ``- object`` (or ``object`` in an ``either``) outside its ``(:types ...)``."""
    clean = re.sub(r"\(\s*:types\b[^()]*\)", " ", _blank_comments(text))
    return re.search(r"(?:^|\s)-\s+object(?=[\s()])|\(\s*either\b[^()]*\sobject(?=[\s)])", clean) is not None


# ---------------------------------------------------------------------------------------------
# Numbers as Fast Downward reads them

_ONLY_COSTS = ("Fast Downward refuses it too: it reads numbers only as action costs, (increase (total-cost) N) with N "
               "a whole number or a function set in the problem's (:init ...), such as (road-length ?from ?to)")


def _check_numbers(domain: Domain) -> None:
    """Refuse, in one line with Fast Downward's own words, a use of numbers Fast Downward does not read.

    What it reads (under ``:action-costs``) is an ``(increase (total-cost) N)`` effect, ``N`` a
    whole number or a function term; anything else (a comparison in a condition, ``decrease``,
    ``assign``, an ``increase`` of another function, a fraction, arithmetic) is refused here as
    its translator refuses it. A domain declaring ``:numeric-fluents`` is left to Fast Downward,
    which refuses the requirement itself.
    """
    if {Requirements.NUMERIC_FLUENTS, Requirements.FLUENTS} & set(domain.requirements):
        return
    for action in sorted(domain.actions, key=lambda a: str(a.name)):
        where = f"action {action.name}"
        _numbers_in_condition(action.precondition, where)
        _numbers_in_effect(action.effect, where)
    for rule in domain.derived_predicates:
        _numbers_in_condition(rule.condition, f"derived predicate {rule.predicate.name}")


def _refuse_number(where: str, words: str, got: object) -> None:
    """Fast Downward's words for what it refuses, the construct, and what it reads instead (one line)."""
    raise PDDLValidationError(f"{where}: {words} Got: {got} ({_ONLY_COSTS})")


def _numbers_in_condition(formula: object, where: str) -> None:
    if isinstance(formula, BinaryFunction):
        _refuse_number(where, "Expected logical operator or predicate name.", formula.SYMBOL.value)
    if isinstance(formula, (And, Or, Imply)):
        for part in formula.operands:
            _numbers_in_condition(part, where)
    elif isinstance(formula, Not):
        _numbers_in_condition(formula.argument, where)
    elif isinstance(formula, (ExistsCondition, ForallCondition)):
        _numbers_in_condition(formula.condition, where)


def _numbers_in_effect(effect: object, where: str) -> None:
    if isinstance(effect, And):
        for part in effect.operands:
            _numbers_in_effect(part, where)
    elif isinstance(effect, When):
        _numbers_in_condition(effect.condition, where)
        _numbers_in_effect(effect.effect, where)
    elif isinstance(effect, Forall):
        _numbers_in_effect(effect.effect, where)
    elif isinstance(effect, Increase):
        target, amount = effect.operands
        if not (isinstance(target, NumericFunction) and str(target.name) == "total-cost" and not target.terms):
            _refuse_number(where, "'increase' expects two arguments.", effect)
        if isinstance(amount, NumericValue):
            if amount.value < 0:
                _refuse_number(where, "Negative numbers are not allowed.", amount)
            if amount.value != int(amount.value):
                _refuse_number(where, "Fractional numbers are not supported.", amount)
        elif not isinstance(amount, NumericFunction):
            _refuse_number(where, "an action cost is a number or a function term, not arithmetic (Fast Downward's "
                           "translator stops on it with an internal error).", amount)
    elif isinstance(effect, FunctionExpression):  # decrease, assign, scale-up, scale-down
        symbol = getattr(getattr(effect, "SYMBOL", None), "value", str(effect))
        _refuse_number(where, "Undefined predicate.", symbol)


# ---------------------------------------------------------------------------------------------
# Requirements used but not declared


def undeclared_requirements(text: str, kind: str = "domain", requirements: Iterable[str] | None = None) -> list[str]:
    """The requirements a domain (or a problem's goal) uses without declaring them, e.g. ``[":equality"]``.

    Found by parsing with each missing one added in turn, so it is exactly what the ``pddl``
    parser would refuse. For a problem, ``requirements`` are the domain's. A text that fails for
    another reason gives what was found up to there (parsing it then says what else is wrong).
    """
    missing: list[str] = []
    for _ in range(len(Requirements)):
        try:
            if kind == "domain":
                declared = _fill_optional_action_parts(declare_requirements(text, missing))
                _quietly(lambda: _read_domain(declared.lower()))
            else:
                allowed = [_requirement(name) for name in [*(requirements or []), *missing]]
                _quietly(lambda: _read_problem(text.lower(), allowed))
        except Exception as error:  # noqa: BLE001 (only a missing requirement is of interest here)
            name = _missing_requirement(error)
            if name is None or name in missing:
                return missing
            missing.append(name)
        else:
            return missing
    return missing


def _missing_requirement(error: BaseException) -> str | None:
    """The requirement an error from the pddl parser says is missing, or None."""
    if isinstance(error, lark.exceptions.VisitError):
        error = error.orig_exc
    if isinstance(error, PDDLMissingRequirementError):
        return str(error.requirement)
    if isinstance(error, PDDLValidationError):
        match = re.match(r"([\w -]+?) requirement is not specified", str(error))
        if match:
            return _NAMED_IN_WORDS.get(match.group(1).strip())
    return None


def declare_requirements(text: str, names: Iterable[str]) -> str:
    """The domain text with ``names`` added to its ``(:requirements ...)`` (made when there is none)."""
    names = list(names)
    if not names:
        return text
    clean = _blank_comments(text).lower()
    block = re.search(r"\(\s*:requirements\b[^()]*", clean)
    if block is not None:
        position = block.end()
        return text[:position].rstrip() + " " + " ".join(names) + text[position:]
    head = re.search(r"\(\s*domain\s+[^\s()]+\s*\)", clean)
    if head is None:
        return text  # not a domain the parser can read: it will say so
    return text[:head.end()] + "\n  (:requirements " + " ".join(names) + ")" + text[head.end():]


def requirement_refusal(names: Iterable[str], where: str) -> str:
    """One line refusing what ``where`` uses without declaring (``--strict``), and how to fix it."""
    names = list(names)
    uses = ", ".join(REQUIREMENT_FEATURES.get(name, name) for name in names)
    them = "them" if len(names) > 1 else "it"
    return (f"{where} uses {uses} without declaring {' '.join(names)} in its (:requirements ...); declare {them}, "
            "or leave out --strict to read it as declared (as Fast Downward does)")


def requirement_warning(names: Iterable[str], where: str) -> str:
    """One line naming the requirements ``where`` (e.g. "the domain") uses without declaring them."""
    shown = ", ".join(f"{name} (for {REQUIREMENT_FEATURES.get(name, name)})" for name in names)
    return (f"{where} uses features without declaring their requirement: {shown}; read as if declared, like "
            "Fast Downward does (grail-analyze --strict refuses it)")


# ---------------------------------------------------------------------------------------------
# Helpers


def declared_constants(domain_text: str) -> frozenset[str]:
    """Names in the domain's ``(:constants ...)`` (lower case), read without a full parse.

    Problems must not declare them again as objects (Fast Downward rejects duplicates), so this
    is what to pass as ``domain_constants`` to :func:`grail.tasks.maze.to_problem_pddl`.
    """
    tokens = re.findall(r"\(|\)|[^\s()]+", _blank_comments(domain_text).lower())
    names: set[str] = set()
    for i in range(1, len(tokens)):
        if tokens[i] != ":constants" or tokens[i - 1] != "(":
            continue
        # Walk the block's items (a name, or a parenthesised "(either ...)"); skip each type,
        # i.e. the item after "-".
        j, skip_next = i + 1, False
        while j < len(tokens) and tokens[j] != ")":
            if tokens[j] == "(":
                depth = 1
                while depth and j + 1 < len(tokens):
                    j += 1
                    depth += {"(": 1, ")": -1}.get(tokens[j], 0)
                skip_next = False
            elif tokens[j] == "-":
                skip_next = True
            elif skip_next:
                skip_next = False
            else:
                names.add(tokens[j])
            j += 1
    return frozenset(names)



def _one_line(error: Exception, text: str) -> str:
    """The parser's message in one line, with line, column and the offending source line."""
    if isinstance(error, lark.exceptions.VisitError):
        error = error.orig_exc
    if isinstance(error, lark.exceptions.UnexpectedInput):
        if isinstance(error, lark.exceptions.UnexpectedToken):
            found = "end of text" if error.token.type == "$END" else repr(str(error.token))
            expected = error.expected
        elif isinstance(error, lark.exceptions.UnexpectedCharacters):
            found, expected = repr(error.char), error.allowed or set()
        else:
            found, expected = "end of text", getattr(error, "expected", set())
        message = f"unexpected {found}"
        if expected:
            shown = sorted(_terminal_text(name) for name in expected)
            message += "; expected " + ", ".join(shown[:10]) + (", ..." if len(shown) > 10 else "")
        line, column = getattr(error, "line", -1), getattr(error, "column", -1)
        if isinstance(line, int) and line > 0:
            source = text.splitlines()[line - 1].strip() if line <= len(text.splitlines()) else ""
            message = f"line {line}, column {column}: {message}" + (f" (in: {source[:80]})" if source else "")
        return message
    message = " ".join(str(error).split()) or type(error).__name__
    if isinstance(error, (lark.exceptions.LarkError, PDDLError)):
        return message  # raised by the parser with a message of its own
    return f"{type(error).__name__}: {message} (the pddl library failed on this text)"


@lru_cache(maxsize=1)
def _terminal_literals() -> dict[str, str]:
    """Grammar terminal name -> its literal text (``RPAR`` -> ``)``), read from pddl's grammar."""
    literals = dict(re.findall(r'^([A-Z_]+):\s*"([^"]*)"\s*$', GRAMMAR_FILE.read_text(), flags=re.MULTILINE))
    literals.update({"LPAR": "(", "RPAR": ")", "NAME": "a name", "VARIABLE": "a ?variable", "NUMBER": "a number"})
    return literals


def _terminal_text(name: str) -> str:
    literal = _terminal_literals().get(name)
    if literal is None:
        return name
    return literal if literal.startswith("a ") else f"'{literal}'"


def _blank_comments(text: str) -> str:
    """The text with ``; ...`` comments replaced by spaces (positions kept)."""
    return re.sub(r";[^\n]*", lambda match: " " * len(match.group(0)), text)


def _fill_optional_action_parts(text: str) -> str:
    """Give every ``(:action ...)`` the ``:parameters ()``, ``:precondition (and)`` and
    ``:effect (and)`` it omits; the text is otherwise unchanged."""
    clean = _blank_comments(text).lower()
    insertions: list[tuple[int, str]] = []
    for match in re.finditer(r"\(\s*:action\b", clean):
        depth, keywords, i = 0, {}, match.start()
        name_end = None
        while i < len(clean):
            char = clean[i]
            if char == "(":
                depth += 1
            elif char == ")":
                depth -= 1
                if depth == 0:
                    break
            elif depth == 1 and char == ":":
                keyword = re.match(r":[a-z-]+", clean[i:]).group(0)
                keywords[keyword] = i
                if keyword == ":action":
                    name_match = re.match(r":action\s+[^\s()]+", clean[i:])
                    name_end = i + name_match.end() if name_match else None
                i += len(keyword) - 1
            i += 1
        if depth != 0 or name_end is None:
            continue  # unbalanced or nameless: leave it for the parser to report
        if ":parameters" not in keywords:
            insertions.append((name_end, " :parameters ()"))
        if ":precondition" not in keywords:
            insertions.append((keywords.get(":effect", i), ":precondition (and) "))
        if ":effect" not in keywords:
            insertions.append((i, " :effect (and)"))
    for position, extra in sorted(insertions, reverse=True):
        text = text[:position] + extra + text[position:]
    return text


_FENCED = re.compile(r"```[a-zA-Z]*\s*\n(.*?)```", re.DOTALL)


def extract_pddl(reply: str) -> str:
    """The ``(define (domain …))`` form in a reply, inside a code fence or not."""
    for block in _FENCED.findall(reply) or [reply]:
        found = re.search(r"\(define", block, re.IGNORECASE)
        if found:
            return block[found.start():].strip()
    raise PlanningError("the reply contains no PDDL domain (no '(define (domain ...)' form)")
