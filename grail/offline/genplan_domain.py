"""The generalized-planner skill's reading of a PDDL domain, and the summary it answers first (NOT a language model).

The responder reads the domain written in the strategy prompt with its own small s-expression
reader (not the framework's parser), so what it knows comes from the prompt text only, and
answers with a summary of each action (what it needs, what it changes) and a strategy in words.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

_PDDL_BLOCK = re.compile(r"```pddl\s*\n(.*?)```", re.DOTALL)


class GenplanPromptError(ValueError):
    """The conversation lacks what the responder needs (it then cannot answer, like a confused model)."""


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

