"""Ground a normalized STRIPS task (with conditional effects) into Fast Downward's SAS format directly.

Fast Downward's translator spends most of a small task's ~19 ms on its general machinery: a
Datalog program for relaxed reachability, invariant synthesis for multi-valued variables, and
its simplifications. A 10x10 maze is ~170 ground operators; grounding it here takes a few ms.
This module works on the task as Fast Downward's own parser and normalizer left it (so what is
read is what Fast Downward reads, and GRAIL's validator, which parses with the ``pddl`` library,
still shares nothing with what made the plan). It covers the fragment GRAIL's domains use:
typed parameters and constants, positive and negative preconditions, equality, conditional and
universally quantified (``forall``) effects, unit costs, conjunctive goals of atoms. Anything else
(derived predicates and what normalization compiles into them, action costs, negative goals) and
every task it finds unsolvable or trivial is given back (:func:`sas_text` returns None) for Fast
Downward's translator, which then says what it always says.

A parameter constrained only by fluents is ground over every object of its type (the translator's
relaxed reachability prunes such bindings; this grounder does not), so a task with many such
parameters asks for the full object product: seven over 15 objects are 170 million bindings. The
bindings are counted before they are made, and past ``bound`` :class:`OverBound` hands the task to
the translator at the cost of counting.

The encoding differs from the translator's in one way that matters: every reachable fluent atom
a goal depends on (the translator's causal-graph filter) is a binary variable (no mutex groups), so
the same states are searched, but a search may pick another of several equally good plans, and
each state is larger, which a search that expands many pays for. Semantics are PDDL's: effect
conditions are read in the state before the step, and an atom both added and deleted is true.

Run inside the translator worker (:mod:`grail.pddl.translate_worker`), with Fast Downward's
``translate`` package importable; imports nothing of GRAIL's.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from collections.abc import Iterable, Iterator
from typing import NamedTuple

Atom = tuple  # (predicate, arg, ...): a ground atom


class Grounded(NamedTuple):
    """A task in Fast Downward's SAS format, with the counts the translator prints."""

    text: str
    variables: int
    operators: int


class OutsideFragment(Exception):
    """The task uses something this grounder does not cover: Fast Downward's translator takes it."""


class OverBound(Exception):
    """Grounding the task would test more bindings than the bound allows: the translator takes it."""


def sas_text(task, bound: int) -> Grounded | None:  # noqa: ANN001 - a fast_downward.translate.pddl.Task
    """The SAS task of a normalized task, or None when Fast Downward's translator must translate
    it (outside the fragment, or unsolvable or trivial, which the translator reports).

    Raises :class:`OverBound` when more than ``bound`` bindings (of action parameters, join steps
    and ``forall`` variables) would be tested; the message says how many."""
    try:
        return _Grounding(task, bound).sas()
    except OutsideFragment:
        return None


def _literals(condition) -> list:  # noqa: ANN001
    """The literals of a normalized condition (a literal, a conjunction of literals, or true)."""
    from fast_downward.translate import pddl

    if isinstance(condition, pddl.Truth):
        return []
    if isinstance(condition, pddl.Literal):
        return [condition]
    if isinstance(condition, pddl.Conjunction) and all(isinstance(p, pddl.Literal) for p in condition.parts):
        return list(condition.parts)
    raise OutsideFragment(type(condition).__name__)


