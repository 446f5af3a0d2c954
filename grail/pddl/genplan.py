"""The generalized planner (``planner=generalized``): an LLM writes, and debugs, a Python planner.

Following Silver et al. (2024): the LLM gets the validated PDDL domain and a few small training
problems as plain data, first writes a summary of the domain and a strategy in words, then a
program defining ``get_plan(objects, init, goal) -> list[str]``. The program runs on every
training problem in the sandbox (:mod:`grail.sandbox.runner`, never in this process) and each returned
plan is replayed by the independent validator (:mod:`grail.pddl.validate`). On a failure the LLM
is told the category and the evidence (:data:`CATEGORIES`) and asked for a corrected program,
for up to ``max_debug`` rounds. Every program, its results and the feedback are saved in
``<run>/genplan/``. The accepted program then solves the evaluation problems (sandboxed, in
batches), its plans are validated and compared with Fast Downward's optimal lengths.
"""

from __future__ import annotations

import json
import logging
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pddl.core import Domain, Problem
from pddl.logic.base import And
from pddl.logic.predicates import Predicate

from grail.sandbox import runner as sandbox
from grail.errors import PlanningError
from grail.pddl.fast_downward import PlanResult
from grail.pddl.planner import PlannerSession, Preparation
from grail.pddl.validate import (
    ValidationResult,
    parse_domain_text,
    parse_problem_text,
    plan_steps,
    replay,
    validate_plan,
)
from grail.templates import load_template

log = logging.getLogger(__name__)

FUNCTION = "get_plan"
# Feedback category -> how the feedback names it.
CATEGORIES: dict[str, str] = {
    "no_program": "no program",
    "syntax_error": "syntax error",
    "exception": "exception",
    "timeout": "time-out",
    "ill_formed_step": "ill-formed plan step",
    "inapplicable_step": "inapplicable step",
    "goal_not_reached": "goal not reached",
}
_FENCED = re.compile(r"```(?:python|py)?[ \t]*\n(.*?)```", re.DOTALL)
_MAX_ATOMS_SHOWN = 12


@dataclass(frozen=True)
class ProblemOutcome:
    """One problem solved (or not) by a program: the sandbox verdict, the plan and its check.

    ``category`` is None when the plan is valid, else a key of :data:`CATEGORIES`; ``evidence``
    is the feedback text for that failure.
    """

    verdict: str
    plan: tuple[str, ...] | None
    validation: ValidationResult | None
    category: str | None
    evidence: str
    time_s: float

    @property
    def solved(self) -> bool:
        return self.category is None


@dataclass
class Attempt:
    """One program of the dialogue and what happened to it on the training problems."""

    round: int
    reply: str
    program: str | None
    outcomes: list[ProblemOutcome]
    feedback: str | None

    @property
    def category(self) -> str | None:
        """The category fed back (the first failing problem's), None when accepted."""
        failed = [o for o in self.outcomes if not o.solved]
        if self.program is None:
            return "no_program"
        return failed[0].category if failed else None


@dataclass
class Synthesis:
    program: str
    strategy: str
    attempts: list[Attempt]

    @property
    def debug_rounds(self) -> int:
        return len(self.attempts) - 1

    @property
    def categories(self) -> list[str]:
        """The failure category of each rejected attempt, in order."""
        return [a.category for a in self.attempts if a.category is not None]


