"""An independent plan validator: replay a plan by state progression over the parsed PDDL.

Independent of Fast Downward on purpose: the domain and problem are parsed with the ``pddl``
library, and each step's precondition is checked and its effect applied here, so a plan from the
planner (or from an LLM-written generalized planner) is checked by code that shares nothing with
the code that made it.

Supported: typed and untyped objects (with a type hierarchy and ``either``), domain constants,
``:strips``, ``:typing``, ``:negative-preconditions``, ``:disjunctive-preconditions``,
``:equality``, ``:conditional-effects``, ``and``/``or``/``not``/``imply`` and ``exists``/
``forall`` in preconditions, goals and effect conditions, ``forall`` effects and parameter-free
actions, and derived predicates (``:derived``, evaluated to their least fixpoint stratum by stratum,
as Fast Downward does); a type may have several parents. Action costs (``(increase (total-cost) N)``,
``N`` a number or a function the problem's ``(:init ...)`` sets) make the plan's cost as Fast Downward
counts it and never make a step inapplicable; numeric conditions raise PlanningError.

Semantics are the standard ones: every effect condition is evaluated in the state before the
step, then deletions are applied and then additions (an atom both added and deleted is true).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass

from pddl.action import Action
from pddl.core import Domain, Problem
from pddl.logic.base import And, ExistsCondition, ForallCondition, Formula, Imply, Not, Or
from pddl.logic.effects import Forall, When
from pddl.logic.functions import EqualTo as FunctionEqualTo
from pddl.logic.functions import FunctionExpression, Increase, Metric, NumericFunction, NumericValue
from pddl.logic.predicates import DerivedPredicate, EqualTo, Predicate
from pddl.logic.terms import Term, Variable

from grail.errors import InputError, PlanningError
# Parsing lives in grail.pddl.parse; these names are re-exported for the modules that import them here.
from grail.pddl.parse import _blank_comments, declared_constants, parse_domain_text, parse_problem_text  # noqa: F401
from grail.pddl.parse import type_parents
from grail.pddl.problem_reader import PlainProblem

Atom = tuple[str, ...]  # ("adjacent", "cell0101", "cell0102", "right")
Binding = Mapping[str, str]  # variable name (without "?") -> object name


@dataclass(frozen=True)
class ValidationResult:
    """The outcome of replaying a plan.

    ``steps_applied`` counts the steps applied before the first failure (all of them when none
    fails). ``first_failure`` names the failing step (1-based), the step and why: the
    precondition part that is false, or an unknown action or object. ``goal_reached`` and
    ``unmet_goals`` (the goal conjuncts that are false) describe the last state reached.
    ``cost`` is the plan's cost as Fast Downward counts it (and prints as ``; cost = ...``): under
    ``(:metric minimize (total-cost))`` the sum of each step's ``(increase (total-cost) ...)``,
    otherwise its number of steps; None when a step fails.
    """

    valid: bool
    steps_applied: int
    first_failure: str | None
    goal_reached: bool
    unmet_goals: tuple[str, ...]
    cost: int | None = None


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
    cost = 0
    for number, step in enumerate(steps, start=1):
        checked = world.check_step(step, state)
        if isinstance(checked, str):
            failure = f"step {number} {step}: {checked}"
            break
        action, binding = checked
        cost += world.step_cost(action, binding)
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
        cost=None if failure is not None else cost,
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


def replay(domain: str | Domain, problem: str | Problem, plan: Sequence[str],
           predicate: str | None = None) -> list[frozenset[str]]:
    """The states a plan passes through (initial state first, one per step), as atom strings;
    with ``predicate``, only that predicate's atoms of each state.

    For callers that need more than a verdict, e.g. the cell sequence of a plan for a figure,
    read from its ``(at ...)`` atoms without knowing the domain's action signatures (``predicate="at"``
    leaves out the hundreds of static atoms a maze's state holds: most of the replay's cost). A step
    that does not apply raises PlanningError naming it and why (see :func:`validate_plan` for
    a report instead of an exception).
    """
    world = _world_of(domain, problem)
    kept = predicate.lower() if predicate is not None else None

    def text(state: frozenset[Atom]) -> frozenset[str]:
        return _state_text(state if kept is None else frozenset(atom for atom in state if atom[0] == kept))

    state = world.initial_state()
    states = [text(state)]
    for number, step in enumerate(plan_steps(plan), start=1):
        checked = world.check_step(step, state)
        if isinstance(checked, str):
            raise PlanningError(f"step {number} {step}: {checked}")
        state = world.apply(*checked, state)
        states.append(text(state))
    return states


def _world_of(domain: str | Domain, problem: str | Problem) -> _World:
    """Parse (when given text) and check that the two belong together and are supported."""
    if isinstance(domain, str):
        domain = parse_domain_text(domain)
    if isinstance(problem, str):
        problem = parse_problem_text(problem)
    if str(problem.domain_name).lower() != str(domain.name).lower():
        raise InputError(f"problem {problem.name} is for domain {problem.domain_name}, not {domain.name}")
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
        self.parents: dict[str, tuple[str, ...]] = type_parents(domain)
        self.object_types: dict[str, frozenset[str]] = {}
        for constant in domain.constants:
            self.object_types[str(constant.name).lower()] = self._with_ancestors(constant.type_tags)
        if isinstance(problem, PlainProblem):  # read as plain data: no pddl objects needed
            of_type: dict[str | None, frozenset[str]] = {}
            for name, type_ in problem.object_types.items():
                if type_ not in of_type:
                    of_type[type_] = self._with_ancestors(() if type_ is None else (type_,))
                self.object_types[name] = of_type[type_]
            self.init_atoms = [atom for positive, atom in problem.init_atoms if positive]
        else:
            for constant in problem.objects:
                self.object_types[str(constant.name).lower()] = self._with_ancestors(constant.type_tags)
            # (= (f) 3) numeric facts and negative literals add nothing to a closed-world state
            self.init_atoms = [self.ground(fact, {}) for fact in problem.init if isinstance(fact, Predicate)]
        self.costs = _cost_effects(domain)
        self.counts_costs = _counts_costs(problem)
        self.values: dict[Atom, int] = {} if isinstance(problem, PlainProblem) else _function_values(problem)
        self.goal = problem.goal
        self.derived_names = frozenset(str(rule.predicate.name).lower() for rule in domain.derived_predicates)
        self.strata = _strata(domain.derived_predicates, self.derived_names)

    # -- types -----------------------------------------------------------------------------

    def _with_ancestors(self, type_tags: object) -> frozenset[str]:
        types = {"object"}
        waiting = [str(tag).lower() for tag in type_tags]  # type: ignore[attr-defined]
        while waiting:
            current = waiting.pop()
            if current not in types:
                types.add(current)
                waiting.extend(self.parents.get(current, ()))
        return frozenset(types)

    def objects_of(self, variable: Variable) -> list[str]:
        """The objects a quantified variable ranges over (sorted, for a deterministic order)."""
        return sorted(obj for obj in self.object_types if self._fits(obj, variable))

    def _fits(self, obj: str, variable: Variable) -> bool:
        tags = {str(tag).lower() for tag in variable.type_tags}
        return not tags or bool(tags & self.object_types[obj])

    # -- states ----------------------------------------------------------------------------

    def initial_state(self) -> frozenset[Atom]:
        return self.with_derived(set(self.init_atoms))

    def with_derived(self, basic: AbstractSet[Atom]) -> frozenset[Atom]:
        """The state with its derived atoms: each stratum's rules applied until nothing changes."""
        if not self.strata:
            return frozenset(basic)
        state = set(basic)
        for stratum in self.strata:
            changed = True
            while changed:
                changed = False
                for rule in stratum:
                    for binding in self._bindings(rule.predicate.terms, {}):
                        atom = self.ground(rule.predicate, binding)
                        if atom not in state and self.holds(rule.condition, state, binding):  # type: ignore[arg-type]
                            state.add(atom)
                            changed = True
        return frozenset(state)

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
        amount = self.costs.get(name)
        if isinstance(amount, NumericFunction):
            term = self.ground(amount, binding)  # type: ignore[arg-type]
            if term not in self.values:
                return (f"its cost ({' '.join(term)}) is not set in the problem's (:init ...) (Fast Downward applies "
                        "no such step)")
        return action, binding

    def step_cost(self, action: Action, binding: Binding) -> int:
        """What an applicable step adds to the plan's cost, as Fast Downward counts it (1 without a total-cost metric)."""
        if not self.counts_costs:
            return 1
        amount = self.costs.get(str(action.name).lower())
        if amount is None:
            return 0
        if isinstance(amount, NumericFunction):
            return self.values[self.ground(amount, binding)]  # type: ignore[arg-type]
        return int(amount.value)  # a whole number: grail.pddl.parse refuses fractions in a domain

    def apply(self, action: Action, binding: Binding, state: frozenset[Atom]) -> frozenset[Atom]:
        adds: set[Atom] = set()
        deletes: set[Atom] = set()
        if action.effect is not None and not _is_empty(action.effect):
            self._collect(action.effect, state, dict(binding), adds, deletes)
        basic = {atom for atom in state if atom[0] not in self.derived_names} if self.derived_names else state
        return self.with_derived((basic - deletes) | adds)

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