class _Grounding:
    def __init__(self, task, bound: int) -> None:  # noqa: ANN001
        from fast_downward.translate import pddl

        self.bound, self.work, self._action = bound, 0, ""  # bindings allowed, counted so far; whose

        if task.axioms or task.use_min_cost_metric or task.functions and any(
                isinstance(fact, pddl.Assign) for fact in task.init):
            raise OutsideFragment("axioms, costs or numeric fluents")
        self.task = task
        supertypes = {t.name: t.supertype_names for t in task.types}
        self.objects_of: dict[str, list[str]] = defaultdict(list)
        for obj in task.objects:
            for type_name in (obj.type_name, *supertypes.get(obj.type_name, ())):
                self.objects_of[type_name].append(obj.name)
        self.fluent = {effect.literal.predicate for action in task.actions for effect in action.effects}
        self.static: dict[str, set[tuple]] = defaultdict(set)
        self._indexes: dict[tuple, dict[tuple, list[tuple]]] = {}
        self.init: set[Atom] = set()
        for fact in task.init:
            if fact.predicate in self.fluent:
                self.init.add((fact.predicate, *fact.args))
            else:
                self.static[fact.predicate].add(fact.args)

    # -- grounding -----------------------------------------------------------------------------

    def _spend(self, bindings: int, what: str) -> None:
        """Count ``bindings`` about to be tested; past the bound, stop before testing them."""
        self.work += bindings
        if self.work > self.bound:
            raise OverBound(f"{what} would take {self.work:,} bindings, over the bound of {self.bound:,}")

    def _holds_static(self, literal, binding: dict[str, str]) -> bool:  # noqa: ANN001
        args = tuple(binding.get(a, a) for a in literal.args)
        if literal.predicate == "=":
            true = args[0] == args[1]
        else:
            true = args in self.static[literal.predicate]
        return true != literal.negated

    def _bindings(self, parameters, joined: list, weight: int) -> Iterator[dict[str, str]]:  # noqa: ANN001
        """Every binding of ``parameters`` to objects of their types that makes the ``joined``
        literals (static, positive) true: a join over the static facts, then the unbound parameters.
        Each binding counts ``weight`` against the bound (itself and its ``forall`` instances)."""
        types = {p.name: p.type_name for p in parameters}
        everything = len(self.task.objects)
        joins = self._join(joined, {})
        bound = set(joins[0]) if joins else set()  # every binding of the join binds the same variables
        checked = [(p, self._typed(t)) for p, t in types.items() if p in bound and len(self._typed(t)) != everything]
        free = [p for p in types if p not in bound]
        free_values = [self.objects_of[types[p]] for p in free]
        for p, objects in checked:  # one pass per typed parameter (no generator per binding)
            joins = [binding for binding in joins if binding[p] in objects]
        self._spend(len(joins) * math.prod(len(values) for values in free_values) * weight, f"action {self._action}")
        if not free:
            yield from joins
            return
        for binding in joins:
            for values in itertools.product(*free_values):
                yield {**binding, **dict(zip(free, values))}

    def _typed(self, type_name: str) -> set[str]:
        cache = self.__dict__.setdefault("_typed_sets", {})
        if type_name not in cache:
            cache[type_name] = set(self.objects_of[type_name])
        return cache[type_name]

    def _join(self, literals: list, binding: dict[str, str]) -> list[dict[str, str]]:
        """The bindings that make every literal (static, positive) true: literals in an order where
        each shares the most arguments with those before it, each looked up in an index of its
        predicate's facts on the arguments known by then."""
        plan, known = [], set(binding)
        left = list(literals)
        while left:
            first = max(left, key=lambda lit: (sum(1 for a in lit.args if not a.startswith("?") or a in known),
                                               -len(self.static[lit.predicate])))
            left.remove(first)
            bound = tuple(i for i, a in enumerate(first.args) if not a.startswith("?") or a in known)
            plan.append((first, bound, self._index(first.predicate, bound)))
            known.update(a for a in first.args if a.startswith("?"))
        return self._joined(plan, binding)

    def _index(self, predicate: str, positions: tuple[int, ...]) -> dict[tuple, list[tuple]]:
        key = (predicate, positions)
        if key not in self._indexes:
            index: dict[tuple, list[tuple]] = defaultdict(list)
            for args in self.static[predicate]:
                index[tuple(args[i] for i in positions)].append(args)
            self._indexes[key] = index
        return self._indexes[key]

    def _joined(self, plan: list, binding: dict[str, str]) -> list[dict[str, str]]:
        """The bindings extending ``binding`` that satisfy the plan's literals, one literal at a time
        (breadth first: a list per step, each no longer than the result, and no generator per binding)."""
        bindings = [binding]
        for literal, bound, index in plan:
            key_terms = [literal.args[i] for i in bound]
            variables = [(i, term) for i, term in enumerate(literal.args) if term.startswith("?") and i not in bound]
            if not variables:  # every argument is known: the literal only filters
                bindings = [known for known in bindings
                            if tuple([known.get(term, term) for term in key_terms]) in index]
                continue
            extended_all = []
            for known in bindings:
                for args in index.get(tuple([known.get(term, term) for term in key_terms]), ()):
                    extended = dict(known)
                    for i, term in variables:
                        if extended.setdefault(term, args[i]) != args[i]:
                            break
                    else:
                        extended_all.append(extended)
            bindings = extended_all
            self._spend(len(bindings), f"action {self._action}")
        return bindings

    def ground_actions(self) -> list[dict]:
        """Every action binding whose static preconditions hold, with its fluent precondition
        (atom -> required truth) and its ground effects."""
        found = []
        for action in self.task.actions:
            self._action = action.name  # named when the bound stops the grounding
            literals = _literals(action.precondition)
            joined = [lit for lit in literals if not lit.negated and lit.predicate not in self.fluent
                      and lit.predicate != "="]
            statics, fluents = self._split([lit for lit in literals if lit not in joined])
            templates = [self._effect_template(effect) for effect in action.effects]
            # effects without a condition or a forall (most) are ground in one step, the others by _ground_effect
            plain = [(t[4], t[5], t[6]) for t in templates if not (t[0] or t[2] or t[3])]
            others = [t for t in templates if t[0] or t[2] or t[3]]
            external = [p.name for p in action.parameters[:action.num_external_parameters]]
            forall = sum(math.prod(len(domain) for domain in t[1]) for t in others if t[0])  # instances a binding
            for binding in self._bindings(action.parameters, joined, 1 + forall):
                pre = self._fluent_condition(statics, fluents, binding)
                if pre is not None:
                    get = binding.get
                    ground: list[tuple[dict, Atom, bool]] = [({}, (predicate, *map(get, args, args)), add)
                                                             for predicate, args, add in plain]
                    for template in others:
                        self._ground_effect(template, binding, ground)
                    # named as the translator names it: "turn_left " for an action without parameters
                    found.append({"name": f"{action.name} {' '.join([binding[p] for p in external])}", "pre": pre,
                                  "effects": ground})
        return found

    def _split(self, literals: list) -> tuple[list, list[tuple[str, tuple, bool]]]:
        """The static literals, and the fluent ones as (predicate, terms, positive?)."""
        return ([lit for lit in literals if lit.predicate not in self.fluent],
                [(lit.predicate, lit.args, not lit.negated) for lit in literals if lit.predicate in self.fluent])

    def _fluent_condition(self, statics: list, fluents: list, binding: dict[str, str]) -> dict[Atom, bool] | None:
        """A condition's fluent part under ``binding`` (atom -> required truth); None when its
        static part is false or it asks for p and not p."""
        if statics and not all(self._holds_static(lit, binding) for lit in statics):
            return None
        get = binding.get
        condition: dict[Atom, bool] = {}
        for predicate, args, true in fluents:
            if condition.setdefault((predicate, *map(get, args, args)), true) != true:
                return None
        return condition

    def _effect_template(self, effect) -> tuple:  # noqa: ANN001
        statics, fluents = self._split(_literals(effect.condition))
        names = [p.name for p in effect.parameters]
        domains = [self.objects_of[p.type_name] for p in effect.parameters]
        return names, domains, statics, fluents, effect.literal.predicate, effect.literal.args, not effect.literal.negated

    def _ground_effect(self, template: tuple, binding: dict[str, str], ground: list) -> None:
        """Append the ground instances of one effect to ``ground``: (fluent condition, atom, added?)."""
        names, domains, statics, fluents, predicate, args, add = template
        if not names:  # no forall: one instance (most effects)
            condition = self._fluent_condition(statics, fluents, binding) if statics or fluents else {}
            if condition is not None:
                ground.append((condition, (predicate, *map(binding.get, args, args)), add))
            return
        for values in itertools.product(*domains):
            full = dict(binding, **dict(zip(names, values)))
            condition = self._fluent_condition(statics, fluents, full)
            if condition is not None:
                ground.append((condition, (predicate, *map(full.get, args, args)), add))

    # -- relaxed reachability --------------------------------------------------------------------

    def reachable(self, actions: list[dict]) -> tuple[set[Atom], list[dict]]:
        """The fluent atoms and actions reachable when deletes and negative conditions are ignored:
        each action (then each of its add effects) waits for the count of its atoms not reached yet."""
        reached = set(self.init)
        waiting: dict[Atom, list[int]] = defaultdict(list)
        rules: list[list] = []  # [atoms still missing, action index, effect index or -1 for the action]
        queue: list[Atom] = []
        on = [False] * len(actions)

        def wait_or_fire(needs: Iterable[Atom], index: int, effect: int) -> None:
            missing = [atom for atom in needs if atom not in reached]
            if not missing:
                fire(index, effect)
                return
            rules.append([len(missing), index, effect])
            for atom in missing:
                waiting[atom].append(len(rules) - 1)

        def fire(index: int, effect: int) -> None:
            effects = actions[index]["effects"]
            if effect >= 0:
                atom = effects[effect][1]
                if atom not in reached:
                    reached.add(atom)
                    queue.append(atom)
                return
            on[index] = True
            for e, (condition, atom, add) in enumerate(effects):
                if not add:
                    continue
                if not condition:  # an unconditional add (most): reached with the action
                    if atom not in reached:
                        reached.add(atom)
                        queue.append(atom)
                else:
                    wait_or_fire([atom for atom, true in condition.items() if true], index, e)

        for index, action in enumerate(actions):
            wait_or_fire((atom for atom, true in action["pre"].items() if true), index, -1)
        while queue:
            for r in waiting.pop(queue.pop(), ()):
                rule = rules[r]
                rule[0] -= 1
                if rule[0] == 0:
                    fire(rule[1], rule[2])
        return reached, [action for action, reachable in zip(actions, on) if reachable]

    # -- the SAS task ----------------------------------------------------------------------------

    def sas(self) -> Grounded | None:
        goal_literals = _literals(self.task.goal)
        if not goal_literals or any(lit.negated for lit in goal_literals):
            raise OutsideFragment("an empty or negative goal")
        actions = self.ground_actions()
        reached, on = self.reachable(actions)
        goal = []
        for lit in goal_literals:
            if lit.predicate not in self.fluent:
                if not self._holds_static(lit, {}):
                    return None  # trivially false goal: the translator says so
                continue
            atom = (lit.predicate, *lit.args)
            if atom not in reached:
                return None  # no relaxed solution: the translator says so
            goal.append(atom)
        if not goal:
            return None  # the goal holds initially: the translator's trivial task
        var = {atom: i for i, atom in enumerate(sorted(reached))}
        operators = [op for op in (_operator(action, var) for action in on) if op is not None]
        necessary = _necessary(operators, [var[atom] for atom in goal])
        atoms = [atom for atom in sorted(reached) if var[atom] in necessary]
        renumbered = {var[atom]: i for i, atom in enumerate(atoms)}
        # sorted by name, as the translator sorts them: the search meets them, and breaks ties, in this order
        kept = sorted((lines for lines in (_operator_lines(op, renumbered) for op in operators) if lines is not None),
                      key=lambda lines: (lines[1], lines))
        lines = ["begin_version", "3", "end_version", "begin_metric", "0", "end_metric", str(len(atoms))]
        for i, atom in enumerate(atoms):
            shown = f"{atom[0]}({', '.join(atom[1:])})"
            lines += ["begin_variable", f"var{i}", "-1", "2", f"Atom {shown}", f"NegatedAtom {shown}", "end_variable"]
        lines += ["0", "begin_state", *("0" if atom in self.init else "1" for atom in atoms), "end_state",
                  "begin_goal", str(len(goal)), *sorted(f"{renumbered[var[atom]]} 0" for atom in goal), "end_goal",
                  str(len(kept))]
        for op in kept:
            lines += op
        lines.append("0")
        return Grounded("\n".join(lines) + "\n", len(atoms), len(kept))


