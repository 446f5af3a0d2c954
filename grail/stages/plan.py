"""Stage ``plan``: the chosen planner solves every task of the domain; plans are validated and counted (Fig. 9).

The planner is prepared for the accepted domain first (Fast Downward: nothing to do; the
generalized planner: the LLM writes and debugs its program on the task family's training
problems), then solves every task. Each plan is replayed by the independent validator and its
length compared with a reference the domain did not make (:mod:`grail.domain.reference`: the
fewest steps the robot's own moves allow); the valid ones give the rule usage that the analysis
ranks and the execution stage drives. Two outcome gates (``gates``) fail the run when fewer tasks
than ``gates.min_solved`` have a validated plan, or when a plan is shorter than the robot can drive.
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
from grail.domain.reference import Reference, reference_for
from grail.sim.execution import primitives_by_action
from grail.stages.domain import DomainOutcome, check_plans


@dataclass
class PlanOutcome:
    """The planner's plans for the domain's tasks, their checks and the rule usage of the valid ones."""

    planner: str
    results: list[PlanResult]
    validations: list[ValidationResult | None]
    usage: pd.DataFrame | None
    preparation: Preparation
    reference: Reference | None = None  # the independent reference lengths the plans were measured against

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
        primitives = primitives_by_action(outcome.symbols, outcome.domain.action_map)  # (as on the domain's grid)
        reference = reference_for(task, outcome.semantic, primitives, outcome.cell_size_m, outcome.reference)
        plan = PlanOutcome(planner.name, results, validations, usage, preparation, reference)
        table = _plans_table(task.task_names(), results, validations, outcome.reference, reference)
        files = {**preparation.files, **self._write(ctx, plan, table, outcome)}
        metrics = {**preparation.metrics, **_metrics(plan, table)}
        return StageResult(plan, files, metrics, preparation.summary + _summary(plan, table, metrics, reference),
                           failed=gate_failures(plan, table, metrics, reference, ctx.cfg.gates))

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
                 domain_optimum: list[PlanResult], reference: Reference) -> pd.DataFrame:
    """One row per task: the plan, its check, the domain's own optimum (Fast Downward on the accepted
    domain) and the independent reference (``reference_length``), which ``excess_steps`` is measured from."""
    rows = []
    for i, (name, result, check, best, bound) in enumerate(
            zip(names, results, validations, domain_optimum, reference.lengths), start=1):
        valid = bool(check and check.valid)
        length = len(result.plan) if valid else None
        rows.append({"index": i, "task": name, "status": result.status, "plan_length": length, "valid": valid,
                     "optimal_length": len(best.plan) if best.solved else None, "reference_length": bound,
                     "excess_steps": length - bound if length is not None and bound is not None else None,
                     "below_reference": (reference.independent and length is not None
                                         and (bound is None or length < bound)),
                     "translate_time_s": result.translate_time_s, "search_time_s": result.search_time_s,
                     "wall_time_s": result.wall_time_s, "ground_actions": result.ground_actions,
                     "error": result.error_text.splitlines()[0] if result.error_text and not valid else ""})
    return pd.DataFrame(rows)


def _metrics(plan: PlanOutcome, table: pd.DataFrame) -> dict[str, float]:
    lengths = table["plan_length"].dropna()
    compared = table.dropna(subset=["excess_steps"])
    metrics = {"plans_valid": float(plan.n_valid),
               "tasks_solved_fraction": plan.n_valid / len(table) if len(table) else math.nan,
               "tasks_unsolved": float(sum(1 for r in plan.results if not r.solved)),
               "plan_length_mean": float(lengths.mean()) if len(lengths) else math.nan,
               "plan_reference_length_mean": float(compared["reference_length"].mean()) if len(compared) else math.nan,
               # the plans' total length over the reference's, on the tasks both have (1.0: as short as the robot allows)
               "plan_length_to_reference": (float(compared["plan_length"].sum() / compared["reference_length"].sum())
                                            if len(compared) and compared["reference_length"].sum() else math.nan),
               "plans_below_reference": float(table["below_reference"].sum()),
               "plan_excess_steps_mean": float(compared["excess_steps"].mean()) if len(compared) else math.nan,
               "plan_excess_steps_max": float(compared["excess_steps"].max()) if len(compared) else math.nan,
               # the fraction of plans exactly as long as the reference (not a fraction of a length)
               "plan_optimal_fraction": float((compared["excess_steps"] == 0).mean()) if len(compared) else math.nan}
    if plan.usage is not None:
        for action, row in plan.usage.iterrows():
            metrics[f"usage_{str(action).replace(' ', '_')}_total"] = float(row["total"])
    return metrics


def _summary(plan: PlanOutcome, table: pd.DataFrame, m: dict[str, float], reference: Reference) -> list[str]:
    lines = [f"tasks: {plan.n_valid}/{len(plan.results)} solved by {plan.planner} with validated plans, "
             f"mean plan length {m['plan_length_mean']:.2f}"]
    compared = table.dropna(subset=["excess_steps"])
    if len(compared):
        over = "" if len(compared) == plan.n_valid else f" (on the {len(compared)} tasks both solve)"
        lines[0] += (f"; {m['plan_length_to_reference']:.0%} of the reference length{over}, "
                     f"{int((compared['excess_steps'] == 0).sum())}/{len(compared)} plans as short as the "
                     f"reference, {int(m['plans_below_reference'])} shorter, "
                     + (f"at most {m['plan_excess_steps_max']:.0f} extra steps" if m["plan_excess_steps_max"] >= 0
                        else f"all {-m['plan_excess_steps_max']:.0f} or more steps fewer than the robot can do"))
    lines.append(f"  reference: {reference.source}")
    if plan.usage is not None:
        lines.append(f"rule usage (Fig. 9), plans by {plan.planner}:")
        lines += ["  " + line for line in plan.usage.round(2).rename_axis(None).to_string().splitlines()]
    return lines


def gate_failures(plan: PlanOutcome, table: pd.DataFrame, m: dict[str, float], reference: Reference,
                  gates: Any) -> list[str]:
    """The plan stage's outcome gates that failed, one line each (``gates`` null: none are checked)."""
    if gates is None:
        return []
    failed = []
    n = len(table)
    if n and plan.n_valid < gates.min_solved * n:
        unsolved = table[~table["valid"]]
        first = unsolved.iloc[0]
        why = f"; first unsolved: {first['task']}: {first['error'] or first['status']}" if len(unsolved) else ""
        failed.append(f"{plan.planner} solved {plan.n_valid}/{n} evaluation tasks with validated plans, fewer than "
                      f"gates.min_solved={gates.min_solved:g} asks ({math.ceil(gates.min_solved * n)}/{n}){why}")
    below = table[table["below_reference"]]
    if gates.not_below_reference and reference.independent and len(below):
        first = below.iloc[0]
        bound = "no way at all" if pd.isna(first["reference_length"]) else f"{first['reference_length']:.0f} steps"
        failed.append(f"{len(below)}/{plan.n_valid} validated plans are shorter than the robot can drive (e.g. "
                      f"{first['task']}: {first['plan_length']:.0f} steps, where {reference.source} is {bound}): the "
                      "domain lets the robot do what its motions cannot")
    ratio = m["plan_length_to_reference"]
    if gates.max_length_ratio is not None and math.isfinite(ratio) and ratio > gates.max_length_ratio:
        failed.append(f"the plans are {ratio:.0%} of the reference length, above gates.max_length_ratio="
                      f"{gates.max_length_ratio:g}")
    return failed


STAGE = PlanStage