def _cost_effects(domain: Domain) -> dict[str, NumericValue | NumericFunction]:
    """Each action's cost amount as Fast Downward reads it: its last top-level ``(increase (total-cost) ...)``.

    A step whose amount is a function the problem does not set is not applied (Fast Downward
    grounds no such step, with or without a metric).
    """
    costs: dict[str, NumericValue | NumericFunction] = {}
    for action in domain.actions:
        parts = action.effect.operands if isinstance(action.effect, And) else [action.effect]
        for part in parts:
            if (isinstance(part, Increase) and str(getattr(part.operands[0], "name", "")) == "total-cost"
                    and isinstance(part.operands[1], (NumericValue, NumericFunction))):
                costs[str(action.name).lower()] = part.operands[1]
    return costs


def _counts_costs(problem: Problem) -> bool:
    """Whether the plan's cost is its steps' costs (``(:metric minimize (total-cost))``) or its length (no metric)."""
    metric = getattr(problem, "metric", None)
    if metric is None:
        return False
    expression = metric.expression
    if not (isinstance(metric, Metric) and metric.optimization == Metric.MINIMIZE
            and isinstance(expression, NumericFunction) and str(expression.name) == "total-cost"):
        raise PlanningError(f"Invalid metric definition. Got: (:metric {metric}) (Fast Downward reads only "
                            "(:metric minimize (total-cost)))")
    return True