Operator = tuple  # (name, prevail [(variable, value)], effects [(condition, variable, value before, value after)])


def _operator(action: dict, var: dict[Atom, int]) -> Operator | None:
    """One operator, or None when it has no effect; atoms outside ``var`` are never true."""
    get = var.get
    pre: dict[int, int] = {}
    for atom, true in action["pre"].items():
        v = get(atom)
        if v is not None:
            pre[v] = 0 if true else 1
        elif true:
            return None  # needs an atom that is never true (not for a reachable action: kept for safety)
    effects = action["effects"]
    for condition, _, _ in effects:
        if condition:
            kept = _effects(effects, var, pre)
            break
    else:  # most operators: the same, in fewer steps
        kept = _unconditional(effects, var, pre)
    if not kept:
        return None
    affected = {v for _, v, _ in kept}
    prevail = sorted([(v, val) for v, val in pre.items() if v not in affected])
    return action["name"], prevail, [(cond, v, pre.get(v, -1), post) for cond, v, post in kept]


def _necessary(operators: list[Operator], goal: list[int]) -> set[int]:
    """The variables a goal variable depends on in the causal graph (arcs from each operator's
    precondition and effect condition to its effects), as the translator keeps them: the others
    change nothing a plan needs, and searching their combinations multiplies the states."""
    predecessors: dict[int, set[int]] = defaultdict(set)
    for _, prevail, effects in operators:
        sources = [v for v, _ in prevail] + [v for _, v, before, _ in effects if before != -1]
        for cond, target, _, _ in effects:
            predecessors[target].update(source for source in itertools.chain(sources, (v for v, _ in cond))
                                        if source != target)
    necessary, stack = set(goal), list(goal)
    while stack:
        for source in predecessors[stack.pop()]:
            if source not in necessary:
                necessary.add(source)
                stack.append(source)
    return necessary