class GeneralizedPlanner:
    """LLM-written generalized planner (``planner=generalized``), debugged on training problems, run in the sandbox.

    :meth:`prepare` holds the dialogue on ``n_training`` training problems (the task family draws
    them) and keeps the accepted program; :meth:`solve_many` runs it on any number of problems of
    the domain in ``workers`` sandbox processes (0 = one per core) and checks every plan with the
    independent validator. ``time_limit_s`` and ``memory_limit_mb`` bound each sandboxed call.
    """

    name = "generalized planner"
    folder = "genplan"  # its dialogue, programs and results go to <run>/genplan/

    def __init__(self, max_debug: int, n_training: int, time_limit_s: float, memory_limit_mb: int, workers: int,
                 strategy_prompt: str, prompt: str, debug_prompt: str) -> None:
        self.max_debug, self.n_training, self.workers = max_debug, n_training, workers
        self.time_limit_s, self.memory_limit_mb = time_limit_s, memory_limit_mb
        self.strategy_prompt, self.prompt, self.debug_prompt = strategy_prompt, prompt, debug_prompt
        self.limits = sandbox.SandboxLimits(time_limit_s=time_limit_s, memory_mb=memory_limit_mb)  # checks both
        self.synthesis: Synthesis | None = None

    @property
    def n_workers(self) -> int:
        return self.workers or os.cpu_count() or 1

    def prepare(self, domain_text: str, training_problems: Sequence[str], session: PlannerSession) -> Preparation:
        """Write the program on the training problems (the dialogue in ``session.out_dir``); keep it."""
        out_dir = session.out_dir
        (out_dir / "training").mkdir(parents=True, exist_ok=True)
        for i, text in enumerate(training_problems, start=1):
            (out_dir / "training" / f"train{i:02d}.pddl").write_text(text)
        self.synthesis = self.synthesize(domain_text, training_problems, session.client, session.prompts_dir, out_dir)
        files = {"genplan_program": out_dir / "accepted_program.py"}
        metrics = {"genplan_debug_rounds": float(self.synthesis.debug_rounds)}
        fed_back = ", ".join(CATEGORIES[c] for c in self.synthesis.categories) or "none"
        summary = [f"generalized planner: accepted after {self.synthesis.debug_rounds} debug round(s) "
                   f"(failures fed back: {fed_back})"]
        (out_dir / "summary.json").write_text(json.dumps(
            {"metrics": metrics, "categories_fed_back": self.synthesis.categories,
             "attempts": len(self.synthesis.attempts), "sandbox": sandbox.isolation()}, indent=2))
        return Preparation(metrics, files, summary)

    def solve_many(self, domain_text: str, problems: Sequence[str], progress: bool = False) -> list[PlanResult]:
        """The accepted program on every problem, sandboxed; a plan the validator rejects is status ``failed``."""
        if self.synthesis is None:
            raise PlanningError("the generalized planner has no program yet: prepare() it for the domain first")
        domain = parse_domain_text(domain_text)
        outcomes = self.solve(self.synthesis.program, domain, [parse_problem_text(p) for p in problems],
                              workers=self.n_workers)
        return [as_plan_result(o) for o in outcomes]

    def solve(self, program: str, domain: Domain, problems: Sequence[Problem], workers: int = 1) -> list[ProblemOutcome]:
        """Run the program on each problem in the sandbox and check every plan it returns."""
        calls = [problem_data(domain, problem) for problem in problems]
        results = sandbox.run_calls(program, FUNCTION, calls, self.limits, returns="list_of_str", workers=workers)
        return [judge(domain, problem, result, self.time_limit_s) for problem, result in zip(problems, results)]

    def synthesize(self, domain_text: str, training_problems: Sequence[str], client: Any, prompts_dir: str | Path,
                   out_dir: Path) -> Synthesis:
        """The dialogue: strategy, program, then feedback and corrections until every training plan is valid."""
        out_dir.mkdir(parents=True, exist_ok=True)
        domain = parse_domain_text(domain_text)
        parsed = [parse_problem_text(p) for p in training_problems]
        shown = "\n\n".join(f"Problem {i}:\n" + _problem_json(domain, p) for i, p in enumerate(parsed, start=1))
        strategy_prompt = load_template(prompts_dir, self.strategy_prompt).format(domain=domain_text.strip(),
                                                                                  problems=shown)
        code_prompt = load_template(prompts_dir, self.prompt).format(
            example_step=_example_step(domain), time_limit_s=self.time_limit_s,
            modules=", ".join(sandbox.ALLOWED_MODULES))
        debug_template = load_template(prompts_dir, self.debug_prompt)
        (out_dir / "prompt_strategy.txt").write_text(strategy_prompt)
        messages = [{"role": "user", "content": strategy_prompt}]
        strategy = client.complete(messages).text
        (out_dir / "strategy.txt").write_text(strategy)
        messages += [{"role": "assistant", "content": strategy}, {"role": "user", "content": code_prompt}]
        (out_dir / "prompt_program.txt").write_text(code_prompt)
        attempts: list[Attempt] = []
        for round_ in range(self.max_debug + 1):
            reply = client.complete(messages).text
            (out_dir / f"round{round_}_reply.txt").write_text(reply)
            program = extract_program(reply)
            outcomes: list[ProblemOutcome] = []
            if program is not None:
                (out_dir / f"round{round_}_program.py").write_text(program)
                outcomes = self.solve(program, domain, parsed)
            attempt = Attempt(round_, reply, program, outcomes, None)
            attempts.append(attempt)
            (out_dir / f"round{round_}_results.json").write_text(json.dumps(_results_json(outcomes), indent=2))
            if attempt.category is None:
                (out_dir / "accepted_program.py").write_text(program or "")
                log.info("generalized planner accepted after %d debug round(s)", round_)
                return Synthesis(program or "", strategy, attempts)
            attempt.feedback = feedback_text(debug_template, outcomes, program is not None)
            (out_dir / f"round{round_}_feedback.txt").write_text(attempt.feedback)
            log.warning("generalized planner round %d rejected: %s", round_, CATEGORIES[attempt.category])
            messages += [{"role": "assistant", "content": reply}, {"role": "user", "content": attempt.feedback}]
        seen = ", ".join(CATEGORIES[a.category] for a in attempts if a.category)
        raise PlanningError(f"no program solved every training problem after {self.max_debug} debug round(s) "
                            f"(failures: {seen}); every attempt is in {out_dir}")


