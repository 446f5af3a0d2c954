"""PDDL domain generation from grounded symbols, checked by Fast Downward and repaired (the paper's Sec. 5).

The prompt has the paper's two parts (Fig. 5D): what GRAIL learnt (each symbol's name, meaning
and motor primitive; green) and what a human tells it about the environment (the maze's
predicates, directions, PDDL version; blue, kept in a file under ``prompts/``). The reply's PDDL
is parsed, then planned on the maze problems; any error goes back to the LLM, with the
conversation so far, for up to ``max_repairs`` rounds. Every attempt is kept on disk.
"""

from __future__ import annotations

import logging
import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, NamedTuple, Sequence

from pddl.core import Domain

from grail.domain.effects import plan_world_change
from grail.domain.normalize import Normalized, normalize
from grail.domain.feedback import (character_errors, declaration_errors, domain_name_error, duplicate_errors,
                                   never_true_errors, parse_feedback, requirement_errors, type_errors)
from grail.errors import PlanningError
from grail.pddl.fast_downward import PlanResult
from grail.pddl.parse import extract_pddl
from grail.tasks.base import TaskFamily
from grail.pddl.validate import ValidationResult, parse_domain_text, parse_problem_text, validate_plan
from grail.symbols.grounding import GroundedSymbol

log = logging.getLogger(__name__)



def describe_actions(symbols: Sequence[GroundedSymbol]) -> str:
    """The green part of the prompt: one line per grounded symbol, from its own statistics."""
    lines = []
    for s in symbols:
        p = s.primitive
        command = ", ".join(f"{k}={v:+.3f}" for k, v in p.twist.items()) or "all velocities zero"
        line = f'- "{s.name}" [{s.identifier}]: {s.meaning}. Motor primitive: {command} for {p.duration_s:.2f} s'
        if s.is_null:
            line += "; this is the null action: it does not move the robot."
        else:
            line += f"; one step is {p.step} ({p.kind})."
        lines.append(line)
    return "\n".join(lines)


def domain_prompt(template: str, human_info: str, symbols: Sequence[GroundedSymbol], domain_name: str) -> str:
    """The whole domain prompt (Fig. 5D): symbols (green) and human-provided information (blue)."""
    return template.format(actions=describe_actions(symbols), human_info=human_info.format(domain_name=domain_name))


@dataclass
class DomainAttempt:
    round: int
    reply: str
    domain_text: str | None
    errors: str | None
    normalized: list[str] = field(default_factory=list)  # what normalisation changed before the check


@dataclass
class DomainResult:
    """The accepted domain, its plans on the problems, and the history that led to it."""

    domain_text: str
    action_map: dict[str, str]  # symbol name -> PDDL action name
    plans: list[PlanResult]
    attempts: list[DomainAttempt] = field(default_factory=list)
    left_out: dict[str, str] = field(default_factory=dict)  # symbol name -> why the reply left it out
    validations: list[ValidationResult | None] = field(default_factory=list)  # each plan replayed (None: no plan)

    @property
    def repairs(self) -> int:
        return len(self.attempts) - 1


def action_map_for(domain_text: str, symbols: Sequence[GroundedSymbol]) -> dict[str, str]:
    """Symbol → PDDL action, matched by the identifier the prompt gave each symbol."""
    actions = {a.name.lower() for a in parse_domain_text(domain_text).actions}
    return {s.name: s.identifier for s in symbols if s.identifier.lower() in actions}


Gate = Callable[[str], "str | None"]
"""An extra check of a domain that parses and plans (e.g. the simulator's semantic check): feedback, or None."""


def _action_feedback(domain_actions: set[str], symbols: Sequence[GroundedSymbol], left_out: Mapping[str, str]
                     ) -> tuple[list[str], list[str]]:
    """(moving symbols without an action and not explicitly left out, actions no symbol corresponds to;
    the null action, which the robot has too, is neither demanded nor refused)."""
    identifiers = {s.identifier.lower() for s in symbols}
    missing = [s.identifier for s in symbols if not s.is_null and s.identifier.lower() not in domain_actions
               and s.identifier.lower() not in left_out]
    extra = sorted(a for a in domain_actions if a not in identifiers)
    return missing, extra


def _extra_feedback(extra: Sequence[str], names: Sequence[str], results: Sequence[PlanResult]) -> str:
    """Actions no robot action corresponds to, and what the plans do with them (a teleport makes them short)."""
    lines = [f"The domain has the action(s) {', '.join(extra)}, which are none of the robot's actions: no motor "
             f"primitive drives them, so the robot cannot execute a plan that uses them. Remove {', '.join(extra)}."]
    using = [(n, r) for n, r in zip(names, results) if r.solved and any(
        step.strip("() ").split(" ")[0].lower() in extra for step in r.plan)]
    if using:
        name, result = using[0]
        lines.append(f"The planner uses them in {len(using)}/{len(results)} plans; e.g. problem {name} is solved in "
                     f"{len(result.plan)} step(s): {' '.join(result.plan[:4])}")
    return "\n".join(lines)