def _operator_lines(operator: Operator, renumbered: dict[int, int]) -> list[str] | None:
    """An operator's lines with only the ``renumbered`` variables (old -> new number); None if it
    then changes nothing (every effect on it is on a variable no goal depends on)."""
    name, prevail, effects = operator
    effects = [effect for effect in effects if effect[1] in renumbered]
    if not effects:
        return None
    # what an effect on a kept variable reads is kept too (a goal depends on it)
    lines = ["begin_operator", name, str(len(prevail)), *(f"{renumbered[v]} {val}" for v, val in prevail),
             str(len(effects))]
    for cond, v, before, after in effects:
        shown = "".join([f"{renumbered[cv]} {cval} " for cv, cval in cond])
        lines.append(f"{len(cond)} {shown}{renumbered[v]} {before} {after}")
    lines += ("1", "end_operator")
    return lines


def _unconditional(effects: list, var: dict[Atom, int], pre: dict[int, int]) -> list:
    """:func:`_effects` for effects without conditions: an atom both added and deleted is added."""
    get = var.get
    added, deleted = set(), set()
    for _, atom, add in effects:
        (added if add else deleted).add(get(atom))
    return sorted([((), v, 0) for v in added if v is not None and pre.get(v) != 0]
                  + [((), v, 1) for v in deleted if v is not None and v not in added and pre.get(v) != 1])