def extract_program(reply: str) -> str | None:
    """The Python code in a reply that defines get_plan: a fenced block, or the whole reply."""
    for block in _FENCED.findall(reply):
        if f"def {FUNCTION}" in block:
            return block
    return reply if f"def {FUNCTION}" in reply and "```" not in reply else None


def problem_data(domain: Domain, problem: Problem) -> list:
    """``[objects, init, goal]`` as plain data: the arguments of ``get_plan``.

    objects maps every name (the domain's constants too) to its type; init and goal are sorted
    lists of atoms ``[predicate, arg, ...]``. Only goals that are conjunctions of atoms are taken.
    """
    objects = {}
    for constant in sorted([*domain.constants, *problem.objects], key=lambda c: str(c.name)):
        tags = sorted(str(tag).lower() for tag in constant.type_tags)
        objects[str(constant.name).lower()] = tags[0] if tags else "object"
    init = sorted([str(f.name).lower(), *(str(t.name).lower() for t in f.terms)]
                  for f in problem.init if isinstance(f, Predicate))
    parts = problem.goal.operands if isinstance(problem.goal, And) else [problem.goal]
    if not all(isinstance(part, Predicate) for part in parts):
        raise PlanningError(f"problem {problem.name}: the generalized planner takes goals that are conjunctions "
                            f"of atoms; got {problem.goal}")
    goal = [[str(p.name).lower(), *(str(t.name).lower() for t in p.terms)] for p in parts]
    return [objects, init, goal]


def judge(domain: Domain, problem: Problem, result: sandbox.CallResult, time_limit_s: float) -> ProblemOutcome:
    """Turn a sandbox result into an outcome with its category and the evidence for the LLM."""
    if result.verdict == "syntax_error":
        return _failed(result, "syntax_error", "The program does not compile:\n" + result.traceback.rstrip())
    if result.verdict == "timeout":
        where = (f"When it was stopped it was running (program frames, most recent call last):\n"
                 f"{result.traceback.rstrip()}") if result.traceback else "It was stopped from outside; no traceback."
        return _failed(result, "timeout", f"get_plan did not return within {time_limit_s:g} s. {where}")
    if result.verdict == "bad_output":
        return _failed(result, "ill_formed_step", f"get_plan must return a list of strings: {result.error}.")
    if result.verdict != "ok":
        what = {"exception": "get_plan raised an exception", "memory": "get_plan ran out of memory",
                "blocked": "get_plan did something the sandbox does not allow",
                "output_limit": "get_plan produced too much output", "crashed": "the program crashed"}[result.verdict]
        trace = f"\nTraceback (program frames, most recent call last):\n{result.traceback.rstrip()}" \
            if result.traceback else ""
        return _failed(result, "exception", f"{what}: {result.error}{trace}")
    steps = plan_steps(result.value)
    check = validate_plan(domain, problem, steps)
    if check.valid:
        return ProblemOutcome("ok", tuple(steps), check, None, f"solved with a valid plan of {len(steps)} steps",
                              result.time_s)
    if check.first_failure is not None:
        number = check.steps_applied + 1
        reason = check.first_failure[len(f"step {number} {steps[number - 1]}: "):]
        before = _changes(domain, problem, steps[:check.steps_applied])
        if reason.startswith("precondition "):
            earlier = (f"The {check.steps_applied} step(s) before it apply; {before}" if check.steps_applied
                       else "It is the first step: the state is the initial state.")
            text = f"Step {number} of the returned plan, {steps[number - 1]}, cannot be applied: its {reason}. {earlier}"
            return ProblemOutcome("ok", tuple(steps), check, "inapplicable_step", text, result.time_s)
        text = (f"Step {number} of the returned plan, {steps[number - 1]!r}, is not a step of this domain: {reason}. "
                f"A step is one ground action in PDDL, '(action-name object ...)', with the objects in the order of "
                f"the action's parameters: {_signatures(domain)}.")
        return ProblemOutcome("ok", tuple(steps), check, "ill_formed_step", text, result.time_s)
    after = _changes(domain, problem, steps)
    text = (f"All {len(steps)} steps of the returned plan apply, but afterwards the goal atom(s) "
            f"{', '.join(check.unmet_goals)} do not hold. {after[0].upper() + after[1:]}")
    return ProblemOutcome("ok", tuple(steps), check, "goal_not_reached", text, result.time_s)