class DomainCheck(NamedTuple):
    """What :func:`check_domain` found: the error text for the LLM (None: the domain is accepted), the
    plans, and the replay of each plan by the independent validator (None where there is no plan;
    empty when the check stopped before planning)."""

    errors: str | None
    plans: list[PlanResult]
    validations: list[ValidationResult | PlanningError | None]


def check_domain(domain_text: str, problems: Sequence[str], validator: Any, symbols: Sequence[GroundedSymbol],
                 task: TaskFamily, progress: bool = False, gates: Sequence[Gate] = (),
                 left_out: Mapping[str, str] | None = None) -> DomainCheck:
    """Parse, plan every problem, validate every plan, run the gates (see :class:`DomainCheck`).

    The feedback names each mistake (see :mod:`grail.domain.feedback`). ``gates`` (the semantic
    check, for tasks the simulator can drive) run while Fast Downward plans; their verdict counts
    for a domain it accepts, before "no plan" is judged: a domain can plan and still mean something the robot does not do.
    ``left_out`` maps the identifiers of symbols the reply explicitly left out to its reason.
    The task family words the feedback when no problem has a plan (what a solution would need).
    """
    left_out = {k.lower(): v for k, v in (left_out or {}).items()}
    characters = character_errors(domain_text)
    if characters:
        return DomainCheck(_sentences(characters), [], [])
    try:
        domain = parse_domain_text(domain_text)
    except PlanningError as exc:
        return DomainCheck(parse_feedback(domain_text, str(exc)), [], [])
    named = [domain_name_error(domain_text, task.domain_name), *duplicate_errors(domain_text),
             *requirement_errors(domain_text), *type_errors(domain_text)]
    if problems and not any(named):  # (a predicate a misnamed or mistyped domain needs may be one of those)
        named += never_true_errors(domain_text, problems[0])
    if any(named):
        return DomainCheck(_sentences([line for line in named if line]), [], [])
    missing, extra = _action_feedback({a.name.lower() for a in domain.actions}, symbols, left_out)
    if missing:
        message = f"The domain has no action named {', '.join(missing)}; one is needed per moving action."
        if extra:
            message += (f"\nThe domain has the action(s) {', '.join(extra)}, which are none of the robot's actions "
                        "(no motor primitive drives them).")
        return DomainCheck(message, [], [])
    # The planner's threads only wait on its worker processes: the gates (the simulator) run meanwhile.
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="validator") as pool:
        planned = pool.submit(plan_and_validate, domain, domain_text, problems, validator, progress)
        gated = [_run_gate(gate, domain_text) for gate in gates] if not extra else []
        results, checks = planned.result()
    names = task.task_names(len(problems))
    for name, result in zip(names, results):
        if result.status == "error":  # the planner's verdict comes first; a gate's error on such a domain is moot
            diagnosis = "\n".join(declaration_errors(domain_text))
            return DomainCheck((diagnosis + "\n" if diagnosis else "") + f"Fast Downward rejected the domain on problem "
                               f"{name}: {result.reason}\n{result.error_text}", results, checks)
    if extra:
        return DomainCheck(_extra_feedback(extra, names, results), results, checks)
    for feedback, error in gated:
        if error is not None:
            raise error
        if feedback:
            return DomainCheck(feedback, results, checks)
    if not any(r.solved for r in results):
        return DomainCheck(task.no_plan_feedback(), results, checks)
    for name, result, check in zip(names, results, checks):
        if result.solved:
            if isinstance(check, Exception):
                raise check
            if not check.valid:
                return DomainCheck(f"A plan for problem {name} is not valid under the domain: {check.first_failure}",
                                   results, checks)
    for name, result, problem in zip(names, results, problems):  # a plan through walls: the world it changes
        changed = plan_world_change(domain, problem, result.plan, name) if result.solved else None
        if changed:
            return DomainCheck(changed, results, checks)
    return DomainCheck(None, results, checks)


def _sentences(lines: Sequence[str]) -> str:
    """The checker's findings, one a line, each starting as a sentence."""
    return "\n".join(line[0].upper() + line[1:] for line in lines)


