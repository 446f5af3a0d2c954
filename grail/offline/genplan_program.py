"""The generalized-planner skill's program: a generic ``get_plan`` for any domain (NOT a language model).

The program holds the domain's actions as data and does a breadth-first search over the
problem's own atoms; nothing in it knows about mazes, cells or directions, so another domain
gives another ``ACTIONS`` table. It is assembled from a fixed set of functions, each registered
right and, where a mistake of :data:`~grail.offline.mistakes.MISTAKES` lives in it, wrong too.
"""

from __future__ import annotations

import pprint

from grail.offline.genplan_domain import DomainModel
from grail.offline.mistakes import MISTAKES

_FUNCTIONS: dict[str, tuple[str, str | None]] = {}


def _function(name: str, right: str, mistake: list[tuple[str, str]] | None = None) -> None:
    """Register a function of the program; ``mistake`` lists the edits (old, new) that make it wrong."""
    right = right.strip("\n") + "\n"
    wrong = None
    if mistake:
        wrong = right
        for old, new in mistake:
            assert old in wrong, f"{name}: mistake edit does not apply"
            wrong = wrong.replace(old, new, 1)
    _FUNCTIONS[name] = (right, wrong)


_function("read_problem", '''
def read_problem(objects, init, goal):
    """The problem as sets and indexes: fixed atoms, the start state, the goal, objects by type."""
    static, changing = [], []
    for predicate, *arguments in init:
        atom = (predicate, *arguments)
        (changing if predicate in FLUENTS else static).append(atom)
    index = {}
    for atom in static:
        index.setdefault((atom[0],), []).append(atom)
        for position, value in enumerate(atom[1:]):
            index.setdefault((atom[0], position, value), []).append(atom)
    by_type = {}
    for name, kind in objects.items():
        while kind is not None:
            by_type.setdefault(kind, []).append(name)
            kind = SUPERTYPES.get(kind, "object") if kind != "object" else None
    return {"static": set(static), "index": index, "start": frozenset(changing),
            "goal": [tuple(atom) for atom in goal], "by_type": by_type,
            "typed": {kind: set(names) for kind, names in by_type.items()}}
''', mistake=[
    ('    for predicate, *arguments in init:\n        atom = (predicate, *arguments)\n',
     '    for predicate, argument in init:\n        atom = (predicate, argument)\n')])

_function("holds", '''
def value(term, binding):
    return binding[term] if term.startswith("?") else term


def ground(predicate, arguments, binding):
    return (predicate, *(value(term, binding) for term in arguments))


def holds(formula, state, problem, binding):
    """Whether the formula is true in the state under the binding (closed world)."""
    kind = formula[0]
    if kind == "atom":
        atom = ground(formula[1], formula[2], binding)
        return atom in state or atom in problem["static"]
    if kind == "and":
        return all(holds(part, state, problem, binding) for part in formula[1])
    if kind == "or":
        return any(holds(part, state, problem, binding) for part in formula[1])
    if kind == "not":
        return not holds(formula[1], state, problem, binding)
    if kind == "imply":
        return not holds(formula[1], state, problem, binding) or holds(formula[2], state, problem, binding)
    if kind == "=":
        return value(formula[1], binding) == value(formula[2], binding)
    raise ValueError(f"unknown formula {formula!r}")


def conjuncts(formula):
    if formula[0] == "and":
        return [atom for part in formula[1] for atom in conjuncts(part)]
    return [formula]
''')

_function("bindings", '''
def bindings(action, state, problem):
    """Every binding of the action's parameters under which its precondition holds in the state."""
    types = dict(action["parameters"])
    atoms = [part for part in conjuncts(action["precondition"]) if part[0] == "atom"]
    atoms.sort(key=lambda part: part[1] not in FLUENTS)  # the few changing atoms first
    found = []
    extend(atoms, {}, state, problem, types, found)
    return [binding for binding in found if holds(action["precondition"], state, problem, binding)]
''', mistake=[
    ('    atoms = [part for part in conjuncts(action["precondition"]) if part[0] == "atom"]\n    atoms.sort(key=lambda part: part[1] not in FLUENTS)  # the few changing atoms first\n',
     '    atoms = [part for part in conjuncts(action["precondition"]) if part[0] == "atom" and part[1] in FLUENTS]\n'),
    ('    return [binding for binding in found if holds(action["precondition"], state, problem, binding)]\n',
     '    return found\n')])

_function("extend", '''
def extend(atoms, binding, state, problem, types, found):
    """Bind parameters by matching the precondition's atoms one by one, then the rest by type."""
    if not atoms:
        free = [name for name in types if name not in binding]
        assign(free, binding, problem, types, found)
        return
    predicate, arguments = atoms[0][1], atoms[0][2]
    for atom in candidates(predicate, arguments, binding, state, problem):
        extended = match(arguments, atom, binding, problem, types)
        if extended is not None:
            extend(atoms[1:], extended, state, problem, types, found)


def candidates(predicate, arguments, binding, state, problem):
    """The atoms of a predicate that could match, narrowed by an argument already known."""
    if predicate in FLUENTS:
        return sorted(atom for atom in state if atom[0] == predicate)
    best = problem["index"].get((predicate,), [])
    for position, term in enumerate(arguments):
        known = binding.get(term) if term.startswith("?") else term
        if known is not None:
            narrowed = problem["index"].get((predicate, position, known), [])
            if len(narrowed) < len(best):
                best = narrowed
    return best


def match(arguments, atom, binding, problem, types):
    """The binding extended so that the arguments equal the atom's, or None."""
    if len(atom) != len(arguments) + 1:
        return None
    extended = dict(binding)
    for term, item in zip(arguments, atom[1:]):
        if not term.startswith("?"):
            if term != item:
                return None
        elif term in extended:
            if extended[term] != item:
                return None
        elif item in problem["typed"].get(types.get(term, "object"), ()):
            extended[term] = item
        else:
            return None
    return extended


def assign(free, binding, problem, types, found):
    """Give the parameters no atom bound every object of their type."""
    if not free:
        found.append(binding)
        return
    for name in problem["by_type"].get(types[free[0]], []):
        assign(free[1:], {**binding, free[0]: name}, problem, types, found)
''')