def feedback_text(template: str, outcomes: Sequence[ProblemOutcome], has_program: bool) -> str:
    """The debug prompt for the first failing training problem, with a line per problem."""
    if not has_program:
        return template.format(problem=1, n_problems=max(1, len(outcomes)), category=CATEGORIES["no_program"],
                               evidence=f"The reply holds no ```python code block defining {FUNCTION}.",
                               summary="(no program was run)")
    first = next(i for i, o in enumerate(outcomes) if not o.solved)
    lines = [f"- problem {i}: " + (f"solved, valid plan of {len(o.plan or ())} steps" if o.solved
                                   else CATEGORIES[o.category or "exception"])
             for i, o in enumerate(outcomes, start=1)]
    return template.format(problem=first + 1, n_problems=len(outcomes), category=CATEGORIES[outcomes[first].category],
                           evidence=outcomes[first].evidence, summary="\n".join(lines))


def as_plan_result(outcome: ProblemOutcome) -> PlanResult:
    """A program's outcome in the planner interface's terms (the category leads the error text)."""
    if outcome.solved:
        return PlanResult("solved", outcome.plan or (), len(outcome.plan or ()), wall_time_s=outcome.time_s)
    status = "timeout" if outcome.category == "timeout" else "failed"
    return PlanResult(status, outcome.plan or (), wall_time_s=outcome.time_s,
                      error_text=f"{CATEGORIES[outcome.category or 'exception']}: {outcome.evidence}")


# ---------------------------------------------------------------------------------------------


def _failed(result: sandbox.CallResult, category: str, evidence: str) -> ProblemOutcome:
    printed = f"\nIt printed:\n{result.printed[:1000]}" if result.printed.strip() else ""
    return ProblemOutcome(result.verdict, None, None, category, evidence + printed, result.time_s)


def _problem_json(domain: Domain, problem: Problem) -> str:
    objects, init, goal = problem_data(domain, problem)
    atoms = ",\n    ".join(json.dumps(atom) for atom in init)
    return (f'{{"objects": {json.dumps(objects)},\n "init": [\n    {atoms}\n ],\n "goal": {json.dumps(goal)}}}')


def _signatures(domain: Domain) -> str:
    return "; ".join("(" + " ".join([str(a.name), *(f"<{_type_of(v)}>" for v in a.parameters)]) + ")"
                     for a in sorted(domain.actions, key=lambda a: str(a.name)))


def _type_of(variable: Any) -> str:
    tags = sorted(str(t) for t in variable.type_tags)
    return tags[0] if tags else "object"


def _example_step(domain: Domain) -> str:
    widest = max(sorted(domain.actions, key=lambda a: str(a.name)), key=lambda a: len(a.parameters))
    return " ".join([str(widest.name), *(f"<{_type_of(v)}>" for v in widest.parameters)])


def _changes(domain: Domain, problem: Problem, steps: Sequence[str]) -> str:
    """How the state after ``steps`` differs from the initial state, as text for the feedback."""
    states = replay(domain, problem, steps)
    added = sorted(states[-1] - states[0])
    removed = sorted(states[0] - states[-1])
    if not added and not removed:
        return "at that point the state is the initial state."

    def shown(atoms: list[str]) -> str:
        more = f" and {len(atoms) - _MAX_ATOMS_SHOWN} more" if len(atoms) > _MAX_ATOMS_SHOWN else ""
        return " ".join(atoms[:_MAX_ATOMS_SHOWN]) + more if atoms else "none"

    return f"compared with the initial state, there it holds {shown(added)} and no longer {shown(removed)}."


def _results_json(outcomes: Sequence[ProblemOutcome]) -> list[dict]:
    return [{"problem": i, "verdict": o.verdict, "valid": o.solved, "category": o.category,
             "plan_length": len(o.plan) if o.plan is not None else None, "time_s": round(o.time_s, 4),
             "evidence": o.evidence, "plan": list(o.plan) if o.plan is not None else None}
            for i, o in enumerate(outcomes, start=1)]