def plan_and_validate(domain: Domain, domain_text: str, problems: Sequence[str], validator: Any, progress: bool = False
                      ) -> tuple[list[PlanResult], list[ValidationResult | PlanningError | None]]:
    """Plan every problem and replay each plan found with the independent validator as it comes in
    (while the planner works on the others); a problem without a plan gets None, a plan the
    validator cannot replay (an unsupported feature) the PlanningError it raised, for the caller
    to raise in its turn."""
    checks: list[ValidationResult | PlanningError | None] = [None] * len(problems)

    def check(index: int, result: PlanResult) -> None:
        if result.solved:
            try:
                checks[index] = validate_plan(domain, parse_problem_text(problems[index]), result.plan)
            except PlanningError as error:
                checks[index] = error

    results = validator.solve_many(domain_text, list(problems), progress=progress, on_result=check)
    return results, checks


def _run_gate(gate: Gate, domain_text: str) -> tuple[str | None, Exception | None]:
    """A gate's feedback, or the error it raised (raised by :func:`check_domain` only if the planner accepts the domain)."""
    try:
        return gate(domain_text), None
    except Exception as exc:  # noqa: BLE001  # kept for its turn: the planner's own verdict comes first
        return None, exc


_LEFT_OUT = re.compile(r"^Left out: \[?([A-Za-z][\w-]*)\]?\s*[:-]\s*(.+)$", re.MULTILINE)


def left_out_in(reply: str) -> dict[str, str]:
    """The actions a reply says it left out, each with its reason (lines "Left out: <name>: <reason>")."""
    return {m.group(1): m.group(2).strip() for m in _LEFT_OUT.finditer(reply)}


def domain_of_reply(reply: str, domain_name: str, normalizing: bool = True) -> Normalized:
    """The domain a reply holds, normalised (:mod:`grail.domain.normalize`), or only taken out of its
    code fence; PlanningError when it holds none."""
    return normalize(reply, domain_name) if normalizing else Normalized(extract_pddl(reply))


def generate_domain(client: Any, prompt: str, repair_template: str, symbols: Sequence[GroundedSymbol],
                    task: TaskFamily, validator: Any, max_repairs: int, attempts_dir: Path,
                    progress: bool = False, gates: Sequence[Gate] = (), normalizing: bool = True) -> DomainResult:
    """Ask, check, and repair with the checker's errors until the domain works or rounds run out.

    Each reply's domain is normalised first (``normalizing``; each step in ``round<N>_normalized.txt``),
    then checked on the task family's problems written for it (their object declarations depend on
    the constants the domain declares), then by the ``gates``. A symbol the reply explicitly leaves
    out ("Left out: <name>: <reason>") is not demanded again; the accepted result names it and the reason.
    """
    attempts_dir.mkdir(parents=True, exist_ok=True)
    (attempts_dir / "prompt.txt").write_text(prompt)
    messages = [{"role": "user", "content": prompt}]
    attempts: list[DomainAttempt] = []
    for round_ in range(max_repairs + 1):
        reply = client.complete(messages).text
        (attempts_dir / f"round{round_}_reply.txt").write_text(reply)
        steps: list[str] = []
        try:
            found = domain_of_reply(reply, task.domain_name, normalizing)
        except PlanningError as exc:
            domain_text, checked = None, DomainCheck(str(exc), [], [])
        else:
            domain_text, steps = found.text, found.steps
            (attempts_dir / f"round{round_}_domain.pddl").write_text(domain_text)
            if steps:
                (attempts_dir / f"round{round_}_normalized.txt").write_text("".join(f"- {s}\n" for s in steps))
            checked = check_domain(domain_text, task.problems(domain_text), validator, symbols, task, progress,
                                   gates, left_out_in(reply))
        errors = checked.errors
        if errors is not None and steps:  # what needs no repair, so that a reader does not undo it
            errors += ("\nBefore this check GRAIL normalised the reply (nothing to repair there): "
                       + "; ".join(steps) + ".")
        attempts.append(DomainAttempt(round_, reply, domain_text, errors, steps))
        if errors is None:
            log.info("domain accepted after %d repair round(s)%s", round_,
                     f" (normalised: {'; '.join(steps)})" if steps else "")
            action_map = action_map_for(domain_text, symbols)
            left_out = {s.name: reason for s in symbols for ident, reason in left_out_in(reply).items()
                        if s.identifier.lower() == ident.lower() and s.name not in action_map}
            return DomainResult(domain_text, action_map, checked.plans, attempts, left_out, checked.validations)
        (attempts_dir / f"round{round_}_errors.txt").write_text(errors)
        log.warning("domain round %d rejected: %s", round_, errors.splitlines()[0])
        repair = repair_template.format(errors=errors)
        messages = [*messages, {"role": "assistant", "content": reply}, {"role": "user", "content": repair}]
    last = attempts[-1].errors.splitlines()[0] if attempts[-1].errors else "unknown error"
    raise PlanningError(f"no valid domain after {max_repairs} repair round(s); last error: {last} "
                        f"(all attempts in {attempts_dir})")