def _effects(effects: list, var: dict[Atom, int], pre: dict[int, int]) -> list:
    """The operator's effects as sorted (condition, variable, value), without those that change nothing."""
    get = var.get
    adds: dict[int, list[tuple[tuple[int, int], ...]]] = {}  # variable -> its effects' conditions, sorted
    dels: dict[int, list[tuple[tuple[int, int], ...]]] = {}
    for condition, atom, add in effects:
        v = get(atom)
        if v is None:
            continue  # deletes an atom that is never true (or adds one outside the reachable atoms)
        if condition:
            cond = _condition(condition, var, pre)
            if cond is None:
                continue  # it never fires
            key = tuple(sorted(cond.items()))
        else:
            key = ()
        (adds if add else dels).setdefault(v, []).append(key)
    found = {(key, v, 0) for v, keys in adds.items() for key in keys}
    for v, keys in dels.items():
        added = adds.get(v)
        for key in keys:
            if added is None:  # nothing adds it back: the delete fires as it is
                found.add((key, v, 1))
            else:
                found.update((tuple(sorted(c.items())), v, 1)
                             for c in _unless_added([dict(a) for a in added], dict(key)))
    # an unconditional effect that sets what the precondition already requires changes nothing
    return sorted([e for e in found if e[0] or pre.get(e[1]) != e[2]])


def _condition(condition: dict[Atom, bool], var: dict[Atom, int], pre: dict[int, int]) -> dict[int, int] | None:
    """An effect condition as variable values, without what the precondition implies; None if it
    can never hold (it needs an atom that is never true, or contradicts the precondition)."""
    cond: dict[int, int] = {}
    for atom, true in condition.items():
        if atom not in var:
            if true:
                return None
            continue  # "not p" for a p that is never true
        v, val = var[atom], 0 if true else 1
        if v in pre:
            if pre[v] != val:
                return None
            continue
        cond[v] = val
    return cond


def _unless_added(add_conditions: Iterable[dict[int, int]], cond: dict[int, int]) -> Iterator[dict[int, int]]:
    """The conditions under which a delete effect (condition ``cond``) fires and no add effect on the
    same atom does: ``cond`` and, for each add condition, one of its values negated."""
    choices = []
    for added in add_conditions:
        if not added:
            return  # added unconditionally: the delete never wins
        choices.append([(v, 1 - val) for v, val in added.items()])
    for picked in itertools.product(*choices):
        merged = dict(cond)
        if all(merged.setdefault(v, val) == val for v, val in picked):
            yield merged
