"""Offline responder skill for the generalized-planner prompts (NOT a language model).

It answers the three prompts of the Silver et al. (2024) style dialogue, from their text only:

1. the strategy request (``prompts/genplan_strategy.txt``): it reads the PDDL domain written in
   the prompt (its own small s-expression reader, not the framework's parser), and replies with a
   summary of each action (what it needs, what it changes) and a strategy in words;
2. the code request (``prompts/genplan.txt``): it writes a Python ``get_plan(objects, init,
   goal)`` that holds the domain's actions as data and does a breadth-first search over the
   problem's own atoms. The code is generic: nothing in it knows about mazes, cells or
   directions; another domain gives another ``ACTIONS`` table;
3. a debug request (``prompts/genplan_debug.txt``): it reads the feedback (the category, the line
   numbers and function names of a traceback), finds the function of its previous program the
   feedback points at, and rewrites that function. A function the feedback does not point at is
   left as it was; when it finds nothing to change it says so and returns the same program.

The setting ``genplan_mistake`` makes the FIRST program carry one realistic mistake (see
:data:`MISTAKES`; each produces one feedback category). ``walk`` goes through all of them: the
program of attempt k (counted from the conversation) carries the k-th mistake, while the fix of
the previous one is still derived from the feedback, so every category is met once in turn.
"""

from __future__ import annotations

import pprint
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from grail.llm.offline import OfflineSettings

# mistake -> (the function of the program that carries it, what the fix says)
MISTAKES: dict[str, tuple[str, str]] = {
    "syntax": ("apply_effects", "the def line of apply_effects lacked its colon"),
    "exception": ("read_problem", "read_problem assumed every atom has exactly one argument"),
    "timeout": ("search", "search looked at the front of the queue without taking it off, so it never advanced"),
    "ill_formed": ("format_step", "format_step wrote the parameter names instead of the objects bound to them"),
    "inapplicable": ("bindings", ("bindings checked only the atoms that actions change and skipped the fixed ones "
                                  "and the rest of the precondition")),
    "goal": ("extract_plan", "extract_plan dropped the last step of the path"),
}
GENPLAN_MISTAKES: tuple[str, ...] = ("none", *MISTAKES, "walk")

# Which functions each feedback category makes the responder look at (a traceback adds its own).
_SUSPECTS: dict[str, tuple[str, ...]] = {
    "syntax error": (),
    "exception": ("read_problem",),
    "time-out": ("search",),
    "ill-formed plan step": ("format_step", "get_plan"),
    "inapplicable step": ("bindings", "successors", "apply_effects"),
    "goal not reached": ("extract_plan", "search", "goal_reached"),
    "no program": (),
}

_STRATEGY_MARK = "summarize the domain"
_CODE_MARK = "def get_plan(objects"
_DEBUG_MARK = "Failure category:"
_PDDL_BLOCK = re.compile(r"```pddl\s*\n(.*?)```", re.DOTALL)
_PYTHON_BLOCK = re.compile(r"```python\s*\n(.*?)```", re.DOTALL)


class GenplanPromptError(ValueError):
    """The conversation lacks what the responder needs (it then cannot answer, like a confused model)."""


def is_strategy_request(text: str) -> bool:
    return _STRATEGY_MARK in text and "```pddl" in text


def is_code_request(text: str) -> bool:
    return _CODE_MARK in text and "get_plan" in text and _DEBUG_MARK not in text


def is_debug_request(text: str) -> bool:
    return _DEBUG_MARK in text and "Correct the program" in text


# ---------------------------------------------------------------------------------------------
# Reading the domain from the prompt


@dataclass(frozen=True)
class Action:
    name: str
    parameters: tuple[tuple[str, str], ...]  # (?var, type)
    precondition: tuple
    effects: tuple[tuple[Any, tuple, tuple], ...]  # (condition or None, added atoms, deleted atoms)


