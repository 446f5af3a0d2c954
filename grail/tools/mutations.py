"""Mistakes from outside the responder: break an accepted PDDL domain or planner program the way LLMs do.

Each mutation takes the text the offline responder wrote and accepted (a whole domain, or a
whole ``get_plan`` program) and returns a broken reply, as a language model might have sent it.
The repair loops are then started from that reply (``grail.tools.repairs``, ``tests/test_repairs.py``):
the responder meets the mistake only through the conversation (its "earlier reply" and the
checker's feedback). Nothing in :mod:`grail.offline` imports this module or knows its names.

A mutation that no longer applies (the text it edits has changed) raises :class:`MutationMissed`,
so a changed responder cannot make a row of the table silently test nothing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable


class MutationMissed(ValueError):
    """The text a mutation edits is not in the accepted text."""


@dataclass(frozen=True)
class Mutation:
    kind: str
    what: str  # the mistake in words
    apply: Callable[[str], str]  # accepted text -> broken reply text
    names_fix: bool = True  # whether the checker's feedback can name the fix (else: a clear error is the target)


def _replace(old: str, new: str, count: int = 1) -> Callable[[str], str]:
    def edit(text: str) -> str:
        if old not in text:
            raise MutationMissed(f"{old!r} is not in the text")
        return text.replace(old, new, count)
    return edit


def _regex(pattern: str, new: str, flags: int = re.DOTALL) -> Callable[[str], str]:
    def edit(text: str) -> str:
        changed, n = re.subn(pattern, new, text, count=1, flags=flags)
        if not n:
            raise MutationMissed(f"{pattern!r} does not match the text")
        return changed
    return edit


def _edits(*edits: Callable[[str], str]) -> Callable[[str], str]:
    def edit(text: str) -> str:
        for one in edits:
            text = one(text)
        return text
    return edit


def fenced(domain: str) -> str:
    """How a model usually sends a domain: a sentence, then a ```pddl block."""
    return f"Here is the PDDL domain.\n\n```pddl\n{domain.rstrip()}\n```\n"


def _in_fence(edit: Callable[[str], str]) -> Callable[[str], str]:
    return lambda domain: fenced(edit(domain))


def _truncated(domain: str) -> str:
    body = domain.rstrip()
    if not body.endswith(")"):
        raise MutationMissed("the domain does not end with ')'")
    return fenced(body[:-1])


def _unclosed_fence(domain: str) -> str:
    return (f"Here is the PDDL domain.\n\n```pddl\n{domain.rstrip()}\n\nEach action is named after the robot's "
            "action; let me know if you need the problems too.\n")


def _no_pddl(domain: str) -> str:
    actions = re.findall(r"\(:action (\S+)", domain)
    if not actions:
        raise MutationMissed("the domain has no actions")
    return (f"The domain needs the actions {', '.join(actions)} over the predicates given: each translation moves "
            "the robot to an adjacent open cell and each rotation changes its facing.")


_TELEPORT = """  (:action teleport
    :parameters (?from - cell ?to - cell)
    :precondition (and (at ?from) (open ?to))
    :effect (and (not (at ?from)) (at ?to)))
"""


def _add_teleport(domain: str) -> str:
    found = domain.find("  (:action")
    if found < 0:
        raise MutationMissed("the domain has no action")
    return fenced(domain[:found] + _TELEPORT + domain[found:])


def _without_action(name: str) -> Callable[[str], str]:
    def edit(domain: str) -> str:
        start = domain.find(f"  (:action {name}\n")
        if start < 0:
            raise MutationMissed(f"no action {name}")
        following = domain.find("  (:action", start + 1)
        if following < 0:  # the last action: keep the define's closing parenthesis
            body = domain[start:].rstrip()
            return fenced(domain[:start].rstrip() + ")\n") if body.endswith("))") else fenced(domain)
        return fenced(domain[:start] + domain[following:])
    return edit


_TURN_LEFT_RIGHT = [("(facing left) (not (facing up))", "(facing right) (not (facing up))"),
                    ("(facing up) (not (facing right))", "(facing down) (not (facing right))"),
                    ("(facing right) (not (facing down))", "(facing left) (not (facing down))"),
                    ("(facing down) (not (facing left))", "(facing up) (not (facing left))")]


def _turn_left_turns_right(domain: str) -> str:
    start, end = domain.find("(:action turn_left"), domain.find("(:action turn_right")
    if start < 0 or end < 0:
        raise MutationMissed("no turn_left / turn_right")
    part = domain[start:end]
    for old, new in _TURN_LEFT_RIGHT:
        if old not in part:
            raise MutationMissed(f"{old!r} not in turn_left")
        part = part.replace(old, new, 1)
    return fenced(domain[:start] + part + domain[end:])


def _turn_left_keeps_old_facing(domain: str) -> str:
    start, end = domain.find("(:action turn_left"), domain.find("(:action turn_right")
    if start < 0 or end < 0:
        raise MutationMissed("no turn_left / turn_right")
    part, n = re.subn(r" \(not \(facing \w+\)\)", "", domain[start:end])
    if not n:
        raise MutationMissed("turn_left deletes no facing")
    return fenced(domain[:start] + part + domain[end:])


