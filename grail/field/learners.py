"""macq's action-model learners on the robot's traces, each model written out as a PDDL domain for GRAIL's gates.

macq (the ``field`` extra) takes traces in its own classes (objects, fluents, states, actions); GRAIL
builds them from :mod:`grail.field.traces` and writes each learned model as PDDL itself, in the task
family's vocabulary where the learner keeps it, so the maze problems can be stated for it:

- ``observer``: full states and ground actions; a ground action's precondition is what held before
  every time it was taken, its effects what changed. Ground: it plans only with the moves it has seen
  (the domain has one parameterless action per ground action, the cells and headings its constants).
- ``locm``: action sequences alone, no states; it invents a state machine per kind of object and its
  predicates are those states. Lifted, but no maze problem can be said in predicates it made up, and
  it learns no static relation (adjacency) it is not handed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from grail.errors import PlanningError
from grail.field.traces import Atom, Trace

LEARNERS = {
    "observer": "macq Observer (ground actions from full states)",
    "locm": "macq LOCM (lifted actions from action sequences)",
}
# What each learner is given besides the robot's actions, in the words of the comparison table.
NEEDS = {
    "observer": "every state in the task's predicates; each step's objects",
    "locm": "each step's objects (no states); the task's predicates to plan with",
}


@dataclass(frozen=True)
class LearnedDomain:
    """A learner's domain as PDDL text, or why it has none; ``actions`` learned (ground or lifted)."""

    learner: str
    traces: int
    domain_text: str | None
    actions: int
    note: str = ""

    def primitive(self, step: str) -> str:
        """The robot's primitive a plan step drives (a ground action's name starts with it)."""
        name = step.strip("()").split()[0]
        return name.split("__")[0]  # (a symbol's identifier has no double underscore)


def _macq():
    try:
        from macq import extract, observation, trace
    except ImportError as error:
        raise PlanningError(f"the field's learners need macq: pip install -e '.[field]' ({error})") from None
    return extract, observation, trace


def trace_list(traces: Sequence[Trace]):
    """The traces in macq's classes; each state is closed-world over every atom the traces ever hold."""
    _, _, mt = _macq()
    universe = frozenset().union(*(t.universe for t in traces))
    built = []
    for t in traces:
        objects = {name: mt.PlanningObject(kind, name) for name, kind in t.objects.items()}
        fluents = {atom: mt.Fluent(atom[0], [objects[a] for a in atom[1:]]) for atom in universe
                   if all(a in objects for a in atom[1:])}
        steps = []
        for index, step in enumerate(t.steps):
            state = mt.State({fluent: atom in step.atoms for atom, fluent in fluents.items()})
            action = (mt.Action(step.action, [objects[a] for a in step.args]) if step.action is not None else None)
            steps.append(mt.Step(state, action, index + 1))  # macq counts steps from 1
        built.append(mt.Trace(steps))
    return mt.TraceList(built)


def learn(learner: str, traces: Sequence[Trace], domain_name: str) -> LearnedDomain:
    """The domain ``learner`` (a key of :data:`LEARNERS`) learns from ``traces``."""
    if learner not in LEARNERS:
        raise PlanningError(f"learner {learner!r} is not one of {sorted(LEARNERS)}")
    extract, observation, _ = _macq()
    traces = list(traces)
    if learner == "observer":
        model = extract.Extract(trace_list(traces).tokenize(observation.IdentityObservation), extract.modes.OBSERVER)
        types = {name: kind for t in traces for name, kind in t.objects.items()}
        return LearnedDomain(learner, len(traces), ground_domain(model.actions, types, domain_name), len(model.actions))
    model = extract.Extract(trace_list(traces).tokenize(observation.ActionObservation), extract.modes.LOCM)
    return LearnedDomain(learner, len(traces), lifted_domain(model, domain_name), len(model.actions),
                         "its predicates are the states of the machines it invented, in which no maze problem can be "
                         "stated")


def _atom(text: str) -> Atom:
    """macq's ``(at cell cell0101)`` (each object as its type and name) as ``("at", "cell0101")``."""
    words = text.strip().strip("()").split()
    return (words[0], *words[2::2])


def ground_domain(actions, types: dict[str, str], domain_name: str) -> str:
    """Observer's ground actions as a PDDL domain in the task's predicates (its objects as constants)."""
    predicates: dict[str, tuple[str, ...]] = {}
    used: set[str] = set()
    written = []
    for action in sorted(actions, key=lambda a: a.details()):
        pre, add, delete = ([_atom(f) for f in sorted(part)] for part in (action.precond, action.add, action.delete))
        for atom in pre + add + delete:
            predicates.setdefault(atom[0], tuple(types[a] for a in atom[1:]))
            used.update(atom[1:])
        args = [o.name for o in action.obj_params]
        used.update(args)
        name = "__".join([action.name, "_".join(args)])
        effect = [f"({' '.join(a)})" for a in add] + [f"(not ({' '.join(a)}))" for a in delete if a not in add]
        written.append(f"  (:action {name}\n    :parameters ()\n    :precondition (and {' '.join(f'({chr(32).join(a)})' for a in pre)})\n"
                       f"    :effect (and {' '.join(effect)}))")
    kinds = sorted(set(types.values()))
    constants = " ".join(f"{' '.join(sorted(o for o in used if types[o] == kind))} - {kind}" for kind in kinds
                         if any(types[o] == kind for o in used))
    preds = " ".join(f"({name} {' '.join(f'?a{i} - {t}' for i, t in enumerate(ts))})" for name, ts in sorted(predicates.items()))
    return (f"(define (domain {domain_name})\n  (:requirements :strips :typing)\n  (:types {' '.join(kinds)})\n"
            f"  (:constants {constants})\n  (:predicates {preds})\n" + "\n".join(written) + ")\n")


def lifted_domain(model, domain_name: str) -> str:
    """A lifted macq model (LOCM's) as a PDDL domain in its own predicates."""
    sorts = sorted({str(s) for f in model.fluents for s in f.param_sorts}
                   | {str(s) for a in model.actions for s in a.param_sorts})
    preds = " ".join(f"({f.name} {' '.join(f'?a{i} - {s}' for i, s in enumerate(f.param_sorts))})"
                     for f in sorted(model.fluents, key=lambda f: f.details()))
    written = []
    for action in sorted(model.actions, key=lambda a: a.details()):
        params = " ".join(f"?x{i} - {s}" for i, s in enumerate(action.param_sorts))

        def literal(f, positive: bool = True) -> str:
            atom = f"({' '.join([f.name, *(f'?x{i}' for i in f.param_act_inds)])})"
            return atom if positive else f"(not {atom})"

        pre = " ".join(literal(f) for f in sorted(action.precond, key=str))
        effect = " ".join([*(literal(f) for f in sorted(action.add, key=str)),
                           *(literal(f, False) for f in sorted(action.delete, key=str))])
        written.append(f"  (:action {action.name}\n    :parameters ({params})\n    :precondition (and {pre})\n"
                       f"    :effect (and {effect}))")
    return (f"(define (domain {domain_name})\n  (:requirements :strips :typing)\n  (:types {' '.join(sorts)})\n"
            f"  (:predicates {preds})\n" + "\n".join(written) + ")\n")
