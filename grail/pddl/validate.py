"""An independent plan validator: replay a plan by state progression over the parsed PDDL.

Independent of Fast Downward on purpose: the domain and problem are parsed with the ``pddl``
library, and each step's precondition is checked and its effect applied here, so a plan from the
planner (or from an LLM-written generalized planner) is checked by code that shares nothing with
the code that made it.

Supported: typed and untyped objects (with a type hierarchy and ``either``), domain constants,
``:strips``, ``:typing``, ``:negative-preconditions``, ``:disjunctive-preconditions``,
``:equality``, ``:conditional-effects``, ``and``/``or``/``not``/``imply`` and ``exists``/
``forall`` in preconditions, goals and effect conditions, ``forall`` effects and parameter-free
actions. Numeric effects such as ``(increase (total-cost) 1)`` are ignored (they cannot make a
step inapplicable); numeric conditions and derived predicates raise PlanningError.

Semantics are the standard ones: every effect condition is evaluated in the state before the
step, then deletions are applied and then additions (an atom both added and deleted is true).
"""

from __future__ import annotations

import itertools
import re
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import lark
from pddl.action import Action
from pddl.core import Domain, Problem
from pddl.exceptions import PDDLError
from pddl.logic.base import And, ExistsCondition, ForallCondition, Formula, Imply, Not, Or
from pddl.logic.effects import Forall, When
from pddl.logic.functions import FunctionExpression
from pddl.logic.predicates import DerivedPredicate, EqualTo, Predicate
from pddl.logic.terms import Term, Variable
from pddl.parser import GRAMMAR_FILE
from pddl.parser.domain import DomainParser
from pddl.parser.problem import ProblemParser

from grail.errors import InputError, PlanningError

Atom = tuple[str, ...]  # ("adjacent", "cell0101", "cell0102", "right")
Binding = Mapping[str, str]  # variable name (without "?") -> object name


@dataclass(frozen=True)
class ValidationResult:
    """The outcome of replaying a plan.

    ``steps_applied`` counts the steps applied before the first failure (all of them when none
    fails). ``first_failure`` names the failing step (1-based), the step and why: the
    precondition part that is false, or an unknown action or object. ``goal_reached`` and
    ``unmet_goals`` (the goal conjuncts that are false) describe the last state reached.
    """

    valid: bool
    steps_applied: int
    first_failure: str | None
    goal_reached: bool
    unmet_goals: tuple[str, ...]


# ---------------------------------------------------------------------------------------------
# Parsing


def parse_domain_text(text: str) -> Domain:
    """Parse a domain; raise PlanningError with the parser's message in one line.

    A new parser is built per call: the ``pddl`` parser keeps state (constants, requirements)
    from the previous text, which would let a broken domain pass after a good one. Actions
    without ``:parameters``, ``:precondition`` or ``:effect`` (legal PDDL that pddl 0.5.1 fails
    on) are given empty ones first.
    """
    return _parse(DomainParser, _fill_optional_action_parts(text), "domain")


def parse_problem_text(text: str) -> Problem:
    """Parse a problem; raise PlanningError with the parser's message in one line."""
    return _parse(ProblemParser, text, "problem")