DOMAIN_MUTATIONS: tuple[Mutation, ...] = (
    Mutation("missing_paren", "the reply is cut before the last ')'", _truncated),
    Mutation("extra_paren", "a stray ')' closes move_forward's precondition early",
             _in_fence(_replace("(open ?to))", "(open ?to)))"))),
    Mutation("prose_inside", "a sentence of prose between two actions",
             _in_fence(_replace("  (:action turn_left", "Now the two turns, which change only the facing:\n"
                                                       "  (:action turn_left"))),
    Mutation("unclosed_fence", "the code fence is never closed and prose follows the PDDL", _unclosed_fence),
    Mutation("no_pddl", "the reply describes the domain instead of giving it", _no_pddl),
    Mutation("undeclared_predicate", "open is used but its declaration was left out of :predicates",
             _in_fence(_replace("(open ?c - cell) ", ""))),
    Mutation("renamed_predicate", "move_forward checks (free ?to), a predicate the prompt never names",
             _in_fence(_replace("(open ?to)", "(free ?to)"))),
    Mutation("wrong_arity", "adjacent used with two arguments instead of three",
             _in_fence(_replace("(adjacent ?from ?to ?dir)", "(adjacent ?from ?to)"))),
    Mutation("undeclared_type", "a parameter of an undeclared type (location)",
             _in_fence(_replace(":parameters (?from - cell ?to - cell", ":parameters (?from - cell ?to - location"))),
    Mutation("missing_types", "the (:types ...) declaration was left out",
             _in_fence(_regex(r"  \(:types [^)]*\)\n", ""))),
    Mutation("undeclared_constant", "turn_left names a direction north that the domain does not declare",
             _in_fence(_replace("(when (facing up) (and (facing left)", "(when (facing north) (and (facing left)"))),
    Mutation("missing_precondition", "move_forward does not require the cell ahead to be open (it moves through "
             "blocked cells)", _in_fence(_replace(" (open ?to))", ")"))),
    Mutation("inverted_effect", "turn_left turns the robot right", _turn_left_turns_right),
    Mutation("missing_effect", "turn_left adds the new facing but never deletes the old one",
             _turn_left_keeps_old_facing),
    Mutation("no_op_action", "move_forward's effect is empty: it changes nothing",
             _in_fence(_replace("    :effect (and (not (at ?from)) (at ?to)))", "    :effect (and))"))),
    Mutation("teleport", "an extra action teleport jumps to any open cell, so every maze takes one step",
             _add_teleport),
    Mutation("missing_action", "turn_right was left out", _without_action("turn_right")),
    Mutation("renamed_action", "move_forward is named moveforward",
             _in_fence(_replace("(:action move_forward", "(:action moveforward"))),
)
"""At least 15 kinds of domain mistakes (``make repairs`` prints one row each)."""


PROGRAM_MUTATIONS: tuple[Mutation, ...] = (
    Mutation("syntax_error", "the def line of apply_effects lacks its colon",
             _replace("def apply_effects(action, state, problem, binding):\n",
                      "def apply_effects(action, state, problem, binding)\n")),
    Mutation("exception", "read_problem unpacks every atom as (predicate, one argument)",
             _replace("    for predicate, *arguments in init:\n        atom = (predicate, *arguments)\n",
                      "    for predicate, argument in init:\n        atom = (predicate, argument)\n")),
    Mutation("infinite_loop", "search looks at the front of the queue without taking it off",
             _replace("        state = queue.popleft()\n", "        state = queue[0]\n")),
    Mutation("ill_formed_step", "format_step writes the parameter names instead of the objects",
             _replace('*(binding[name] for name, _ in action["parameters"])', '*(name for name, _ in action["parameters"])')),
    Mutation("inapplicable_step", "bindings returns every match of the changing atoms without checking the rest "
             "of the precondition",
             _edits(_replace('    atoms = [part for part in conjuncts(action["precondition"]) if part[0] == "atom"]\n'
                             '    atoms.sort(key=lambda part: part[1] not in FLUENTS)  # the few changing atoms first\n',
                             '    atoms = [part for part in conjuncts(action["precondition"]) if part[0] == "atom" '
                             'and part[1] in FLUENTS]\n'),
                    _replace('    return [binding for binding in found if holds(action["precondition"], state, problem, '
                             'binding)]\n', "    return found\n"))),
    Mutation("stops_short", "extract_plan drops the last step of the path",
             _replace("    return [parents[following][1] for following in path[1:]]\n",
                      "    return [parents[following][1] for following in path[1:-1]]\n")),
    Mutation("no_get_plan", "the program defines its search but no get_plan",
             _regex(r"\n\ndef get_plan\(objects, init, goal\):.*\Z", "\n")),
)
"""At least 6 kinds of program mistakes."""


def program_reply(program: str) -> str:
    return f"Here is the program, following the strategy above.\n\n```python\n{program.rstrip()}\n```\n"
