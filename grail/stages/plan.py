"""Stage ``plan``: the chosen planner solves every task of the domain; plans are validated and counted (Fig. 9).

The planner is prepared for the accepted domain first (Fast Downward: nothing to do; the
generalized planner: the LLM writes and debugs its program on the task family's training
problems), then solves every task. Each plan is replayed by the independent validator, compared
with the validator's optimal length, and the valid ones give the rule usage that the analysis
ranks and the execution stage drives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pandas as pd

from grail.pddl.fast_downward import PlanResult
from grail.pddl.planner import PlannerSession, Preparation
from grail.pddl.usage import rule_usage
from grail.pddl.validate import ValidationResult, parse_domain_text
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome, check_plans


@dataclass
class PlanOutcome:
    """The planner's plans for the domain's tasks, their checks and the rule usage of the valid ones."""

    planner: str
    results: list[PlanResult]
    validations: list[ValidationResult | None]
    usage: pd.DataFrame | None
    preparation: Preparation

    @property
    def plans(self) -> list[tuple[str, ...] | None]:
        """Per task the validated plan, or None."""
        return [r.plan if v is not None and v.valid else None for r, v in zip(self.results, self.validations)]

    @property
    def n_valid(self) -> int:
        return sum(p is not None for p in self.plans)


class PlanStage:
    name = "plan"
    config_key = "planner"
    needs = (DomainOutcome,)
    makes = PlanOutcome

    def run(self, ctx: RunContext) -> StageResult:
        planner, outcome = ctx.part("planner"), ctx.get(DomainOutcome)
        task, text = outcome.task, outcome.domain.domain_text
        training = task.problems(text, task.training_instances(planner.n_training)) if planner.n_training else []
        session = PlannerSession(ctx.part("client"), ctx.prompts_dir, ctx.run_dir / getattr(planner, "folder", "planner"),
                                 ctx.progress)
        preparation = planner.prepare(text, training, session)
        results = planner.solve_many(text, outcome.problems, progress=ctx.progress)
        # the same plans the domain stage checked (the validator planned them) are not replayed again
        validations = outcome.validations if results == outcome.reference else check_plans(text, outcome.problems,
                                                                                          results)
        valid = [r.plan for r, v in zip(results, validations) if v is not None and v.valid]
        actions = sorted(str(a.name) for a in parse_domain_text(text).actions)
        usage = rule_usage(valid, actions) if valid else None
        if usage is not None:
            usage.insert(0, "symbol", [_symbol_of(a, outcome.domain.action_map) for a in usage.index])
        plan = PlanOutcome(planner.name, results, validations, usage, preparation)
        table = _plans_table(task.task_names(), results, validations, outcome.reference)
        files = {**preparation.files, **self._write(ctx, plan, table, outcome)}
        metrics = {**preparation.metrics, **_metrics(plan, table)}
        return StageResult(plan, files, metrics, preparation.summary + _summary(plan, table, metrics))

    def _write(self, ctx: RunContext, plan: PlanOutcome, table: pd.DataFrame, outcome: DomainOutcome) -> dict[str, Any]:
        files = {"plans": ctx.run_dir / "plans.csv"}
        table.to_csv(files["plans"], index=False)
        if plan.usage is not None:
            files["usage"] = ctx.run_dir / "rule_usage.csv"
            plan.usage.to_csv(files["usage"])
        for name, result in zip(outcome.task.task_names(), plan.results):
            if result.solved:
                (ctx.run_dir / "problems" / f"{name}.plan").write_text("\n".join(result.plan) + "\n")
        text = outcome.domain.domain_text
        cells = [outcome.task.plan_cells(text, problem, p) if p is not None else []
                 for problem, p in zip(outcome.problems, plan.plans)]
        ctx.figures.draw_into(files, "fig6d", outcome.task.figure, outcome.instances, cells,
                              path=ctx.run_dir / "fig6d_mazes.png")
        return files


def _symbol_of(action: str, action_map: dict[str, str]) -> str:
    return next((s for s, a in action_map.items() if a.lower() == str(action).lower()), "")


def _plans_table(names: list[str], results: list[PlanResult], validations: list[ValidationResult | None],
                 reference: list[PlanResult]) -> pd.DataFrame:
    rows = []
    for i, (name, result, check, best) in enumerate(zip(names, results, validations, reference), start=1):
        valid = bool(check and check.valid)
        length = len(result.plan) if valid else None
        optimal = len(best.plan) if best.solved else None
        rows.append({"maze": i, "task": name, "status": result.status, "plan_length": length, "valid": valid,
                     "optimal_length": optimal,
                     "excess_steps": length - optimal if length is not None and optimal is not None else None,
                     "translate_time_s": result.translate_time_s, "search_time_s": result.search_time_s,
                     "wall_time_s": result.wall_time_s, "ground_actions": result.ground_actions,
                     "error": result.error_text.splitlines()[0] if result.error_text and not valid else ""})
    return pd.DataFrame(rows)


def _metrics(plan: PlanOutcome, table: pd.DataFrame) -> dict[str, float]:
    lengths = table["plan_length"].dropna()
    compared = table.dropna(subset=["excess_steps"])
    metrics = {"mazes_solved_valid": float(plan.n_valid), "plans_valid": float(plan.n_valid),
               "mazes_unsolved": float(sum(1 for r in plan.results if not r.solved)),
               "plan_length_mean": float(lengths.mean()) if len(lengths) else math.nan,
               "plan_excess_steps_mean": float(compared["excess_steps"].mean()) if len(compared) else math.nan,
               "plan_excess_steps_max": float(compared["excess_steps"].max()) if len(compared) else math.nan,
               "plan_optimal_fraction": float((compared["excess_steps"] == 0).mean()) if len(compared) else math.nan}
    if plan.usage is not None:
        for action, row in plan.usage.iterrows():
            metrics[f"usage_{str(action).replace(' ', '_')}_total"] = float(row["total"])
    return metrics


def _summary(plan: PlanOutcome, table: pd.DataFrame, m: dict[str, float]) -> list[str]:
    lines = [f"tasks: {plan.n_valid}/{len(plan.results)} solved by {plan.planner} with validated plans, "
             f"mean plan length {m['plan_length_mean']:.2f}"]
    if table["excess_steps"].notna().any():
        lines[0] += (f"; {m['plan_optimal_fraction']:.0%} of optimal length, "
                     f"at most {m['plan_excess_steps_max']:.0f} extra steps")
    if plan.usage is not None:
        lines.append(f"rule usage (Fig. 9), plans by {plan.planner}:")
        lines += ["  " + line for line in plan.usage.round(2).to_string().splitlines()]
    return lines


STAGE = PlanStage