def declared_constants(domain_text: str) -> frozenset[str]:
    """Names in the domain's ``(:constants ...)`` (lower case), read without a full parse.

    Problems must not declare them again as objects (Fast Downward rejects duplicates), so this
    is what to pass as ``domain_constants`` to :func:`grail.pddl.maze.to_problem_pddl`.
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


def _parse(parser_cls: type[DomainParser] | type[ProblemParser], text: str, kind: str) -> Domain | Problem:
    # The pddl parser sets sys.tracebacklimit = 0 and leaves it so when parsing fails, which
    # would hide every later traceback in the process; restore it.
    had_limit = hasattr(sys, "tracebacklimit")
    old_limit = getattr(sys, "tracebacklimit", None)
    try:
        return parser_cls()(text)
    except Exception as error:  # the pddl parser raises lark, pddl and plain Python errors
        raise PlanningError(f"PDDL {kind} does not parse: {_one_line(error, text)}") from None
    finally:
        if had_limit:
            sys.tracebacklimit = old_limit
        elif hasattr(sys, "tracebacklimit"):
            del sys.tracebacklimit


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


# ---------------------------------------------------------------------------------------------
# Validation


def validate_plan(domain: str | Domain, problem: str | Problem, plan: Sequence[str]) -> ValidationResult:
    """Replay ``plan`` (steps such as ``"(move cell0101 cell0102 right)"``) from the initial state.

    ``domain`` and ``problem`` are PDDL text or already parsed objects (parse the domain once
    when validating many plans). Lines that are empty or start with ``;`` are skipped. A bad
    step (inapplicable, unknown action or object, wrong arity or type) ends the replay and is
    reported in ``first_failure``; malformed PDDL or unsupported features raise PlanningError.
    """
    world = _world_of(domain, problem)
    state = world.initial_state()
    steps = plan_steps(plan)
    applied = 0
    failure = None
    for number, step in enumerate(steps, start=1):
        checked = world.check_step(step, state)
        if isinstance(checked, str):
            failure = f"step {number} {step}: {checked}"
            break
        action, binding = checked
        state = world.apply(action, binding, state)
        applied += 1
    unmet = tuple(world.unmet_goals(state))
    reached = world.holds(world.goal, state, {})
    return ValidationResult(
        valid=failure is None and reached,
        steps_applied=applied,
        first_failure=failure,
        goal_reached=reached,
        unmet_goals=unmet,
    )


def successors(domain: str | Domain, problem: str | Problem, action_name: str) -> list[tuple[str, frozenset[str]]]:
    """Every grounding of ``action_name`` applicable in the problem's initial state, with the state it leads to.

    This is what the domain *predicts* one step of that action does, which the simulator's
    semantic check compares with what the robot does. Each item is the step text, e.g.
    ``"(move cell0202 cell0102 up)"``, and the resulting state as atom strings such as
    ``"(at cell0102)"``. Groundings are enumerated over the typed objects of each parameter
    (the product of their domains, so keep problems small: 3x3 grids are cheap) and checked
    and applied with the validator's own logic, in a deterministic order. An action the domain
    does not have raises InputError naming the ones it has.
    """
    world = _world_of(domain, problem)
    action = world.actions.get(action_name.lower())
    if action is None:
        raise InputError(f"the domain has no action {action_name!r} (it has {', '.join(sorted(world.actions))})")
    state = world.initial_state()
    found = []
    for args in itertools.product(*(world.objects_of(variable) for variable in action.parameters)):
        step = "(" + " ".join((str(action.name).lower(), *args)) + ")"
        checked = world.check_step(step, state)
        if not isinstance(checked, str):
            found.append((step, _state_text(world.apply(*checked, state))))
    return found


def replay(domain: str | Domain, problem: str | Problem, plan: Sequence[str]) -> list[frozenset[str]]:
    """The states a plan passes through (initial state first, one per step), as atom strings.

    For callers that need more than a verdict, e.g. the cell sequence of a plan for a figure,
    read from its ``(at ...)`` atoms without knowing the domain's action signatures. A step
    that does not apply raises PlanningError naming it and why (see :func:`validate_plan` for
    a report instead of an exception).
    """
    world = _world_of(domain, problem)
    state = world.initial_state()
    states = [_state_text(state)]
    for number, step in enumerate(plan_steps(plan), start=1):
        checked = world.check_step(step, state)
        if isinstance(checked, str):
            raise PlanningError(f"step {number} {step}: {checked}")
        state = world.apply(*checked, state)
        states.append(_state_text(state))
    return states


def _world_of(domain: str | Domain, problem: str | Problem) -> _World:
    """Parse (when given text) and check that the two belong together and are supported."""
    if isinstance(domain, str):
        domain = parse_domain_text(domain)
    if isinstance(problem, str):
        problem = parse_problem_text(problem)
    if str(problem.domain_name).lower() != str(domain.name).lower():
        raise InputError(f"problem {problem.name} is for domain {problem.domain_name}, not {domain.name}")
    if domain.derived_predicates:
        raise PlanningError("the plan validator does not support derived predicates (:derived)")
    return _World(domain, problem)


def plan_steps(plan: Sequence[str]) -> list[str]:
    """The plan's steps without empty lines and ``;`` comments (Fast Downward ends with ``; cost``)."""
    return [step.strip() for step in plan if step.strip() and not step.strip().startswith(";")]


def _state_text(state: frozenset[Atom]) -> frozenset[str]:
    return frozenset("(" + " ".join(atom) + ")" for atom in state)


