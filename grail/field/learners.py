"""macq's action-model learners on the robot's traces, each model written out as a PDDL domain for GRAIL's gates.

macq (the ``field`` extra) takes traces in its own classes (objects, fluents, states, actions); GRAIL
builds them from :mod:`grail.field.traces` and writes each learned model as PDDL itself, in the task
family's vocabulary where the learner keeps it, so the maze problems can be stated for it. macq
learns ground actions with Observer, SLAF and AMDN, lifted ones with ARMS and LOCM:

- ``observer``: full states and ground actions; a ground action's precondition is what held before
  every time it was taken, its effects what changed. Ground: it plans only with the moves it has seen
  (the domain has one parameterless action per ground action, the cells and headings its constants).
- ``slaf``: one trace of states (macq refuses more); it keeps what the trace entails, so its
  preconditions are only those it can prove. Ground, written as Observer's.
- ``amdn``: states with noise and actions out of order or in parallel; macq's tokenizer forms the
  parallel sets from each action's own preconditions and effects, which an observed action lacks.
- ``arms``: states and typed actions, a weighted MaxSAT; it names a relation by its types alone
  (``at cell``), so GRAIL binds each to the action's first unused parameters of those types, and
  refuses a relation that names a type the action has no parameter of.
- ``locm``: action sequences alone, no states; it invents a state machine per kind of object and its
  predicates are those states. Lifted, but no maze problem can be said in predicates it made up, and
  it learns no static relation (adjacency) it is not handed.

A learner is third-party code that may not end (ARMS iterates until each action has ``upper_bound``
relations in a list): :func:`learn` runs it in a child process the kernel stops past a CPU limit; what
a learner raises is its outcome, reported in its own words.
"""

from __future__ import annotations

import contextlib
import logging
import math
import multiprocessing
import os
import resource
import signal
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from grail.errors import PlanningError
from grail.field.traces import Atom, Trace

LEARNERS = {
    "observer": "macq Observer (ground actions from full states)",
    "slaf": "macq SLAF (ground actions from one trace's states)",
    "amdn": "macq AMDN (ground actions from noisy, disordered states)",
    "arms": "macq ARMS (lifted actions from typed relations)",
    "locm": "macq LOCM (lifted actions from action sequences)",
}
# What each learner is given besides the robot's actions, in the words of the comparison table.
NEEDS = {
    "observer": "every state in the task's predicates; each step's objects",
    "slaf": "one trace; every state in the task's predicates; each step's objects",
    "amdn": "every state in the task's predicates; each step's objects; each action's true preconditions and "
            "effects (macq's tokenizer groups parallel actions by them)",
    "arms": "every state in the task's predicates; each step's objects and their types",
    "locm": "each step's objects (no states); the task's predicates to plan with",
}
GROUND = ("observer", "slaf", "amdn")
WALL_PER_CPU = 10  # wall seconds a learner may take per second of its CPU limit (2 cores shared by many)
ARMS_UPPER_BOUND = 1  # relations in one list that end an action's learning: the turns' types allow few


@dataclass(frozen=True)
class LearnedDomain:
    """A learner's domain as PDDL text, or why it has none (``note``); ``actions`` learned (ground or lifted)."""

    learner: str
    traces: int
    domain_text: str | None
    actions: int
    note: str = ""
    stopped: bool = False  # it did not end within its time limit (more traces would take longer still)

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


def _model(learner: str, traces: Sequence[Trace]):
    """macq's model of ``traces`` by ``learner``, each given the observation token it takes."""
    extract, observation, _ = _macq()
    listed, modes = trace_list(traces), extract.modes
    if learner == "observer":
        return extract.Extract(listed.tokenize(observation.IdentityObservation), modes.OBSERVER)
    if learner == "slaf":
        return extract.Extract(listed.tokenize(observation.AtomicPartialObservation, percent_missing=0), modes.SLAF)
    if learner == "arms":
        return extract.Extract(listed.tokenize(observation.PartialObservation, percent_missing=0), modes.ARMS,
                               upper_bound=ARMS_UPPER_BOUND)
    if learner == "amdn":
        from macq.trace.disordered_parallel_actions_observation_lists import (
            DisorderedParallelActionsObservationLists, default_theta_vec, num_parameters_feature,
            objects_shared_feature)

        features = [objects_shared_feature, num_parameters_feature]  # the AMDN paper's defaults, as macq has them
        tokens = DisorderedParallelActionsObservationLists(
            listed, observation.NoisyPartialDisorderedParallelObservation, features, default_theta_vec(len(features)))
        return extract.Extract(tokens, modes.AMDN)
    return extract.Extract(listed.tokenize(observation.ActionObservation), modes.LOCM)


def _learn(learner: str, traces: Sequence[Trace], domain_name: str) -> LearnedDomain:
    traces = list(traces)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # macq warns that a token with nothing hidden hides nothing
        try:
            model = _model(learner, traces)
        except Exception as error:  # noqa: BLE001 - a learner's failure is its result, said in its own words
            return LearnedDomain(learner, len(traces), None, 0, f"macq {learner}: {type(error).__name__}: {error}")
    try:
        if learner in GROUND:
            types = {name: kind for t in traces for name, kind in t.objects.items()}
            vocabulary = {atom[0]: tuple(types[a] for a in atom[1:]) for t in traces for atom in t.universe}
            text = ground_domain(model.actions, types, domain_name, vocabulary)
        else:
            text = typed_domain(model, domain_name) if learner == "arms" else lifted_domain(model, domain_name)
    except PlanningError as error:
        return LearnedDomain(learner, len(traces), None, len(model.actions), str(error))
    note = ("its predicates are the states of the machines it invented, in which no maze problem can be stated"
            if learner == "locm" else "")
    return LearnedDomain(learner, len(traces), text, len(model.actions), note)


