"""Stage ``domain``: grounded symbols in, a PDDL domain out, checked on the task family's problems.

Order follows the paper's Figs. 5C and 7: the prompt from the symbols plus the task family's
human-provided text → the LLM's domain → parse + the validator (Fast Downward) on every problem,
repairing with the errors (:mod:`grail.domain_generation`) → every plan checked by the
independent validator. The plans of the chosen planner, and the rule usage, are the ``plan``
stage's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from grail.domain_generation import DomainResult, domain_prompt, generate_domain
from grail.pddl.fast_downward import PlanResult
from grail.pddl.validate import ValidationResult, parse_domain_text, parse_problem_text, validate_plan
from grail.stages.base import RunContext, StageResult
from grail.symbols.stage import SymbolStageResult
from grail.tasks.base import TaskFamily
from grail.templates import load_template


@dataclass
class DomainOutcome:
    """The accepted domain, the task family's problems for it, and the validator's checked plans."""

    domain: DomainResult
    task: TaskFamily
    problems: list[str]
    reference: list[PlanResult]  # the validator's results on ``problems`` (optimal lengths)
    validations: list[ValidationResult | None]

    @property
    def instances(self) -> list[Any]:
        return self.task.instances

    @property
    def n_solved(self) -> int:
        return sum(1 for v in self.validations if v is not None and v.valid)


def check_plans(domain_text: str, problems: list[str], results: list[PlanResult]) -> list[ValidationResult | None]:
    """Every found plan replayed by the independent validator (None where no plan was found)."""
    domain = parse_domain_text(domain_text)
    return [validate_plan(domain, parse_problem_text(p), r.plan) if r.solved else None
            for p, r in zip(problems, results)]


class DomainStage:
    name = "domain"
    config_key = "domain"
    needs = (SymbolStageResult,)
    makes = DomainOutcome

    def run(self, ctx: RunContext) -> StageResult:
        cfg, task = ctx.cfg.domain, ctx.part("task")
        symbols = ctx.get(SymbolStageResult).symbols
        prompt = domain_prompt(load_template(ctx.prompts_dir, cfg.prompt), load_template(ctx.prompts_dir, task.human_info),
                               symbols, task.domain_name)
        result = generate_domain(ctx.part("client"), prompt, load_template(ctx.prompts_dir, cfg.repair_prompt), symbols,
                                 task, ctx.part("validator"), cfg.max_repairs, ctx.run_dir / "domain_attempts",
                                 ctx.progress)
        problems = task.problems(result.domain_text)
        outcome = DomainOutcome(result, task, problems, result.plans, check_plans(result.domain_text, problems, result.plans))
        files = {"domain": ctx.run_dir / "domain.pddl", "action_map": ctx.run_dir / "action_map.json"}
        files["domain"].write_text(result.domain_text)
        files["action_map"].write_text(json.dumps(result.action_map, indent=2))
        problem_dir = ctx.run_dir / "problems"
        problem_dir.mkdir(exist_ok=True)
        for name, instance, problem in zip(task.task_names(), task.instances, problems):
            (problem_dir / f"{name}.pddl").write_text(problem)
            (problem_dir / f"{name}.json").write_text(task.instance_json(instance))
        metrics = {"domain_repairs": float(result.repairs), "mazes": float(len(problems)),
                   "tasks": float(len(problems)), "tasks_solved_by_validator": float(outcome.n_solved)}
        summary = [f"PDDL domain: actions {', '.join(sorted(result.action_map.values()))}; "
                   f"accepted after {result.repairs} repair round(s)"]
        return StageResult(outcome, files, metrics, summary)


STAGE = DomainStage