class _World:
    """Objects, types and actions of one domain + problem, and the logic over them."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.actions: dict[str, Action] = {str(action.name).lower(): action for action in domain.actions}
        self.parents: dict[str, str | None] = {
            str(child).lower(): (str(parent).lower() if parent is not None else None)
            for child, parent in domain.types.items()
        }
        self.object_types: dict[str, frozenset[str]] = {}
        for constant in list(domain.constants) + list(problem.objects):
            self.object_types[str(constant.name).lower()] = self._with_ancestors(constant.type_tags)
        self.init = problem.init
        self.goal = problem.goal

    # -- types -----------------------------------------------------------------------------

    def _with_ancestors(self, type_tags: object) -> frozenset[str]:
        types = {"object"}
        for tag in type_tags:  # type: ignore[attr-defined]
            current: str | None = str(tag).lower()
            while current is not None and current not in types:
                types.add(current)
                current = self.parents.get(current)
        return frozenset(types)

    def objects_of(self, variable: Variable) -> list[str]:
        """The objects a quantified variable ranges over (sorted, for a deterministic order)."""
        return sorted(obj for obj in self.object_types if self._fits(obj, variable))

    def _fits(self, obj: str, variable: Variable) -> bool:
        tags = {str(tag).lower() for tag in variable.type_tags}
        return not tags or bool(tags & self.object_types[obj])

    # -- states ----------------------------------------------------------------------------

    def initial_state(self) -> frozenset[Atom]:
        atoms = set()
        for fact in self.init:
            if isinstance(fact, Predicate):
                atoms.add(self.ground(fact, {}))
            # (= (f) 3) numeric facts and negative literals add nothing to a closed-world state
        return frozenset(atoms)

    def ground(self, predicate: Predicate, binding: Binding) -> Atom:
        return (str(predicate.name).lower(), *(self.term(term, binding) for term in predicate.terms))

    def term(self, term: Term, binding: Binding) -> str:
        if isinstance(term, Variable):
            name = str(term.name).lower()
            if name not in binding:
                raise PlanningError(f"variable ?{name} is used but is not a parameter or quantified variable")
            return binding[name]
        return str(term.name).lower()

    # -- steps -----------------------------------------------------------------------------

    def check_step(self, step: str, state: frozenset[Atom]) -> str | tuple[Action, dict[str, str]]:
        """(action, binding) when the step applies in ``state``; otherwise why it does not."""
        tokens = step.lower().strip().removeprefix("(").removesuffix(")").split()
        if not tokens or "(" in step.strip()[1:] or ")" in step.strip()[:-1]:
            return "not a step of the form (action arg1 arg2 ...)"
        name, args = tokens[0], tokens[1:]
        action = self.actions.get(name)
        if action is None:
            return f"unknown action {name} (the domain has {', '.join(sorted(self.actions))})"
        if len(args) != len(action.parameters):
            return f"action {name} takes {len(action.parameters)} argument(s), got {len(args)}"
        binding: dict[str, str] = {}
        for variable, arg in zip(action.parameters, args):
            if arg not in self.object_types:
                return f"unknown object {arg}"
            if not self._fits(arg, variable):
                wanted = " or ".join(sorted(str(tag) for tag in variable.type_tags))
                return f"object {arg} is not of type {wanted} (parameter ?{variable.name})"
            binding[str(variable.name).lower()] = arg
        precondition = action.precondition
        if precondition is not None and not _is_empty(precondition):
            why = self.why_false(precondition, state, binding)
            if why is not None:
                return f"precondition {why}"
        return action, binding

    def apply(self, action: Action, binding: Binding, state: frozenset[Atom]) -> frozenset[Atom]:
        adds: set[Atom] = set()
        deletes: set[Atom] = set()
        if action.effect is not None and not _is_empty(action.effect):
            self._collect(action.effect, state, dict(binding), adds, deletes)
        return frozenset((state - deletes) | adds)

    def _collect(self, effect: object, state: frozenset[Atom], binding: dict[str, str],
                 adds: set[Atom], deletes: set[Atom]) -> None:
        """Gather the add and delete atoms of an effect; conditions read the old ``state``."""
        if isinstance(effect, And):
            for part in effect.operands:
                self._collect(part, state, binding, adds, deletes)
        elif isinstance(effect, Predicate):
            adds.add(self.ground(effect, binding))
        elif isinstance(effect, Not) and isinstance(effect.argument, Predicate):
            deletes.add(self.ground(effect.argument, binding))
        elif isinstance(effect, When):
            if self.holds(effect.condition, state, binding):
                self._collect(effect.effect, state, binding, adds, deletes)
        elif isinstance(effect, Forall):
            for extended in self._bindings(effect.variables, binding):
                self._collect(effect.effect, state, extended, adds, deletes)
        elif isinstance(effect, FunctionExpression):
            pass  # numeric effects, e.g. (increase (total-cost) 1): no bearing on applicability
        elif isinstance(effect, Or) and not effect.operands:
            pass  # the pddl parser's stand-in for an empty effect "()"
        else:
            raise PlanningError(f"the plan validator does not support the effect {effect}")

    def _bindings(self, variables: object, binding: Mapping[str, str]) -> Iterator[dict[str, str]]:
        ordered = sorted(variables, key=lambda variable: str(variable.name))  # type: ignore[attr-defined]
        domains = [self.objects_of(variable) for variable in ordered]
        for values in itertools.product(*domains):
            extended = dict(binding)
            extended.update({str(variable.name).lower(): value for variable, value in zip(ordered, values)})
            yield extended

    # -- conditions ------------------------------------------------------------------------

    def holds(self, formula: Formula, state: frozenset[Atom], binding: Binding) -> bool:
        """Truth of a condition in ``state`` (closed world)."""
        if isinstance(formula, Predicate):
            return self.ground(formula, binding) in state
        if isinstance(formula, EqualTo):
            return self.term(formula.left, binding) == self.term(formula.right, binding)
        if isinstance(formula, Not):
            return not self.holds(formula.argument, state, binding)
        if isinstance(formula, And):
            return all(self.holds(part, state, binding) for part in formula.operands)
        if isinstance(formula, Or):
            return any(self.holds(part, state, binding) for part in formula.operands)
        if isinstance(formula, Imply):
            first, *rest = formula.operands
            return not self.holds(first, state, binding) or all(self.holds(p, state, binding) for p in rest)
        if isinstance(formula, ExistsCondition):
            return any(self.holds(formula.condition, state, b) for b in self._bindings(formula.variables, binding))
        if isinstance(formula, ForallCondition):
            return all(self.holds(formula.condition, state, b) for b in self._bindings(formula.variables, binding))
        if isinstance(formula, DerivedPredicate):
            raise PlanningError("the plan validator does not support derived predicates")
        raise PlanningError(f"the plan validator does not support the condition {formula}")

    def why_false(self, formula: Formula, state: frozenset[Atom], binding: Binding) -> str | None:
        """None when the condition holds; otherwise the smallest part that is false, grounded."""
        if self.holds(formula, state, binding):
            return None
        if isinstance(formula, And):
            for part in formula.operands:
                why = self.why_false(part, state, binding)
                if why is not None:
                    return why
        if isinstance(formula, Not) and isinstance(formula.argument, (Predicate, EqualTo)):
            return f"{self.text(formula, binding)} is false: {self.text(formula.argument, binding)} holds"
        if isinstance(formula, Or):
            return f"{self.text(formula, binding)} is false: none of its parts holds"
        return f"{self.text(formula, binding)} is false"

    def unmet_goals(self, state: frozenset[Atom]) -> Iterator[str]:
        parts = self.goal.operands if isinstance(self.goal, And) else [self.goal]
        for part in parts:
            if not self.holds(part, state, {}):
                yield self.text(part, {})

    def text(self, formula: object, binding: Binding) -> str:
        """A condition as PDDL text with its parameters replaced by the step's objects."""
        if isinstance(formula, Predicate):
            return "(" + " ".join(self.ground(formula, binding)) + ")"
        if isinstance(formula, EqualTo):
            return f"(= {self.term(formula.left, binding)} {self.term(formula.right, binding)})"
        if isinstance(formula, Not):
            return f"(not {self.text(formula.argument, binding)})"
        if isinstance(formula, (And, Or, Imply)):
            return f"({formula.SYMBOL} " + " ".join(self.text(part, binding) for part in formula.operands) + ")"
        return str(formula)  # quantified conditions: shown as written


def _is_empty(formula: object) -> bool:
    """True for the pddl parser's stand-ins for "()" / "(and)": no condition, no effect."""
    return isinstance(formula, (And, Or)) and not formula.operands