def _child(pipe, learner: str, traces: Sequence[Trace], domain_name: str, cpu_s: int) -> None:
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 5))  # the kernel ends it past its CPU (SIGXCPU)
    logging.disable(logging.WARNING)  # macq logs, per step, that a token with nothing hidden hides nothing
    with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):  # ARMS prints a blank line a step
        pipe.send(_learn(learner, traces, domain_name))


def learn(learner: str, traces: Sequence[Trace], domain_name: str, time_limit_s: float = 300.0) -> LearnedDomain:
    """The domain ``learner`` (a key of :data:`LEARNERS`) learns from ``traces``, in a child process stopped
    past ``time_limit_s`` seconds of its own CPU (the same work on a busy machine as on an idle one; a
    learner that did not end is reported so)."""
    if learner not in LEARNERS:
        raise PlanningError(f"learner {learner!r} is not one of {sorted(LEARNERS)}")
    cpu_s = max(1, math.ceil(time_limit_s))
    stopped = LearnedDomain(learner, len(traces), None, 0, f"macq {learner} did not end within {cpu_s} s of CPU "
                                                           "(field.learner_time_limit_s)", stopped=True)
    context = multiprocessing.get_context("fork")  # the traces and macq's imports as they are, no re-import
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(send, learner, list(traces), domain_name, cpu_s), daemon=True)
    process.start()
    send.close()
    try:
        if receive.poll(WALL_PER_CPU * cpu_s + 60):  # a backstop for a learner that waits instead of working
            return receive.recv()
        return stopped
    except EOFError:
        process.join()
        if process.exitcode == -signal.SIGXCPU:
            return stopped
        return LearnedDomain(learner, len(traces), None, 0, f"macq {learner}'s process ended with exit code "
                                                             f"{process.exitcode} and no model")
    finally:
        receive.close()
        process.kill()
        process.join()


def _atom(text: str) -> Atom:
    """macq's ``(at cell cell0101)`` (each object as its type and name) as ``("at", "cell0101")``."""
    words = text.strip().strip("()").split()
    return (words[0], *words[2::2])


def ground_domain(actions, types: dict[str, str], domain_name: str,
                  vocabulary: dict[str, tuple[str, ...]] | None = None) -> str:
    """Ground actions as a PDDL domain in the task's predicates (its objects as constants). Every predicate of
    ``vocabulary`` (the traces' own: name -> argument types) is declared, used or not, as the problems state them."""
    predicates: dict[str, tuple[str, ...]] = dict(vocabulary or {})
    used: set[str] = set()
    written = []
    for action in sorted(actions, key=lambda a: a.details()):
        pre, add, delete = ([_atom(f) for f in sorted(part)] for part in (action.precond, action.add, action.delete))
        for atom in pre + add + delete:
            predicates.setdefault(atom[0], tuple(types[a] for a in atom[1:]))
            used.update(atom[1:])
        args = [getattr(o, "name", None) or str(o).split()[-1] for o in action.obj_params]  # SLAF: "cell cell0101"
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


def typed_domain(model, domain_name: str) -> str:
    """ARMS's actions as a lifted PDDL domain: a relation it names by types (``adjacent cell cell direction``)
    is said over the action's first unused parameters of each type; one naming a type the action has no
    parameter of cannot be said, and is refused."""
    predicates: dict[str, list[str]] = {}
    written = []
    for action in sorted(model.actions, key=lambda a: a.details()):
        kinds = [str(kind) for kind in action.obj_params]

        def literal(relation: str, positive: bool = True) -> str:
            name, *types = relation.strip("()").split()
            predicates.setdefault(name, types)
            chosen: list[int] = []
            for kind in types:
                free = [i for i, k in enumerate(kinds) if k == kind and i not in chosen]
                if not free:
                    raise PlanningError(f"macq arms learned {action.details()} with the relation {relation}, which "
                                        f"names a {kind} the action has no parameter for")
                chosen.append(free[0])
            atom = f"({' '.join([name, *(f'?x{i}' for i in chosen)])})"
            return atom if positive else f"(not {atom})"

        params = " ".join(f"?x{i} - {kind}" for i, kind in enumerate(kinds))
        pre = " ".join(literal(r) for r in sorted(action.precond))
        effect = " ".join([*(literal(r) for r in sorted(action.add)),
                           *(literal(r, False) for r in sorted(action.delete) if r not in action.add)])
        written.append(f"  (:action {action.name}\n    :parameters ({params})\n    :precondition (and {pre})\n"
                       f"    :effect (and {effect}))")
    sorts = sorted({k for types in predicates.values() for k in types}
                   | {str(k) for a in model.actions for k in a.obj_params})
    preds = " ".join(f"({name} {' '.join(f'?a{i} - {t}' for i, t in enumerate(types))})"
                     for name, types in sorted(predicates.items()))
    return (f"(define (domain {domain_name})\n  (:requirements :strips :typing)\n  (:types {' '.join(sorts)})\n"
            f"  (:predicates {preds})\n" + "\n".join(written) + ")\n")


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