@dataclass(frozen=True)
class DomainModel:
    name: str
    supertypes: dict[str, str | None]
    predicates: tuple[tuple[str, int], ...]
    actions: tuple[Action, ...]

    @property
    def fluents(self) -> tuple[str, ...]:
        """Predicates some action adds or deletes, in declaration order."""
        changed = {atom[0] for action in self.actions for _, adds, dels in action.effects for atom in (*adds, *dels)}
        return tuple(name for name, _ in self.predicates if name in changed) + \
            tuple(sorted(changed - {name for name, _ in self.predicates}))


def _sexpr(text: str) -> list:
    """The text's parenthesised expressions as nested lists of lower-case tokens (comments dropped)."""
    tokens = re.findall(r"\(|\)|[^\s()]+", re.sub(r";[^\n]*", " ", text).lower())
    stack: list[list] = [[]]
    for token in tokens:
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) == 1:
                raise GenplanPromptError("the PDDL in the prompt has an unmatched ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token)
    if len(stack) != 1:
        raise GenplanPromptError("the PDDL in the prompt has an unclosed '('")
    return stack[0]


def _typed_list(items: list) -> list[tuple[str, str]]:
    """``a b - t c`` -> [(a, t), (b, t), (c, object)]; ``(either ...)`` counts as object."""
    out, names, i = [], [], 0
    while i < len(items):
        item = items[i]
        if item == "-" and i + 1 < len(items):
            kind = items[i + 1] if isinstance(items[i + 1], str) else "object"
            out += [(name, kind) for name in names]
            names, i = [], i + 2
            continue
        if isinstance(item, str):
            names.append(item)
        i += 1
    return out + [(name, "object") for name in names]


def _formula(expr: Any) -> tuple:
    if not isinstance(expr, list):
        raise GenplanPromptError(f"a condition {expr!r} is not a parenthesised formula")
    if not expr or expr == ["and"]:
        return ("and", [])
    head, rest = expr[0], expr[1:]
    if head in ("and", "or"):
        return (head, [_formula(part) for part in rest])
    if head == "not":
        return ("not", _formula(rest[0]))
    if head == "imply":
        return ("imply", _formula(rest[0]), _formula(rest[1]))
    if head == "=":
        return ("=", rest[0], rest[1])
    if head in ("exists", "forall"):
        raise GenplanPromptError(f"quantified conditions ({head}) are beyond this responder")
    return ("atom", head, tuple(rest))


def _effects(expr: Any) -> tuple[tuple[Any, tuple, tuple], ...]:
    """Effects as (condition or None, adds, dels); the unconditional part first."""
    adds: list[tuple] = []
    dels: list[tuple] = []
    conditional: list[tuple[Any, tuple, tuple]] = []

    def walk(part: Any, into_adds: list, into_dels: list) -> None:
        if not isinstance(part, list) or not part:
            return
        head = part[0]
        if head == "and":
            for sub in part[1:]:
                walk(sub, into_adds, into_dels)
        elif head == "not":
            atom = part[1]
            into_dels.append((atom[0], tuple(atom[1:])))
        elif head == "when":
            cond_adds: list[tuple] = []
            cond_dels: list[tuple] = []
            walk(part[2], cond_adds, cond_dels)
            conditional.append((_formula(part[1]), tuple(cond_adds), tuple(cond_dels)))
        elif head == "forall":
            raise GenplanPromptError("forall effects are beyond this responder")
        elif head in ("increase", "decrease", "assign", "scale-up", "scale-down"):
            return  # numeric effects (action costs) do not change which atoms hold
        else:
            into_adds.append((head, tuple(part[1:])))

    walk(expr, adds, dels)
    head: list[tuple[Any, tuple, tuple]] = [(None, tuple(adds), tuple(dels))] if adds or dels else []
    return tuple(head + conditional)


def read_domain(text: str) -> DomainModel:
    """The domain in the first ```pddl block of the text."""
    block = _PDDL_BLOCK.search(text)
    if block is None:
        raise GenplanPromptError("the prompt holds no ```pddl block with the domain")
    forms = [f for f in _sexpr(block.group(1)) if isinstance(f, list) and f[:1] == ["define"]]
    if not forms:
        raise GenplanPromptError("the ```pddl block holds no (define (domain ...)) form")
    define = forms[0]
    name = define[1][1] if isinstance(define[1], list) and len(define[1]) > 1 else "domain"
    supertypes: dict[str, str | None] = {"object": None}
    predicates: list[tuple[str, int]] = []
    actions: list[Action] = []
    for part in define[2:]:
        if not isinstance(part, list) or not part:
            continue
        if part[0] == ":types":
            for child, parent in _typed_list(part[1:]):
                supertypes[child] = parent if parent != child else "object"
        elif part[0] == ":predicates":
            predicates += [(p[0], len(_typed_list(p[1:]))) for p in part[1:] if isinstance(p, list) and p]
        elif part[0] == ":action":
            fields = {part[i]: part[i + 1] for i in range(2, len(part) - 1) if isinstance(part[i], str)}
            actions.append(Action(
                name=part[1],
                parameters=tuple(_typed_list(fields.get(":parameters", []))),
                precondition=_formula(fields.get(":precondition", [])),
                effects=_effects(fields.get(":effect", []))))
    if not actions:
        raise GenplanPromptError("the domain in the prompt has no actions")
    return DomainModel(name, supertypes, tuple(predicates), tuple(actions))


# ---------------------------------------------------------------------------------------------
# The summary and strategy (first answer)


def _formula_text(formula: tuple) -> str:
    kind = formula[0]
    if kind == "atom":
        return "(" + " ".join((formula[1], *formula[2])) + ")"
    if kind in ("and", "or"):
        return "(" + " ".join((kind, *(_formula_text(p) for p in formula[1]))) + ")"
    if kind == "not":
        return f"(not {_formula_text(formula[1])})"
    if kind == "imply":
        return f"(imply {_formula_text(formula[1])} {_formula_text(formula[2])})"
    return f"(= {formula[1]} {formula[2]})"


def _atoms_text(atoms: tuple) -> str:
    return ", ".join("(" + " ".join((a[0], *a[1])) + ")" for a in atoms)


def summary(domain: DomainModel) -> str:
    """What the domain's actions need and change, and the strategy, in plain words."""
    lines = [f"Summary of the domain {domain.name}:"]
    for action in domain.actions:
        params = " ".join(f"{v} - {t}" for v, t in action.parameters) or "no parameters"
        pre = action.precondition
        needs = "it is always applicable" if pre == ("and", []) else f"it needs {_formula_text(pre)}"
        changes = []
        for condition, adds, dels in action.effects:
            what = "makes " + " and ".join(x for x in (f"{_atoms_text(adds)} true" if adds else "",
                                                      f"{_atoms_text(dels)} false" if dels else "") if x)
            changes.append(what if condition is None else f"if {_formula_text(condition)} holds, it {what}")
        lines.append(f"- {action.name} ({params}): {needs}; " + ("; ".join(changes) or "it changes nothing") + ".")
    fluents = domain.fluents
    fixed = [name for name, _ in domain.predicates if name not in fluents]
    lines.append(f"Actions change only the predicates {', '.join(fluents)}"
                 + (f"; {', '.join(fixed)} stay as the problem states them." if fixed else "."))
    lines += [
        "",
        ("Strategy: search breadth-first over states. A state is the set of atoms of the changing predicates; the "
        "fixed atoms are indexed once per problem. To expand a state, match each action's precondition atoms "
        "against the state and the fixed atoms to bind its parameters (parameters no atom binds range over the "
        "objects of their type), keep the bindings under which the whole precondition holds, and apply the effects "
        "(conditional effects are evaluated in the state before the step). Remember every state reached and the "
        "step that reached it; stop at the first state in which all goal atoms hold and read the plan back along "
        "the remembered steps. Breadth-first order makes the plan as short as possible, and the remembered states "
        "make each state expanded once, so the search ends on any finite problem."),
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The program (second answer): a fixed set of functions, each either right or with its mistake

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


def faults_in(program_text: str) -> frozenset[str]:
    """Which of the known mistakes a program still holds (each is a whole wrong function text)."""
    return frozenset(f for f, (name, _) in MISTAKES.items() if _FUNCTIONS[name][1] in program_text)


def _function_at(program_text: str, line: int) -> str | None:
    """The name of the top-level function whose body holds the given 1-based line."""
    lines = program_text.splitlines()
    for number in range(min(line, len(lines)), 0, -1):
        found = re.match(r"def (\w+)\(", lines[number - 1])
        if found:
            return found.group(1)
        if lines[number - 1] and not lines[number - 1][0].isspace() and number != line:
            return None  # reached top-level code that is not a function
    return None


def implicated(feedback: str, previous_program: str) -> list[str]:
    """The functions the feedback points at, the most likely first.

    A syntax error points at the function holding its line; an exception at the functions of its
    traceback, innermost first; a time-out at the search loop first, then its traceback; the
    other categories at the functions that make that part of a plan (:data:`_SUSPECTS`).
    """
    category_found = re.search(r"Failure category: ([^\n.]+)", feedback)
    category = category_found.group(1).strip().lower() if category_found else ""
    traced = [name for line in re.findall(r'File "program\.py", line (\d+)', feedback)
              for name in [_function_at(previous_program, int(line))] if name]
    traced.reverse()  # innermost frame first
    if category == "syntax error":
        names = traced[:1]
    elif category == "time-out":
        names = [*_SUSPECTS[category], *traced]
    else:
        names = [*traced, *_SUSPECTS.get(category, ())]
    ordered: list[str] = []
    for name in names:
        if name not in ordered:
            ordered.append(name)
    return ordered


def _fenced(code: str) -> str:
    return f"```python\n{code}```\n"


def answer_conversation(messages: list[dict], mistake: str) -> str:
    """Reply to the strategy request, the code request or a debug request, from the conversation."""
    users = [m["content"] for m in messages if m.get("role") == "user"]
    request = next((u for u in users if is_strategy_request(u)), None)
    if request is None:
        raise GenplanPromptError("no strategy request with the PDDL domain in the conversation")
    domain = read_domain(request)
    last = users[-1]
    if is_strategy_request(last):
        return summary(domain)
    programs = [found.group(1) for m in messages if m.get("role") == "assistant"
                for found in [_PYTHON_BLOCK.search(str(m.get("content") or ""))] if found]
    walking = list(MISTAKES)[len(programs)] if mistake == "walk" and len(programs) < len(MISTAKES) else None
    if is_code_request(last):
        first = walking if mistake == "walk" else (None if mistake == "none" else mistake)
        faults = frozenset({first} - {None})
        return "Here is the program, following the strategy above.\n\n" + _fenced(program(domain, faults))
    if not programs:
        raise GenplanPromptError("a debug request without an earlier program in the conversation")
    previous = programs[-1]
    remaining = faults_in(previous)
    suspects = implicated(last, previous)
    fixed = next((f for name in suspects for f in remaining if MISTAKES[f][0] == name), None)
    if fixed is None:
        where = ", ".join(suspects) or "no function"
        return (f"The feedback points at {where}; I do not see what to change there, so the program is the same."
                f"\n\n{_fenced(previous)}")
    faults = (remaining - {fixed}) | ({walking} if walking else set())
    return (f"Thank you. The failure comes from {MISTAKES[fixed][0]}: {MISTAKES[fixed][1]}. "
            f"Here is the corrected program.\n\n" + _fenced(program(domain, frozenset(faults))))


class GenplanSkill:
    """Answers the generalized-planner prompts (strategy, code, debug); see the module docstring."""

    name = "genplan"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.genplan_mistake

    def matches(self, prompt_text: str) -> bool:
        return is_strategy_request(prompt_text) or is_code_request(prompt_text) or is_debug_request(prompt_text)

    def answer(self, prompt_text: str, rng: Any, conversation: list[dict]) -> str:
        from grail.llm.offline import message_text  # the registry imports this module

        return answer_conversation([{"role": m.get("role"), "content": message_text(m)} for m in conversation],
                                   self.mistake)