def _function_values(problem: Problem) -> dict[Atom, int]:
    """The problem's ``(= (road-length a b) 50)`` facts; a fraction or a negative number is refused as
    Fast Downward refuses it."""
    values: dict[Atom, int] = {}
    for fact in problem.init:
        if isinstance(fact, FunctionEqualTo) and isinstance(fact.operands[0], NumericFunction):
            function, value = fact.operands
            number = value.value if isinstance(value, NumericValue) else None
            words = ("Illegal assignment in initial state specification." if number is None else
                     "Negative numbers are not allowed." if number < 0 else
                     "Fractional numbers are not supported." if number != int(number) else "")
            if words:
                raise PlanningError(f"PDDL problem {problem.name}: {words} Got: {fact} (Fast Downward refuses it too)")
            values[(str(function.name).lower(), *(str(term.name).lower() for term in function.terms))] = int(number)
    return values


def _strata(rules: Sequence[DerivedPredicate], derived: frozenset[str]) -> list[list[DerivedPredicate]]:
    """The derived-predicate rules in evaluation order: a predicate used negated by a rule is
    complete before that rule runs (PDDL's stratification); a negative cycle raises PlanningError."""
    level = {name: 0 for name in derived}
    uses = [(str(rule.predicate.name).lower(), _derived_uses(rule.condition, derived, True)) for rule in rules]
    for _ in range(len(derived) + 1):
        changed = False
        for head, used in uses:
            for name, positive in used:
                needed = level[name] + (0 if positive else 1)
                if level[head] < needed:
                    level[head], changed = needed, True
        if not changed:
            break
    else:
        raise PlanningError("the derived predicates are not stratified: one depends on its own negation")
    by_level: dict[int, list[DerivedPredicate]] = {}
    for rule in rules:
        by_level.setdefault(level[str(rule.predicate.name).lower()], []).append(rule)
    return [by_level[key] for key in sorted(by_level)]


def _derived_uses(formula: object, derived: frozenset[str], positive: bool) -> list[tuple[str, bool]]:
    """(derived predicate, used un-negated?) for each occurrence in a condition."""
    if isinstance(formula, Predicate):
        name = str(formula.name).lower()
        return [(name, positive)] if name in derived else []
    if isinstance(formula, Not):
        return _derived_uses(formula.argument, derived, not positive)
    if isinstance(formula, Imply):
        first, *rest = formula.operands
        return [*_derived_uses(first, derived, not positive),
                *(use for part in rest for use in _derived_uses(part, derived, positive))]
    if isinstance(formula, (And, Or)):
        return [use for part in formula.operands for use in _derived_uses(part, derived, positive)]
    if isinstance(formula, (ExistsCondition, ForallCondition)):
        return _derived_uses(formula.condition, derived, positive)
    return []


def _is_empty(formula: object) -> bool:
    """True for the pddl parser's stand-ins for "()" / "(and)": no condition, no effect."""
    return isinstance(formula, (And, Or)) and not formula.operands