_function("apply_effects", '''
def apply_effects(action, state, problem, binding):
    """The state after the step: conditions read the state before it; deletions, then additions."""
    added, deleted = set(), set()
    for condition, adds, dels in action["effects"]:
        if condition is None or holds(condition, state, problem, binding):
            added.update(ground(predicate, arguments, binding) for predicate, arguments in adds)
            deleted.update(ground(predicate, arguments, binding) for predicate, arguments in dels)
    return frozenset((state - deleted) | added)
''', mistake=[
    ('def apply_effects(action, state, problem, binding):\n',
     'def apply_effects(action, state, problem, binding)\n')])

_function("format_step", '''
def format_step(action, binding):
    """The step as PDDL: (name object ...), the objects in the order of the parameters."""
    return "(" + " ".join([action["name"], *(binding[name] for name, _ in action["parameters"])]) + ")"
''', mistake=[
    ('    return "(" + " ".join([action["name"], *(binding[name] for name, _ in action["parameters"])]) + ")"\n',
     '    return "(" + " ".join([action["name"], *(name for name, _ in action["parameters"])]) + ")"\n')])

_function("successors", '''
def successors(state, problem):
    """(step, next state) for every applicable ground action, in a fixed order."""
    for action in ACTIONS:
        for binding in bindings(action, state, problem):
            yield format_step(action, binding), apply_effects(action, state, problem, binding)
''')

_function("search", '''
def search(problem):
    """Breadth-first search from the start state; the plan, or None when no state reached holds the goal."""
    start = problem["start"]
    parents = {start: None}
    if goal_reached(start, problem):
        return []
    queue = deque([start])
    while queue:
        state = queue.popleft()
        for step, following in successors(state, problem):
            if following in parents:
                continue
            parents[following] = (state, step)
            if goal_reached(following, problem):
                return extract_plan(parents, following)
            queue.append(following)
    return None
''', mistake=[
    ('        state = queue.popleft()\n',
     '        state = queue[0]\n')])

_function("goal_reached", '''
def goal_reached(state, problem):
    return all(atom in state or atom in problem["static"] for atom in problem["goal"])
''')

_function("extract_plan", '''
def extract_plan(parents, state):
    """The steps from the start state to this one, read back along the parents."""
    path = [state]
    while parents[path[-1]] is not None:
        path.append(parents[path[-1]][0])
    path.reverse()
    return [parents[following][1] for following in path[1:]]
''', mistake=[
    ('    return [parents[following][1] for following in path[1:]]\n',
     '    return [parents[following][1] for following in path[1:-1]]\n')])

_function("get_plan", '''
def get_plan(objects, init, goal):
    """A shortest plan (list of PDDL steps) for the problem, or [] when the search finds none."""
    problem = read_problem(objects, init, goal)
    plan = search(problem)
    return plan if plan is not None else []
''')


def _actions_literal(domain: DomainModel) -> str:
    table = [{"name": a.name, "parameters": [list(p) for p in a.parameters], "precondition": a.precondition,
              "effects": [[c, [list(x) for x in adds], [list(x) for x in dels]] for c, adds, dels in a.effects]}
             for a in domain.actions]
    return pprint.pformat(table, width=110, sort_dicts=False)


def _set_literal(names: tuple[str, ...]) -> str:
    """A set literal in the given order (a set's own repr depends on string hashing)."""
    return "{" + ", ".join(map(repr, names)) + "}" if names else "set()"


def program(domain: DomainModel, faults: frozenset[str] = frozenset()) -> str:
    """The whole program for the domain, with the named mistakes (keys of :data:`MISTAKES`) in it."""
    wrong_functions = {MISTAKES[f][0] for f in faults}
    fluents = domain.fluents
    fixed = [name for name, _ in domain.predicates if name not in fluents]
    header = (
        f'"""get_plan for the PDDL domain {domain.name}: breadth-first search over the problem\'s own atoms.\n\n'
        f"A state is the set of atoms of the predicates the actions change ({', '.join(fluents)}); the other\n"
        f"atoms ({', '.join(fixed) or 'none'}) are fixed by the problem's initial state and indexed once.\n"
        '"""\n\n'
        "from collections import deque\n\n"
        "# The domain's actions as data. A formula is (\"atom\", predicate, arguments), (\"and\", parts),\n"
        "# (\"or\", parts), (\"not\", part), (\"imply\", condition, consequence) or (\"=\", a, b); an argument\n"
        "# starting with \"?\" is a parameter. Each effect is [condition or None, added atoms, deleted atoms].\n"
        f"ACTIONS = {_actions_literal(domain)}\n"
        f"SUPERTYPES = {pprint.pformat(domain.supertypes, width=110, sort_dicts=False)}\n"
        f"FLUENTS = {_set_literal(fluents)}\n"
    )
    parts = [header]
    for name, (right, wrong) in _FUNCTIONS.items():
        parts.append(wrong if name in wrong_functions and wrong else right)
    return "\n\n".join(parts)
